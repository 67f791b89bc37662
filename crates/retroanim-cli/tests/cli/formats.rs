//! dump, info and verify of every format: the vectors' JSON, detection by content, malformed and misnamed files.

use super::*;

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
