#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! Posing: the pose vectors of both games (`NAME.pose.json`: engine sampling and model-space
//! posing within 1e-6), root motion, and properties of sampling and posing over random
//! animations and skeletons.

use proptest::prelude::*;
use retro_anim::cinf::{Bone, Cinf};
use retro_anim::math::{slerp_engine, Quat};
use retro_anim::pose::{pose, PoseMode, PoseOptions, Rig};
use retro_anim::sample::{sample, Interpolation};
use retro_anim::{Anim, Animation, Channel, DecodeMode, Game};
use serde_json::Value;
use test_support::{f32s, vector_bytes};

// ---------------------------------------------------------------------------------------------
// Pose vectors

fn close(name: &str, what: &str, got: &[f32], want: &Value) {
    let want = f32s(want);
    assert_eq!(got.len(), want.len(), "{name} {what}");
    for (g, w) in got.iter().zip(&want) {
        assert!(
            (g - w).abs() <= 1e-6,
            "{name} {what}: got {got:?}, want {want:?}"
        );
    }
}

fn close_opt(name: &str, what: &str, got: Option<[f32; 3]>, want: &Value) {
    match got {
        Some(v) => close(name, what, &v, want),
        None => assert!(want.is_null(), "{name} {what}: got null, want {want}"),
    }
}

/// Every pose sample of one vector set; returns how many were checked.
fn check_pose_set(set: &str, game: Game) -> usize {
    let mut checked = 0;
    for c in &test_support::manifest_cases(set) {
        let Some(pose_file) = c["files"]["pose"].as_str() else {
            continue;
        };
        let name = c["name"].as_str().unwrap();
        let bytes = vector_bytes(set, c["files"]["input"].as_str().unwrap());
        let anim = Anim::parse(&bytes, game)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        let expected = test_support::vector_json(set, pose_file);
        let rig = expected["cinf"]
            .as_str()
            .map(|f| Rig::new(&Cinf::parse(&vector_bytes(set, f), game).unwrap()));
        let scaled = expected["animated_scale"].is_string();
        for s in expected["samples"].as_array().unwrap() {
            let t = s["time"].as_f64().unwrap() as f32;
            let bones = s["bones"].as_array().unwrap();
            let label = format!("{set}/{name} t={t}");
            match &rig {
                Some(rig) => {
                    let got = rig.pose(&anim, t, &PoseOptions::default());
                    assert_eq!(got.len(), bones.len(), "{label}");
                    for (g, w) in got.iter().zip(bones) {
                        assert_eq!(u64::from(g.id), w["id"].as_u64().unwrap(), "{label}");
                        let l = format!("{label} bone {}", g.id);
                        close(&l, "rotation", &g.rotation, &w["rotation"]);
                        close_opt(&l, "translation", g.translation, &w["translation"]);
                        if game == Game::Mp2 {
                            close_opt(&l, "scale", g.scale, &w["scale"]);
                        }
                        close(
                            &l,
                            "model_rotation",
                            &g.model_rotation,
                            &w["model_rotation"],
                        );
                        close(
                            &l,
                            "model_translation",
                            &g.model_translation,
                            &w["model_translation"],
                        );
                        if scaled {
                            close(&l, "model_scale", &g.model_scale, &w["model_scale"]);
                            close(
                                &l,
                                "model_translation_scaled",
                                &g.model_translation_scaled,
                                &w["model_translation_scaled"],
                            );
                        } else {
                            assert!(w.get("model_scale").is_none(), "{l}");
                        }
                    }
                }
                None => {
                    let got = sample(&anim, t, Interpolation::Engine);
                    assert_eq!(got.len(), bones.len(), "{label}");
                    for (g, w) in got.iter().zip(bones) {
                        assert_eq!(u64::from(g.bone_id), w["id"].as_u64().unwrap());
                        let l = format!("{label} bone {}", g.bone_id);
                        close(&l, "rotation", &g.rotation, &w["rotation"]);
                        close_opt(&l, "translation", g.translation, &w["translation"]);
                        assert!(w.get("model_rotation").is_none());
                    }
                }
            }
            checked += 1;
        }
    }
    checked
}

