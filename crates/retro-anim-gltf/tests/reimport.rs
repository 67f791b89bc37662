//! Exports the test vectors, re-imports them with the Rust `gltf` crate and checks the structure
//! (node count, joint order, names, rest pose, inverse bind matrices, accessor min/max, sampler
//! inputs = keyed times, unit and continuous quaternions) and the motion (the re-imported node
//! hierarchy, evaluated at every key, lands every joint where `retro_anim::pose` puts it). Every
//! file written here also goes through the Khronos validator.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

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
use std::path::{Path, PathBuf};
use test_support::validator::{self, assert_valid};

fn data(dir: &str, name: &str) -> Vec<u8> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests-data")
        .join(dir)
        .join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn out_dir(test: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("gltf-reimport")
        .join(test);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every shared vector that comes with its skeleton.
const CASES: &[(&str, &str, &str)] = test_support::MP1_SKELETON_CASES;

/// Vectors without a skeleton of their own: posed on a chain of their animated bones.
const UNSKINNED: &[&str] = &[
    "v0_medium.anim",
    "v0_untranslated_first.anim",
    "v2_rds_basic.anim",
    "v2_rds_gaps.anim",
    "v2_mf_random.anim",
    "v2_edge_k1.anim",
    "v2_edge_width0.anim",
];

fn load(dir: &str, anim: &str, cinf: &str) -> (Animation, Cinf) {
    let a = Anim::parse(&data(dir, anim), retro_anim::Game::Mp1)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let c = Cinf::parse(&data(dir, cinf), retro_anim::Game::Mp1).unwrap();
    (a, c)
}

/// A skeleton for an animation that has none: bone 3 at the origin, then every animated bone
/// in a chain, 0.3 apart along +Z.
fn chain_cinf(anim: &Animation) -> Cinf {
    let mut ids = vec![ROOT_MOTION_BONE];
    ids.extend(
        anim.channels
            .iter()
            .map(|c| c.bone_id)
            .filter(|&id| id != ROOT_MOTION_BONE && id != 2),
    );
    let bones = ids
        .iter()
        .enumerate()
        .map(|(i, &id)| Bone {
            rotations: None,
            id,
            parent_id: if i == 0 { 2 } else { ids[i - 1] },
            origin: [0.05 * i as f32, 0.0, 0.3 * i as f32],
            linked_ids: vec![],
        })
        .collect();
    Cinf {
        bones,
        build_order: ids,
        ..Cinf::default()
    }
}

fn src<'a>(name: &str, anim: &'a Animation) -> AnimationSource<'a> {
    AnimationSource {
        name: name.trim_end_matches(".anim").to_string(),
        source: name.to_string(),
        animation: anim,
        decode_mode: DecodeMode::Engine,
        events: None,
    }
}

/// Export options for a pose mode: engine mode is the in-place export (the root-motion bone
/// keeps its rest pose), baked mode keeps its channel.
fn opts(axis: UpAxis, sampling: Sampling, mode: PoseMode) -> ExportOptions {
    ExportOptions {
        up_axis: axis,
        sampling,
        in_place: mode == PoseMode::Engine,
        ..ExportOptions::default()
    }
}

/// The pose mode an export shows: in place is the engine's pose, else bone 3 is applied.
fn pose_mode(o: &ExportOptions) -> PoseMode {
    if o.in_place {
        PoseMode::Engine
    } else {
        PoseMode::Baked
    }
}

fn reimport(doc: &GltfDocument) -> (gltf::Gltf, Vec<u8>) {
    let glb = doc.to_glb().unwrap();
    let g = gltf::Gltf::from_slice(&glb).expect("the gltf crate reads our GLB");
    let blob = g.blob.clone().expect("GLB has a BIN chunk");
    (g, blob)
}

/// The key at unit length, as the exporter writes it (unchanged when within 1e-6 of unit).
fn unit(q: [f32; 4]) -> [f32; 4] {
    let n = q.iter().map(|c| f64::from(*c).powi(2)).sum::<f64>().sqrt();
    if (n - 1.0).abs() <= 1e-6 {
        return q;
    }
    q.map(|c| (f64::from(c) / n) as f32)
}

/// The animation with every rotation key scaled to unit length, as the export writes them.
fn normalized(anim: &Animation) -> Animation {
    let mut a = anim.clone();
    for c in &mut a.channels {
        for q in &mut c.rotations {
            *q = unit(*q);
        }
    }
    a
}

fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    // q = (x, y, z, w)
    let [x, y, z, w] = q;
    let tx = 2.0 * (y * v[2] - z * v[1]);
    let ty = 2.0 * (z * v[0] - x * v[2]);
    let tz = 2.0 * (x * v[1] - y * v[0]);
    [
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    ]
}

fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let [ax, ay, az, aw] = a;
    let [bx, by, bz, bw] = b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

/// World positions of every node with animation `a` applied at key `k` (all samplers of our
/// files share one input, so key k of every channel is at the same time).
fn world_at(g: &gltf::Gltf, blob: &[u8], a: usize, k: usize) -> Vec<[f64; 3]> {
    let n = g.nodes().count();
    let mut t: Vec<[f64; 3]> = Vec::new();
    let mut r: Vec<[f64; 4]> = Vec::new();
    let mut parent = vec![None; n];
    for node in g.nodes() {
        let (tr, rot, sc) = node.transform().decomposed();
        assert_eq!(sc, [1.0, 1.0, 1.0]);
        t.push(tr.map(f64::from));
        r.push(rot.map(f64::from));
        for c in node.children() {
            parent[c.index()] = Some(node.index());
        }
    }
    let anim = g.animations().nth(a).unwrap();
    for ch in anim.channels() {
        let i = ch.target().node().index();
        let reader = ch.reader(|_| Some(blob));
        match reader.read_outputs().unwrap() {
            ReadOutputs::Rotations(q) => {
                r[i] = q.into_f32().nth(k).unwrap().map(f64::from);
            }
            ReadOutputs::Translations(v) => t[i] = v.into_iter().nth(k).unwrap().map(f64::from),
            _ => panic!("unexpected channel"),
        }
    }
    let mut world = vec![None; n];
    fn resolve(
        i: usize,
        parent: &[Option<usize>],
        t: &[[f64; 3]],
        r: &[[f64; 4]],
        world: &mut Vec<Option<([f64; 4], [f64; 3])>>,
    ) -> ([f64; 4], [f64; 3]) {
        if let Some(w) = world[i] {
            return w;
        }
        let w = match parent[i] {
            None => (r[i], t[i]),
            Some(p) => {
                let (pr, pp) = resolve(p, parent, t, r, world);
                let o = rotate(pr, t[i]);
                (qmul(pr, r[i]), [pp[0] + o[0], pp[1] + o[1], pp[2] + o[2]])
            }
        };
        world[i] = Some(w);
        w
    }
    (0..n)
        .map(|i| resolve(i, &parent, &t, &r, &mut world).1)
        .collect()
}

