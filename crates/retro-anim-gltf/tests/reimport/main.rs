//! Exports the test vectors, re-imports them with the Rust `gltf` crate and checks the structure
//! (node count, joint order, names, rest pose, inverse bind matrices, accessor min/max, sampler
//! inputs = keyed times, unit and continuous quaternions) and the motion (the re-imported node
//! hierarchy, evaluated at every key, lands every joint where `retro_anim::pose` puts it). Every
//! file written here also goes through the Khronos validator.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use check::*;
use gltf::animation::util::ReadOutputs;
use gltf::animation::Property;
use retro_anim::animation::{Animation, Channel};
use retro_anim::cinf::{Bone, BoneName, Cinf};
use retro_anim::evnt::{BoolPoi, Evnt, Int32Poi, PoiBase, SoundPoi};
use retro_anim::pose::{bone_order, pose, PoseMode, ROOT_MOTION_BONE};
use retro_anim::sample::{key_times, sample, Interpolation};
use retro_anim::{Anim, CharAnimTime, DecodeMode};
use retro_anim_gltf::{
    every_frame_times, export, joint_names, AnimationSource, EventSource, ExportError,
    ExportOptions, GltfDocument, Sampling, UpAxis,
};
use test_support::validator::{self, assert_valid};

mod check;
mod props;

#[test]
fn every_vector_exports_reimports_and_poses_like_the_engine() {
    let dir = test_support::out_dir("reimport-vectors");
    let mut files = Vec::new();
    let mut checked = 0;
    for &(set, a, c) in CASES {
        let (anim, cinf) = load(set, a, c);
        for (axis, sampling, mode, mesh) in [
            (UpAxis::Y, Sampling::Keys, PoseMode::Engine, true),
            (UpAxis::Y, Sampling::EveryFrame, PoseMode::Baked, true),
            (UpAxis::Z, Sampling::Keys, PoseMode::Baked, false),
        ] {
            let mut o = opts(axis, sampling, mode);
            o.bone_mesh = mesh;
            let doc = export(&cinf, &[src(a, &anim)], &o).unwrap();
            assert!(doc.warnings.is_empty(), "{a}: {:?}", doc.warnings);
            let worst = check_document(&doc, &cinf, &[&anim], &o);
            assert!(worst < 1e-5, "{a} {o:?}: pose error {worst}");
            let f = dir.join(format!("{}_{checked}.glb", a.trim_end_matches(".anim")));
            std::fs::write(&f, doc.to_glb().unwrap()).unwrap();
            files.push(f);
            checked += 1;
        }
    }
    let mut renormalized = 0;
    for &a in UNSKINNED {
        let anim = Anim::parse(
            &test_support::vector_bytes("vectors", a),
            retro_anim::Game::Mp1,
        )
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
        let cinf = chain_cinf(&anim);
        let doc = export(&cinf, &[src(a, &anim)], &ExportOptions::default()).unwrap();
        let ex: serde_json::Value =
            serde_json::from_str(doc.root.animations[0].extras.as_ref().unwrap().get()).unwrap();
        renormalized += ex["rotations_renormalized"].as_u64().unwrap();
        for sampling in [Sampling::Keys, Sampling::EveryFrame] {
            let o = opts(UpAxis::Y, sampling, PoseMode::Baked);
            let doc = export(&cinf, &[src(a, &anim)], &o).unwrap();
            let worst = check_document(&doc, &cinf, &[&anim], &o);
            assert!(worst < 1e-5, "{a}: pose error {worst}");
            let f = dir.join(format!("{}_{checked}.glb", a.trim_end_matches(".anim")));
            std::fs::write(&f, doc.to_glb().unwrap()).unwrap();
            files.push(f);
            checked += 1;
        }
    }
    assert_eq!(checked, CASES.len() * 3 + UNSKINNED.len() * 2);
    // retro-data-structures' random quantised keys (v2_rds_*) are not all unit: 11 + 12 keys.
    assert_eq!(renormalized, 23);
    assert_valid(&files, &[]);
}