#[test]
fn every_mp1_pose_vector_matches() {
    assert_eq!(
        check_pose_set("vectors", Game::Mp1),
        11 + 11 + 13 + 11 + 14 + 13 + 9
    );
}

#[test]
fn every_mp2_pose_vector_matches() {
    assert_eq!(
        check_pose_set("vectors-echoes", Game::Mp2),
        11 + 14 + 14 + 11 + 13
    );
}

#[test]
fn root_motion_of_the_spec_example() {
    use retro_anim::pose::root_motion;
    // Spec §4.10: bone 3 moves along Y by 10 then 20 LSB of 0.001 with no rotation.
    let bytes = vector_bytes("vectors", "v2_spec_example.anim");
    let anim = Anim::parse(&bytes, retro_anim::Game::Mp1)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let step = anim.interval;
    let m = root_motion(&anim, 0.0, step, Interpolation::Engine).unwrap();
    assert_eq!(m.rotation, [1.0, 0.0, 0.0, 0.0]);
    assert!(
        (m.translation[1] - 0.01).abs() < 1e-7 && m.translation[0] == 0.0,
        "{m:?}"
    );
    // Over the gap (frames 1 → 3) the delta is the remaining 0.02.
    let m = root_motion(&anim, step, 3.0 * step, Interpolation::Engine).unwrap();
    assert!((m.translation[1] - 0.02).abs() < 1e-6, "{m:?}");
    // The deltas add up over the whole clip.
    let whole = root_motion(&anim, 0.0, anim.duration, Interpolation::Engine).unwrap();
    assert!((whole.translation[1] - 0.03).abs() < 1e-6, "{whole:?}");
    // A rotating root: the translation delta is expressed in the new frame (conj(R1)·ΔP).
    let mut spun = anim.clone();
    let c = spun.channels.iter_mut().find(|c| c.bone_id == 3).unwrap();
    let h = std::f32::consts::FRAC_PI_4; // 90° about Z
    c.rotations[1] = [h.cos(), 0.0, 0.0, h.sin()];
    let m = root_motion(&spun, 0.0, step, Interpolation::Engine).unwrap();
    assert!((m.rotation[3] - h.sin()).abs() < 1e-6);
    // World +Y seen from a frame turned 90° about Z is +X.
    assert!(
        (m.translation[0] - 0.01).abs() < 1e-6 && m.translation[1].abs() < 1e-6,
        "{m:?}"
    );
    // No bone 3 channel: no root motion.
    let mut none = anim.clone();
    none.channels.retain(|c| c.bone_id != 3);
    assert!(root_motion(&none, 0.0, step, Interpolation::Engine).is_none());
}

#[test]
fn a_pose_document_needs_a_time_and_finite_times() {
    use retro_anim::pose::{pose_document, PoseRequest};
    let bytes = vector_bytes("vectors", "v2_spec_example.anim");
    let anim = Anim::parse(&bytes, Game::Mp1)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let at = |times: Vec<f32>| {
        let request = PoseRequest {
            times,
            ..PoseRequest::default()
        };
        pose_document(&anim, None, &request)
    };
    assert_eq!(at(vec![0.05]).unwrap().times, [0.05]);
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let e = at(vec![0.0, bad]).unwrap_err();
        assert!(e.to_string().contains("is not a finite number"), "{e}");
    }
    assert!(at(Vec::new()).is_err());
}

