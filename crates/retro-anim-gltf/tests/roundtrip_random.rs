//! Random animations of both games through glTF: every channel the file animates comes back
//! from a default export, rotations bit for bit (up to sign), translations exactly, Echoes
//! scales to float rounding, and bones it leaves alone stay unanimated; and at the keys the
//! file's joints sit where the engine's pose puts them, Echoes' uniform scales included, and
//! the character's own mesh is skinned where the engine skins it (Echoes' scale included, but
//! for the root's own); a file whose joints have other rest frames (as Blender's bones do)
//! imports as ours does.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use proptest::prelude::*;
use retro_anim::animation::{Animation, Channel};
use retro_anim::cinf::Cinf;
use retro_anim::cmdl::Cmdl;
use retro_anim::cskr::{bone_transforms_scaled, Cskr};
use retro_anim::pose::{PoseMode, PoseOptions, Rig};
use retro_anim::sample::key_times;
use retro_anim::{DecodeMode, Game, Quat, Vec3};
use retro_anim_gltf::import::{import, ImportOptions};
use retro_anim_gltf::{
    export, export_character, AnimationSource, CharacterModel, ExportOptions, UpAxis,
};
use std::sync::OnceLock;

/// The Metroid Prime humanoid and the Echoes Warden.
fn skeleton(game: Game) -> &'static Cinf {
    static CINFS: OnceLock<[Cinf; 2]> = OnceLock::new();
    let [mp1, mp2] = CINFS.get_or_init(|| {
        let read =
            |set, name, game| Cinf::parse(&test_support::vector_bytes(set, name), game).unwrap();
        [
            read("vectors-character", "humanoid.cinf", Game::Mp1),
            read("vectors-echoes-character", "warden.cinf", Game::Mp2),
        ]
    });
    match game {
        Game::Mp1 => mp1,
        Game::Mp2 => mp2,
    }
}

/// The humanoid's and the Warden's model and skin.
fn model(game: Game) -> &'static (Cmdl, Cskr) {
    static MODELS: OnceLock<[(Cmdl, Cskr); 2]> = OnceLock::new();
    let [mp1, mp2] = MODELS.get_or_init(|| {
        let read = |set, name: &str, game| {
            let cmdl = Cmdl::parse(
                &test_support::vector_bytes(set, &format!("{name}.cmdl")),
                game,
            );
            let cskr = Cskr::parse(
                &test_support::vector_bytes(set, &format!("{name}.cskr")),
                game,
            );
            (cmdl.unwrap(), cskr.unwrap())
        };
        [
            read("vectors-character", "humanoid", Game::Mp1),
            read("vectors-echoes-character", "warden", Game::Mp2),
        ]
    });
    match game {
        Game::Mp1 => mp1,
        Game::Mp2 => mp2,
    }
}

fn unit_quat() -> impl Strategy<Value = Quat> {
    // Near 180° (w ≈ 0) and near the identity as well as anywhere.
    prop_oneof![
        prop::array::uniform4(-1.0f32..1.0),
        (prop::array::uniform3(-1.0f32..1.0), -1e-3f32..1e-3)
            .prop_map(|(v, w)| [w, v[0], v[1], v[2]]),
        prop::array::uniform3(-1e-2f32..1e-2).prop_map(|v| [1.0, v[0], v[1], v[2]]),
    ]
    .prop_filter_map("zero", |q| {
        let n = q.iter().map(|c| c * c).sum::<f32>().sqrt();
        (n > 1e-3).then(|| q.map(|c| c / n))
    })
}

/// One channel's tracks over `keys` keys: a translation track and (Echoes) a scale track when
/// asked, the same on every axis unless `uneven`.
fn channel(
    keys: usize,
    translated: bool,
    scaled: bool,
    uneven: bool,
) -> impl Strategy<Value = Channel> {
    let rotations = prop::collection::vec(unit_quat(), keys);
    let translations = prop::collection::vec(prop::array::uniform3(-50.0f32..50.0), keys);
    let scales = prop::collection::vec(prop::array::uniform3(0.25f32..4.0), keys);
    (rotations, translations, scales).prop_map(move |(r, t, s)| Channel {
        rotations: r,
        translations: translated.then_some(t),
        scales: scaled.then(|| {
            s.iter()
                .map(|&v| if uneven { v } else { [v[0]; 3] })
                .collect::<Vec<Vec3>>()
        }),
        ..Channel::default()
    })
}