#[test]
fn baked_sampling_holds_the_engine_blend_at_every_frame() {
    let (anim, cinf) = load("vectors", "v2_mf_gaps.anim", "v2_mf_gaps.cinf");
    let o = opts(UpAxis::Z, Sampling::EveryFrame, PoseMode::Baked);
    let doc = export(&cinf, &[src("gaps", &anim)], &o).unwrap();
    let (g, blob) = reimport(&doc);
    let times = every_frame_times(&anim);
    assert!(times.len() > anim.frames.len(), "the gaps are filled in");
    let order = bone_order(&cinf);
    let ganim = g.animations().next().unwrap();
    for ch in ganim.channels() {
        let bone = order[ch.target().node().index()];
        let reader = ch.reader(|_| Some(&blob[..]));
        if let ReadOutputs::Translations(t) = reader.read_outputs().unwrap() {
            for (k, v) in t.enumerate() {
                let s = sample(&anim, times[k], Interpolation::Engine);
                let want = s.iter().find(|s| s.bone_id == bone).unwrap();
                assert_eq!(Some(v), want.translation, "bone {bone} frame {k}");
            }
        }
    }
}

#[test]
fn root_motion_is_kept_by_default_and_in_place_leaves_bone_3_at_rest() {
    let (anim, cinf) = load("vectors-character", "humanoid_walk.anim", "humanoid.cinf");
    assert!(anim.channel(ROOT_MOTION_BONE).is_some());
    let moving = export(&cinf, &[src("walk", &anim)], &ExportOptions::default()).unwrap();
    let in_place = export(
        &cinf,
        &[src("walk", &anim)],
        &ExportOptions {
            in_place: true,
            ..ExportOptions::default()
        },
    )
    .unwrap();
    let targets = |d: &GltfDocument| -> Vec<u32> {
        let order = bone_order(&cinf);
        d.root.animations[0]
            .channels
            .iter()
            .map(|c| order[c.target.node.value()])
            .collect()
    };
    assert!(targets(&moving).contains(&ROOT_MOTION_BONE));
    assert!(!targets(&in_place).contains(&ROOT_MOTION_BONE));
    let ex = |d: &GltfDocument| -> serde_json::Value {
        serde_json::from_str(d.root.animations[0].extras.as_ref().unwrap().get()).unwrap()
    };
    assert_eq!(ex(&moving)["in_place"], false);
    assert_eq!(ex(&in_place)["in_place"], true);
    assert_eq!(ex(&moving)["root_motion_bone"], 3);
}

#[test]
fn keep_z_up_writes_the_raw_numbers() {
    let (anim, cinf) = load("vectors", "v2_spec_example.anim", "v2_spec_example.cinf");
    let z = export(
        &cinf,
        &[src("a", &anim)],
        &opts(UpAxis::Z, Sampling::Keys, PoseMode::Engine),
    )
    .unwrap();
    let y = export(&cinf, &[src("a", &anim)], &ExportOptions::default()).unwrap();
    // Bone 4 ("arm") sits at (0, 0.5, 0): +Y forward in Retro is −Z in glTF.
    assert_eq!(z.root.nodes[1].translation, Some([0.0, 0.5, 0.0]));
    assert_eq!(y.root.nodes[1].translation, Some([0.0, 0.0, -0.5]));
    let up = |d: &GltfDocument| -> serde_json::Value {
        serde_json::from_str::<serde_json::Value>(d.root.extras.as_ref().unwrap().get()).unwrap()
            ["up_axis"]
            .clone()
    };
    assert_eq!(up(&z), "Z");
    assert_eq!(up(&y), "Y");
}

fn poi(name: &str, t: f32, kind: u16) -> PoiBase {
    PoiBase {
        name: name.as_bytes().to_vec(),
        poi_type: kind,
        time: CharAnimTime::from_seconds(t),
        ..PoiBase::default()
    }
}

