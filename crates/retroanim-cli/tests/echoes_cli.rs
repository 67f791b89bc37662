//! The Echoes vectors through the command line, the game told by the files themselves (no
//! `--game`): `dump` and `info --json` print each expected JSON form byte for byte, `pose`
//! gives the pose vectors, `pak list --json` the listings, `extract` the expected index with
//! the ANCS's event sets, and every malformed file is one error line naming the offset.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use serde_json::Value;
use test_support::{manifest_cases, validator, vector};

mod common;

use common::{error_line, ok, ok_json, out_dir, run};

const ANIMS: &str = "vectors-echoes";
const CHARS: &str = "vectors-echoes-character";

fn text(set: &str, name: &str) -> String {
    std::fs::read_to_string(vector(set, name)).unwrap()
}

fn path(set: &str, name: &str) -> String {
    vector(set, name).display().to_string()
}

#[test]
fn dump_and_info_json_print_every_expected_form_exactly() {
    let mut checked = 0;
    for set in [ANIMS, CHARS] {
        for c in manifest_cases(set) {
            let files = &c["files"];
            let Some(input) = files["input"].as_str() else {
                continue; // skin bindings and poses: checked below and in the library
            };
            let input = path(set, input);
            let mut forms: Vec<(Vec<&str>, &str)> = Vec::new();
            for (mode, key) in [("engine", "engine"), ("precise", "precise")] {
                if let Some(f) = files[key].as_str() {
                    forms.push((vec!["dump", "--decode", mode, &input], f));
                }
            }
            if let Some(f) = files["engine"].as_str() {
                forms.push((vec!["dump", &input], f));
                forms.push((vec!["info", "--json", &input], f));
            }
            let kind = c["kind"].as_str().unwrap();
            if let (Some(f), true) = (
                files["expected"].as_str(),
                matches!(kind, "cinf" | "cmdl" | "cskr"),
            ) {
                forms.push((vec!["dump", &input], f));
                forms.push((vec!["info", "--json", &input], f));
            }
            for (args, expected) in forms {
                let got = ok(&args);
                assert_eq!(got, text(set, expected), "{set}: {args:?}");
                checked += 1;
            }
        }
    }
    // 8 ANIMs × 4 forms, 2 CINFs, 4 CMDLs, 3 CSKRs × 2 forms.
    assert_eq!(checked, 8 * 4 + (2 + 4 + 3) * 2);
}

#[test]
fn ancs_dumps_hold_the_expected_parse_and_character_summary() {
    for name in ["characters", "ancs_spec_minimal"] {
        let got = ok_json(&["dump", &path(CHARS, &format!("{name}.ancs"))]);
        let want: Value = serde_json::from_str(&text(CHARS, &format!("{name}.ancs.json"))).unwrap();
        assert_eq!(got, want, "{name}");
    }
}

#[test]
fn pak_listings_match_the_vectors() {
    for name in ["characters", "pak_spec_minimal", "pak_lzo"] {
        let pak = path(CHARS, &format!("{name}.pak"));
        let got = ok_json(&["pak", "list", "--json", &pak]);
        let want: Value = serde_json::from_str(&text(CHARS, &format!("{name}.pak.json"))).unwrap();
        for key in ["header", "names", "resources"] {
            assert_eq!(got[key], want[key], "{name} {key}");
        }
    }
}

#[test]
fn pose_gives_the_mp2_pose_vectors() {
    let mut checked = 0;
    for c in manifest_cases(ANIMS) {
        let files = &c["files"];
        let (Some(pose), Some(cinf)) = (files["pose"].as_str(), files["cinf"].as_str()) else {
            continue;
        };
        let expected: Value = serde_json::from_str(&text(ANIMS, pose)).unwrap();
        let anim = path(ANIMS, files["input"].as_str().unwrap());
        let skeleton = path(ANIMS, cinf);
        let mut args = vec!["pose".to_string(), anim, "--skeleton".into(), skeleton];
        for t in expected["times"].as_array().unwrap() {
            args.push("--time".into());
            args.push(t.to_string());
        }
        let got = ok_json(&args);
        common::assert_pose_matches(
            &got,
            &expected,
            &["model_rotation", "model_translation"],
            pose,
        );
        checked += 1;
    }
    assert_eq!(checked, 5);
}