#[test]
fn bones_the_skeleton_lacks_are_named_once_and_left_unposed() {
    use retro_anim::pose::{pose_document, PoseRequest};
    let anim = Anim::parse(&vector_bytes("vectors", "v2_mf_smooth.anim"), Game::Mp1)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let own = Cinf::parse(&vector_bytes("vectors", "v2_mf_smooth.cinf"), Game::Mp1).unwrap();
    // The spec example's skeleton has bones 3 to 5 (the walk animates 3 to 10).
    let small = Cinf::parse(&vector_bytes("vectors", "v2_spec_example.cinf"), Game::Mp1).unwrap();
    let request = PoseRequest {
        times: vec![0.0],
        ..PoseRequest::default()
    };
    assert!(Rig::new(&own).unknown_bones(&anim).is_empty());
    let own_doc = pose_document(&anim, Some(&Rig::new(&own)), &request).unwrap();
    assert!(own_doc.notes.is_empty());
    let small_rig = Rig::new(&small);
    let missing: Vec<u32> = anim
        .channels
        .iter()
        .map(|c| c.bone_id)
        .filter(|&b| !small.bones.iter().any(|x| x.id == b))
        .collect();
    assert!(!missing.is_empty());
    let mut doubled = anim.clone();
    doubled.channels.extend(anim.channels.iter().cloned());
    assert_eq!(small_rig.unknown_bones(&doubled), missing);
    let doc = pose_document(&anim, Some(&small_rig), &request).unwrap();
    assert_eq!(doc.notes.len(), missing.len());
    for (n, b) in doc.notes.iter().zip(&missing) {
        assert!(n.starts_with(&format!("bone {b} is animated")), "{n}");
        assert!(doc.samples[0].1.iter().all(|p| p.id != *b));
    }
    // Without a skeleton nothing is missing.
    assert!(pose_document(&anim, None, &request)
        .unwrap()
        .notes
        .is_empty());
}

// ---------------------------------------------------------------------------------------------
// Properties of sampling and posing

