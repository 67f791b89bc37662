//! Runs the `retroanim` binary the way a user does.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

mod common;

use common::{chars, data, error_line, failing_report, ok, ok_json, out_dir, run, text_of};
use test_support::manifest_cases;

#[test]
fn dump_prints_the_vector_json_in_both_modes() {
    let mut checked = 0;
    for c in manifest_cases("vectors") {
        if matches!(c["kind"].as_str(), Some("malformed") | Some("cinf")) {
            continue;
        }
        let input = data(c["files"]["input"].as_str().unwrap());
        for mode in ["engine", "precise"] {
            let out = ok(&["dump", input.to_str().unwrap(), "--decode", mode]);
            let want = text_of(&data(c["files"][mode].as_str().unwrap()));
            assert_eq!(out, want, "{} {mode}", c["name"]);
            checked += 1;
        }
    }
    assert_eq!(checked, 24);
}

#[test]
fn dump_defaults_to_engine() {
    let a = ok(&["dump", data("v2_mf_smooth.anim").to_str().unwrap()]);
    assert_eq!(a, text_of(&data("v2_mf_smooth.engine.json")));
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
    ok(&[
        "verify",
        data("v2_spec_example.anim").to_str().unwrap(),
        data("v2_mf_smooth.anim").to_str().unwrap(),
        data("v0_small.anim").to_str().unwrap(),
    ]);
    let text = failing_report(&[
        "verify",
        data("v0_untranslated_first.anim").to_str().unwrap(),
        data("v2_spec_example.anim").to_str().unwrap(),
    ]);
    assert!(
        text.contains("v0_untranslated_first.anim: error [root-motion] at 0x"),
        "{text}"
    );
    assert!(text.contains("v2_spec_example.anim: ok"), "{text}");
}

#[test]
fn pose_command_matches_the_pose_vectors() {
    for name in ["v2_spec_example", "v2_mf_gaps", "v0_bone_order"] {
        let expected: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(data(&format!("{name}.pose.json"))).unwrap(),
        )
        .unwrap();
        let mut args = vec![
            "pose".to_string(),
            data(&format!("{name}.anim")).to_str().unwrap().to_string(),
            "--skeleton".into(),
            data(&format!("{name}.cinf")).to_str().unwrap().to_string(),
        ];
        for t in expected["times"].as_array().unwrap() {
            args.push("--time".into());
            args.push(t.to_string());
        }
        let got = ok_json(&args);
        assert_eq!(got["cinf"], expected["cinf"]);
        assert_eq!(got["model_space"], expected["model_space"]);
        assert_eq!(got["times"], expected["times"]);
        let (gs, ws) = (
            got["samples"].as_array().unwrap(),
            expected["samples"].as_array().unwrap(),
        );
        assert_eq!(gs.len(), ws.len());
        for (g, w) in gs.iter().zip(ws) {
            let (gb, wb) = (
                g["bones"].as_array().unwrap(),
                w["bones"].as_array().unwrap(),
            );
            assert_eq!(gb.len(), wb.len());
            for (g, w) in gb.iter().zip(wb) {
                assert_eq!(g["id"], w["id"]);
                for key in [
                    "rotation",
                    "translation",
                    "model_rotation",
                    "model_translation",
                ] {
                    if w[key].is_null() {
                        assert!(g[key].is_null(), "{name} {key}");
                        continue;
                    }
                    for (a, b) in g[key]
                        .as_array()
                        .unwrap()
                        .iter()
                        .zip(w[key].as_array().unwrap())
                    {
                        let d = (a.as_f64().unwrap() - b.as_f64().unwrap()).abs();
                        assert!(d <= 1e-6, "{name} {key}: {a} vs {b}");
                    }
                }
            }
        }
    }
}

#[test]
fn pose_every_frame_and_baked_mode() {
    let got = ok_json(&[
        "pose",
        data("v2_spec_example.anim").to_str().unwrap(),
        "--skeleton",
        data("v2_spec_example.cinf").to_str().unwrap(),
        "--every-frame",
        "--mode",
        "baked",
    ]);
    // Frames 0..=3 of a 4-slot bitmap.
    assert_eq!(got["samples"].as_array().unwrap().len(), 4);
    assert_eq!(got["model_space"], "baked (bone 3 posed)");
    // Baked: bone 3's translation (0, 0.03, 0) at the last frame moves the root.
    let last = &got["samples"][3]["bones"][0];
    assert_eq!(last["id"], 3);
    let y = last["model_translation"][1].as_f64().unwrap();
    assert!((y - 0.03).abs() < 1e-6, "{y}");
    let none = error_line(&["pose", data("v2_spec_example.anim").to_str().unwrap()]);
    assert!(none.contains("--time"), "{none}");
}

