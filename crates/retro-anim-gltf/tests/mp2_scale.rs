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

/// The file's first animation, imported onto `cinf`.
fn read_back(bytes: &[u8], cinf: &Cinf) -> retro_anim_gltf::import::ImportedAnimation {
    import(
        bytes,
        &|_| Err("no buffers".into()),
        cinf,
        &ImportOptions::default(),
    )
    .unwrap()
    .remove(0)
}

#[test]
fn uniformly_scaled_joints_sit_where_the_engine_puts_them() {
    let (mut anim, cinf) = load("v2_scale");
    // Even scales: each joint's scale over its parent's, no helper below the root.
    for c in &mut anim.channels {
        if let Some(s) = &mut c.scales {
            for v in s.iter_mut() {
                *v = [v[0]; 3];
            }
        }
    }
    assert!(anim.channels.iter().filter(|c| c.scales.is_some()).count() >= 3);
    assert_joints_at_engine(&anim, &cinf, "mp2-scale-uniform");
}

#[test]
fn scale_channels_come_back_as_the_engine_scales() {
    let (anim, cinf) = load("v2_scale");
    let (path, bytes) = glb(&anim, &cinf, "mp2-scale-roundtrip");
    validator::assert_valid(std::slice::from_ref(&path), &[]);
    let back = read_back(&bytes, &cinf);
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
    let helper = format!("{root_name} (scaled)");
    // The engine scales the root's children's offsets by its scale: that is all that stays,
    // on the root's helper (the root's own matrix is never scaled), and the offsets below it.
    let kept = channels(true);
    assert!(kept.iter().all(|(n, _)| *n != root_name), "{kept:?}");
    let on_helper: Vec<_> = kept.iter().filter(|(n, _)| *n == helper).collect();
    assert_eq!(
        on_helper,
        [&(helper.clone(), "Scale".to_string())],
        "{kept:?}"
    );
    // Without animated scale nothing of the root stays, and the animation is still valid (a
    // static pose on another joint).
    let none = channels(false);
    assert!(!none.is_empty());
    assert!(
        none.iter().all(|(n, _)| *n != root_name && *n != helper),
        "{none:?}"
    );
}

/// The skin's joint names and the scale keys (glTF axes) the animation gives `node`.
fn helper_keys(bytes: &[u8], name: &str) -> Vec<[f32; 3]> {
    let g = gltf::Gltf::from_slice(bytes).unwrap();
    let skin = g.skins().next().unwrap();
    let helper = skin
        .joints()
        .find(|j| j.name() == Some(name))
        .unwrap_or_else(|| panic!("no joint {name}"));
    let a = g.animations().next().unwrap();
    let ch = a
        .channels()
        .find(|c| c.target().node().index() == helper.index())
        .expect("the helper is keyed");
    let reader = ch.reader(|_| Some(&g.blob.as_ref().unwrap()[..]));
    let Some(gltf::animation::util::ReadOutputs::Scales(out)) = reader.read_outputs() else {
        panic!("a scale channel");
    };
    out.collect()
}

fn skin_joint_names(bytes: &[u8]) -> Vec<String> {
    let g = gltf::Gltf::from_slice(bytes).unwrap();
    let skin = g.skins().next().unwrap();
    skin.joints()
        .map(|j| j.name().unwrap_or("").to_string())
        .collect()
}

