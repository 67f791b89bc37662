//! Metroid Prime 2 encoding: encode → parse as MP2 → engine decode, sampled at every original
//! frame with the public sampler, stays within the rotation, translation and scale budgets; the
//! files follow the MP2 rules (spec §9.1: channel i describes bone i, the first channel has
//! rotation, bone 0 carries translation, header bytes 01 01, scratch Need + 2, no EVNT id) and
//! pass `verify` with no errors; they rewrite byte for byte. Version 0 stores the floats.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use proptest::prelude::*;
use retro_anim::anim::AnimV2;
use retro_anim::encode::{
    encode_v0, encode_v2, floor, rotation_error_deg, EncodeOptions, Encoded, VectorNorm,
};
use retro_anim::sample::{sample, Interpolation};
use retro_anim::verify::{verify, Severity};
use retro_anim::{Anim, Animation, Channel, DecodeMode, Game};
use std::path::PathBuf;
use test_support::axis_angle;

fn vectors_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/vectors-echoes")
}

/// The well-formed ANIM cases of the MP2 vectors, decoded with the engine's rules.
fn echoes_vectors() -> Vec<(String, Animation)> {
    let text = std::fs::read_to_string(vectors_dir().join("manifest.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut out = Vec::new();
    for c in v["cases"].as_array().unwrap() {
        let kind = c["kind"].as_str().unwrap();
        if kind == "malformed" || kind == "cinf" {
            continue;
        }
        let name = c["name"].as_str().unwrap().to_string();
        let input = c["files"]["input"].as_str().unwrap();
        let bytes = std::fs::read(vectors_dir().join(input)).unwrap();
        let a = Anim::parse(&bytes, Game::Mp2)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        out.push((name, a));
    }
    assert!(out.len() >= 8, "{} cases", out.len());
    out
}

fn distance(a: [f32; 3], b: [f32; 3]) -> f64 {
    (0..3)
        .map(|j| (f64::from(a[j]) - f64::from(b[j])).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Largest rotation (°), translation and scale errors of a file against the original keys,
/// from the bytes, with the public decoder and sampler.
fn engine_errors(original: &Animation, bytes: &[u8]) -> [f64; 3] {
    let dec = Anim::parse(bytes, Game::Mp2)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let mut e = [0.0f64; 3];
    for (fi, &f) in original.frames.iter().enumerate() {
        let got = sample(&dec, f as f32 * original.interval, Interpolation::Engine);
        for c in &original.channels {
            let s = got.iter().find(|s| s.bone_id == c.bone_id).unwrap();
            e[0] = e[0].max(rotation_error_deg(s.rotation, c.rotations[fi]));
            if let Some(t) = &c.translations {
                e[1] = e[1].max(distance(s.translation.unwrap(), t[fi]));
            }
            if let Some(t) = &c.scales {
                e[2] = e[2].max(distance(s.scale.unwrap_or([1.0; 3]), t[fi]));
            }
        }
    }
    e
}

/// Checks an MP2 version 2 encode: within the budgets by the independent measurement, the MP2
/// layout rules, `verify` clean, byte-exact.
fn check_v2(a: &Animation, e: &Encoded, budget: [f64; 3], what: &str) {
    let [r, t, s] = engine_errors(a, &e.bytes);
    assert!(
        r <= budget[0] && t <= budget[1] && s <= budget[2],
        "{what}: {r}° / {t} / {s} above {budget:?}"
    );
    let anim = Anim::parse(&e.bytes, Game::Mp2).unwrap();
    assert_eq!(anim.write(), e.bytes, "{what}: rewrite");
    let errors: Vec<_> = verify(&anim, &e.bytes)
        .into_iter()
        .filter(|f| f.severity == Severity::Error)
        .collect();
    assert!(errors.is_empty(), "{what}: {errors:#?}");
    let Anim::V2(v) = anim else {
        panic!("{what}: not version 2")
    };
    check_mp2_layout(&v, a, what);
}

fn check_mp2_layout(v: &AnimV2, a: &Animation, what: &str) {
    assert_eq!(v.game, Game::Mp2, "{what}");
    assert_eq!(v.header_bytes, [1, 1], "{what}");
    assert_eq!(v.root_bone_id, 0, "{what}");
    assert_eq!(u64::from(v.scratch_size), v.scratch_need() + 2, "{what}");
    assert_eq!(v.header_channel_count as usize, v.channels.len(), "{what}");
    for (i, c) in v.channels.iter().enumerate() {
        assert_eq!(c.bone_id, i as u32, "{what}: channel {i}");
    }
    assert!(v.channels[0].rotation.is_some(), "{what}");
    assert!(v.channels[0].translation.is_some(), "{what}");
    let max = a.channels.iter().map(|c| c.bone_id).max().unwrap();
    assert_eq!(v.channels.len() as u32, max + 1, "{what}");
    for c in &v.channels {
        // A channel's block is there exactly when the input has the track (scale: one that is
        // not 1 throughout); rotation may go only where every key is the identity.
        let input = a.channels.iter().find(|x| x.bone_id == c.bone_id);
        assert_eq!(
            c.translation.is_some(),
            input.is_some_and(|x| x.translations.is_some()) || c.bone_id == 0,
            "{what}: bone {} translation",
            c.bone_id
        );
        let scaled = input.is_some_and(|x| {
            x.scales
                .as_ref()
                .is_some_and(|s| s.iter().any(|v| *v != [1.0; 3]))
        });
        assert_eq!(
            c.scale.is_some(),
            scaled,
            "{what}: bone {} scale",
            c.bone_id
        );
        if c.rotation.is_none() {
            let identity = input.is_none_or(|x| {
                x.rotations
                    .iter()
                    .all(|q| rotation_error_deg(*q, [1.0, 0.0, 0.0, 0.0]) <= 1e-3)
            });
            assert!(identity, "{what}: bone {} lost its rotation", c.bone_id);
        }
    }
}

#[test]
fn echoes_vectors_reencode_as_mp2() {
    let opts = EncodeOptions::default();
    let budget = [
        opts.max_rotation_error_deg,
        opts.max_translation_error,
        opts.max_scale_error,
    ];
    for (name, a) in echoes_vectors() {
        let e = encode_v2(&a, &opts, None).unwrap();
        check_v2(&a, &e, budget, &name);
        assert_eq!(
            e.report.max_scale_error.is_some(),
            a.channels.iter().any(|c| c.scales.is_some()),
            "{name}"
        );
        // Version 0 of the same: the floats themselves, and the canonical MP2 maps.
        let e0 = encode_v0(&a, None).unwrap();
        let anim = Anim::parse(&e0.bytes, Game::Mp2).unwrap();
        assert_eq!(anim.write(), e0.bytes, "{name} v0: rewrite");
        let errors: Vec<_> = verify(&anim, &e0.bytes)
            .into_iter()
            .filter(|f| f.severity == Severity::Error)
            .collect();
        assert!(errors.is_empty(), "{name} v0: {errors:#?}");
        let Anim::V0(v0) = &anim else { panic!() };
        assert_eq!(v0.game, Game::Mp2);
        let d = anim.decode(DecodeMode::Engine).unwrap();
        for c in &a.channels {
            let got = d.channel(c.bone_id).unwrap();
            if a.frames == d.frames {
                assert_eq!(
                    got.translations, c.translations,
                    "{name} v0 bone {}",
                    c.bone_id
                );
                assert_eq!(got.scales, c.scales, "{name} v0 bone {}", c.bone_id);
            }
        }
        for (i, &b) in v0.bone_map.iter().enumerate() {
            assert!(b == 0xFF || b as usize == i, "{name} v0: bone {i} → {b}");
        }
    }
}

#[test]
fn rotationless_channels_and_missing_bones() {
    // Bones 0 (root, still), 2 (scale only), 5 (rotating); 1, 3, 4 absent.
    let k = 40;
    let spin = |f: usize| {
        let h = (f as f64 * 3.0).to_radians() / 2.0;
        [h.cos() as f32, 0.0, 0.0, h.sin() as f32]
    };
    let a = Animation {
        game: Game::Mp2,
        format_version: 2,
        duration: (k - 1) as f32 / 30.0,
        interval: 1.0 / 30.0,
        root_bone_id: 0,
        evnt_id: 0,
        looping: Some(false),
        frames: (0..k as u32).collect(),
        channels: vec![
            Channel {
                bone_id: 5,
                rotations: (0..k).map(spin).collect(),
                ..Channel::default()
            },
            Channel {
                bone_id: 2,
                rotations: vec![[1.0, 0.0, 0.0, 0.0]; k],
                scales: Some(
                    (0..k)
                        .map(|f| {
                            let s = 1.0 + 0.5 * (f as f32 * 0.2).sin();
                            [s, 1.0, 2.0 - s]
                        })
                        .collect(),
                ),
                ..Channel::default()
            },
            Channel {
                bone_id: 0,
                rotations: vec![[1.0, 0.0, 0.0, 0.0]; k],
                translations: Some((0..k).map(|f| [0.0, f as f32 * 0.05, 0.0]).collect()),
                ..Channel::default()
            },
        ],
    };
    let opts = EncodeOptions::default();
    let e = encode_v2(&a, &opts, None).unwrap();
    check_v2(&a, &e, [0.05, 0.0005, 0.0005], "gaps");
    let Anim::V2(v) = &e.anim else { panic!() };
    let rotated: Vec<bool> = v.channels.iter().map(|c| c.rotation.is_some()).collect();
    // The root keeps its (identity) rotation: its count is the file's key count.
    assert_eq!(rotated, [true, false, false, false, false, true]);
    assert!(
        e.report.notes.iter().any(|n| n.contains("1, 3, 4")),
        "{:?}",
        e.report.notes
    );
}

#[test]
fn mp2_input_without_root_gets_one() {
    let k = 10;
    let a = Animation {
        game: Game::Mp2,
        interval: 1.0 / 30.0,
        frames: (0..k as u32).collect(),
        channels: vec![Channel {
            bone_id: 1,
            rotations: (0..k)
                .map(|f| {
                    let h = (f as f64 * 5.0).to_radians() / 2.0;
                    [h.cos() as f32, h.sin() as f32, 0.0, 0.0]
                })
                .collect(),
            ..Channel::default()
        }],
        ..Animation::default()
    };
    let e = encode_v2(&a, &EncodeOptions::default(), None).unwrap();
    check_v2(&a, &e, [0.05, 0.0005, 0.0005], "no root");
    assert!(e.report.notes.iter().any(|n| n.contains("bone 0")));
}

#[test]
fn scale_budget_is_honoured_and_refused_below_the_floor() {
    let k = 30;
    let a = Animation {
        game: Game::Mp2,
        interval: 1.0 / 30.0,
        frames: (0..k as u32).collect(),
        channels: vec![Channel {
            bone_id: 0,
            rotations: vec![[1.0, 0.0, 0.0, 0.0]; k],
            translations: Some(vec![[0.0; 3]; k]),
            // A large scale range sets a coarse finest multiplier.
            scales: Some(
                (0..k)
                    .map(|f| [1.0 + 9000.0 * (f as f32 / k as f32), 1.0, 1.0])
                    .collect(),
            ),
            ..Channel::default()
        }],
        ..Animation::default()
    };
    let fl = floor(&a, VectorNorm::Euclidean).unwrap();
    assert!(fl.scale_multiplier.is_some() && fl.scale > 0.0, "{fl}");
    for budget in [fl.scale, 0.01, 0.1] {
        let opts = EncodeOptions {
            max_scale_error: budget.max(fl.scale),
            ..Default::default()
        };
        let e = encode_v2(&a, &opts, None).unwrap();
        check_v2(&a, &e, [0.05, 0.0005, opts.max_scale_error], "scale ramp");
    }
    let opts = EncodeOptions {
        max_scale_error: fl.scale * 0.5,
        keep_all_frames: true,
        ..Default::default()
    };
    let err = encode_v2(&a, &opts, None).unwrap_err().to_string();
    assert!(err.contains("floor") && err.contains("scale"), "{err}");
}

/// What a bone does in a random MP2 clip.
#[derive(Debug, Clone, Copy)]
enum Track {
    Swing,
    HalfTurn { off: f64 },
    Still,
}

#[derive(Debug, Clone)]
struct Spec {
    frames: u32,
    seed: u64,
    /// (id gap before the bone, track, translated, scale amplitude: 0 none, < 0 constant 1).
    bones: Vec<(u32, Track, bool, f64)>,
}

fn spec() -> impl Strategy<Value = Spec> {
    let track = prop_oneof![
        3 => Just(Track::Swing),
        1 => (0.0f64..1.5).prop_map(|off| Track::HalfTurn { off }),
        1 => Just(Track::Still),
    ];
    let scale = prop_oneof![2 => Just(0.0), 1 => Just(-1.0), 2 => 0.001f64..0.8, 1 => 1.0f64..50.0];
    (
        4u32..40,
        any::<u64>(),
        prop::collection::vec((0u32..3, track, any::<bool>(), scale), 1..5),
    )
        .prop_map(|(frames, seed, bones)| Spec {
            frames,
            seed,
            bones,
        })
}

/// A clip from a spec: bone 0 walks, the other bones follow their tracks at ids with gaps.
fn clip(s: &Spec) -> Animation {
    let mut rng = test_support::XorShift::new(s.seed);
    let mut rnd = move || rng.unit() - 0.5;
    let n = s.frames as usize;
    let time = |f: usize| f as f64 / 30.0;
    let mut channels = vec![Channel {
        bone_id: 0,
        rotations: (0..n)
            .map(|f| axis_angle([0.0, 0.0, 1.0], 5.0 * (f as f64 * 0.1).sin()))
            .collect(),
        translations: Some(
            (0..n)
                .map(|f| {
                    let t = time(f);
                    [(3.0 * t) as f32, (0.03 * (8.0 * t).sin()) as f32, 0.9]
                })
                .collect(),
        ),
        ..Channel::default()
    }];
    let mut id = 0;
    for &(gap, tr, translated, amp) in &s.bones {
        id += 1 + gap;
        let ph = rnd() * 6.0;
        let rotations = (0..n)
            .map(|f| {
                let t = time(f);
                match tr {
                    Track::Swing => axis_angle(
                        [(t + ph).sin(), (1.3 * t + ph).cos(), 0.5],
                        40.0 * (2.0 * t + ph).sin() + 15.0 * (5.1 * t).sin(),
                    ),
                    Track::HalfTurn { off } => axis_angle(
                        [(0.4 * t + ph).cos(), (0.4 * t + ph).sin(), 0.3],
                        180.0 - off,
                    ),
                    Track::Still => [1.0, 0.0, 0.0, 0.0],
                }
            })
            .collect();
        let translations = translated.then(|| {
            (0..n)
                .map(|f| [0.1 + 0.05 * (time(f) as f32).sin(), 0.2, 0.0])
                .collect()
        });
        let scales = (amp != 0.0).then(|| {
            (0..n)
                .map(|f| {
                    if amp < 0.0 {
                        [1.0; 3]
                    } else {
                        let v = 1.0 + amp * (0.5 + 0.5 * (3.0 * time(f) + ph).sin());
                        [v as f32, 1.0, (1.0 + amp * 0.3) as f32]
                    }
                })
                .collect()
        });
        channels.push(Channel {
            bone_id: id,
            rotations,
            translations,
            scales,
            ..Channel::default()
        });
    }
    Animation {
        game: Game::Mp2,
        format_version: 0,
        duration: (n.max(2) - 1) as f32 / 30.0,
        interval: 1.0 / 30.0,
        root_bone_id: 0,
        evnt_id: 0,
        looping: Some(false),
        frames: (0..s.frames).collect(),
        channels,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(24), ..ProptestConfig::default() })]

    /// Random MP2 clips (missing ids, still bones, scale tracks, keys near 180°) at the floor,
    /// a little above it and at a loose budget: always encoded, never above any budget.
    #[test]
    fn mp2_budgets_at_or_above_the_floor_are_met(s in spec(), over in 0.0f64..2.0, loose in 0.02f64..2.0) {
        let a = clip(&s);
        let fl = floor(&a, VectorNorm::Euclidean).unwrap();
        for (br, bt, bs) in [
            (fl.rotation_deg, fl.translation, fl.scale),
            (fl.rotation_deg * (1.0 + over), fl.translation * (1.0 + over), fl.scale * (1.0 + over)),
            (loose.max(fl.rotation_deg), (loose * 0.01).max(fl.translation), (loose * 0.01).max(fl.scale)),
        ] {
            let opts = EncodeOptions {
                max_rotation_error_deg: br,
                max_translation_error: bt,
                max_scale_error: bs,
                ..Default::default()
            };
            let e = encode_v2(&a, &opts, None);
            prop_assert!(e.is_ok(), "{:?} at {}° / {} / {} (floor {})", e.err(), br, bt, bs, fl);
            check_v2(&a, &e.unwrap(), [br, bt, bs], "random MP2 clip");
        }
    }
}