#[test]
fn malformed_files_are_one_error_line_with_the_offset() {
    let mut checked = 0;
    for set in [ANIMS, CHARS] {
        for c in manifest_cases(set) {
            if c["kind"] != "malformed" {
                continue;
            }
            let input = path(set, c["files"]["input"].as_str().unwrap());
            if c["format"] == "pak" {
                // The archive reads; the damaged resource fails when it is inflated, named by
                // type and id (the description gives the id), and the rest is extracted.
                let dir = out_dir(&format!("bad-{}", c["name"].as_str().unwrap()));
                let out = run(&["pak", "extract", &input, "-o", dir.to_str().unwrap(), "-q"]);
                assert_eq!(out.status.code(), Some(1), "{input}");
                let err = String::from_utf8_lossy(&out.stderr);
                let first = err.lines().next().unwrap();
                let description = c["description"].as_str().unwrap();
                let named = description
                    .split_once("resource 0x")
                    .map(|(_, rest)| rest[..8].to_ascii_uppercase());
                let resource = first
                    .split_once(": resource ")
                    .map(|(_, r)| &r[..15])
                    .unwrap_or_else(|| panic!("no resource named: {first}"));
                if let Some(id) = named {
                    assert!(resource.ends_with(&format!("0x{id}")), "{first}");
                }
                assert!(first.contains("at byte 0x"), "{first}");
                let written = std::fs::read_dir(&dir).unwrap().count();
                assert!(
                    written >= 4,
                    "the other resources are extracted ({written} files)"
                );
            } else {
                let err = error_line(&["info", &input]);
                assert!(err.contains("at byte 0x"), "{input}: {err}");
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 11);
}

#[test]
fn extract_gives_the_expected_index_with_event_sets_and_valid_glbs() {
    let dir = out_dir("extract");
    let out = dir.to_str().unwrap();
    ok(&["extract", &path(CHARS, "characters.pak"), "-o", out, "-q"]);
    let got: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("index.json")).unwrap()).unwrap();
    let want: Value = serde_json::from_str(&text(CHARS, "characters.pak.json")).unwrap();
    let (gc, wc) = (
        got["characters"].as_array().unwrap(),
        want["characters"].as_array().unwrap(),
    );
    assert_eq!(gc.len(), wc.len());
    for (g, w) in gc.iter().zip(wc) {
        for key in ["name", "skeleton", "model", "skin", "animations"] {
            assert_eq!(g[key], w[key], "{key}");
        }
        assert_eq!(g["mesh"], "model", "{}", g["name"]);
    }
    let (ga, wa) = (
        got["anims"].as_array().unwrap(),
        want["anims"].as_array().unwrap(),
    );
    assert_eq!(ga.len(), wa.len());
    for (g, w) in ga.iter().zip(wa) {
        for key in ["id", "format_version", "duration"] {
            assert_eq!(g[key], w[key], "{key}");
        }
    }
    assert_eq!(got["failures"], serde_json::json!([]));
    // The clips carry their meta-animation's event set (the Warden's walk: set 0).
    let walk = &gc[0]["clips"][0];
    assert_eq!(walk["name"], "Walk");
    let names: Vec<&str> = walk["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["Walk_loop", "Walk_sfx", "Walk_hit", "Walk_fx"]);
    validator::assert_valid(&[dir.join("Warden.glb"), dir.join("Mote.glb")], &[]);
}

#[test]
fn skeletons_that_break_an_mp2_rule_are_still_read_as_mp2() {
    // The character set's CINFs store 0xFFFFFFFF as the root's parent (not the sentinel 97):
    // they parse only as MP2, so they are read as MP2. The MP2 pose path poses bone 0 as the
    // root whatever its parent (§8.1, §9.3), so that is a warning, not an error.
    for name in ["warden.cinf", "mote.cinf"] {
        let p = path(CHARS, name);
        let dump = ok_json(&["dump", &p]);
        assert_eq!(dump["game"], "mp2", "{name}");
        assert_eq!(dump["bones"][0]["parent_id"], 0xFFFF_FFFFu32);
        assert_eq!(ok(&["verify", &p]), format!("{p}: ok\n"));
        let v = ok(&["verify", "-w", &p]);
        assert!(v.contains("warning [root-parent] at 0x8"), "{v}");
    }
    let out = ok(&[
        "verify",
        "--skeleton",
        &path(CHARS, "warden.cinf"),
        &path(CHARS, "warden_walk.anim"),
    ]);
    assert!(out.ends_with("warden_walk.anim: ok\n"), "{out}");
}

#[test]
fn a_skeleton_of_the_other_game_is_named_as_such() {
    let cases = [
        (
            path("vectors-echoes", "v2_scale.anim"),
            path("vectors", "v0_small.cinf"),
            "for Metroid Prime, not Metroid Prime 2: Echoes",
        ),
        (
            path("vectors", "v0_small.anim"),
            path("vectors-echoes", "v2_scale.cinf"),
            "for Metroid Prime 2: Echoes, not Metroid Prime",
        ),
    ];
    for (anim, cinf, says) in cases {
        let err = error_line(&["pose", &anim, "--skeleton", &cinf, "--time", "0"]);
        assert!(
            err.contains(&format!("this is a CINF skeleton {says} (read as ")),
            "{err}"
        );
        // The cause is quoted once, inside the parentheses.
        let cause = err.split("(read as ").nth(1).unwrap();
        assert!(
            err.ends_with(")\n") && err.matches(cause.trim_end_matches(")\n")).count() == 1,
            "{err}"
        );
    }
}
