//! Inputs that once crashed or tripped up `retroanim` (the shared regression set, copied into
//! `crates/retro-anim-gltf/tests/regressions/`): each now exits 1 with one readable line, never
//! 101 (a panic). And a `.gltf` under a name with `#`, spaces and non-ASCII imports back.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use test_support::repo;

mod common;

use common::{data, out_dir};

/// Runs `retroanim`; a run that never ends is killed after a generous bound (a hang is the
/// failure, not the time it takes). Local: `common::run` has no bound.
fn run<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Output {
    const BOUND: Duration = Duration::from_secs(20 * 60);
    let mut child = Command::new(env!("CARGO_BIN_EXE_retroanim"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run retroanim");
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > BOUND {
            child.kill().unwrap();
            panic!("retroanim did not finish within {BOUND:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

fn import_regression(name: &str, out: &Path) -> std::process::Output {
    let cinf = repo().join("samples/v2_mf_smooth.cinf");
    let input = repo()
        .join("crates/retro-anim-gltf/tests/regressions")
        .join(name);
    run(&[
        "import-gltf".as_ref(),
        input.as_os_str(),
        "--skeleton".as_ref(),
        cinf.as_os_str(),
        "--all".as_ref(),
        "-o".as_ref(),
        out.as_os_str(),
    ])
}

#[test]
fn import_gltf_on_each_malformed_regression_input_exits_1_with_one_line() {
    let d = out_dir("import");
    for name in [
        "gltf_unknown_target_path.gltf",
        "gltf_primitive_missing_accessor.glb",
    ] {
        let out = import_regression(name, &d.join(name));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{name}: {stderr}");
        let lines: Vec<&str> = stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{name}: {stderr}");
        assert!(
            lines[0].starts_with("retroanim: ") && lines[0].contains(name),
            "{name}: {stderr}"
        );
        assert!(out.stdout.is_empty(), "{name}");
    }
}

/// The input that once kept the encoder busy for minutes is a valid (if odd) animation: it
/// encodes, within the bound, to a file that verifies.
#[test]
fn import_gltf_of_the_slow_encode_input_gives_a_game_ready_file() {
    let d = out_dir("import-slow");
    let out = import_regression("gltf_slow_encode_180_keys.glb", &d);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        stderr
            .lines()
            .all(|l| l.starts_with("retroanim: warning: ")),
        "{stderr}"
    );
    let written: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(written.len(), 1, "{written:?}");
    let bytes = std::fs::read(&written[0]).unwrap();
    let anim = retro_anim::Anim::parse(&bytes, retro_anim::Game::Mp1).unwrap();
    assert_eq!(anim.write(), bytes);
    let decoded = anim.decode(retro_anim::DecodeMode::Engine).unwrap();
    assert_eq!(decoded.frames.len(), 3);
    assert_eq!(decoded.frames.last(), Some(&9359));
    let verify = run(&["verify".as_ref(), written[0].as_os_str()]);
    assert_eq!(
        verify.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&verify.stdout)
    );
}

#[test]
fn a_gltf_named_with_hash_spaces_and_non_ascii_round_trips() {
    let d = out_dir("names");
    let gltf = d.join("walk #1 ü.gltf");
    let back = d.join("walk #1 ü.anim");
    let anim = data("v0_bone_order.anim");
    let cinf = data("v0_bone_order.cinf");
    let e = run(&[
        "export-gltf".as_ref(),
        anim.as_os_str(),
        "--skeleton".as_ref(),
        cinf.as_os_str(),
        "-o".as_ref(),
        gltf.as_os_str(),
    ]);
    assert!(e.status.success(), "{}", String::from_utf8_lossy(&e.stderr));
    assert!(d.join("walk #1 ü.bin").exists());
    let i = run(&[
        "import-gltf".as_ref(),
        gltf.as_os_str(),
        "--skeleton".as_ref(),
        cinf.as_os_str(),
        "--version".as_ref(),
        "0".as_ref(),
        "-o".as_ref(),
        back.as_os_str(),
    ]);
    assert!(i.status.success(), "{}", String::from_utf8_lossy(&i.stderr));
    // Version 0 keeps floats: every bone comes back with its keys, bone 3's root motion too
    // (a rotation may come back as its negation, the same rotation).
    let dump = |p: &Path| -> Vec<serde_json::Value> {
        let out = run(&["dump".as_ref(), p.as_os_str()]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let mut bones = v["bones"].as_array().unwrap().clone();
        bones.sort_by_key(|b| b["id"].as_u64());
        bones
    };
    let (want, got) = (dump(&anim), dump(&back));
    assert!(want.iter().any(|b| b["id"] == 3));
    assert_eq!(want.len(), got.len());
    for (w, g) in want.iter().zip(&got) {
        assert_eq!(w["id"], g["id"]);
        assert_eq!(w["translation"], g["translation"], "bone {}", w["id"]);
        let keys = |b: &serde_json::Value| -> Vec<Vec<f64>> {
            serde_json::from_value(b["rotation"].clone()).unwrap()
        };
        for (a, b) in keys(w).iter().zip(&keys(g)) {
            let neg: Vec<f64> = b.iter().map(|x| -x).collect();
            assert!(a == b || *a == neg, "bone {}: {a:?} vs {b:?}", w["id"]);
        }
        assert_eq!(keys(w).len(), keys(g).len());
    }
}
