//! The modder's round trip (issue 8): headless Blender imports a GLB written by `retroanim
//! export-gltf`, keys a change on one bone (`tests/blender/roundtrip.py`) and exports glTF with
//! its own exporter; `retroanim import-gltf` turns Blender's file back into an ANIM, `retroanim
//! verify` passes, and `retroanim pose` of the result puts every bone where Blender shows its
//! head, at every frame, within 1e-3 model units (and within 1e-4 for a version 0 import, which
//! stores floats, so that the import itself is checked apart from the encoder's quantisation).
//!
//! Three jobs cover what Blender does to a file: each bone heuristic of its importer
//! (TEMPERANCE, the 3.4 add-on's default, and FORTUNE give the joints Blender's own rest
//! rotations; BLENDER nearly identity ones), an extra node for the armature object, scale
//! channels, resampling at the scene frame rate (30, and 24 for one job, imported with
//! `--fps 24`), engine mode (bone 3 unposed, Blender's armature root stands still) and baked
//! mode (bone 3's root motion walks the armature root, compared with `pose --mode baked`).
//! Blender keeps our joint names, so import-gltf matches them by name (Blender writes no
//! extras here). Comparisons are at Blender's whole frames, `frame / scene fps` seconds, which
//! are the imported ANIM's frames.
//!
//! One Blender run does every job. Without Blender the test says it did not run (and fails in
//! CI, see `test_support::clients`).
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use serde_json::Value;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use test_support::repo;

mod common;

use common::{ok, ok_json, ok_with_stderr, out_dir};

/// Blender's heads vs `retroanim pose` of the game-ready (version 2) result.
const TOLERANCE_V2: f64 = 1e-3;
/// `import-gltf --max-position-error` for the version 2 result. Blender samples a translation
/// for every bone, so every bone of a chain carries its own quantisation error and the errors
/// add up down the chain: with only the per-channel defaults (0.0005 per bone) the end of
/// v2_mf_smooth's six-bone chain lands 1.03e-3 from Blender's head. The model-space budget
/// makes the encoder tighten the channel budgets until every joint is within half the
/// tolerance.
const V2_POSITION_BUDGET: &str = "0.0005";
/// The same for a version 0 import (floats: only the import's own arithmetic differs).
const TOLERANCE_V0: f64 = 1e-4;
/// How far the edit must move the edited bone's head (the script adds 0.05 units to its
/// location by default).
const EDIT_MOVES_AT_LEAST: f64 = 0.02;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

struct Job {
    name: &'static str,
    anim: PathBuf,
    cinf: PathBuf,
    /// `pose --mode`; `engine` exports with `export-gltf --in-place`.
    mode: &'static str,
    /// `None`: the script's default (TEMPERANCE).
    heuristic: Option<&'static str>,
    /// Scene frame rate; `None`: the script reads our `fps` extras (30).
    fps: Option<u32>,
    bone: &'static str,
    ours: PathBuf,
    blender: PathBuf,
    report: PathBuf,
}

/// Bone id → model-space position per sample, from `retroanim pose`.
fn pose(anim: &Path, cinf: &Path, mode: &str, times: &[String]) -> HashMap<u64, Vec<[f64; 3]>> {
    let mut args = vec!["pose", s(anim), "--skeleton", s(cinf), "--mode", mode];
    for t in times {
        args.push("--time");
        args.push(t);
    }
    let posed = ok_json(&args);
    let mut out: HashMap<u64, Vec<[f64; 3]>> = HashMap::new();
    for sample in posed["samples"].as_array().unwrap() {
        for b in sample["bones"].as_array().unwrap() {
            let m = &b["model_translation"];
            out.entry(b["id"].as_u64().unwrap()).or_default().push([
                m[0].as_f64().unwrap(),
                m[1].as_f64().unwrap(),
                m[2].as_f64().unwrap(),
            ]);
        }
    }
    out
}

