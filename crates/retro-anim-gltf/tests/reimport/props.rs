//! Random skeletons and animations: every export is valid and poses like the engine.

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
                            proptest::collection::vec(proptest::array::uniform3(-5.0f32..5.0), k)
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
                .map(|(bone_id, rotations, translations)| chan(bone_id, rotations, translations))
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
