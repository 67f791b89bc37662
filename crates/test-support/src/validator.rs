//! Runs the official Khronos glTF validator (npm `gltf-validator`, installed by
//! `.ci/install-deps.sh` into `tests/gltf-validator/`) on exported files. Without Node.js or the
//! validator the check is reported as not run (a failure in CI, see [`crate::clients`]).

use std::path::PathBuf;
use std::process::Command;

/// One report per file (the validator's JSON, see validate.js), or `None` when the validator
/// is not installed on this machine (outside CI).
pub fn validate(files: &[PathBuf]) -> Option<Vec<serde_json::Value>> {
    assert!(!files.is_empty(), "nothing to validate");
    let what = "Khronos glTF validator";
    let dir = crate::clients::npm_package("tests/gltf-validator", "gltf-validator", what)?;
    let node = crate::clients::node(what)?;
    let out = Command::new(&node)
        .arg(dir.join("validate.js"))
        .args(files)
        .output()
        .unwrap_or_else(|e| panic!("cannot run `{node}`: {e}"));
    assert!(
        out.status.success(),
        "the glTF validator failed (exit {:?}): {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let reports: Vec<serde_json::Value> =
        serde_json::from_slice(&out.stdout).expect("validator output is JSON");
    assert_eq!(reports.len(), files.len());
    Some(reports)
}

/// Validates `files` and fails on any error, and on any warning whose code is not in
/// `allowed` (each allowed code comes with the reason it is acceptable). Returns the reports
/// (empty when the validator is not installed here, see [`validate`]).
pub fn assert_valid(files: &[PathBuf], allowed: &[(&str, &str)]) -> Vec<serde_json::Value> {
    let Some(reports) = validate(files) else {
        return Vec::new();
    };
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
