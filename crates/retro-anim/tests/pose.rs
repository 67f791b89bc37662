//! Pose vectors (`NAME.pose.json`): engine sampling and model-space posing within 1e-6.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::cinf::Cinf;
use retro_anim::pose::{PoseOptions, Rig};
use retro_anim::sample::{sample, Interpolation};
use retro_anim::{Anim, DecodeMode, Game};
use serde_json::Value;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/vectors")
}

fn f32s(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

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
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests-data")
        .join(set);
    let m: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    let mut checked = 0;
    for c in m["cases"].as_array().unwrap() {
        let Some(pose_file) = c["files"]["pose"].as_str() else {
            continue;
        };
        let name = c["name"].as_str().unwrap();
        let bytes = std::fs::read(dir.join(c["files"]["input"].as_str().unwrap())).unwrap();
        let anim = Anim::parse(&bytes, game)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        let expected: Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join(pose_file)).unwrap()).unwrap();
        let rig = expected["cinf"]
            .as_str()
            .map(|f| Rig::new(&Cinf::parse(&std::fs::read(dir.join(f)).unwrap(), game).unwrap()));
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
    let bytes = std::fs::read(dir().join("v2_spec_example.anim")).unwrap();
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