/// A version 0 animation of `game` on a random set of its skeleton's bones (Echoes: the first
/// C joints, as its channels are), every frame keyed.
fn animation() -> impl Strategy<Value = Animation> {
    (
        prop_oneof![Just(Game::Mp1), Just(Game::Mp2)],
        2usize..10,
        prop_oneof![
            Just(1.0f32 / 30.0),
            Just(1.0f32 / 60.0),
            Just(1.0f32 / 24.0)
        ],
        any::<u64>(),
    )
        .prop_flat_map(|(game, keys, interval, pick)| {
            let cinf = skeleton(game);
            let ids: Vec<u32> = match game {
                Game::Mp1 => cinf
                    .build_order
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| pick >> (i % 64) & 1 == 1 || *i == 0)
                    .map(|(_, &id)| id)
                    .collect(),
                Game::Mp2 => (0..=(pick % cinf.bones.len() as u64) as u32).collect(),
            };
            let channels: Vec<_> = ids
                .iter()
                .enumerate()
                .map(|(n, _)| {
                    let bits = pick.rotate_left(n as u32 * 3);
                    let scaled = game == Game::Mp2 && bits & 2 == 2;
                    channel(keys, bits & 1 == 1, scaled, bits & 4 == 4)
                })
                .collect();
            (Just((game, keys, interval, ids)), channels)
        })
        .prop_map(|((game, keys, interval, ids), channels)| Animation {
            game,
            format_version: 0,
            duration: interval * (keys - 1) as f32,
            interval,
            root_bone_id: game.root_bone(),
            frames: (0..keys as u32).collect(),
            channels: ids
                .into_iter()
                .zip(channels)
                .map(|(bone_id, c)| Channel { bone_id, ..c })
                .collect(),
            ..Animation::default()
        })
}

/// `anim` as the document's one animation, named `clip`.
fn source(anim: &Animation) -> AnimationSource<'_> {
    AnimationSource {
        name: "clip".into(),
        source: "clip.anim".into(),
        animation: anim,
        decode_mode: DecodeMode::Engine,
        events: None,
    }
}

fn glb(anim: &Animation, in_place: bool) -> Vec<u8> {
    let src = source(anim);
    let options = ExportOptions {
        in_place,
        ..ExportOptions::default()
    };
    export(skeleton(anim.game), &[src], &options)
        .unwrap()
        .to_glb()
        .unwrap()
}

/// A point of the file (Y up) in Retro axes, when it is further than 2e-5 of the engine's
/// point's size from it.
fn far_from(file: [f64; 3], engine: Vec3) -> Option<Vec3> {
    let got = UpAxis::Y.position_to_model(file.map(|c| c as f32));
    let reach = engine.iter().fold(1.0f32, |m, c| m.max(c.abs()));
    (0..3)
        .any(|k| (got[k] - engine[k]).abs() > 2e-5 * reach)
        .then_some(got)
}

