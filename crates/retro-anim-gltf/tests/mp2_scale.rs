//! Metroid Prime 2 scale channels through glTF: exported as glTF `scale` (each joint's own scale
//! over its parent's, since glTF inherits scale and the engine does not), placed where the
//! engine's animated-scale pose puts the joints, and read back into the engine's scales.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::pose::{PoseMode, PoseOptions, Rig};
use retro_anim::sample::key_times;
use retro_anim::{Anim, Animation, Cinf, DecodeMode, Game};
use retro_anim_gltf::import::{import, ImportOptions};
use retro_anim_gltf::{export, AnimationSource, ExportOptions, UpAxis};
use test_support::{gltf_skin::joint_positions, out_dir, validator, vector_bytes};

const SET: &str = "vectors-echoes";

fn load(name: &str) -> (Animation, Cinf) {
    let anim = Anim::parse(&vector_bytes(SET, &format!("{name}.anim")), Game::Mp2)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let cinf = Cinf::parse(&vector_bytes(SET, &format!("{name}.cinf")), Game::Mp2).unwrap();
    (anim, cinf)
}

fn glb(anim: &Animation, cinf: &Cinf, test: &str) -> (std::path::PathBuf, Vec<u8>) {
    let src = AnimationSource {
        name: "clip".into(),
        source: "clip.anim".into(),
        animation: anim,
        decode_mode: DecodeMode::Engine,
        events: None,
    };
    let doc = export(cinf, &[src], &ExportOptions::default()).unwrap();
    let bytes = doc.to_glb().unwrap();
    let path = out_dir(test).join("clip.glb");
    std::fs::write(&path, &bytes).unwrap();
    (path, bytes)
}