#[test]
fn cinf_and_evnt_are_detected_by_content() {
    let dir = out_dir("detect");
    let copy = dir.join("skeleton.bin");
    std::fs::copy(data("cinf_named.cinf"), &copy).unwrap();
    let out = ok(&["dump", copy.to_str().unwrap()]);
    assert_eq!(out, text_of(&data("cinf_named.cinf.json")));
    let info = ok(&["info", copy.to_str().unwrap()]);
    assert!(info.contains("CINF skeleton, 384 bytes, 8 bones"), "{info}");
    let forced = error_line(&["info", "--type", "anim", copy.to_str().unwrap()]);
    assert!(forced.contains("CINF"), "{forced}");
    // Every format's extension names it, in either case.
    for ty in ["cinf", "CINF"] {
        let typed = ok(&["dump", "--type", ty, copy.to_str().unwrap()]);
        assert_eq!(typed, out, "--type {ty}");
    }
}

#[test]
fn dump_edit_encode_verify() {
    let dir = out_dir("encode");
    let json = dir.join("in.json");
    let text = ok(&["dump", data("v2_mf_gaps.anim").to_str().unwrap()]);
    std::fs::write(&json, text).unwrap();
    let anim = dir.join("out.anim");
    let enc = ok(&[
        "encode",
        json.to_str().unwrap(),
        "-o",
        anim.to_str().unwrap(),
        "--skeleton",
        data("v2_mf_gaps.cinf").to_str().unwrap(),
        "--json",
    ]);
    let report: serde_json::Value = serde_json::from_str(&enc).unwrap();
    assert!(report["max_rotation_error_deg"].as_f64().unwrap() <= 0.05);
    assert!(report["max_translation_error"].as_f64().unwrap() <= 0.0005);
    assert!(report["max_model_position_error"].as_f64().is_some());
    assert_eq!(
        report["bytes"].as_u64().unwrap(),
        std::fs::metadata(&anim).unwrap().len()
    );
    ok(&["verify", anim.to_str().unwrap()]);
    assert_eq!(report["vector_norm"], "euclidean");
    // Translations measured per component: within the budget by that measure, no larger here.
    let per = dir.join("per_component.anim");
    let enc = ok(&[
        "encode",
        json.to_str().unwrap(),
        "-o",
        per.to_str().unwrap(),
        "--vector-norm",
        "component",
        "--json",
    ]);
    let per_report: serde_json::Value = serde_json::from_str(&enc).unwrap();
    assert_eq!(per_report["vector_norm"], "component");
    assert!(per_report["max_translation_error"].as_f64().unwrap() <= 0.0005);
    assert!(per_report["bytes"].as_u64().unwrap() <= report["bytes"].as_u64().unwrap());
    ok(&["verify", per.to_str().unwrap()]);
    // Version 0 as well.
    let v0 = dir.join("out0.anim");
    ok(&[
        "encode",
        json.to_str().unwrap(),
        "-o",
        v0.to_str().unwrap(),
        "--version",
        "0",
    ]);
    ok(&["verify", v0.to_str().unwrap()]);
}