fn point(v: &Value) -> [f64; 3] {
    [
        v[0].as_f64().unwrap(),
        v[1].as_f64().unwrap(),
        v[2].as_f64().unwrap(),
    ]
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Imports Blender's file at `version`, verifies it and returns the ANIM's path and the notes
/// import-gltf printed.
fn import(job: &Job, dir: &Path, version: &str) -> (PathBuf, String) {
    let out = dir.join(format!("{}.v{version}.anim", job.name));
    let fps = job.fps.map(|f| f.to_string());
    let mut args = vec![
        "import-gltf",
        s(&job.blender),
        "--skeleton",
        s(&job.cinf),
        "-o",
        s(&out),
        "--version",
        version,
    ];
    if let Some(f) = &fps {
        args.extend(["--fps", f.as_str()]);
    }
    if version == "2" {
        args.extend(["--max-position-error", V2_POSITION_BUDGET]);
    }
    let (stdout, stderr) = ok_with_stderr(&args);
    // Every Blender bone matched a CINF bone by name, and every bone is driven.
    assert!(
        !stderr.contains("warning"),
        "{}: import-gltf warned:\n{stderr}",
        job.name
    );
    ok(&["verify", s(&out), "--skeleton", s(&job.cinf)]);
    (out, stdout)
}

#[test]
fn blender_edits_and_reexports_and_import_gltf_poses_like_blender() {
    let dir = out_dir("roundtrip");
    let r = repo();
    let vec = r.join("tests-data/vectors");
    let job = |name: &'static str,
               base: &str,
               mode: &'static str,
               heuristic: Option<&'static str>,
               fps: Option<u32>,
               bone: &'static str| Job {
        name,
        anim: vec.join(format!("{base}.anim")),
        cinf: vec.join(format!("{base}.cinf")),
        mode,
        heuristic,
        fps,
        bone,
        ours: dir.join(format!("{name}.ours.glb")),
        blender: dir.join(format!("{name}.blender.glb")),
        report: dir.join(format!("{name}.report.json")),
    };
    let jobs = [
        // Every frame keyed, engine mode, the importer's default heuristic; bone_5 has a chain
        // of three bones below it.
        job("smooth", "v2_mf_smooth", "engine", None, None, "bone_5"),
        // Named bones, bone 3 root motion (baked), a version 0 source.
        job(
            "bone_order",
            "v0_bone_order",
            "baked",
            Some("BLENDER"),
            None,
            "Spine",
        ),
        // Keys with gaps (Blender blends between them its own way and the exporter samples
        // every frame), at a 24 fps scene.
        job(
            "gaps",
            "v2_mf_gaps",
            "engine",
            Some("FORTUNE"),
            Some(24),
            "bone_7",
        ),
    ];
    for j in &jobs {
        let mut args = vec![
            "export-gltf",
            s(&j.anim),
            "--skeleton",
            s(&j.cinf),
            "-o",
            s(&j.ours),
        ];
        if j.mode == "engine" {
            args.push("--in-place");
        }
        ok(&args);
    }

    let Some(blender) = test_support::clients::blender("Blender round-trip check") else {
        return;
    };
    let script = r.join("tests/blender/roundtrip.py");
    let mut args: Vec<std::ffi::OsString> = Vec::new();
    for j in &jobs {
        args.extend([&j.ours, &j.blender, &j.report].map(|p| p.clone().into()));
        args.extend(["--bone".into(), j.bone.into()]);
        if let Some(h) = j.heuristic {
            args.extend(["--heuristic".into(), h.into()]);
        }
        if let Some(f) = j.fps {
            args.extend(["--fps".into(), f.to_string().into()]);
        }
    }
    test_support::clients::run_blender(&blender, &script, &args);

    let mut summary = Vec::new();
    let mut versions = String::new();
    for j in &jobs {
        let report: Value =
            serde_json::from_str(&std::fs::read_to_string(&j.report).unwrap()).unwrap();
        assert_eq!(
            report["heuristic"],
            j.heuristic.unwrap_or("TEMPERANCE"),
            "{}",
            j.name
        );
        versions = format!(
            "Blender {} (glTF add-on {})",
            report["blender"].as_str().unwrap_or("?"),
            report["gltf_addon"].as_str().unwrap_or("?")
        );
        let fps = report["fps"].as_u64().unwrap();
        assert_eq!(fps, u64::from(j.fps.unwrap_or(30)), "{}: scene fps", j.name);
        let frames: Vec<u64> = report["frames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_u64().unwrap())
            .collect();
        // Blender's whole frames as pose times (what the imported ANIM's frames are).
        let times: Vec<String> = frames
            .iter()
            .map(|&f| ((f as f64) / (fps as f64)) as f32)
            .map(|t| t.to_string())
            .collect();
        // The original's last key lands on Blender's last frame: nothing was cut off.
        let ours = gltf::Gltf::open(&j.ours).unwrap();
        let end = ours
            .animations()
            .next()
            .unwrap()
            .channels()
            .filter_map(|c| c.sampler().input().max())
            .filter_map(|m| m.as_array()?.first()?.as_f64())
            .fold(0.0f64, f64::max);
        assert_eq!(
            *frames.last().unwrap(),
            (end * fps as f64).round() as u64,
            "{}",
            j.name
        );

        // Blender keeps our joint names: the report's bones are exactly our joints.
        let id_of: HashMap<String, u64> = ours
            .nodes()
            .filter_map(|n| {
                let ex: Value = serde_json::from_str(n.extras().as_ref()?.get()).ok()?;
                Some((n.name()?.to_string(), ex["bone_id"].as_u64()?))
            })
            .collect();
        let bones = report["bones"].as_object().unwrap();
        let names: HashSet<&String> = bones.keys().collect();
        assert_eq!(
            names,
            id_of.keys().collect::<HashSet<_>>(),
            "{}: bone names",
            j.name
        );

        // What Blender wrote: one animation, sampled at every frame, and (for the heuristics
        // that turn bones) joints with rest rotations, so the general import path is used.
        let theirs = gltf::Gltf::open(&j.blender).unwrap();
        assert_eq!(theirs.animations().count(), 1, "{}", j.name);
        let turned = theirs.nodes().any(|n| {
            let (_, q, _) = n.transform().decomposed();
            id_of.contains_key(n.name().unwrap_or("")) && q[3].abs() < 0.99
        });
        if j.heuristic != Some("BLENDER") {
            assert!(turned, "{}: expected joints with rest rotations", j.name);
        }

        let edit = &report["edit"];
        assert_eq!(edit["bone"], j.bone, "{}", j.name);
        let edit_frame = edit["frame"].as_u64().unwrap() as usize;
        let edited_id = id_of[j.bone];
        let original = pose(&j.anim, &j.cinf, j.mode, &times);

        for (version, tolerance) in [("2", TOLERANCE_V2), ("0", TOLERANCE_V0)] {
            let (anim, notes) = import(j, &dir, version);
            if turned {
                assert!(
                    notes.contains("joints have their own rest pose"),
                    "{}: {notes}",
                    j.name
                );
            }
            let got = pose(&anim, &j.cinf, j.mode, &times);
            let mut worst = (0.0f64, String::new());
            let mut compared = 0usize;
            for (name, heads) in bones {
                let id = id_of[name];
                let posed = &got[&id];
                assert_eq!(posed.len(), frames.len(), "{} {name}", j.name);
                for (k, head) in heads.as_array().unwrap().iter().enumerate() {
                    let e = dist(point(head), posed[k]);
                    assert!(
                        e <= tolerance,
                        "{} v{version} frame {} bone {name}: Blender {head} vs pose {:?} ({e:.2e})",
                        j.name,
                        frames[k],
                        posed[k]
                    );
                    if e > worst.0 {
                        worst = (e, format!("{name} at frame {}", frames[k]));
                    }
                    compared += 1;
                }
            }
            assert!(compared >= 40, "{}: {compared} heads compared", j.name);
            // The edit came through: the edited bone sits elsewhere than in the original at
            // the edit frame, and frame 0 (far from it) is the original's.
            let moved = dist(
                got[&edited_id][edit_frame],
                original[&edited_id][edit_frame],
            );
            assert!(
                moved > EDIT_MOVES_AT_LEAST,
                "{} v{version}: the edited bone moved only {moved}",
                j.name
            );
            for (id, p) in &got {
                let d = dist(p[0], original[id][0]);
                assert!(
                    d <= tolerance,
                    "{} v{version}: bone {id} at frame 0 moved {d} from the original",
                    j.name
                );
            }
            summary.push(format!(
                "{} ({}, {} fps, v{version}): {compared} heads, largest difference {:.2e} ({})",
                j.name,
                report["heuristic"].as_str().unwrap(),
                fps,
                worst.0,
                worst.1
            ));
        }

        // Blender itself saw the edit: the edited bone's head and its children's moved.
        let before = report["original_bones"].as_object().unwrap();
        let shift = |name: &str| {
            dist(
                point(&bones[name][edit_frame]),
                point(&before[name][edit_frame]),
            )
        };
        assert!(shift(j.bone) > EDIT_MOVES_AT_LEAST, "{}", j.name);
        assert!(
            id_of
                .keys()
                .filter(|n| n.as_str() != j.bone)
                .any(|n| shift(n) > EDIT_MOVES_AT_LEAST),
            "{}: no other bone followed the edit",
            j.name
        );
        // Root motion went through Blender too (baked mode walks bone 3).
        if j.mode == "baked" {
            let root = id_of.iter().find(|(_, &id)| id == 3).unwrap().0;
            let heads = bones[root].as_array().unwrap();
            let travel = dist(point(&heads[0]), point(heads.last().unwrap()));
            assert!(travel > 1e-3, "{}: bone 3 travelled {travel}", j.name);
        }
    }
    eprintln!("{versions}:\n  {}", summary.join("\n  "));
}
