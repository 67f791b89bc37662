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

/// The text of a vector file.
pub fn vector_text(set: &str, name: &str) -> String {
    String::from_utf8(vector_bytes(set, name))
        .unwrap_or_else(|e| panic!("{set}/{name} is not UTF-8: {e}"))
}

/// A vector file parsed as JSON.
pub fn vector_json(set: &str, name: &str) -> serde_json::Value {
    serde_json::from_str(&vector_text(set, name))
        .unwrap_or_else(|e| panic!("{set}/{name} is not JSON: {e}"))
}

/// The cases of a vector set's manifest whose `kind` is `kind` (`"pak"`, `"malformed"`, …).
pub fn manifest_cases_of(set: &str, kind: &str) -> Vec<serde_json::Value> {
    manifest_cases(set)
        .into_iter()
        .filter(|c| c["kind"].as_str() == Some(kind))
        .collect()
}

/// The malformed cases of a vector set whose `format` is `format`.
pub fn malformed_cases_of(set: &str, format: &str) -> Vec<serde_json::Value> {
    manifest_cases_of(set, "malformed")
        .into_iter()
        .filter(|c| c["format"] == format)
        .collect()
}

/// Checks that every malformed case of `format` in `set` (there are `count` of them, their
/// expectation says "error") fails in `parse`, an absurd count as `CountTooLarge`.
pub fn assert_malformed_cases_fail<T>(
    set: &str,
    format: &str,
    count: usize,
    parse: impl Fn(&[u8]) -> retro_anim::Result<T>,
) {
    let cases = malformed_cases_of(set, format);
    assert_eq!(cases.len(), count, "{set}: malformed {format} cases");
    for c in cases {
        let name = c["name"].as_str().unwrap_or("?");
        let expect = vector_json(set, c["files"]["expect"].as_str().unwrap_or_default());
        assert_eq!(expect["outcome"], "error", "{name}");
        let Err(err) = parse(&case_input(set, &c)) else {
            panic!("{name} parsed");
        };
        if c["severity"] == "absurd-count" {
            assert!(
                matches!(err, retro_anim::Error::CountTooLarge { .. }),
                "{name}: {err}"
            );
        }
    }
}

/// Flips bit `bit` (0–7) of the byte at `at` modulo the length for each pair: the mutation of
/// the property tests over vector files. Empty input stays empty.
pub fn flip_bits(bytes: &mut [u8], flips: &[(usize, u8)]) {
    let n = bytes.len();
    if n == 0 {
        return;
    }
    for &(at, bit) in flips {
        bytes[at % n] ^= 1 << (bit % 8);
    }
}

/// Sets the byte at `at` modulo the length to `value` for each pair: the other mutation of the
/// property tests over vector files. Empty input stays empty.
pub fn set_bytes(bytes: &mut [u8], edits: &[(usize, u8)]) {
    let n = bytes.len();
    if n == 0 {
        return;
    }
    for &(at, value) in edits {
        bytes[at % n] = value;
    }
}

/// The bytes of a manifest case's `files.input`.
pub fn case_input(set: &str, case: &serde_json::Value) -> Vec<u8> {
    let name = case["files"]["input"]
        .as_str()
        .unwrap_or_else(|| panic!("{set}: case without files.input: {case}"));
    vector_bytes(set, name)
}

/// The names of a vector set's files ending in `suffix` (for example `".cskr"`), sorted; the
/// malformed `bad_*` files included.
pub fn vector_files(set: &str, suffix: &str) -> Vec<String> {
    let dir = repo().join("tests-data").join(set);
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(suffix))
        .collect();
    names.sort();
    names
}

/// The bytes of every file of [`vector_files`], in its order.
pub fn vector_files_bytes(set: &str, suffix: &str) -> Vec<Vec<u8>> {
    vector_files(set, suffix)
        .iter()
        .map(|n| vector_bytes(set, n))
        .collect()
}

/// `bytes` with the big-endian u32 at `at` replaced by `v` (a count or offset made absurd).
pub fn with_u32(bytes: &[u8], at: usize, v: u32) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[at..at + 4].copy_from_slice(&v.to_be_bytes());
    b
}

