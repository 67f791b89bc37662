//! Helpers shared by the integration tests of every crate: where the vectors are, running the
//! `retroanim` binary, golden outputs, temporary output folders, and the real clients
//! (Khronos glTF validator, Blender, Node) that `.ci/run` installs.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers report failures by panicking

pub mod character_pak;
pub mod clients;
pub mod disc;
pub mod gltf_skin;
pub mod golden;
pub mod validator;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The repository's root folder.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .expect("repository root")
}

/// A file of a vector set in `tests-data/` (`set` is e.g. `vectors` or `vectors-character`).
pub fn vector(set: &str, name: &str) -> PathBuf {
    repo().join("tests-data").join(set).join(name)
}

/// The bytes of a vector file.
pub fn vector_bytes(set: &str, name: &str) -> Vec<u8> {
    let p = vector(set, name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// A vector set's `manifest.json` cases.
pub fn manifest_cases(set: &str) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(vector(set, "manifest.json")).expect("manifest.json");
    let m: serde_json::Value = serde_json::from_str(&text).expect("manifest is JSON");
    m["cases"].as_array().cloned().unwrap_or_default()
}

/// A fresh, empty folder under the workspace's `target/test-output/` for one test's files.
pub fn out_dir(test: &str) -> PathBuf {
    let d = repo().join("target/test-output").join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create test output folder");
    d
}

/// Runs a program (the `retroanim` binary: pass `env!("CARGO_BIN_EXE_retroanim")`) with
/// `args` in `cwd` (the repository root when `None`).
pub fn run_in(bin: &str, cwd: Option<&Path>, args: &[&str]) -> Output {
    Command::new(bin)
        .args(args)
        .current_dir(cwd.map_or_else(repo, Path::to_path_buf))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {bin}: {e}"))
}