fn unit_quat() -> impl Strategy<Value = Quat> {
    (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
        .prop_filter("not degenerate", |(w, x, y, z)| {
            w * w + x * x + y * y + z * z > 0.01
        })
        .prop_map(|(w, x, y, z)| {
            let n = (w * w + x * x + y * y + z * z).sqrt();
            [w / n, x / n, y / n, z / n]
        })
}

fn norm(q: Quat) -> f32 {
    (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt()
}

/// A random animation: `version` 0 (every frame keyed) or 2 (a random subset of frames).
fn animation() -> impl Strategy<Value = Animation> {
    (
        prop::bool::ANY,
        2usize..12,
        prop::collection::vec(prop::bool::ANY, 12),
        1usize..5,
    )
        .prop_flat_map(|(v2, nframes, keep, nch)| {
            let mut frames: Vec<u32> = (0..nframes as u32)
                .filter(|&f| !v2 || f == 0 || f + 1 == nframes as u32 || keep[f as usize])
                .collect();
            frames.dedup();
            let k = frames.len();
            let channels = prop::collection::vec(
                (
                    prop::collection::vec(unit_quat(), k),
                    prop::option::of(prop::collection::vec(
                        prop::array::uniform3(-5.0f32..5.0),
                        k,
                    )),
                ),
                nch,
            );
            (Just(v2), Just(frames), channels)
        })
        .prop_map(|(v2, frames, channels)| {
            let interval = 1.0f32 / 30.0;
            let last = *frames.last().unwrap();
            Animation {
                format_version: if v2 { 2 } else { 0 },
                duration: if v2 {
                    last as f32 * interval
                } else {
                    (frames.len() - 1) as f32 * interval
                },
                interval,
                root_bone_id: 3,
                evnt_id: 0,
                looping: v2.then_some(true),
                frames,
                channels: channels
                    .into_iter()
                    .enumerate()
                    .map(|(i, (rotations, translations))| Channel {
                        scale_ints: None,
                        scales: None,
                        bone_id: 3 + i as u32,
                        rotations,
                        translations,
                        rotation_ints: None,
                        translation_ints: None,
                    })
                    .collect(),
                game: retro_anim::Game::Mp1,
            }
        })
}

/// A random tree of `n` bones with ids 3.., each parented to an earlier bone.
fn skeleton() -> impl Strategy<Value = Cinf> {
    (1usize..10)
        .prop_flat_map(|n| {
            (
                prop::collection::vec(any::<prop::sample::Index>(), n),
                prop::collection::vec(prop::array::uniform3(-2.0f32..2.0), n),
            )
        })
        .prop_map(|(parents, origins)| {
            let bones: Vec<Bone> = origins
                .iter()
                .enumerate()
                .map(|(i, &origin)| Bone {
                    rotations: None,
                    id: 3 + i as u32,
                    parent_id: if i == 0 {
                        2
                    } else {
                        3 + parents[i].index(i) as u32
                    },
                    origin,
                    linked_ids: Vec::new(),
                })
                .collect();
            Cinf {
                game: retro_anim::Game::Mp1,
                build_order: bones.iter().map(|b| b.id).collect(),
                bones,
                names: Vec::new(),
                trailing: Vec::new(),
            }
        })
}

proptest! {
    #[test]
    fn slerp_output_is_unit_length(a in unit_quat(), b in unit_quat(), t in 0.0f32..=1.0) {
        let r = slerp_engine(a, b, t);
        prop_assert!((norm(r) - 1.0).abs() < 4e-6, "{:?} {}", r, norm(r));
    }

    #[test]
    fn sampling_at_a_key_time_returns_that_key(anim in animation(), pick in any::<prop::sample::Index>()) {
        let k = pick.index(anim.frames.len());
        let ts = anim.frames[k] as f32 * anim.interval;
        let got = sample(&anim, ts, Interpolation::Engine);
        for (s, c) in got.iter().zip(&anim.channels) {
            prop_assert_eq!(s.rotation, c.rotations[k], "key {} frame {}", k, anim.frames[k]);
            if let Some(t) = &c.translations {
                let g = s.translation.unwrap();
                for (got, want) in g.iter().zip(&t[k]) {
                    prop_assert!((got - want).abs() <= 1e-6 * want.abs().max(1.0));
                }
            }
        }
    }

    #[test]
    fn rest_animation_poses_at_the_cinf_origins(cinf in skeleton(), t in 0.0f32..0.3, v2 in prop::bool::ANY) {
        let frames: Vec<u32> = (0..10).collect();
        let anim = Animation {
            format_version: if v2 { 2 } else { 0 },
            duration: 9.0 / 30.0,
            interval: 1.0 / 30.0,
            root_bone_id: 3,
            evnt_id: 0,
            looping: None,
            channels: cinf
                .bones
                .iter()
                .map(|b| Channel { scale_ints: None, scales: None,
                    bone_id: b.id,
                    rotations: vec![[1.0, 0.0, 0.0, 0.0]; frames.len()],
                    translations: None,
                    rotation_ints: None,
                    translation_ints: None,
                })
                .collect(),
            frames,
            game: retro_anim::Game::Mp1,
        };
        for mode in [PoseMode::Engine, PoseMode::Baked] {
            for b in pose(&anim, &cinf, t, mode, Interpolation::Engine) {
                let origin = cinf.bone(b.id).unwrap().origin;
                prop_assert_eq!(b.model_rotation, [1.0, 0.0, 0.0, 0.0]);
                for (got, want) in b.model_translation.iter().zip(&origin) {
                    prop_assert!((got - want).abs() < 1e-6);
                }
            }
        }
    }

    #[test]
    fn smooth_interpolation_never_takes_the_long_arc(a in unit_quat(), b in unit_quat(), t in 0.01f32..0.99) {
        let anim = Animation {
            format_version: 2,
            duration: 1.0 / 30.0,
            interval: 1.0 / 30.0,
            root_bone_id: 3,
            evnt_id: 0,
            looping: Some(false),
            frames: vec![0, 1],
            channels: vec![Channel { scale_ints: None, scales: None, bone_id: 3, rotations: vec![a, b], translations: None, rotation_ints: None, translation_ints: None }],
            game: retro_anim::Game::Mp1,
        };
        let s = sample(&anim, t / 30.0, Interpolation::Smooth)[0].rotation;
        // The blended rotation stays within the smaller of the two arcs from a.
        let dot = |p: Quat, q: Quat| (p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3]).abs();
        prop_assert!(dot(a, s) + 1e-4 >= dot(a, b).min(1.0));
    }
}