#[test]
fn events_and_metadata_land_in_the_animation_extras() {
    let (anim, cinf) = load("vectors", "v2_mf_smooth.anim", "v2_mf_smooth.cinf");
    let evnt = Evnt {
        version: 2,
        bool_pois: vec![BoolPoi {
            base: poi("Loop", 0.9, 0),
            value: 1,
        }],
        int32_pois: vec![Int32Poi {
            base: poi("Footstep", 0.25, 6),
            value: 3,
            locator: b"L_foot".to_vec(),
        }],
        sound_pois: vec![SoundPoi {
            base: poi("Step", 0.5, 8),
            sound_id: 0x1234,
            falloff: 0.5,
            max_distance: 20.0,
        }],
        ..Evnt::default()
    };
    let mut s = src("v2_mf_smooth.anim", &anim);
    s.events = Some(EventSource {
        evnt: &evnt,
        source: "walk.evnt",
    });
    let doc = export(&cinf, &[s], &ExportOptions::default()).unwrap();
    let ex: serde_json::Value =
        serde_json::from_str(doc.root.animations[0].extras.as_ref().unwrap().get()).unwrap();
    assert_eq!(ex["source"], "v2_mf_smooth.anim");
    assert_eq!(ex["events_source"], "walk.evnt");
    assert_eq!(ex["decode_mode"], "engine");
    assert_eq!(ex["sampling"], "keys");
    let ev = ex["events"].as_array().unwrap();
    let names: Vec<&str> = ev.iter().map(|e| e["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["Footstep", "Step", "Loop"], "sorted by time");
    assert_eq!(ev[0]["time"]["seconds"], 0.25);
    // The POI members of `dump`'s EVNT form, plus its kind.
    let dumped: serde_json::Value = serde_json::from_str(&evnt.to_json()).unwrap();
    let mut want = dumped["int32_pois"][0].clone();
    want["kind"] = "int32".into();
    assert_eq!(ev[0], want);
    assert_eq!(ev[0]["kind"], "int32");
    assert_eq!(ev[0]["locator"], "L_foot");
    assert_eq!(ev[1]["sound_id"], 0x1234);
    assert_eq!(ev[2]["kind"], "bool");
    let f = test_support::out_dir("reimport-events").join("events.glb");
    std::fs::write(&f, doc.to_glb().unwrap()).unwrap();
    assert_valid(&[f], &[]);
}

#[test]
fn several_animations_share_the_skeleton_with_unique_names() {
    let cinf = Cinf::parse(
        &test_support::vector_bytes("vectors-character", "humanoid.cinf"),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    let walk = Anim::parse(
        &test_support::vector_bytes("vectors-character", "humanoid_walk.anim"),
        retro_anim::Game::Mp1,
    )
    .unwrap()
    .decode(DecodeMode::Engine)
    .unwrap();
    let wave = Anim::parse(
        &test_support::vector_bytes("vectors-character", "humanoid_wave.anim"),
        retro_anim::Game::Mp1,
    )
    .unwrap()
    .decode(DecodeMode::Precise)
    .unwrap();
    let mut a = src("clip", &walk);
    let mut b = src("clip", &wave);
    b.decode_mode = DecodeMode::Precise;
    a.source = "humanoid_walk.anim".into();
    let o = ExportOptions::default();
    let doc = export(&cinf, &[a, b], &o).unwrap();
    let names: Vec<_> = doc
        .root
        .animations
        .iter()
        .map(|a| a.name.clone().unwrap())
        .collect();
    assert_eq!(names, ["clip", "clip_2"]);
    let worst = check_document(&doc, &cinf, &[&walk, &wave], &o);
    assert!(worst < 1e-5);
    let d = test_support::out_dir("reimport-several");
    let glb = d.join("both.glb");
    std::fs::write(&glb, doc.to_glb().unwrap()).unwrap();
    // The .gltf form: JSON text plus a separate buffer file named by a relative URI.
    let (text, bin) = doc.to_gltf("both data.bin").unwrap();
    assert!(text.contains("\"uri\": \"both%20data.bin\""));
    let gltf_path = d.join("both.gltf");
    std::fs::write(&gltf_path, &text).unwrap();
    std::fs::write(d.join("both data.bin"), &bin).unwrap();
    let g = gltf::Gltf::from_slice(text.as_bytes()).unwrap();
    assert_eq!(g.buffers().next().unwrap().length(), bin.len());
    assert_valid(&[glb, gltf_path], &[]);
}

#[test]
fn glb_chunks_are_aligned_and_sized() {
    let (anim, cinf) = load("vectors", "v0_small.anim", "v0_small.cinf");
    let doc = export(&cinf, &[src("small", &anim)], &ExportOptions::default()).unwrap();
    let glb = doc.to_glb().unwrap();
    let u32_at = |o: usize| u32::from_le_bytes([glb[o], glb[o + 1], glb[o + 2], glb[o + 3]]);
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(u32_at(4), 2);
    assert_eq!(u32_at(8) as usize, glb.len());
    let json_len = u32_at(12) as usize;
    assert_eq!(&glb[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let bin_at = 20 + json_len;
    assert_eq!(u32_at(bin_at) as usize % 4, 0);
    assert_eq!(&glb[bin_at + 4..bin_at + 8], b"BIN\0");
    assert_eq!(u32_at(bin_at) as usize, doc.bin.len());
    assert_eq!(bin_at + 8 + doc.bin.len(), glb.len());
    let js = std::str::from_utf8(&glb[20..bin_at]).unwrap();
    assert!(serde_json::from_str::<serde_json::Value>(js.trim_end()).is_ok());
}

fn bone(id: u32, parent_id: u32, origin: [f32; 3]) -> Bone {
    Bone {
        rotations: None,
        id,
        parent_id,
        origin,
        linked_ids: vec![],
    }
}

fn tiny_anim(frames: Vec<u32>, channels: Vec<Channel>) -> Animation {
    Animation {
        format_version: 2,
        duration: frames.last().copied().unwrap_or(0) as f32 / 30.0,
        interval: 1.0 / 30.0,
        root_bone_id: 3,
        evnt_id: 0,
        looping: Some(true),
        frames,
        channels,
        game: retro_anim::Game::Mp1,
    }
}

fn chan(bone_id: u32, rotations: Vec<[f32; 4]>, translations: Option<Vec<[f32; 3]>>) -> Channel {
    Channel {
        bone_id,
        rotations,
        translations,
        rotation_ints: None,
        translation_ints: None,
        scales: None,
        scale_ints: None,
    }
}

#[test]
fn odd_inputs_still_make_valid_files() {
    let d = test_support::out_dir("reimport-odd");
    // Two root bones (a forest): a plain common root keeps the skin valid.
    let forest = Cinf {
        game: retro_anim::Game::Mp1,
        bones: vec![
            bone(3, 2, [0.0; 3]),
            bone(4, 2, [1.0, 0.0, 0.0]),
            bone(5, 4, [1.0, 0.0, 1.0]),
        ],
        build_order: vec![3, 4, 5],
        names: vec![BoneName {
            name: "hip joint/é".as_bytes().to_vec(),
            bone_id: 5,
        }],
        trailing: vec![],
    };
    let q = |w: f32, z: f32| [w, 0.0, 0.0, z];
    let cases: Vec<(&str, Animation)> = vec![
        // Non-unit and zero quaternions, opposite hemispheres, a bone not in the skeleton.
        (
            "unnormalized",
            tiny_anim(
                vec![0, 1, 2],
                vec![
                    chan(4, vec![q(2.0, 0.0), q(-0.9, -0.3), [0.0; 4]], None),
                    chan(5, vec![q(1.0, 0.0); 3], Some(vec![[0.0, 0.0, 1.0]; 3])),
                    chan(42, vec![q(1.0, 0.0); 3], None),
                ],
            ),
        ),
        // One key only.
        (
            "single_key",
            tiny_anim(vec![0], vec![chan(4, vec![q(0.6, 0.8)], None)]),
        ),
        // No keys at all.
        ("no_keys", tiny_anim(vec![], vec![])),
        // Only root motion (engine mode: nothing posed).
        (
            "root_only",
            tiny_anim(
                vec![0, 4],
                vec![chan(
                    3,
                    vec![q(1.0, 0.0); 2],
                    Some(vec![[0.0; 3], [0.0, 1.0, 0.0]]),
                )],
            ),
        ),
    ];
    let mut files = Vec::new();
    for (name, anim) in &cases {
        let doc = export(&forest, &[src(name, anim)], &ExportOptions::default()).unwrap();
        let (g, _) = reimport(&doc);
        let skin = g.skins().next().unwrap();
        let top = skin.skeleton().unwrap();
        assert_eq!(top.name(), Some("skeleton"));
        assert_eq!(top.children().count(), 2);
        assert!(g.animations().next().unwrap().channels().count() > 0);
        if *name == "unnormalized" {
            assert!(doc.warnings.iter().any(|w| w.contains("bone 42")));
            assert!(doc.warnings.iter().any(|w| w.contains("zero quaternion")));
        }
        if *name == "no_keys" {
            assert!(doc.warnings.iter().any(|w| w.contains("no keys")));
        }
        let f = d.join(format!("{name}.glb"));
        std::fs::write(&f, doc.to_glb().unwrap()).unwrap();
        files.push(f);
    }
    assert_valid(&files, &[]);
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let cinf = Cinf {
        bones: vec![bone(3, 2, [0.0; 3]), bone(4, 3, [0.0, 0.0, 1.0])],
        build_order: vec![3, 4],
        ..Cinf::default()
    };
    let o = ExportOptions::default();
    let mut a = tiny_anim(
        vec![0, 1],
        vec![chan(4, vec![[1.0, 0.0, 0.0, 0.0]; 2], None)],
    );
    a.interval = 0.0;
    assert!(matches!(
        export(&cinf, &[src("a", &a)], &o),
        Err(ExportError::BadInterval { .. })
    ));
    a.interval = f32::NAN;
    assert!(export(&cinf, &[src("a", &a)], &o).is_err());
    let nan = tiny_anim(
        vec![0, 1],
        vec![chan(4, vec![[f32::NAN, 0.0, 0.0, 0.0]; 2], None)],
    );
    assert!(matches!(
        export(&cinf, &[src("a", &nan)], &o),
        Err(ExportError::NonFiniteKey { bone_id: 4, .. })
    ));
    let inf = tiny_anim(
        vec![0, 1],
        vec![chan(
            4,
            vec![[1.0, 0.0, 0.0, 0.0]; 2],
            Some(vec![[f32::INFINITY, 0.0, 0.0]; 2]),
        )],
    );
    assert!(export(&cinf, &[src("a", &inf)], &o).is_err());
    let mut bad_origin = cinf.clone();
    bad_origin.bones[1].origin[2] = f32::NAN;
    assert!(matches!(
        export(&bad_origin, &[], &o),
        Err(ExportError::NonFiniteOrigin { bone_id: 4 })
    ));
    let mut looped = cinf.clone();
    looped.bones[0].parent_id = 4;
    assert!(matches!(
        export(&looped, &[], &o),
        Err(ExportError::SkeletonCycle { .. })
    ));
    assert_eq!(
        export(&Cinf::default(), &[], &o).unwrap_err(),
        ExportError::EmptySkeleton
    );
    // Messages say what is wrong.
    assert!(ExportError::EmptySkeleton.to_string().contains("no bones"));
}

#[test]
fn the_validator_harness_catches_a_broken_file() {
    // Guards against a vacuous gate: a wrong min on the time accessor and a non-unit rotation
    // key must be reported as errors.
    let (anim, cinf) = load("vectors", "v2_spec_example.anim", "v2_spec_example.cinf");
    let mut doc = export(&cinf, &[src("a", &anim)], &ExportOptions::default()).unwrap();
    let input = doc.root.animations[0].samplers[0].input.value();
    doc.root.accessors[input].min = Some(serde_json::json!([0.5]));
    let output = doc.root.animations[0].samplers[0].output.value();
    let view = doc.root.accessors[output].buffer_view.unwrap().value();
    let at = doc.root.buffer_views[view].byte_offset.unwrap().0 as usize;
    doc.bin[at..at + 4].copy_from_slice(&3.0f32.to_le_bytes());
    let f = test_support::out_dir("reimport-broken").join("broken.glb");
    std::fs::write(&f, doc.to_glb().unwrap()).unwrap();
    let Some(reports) = validator::validate(&[f]) else {
        return;
    };
    let r = &reports[0];
    let codes: Vec<&str> = r["messages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["code"].as_str().unwrap())
        .collect();
    assert!(codes.contains(&"ACCESSOR_MIN_MISMATCH"), "{codes:?}");
    assert!(
        codes.contains(&"ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION"),
        "{codes:?}"
    );
}