fn no_files(uri: &str) -> Result<Vec<u8>, String> {
    Err(format!("{uri}: no files in this test"))
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: test_support::proptest_cases(96),
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_channel_comes_back_from_a_default_export(anim in animation()) {
        let cinf = skeleton(anim.game);
        let glb = glb(&anim, false);
        let back = import(&glb, &no_files, cinf, &ImportOptions::default()).unwrap().remove(0);
        let back = back.animation;
        prop_assert_eq!(back.game, anim.game);
        prop_assert_eq!(&back.frames, &anim.frames);
        for ch in &anim.channels {
            let got = back.channel(ch.bone_id);
            prop_assert!(got.is_some(), "bone {} lost", ch.bone_id);
            let got = got.unwrap();
            for (k, (q, want)) in got.rotations.iter().zip(&ch.rotations).enumerate() {
                prop_assert!(
                    q == want || *q == want.map(|c| -c),
                    "bone {} key {}: {:?} vs {:?}", ch.bone_id, k, q, want
                );
            }
            // Below a bone whose scale is on a helper (uneven, or the root) the file keys each
            // offset times the parent's scale and the import divides it back: an ulp at most.
            let helper_parent = skeleton(anim.game)
                .parent_of(ch.bone_id)
                .and_then(|p| anim.channel(p))
                .is_some_and(|p| p.scales.is_some());
            match (&got.translations, &ch.translations) {
                (Some(g), Some(w)) if helper_parent => {
                    for (a, b) in g.iter().flatten().zip(w.iter().flatten()) {
                        prop_assert!((a - b).abs() <= 2.0 * f32::EPSILON * b.abs(), "bone {}: {} vs {}", ch.bone_id, a, b);
                    }
                }
                (g, w) => prop_assert_eq!(g, w, "bone {}", ch.bone_id),
            }
            match (&ch.scales, &got.scales) {
                (None, None) => {}
                // The file holds each scale over its parent's and the import multiplies back
                // down the chain: an f32 division and product per level, so a few ulps.
                (Some(want), Some(have)) => {
                    for (k, (w, h)) in want.iter().zip(have).enumerate() {
                        for j in 0..3 {
                            prop_assert!(
                                (w[j] - h[j]).abs() <= 8.0 * f32::EPSILON * w[j].abs(),
                                "bone {} key {}: scale {:?} vs {:?}", ch.bone_id, k, h, w
                            );
                        }
                    }
                }
                (w, h) => prop_assert!(false, "bone {}: scale {:?} came back as {:?}", ch.bone_id, w, h),
            }
        }
        // Bones the file leaves alone come back unanimated: identity, no translation or scale.
        for got in back.channels.iter().filter(|c| anim.channel(c.bone_id).is_none()) {
            prop_assert!(
                got.rotations.iter().all(|q| *q == [1.0, 0.0, 0.0, 0.0]),
                "bone {} gained a rotation", got.bone_id
            );
            prop_assert!(got.translations.is_none(), "bone {} gained a translation", got.bone_id);
            prop_assert!(got.scales.is_none(), "bone {} gained a scale", got.bone_id);
        }
    }

    #[test]
    fn joints_sit_where_the_engine_puts_them_at_the_keys(anim in animation(), in_place: bool) {
        let path = test_support::out_dir("roundtrip-random").join("clip.glb");
        std::fs::write(&path, glb(&anim, in_place)).unwrap();
        let times = key_times(&anim);
        let file = test_support::gltf_skin::joint_positions(&path, "clip", &times);
        let rig = Rig::new(skeleton(anim.game));
        // In place, the root-motion bone stays where the engine poses it; else it moves.
        let mode = if in_place { PoseMode::Engine } else { PoseMode::Baked };
        let options = PoseOptions { mode, ..PoseOptions::default() };
        for (&t, joints) in times.iter().zip(&file) {
            let pose = rig.pose(&anim, t, &options);
            for (b, (_, p)) in pose.iter().zip(joints) {
                let want = b.model_translation_scaled;
                let got = far_from(*p, want);
                prop_assert!(got.is_none(), "t={} bone {}: {:?} vs {:?}", t, b.id, got, want);
            }
            // Echoes' scale helper joints follow the CINF's in the skin, each at its bone; a
            // scaled root always has one.
            prop_assert!(joints.len() >= pose.len());
            let mut root_helper = false;
            for (name, p) in &joints[pose.len()..] {
                let bone = name.strip_suffix(" (scaled)");
                let k = joints.iter().position(|(n, _)| Some(n.as_str()) == bone);
                prop_assert!(k.is_some(), "{} is no helper", name);
                let b = &pose[k.unwrap()];
                root_helper |= b.id == anim.root_bone_id;
                let got = far_from(*p, b.model_translation_scaled);
                prop_assert!(got.is_none(), "t={} {}: {:?}", t, name, got);
            }
            let root_scaled = anim.channel(anim.root_bone_id).is_some_and(|c| c.scales.is_some());
            prop_assert_eq!(root_helper, root_scaled);
        }
    }

    #[test]
    fn the_model_is_skinned_where_the_engine_skins_it_at_the_keys(
        anim in animation(),
        in_place: bool,
    ) {
        let cinf = skeleton(anim.game);
        let (cmdl, cskr) = model(anim.game);
        let character = CharacterModel {
            cmdl,
            cskr,
            name: "model",
            model_source: None,
            skin_source: None,
        };
        let src = source(&anim);
        let options = ExportOptions { in_place, ..ExportOptions::default() };
        let doc = export_character(cinf, Some(&character), &[src], &options).unwrap();
        let path = test_support::out_dir("roundtrip-random-skin").join("skinned.glb");
        std::fs::write(&path, doc.to_glb().unwrap()).unwrap();
        let times = key_times(&anim);
        let skinned = test_support::gltf_skin::skin_glb(&path, "clip", &times);
        let surfaces = test_support::gltf_skin::drawn_surfaces(cmdl);
        prop_assert!(!surfaces.is_empty() && skinned.len() == surfaces.len());
        let rig = Rig::new(cinf);
        let mode = if in_place { PoseMode::Engine } else { PoseMode::Baked };
        let options = PoseOptions { mode, ..PoseOptions::default() };
        for (ti, &t) in times.iter().enumerate() {
            let bones = bone_transforms_scaled(&rig.pose(&anim, t, &options));
            let engine = cskr.skin_positions_scaled(&cmdl.positions, cinf, &bones);
            for (prim, surface) in skinned.iter().zip(&surfaces) {
                for (v, sv) in prim.iter().zip(&surface.vertices) {
                    let want = engine[sv.position_index as usize];
                    let got = far_from(v.posed[ti], want);
                    prop_assert!(
                        got.is_none(),
                        "t={} vertex {}: {:?} vs {:?}", t, sv.position_index, got, want
                    );
                }
            }
        }
    }

    #[test]
    fn joints_with_other_rest_frames_import_the_same(
        anim in animation(),
        frames in prop::collection::vec(unit_quat(), 64),
    ) {
        let glb = glb(&anim, false);
        let turned = turn_joint_frames(&glb, &frames);
        let cinf = skeleton(anim.game);
        let read = |bytes: &[u8]| {
            import(bytes, &no_files, cinf, &ImportOptions::default()).unwrap().remove(0).animation
        };
        let (want, got) = (read(&glb), read(&turned));
        prop_assert_eq!(&got.frames, &want.frames);
        for w in &want.channels {
            let g = got.channel(w.bone_id);
            prop_assert!(g.is_some(), "bone {} lost", w.bone_id);
            let g = g.unwrap();
            for (k, (a, b)) in g.rotations.iter().zip(&w.rotations).enumerate() {
                let dot: f32 = (0..4).map(|i| a[i] * b[i]).sum();
                prop_assert!(dot.abs() >= 1.0 - 1e-5, "bone {} key {}: {:?} vs {:?}", w.bone_id, k, a, b);
            }
            match (&w.translations, &g.translations) {
                (None, None) => {}
                (Some(wt), Some(gt)) => {
                    for (a, b) in gt.iter().zip(wt) {
                        let reach = b.iter().fold(1.0f32, |m, c| m.max(c.abs()));
                        for i in 0..3 {
                            prop_assert!((a[i] - b[i]).abs() <= 1e-4 * reach, "bone {}: {:?} vs {:?}", w.bone_id, a, b);
                        }
                    }
                }
                (w2, g2) => prop_assert!(false, "bone {}: translation {:?} came back as {:?}", w.bone_id, w2.is_some(), g2.is_some()),
            }
            match (&w.scales, &g.scales) {
                (None, None) => {}
                (Some(ws), Some(gs)) => {
                    for (a, b) in gs.iter().zip(ws) {
                        for i in 0..3 {
                            prop_assert!((a[i] - b[i]).abs() <= 1e-5 * b[i].abs(), "bone {}: scale {:?} vs {:?}", w.bone_id, a, b);
                        }
                    }
                }
                (w2, g2) => prop_assert!(false, "bone {}: scale {:?} came back as {:?}", w.bone_id, w2.is_some(), g2.is_some()),
            }
        }
    }
}

