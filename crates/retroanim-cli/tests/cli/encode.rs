//! `encode`, `recompress`, `export-gltf` and `import-gltf`: round trips, and inputs never overwritten or half written.

use super::*;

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