/// Asserts that two documents are the same text, failing with the first differing line (far
/// easier to read than two whole documents).
pub fn assert_same_text(got: &str, want: &str, what: &str) {
    if got != want {
        let line = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| got.lines().count().min(want.lines().count()));
        panic!(
            "{what} differs at line {}:\n got: {:?}\nwant: {:?}",
            line + 1,
            got.lines().nth(line).unwrap_or("<end>"),
            want.lines().nth(line).unwrap_or("<end>")
        );
    }
}

/// The numbers of a JSON array, as f32.
pub fn f32s(v: &serde_json::Value) -> Vec<f32> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap_or_else(|| panic!("not a number: {x}")) as f32)
        .collect()
}

/// A fresh, empty folder under the workspace's `target/test-output/` for one test's files.
pub fn out_dir(test: &str) -> PathBuf {
    let d = repo().join("target/test-output").join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create test output folder");
    d
}

/// Runs a program (the `retroanim` binary: pass `env!("CARGO_BIN_EXE_retroanim")`) with
/// `args` (`&str`, `String`, `OsString`, …) in `cwd` (the repository root when `None`).
pub fn run_in<S: AsRef<std::ffi::OsStr>>(bin: &str, cwd: Option<&Path>, args: &[S]) -> Output {
    Command::new(bin)
        .args(args)
        .current_dir(cwd.map_or_else(repo, Path::to_path_buf))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {bin}: {e}"))
}

/// Runs a program (the `retroanim` binary: pass `env!("CARGO_BIN_EXE_retroanim")`) with
/// `args` and returns its stdout, failing the test with its output when it exits non-zero.
pub fn run_ok(bin: &str, args: &[&str]) -> String {
    let out = Command::new(bin)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {bin}: {e}"));
    stdout_of(&out)
}

/// The stdout of a run that must have succeeded; fails the test with its exit code and both
/// streams otherwise.
pub fn stdout_of(out: &Output) -> String {
    assert!(
        out.status.success(),
        "exit {:?}: {}{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).expect("stdout is UTF-8")
}

/// (vector set, ANIM, CINF): every MP1 vector that comes with its skeleton (the ANIM/CINF set
/// and the character set).
pub const MP1_SKELETON_CASES: &[(&str, &str, &str)] = &[
    ("vectors", "v0_small.anim", "v0_small.cinf"),
    ("vectors", "v0_bone_order.anim", "v0_bone_order.cinf"),
    ("vectors", "v2_mf_smooth.anim", "v2_mf_smooth.cinf"),
    ("vectors", "v2_mf_gaps.anim", "v2_mf_gaps.cinf"),
    ("vectors", "v2_spec_example.anim", "v2_spec_example.cinf"),
    ("vectors-character", "humanoid_walk.anim", "humanoid.cinf"),
    ("vectors-character", "humanoid_wave.anim", "humanoid.cinf"),
    ("vectors-character", "drone_hover.anim", "drone.cinf"),
    ("vectors-character", "drone_twitch.anim", "drone.cinf"),
];

/// The unit quaternion (w, x, y, z) of a rotation by `deg` degrees about `axis` (any length; a
/// zero axis gives the identity's w with zero x, y, z), for building test clips.
pub fn axis_angle(axis: [f64; 3], deg: f64) -> [f32; 4] {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2])
        .sqrt()
        .max(1e-9);
    let h = deg.to_radians() / 2.0;
    let s = h.sin() / n;
    [
        h.cos() as f32,
        (axis[0] * s) as f32,
        (axis[1] * s) as f32,
        (axis[2] * s) as f32,
    ]
}

/// Cases for a proptest: `PROPTEST_CASES` when it is set (a longer run by hand), else
/// `default`. An explicit `cases` in a `ProptestConfig` would otherwise ignore the variable.
pub fn proptest_cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// A small deterministic generator (xorshift64), so that generated test and bench data are the
/// same on every run and machine.
pub struct XorShift(u64);

impl XorShift {
    /// A generator from `seed` (made odd, since 0 would stay 0).
    pub fn new(seed: u64) -> Self {
        XorShift(seed | 1)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        let mut s = self.0;
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        self.0 = s;
        s
    }

    /// Uniform in [0, 1), from the top 53 bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}