/// `glb` with each joint's frame turned by `frames[joint]` (a rotation about the joint, as a
/// bone's roll in Blender): the rest rotations, every rotation and translation key and the
/// inverse bind matrices change, the world pose does not.
fn turn_joint_frames(glb: &[u8], frames: &[Quat]) -> Vec<u8> {
    use glam::{DMat3, DMat4, DQuat, DVec3};
    let parsed = gltf::binary::Glb::from_slice(glb).unwrap();
    let mut root: retro_anim_gltf::gltf_json::Root = serde_json::from_slice(&parsed.json).unwrap();
    let mut bin = parsed.bin.unwrap().into_owned();
    let joints: Vec<usize> = root.skins[0].joints.iter().map(|j| j.value()).collect();
    use retro_anim_gltf::gltf_json::animation::Property;
    use retro_anim_gltf::gltf_json::validation::Checked;
    let targets: Vec<(usize, Property, usize)> = root
        .animations
        .iter()
        .flat_map(|a| {
            a.channels.iter().filter_map(|ch| match &ch.target.path {
                Checked::Valid(p) => Some((
                    ch.target.node.value(),
                    *p,
                    a.samplers[ch.sampler.value()].output.value(),
                )),
                Checked::Invalid => None,
            })
        })
        .collect();
    // The floats an accessor holds: (start in the bin, count × components).
    let span = |root: &retro_anim_gltf::gltf_json::Root, a: usize, n: usize| {
        let acc = &root.accessors[a];
        let view = &root.buffer_views[acc.buffer_view.unwrap().value()];
        let start = view.byte_offset.map_or(0, |o| o.0 as usize)
            + acc.byte_offset.map_or(0, |o| o.0 as usize);
        (start, acc.count.0 as usize * n)
    };
    let get =
        |bin: &[u8], at: usize| f64::from(f32::from_le_bytes(bin[at..at + 4].try_into().unwrap()));
    let put = |bin: &mut [u8], at: usize, v: f64| {
        bin[at..at + 4].copy_from_slice(&(v as f32).to_le_bytes())
    };
    // A non-uniform scale stays a scale (diagonal) only in a frame turned by an axis
    // permutation, as Blender's bones are (the joint's local matrix becomes C⁻¹ · S · C).
    let mut non_uniform = vec![false; root.nodes.len()];
    for &(node, property, output) in &targets {
        if property == Property::Scale {
            let (start, n) = span(&root, output, 3);
            non_uniform[node] |= (0..n).step_by(3).any(|k| {
                let v: Vec<f64> = (0..3).map(|i| get(&bin, start + 4 * (k + i))).collect();
                (v[0] - v[1]).abs() > 1e-6 * v[0].abs() || (v[1] - v[2]).abs() > 1e-6 * v[1].abs()
            });
        }
    }
    let mut turn: Vec<DQuat> = vec![DQuat::IDENTITY; root.nodes.len()];
    for (n, &j) in joints.iter().enumerate() {
        let [w, x, y, z] = frames[n % frames.len()].map(f64::from);
        let q = DQuat::from_xyzw(x, y, z, w).normalize();
        turn[j] = if non_uniform[j] {
            nearest_axis_turn(q)
        } else {
            q
        };
    }
    let mut parent = vec![None; root.nodes.len()];
    for (i, node) in root.nodes.iter().enumerate() {
        for c in node.children.iter().flatten() {
            parent[c.value()] = Some(i);
        }
    }
    let up = |i: usize| parent[i].map_or(DQuat::IDENTITY, |p| turn[p]);
    for &j in &joints {
        let (c, p) = (turn[j], up(j));
        let node = &mut root.nodes[j];
        let r = node.rotation.map_or(DQuat::IDENTITY, |r| {
            DQuat::from_xyzw(
                f64::from(r.0[0]),
                f64::from(r.0[1]),
                f64::from(r.0[2]),
                f64::from(r.0[3]),
            )
        });
        let r = p.inverse() * r * c;
        node.rotation = Some(retro_anim_gltf::gltf_json::scene::UnitQuaternion([
            r.x as f32, r.y as f32, r.z as f32, r.w as f32,
        ]));
        if let Some(t) = node.translation {
            let t = p.inverse() * DVec3::new(f64::from(t[0]), f64::from(t[1]), f64::from(t[2]));
            node.translation = Some([t.x as f32, t.y as f32, t.z as f32]);
        }
    }
    for (node, property, output) in targets {
        let (c, p) = (turn[node], up(node));
        match property {
            Property::Rotation => {
                let (start, n) = span(&root, output, 4);
                for k in (0..n).step_by(4) {
                    let at = |i: usize| start + 4 * (k + i);
                    let q = DQuat::from_xyzw(
                        get(&bin, at(0)),
                        get(&bin, at(1)),
                        get(&bin, at(2)),
                        get(&bin, at(3)),
                    );
                    let q = p.inverse() * q * c;
                    for (i, v) in [q.x, q.y, q.z, q.w].into_iter().enumerate() {
                        put(&mut bin, at(i), v);
                    }
                }
            }
            Property::Translation => {
                let (start, n) = span(&root, output, 3);
                for k in (0..n).step_by(3) {
                    let at = |i: usize| start + 4 * (k + i);
                    let t = p.inverse()
                        * DVec3::new(get(&bin, at(0)), get(&bin, at(1)), get(&bin, at(2)));
                    for (i, v) in [t.x, t.y, t.z].into_iter().enumerate() {
                        put(&mut bin, at(i), v);
                    }
                }
            }
            Property::Scale => {
                let (start, n) = span(&root, output, 3);
                for k in (0..n).step_by(3) {
                    let at = |i: usize| start + 4 * (k + i);
                    let s = DVec3::new(get(&bin, at(0)), get(&bin, at(1)), get(&bin, at(2)));
                    let m = DMat3::from_quat(c.inverse())
                        * DMat3::from_diagonal(s)
                        * DMat3::from_quat(c);
                    for (i, v) in [m.x_axis.x, m.y_axis.y, m.z_axis.z].into_iter().enumerate() {
                        put(&mut bin, at(i), v);
                    }
                }
            }
            _ => {}
        }
    }
    let ibm = root.skins[0].inverse_bind_matrices.unwrap().value();
    let (start, _) = span(&root, ibm, 16);
    for (n, &j) in joints.iter().enumerate() {
        let at = |i: usize| start + 4 * (16 * n + i);
        let m: Vec<f64> = (0..16).map(|i| get(&bin, at(i))).collect();
        let m = DMat4::from_quat(turn[j].inverse()) * DMat4::from_cols_slice(&m);
        for (i, v) in m.to_cols_array().into_iter().enumerate() {
            put(&mut bin, at(i), v);
        }
    }
    let json = serde_json::to_vec(&root).unwrap();
    let pad = |n: usize| n.div_ceil(4) * 4;
    let length = (12 + 8 + pad(json.len()) + 8 + pad(bin.len())) as u32;
    gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length,
        },
        json: json.into(),
        bin: Some(bin.into()),
    }
    .to_vec()
    .unwrap()
}

