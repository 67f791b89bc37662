//! The three.js files the binary embeds are the pinned npm release, unmodified: each equals
//! `node_modules/three/<same path>` byte for byte after `npm ci` in this crate (done by
//! `.ci/install-deps.sh`), and nothing else sits under `assets/vendor/three/`. Without
//! `node_modules` the test fails loudly: it is never skipped.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use std::path::{Path, PathBuf};

fn krate() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files_under(dir: &Path, base: &Path, out: &mut Vec<String>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            files_under(&p, base, out);
        } else {
            let rel = p.strip_prefix(base).unwrap();
            out.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
}

#[test]
fn embedded_three_files_equal_the_pinned_npm_release() {
    let npm = krate().join("node_modules/three");
    let lock: serde_json::Value =
        serde_json::from_slice(&std::fs::read(krate().join("package-lock.json")).unwrap()).unwrap();
    let pinned = lock["packages"]["node_modules/three"]["version"]
        .as_str()
        .unwrap()
        .to_string();
    let installed: serde_json::Value = serde_json::from_slice(
        &std::fs::read(npm.join("package.json")).unwrap_or_else(|e| {
            panic!(
                "\n\n*** {} is missing ({e}): run .ci/install-deps.sh (npm ci in \
                 crates/retroanim-view). This test does not skip. ***\n\n",
                npm.display()
            )
        }),
    )
    .unwrap();
    assert_eq!(
        installed["version"], pinned,
        "node_modules/three is not the version package-lock.json pins: run npm ci"
    );

    let embedded = retroanim_view::vendored_three();
    assert!(
        embedded.iter().any(|(p, _)| *p == "LICENSE"),
        "the licence ships"
    );
    assert!(embedded.iter().any(|(p, _)| *p == "build/three.module.js"));
    for (path, bytes) in &embedded {
        let want = std::fs::read(npm.join(path)).unwrap_or_else(|e| panic!("{path}: {e}"));
        assert!(
            *bytes == want.as_slice(),
            "assets/vendor/three/{path} differs from three {pinned}'s file: copy it again \
             (crates/retroanim-view/vendor-three.sh)"
        );
    }
    // The release's own revision, as a second look at the version.
    let core = embedded
        .iter()
        .find(|(p, _)| *p == "build/three.core.js")
        .unwrap()
        .1;
    let revision = format!("const REVISION = '{}';", pinned.split('.').nth(1).unwrap());
    assert!(String::from_utf8_lossy(core).contains(&revision));

    let mut on_disk = Vec::new();
    let base = krate().join("assets/vendor/three");
    files_under(&base, &base, &mut on_disk);
    on_disk.sort();
    let mut listed: Vec<String> = embedded.iter().map(|(p, _)| p.to_string()).collect();
    listed.sort();
    assert_eq!(
        on_disk, listed,
        "every vendored file is embedded, and only those"
    );
}