#[test]
fn uniformly_scaled_joints_sit_where_the_engine_puts_them() {
    let (mut anim, cinf) = load("v2_scale");
    // glTF's inherited scale equals the engine's rule exactly when scales are uniform.
    for c in &mut anim.channels {
        if let Some(s) = &mut c.scales {
            for v in s.iter_mut() {
                *v = [v[0]; 3];
            }
        }
    }
    assert!(anim.channels.iter().filter(|c| c.scales.is_some()).count() >= 3);
    let (path, _) = glb(&anim, &cinf, "mp2-scale-uniform");
    validator::assert_valid(std::slice::from_ref(&path), &[]);
    let times = key_times(&anim);
    let rig = Rig::new(&cinf);
    let opts = PoseOptions {
        mode: PoseMode::Baked,
        ..PoseOptions::default()
    };
    let file = joint_positions(&path, "clip", &times);
    let mut checked = 0;
    for (&t, joints) in times.iter().zip(&file) {
        let pose = rig.pose(&anim, t, &opts);
        for (b, (_, p)) in pose.iter().zip(joints) {
            let p = UpAxis::Y.position_to_model([p[0] as f32, p[1] as f32, p[2] as f32]);
            for k in 0..3 {
                let d = (p[k] - b.model_translation_scaled[k]).abs();
                assert!(
                    d < 1e-5,
                    "t={t} bone {}: {p:?} vs {:?}",
                    b.id,
                    b.model_translation_scaled
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, times.len() * cinf.build_order.len());
}

#[test]
fn scale_channels_come_back_as_the_engine_scales() {
    let (anim, cinf) = load("v2_scale");
    let (path, bytes) = glb(&anim, &cinf, "mp2-scale-roundtrip");
    validator::assert_valid(std::slice::from_ref(&path), &[]);
    let back = import(
        &bytes,
        &|_| Err("no buffers".into()),
        &cinf,
        &ImportOptions::default(),
    )
    .unwrap()
    .remove(0);
    assert_eq!(back.animation.game, Game::Mp2);
    assert_eq!(back.animation.root_bone_id, 0);
    let mut compared = 0;
    for c in anim.channels.iter().filter(|c| c.scales.is_some()) {
        let got = back
            .animation
            .channel(c.bone_id)
            .expect("the bone is animated");
        let (Some(want), Some(have)) = (&c.scales, &got.scales) else {
            panic!("bone {} lost its scale", c.bone_id);
        };
        // The import resamples at every frame; the stored keys are at the keyed frames.
        for (k, &f) in anim.frames.iter().enumerate() {
            for j in 0..3 {
                let d = (have[f as usize][j] - want[k][j]).abs();
                assert!(
                    d < 1e-5 * want[k][j].abs().max(1.0),
                    "bone {} key {k}: {have:?}",
                    c.bone_id
                );
            }
            compared += 1;
        }
    }
    assert!(compared > 0);
    // Bones without scale stay without it.
    for c in anim.channels.iter().filter(|c| c.scales.is_none()) {
        if let Some(g) = back.animation.channel(c.bone_id) {
            assert!(g.scales.is_none(), "bone {} gained a scale", c.bone_id);
        }
    }
}

#[test]
fn an_in_place_root_keeps_only_its_scale() {
    let (anim, cinf) = load("v2_scale");
    // Only the root's channel, scaled.
    let mut root = anim.clone();
    root.channels.retain(|c| c.bone_id == 0);
    let c = &mut root.channels[0];
    c.scales = Some(vec![[0.5; 3]; c.rotations.len()]);
    let channels = |keep_scale: bool| {
        let src = AnimationSource {
            name: "clip".into(),
            source: "clip.anim".into(),
            animation: &root,
            decode_mode: DecodeMode::Engine,
            events: None,
        };
        let options = ExportOptions {
            in_place: true,
            keep_scale,
            ..ExportOptions::default()
        };
        let glb = export(&cinf, &[src], &options).unwrap().to_glb().unwrap();
        let g = gltf::Gltf::from_slice(&glb).unwrap();
        let a = g.animations().next().unwrap();
        a.channels()
            .map(|ch| {
                let node = ch.target().node().name().unwrap_or("").to_string();
                (node, format!("{:?}", ch.target().property()))
            })
            .collect::<Vec<_>>()
    };
    let names = retro_anim_gltf::joint_names(&cinf);
    let root_name = names.iter().find(|(id, _)| *id == 0).unwrap().1.clone();
    // The engine scales the root's children's offsets by its scale: that is all that stays.
    let kept = channels(true);
    let on_root: Vec<_> = kept.iter().filter(|(n, _)| *n == root_name).collect();
    assert_eq!(
        on_root,
        [&(root_name.clone(), "Scale".to_string())],
        "{kept:?}"
    );
    // Without animated scale nothing of the root stays, and the animation is still valid (a
    // static pose on another joint).
    let none = channels(false);
    assert!(!none.is_empty());
    assert!(none.iter().all(|(n, _)| *n != root_name), "{none:?}");
}

#[test]
fn a_scaled_root_gets_a_helper_joint_for_its_own_vertices() {
    let (anim, cinf) = load("v2_scale");
    let mut scaled = anim.clone();
    let keys = scaled.frames.len();
    let root = scaled.channels.iter_mut().find(|c| c.bone_id == 0).unwrap();
    root.scales = Some(
        (0..keys)
            .map(|k| [0.5 + 0.1 * k as f32, 2.0, 1.0])
            .collect(),
    );
    let (path, bytes) = glb(&scaled, &cinf, "mp2-scale-root-helper");
    validator::assert_valid(std::slice::from_ref(&path), &[]);
    let g = gltf::Gltf::from_slice(&bytes).unwrap();
    let skin = g.skins().next().unwrap();
    let joints: Vec<_> = skin.joints().collect();
    assert_eq!(joints.len(), cinf.build_order.len() + 1);
    let helper = joints.last().unwrap();
    let root_name = retro_anim_gltf::joint_names(&cinf)[0].1.clone();
    assert_eq!(
        helper.name(),
        Some(format!("{root_name} (unscaled)").as_str())
    );
    // Below the root, keyed with the inverse of the root's scale (in glTF's Y-up axes).
    let root_node = joints
        .iter()
        .find(|j| j.name() == Some(&root_name))
        .unwrap();
    assert!(root_node.children().any(|c| c.index() == helper.index()));
    let a = g.animations().next().unwrap();
    let ch = a
        .channels()
        .find(|c| c.target().node().index() == helper.index())
        .expect("the helper is keyed");
    let reader = ch.reader(|_| Some(&g.blob.as_ref().unwrap()[..]));
    let Some(gltf::animation::util::ReadOutputs::Scales(out)) = reader.read_outputs() else {
        panic!("a scale channel");
    };
    let out: Vec<[f32; 3]> = out.collect();
    assert_eq!(out.len(), keys);
    for (k, s) in out.iter().enumerate() {
        let want = UpAxis::Y.scale([1.0 / (0.5 + 0.1 * k as f32), 0.5, 1.0]);
        assert!(
            (0..3).all(|i| (s[i] - want[i]).abs() < 1e-6),
            "key {k}: {s:?}"
        );
    }
    // The import skips the helper and reads the root's scale from the root.
    let back = import(
        &bytes,
        &|_| Err("no buffers".into()),
        &cinf,
        &ImportOptions::default(),
    )
    .unwrap()
    .remove(0);
    assert!(
        back.unmapped_joints.is_empty(),
        "{:?}",
        back.unmapped_joints
    );
    let got = back.animation.channel(0).unwrap().scales.as_ref().unwrap();
    for (k, &f) in scaled.frames.iter().enumerate() {
        let want = [0.5 + 0.1 * k as f32, 2.0, 1.0];
        assert!(
            (0..3).all(|i| (got[f as usize][i] - want[i]).abs() < 1e-5),
            "key {k}"
        );
    }
    // Without the root's scale there is no helper.
    let g = gltf::Gltf::from_slice(&glb(&anim, &cinf, "mp2-scale-no-helper").1).unwrap();
    assert_eq!(
        g.skins().next().unwrap().joints().count(),
        cinf.build_order.len()
    );
}