/// The rotation among the 24 that permute the axes (with signs) nearest to `q`.
fn nearest_axis_turn(q: glam::DQuat) -> glam::DQuat {
    use glam::{DMat3, DQuat, DVec3};
    let axes = [
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        -DVec3::X,
        -DVec3::Y,
        -DVec3::Z,
    ];
    let mut best = (f64::NEG_INFINITY, DQuat::IDENTITY);
    for &x in &axes {
        for &y in &axes {
            if x.dot(y) != 0.0 {
                continue;
            }
            let r = DQuat::from_mat3(&DMat3::from_cols(x, y, x.cross(y)));
            let d = r.dot(q).abs();
            if d > best.0 {
                best = (d, r);
            }
        }
    }
    best.1
}

/// A zero scale through the model-space path (joints with their own rest frames, as Blender
/// writes them): the bone's matrix has no rotation there, but the zero comes back, and so do
/// the other keys.
#[test]
fn a_zero_scale_comes_back_through_turned_joint_frames() {
    let cinf = skeleton(Game::Mp2);
    let keys = 3;
    let ids: Vec<u32> = (0..4).collect();
    let turn = |k: usize, a: f32| {
        let (s, c) = (a * (k + 1) as f32).sin_cos();
        [c, s * 0.6, 0.0, s * 0.8]
    };
    let channels = ids
        .iter()
        .map(|&id| Channel {
            bone_id: id,
            rotations: (0..keys).map(|k| turn(k, 0.1 * id as f32 + 0.2)).collect(),
            translations: None,
            scales: (id == 1).then(|| vec![[1.5, 0.5, 1.0], [0.0; 3], [1.0, 2.0, 0.75]]),
            ..Channel::default()
        })
        .collect();
    let anim = Animation {
        game: Game::Mp2,
        format_version: 0,
        duration: 2.0 / 30.0,
        interval: 1.0 / 30.0,
        root_bone_id: 0,
        frames: (0..keys as u32).collect(),
        channels,
        ..Animation::default()
    };
    let glb = glb(&anim, false);
    // Quarter turns: an uneven scale stays a scale in a frame turned that way.
    let frames = [
        [0.0, 0.0, 0.0, 1.0],
        [0.5f32.sqrt(), 0.5f32.sqrt(), 0.0, 0.0],
    ];
    let turned = turn_joint_frames(&glb, &frames);
    let read = |bytes: &[u8]| {
        import(bytes, &no_files, cinf, &ImportOptions::default())
            .unwrap()
            .remove(0)
            .animation
    };
    let (want, got) = (read(&glb), read(&turned));
    let (w, g) = (
        want.channel(1).unwrap().scales.as_ref().unwrap(),
        got.channel(1).unwrap().scales.as_ref().unwrap(),
    );
    assert_eq!(w[1], [0.0; 3]);
    for (k, (a, b)) in g.iter().zip(w).enumerate() {
        assert!(
            (0..3).all(|i| (a[i] - b[i]).abs() <= 1e-5 * b[i].abs().max(1.0)),
            "key {k}: {a:?} vs {b:?}"
        );
    }
}