/// Checks one exported document against its inputs; returns the largest position error.
fn check_document(doc: &GltfDocument, cinf: &Cinf, anims: &[&Animation], o: &ExportOptions) -> f64 {
    let (g, blob) = reimport(doc);
    let order = bone_order(cinf);
    let names = joint_names(cinf);
    let roots = order
        .iter()
        .filter(|&&id| cinf.parent_of(id).is_none())
        .count();
    // Joints, the mesh node, and a common root for a forest.
    let want_nodes = order.len() + usize::from(o.bone_mesh) + usize::from(roots > 1);
    assert_eq!(g.nodes().count(), want_nodes);
    let skin = g.skins().next().unwrap();
    let joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
    assert_eq!(
        joints,
        (0..order.len()).collect::<Vec<_>>(),
        "joint i is node i"
    );
    for (i, node) in g.nodes().take(order.len()).enumerate() {
        assert_eq!(node.name(), Some(names[i].1.as_str()));
        let (tr, rot, _) = node.transform().decomposed();
        assert_eq!(rot, [0.0, 0.0, 0.0, 1.0], "identity rest rotation");
        assert_eq!(tr, o.up_axis.position(cinf.rest_offset(order[i])));
        let extras: serde_json::Value =
            serde_json::from_str(node.extras().as_ref().unwrap().get()).unwrap();
        assert_eq!(extras["bone_id"], order[i]);
    }
    // Inverse bind matrices undo the rest model positions (CINF origins).
    let ibms: Vec<[[f32; 4]; 4]> = skin
        .reader(|_| Some(&blob[..]))
        .read_inverse_bind_matrices()
        .unwrap()
        .collect();
    assert_eq!(ibms.len(), order.len());
    for (m, &id) in ibms.iter().zip(&order) {
        let origin = o.up_axis.position(cinf.bone(id).unwrap().origin);
        for k in 0..3 {
            assert!((f64::from(m[3][k]) + f64::from(origin[k])).abs() < 1e-5);
        }
        assert_eq!(m[0], [1.0, 0.0, 0.0, 0.0]);
    }
    // Declared min/max equal the stored data exactly.
    let mut bounded = 0;
    for acc in g.accessors() {
        let (Some(min), Some(max)) = (acc.min(), acc.max()) else {
            continue;
        };
        bounded += 1;
        let n = acc.dimensions().multiplicity();
        let view = acc.view().unwrap();
        let start = view.offset() + acc.offset();
        let vals: Vec<f32> = blob[start..start + acc.count() * n * 4]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        for c in 0..n {
            let col = vals.iter().skip(c).step_by(n);
            let lo = col.clone().fold(f32::INFINITY, |a, &b| a.min(b));
            let hi = col.fold(f32::NEG_INFINITY, |a, &b| a.max(b));
            // serde_json (as the gltf crate builds it) may misread the last bit of a double;
            // the validator reads them exactly. Compare at the stored f32 precision.
            assert_eq!(min[c].as_f64().unwrap() as f32, lo);
            assert_eq!(max[c].as_f64().unwrap() as f32, hi);
        }
    }
    assert!(
        bounded >= anims.len(),
        "inputs (and positions) carry bounds"
    );
    let mut worst = 0.0f64;
    let mut compared = 0usize;
    for (ai, (ganim, anim)) in g.animations().zip(anims).enumerate() {
        let times = match o.sampling {
            Sampling::Keys => key_times(anim),
            Sampling::EveryFrame => every_frame_times(anim),
        };
        let extras: serde_json::Value =
            serde_json::from_str(ganim.extras().as_ref().unwrap().get()).unwrap();
        assert_eq!(extras["format_version"], anim.format_version);
        assert_eq!(extras["looping"], serde_json::json!(anim.looping));
        assert_eq!(extras["evnt_id"], anim.evnt_id);
        assert_eq!(extras["root_bone_id"], anim.root_bone_id);
        assert_eq!(
            extras["key_interval"].as_f64().unwrap() as f32,
            anim.interval
        );
        assert!((extras["fps"].as_f64().unwrap() - anim.fps()).abs() < 1e-3);
        let mut animated = std::collections::HashSet::new();
        for ch in ganim.channels() {
            let node = ch.target().node().index();
            let bone = order[node];
            animated.insert((bone, ch.target().property() == Property::Rotation));
            assert_eq!(
                ch.sampler().interpolation(),
                gltf::animation::Interpolation::Linear
            );
            let reader = ch.reader(|_| Some(&blob[..]));
            let input: Vec<f32> = reader.read_inputs().unwrap().collect();
            assert_eq!(input, times, "sampler input = the keyed times");
            let c = anim.channel(bone).unwrap();
            match reader.read_outputs().unwrap() {
                ReadOutputs::Rotations(q) => {
                    let q: Vec<[f32; 4]> = q.into_f32().collect();
                    assert_eq!(q.len(), times.len());
                    for (k, v) in q.iter().enumerate() {
                        let n: f32 = v.iter().map(|c| c * c).sum::<f32>().sqrt();
                        assert!((n - 1.0).abs() < 2e-6, "unit quaternion");
                        if k > 0 {
                            let d: f32 = (0..4).map(|i| v[i] * q[k - 1][i]).sum();
                            assert!(d >= 0.0, "hemisphere continuity");
                        }
                        if o.sampling == Sampling::Keys {
                            // The stored key, reordered to x, y, z, w, up to sign.
                            let want = o.up_axis.rotation(unit(c.rotations[k]));
                            let d: f32 = (0..4).map(|i| v[i] * want[i]).sum();
                            assert!((d.abs() - 1.0).abs() < 1e-5, "key {k}: {v:?} vs {want:?}");
                            // Keys unit within f32 rounding travel bit for bit (up to sign).
                            if unit(c.rotations[k]) == c.rotations[k] {
                                let neg = want.map(|x| -x);
                                assert!(*v == want || *v == neg, "key {k}: {v:?} vs {want:?}");
                            }
                        }
                    }
                }
                ReadOutputs::Translations(t) => {
                    let t: Vec<[f32; 3]> = t.collect();
                    if o.sampling == Sampling::Keys {
                        let want: Vec<[f32; 3]> = c
                            .translations
                            .as_ref()
                            .unwrap()
                            .iter()
                            .map(|&p| o.up_axis.position(p))
                            .collect();
                        assert_eq!(t, want);
                    } else {
                        assert_eq!(t.len(), times.len());
                    }
                }
                _ => panic!("only rotations and translations are exported"),
            }
        }
        // Exactly the animated bones of the skeleton, bone 3 only in baked mode.
        for c in &anim.channels {
            let in_skeleton = cinf.bone(c.bone_id).is_some();
            let expect = in_skeleton && (c.bone_id != ROOT_MOTION_BONE || !o.in_place);
            assert_eq!(animated.contains(&(c.bone_id, true)), expect);
            assert_eq!(
                animated.contains(&(c.bone_id, false)),
                expect && c.translations.is_some()
            );
        }
        // Keys off unit length are renormalised, and counted in the extras.
        let off = anim
            .channels
            .iter()
            .flat_map(|c| &c.rotations)
            .filter(|q| {
                let n: f64 = q.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>().sqrt();
                (n - 1.0).abs() > 1e-6
            })
            .count();
        if !o.in_place && anim.channels.iter().all(|c| cinf.bone(c.bone_id).is_some()) {
            assert_eq!(extras["rotations_renormalized"], off);
        }
        // Evaluate the glTF at each key: joints land where the engine's pose (of the unit keys)
        // puts them.
        let unit_anim = normalized(anim);
        for (k, &t) in times.iter().enumerate() {
            let world = world_at(&g, &blob, ai, k);
            let posed = pose(&unit_anim, cinf, t, pose_mode(o), Interpolation::Engine);
            for (i, b) in posed.iter().enumerate() {
                if !b.model_translation.iter().all(|c| c.is_finite()) {
                    // The engine's slerp of exactly opposite keys is 0/0; the bake takes the
                    // short arc there and says so.
                    assert!(
                        doc.warnings.iter().any(|w| w.contains("undefined")),
                        "non-finite pose without a warning"
                    );
                    continue;
                }
                let w = world[i].map(|c| c as f32);
                let m = o.up_axis.position_to_model(w);
                for (got, want) in m.iter().zip(b.model_translation) {
                    let e = (f64::from(*got) - f64::from(want)).abs();
                    worst = worst.max(e);
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > 0 || anims.is_empty(), "poses were compared");
    worst
}

#[test]
fn every_vector_exports_reimports_and_poses_like_the_engine() {
    let dir = out_dir("vectors");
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
        let anim = Anim::parse(&data("vectors", a), retro_anim::Game::Mp1)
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
    let f = out_dir("events").join("events.glb");
    std::fs::write(&f, doc.to_glb().unwrap()).unwrap();
    assert_valid(&[f], &[]);
}

#[test]
fn several_animations_share_the_skeleton_with_unique_names() {
    let cinf = Cinf::parse(
        &data("vectors-character", "humanoid.cinf"),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    let walk = Anim::parse(
        &data("vectors-character", "humanoid_walk.anim"),
        retro_anim::Game::Mp1,
    )
    .unwrap()
    .decode(DecodeMode::Engine)
    .unwrap();
    let wave = Anim::parse(
        &data("vectors-character", "humanoid_wave.anim"),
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
    let d = out_dir("several");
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
    let d = out_dir("odd");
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

mod props {
    use super::*;
    use proptest::prelude::*;

    fn arb_cinf() -> impl Strategy<Value = Cinf> {
        (1usize..12)
            .prop_flat_map(|n| {
                (
                    proptest::collection::vec(0usize..64, n),
                    proptest::collection::vec(proptest::array::uniform3(-3.0f32..3.0), n),
                )
            })
            .prop_map(|(parents, origins)| {
                let n = parents.len();
                let bones = (0..n)
                    .map(|i| Bone {
                        rotations: None,
                        id: 3 + i as u32,
                        // Parents before children, or the sentinel.
                        parent_id: if i == 0 || parents[i] % (i + 1) == i {
                            2
                        } else {
                            3 + (parents[i] % i) as u32
                        },
                        origin: origins[i],
                        linked_ids: vec![],
                    })
                    .collect();
                Cinf {
                    bones,
                    build_order: (0..n as u32).map(|i| 3 + i).collect(),
                    ..Cinf::default()
                }
            })
    }

    fn arb_anim() -> impl Strategy<Value = Animation> {
        (
            proptest::collection::btree_set(0u32..40, 0..12),
            proptest::collection::vec((3u32..16, any::<bool>()), 0..8),
            0.001f32..0.2,
            any::<bool>(),
        )
            .prop_flat_map(|(frames, chans, interval, v0)| {
                let frames: Vec<u32> = if v0 {
                    (0..frames.len() as u32).collect()
                } else {
                    let mut f: Vec<u32> = frames.into_iter().collect();
                    if !f.is_empty() && f[0] != 0 {
                        f.insert(0, 0);
                    }
                    f
                };
                let k = frames.len();
                let channels = chans
                    .into_iter()
                    .map(move |(id, tr)| {
                        (
                            Just(id),
                            proptest::collection::vec(proptest::array::uniform4(-1.0f32..1.0), k),
                            if tr {
                                proptest::collection::vec(
                                    proptest::array::uniform3(-5.0f32..5.0),
                                    k,
                                )
                                .prop_map(Some)
                                .boxed()
                            } else {
                                Just(None).boxed()
                            },
                        )
                    })
                    .collect::<Vec<_>>();
                (Just(frames), channels, Just(interval), Just(v0))
            })
            .prop_map(|(frames, channels, interval, v0)| Animation {
                format_version: if v0 { 0 } else { 2 },
                duration: frames.last().copied().unwrap_or(0) as f32 * interval,
                interval,
                root_bone_id: 3,
                evnt_id: 7,
                looping: if v0 { None } else { Some(false) },
                frames,
                channels: channels
                    .into_iter()
                    .map(|(bone_id, rotations, translations)| {
                        chan(bone_id, rotations, translations)
                    })
                    .collect(),
                game: retro_anim::Game::Mp1,
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn random_skeletons_and_animations_export_consistently(
            cinf in arb_cinf(),
            anim in arb_anim(),
            bake in any::<bool>(),
            baked in any::<bool>(),
        ) {
            let o = opts(
                UpAxis::Y,
                if bake { Sampling::EveryFrame } else { Sampling::Keys },
                if baked { PoseMode::Baked } else { PoseMode::Engine },
            );
            let doc = export(&cinf, &[src("r", &anim)], &o).unwrap();
            let (g, blob) = reimport(&doc);
            prop_assert_eq!(g.skins().next().unwrap().joints().count(), cinf.bones.len());
            for ch in g.animations().next().unwrap().channels() {
                let r = ch.reader(|_| Some(&blob[..]));
                let input: Vec<f32> = r.read_inputs().unwrap().collect();
                prop_assert!(input.windows(2).all(|w| w[1] > w[0]));
                if let ReadOutputs::Rotations(q) = r.read_outputs().unwrap() {
                    let q: Vec<[f32; 4]> = q.into_f32().collect();
                    prop_assert_eq!(q.len(), input.len());
                    for w in q.windows(2) {
                        let d: f32 = (0..4).map(|i| w[0][i] * w[1][i]).sum();
                        prop_assert!(d >= 0.0);
                    }
                    for v in &q {
                        let n: f32 = v.iter().map(|c| c * c).sum::<f32>().sqrt();
                        prop_assert!((n - 1.0).abs() < 2e-6);
                    }
                }
            }
        }

        #[test]
        fn arbitrary_bytes_never_panic(anim in proptest::collection::vec(any::<u8>(), 0..400),
                                       cinf in proptest::collection::vec(any::<u8>(), 0..400)) {
            if let (Ok(a), Ok(c)) = (Anim::parse(&anim, retro_anim::Game::Mp1), Cinf::parse(&cinf, retro_anim::Game::Mp1)) {
                if let Ok(a) = a.decode(DecodeMode::Engine) {
                    for sampling in [Sampling::Keys, Sampling::EveryFrame] {
                        let o = opts(UpAxis::Y, sampling, PoseMode::Baked);
                        if let Ok(doc) = export(&c, &[src("x", &a)], &o) {
                            prop_assert!(doc.to_glb().is_ok());
                        }
                    }
                }
            }
        }
    }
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
    let f = out_dir("broken").join("broken.glb");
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
