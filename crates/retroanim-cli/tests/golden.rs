//! Every read-only command on every shared vector, compared with committed golden outputs
//! (stdout, stderr and exit status) in `tests/golden/`. `RETROANIM_BLESS=1 cargo test -p
//! retroanim-cli --test golden` rewrites them after an intended change; review the diff.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use test_support::{golden, repo, run_in};

const SETS: [&str; 4] = [
    "vectors",
    "vectors-character",
    "vectors-echoes",
    "vectors-echoes-character",
];

/// The commands run on one file, by extension.
fn commands(dir: &Path, file: &str) -> Vec<Vec<String>> {
    let ext = file.rsplit('.').next().unwrap_or("");
    let mut cmds: Vec<Vec<&str>> = vec![
        vec!["info", file],
        vec!["info", "--json", file],
        vec!["dump", file],
        vec!["verify", "-w", file],
    ];
    let skeleton = skeleton_for(dir, file);
    match ext {
        "anim" => {
            cmds.push(vec!["dump", "--decode", "precise", file]);
            if let Some(s) = skeleton.as_deref() {
                cmds.push(vec!["pose", file, "--skeleton", s, "--every-frame"]);
                cmds.push(vec![
                    "pose",
                    file,
                    "--skeleton",
                    s,
                    "--every-frame",
                    "--mode",
                    "baked",
                ]);
                cmds.push(vec!["verify", "-w", "--skeleton", s, file]);
            } else {
                cmds.push(vec!["pose", file, "--time", "0", "--time", "0.05"]);
            }
        }
        "pak" => {
            cmds.push(vec!["pak", "list", file]);
            cmds.push(vec!["pak", "list", "--json", file]);
            cmds.push(vec!["stats", file]);
            cmds.push(vec!["stats", "--json", file]);
        }
        _ => {}
    }
    cmds.into_iter()
        .map(|c| c.into_iter().map(String::from).collect())
        .collect()
}

/// `X.cinf` for `X.anim`, else `humanoid.cinf` for `humanoid_walk.anim`.
fn skeleton_for(dir: &Path, file: &str) -> Option<String> {
    let stem = file.rsplit_once('.')?.0;
    let candidates = [
        format!("{stem}.cinf"),
        format!("{}.cinf", stem.split('_').next()?),
    ];
    candidates.into_iter().find(|c| dir.join(c).is_file())
}

fn inputs(dir: &Path) -> Vec<String> {
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .expect("vector folder")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| {
            let ext = n.rsplit('.').next().unwrap_or("");
            matches!(
                ext,
                "anim" | "cinf" | "evnt" | "cmdl" | "cskr" | "ancs" | "pak"
            )
        })
        .collect();
    files.sort();
    files
}

fn transcript(dir: &Path, file: &str) -> String {
    let mut out = String::new();
    for cmd in commands(dir, file) {
        let args: Vec<&str> = cmd.iter().map(String::as_str).collect();
        let o = run_in(env!("CARGO_BIN_EXE_retroanim"), Some(dir), &args);
        let _ = writeln!(out, "$ retroanim {}", args.join(" "));
        let _ = writeln!(out, "[exit {:?}]", o.status.code());
        out.push_str(&String::from_utf8_lossy(&o.stdout));
        if !o.stderr.is_empty() {
            out.push_str("--- stderr\n");
            out.push_str(&String::from_utf8_lossy(&o.stderr));
        }
        out.push('\n');
    }
    out
}

#[test]
fn every_command_on_every_vector_matches_its_golden_output() {
    let golden_dir: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let mut problems = Vec::new();
    let mut checked = 0;
    for set in SETS {
        let dir = repo().join("tests-data").join(set);
        for file in inputs(&dir) {
            let text = transcript(&dir, &file);
            if let Err(e) = golden::check(&golden_dir.join(set).join(format!("{file}.txt")), &text)
            {
                problems.push(e);
            }
            checked += 1;
        }
    }
    assert!(checked >= 49, "only {checked} vector files found");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
