//! `retroanim export-gltf` and `retroanim preview` as a user runs them: every exported file goes
//! through the Khronos validator; outputs are written atomically and never over an input.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use test_support::validator;

use retro_anim::evnt::{Evnt, Int32Poi, PoiBase};
use retro_anim::CharAnimTime;
use std::path::Path;
use validator::assert_valid;

mod common;

use common::{chars, data, error_line, ok, out_dir, run};

fn json_of(path: &Path) -> serde_json::Value {
    let g = gltf::Gltf::from_slice(&std::fs::read(path).unwrap()).unwrap();
    serde_json::to_value(g.document.into_json()).unwrap()
}

fn no_temp_files(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.contains(".tmp-"), "left behind: {n}");
    }
}

#[test]
fn exports_in_every_mode_and_the_validator_accepts_them() {
    let d = out_dir("modes");
    let anim = data("v2_mf_smooth.anim");
    let cinf = data("v2_mf_smooth.cinf");
    let a = anim.to_str().unwrap();
    let c = cinf.to_str().unwrap();
    let evnt = Evnt {
        version: 1,
        int32_pois: vec![Int32Poi {
            base: PoiBase {
                name: b"Shoot".to_vec(),
                poi_type: 6,
                time: CharAnimTime::from_seconds(0.5),
                ..PoiBase::default()
            },
            value: 0,
            locator: b"gun".to_vec(),
        }],
        ..Evnt::default()
    };
    let evnt_path = d.join("smooth.evnt");
    std::fs::write(&evnt_path, evnt.write()).unwrap();
    let e = evnt_path.to_str().unwrap();
    let variants: Vec<(&str, Vec<&str>)> = vec![
        ("keys.glb", vec![]),
        ("keys.gltf", vec![]),
        ("bake.glb", vec!["--bake"]),
        ("zup.glb", vec!["--keep-z-up"]),
        ("in_place.glb", vec!["--in-place"]),
        ("precise.glb", vec!["--decode", "precise", "--no-mesh"]),
        ("events.glb", vec!["--events", e, "--name", "hover"]),
    ];
    let mut files = Vec::new();
    for (name, extra) in &variants {
        let out = d.join(name);
        let mut args = vec![
            "export-gltf",
            a,
            "--skeleton",
            c,
            "-o",
            out.to_str().unwrap(),
        ];
        args.extend(extra.iter().copied());
        let stdout = ok(&args);
        assert!(
            stdout.contains("8 joints, 1 animation(s), 30 key times"),
            "{stdout}"
        );
        files.push(out);
    }
    // Two animations in one file, on the humanoid.
    let both = d.join("both.glb");
    ok(&[
        "export-gltf",
        chars("humanoid_walk.anim").to_str().unwrap(),
        chars("humanoid_wave.anim").to_str().unwrap(),
        "--skeleton",
        chars("humanoid.cinf").to_str().unwrap(),
        "--name",
        "walk",
        "-o",
        both.to_str().unwrap(),
    ]);
    files.push(both.clone());
    assert!(
        d.join("keys.bin").exists(),
        ".gltf writes its buffer beside it"
    );
    no_temp_files(&d);
    assert_valid(&files, &[]);

    let j = json_of(&d.join("events.glb"));
    let ex = &j["animations"][0]["extras"];
    assert_eq!(j["animations"][0]["name"], "hover");
    assert_eq!(ex["source"], "v2_mf_smooth.anim");
    assert_eq!(ex["events_source"], "smooth.evnt");
    assert_eq!(ex["events"][0]["name"], "Shoot");
    assert_eq!(ex["events"][0]["time"]["seconds"], 0.5);
    assert_eq!(ex["looping"], false);
    assert_eq!(ex["fps"], 30.0);
    let j = json_of(&d.join("precise.glb"));
    assert_eq!(j["animations"][0]["extras"]["decode_mode"], "precise");
    assert!(j.get("meshes").is_none(), "--no-mesh");
    let j = json_of(&both);
    let names: Vec<&str> = j["animations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["walk", "humanoid_wave"]);
    assert_eq!(j["nodes"][1]["name"], "Pelvis");
    let j = json_of(&d.join("zup.glb"));
    assert_eq!(j["extras"]["up_axis"], "Z");
    let moving = json_of(&d.join("keys.glb"));
    let in_place = json_of(&d.join("in_place.glb"));
    let on_root = |j: &serde_json::Value| {
        j["animations"][0]["channels"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|c| c["target"]["node"] == 0)
            .count()
    };
    assert_eq!(
        on_root(&moving),
        2,
        "by default: bone 3 rotation and translation (root motion kept)"
    );
    assert_eq!(on_root(&in_place), 0, "--in-place: no channel on bone 3");
}

#[test]
fn never_overwrites_an_input_and_replaces_outputs_atomically() {
    let d = out_dir("inputs");
    let anim = d.join("clip.anim");
    let cinf = d.join("clip.cinf");
    std::fs::copy(data("v2_spec_example.anim"), &anim).unwrap();
    std::fs::copy(data("v2_spec_example.cinf"), &cinf).unwrap();
    let before = std::fs::read(&anim).unwrap();
    // An input named as the output, directly or through a link.
    let link = d.join("link.glb");
    std::os::unix::fs::symlink(&cinf, &link).unwrap();
    let same_as_anim = d.join("clip.glb");
    std::fs::hard_link(&anim, &same_as_anim).unwrap();
    for out in [&link, &same_as_anim] {
        let err = error_line(&[
            "export-gltf",
            anim.to_str().unwrap(),
            "--skeleton",
            cinf.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(err.contains("refusing to overwrite an input"), "{err}");
    }
    assert_eq!(std::fs::read(&anim).unwrap(), before);
    assert!(Path::new(&cinf).exists());
    // .gltf also protects the .bin it writes beside it.
    // clip.gltf's buffer is clip.bin, not an input: fine.
    ok(&[
        "export-gltf",
        anim.to_str().unwrap(),
        "--skeleton",
        cinf.to_str().unwrap(),
        "-o",
        d.join("clip.gltf").to_str().unwrap(),
    ]);
    assert_valid(&[d.join("clip.gltf")], &[]);
    let anim_bin = d.join("clip.bin");
    std::fs::remove_file(&anim_bin).unwrap();
    std::fs::hard_link(&anim, &anim_bin).unwrap();
    // clip.bin is the ANIM now.
    let err = error_line(&[
        "export-gltf",
        anim.to_str().unwrap(),
        "--skeleton",
        cinf.to_str().unwrap(),
        "-o",
        d.join("clip.gltf").to_str().unwrap(),
    ]);
    assert!(err.contains("refusing to overwrite an input"), "{err}");
    assert_eq!(std::fs::read(&anim).unwrap(), before);
    // An existing non-input output is replaced whole.
    let out = d.join("new.glb");
    std::fs::write(&out, b"old contents").unwrap();
    ok(&[
        "export-gltf",
        anim.to_str().unwrap(),
        "--skeleton",
        cinf.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(&std::fs::read(&out).unwrap()[..4], b"glTF");
    no_temp_files(&d);
    assert_valid(&[out], &[]);
}

#[test]
fn usage_errors_are_reported() {
    let d = out_dir("usage");
    let a = data("v2_spec_example.anim");
    let c = data("v2_spec_example.cinf");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["-o".into(), d.join("x.fbx").display().to_string()],
            ".glb or .gltf",
        ),
        (
            vec![
                "-o".into(),
                d.join("x.glb").display().to_string(),
                "--name".into(),
                "a".into(),
                "--name".into(),
                "b".into(),
            ],
            "--name values",
        ),
    ];
    for (extra, msg) in cases {
        let mut args: Vec<String> = vec![
            "export-gltf".into(),
            a.display().to_string(),
            "--skeleton".into(),
            c.display().to_string(),
        ];
        args.extend(extra);
        let err = error_line(&args);
        assert!(err.contains(msg), "{err}");
    }
    // A malformed ANIM names the file.
    let err = error_line(&[
        "export-gltf",
        data("bad_v0_truncated.anim").to_str().unwrap(),
        "--skeleton",
        c.to_str().unwrap(),
        "-o",
        d.join("bad.glb").to_str().unwrap(),
    ]);
    assert!(err.contains("bad_v0_truncated.anim"), "{err}");
    assert!(!d.join("bad.glb").exists());
    // The skeleton is required.
    let r = run(&["export-gltf", a.to_str().unwrap(), "-o", "x.glb"]);
    assert!(!r.status.success());
}

#[test]
fn preview_writes_a_gif_or_a_contact_sheet() {
    let d = out_dir("preview");
    let anim = chars("drone_hover.anim");
    let cinf = chars("drone.cinf");
    let gif_path = d.join("hover.gif");
    ok(&[
        "preview",
        anim.to_str().unwrap(),
        "--skeleton",
        cinf.to_str().unwrap(),
        "-o",
        gif_path.to_str().unwrap(),
        "--size",
        "48x40",
        "--view",
        "top",
    ]);
    let bytes = std::fs::read(&gif_path).unwrap();
    let mut dec = gif::DecodeOptions::new().read_info(&bytes[..]).unwrap();
    assert_eq!((dec.width(), dec.height()), (48, 40));
    let mut n = 0;
    while dec.read_next_frame().unwrap().is_some() {
        n += 1;
    }
    assert_eq!(n, 30, "one frame per frame slot");
    let png_path = d.join("hover.png");
    ok(&[
        "preview",
        anim.to_str().unwrap(),
        "--skeleton",
        cinf.to_str().unwrap(),
        "-o",
        png_path.to_str().unwrap(),
        "--size",
        "40x30",
        "--frames",
        "4",
        "--mode",
        "baked",
    ]);
    let pm = tiny_skia::Pixmap::decode_png(&std::fs::read(&png_path).unwrap()).unwrap();
    assert_eq!((pm.width(), pm.height()), (80, 60), "2×2 cells");
    for bad in [
        vec!["--size", "0x10"],
        vec!["--size", "ten"],
        vec!["--frames", "0"],
    ] {
        let mut args = vec![
            "preview",
            anim.to_str().unwrap(),
            "--skeleton",
            cinf.to_str().unwrap(),
            "-o",
            png_path.to_str().unwrap(),
        ];
        args.extend(bad);
        assert!(!run(&args).status.success());
    }
    let err = error_line(&[
        "preview",
        anim.to_str().unwrap(),
        "--skeleton",
        cinf.to_str().unwrap(),
        "-o",
        d.join("x.jpg").to_str().unwrap(),
    ]);
    assert!(err.contains(".gif"), "{err}");
    no_temp_files(&d);
}