#[test]
fn scale_helpers_carry_what_a_node_cannot() {
    let (anim, cinf) = load("v2_scale");
    let names = retro_anim_gltf::joint_names(&cinf);
    let name = |id: u32| names.iter().find(|(i, _)| *i == id).unwrap().1.clone();
    let bones = cinf.build_order.len();
    let keys = anim.frames.len();
    let even = |k: usize| [0.5 + 0.1 * k as f32; 3];
    let uneven = |k: usize| [0.5 + 0.1 * k as f32, 2.0, 1.0];
    for (label, root_scale) in [
        ("even", &even as &dyn Fn(usize) -> [f32; 3]),
        ("uneven", &uneven),
    ] {
        let mut scaled = anim.clone();
        let root = scaled.channels.iter_mut().find(|c| c.bone_id == 0).unwrap();
        root.scales = Some((0..keys).map(root_scale).collect());
        let (path, bytes) = glb(&scaled, &cinf, &format!("mp2-scale-helpers-{label}"));
        validator::assert_valid(std::slice::from_ref(&path), &[]);
        // The CINF's joints, then the helpers: bone 1 has uneven scale and children (3, 4),
        // so its node carries no scale and `(scaled)` holds it; the root's own matrix is never
        // scaled, so its scale is on a helper too, either way.
        let joints = skin_joint_names(&bytes);
        assert_eq!(joints.len(), bones + 2, "{label}: {joints:?}");
        assert!(
            joints.contains(&format!("{} (scaled)", name(1))),
            "{label}: {joints:?}"
        );
        let got = helper_keys(&bytes, &format!("{} (scaled)", name(0)));
        assert_eq!(got.len(), keys);
        for (k, s) in got.iter().enumerate() {
            let want = UpAxis::Y.scale(root_scale(k));
            assert!(
                (0..3).all(|i| (s[i] - want[i]).abs() < 1e-6),
                "{label} key {k}: {s:?}"
            );
        }
        // The import skips the helpers and reads every scale back.
        let back = read_back(&bytes, &cinf);
        assert!(
            back.unmapped_joints.is_empty(),
            "{:?}",
            back.unmapped_joints
        );
        for c in scaled.channels.iter().filter(|c| c.scales.is_some()) {
            let want = c.scales.as_ref().unwrap();
            let have = back
                .animation
                .channel(c.bone_id)
                .unwrap()
                .scales
                .as_ref()
                .unwrap();
            for (k, &f) in scaled.frames.iter().enumerate() {
                let (w, h) = (want[k], have[f as usize]);
                assert!(
                    (0..3).all(|i| (h[i] - w[i]).abs() < 1e-5 * w[i].abs().max(1.0)),
                    "{label} bone {} key {k}: {h:?} vs {w:?}",
                    c.bone_id
                );
            }
        }
    }
    // Even scales need no helper below the root.
    let mut even_only = anim.clone();
    for c in &mut even_only.channels {
        for v in c.scales.iter_mut().flatten() {
            *v = [v[0]; 3];
        }
    }
    let (_, bytes) = glb(&even_only, &cinf, "mp2-scale-no-helper");
    assert_eq!(skin_joint_names(&bytes).len(), bones);
}

/// Every joint of `anim`'s export (named `test`) sits where the engine's animated-scale pose
/// puts it, at every key; the file is valid glTF.
fn assert_joints_at_engine(anim: &Animation, cinf: &Cinf, test: &str) {
    let (path, _) = glb(anim, cinf, test);
    validator::assert_valid(std::slice::from_ref(&path), &[]);
    let times = key_times(anim);
    let rig = Rig::new(cinf);
    let opts = PoseOptions {
        mode: PoseMode::Baked,
        ..PoseOptions::default()
    };
    let file = joint_positions(&path, "clip", &times);
    let mut checked = 0;
    for (&t, joints) in times.iter().zip(&file) {
        for (b, (_, p)) in rig.pose(anim, t, &opts).iter().zip(joints) {
            let p = UpAxis::Y.position_to_model([p[0] as f32, p[1] as f32, p[2] as f32]);
            let d = (0..3)
                .map(|k| (p[k] - b.model_translation_scaled[k]).abs())
                .fold(0.0, f32::max);
            assert!(
                d < 1e-5,
                "{test} t={t} bone {}: {p:?} vs {:?}",
                b.id,
                b.model_translation_scaled
            );
            checked += 1;
        }
    }
    assert_eq!(checked, times.len() * cinf.build_order.len());
}

#[test]
fn unevenly_scaled_joints_sit_where_the_engine_puts_them() {
    let (anim, cinf) = load("v2_scale");
    assert_joints_at_engine(&anim, &cinf, "mp2-scale-uneven");
}

#[test]
fn a_zero_scale_collapses_only_the_offsets() {
    // Bone 1 (parent of 3 and 4) at scale 0 on one key: the engine puts its children on it
    // there, and keeps their own matrices; a glTF node at scale 0 would collapse everything
    // below it, so the scale goes to bone 1's helper.
    let (mut anim, cinf) = load("v2_scale");
    let c = anim.channels.iter_mut().find(|c| c.bone_id == 1).unwrap();
    let s = c.scales.as_mut().unwrap();
    for v in s.iter_mut() {
        *v = [v[0]; 3];
    }
    s[2] = [0.0; 3];
    assert_joints_at_engine(&anim, &cinf, "mp2-scale-zero");
    let (_, bytes) = glb(&anim, &cinf, "mp2-scale-zero-names");
    let name = retro_anim_gltf::joint_names(&cinf)[1].1.clone();
    assert!(skin_joint_names(&bytes).contains(&format!("{name} (scaled)")));
    // The import gets the zero back; bone 3's offset there is gone from the file (any offset
    // poses alike at scale 0) and comes back as its rest offset.
    let back = read_back(&bytes, &cinf).animation;
    let frame = anim.frames[2] as usize;
    assert_eq!(
        back.channel(1).unwrap().scales.as_ref().unwrap()[frame],
        [0.0; 3]
    );
    let t3 = back.channel(3).unwrap().translations.as_ref().unwrap()[frame];
    let rest = cinf.rest_offset(3);
    assert!(
        (0..3).all(|k| (t3[k] - rest[k]).abs() < 1e-6),
        "{t3:?} vs {rest:?}"
    );
}
