//! Runs the `retroanim` binary the way a user does.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use std::path::PathBuf;
use std::process::{Command, Output};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests-data/vectors")
        .join(name)
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_retroanim"))
        .args(args)
        .output()
        .expect("run retroanim")
}

fn cases() -> Vec<serde_json::Value> {
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(data("manifest.json")).unwrap()).unwrap();
    m["cases"].as_array().unwrap().clone()
}

#[test]
fn dump_prints_the_vector_json_in_both_modes() {
    let mut checked = 0;
    for c in cases() {
        if matches!(c["kind"].as_str(), Some("malformed") | Some("cinf")) {
            continue;
        }
        let input = data(c["files"]["input"].as_str().unwrap());
        for mode in ["engine", "precise"] {
            let out = run(&["dump", input.to_str().unwrap(), "--decode", mode]);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let want = std::fs::read(data(c["files"][mode].as_str().unwrap())).unwrap();
            assert_eq!(
                String::from_utf8(out.stdout).unwrap(),
                String::from_utf8(want).unwrap(),
                "{} {mode}",
                c["name"]
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 24);
}

#[test]
fn dump_defaults_to_engine() {
    let a = run(&["dump", data("v2_mf_smooth.anim").to_str().unwrap()]);
    let want = std::fs::read(data("v2_mf_smooth.engine.json")).unwrap();
    assert_eq!(a.stdout, want);
}

#[test]
fn malformed_files_fail_with_one_line_each() {
    let bad = [
        "bad_empty.anim",
        "bad_version1.anim",
        "bad_v0_truncated.anim",
        "bad_v2_short_bitstream.anim",
        "bad_v0_huge_channels.anim",
    ];
    for name in bad {
        let out = run(&["dump", data(name).to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(1), "{name}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("byte 0x"), "{err}");
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn info_keeps_going_after_a_bad_file() {
    let out = run(&[
        "info",
        data("bad_empty.anim").to_str().unwrap(),
        data("v2_spec_example.anim").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("ANIM version 2, 115 bytes"), "{text}");
    assert!(text.contains("keyed frames: 0-1 3"), "{text}");
    assert!(text.contains("bones (+T = translated): 3+T 4"), "{text}");
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("bad_empty.anim") && err.contains("version"),
        "{err}"
    );
}

#[test]
fn verify_passes_good_files_and_names_rule_and_offset_otherwise() {
    let ok = run(&[
        "verify",
        data("v2_spec_example.anim").to_str().unwrap(),
        data("v2_mf_smooth.anim").to_str().unwrap(),
        data("v0_small.anim").to_str().unwrap(),
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stdout)
    );
    let bad = run(&[
        "verify",
        data("v0_untranslated_first.anim").to_str().unwrap(),
        data("v2_spec_example.anim").to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(1));
    let text = String::from_utf8(bad.stdout).unwrap();
    assert!(
        text.contains("v0_untranslated_first.anim: error [root-motion] at 0x"),
        "{text}"
    );
    assert!(text.contains("v2_spec_example.anim: ok"), "{text}");
}
