//! What every re-import test shares: the vectors, export options, and the check of one
//! exported document against the engine's pose.

use super::*;

/// Every shared vector that comes with its skeleton.
pub(crate) const CASES: &[(&str, &str, &str)] = test_support::MP1_SKELETON_CASES;

/// Vectors without a skeleton of their own: posed on a chain of their animated bones.
pub(crate) const UNSKINNED: &[&str] = &[
    "v0_medium.anim",
    "v0_untranslated_first.anim",
    "v2_rds_basic.anim",
    "v2_rds_gaps.anim",
    "v2_mf_random.anim",
    "v2_edge_k1.anim",
    "v2_edge_width0.anim",
];

pub(crate) fn load(dir: &str, anim: &str, cinf: &str) -> (Animation, Cinf) {
    let a = Anim::parse(
        &test_support::vector_bytes(dir, anim),
        retro_anim::Game::Mp1,
    )
    .unwrap()
    .decode(DecodeMode::Engine)
    .unwrap();
    let c = Cinf::parse(
        &test_support::vector_bytes(dir, cinf),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    (a, c)
}

/// A skeleton for an animation that has none: bone 3 at the origin, then every animated bone
/// in a chain, 0.3 apart along +Z.
pub(crate) fn chain_cinf(anim: &Animation) -> Cinf {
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

pub(crate) fn src<'a>(name: &str, anim: &'a Animation) -> AnimationSource<'a> {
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
pub(crate) fn opts(axis: UpAxis, sampling: Sampling, mode: PoseMode) -> ExportOptions {
    ExportOptions {
        up_axis: axis,
        sampling,
        in_place: mode == PoseMode::Engine,
        ..ExportOptions::default()
    }
}

/// The pose mode an export shows: in place is the engine's pose, else bone 3 is applied.
pub(crate) fn pose_mode(o: &ExportOptions) -> PoseMode {
    if o.in_place {
        PoseMode::Engine
    } else {
        PoseMode::Baked
    }
}

pub(crate) fn reimport(doc: &GltfDocument) -> (gltf::Gltf, Vec<u8>) {
    let glb = doc.to_glb().unwrap();
    let g = gltf::Gltf::from_slice(&glb).expect("the gltf crate reads our GLB");
    let blob = g.blob.clone().expect("GLB has a BIN chunk");
    (g, blob)
}

/// The key at unit length, as the exporter writes it (unchanged when within 1e-6 of unit).
pub(crate) fn unit(q: [f32; 4]) -> [f32; 4] {
    let n = q.iter().map(|c| f64::from(*c).powi(2)).sum::<f64>().sqrt();
    if (n - 1.0).abs() <= 1e-6 {
        return q;
    }
    q.map(|c| (f64::from(c) / n) as f32)
}

/// The animation with every rotation key scaled to unit length, as the export writes them.
pub(crate) fn normalized(anim: &Animation) -> Animation {
    let mut a = anim.clone();
    for c in &mut a.channels {
        for q in &mut c.rotations {
            *q = unit(*q);
        }
    }
    a
}

pub(crate) fn rotate(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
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

pub(crate) fn qmul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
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
pub(crate) fn world_at(g: &gltf::Gltf, blob: &[u8], a: usize, k: usize) -> Vec<[f64; 3]> {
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
pub(crate) fn check_document(
    doc: &GltfDocument,
    cinf: &Cinf,
    anims: &[&Animation],
    o: &ExportOptions,
) -> f64 {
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