#[test]
fn recompress_refuses_to_overwrite_its_input_and_bad_input_writes_nothing() {
    let dir = out_dir("recompress");
    let input = dir.join("a.anim");
    std::fs::copy(data("v2_mf_smooth.anim"), &input).unwrap();
    let before = std::fs::read(&input).unwrap();
    let r = error_line(&[
        "recompress",
        input.to_str().unwrap(),
        "-o",
        input.to_str().unwrap(),
    ]);
    assert!(r.contains("--force"), "{r}");
    assert_eq!(std::fs::read(&input).unwrap(), before);
    ok(&[
        "recompress",
        input.to_str().unwrap(),
        "-o",
        input.to_str().unwrap(),
        "--force",
    ]);
    assert_ne!(std::fs::read(&input).unwrap(), before);

    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"duration": 1, "interval": 0.0333, "frames": [0, 1], "bones": [{"id": 3, "rotation": [[1,0,0,0]], "translation": null}]}"#).unwrap();
    let out = dir.join("never.anim");
    error_line(&["encode", bad.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(!out.exists());
    // Nothing but the inputs is left in the directory (no temporary files either).
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn pak_list_json_matches_the_vector_listing() {
    for name in ["characters", "pak_spec_minimal"] {
        let got = ok_json(&[
            "pak",
            "list",
            "--json",
            chars(&format!("{name}.pak")).to_str().unwrap(),
        ]);
        let want: serde_json::Value =
            serde_json::from_str(&text_of(&chars(&format!("{name}.pak.json")))).unwrap();
        for key in ["header", "names", "resources"] {
            assert_eq!(got[key], want[key], "{name} {key}");
        }
        ok(&[
            "pak",
            "list",
            chars(&format!("{name}.pak")).to_str().unwrap(),
        ]);
    }
}

#[test]
fn pak_extract_gives_the_loose_files_and_replace_round_trips() {
    let dir = out_dir("pak");
    ok(&[
        "pak",
        "extract",
        chars("characters.pak").to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "-q",
    ]);
    let want: serde_json::Value =
        serde_json::from_str(&text_of(&chars("characters.pak.json"))).unwrap();
    let listing: serde_json::Value =
        serde_json::from_str(&text_of(&dir.join("listing.json"))).unwrap();
    let files = want["files"].as_array().unwrap();
    assert_eq!(files.len(), 11);
    for f in files {
        let id = f["id"].as_u64().unwrap();
        let ty = f["type"].as_str().unwrap();
        let extracted = dir.join(format!("{id:08X}.{ty}"));
        assert_eq!(
            std::fs::read(&extracted).unwrap(),
            std::fs::read(chars(f["file"].as_str().unwrap())).unwrap(),
            "{ty} {id:08X}"
        );
        assert!(listing["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|l| l["id"] == f["id"]));
    }
    // --type filters.
    let only = out_dir("pak-only");
    ok(&[
        "pak",
        "extract",
        chars("characters.pak").to_str().unwrap(),
        "-o",
        only.to_str().unwrap(),
        "--type",
        "anim,CINF",
    ]);
    assert_eq!(std::fs::read_dir(&only).unwrap().count(), 4 + 2 + 1);

    // Replace an ANIM, then extract it again: the new file comes back exactly.
    let newpak = dir.join("new.pak");
    let replacement = data("v2_mf_gaps.anim");
    ok(&[
        "pak",
        "replace",
        chars("characters.pak").to_str().unwrap(),
        "0xA1E00002",
        replacement.to_str().unwrap(),
        "-o",
        newpak.to_str().unwrap(),
    ]);
    let again = out_dir("pak-again");
    ok(&[
        "pak",
        "extract",
        newpak.to_str().unwrap(),
        "-o",
        again.to_str().unwrap(),
    ]);
    assert_eq!(
        std::fs::read(again.join("A1E00002.ANIM")).unwrap(),
        std::fs::read(&replacement).unwrap()
    );
    // The other resources are untouched.
    assert_eq!(
        std::fs::read(again.join("A1E00003.ANIM")).unwrap(),
        std::fs::read(chars("drone_hover.anim")).unwrap()
    );
    // A file that is not an ANIM is refused for an ANIM slot, and nothing is written.
    let refused = dir.join("refused.pak");
    error_line(&[
        "pak",
        "replace",
        chars("characters.pak").to_str().unwrap(),
        "A1E00002",
        chars("humanoid.cinf").to_str().unwrap(),
        "-o",
        refused.to_str().unwrap(),
    ]);
    assert!(!refused.exists());
}

#[test]
fn bad_paks_fail_with_one_line() {
    for name in ["bad_pak_truncated.pak", "bad_pak_huge_count.pak"] {
        let err = error_line(&["pak", "list", chars(name).to_str().unwrap()]);
        assert!(err.contains(name), "{err}");
    }
}

#[test]
fn stats_over_a_pak() {
    let s = ok_json(&["stats", "--json", chars("characters.pak").to_str().unwrap()]);
    assert_eq!(s["anims"], 4);
    assert_eq!(s["by_version"]["0"], 2);
    assert_eq!(s["by_version"]["2"], 2);
    assert_eq!(s["scratch_rules"]["Need+12 (RDS)"], 1);
    assert_eq!(s["scratch_rules"]["Need+4 (metaforce)"], 1);
}

#[test]
fn stats_name_a_loose_file_that_does_not_parse_and_fail() {
    let (good, bad) = (data("v2_spec_example.anim"), data("bad_v0_truncated.anim"));
    let out = run(&[
        "stats",
        "--json",
        good.to_str().unwrap(),
        bad.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!("retroanim: {}: ", bad.display())) && err.contains("at byte 0x"),
        "{err}"
    );
    // The good one is still counted, the bad one as unreadable.
    let st: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (st["anims"].as_u64(), st["unreadable"].as_u64()),
        (Some(1), Some(1))
    );
}

#[test]
fn character_formats_dump_to_their_vectors_and_verify() {
    for (file, json) in [
        ("humanoid.cmdl", "humanoid.cmdl.json"),
        ("drone.cmdl", "drone.cmdl.json"),
        ("cmdl_spec_minimal.cmdl", "cmdl_spec_minimal.cmdl.json"),
        ("humanoid.cskr", "humanoid.cskr.json"),
        ("drone.cskr", "drone.cskr.json"),
        ("cskr_small.cskr", "cskr_small.cskr.json"),
        ("characters.ancs", "characters.ancs.json"),
        ("ancs_spec_minimal.ancs", "ancs_spec_minimal.ancs.json"),
    ] {
        let out = ok(&["dump", chars(file).to_str().unwrap()]);
        assert_eq!(out, text_of(&chars(json)), "{file}");
        ok(&["info", chars(file).to_str().unwrap()]);
    }
    ok(&[
        "verify",
        chars("humanoid.cskr").to_str().unwrap(),
        chars("humanoid.cmdl").to_str().unwrap(),
        chars("characters.ancs").to_str().unwrap(),
        chars("pak_spec_minimal.pak").to_str().unwrap(),
        "--skeleton",
        chars("humanoid.cinf").to_str().unwrap(),
    ]);
    // A PAK is checked resource by resource: the humanoid's walk (v0_bone_order) has keys in
    // opposite hemispheres, reported at its table entry with its id and inner offset.
    let text = failing_report(&["verify", chars("characters.pak").to_str().unwrap()]);
    assert!(
        text.contains("error [hemisphere] at 0xBB: ANIM 0xA1E00001 at its byte 0xB0"),
        "{text}"
    );
    assert_eq!(text.lines().count(), 3, "{text}");
    // The drone's skin names bones the humanoid skeleton lacks.
    let v = failing_report(&[
        "verify",
        chars("drone.cskr").to_str().unwrap(),
        "--skeleton",
        chars("humanoid.cinf").to_str().unwrap(),
    ]);
    assert!(v.contains("error [bone-missing] at 0x"), "{v}");
    let text = ok(&["info", chars("characters.ancs").to_str().unwrap()]);
    assert!(
        text.contains("\"Humanoid\"") && text.contains("WalkWave") && text.contains("Blend"),
        "{text}"
    );
}

fn decoded(path: &std::path::Path) -> retro_anim::Animation {
    retro_anim::Anim::parse(&std::fs::read(path).unwrap(), retro_anim::Game::Mp1)
        .unwrap()
        .decode(retro_anim::DecodeMode::Engine)
        .unwrap()
}

#[test]
fn export_then_import_reproduces_the_keys() {
    let dir = out_dir("gltf-roundtrip");
    for (name, version) in [
        ("v0_bone_order", "0"),
        ("v0_small", "0"),
        ("v2_mf_smooth", "2"),
        ("v2_mf_gaps", "2"),
        ("v2_spec_example", "2"),
    ] {
        let glb = dir.join(format!("{name}.glb"));
        let back = dir.join(format!("{name}.anim"));
        let cinf = data(&format!("{name}.cinf"));
        ok(&[
            "export-gltf",
            data(&format!("{name}.anim")).to_str().unwrap(),
            "--skeleton",
            cinf.to_str().unwrap(),
            "-o",
            glb.to_str().unwrap(),
        ]);
        ok(&[
            "import-gltf",
            glb.to_str().unwrap(),
            "--skeleton",
            cinf.to_str().unwrap(),
            "-o",
            back.to_str().unwrap(),
            "--version",
            version,
        ]);
        // Game-safe: the rewritten file verifies against its skeleton.
        ok(&[
            "verify",
            back.to_str().unwrap(),
            "--skeleton",
            cinf.to_str().unwrap(),
        ]);
        let original = decoded(&data(&format!("{name}.anim")));
        let again = decoded(&back);
        let skeleton =
            retro_anim::cinf::Cinf::parse(&std::fs::read(&cinf).unwrap(), retro_anim::Game::Mp1)
                .unwrap();
        for c in &original.channels {
            if skeleton.bone(c.bone_id).is_none() {
                continue; // bones the skeleton lacks cannot travel through glTF
            }
            let b = again
                .channel(c.bone_id)
                .unwrap_or_else(|| panic!("{name}: bone {}", c.bone_id));
            for (k, &f) in original.frames.iter().enumerate() {
                let t = f as f32 * original.interval;
                let s = retro_anim::sample::sample(
                    &again,
                    t,
                    retro_anim::sample::Interpolation::Engine,
                );
                let s = s.iter().find(|s| s.bone_id == c.bone_id).unwrap();
                if version == "0" {
                    // Version 0 stores floats: the same keys come back (up to the sign of q).
                    let q = b.rotations[k];
                    assert!(
                        q == c.rotations[k] || q.map(|v| -v) == c.rotations[k],
                        "{name} bone {} key {k}: {q:?} vs {:?}",
                        c.bone_id,
                        c.rotations[k]
                    );
                    if let Some(tr) = &c.translations {
                        assert_eq!(b.translations.as_ref().unwrap()[k], tr[k], "{name}");
                    }
                } else {
                    let err = retro_anim::encode::rotation_error_deg(s.rotation, c.rotations[k]);
                    assert!(err <= 0.05, "{name} bone {} frame {f}: {err}°", c.bone_id);
                    if let Some(tr) = &c.translations {
                        let p = s.translation.unwrap();
                        let d = ((p[0] - tr[k][0]).powi(2)
                            + (p[1] - tr[k][1]).powi(2)
                            + (p[2] - tr[k][2]).powi(2))
                        .sqrt();
                        assert!(d <= 0.0005, "{name} bone {} frame {f}: {d}", c.bone_id);
                    }
                }
            }
        }
    }
}

#[test]
fn encode_takes_a_gltf_animation() {
    let dir = out_dir("encode-gltf");
    let glb = dir.join("a.glb");
    let cinf = data("v2_mf_smooth.cinf");
    ok(&[
        "export-gltf",
        data("v2_mf_smooth.anim").to_str().unwrap(),
        "--skeleton",
        cinf.to_str().unwrap(),
        "-o",
        glb.to_str().unwrap(),
    ]);
    let out = dir.join("a.anim");
    let no_skeleton = error_line(&["encode", glb.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(no_skeleton.contains("--skeleton"), "{no_skeleton}");
    ok(&[
        "encode",
        glb.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--skeleton",
        cinf.to_str().unwrap(),
    ]);
    ok(&["verify", out.to_str().unwrap()]);
}

#[test]
fn evnt_files_dump_info_and_verify() {
    use retro_anim::evnt::{BoolPoi, Evnt, PoiBase};
    let dir = out_dir("evnt");
    let e = Evnt {
        version: 2,
        bool_pois: vec![BoolPoi {
            base: PoiBase {
                name: b"Loop".to_vec(),
                time: retro_anim::CharAnimTime::from_seconds(0.5),
                ..PoiBase::default()
            },
            value: 1,
        }],
        ..Evnt::default()
    };
    let path = dir.join("events.evnt");
    std::fs::write(&path, e.write()).unwrap();
    assert_eq!(ok(&["dump", path.to_str().unwrap()]), e.to_json());
    let text = ok(&["info", path.to_str().unwrap()]);
    assert!(
        text.contains("EVNT version 2") && text.contains("Loop"),
        "{text}"
    );
    ok(&["verify", path.to_str().unwrap()]);
}

#[test]
fn info_json_prints_the_dump_form() {
    let out = ok(&["info", "--json", chars("drone.cmdl").to_str().unwrap()]);
    assert_eq!(out, text_of(&chars("drone.cmdl.json")));
}

#[test]
fn import_gltf_bad_input_writes_nothing() {
    let dir = out_dir("import-bad");
    let cinf = data("v2_mf_smooth.cinf");
    let out = dir.join("never.anim");
    let cases = [
        (
            "no_animation.gltf",
            r#"{"asset": {"version": "2.0"}, "nodes": [{"name": "bone_3"}]}"#,
            "no animation",
        ),
        ("not_gltf.gltf", "hello", "glTF"),
    ];
    for (name, text, why) in cases {
        let f = dir.join(name);
        std::fs::write(&f, text).unwrap();
        let err = error_line(&[
            "import-gltf",
            f.to_str().unwrap(),
            "--skeleton",
            cinf.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(err.contains(why), "{name}: {err}");
        assert!(!out.exists(), "{name} wrote a file");
    }
}

#[test]
fn info_on_a_file_it_cannot_decode_prints_what_it_read_and_fails() {
    // Key a frame more than the first channel's count allows: the header reads, the keys do not.
    let mut bytes = std::fs::read(data("v2_spec_example.anim")).unwrap();
    let bitmap = 0x34;
    bytes[bitmap + 3] |= 0x04; // frame 2
    let dir = out_dir("info-undecodable");
    let f = dir.join("extra_key.anim");
    std::fs::write(&f, &bytes).unwrap();
    let text = failing_report(&["info", f.to_str().unwrap()]);
    assert!(text.contains("ANIM version 2"), "{text}");
    assert!(text.contains("cannot decode"), "{text}");
}

#[test]
fn a_file_of_another_format_is_named_for_what_it_is() {
    let cinf = data("v2_spec_example.cinf");
    for args in [
        vec!["pose", cinf.to_str().unwrap(), "--time", "0"],
        vec!["dump", "--type", "anim", cinf.to_str().unwrap()],
        vec!["info", "--type", "anim", cinf.to_str().unwrap()],
        vec!["stats", "-q", cinf.to_str().unwrap()],
    ] {
        let err = error_line(&args);
        assert!(
            err.contains("this is a CINF skeleton, not an ANIM animation"),
            "{err}"
        );
        // The cause is quoted once, not again after the message that quotes it.
        assert_eq!(err.matches("unknown ANIM version").count(), 1, "{err}");
    }
    // And an animation given as the skeleton.
    let anim = data("v2_spec_example.anim");
    let err = error_line(&[
        "pose",
        anim.to_str().unwrap(),
        "--skeleton",
        anim.to_str().unwrap(),
        "--time",
        "0",
    ]);
    assert!(
        err.contains("this is an ANIM animation, not a CINF skeleton"),
        "{err}"
    );
    // Game files given to `encode`, which takes the JSON that `dump` prints (or a glTF).
    let out = out_dir("another-format").join("out.anim");
    let err = error_line(&[
        "encode",
        anim.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        err.contains("this is an ANIM animation") && err.contains("retroanim recompress"),
        "{err}"
    );
    let err = error_line(&[
        "encode",
        cinf.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        err.contains("this is a CINF skeleton, not the JSON"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn pose_refuses_a_time_that_is_not_a_number() {
    let (anim, cinf) = (data("v2_spec_example.anim"), data("v2_spec_example.cinf"));
    for t in ["NaN", "inf"] {
        let err = error_line(&[
            "pose",
            anim.to_str().unwrap(),
            "--skeleton",
            cinf.to_str().unwrap(),
            "--time",
            t,
        ]);
        assert!(err.contains("is not a finite number of seconds"), "{err}");
    }
    let err = error_line(&["pose", anim.to_str().unwrap()]);
    assert!(
        err.contains("give at least one --time or --every-frame"),
        "{err}"
    );
}

/// Posing or previewing on a skeleton without some animated bones works, and warns once per
/// bone, naming it (export-gltf does the same).
#[test]
fn pose_and_preview_warn_of_bones_the_skeleton_lacks() {
    let (walk, small) = (data("v2_mf_smooth.anim"), data("v2_spec_example.cinf"));
    let (w, s) = (walk.to_str().unwrap(), small.to_str().unwrap());
    let gif = out_dir("missing-bones").join("walk.gif");
    let runs = [
        vec!["pose", w, "--skeleton", s, "--time", "0"],
        vec!["preview", w, "--skeleton", s, "-o", gif.to_str().unwrap()],
    ];
    for args in runs {
        let (_, err) = common::ok_with_stderr(&args);
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 5, "{}: {err}", args[0]);
        for (line, bone) in lines.iter().zip(6..=10) {
            let want = format!("retroanim: warning: {w}: bone {bone} is animated but the skeleton");
            assert!(line.starts_with(&want), "{}: {line}", args[0]);
        }
    }
    let own = data("v2_mf_smooth.cinf");
    let (_, err) = common::ok_with_stderr(&[
        "pose",
        w,
        "--skeleton",
        own.to_str().unwrap(),
        "--time",
        "0",
    ]);
    assert_eq!(err, "");
}

#[test]
fn usage_errors_exit_2_and_help_exits_0() {
    let out = run(&["encode", "x.json", "-o", "y.anim", "--version", "1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--version"));
    let out = run(&["--help"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).contains("Exit status"));
    let out = run(&["info", "--game", "mp3", "x.anim"]);
    assert_eq!(out.status.code(), Some(2));
    // A resource type is four characters; a shorter one is not ignored (that extracted all).
    let pak = chars("characters.pak");
    let dir = out_dir("bad-type");
    let out = run(&[
        "pak",
        "extract",
        pak.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--type",
        "ANIM,FOO",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("\"FOO\" is not four characters"));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    // So is a resource id that is not one (or does not fit 32 bits).
    let anim = data("v2_spec_example.anim");
    let new = dir.join("new.pak");
    for id in ["0xZZ", "99999999999"] {
        let p = pak.to_str().unwrap();
        let replace = [
            "pak",
            "replace",
            p,
            id,
            anim.to_str().unwrap(),
            "-o",
            new.to_str().unwrap(),
        ];
        let out = run(&replace);
        assert_eq!(out.status.code(), Some(2), "{id}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("\"{id}\" is not a resource id")),
            "{err}"
        );
    }
    assert!(!new.exists());
}

#[test]
fn export_gltf_overwrites_an_input_only_with_force() {
    // An animation saved under a .glb name, exported onto itself.
    let dir = out_dir("export-force");
    let glb = dir.join("walk.glb");
    let original = std::fs::read(data("v2_spec_example.anim")).unwrap();
    std::fs::write(&glb, &original).unwrap();
    let cinf = data("v2_spec_example.cinf");
    let args = [
        "export-gltf",
        glb.to_str().unwrap(),
        "--skeleton",
        cinf.to_str().unwrap(),
        "-o",
        glb.to_str().unwrap(),
    ];
    let err = error_line(&args);
    assert!(err.contains("refusing to overwrite an input"), "{err}");
    assert_eq!(std::fs::read(&glb).unwrap(), original);
    let mut forced_args = args.to_vec();
    forced_args.push("--force");
    ok(&forced_args);
    assert_eq!(&std::fs::read(&glb).unwrap()[..4], b"glTF");
}

/// Each command that writes a file prints lines about it, headed by its name, and one whose folder does not
/// exist fails naming the output asked for (not only the temporary file beside it).
#[test]
fn writing_commands_print_whole_lines_and_name_an_output_they_cannot_create() {
    let dir = out_dir("writing_commands");
    let (anim, cinf) = (data("v2_mf_smooth.anim"), data("v2_mf_smooth.cinf"));
    let json = dir.join("walk.json");
    std::fs::write(&json, ok(&["dump", anim.to_str().unwrap()])).unwrap();
    let skel = cinf.to_str().unwrap();
    let commands: [(&str, Vec<&str>); 4] = [
        (
            "walk.glb",
            vec!["export-gltf", "--skeleton", skel, anim.to_str().unwrap()],
        ),
        ("walk.anim", vec!["encode", json.to_str().unwrap()]),
        ("again.anim", vec!["recompress", anim.to_str().unwrap()]),
        (
            "walk.gif",
            vec!["preview", "--skeleton", skel, anim.to_str().unwrap()],
        ),
    ];
    for (name, args) in commands {
        let out = dir.join(name);
        let mut with_out = args.clone();
        with_out.extend(["-o", out.to_str().unwrap()]);
        let printed = ok(&with_out);
        assert!(printed.ends_with('\n'), "{}: {printed:?}", args[0]);
        assert!(printed.starts_with(out.to_str().unwrap()), "{printed}");
        assert!(out.is_file());
        let missing = dir.join("no such folder").join(name);
        let mut with_missing = args.clone();
        with_missing.extend(["-o", missing.to_str().unwrap()]);
        let err = error_line(&with_missing);
        assert!(
            err.starts_with(&format!("retroanim: {}: cannot create", missing.display())),
            "{}: {err}",
            args[0]
        );
    }
}
