//! Runs the official Khronos glTF validator (npm `gltf-validator`, installed by
//! `.ci/install-deps.sh` into `tests/gltf-validator/`) on exported files. A missing node or
//! validator fails the test loudly: it is never skipped.

use std::path::{Path, PathBuf};
use std::process::Command;

fn script() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/gltf-validator/validate.js")
        .canonicalize()
        .expect("tests/gltf-validator/validate.js is missing")
}

/// One report per file: the validator's JSON (see validate.js).
pub fn validate(files: &[PathBuf]) -> Vec<serde_json::Value> {
    assert!(!files.is_empty(), "nothing to validate");
    let node = std::env::var("NODE").unwrap_or_else(|_| "node".into());
    let out = Command::new(&node)
        .arg(script())
        .args(files)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "\n\n*** cannot run `{node}` ({e}): the Khronos glTF validator needs Node.js. \
                 Run .ci/install-deps.sh. This test does not skip. ***\n\n"
            )
        });
    assert!(
        out.status.success(),
        "\n\n*** the glTF validator did not run (exit {:?}): {}\nRun .ci/install-deps.sh \
         (npm ci in tests/gltf-validator). This test does not skip. ***\n\n",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let reports: Vec<serde_json::Value> =
        serde_json::from_slice(&out.stdout).expect("validator output is JSON");
    assert_eq!(reports.len(), files.len());
    reports
}

/// Validates `files` and fails on any error, and on any warning whose code is not in
/// `allowed` (each allowed code comes with the reason it is acceptable). Returns the reports.
pub fn assert_valid(files: &[PathBuf], allowed: &[(&str, &str)]) -> Vec<serde_json::Value> {
    let reports = validate(files);
    let mut problems = Vec::new();
    for r in &reports {
        for m in r["messages"].as_array().into_iter().flatten() {
            let sev = m["severity"].as_i64().unwrap_or(0);
            let code = m["code"].as_str().unwrap_or("?");
            let bad = sev == 0 || (sev == 1 && !allowed.iter().any(|(c, _)| *c == code));
            if bad {
                problems.push(format!(
                    "{}: {} {code} at {}: {}",
                    r["file"],
                    if sev == 0 { "error" } else { "warning" },
                    m["pointer"],
                    m["message"]
                ));
            }
        }
        assert_eq!(
            r["numErrors"].as_i64(),
            Some(0),
            "{}: {problems:#?}",
            r["file"]
        );
    }
    assert!(problems.is_empty(), "glTF validator: {problems:#?}");
    reports
}
