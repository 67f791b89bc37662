//! `pose` and `preview`: the pose vectors, every frame, bad times, bones the skeleton lacks.

use super::*;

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
        common::assert_pose_matches(
            &got,
            &expected,
            &[
                "rotation",
                "translation",
                "model_rotation",
                "model_translation",
            ],
            name,
        );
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
fn pose_with_a_model_lists_its_skinned_positions_like_the_skin_vectors() {
    for (set, clip) in [
        ("vectors-character", "humanoid_walk"),
        ("vectors-character", "humanoid_wave"),
        ("vectors-echoes-character", "warden_walk"),
    ] {
        let file = |name: &str| test_support::vector(set, name).display().to_string();
        let want = test_support::vector_json(set, &format!("{clip}.skin.json"));
        let name = |k: &str| want[k].as_str().unwrap().to_string();
        let mut args = vec![
            "pose".to_string(),
            file(&name("anim")),
            "--skeleton".into(),
            file(&name("cinf")),
            "--model".into(),
            file(&name("cmdl")),
            "--skin".into(),
            file(&name("cskr")),
        ];
        for t in want["times"].as_array().unwrap() {
            args.push("--time".into());
            args.push(t.to_string());
        }
        let got = ok_json(&args);
        let n = want["vertex_count"].as_u64().unwrap() as usize;
        let samples = got["samples"].as_array().unwrap();
        assert_eq!(samples.len(), want["times"].as_array().unwrap().len());
        for (s, w) in samples.iter().zip(want["vertices"].as_array().unwrap()) {
            let v = s["vertices"].as_array().unwrap();
            assert!(v.len() >= n, "{clip}");
            for (g, w) in v.iter().zip(w.as_array().unwrap()) {
                for k in 0..3 {
                    let d = (g[k].as_f64().unwrap() - w[k].as_f64().unwrap()).abs();
                    assert!(d <= 1e-5, "{clip}: {g} vs {w}");
                }
            }
        }
    }
    // A model needs its skin and a skeleton: a usage error otherwise.
    let walk = chars("humanoid_walk.anim");
    let cmdl = chars("humanoid.cmdl");
    let out = run(&[
        "pose".as_ref(),
        walk.as_os_str(),
        "--model".as_ref(),
        cmdl.as_os_str(),
        "--time".as_ref(),
        "0".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
}
