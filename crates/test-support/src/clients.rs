//! The real clients some tests drive (Node.js with the Khronos validator and three.js, Blender,
//! Chromium). `.ci/run` installs them and sets `RETROANIM_REAL_CLIENTS=require`, so in CI a
//! missing client fails the test loudly. Elsewhere a plain `cargo test` says on stderr which
//! check it did not run and why, instead of failing on a program the machine lacks.

use std::process::{Command, Stdio};

/// Whether a missing client must fail the test (CI) rather than skip it with a notice.
pub fn required() -> bool {
    std::env::var("RETROANIM_REAL_CLIENTS").is_ok_and(|v| v == "require")
}

/// The program named by `env_var` (e.g. `BLENDER`), else `default`, if it answers `probe`
/// (e.g. `--version`). When it does not: panics under `RETROANIM_REAL_CLIENTS=require`,
/// otherwise prints a "not run" notice for `what` and returns `None`.
pub fn find(env_var: &str, default: &str, probe: &[&str], what: &str) -> Option<String> {
    let program = std::env::var(env_var).unwrap_or_else(|_| default.to_string());
    let ok = Command::new(&program)
        .args(probe)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        return Some(program);
    }
    missing(&format!("`{program}` does not run"), what);
    None
}

/// Reports a missing prerequisite (a program, an npm package folder) for `what`: a panic in CI,
/// a notice otherwise.
pub fn missing(why: &str, what: &str) {
    let msg = format!(
        "{what}: NOT RUN, {why}. Run .ci/install-deps.sh to install the real clients \
         (set RETROANIM_REAL_CLIENTS=require to make this a failure, as CI does)."
    );
    if required() {
        panic!("\n\n*** {msg} ***\n\n");
    }
    eprintln!("note: {msg}");
}

/// Node.js, for the validator and three.js checks.
pub fn node(what: &str) -> Option<String> {
    find("NODE", "node", &["--version"], what)
}

/// Debian's Blender, for the import and round-trip checks.
pub fn blender(what: &str) -> Option<String> {
    find("BLENDER", "blender", &["--version"], what)
}

/// Runs a Python script in headless Blender (factory settings, a Python error fails the run)
/// with `args` after `--`, and returns its stdout; fails the test with both streams when
/// Blender exits non-zero.
pub fn run_blender<I, S>(blender: &str, script: &std::path::Path, args: I) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let out = std::process::Command::new(blender)
        .args([
            "-b",
            "--factory-startup",
            "--python-exit-code",
            "1",
            "--python",
        ])
        .arg(script)
        .arg("--")
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run `{blender}`: {e}"));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "\n\n*** Blender failed (exit {:?}) ***\nstdout:\n{stdout}\nstderr:\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The JSON documents a client script printed, one per line after `prefix` (for example
/// `"RETROANIM_SKIN "`).
pub fn result_lines(stdout: &str, prefix: &str) -> Vec<serde_json::Value> {
    stdout
        .lines()
        .filter_map(|l| l.strip_prefix(prefix))
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{prefix}line: {e}: {l}")))
        .collect()
}

/// A folder of the repository's npm-installed packages (`tests/gltf-validator`, …) with
/// `package` installed, or `None` (after a notice) when `npm ci` has not been run there.
pub fn npm_package(folder: &str, package: &str, what: &str) -> Option<std::path::PathBuf> {
    let dir = crate::repo().join(folder);
    if dir.join("node_modules").join(package).is_dir() {
        Some(dir)
    } else {
        missing(
            &format!("{folder}/node_modules/{package} is not installed (npm ci)"),
            what,
        );
        None
    }
}
