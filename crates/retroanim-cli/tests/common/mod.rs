//! Helpers shared by the integration tests of `retroanim-cli` (`mod common;` in each): the
//! vector files, fresh output folders, and running the `retroanim` binary the way a user does.
//! Arguments are anything a command line takes: `&[&str]`, `&[String]`, `Vec<OsString>`, ….
#![allow(dead_code)] // each test binary uses a subset

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::Output;

/// A file of `tests-data/vectors`.
pub fn data(name: &str) -> PathBuf {
    test_support::vector("vectors", name)
}

/// A file of `tests-data/vectors-character`.
pub fn chars(name: &str) -> PathBuf {
    test_support::vector("vectors-character", name)
}

/// A fresh, empty folder for one test's files, named after the test binary as well (two
/// binaries running at once never share one).
pub fn out_dir(test: &str) -> PathBuf {
    test_support::out_dir(&format!("{}-{test}", env!("CARGO_CRATE_NAME")))
}

/// Runs `retroanim` with `args` in the repository root.
pub fn run<S: AsRef<OsStr>>(args: &[S]) -> Output {
    test_support::run_in(env!("CARGO_BIN_EXE_retroanim"), None, args)
}

/// `retroanim` and its arguments, for failure messages.
fn command_line<S: AsRef<OsStr>>(args: &[S]) -> String {
    let mut line = String::from("retroanim");
    for a in args {
        line.push(' ');
        line.push_str(&a.as_ref().to_string_lossy());
    }
    line
}

/// The output of a run that must succeed (the test fails with the command and both streams
/// otherwise).
fn succeeded<S: AsRef<OsStr>>(args: &[S]) -> Output {
    let out = run(args);
    assert!(
        out.status.success(),
        "{}: exit {:?}\n{}{}",
        command_line(args),
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The stdout of a run that must succeed.
pub fn ok<S: AsRef<OsStr>>(args: &[S]) -> String {
    String::from_utf8(succeeded(args).stdout).expect("stdout is UTF-8")
}

/// The stdout and stderr (its warnings) of a run that must succeed.
pub fn ok_with_stderr<S: AsRef<OsStr>>(args: &[S]) -> (String, String) {
    let out = succeeded(args);
    (
        String::from_utf8(out.stdout).expect("stdout is UTF-8"),
        String::from_utf8(out.stderr).expect("stderr is UTF-8"),
    )
}

/// The stdout of a run that must succeed, parsed as JSON.
pub fn ok_json<S: AsRef<OsStr>>(args: &[S]) -> serde_json::Value {
    let out = ok(args);
    serde_json::from_str(&out)
        .unwrap_or_else(|e| panic!("{} printed no JSON ({e}): {out}", command_line(args)))
}

/// The output of a run that must fail with exit status 1 (the test fails with the command and
/// both streams otherwise).
fn failed<S: AsRef<OsStr>>(args: &[S]) -> Output {
    let out = run(args);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}: {}{}",
        command_line(args),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The error line (with its newline) of a run that must fail with exit status 1 and say why
/// in one line on stderr.
pub fn error_line<S: AsRef<OsStr>>(args: &[S]) -> String {
    let err = String::from_utf8(failed(args).stderr).expect("stderr is UTF-8");
    assert_eq!(err.lines().count(), 1, "{}: {err}", command_line(args));
    err
}

/// The stdout of a run that must fail with exit status 1: a report of what it found.
pub fn failing_report<S: AsRef<OsStr>>(args: &[S]) -> String {
    String::from_utf8(failed(args).stdout).expect("stdout is UTF-8")
}

/// A file's text.
pub fn text_of(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Checks `retroanim pose` output against a pose vector: the same samples and bones, and each
/// of `keys` within 1e-6 (null where the vector has null). `what` names the vector in failures.
pub fn assert_pose_matches(
    got: &serde_json::Value,
    want: &serde_json::Value,
    keys: &[&str],
    what: &str,
) {
    let (gs, ws) = (
        got["samples"].as_array().expect("samples"),
        want["samples"].as_array().expect("samples"),
    );
    assert_eq!(gs.len(), ws.len(), "{what}");
    for (g, w) in gs.iter().zip(ws) {
        let (gb, wb) = (
            g["bones"].as_array().expect("bones"),
            w["bones"].as_array().expect("bones"),
        );
        assert_eq!(gb.len(), wb.len(), "{what}");
        for (g, w) in gb.iter().zip(wb) {
            assert_eq!(g["id"], w["id"], "{what}");
            for key in keys {
                let Some(wv) = w[*key].as_array() else {
                    assert!(g[*key].is_null(), "{what} {key}");
                    continue;
                };
                let gv = g[*key]
                    .as_array()
                    .expect("an array where the vector has one");
                for (a, b) in gv.iter().zip(wv) {
                    let d = (a.as_f64().expect("number") - b.as_f64().expect("number")).abs();
                    assert!(d <= 1e-6, "{what} {key}: {a} vs {b}");
                }
            }
        }
    }
}
