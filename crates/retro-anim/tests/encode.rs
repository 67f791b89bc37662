//! Encoder round trips: encode → engine decode → sample at every original frame stays within
//! the budget, and every output passes the engine-rule checks.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::encode::{encode_v0, encode_v2, measure, EncodeOptions, VectorNorm};
use retro_anim::verify::{verify, Severity};
use retro_anim::{Anim, Animation, Channel, Cinf, DecodeMode};
use std::path::PathBuf;
use test_support::axis_angle;

#[path = "../benches/common/motion.rs"]
mod motion;
use motion::baseline;

fn vector(name: &str) -> Animation {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests-data/vectors")
        .join(name);
    Anim::parse(&std::fs::read(p).unwrap(), retro_anim::Game::Mp1)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap()
}

fn assert_game_safe(bytes: &[u8], what: &str) {
    let anim = Anim::parse(bytes, retro_anim::Game::Mp1).unwrap();
    let errors: Vec<_> = verify(&anim, bytes)
        .into_iter()
        .filter(|f| f.severity == Severity::Error)
        .collect();
    assert!(errors.is_empty(), "{what}: {errors:#?}");
}

/// Sums of sines per bone, a slow spin through ±180°, and a root walking far from the origin.
fn synthetic(bones: u32, frames: u32, walk: f32) -> Animation {
    let channels = (0..bones)
        .map(|b| {
            let id = 3 + b;
            let rotations = (0..frames)
                .map(|f| {
                    let t = f64::from(f) / 30.0;
                    if b == 1 {
                        // Full turns: passes 180° and beyond.
                        axis_angle([0.2, 0.3, 1.0], t * 200.0)
                    } else {
                        let ph = f64::from(b);
                        axis_angle(
                            [(t + ph).sin(), (1.3 * t + ph).cos(), 0.5],
                            40.0 * (2.0 * t + ph).sin() + 15.0 * (5.1 * t).sin(),
                        )
                    }
                })
                .collect();
            let translations = (b == 0 || b % 3 == 2).then(|| {
                (0..frames)
                    .map(|f| {
                        let t = f as f32 / 30.0;
                        if b == 0 {
                            [walk * t, 0.1 * (3.0 * t).sin(), 0.02 * t]
                        } else {
                            [0.1 + 0.05 * t.sin(), 0.2, 0.01 * (7.0 * t).cos()]
                        }
                    })
                    .collect()
            });
            Channel {
                scale_ints: None,
                scales: None,
                bone_id: id,
                rotations,
                translations,
                rotation_ints: None,
                translation_ints: None,
            }
        })
        .collect();
    Animation {
        game: retro_anim::Game::Mp1,
        format_version: 2,
        duration: (frames - 1) as f32 / 30.0,
        interval: 1.0 / 30.0,
        root_bone_id: 3,
        evnt_id: 0,
        looping: Some(true),
        frames: (0..frames).collect(),
        channels,
    }
}

#[test]
fn vectors_reencode_within_budget_and_game_safe() {
    for name in [
        "v2_mf_smooth.anim",
        "v2_mf_gaps.anim",
        "v2_spec_example.anim",
        "v0_medium.anim",
        "v0_small.anim",
        "v2_mf_random.anim",
    ] {
        let a = vector(name);
        let opts = EncodeOptions::default();
        let e = encode_v2(&a, &opts, None).unwrap();
        assert!(
            e.report.max_rotation_error_deg <= opts.max_rotation_error_deg,
            "{name} {:?}",
            e.report
        );
        assert!(
            e.report.max_translation_error <= opts.max_translation_error,
            "{name} {:?}",
            e.report
        );
        assert_game_safe(&e.bytes, name);
        // The report is the truth: measuring the written file again gives the same numbers.
        let again = measure(
            &a,
            &Anim::parse(&e.bytes, retro_anim::Game::Mp1).unwrap(),
            None,
            VectorNorm::Euclidean,
        )
        .unwrap();
        assert_eq!(
            again.max_rotation_error_deg,
            e.report.max_rotation_error_deg
        );
        let base = encode_v2(
            &a,
            &EncodeOptions {
                baseline: true,
                ..opts.clone()
            },
            None,
        )
        .unwrap();
        eprintln!(
            "{name}: {} bytes ({} of {} frames, {:.4}°) vs baseline {} bytes ({:.4}°)",
            e.report.bytes,
            e.report.frames_kept,
            e.report.frames_total,
            e.report.max_rotation_error_deg,
            base.report.bytes,
            base.report.max_rotation_error_deg
        );
    }
}

#[test]
fn synthetic_motion_within_budget() {
    let a = synthetic(8, 90, 0.5);
    for (r, t) in [(0.05, 0.0005), (0.5, 0.005), (0.01, 0.0001)] {
        let opts = EncodeOptions {
            max_rotation_error_deg: r,
            max_translation_error: t,
            ..Default::default()
        };
        let e = encode_v2(&a, &opts, None).unwrap();
        assert!(
            e.report.max_rotation_error_deg <= r && e.report.max_translation_error <= t,
            "{:?}",
            e.report
        );
        assert_game_safe(&e.bytes, "synthetic");
    }
}

#[test]
fn beats_the_baseline_at_the_same_error() {
    for a in [
        synthetic(10, 120, 0.3),
        vector("v2_mf_smooth.anim"),
        vector("v0_medium.anim"),
    ] {
        let base = baseline(&a);
        // At the error the baseline reaches, ours is smaller, and drops frames to get there.
        let same = EncodeOptions {
            max_rotation_error_deg: base.report.max_rotation_error_deg,
            max_translation_error: base.report.max_translation_error.max(1e-4),
            ..Default::default()
        };
        let ours = encode_v2(&a, &same, None).unwrap();
        assert!(
            ours.report.bytes < base.report.bytes,
            "{:?} vs {:?}",
            ours.report,
            base.report
        );
        assert!(ours.report.max_rotation_error_deg <= base.report.max_rotation_error_deg);
        // And at the default budget (far below the baseline's error) it is still no larger.
        let fine = encode_v2(&a, &EncodeOptions::default(), None).unwrap();
        assert!(
            fine.report.bytes <= base.report.bytes,
            "{:?} vs {:?}",
            fine.report,
            base.report
        );
    }
}

#[test]
fn drops_frames_when_interpolation_reproduces_them() {
    let a = synthetic(6, 120, 0.3);
    let opts = EncodeOptions {
        max_rotation_error_deg: 0.5,
        max_translation_error: 0.002,
        ..Default::default()
    };
    let e = encode_v2(&a, &opts, None).unwrap();
    assert!(
        e.report.frames_kept * 2 < e.report.frames_total,
        "{:?}",
        e.report
    );
    assert!(e.report.max_rotation_error_deg <= 0.5);
    assert_game_safe(&e.bytes, "dropped");
    let all = encode_v2(
        &a,
        &EncodeOptions {
            keep_all_frames: true,
            ..opts
        },
        None,
    )
    .unwrap();
    assert_eq!(all.report.frames_kept, all.report.frames_total);
    assert!(all.report.bytes > e.report.bytes);
}

#[test]
fn translations_beyond_the_s16_range_of_the_baseline_multiplier() {
    // The root walks 40 units in steps of ~0.01: the baseline's multiplier (largest delta /
    // 32767) makes absolute values overflow 16 bits; ours takes the range into account.
    let a = synthetic(3, 120, 10.0);
    let base = baseline(&a);
    let findings = verify(&base.anim, &base.bytes);
    assert!(
        findings.iter().any(|f| f.rule == "s16-range"),
        "{findings:#?}"
    );
    let ours = encode_v2(
        &a,
        &EncodeOptions {
            max_translation_error: 0.01,
            ..Default::default()
        },
        None,
    )
    .unwrap();
    assert_game_safe(&ours.bytes, "walk");
    assert!(ours.report.max_translation_error <= 0.01);
    // A budget finer than 16 bits can reach over that range is refused, never exceeded.
    assert!(encode_v2(
        &a,
        &EncodeOptions {
            max_translation_error: 1e-5,
            ..Default::default()
        },
        None
    )
    .is_err());
}

#[test]
fn edge_cases() {
    // Constant channels: widths 0.
    let mut a = synthetic(2, 10, 0.0);
    for c in &mut a.channels {
        let r0 = c.rotations[0];
        c.rotations.iter_mut().for_each(|r| *r = r0);
        if let Some(t) = &mut c.translations {
            let t0 = t[0];
            t.iter_mut().for_each(|v| *v = t0);
        }
    }
    let e = encode_v2(
        &a,
        &EncodeOptions {
            keep_all_frames: true,
            ..Default::default()
        },
        None,
    )
    .unwrap();
    assert_game_safe(&e.bytes, "constant");
    let Anim::V2(v2) = &e.anim else { panic!() };
    assert!(v2
        .channels
        .iter()
        .all(|c| c.rotation.unwrap().components.iter().all(|x| x.bits == 0)));
    // Dropping frames: a constant clip keeps only the first and last frame.
    let e = encode_v2(&a, &EncodeOptions::default(), None).unwrap();
    assert_eq!(e.report.frames_kept, 2);

    // Bone 99, rotations right at 180°, and a two-key clip.
    let two = Animation {
        format_version: 2,
        duration: 1.0 / 30.0,
        interval: 1.0 / 30.0,
        root_bone_id: 3,
        evnt_id: 0,
        looping: Some(false),
        frames: vec![0, 1],
        channels: vec![
            Channel {
                scale_ints: None,
                scales: None,
                bone_id: 3,
                rotations: vec![[1.0, 0.0, 0.0, 0.0]; 2],
                translations: Some(vec![[0.0; 3]; 2]),
                rotation_ints: None,
                translation_ints: None,
            },
            Channel {
                scale_ints: None,
                scales: None,
                bone_id: 99,
                rotations: vec![
                    axis_angle([1.0, 0.0, 0.0], 179.9),
                    axis_angle([0.0, 1.0, 1.0], 180.0),
                ],
                translations: None,
                rotation_ints: None,
                translation_ints: None,
            },
        ],
        game: retro_anim::Game::Mp1,
    };
    let e = encode_v2(&two, &EncodeOptions::default(), None).unwrap();
    assert_game_safe(&e.bytes, "bone 99");
    assert!(e.report.max_rotation_error_deg <= 0.05, "{:?}", e.report);

    // A single key (a still pose) is held for one frame.
    let mut still = two.clone();
    still.frames = vec![0];
    still.duration = 0.0;
    for c in &mut still.channels {
        c.rotations.truncate(1);
        if let Some(t) = &mut c.translations {
            t.truncate(1);
        }
    }
    let e = encode_v2(&still, &EncodeOptions::default(), None).unwrap();
    assert_game_safe(&e.bytes, "still");
    assert_eq!(e.report.frames_kept, 2);
    assert!(e.report.notes.iter().any(|n| n.contains("single key")));

    // Invalid input is refused.
    let mut bad = two.clone();
    bad.channels[1].bone_id = 100;
    assert!(encode_v2(&bad, &EncodeOptions::default(), None).is_err());
    let mut nan = two.clone();
    nan.channels[1].rotations[0][0] = f32::NAN;
    assert!(encode_v2(&nan, &EncodeOptions::default(), None).is_err());
}

#[test]
fn budgets_that_are_not_finite_or_negative_are_refused_by_name() {
    // An infinite translation budget once sent the search into an allocation the machine could
    // not hold; every budget is checked before any work.
    let a = vector("v2_spec_example.anim");
    let cinf = Cinf::parse(
        &test_support::vector_bytes("vectors", "v2_spec_example.cinf"),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    type Set = fn(&mut EncodeOptions, f64);
    let set: [(&str, Set); 3] = [
        ("rotation", |o, v| o.max_rotation_error_deg = v),
        ("translation", |o, v| o.max_translation_error = v),
        ("scale", |o, v| o.max_scale_error = v),
    ];
    for (name, set) in set {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.01] {
            let mut o = EncodeOptions::default();
            set(&mut o, v);
            let e = encode_v2(&a, &o, None).unwrap_err().to_string();
            assert!(
                e.contains(&format!("the {name} error budget is {v}")),
                "{e}"
            );
        }
    }
    for p in [f64::NAN, f64::INFINITY, 0.0, -1.0] {
        let o = EncodeOptions {
            max_position_error: Some(p),
            ..EncodeOptions::default()
        };
        let e = encode_v2(&a, &o, Some(&cinf)).unwrap_err().to_string();
        assert!(e.contains(&format!("the position budget is {p}")), "{e}");
    }
    // Large finite budgets are fine: the coarsest file there is.
    let o = EncodeOptions {
        max_rotation_error_deg: 1e30,
        max_translation_error: 1e30,
        ..EncodeOptions::default()
    };
    assert_game_safe(&encode_v2(&a, &o, None).unwrap().bytes, "coarse");
}

#[test]
fn a_duration_past_the_last_key_holds_the_last_pose() {
    // Two keys a frame apart, in a clip the user says lasts 5 s.
    let turn = axis_angle([0.0, 0.0, 1.0], 40.0);
    let clip = |duration: f32| Animation {
        format_version: 2,
        duration,
        interval: 1.0 / 30.0,
        root_bone_id: 3,
        evnt_id: 0,
        looping: Some(false),
        frames: vec![0, 1],
        channels: vec![Channel {
            scale_ints: None,
            scales: None,
            bone_id: 3,
            rotations: vec![[1.0, 0.0, 0.0, 0.0], turn],
            translations: Some(vec![[0.0; 3], [0.0, 0.5, 0.0]]),
            rotation_ints: None,
            translation_ints: None,
        }],
        game: retro_anim::Game::Mp1,
    };
    let decode = |bytes: &[u8]| {
        Anim::parse(bytes, retro_anim::Game::Mp1)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap()
    };
    let v2 = encode_v2(&clip(5.0), &EncodeOptions::default(), None).unwrap();
    let v0 = encode_v0(&clip(5.0), None).unwrap();
    for (what, e) in [("v2", &v2), ("v0", &v0)] {
        assert_game_safe(&e.bytes, what);
        let back = decode(&e.bytes);
        // The engine ends at slot round(duration / interval) = 150, and holds the pose to it.
        assert_eq!(back.frames.last(), Some(&150), "{what}");
        assert!(
            (back.duration - 5.0).abs() < 1e-5,
            "{what}: {}",
            back.duration
        );
        let at = |t: f32| {
            retro_anim::sample::sample(&back, t, retro_anim::sample::Interpolation::Engine)
        };
        let (late, end) = (at(3.0), at(5.0));
        assert!(
            retro_anim::encode::rotation_error_deg(late[0].rotation, turn) < 0.05,
            "{what}"
        );
        assert!(
            retro_anim::encode::rotation_error_deg(end[0].rotation, turn) < 0.05,
            "{what}"
        );
        let y = late[0].translation.unwrap()[1];
        assert!((y - 0.5).abs() <= 0.0005, "{what}: {y}");
        assert!(
            e.report
                .notes
                .iter()
                .any(|n| n.contains("held to the duration (5 s, frame 150)")),
            "{what}: {:?}",
            e.report.notes
        );
    }
    // A duration that ends before the last key: the keys are kept, and a note says so.
    let e = encode_v2(&clip(0.0), &EncodeOptions::default(), None).unwrap();
    assert_eq!(decode(&e.bytes).frames.last(), Some(&1));
    assert!(e
        .report
        .notes
        .iter()
        .any(|n| n.contains("ends before the last key")));
    // One that is no number is ignored, with a note; one past the encoder's reach is refused.
    let e = encode_v2(&clip(f32::NAN), &EncodeOptions::default(), None).unwrap();
    assert_eq!(decode(&e.bytes).frames.last(), Some(&1));
    assert!(e
        .report
        .notes
        .iter()
        .any(|n| n.contains("duration NaN ignored")));
    let e = encode_v2(&clip(1e30), &EncodeOptions::default(), None).unwrap_err();
    assert!(
        e.to_string().contains("the encoder is limited to frame"),
        "{e}"
    );
}

#[test]
fn version0_encode_then_decode_is_exact() {
    for name in [
        "v0_medium.anim",
        "v0_bone_order.anim",
        "v0_untranslated_first.anim",
    ] {
        let a = vector(name);
        let e = encode_v0(&a, None).unwrap();
        let back = Anim::parse(&e.bytes, retro_anim::Game::Mp1)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        for c in &a.channels {
            let b = back.channel(c.bone_id).unwrap();
            // Keys are stored as given (after the hemisphere fix, which negates whole keys).
            for (x, y) in c.rotations.iter().zip(&b.rotations) {
                let same = x == y || x.map(|v| -v) == *y;
                assert!(same, "{name} bone {}: {x:?} vs {y:?}", c.bone_id);
            }
            assert_eq!(
                c.translations.is_some() || c.bone_id == 3,
                b.translations.is_some()
            );
            if let Some(t) = &c.translations {
                assert_eq!(t, b.translations.as_ref().unwrap());
            }
        }
        assert_eq!(e.report.max_rotation_error_deg, 0.0);
        assert_eq!(e.report.max_translation_error, 0.0);
    }
}

/// Found by the `encode_json` fuzz target: a clip with a missing frame, resampled for version
/// 0, gave the resampled keys their own signs, so keys 7 and 8 of two bones sat in opposite
/// hemispheres (the engine would spin them the long way round). Every encoder output of it is
/// game-safe now.
#[test]
fn resampled_version0_keys_keep_their_hemisphere() {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-regressions/v0_resample_hemisphere.json");
    let a = Animation::from_json(&std::fs::read_to_string(p).unwrap()).unwrap();
    assert_ne!(
        a.frames.len() as u32,
        a.frames.last().unwrap() + 1,
        "has a gap"
    );
    let e = encode_v0(&a, None).unwrap();
    assert_game_safe(&e.bytes, "v0");
    assert!(e.report.notes.iter().any(|n| n.contains("resampled")));
    assert_game_safe(
        &encode_v2(&a, &EncodeOptions::default(), None)
            .unwrap()
            .bytes,
        "v2",
    );
}

mod random {
    use super::*;
    use proptest::prelude::*;

    fn quat() -> impl Strategy<Value = [f32; 4]> {
        prop::array::uniform4(-1.0f32..1.0)
            .prop_filter("length", |q| q.iter().map(|v| v * v).sum::<f32>() > 0.05)
    }

    fn animation() -> impl Strategy<Value = Animation> {
        (1usize..5, 2usize..14)
            .prop_flat_map(|(bones, frames)| {
                prop::collection::vec(
                    (
                        prop::collection::vec(quat(), frames),
                        prop::option::of(prop::collection::vec(
                            prop::array::uniform3(-20.0f32..20.0),
                            frames,
                        )),
                    ),
                    bones,
                )
            })
            .prop_map(|chs| {
                let frames = chs[0].0.len() as u32;
                Animation {
                    game: retro_anim::Game::Mp1,
                    format_version: 2,
                    duration: (frames - 1) as f32 / 30.0,
                    interval: 1.0 / 30.0,
                    root_bone_id: 3,
                    evnt_id: 0,
                    looping: Some(false),
                    frames: (0..frames).collect(),
                    channels: chs
                        .into_iter()
                        .enumerate()
                        .map(|(i, (rotations, translations))| Channel {
                            scale_ints: None,
                            scales: None,
                            bone_id: 3 + 7 * i as u32,
                            rotations,
                            translations,
                            rotation_ints: None,
                            translation_ints: None,
                        })
                        .collect(),
                }
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(24), ..ProptestConfig::default() })]

        /// Independent random rotations and translations: within budget, game-safe, or a
        /// clear refusal (never a file that breaks the budget).
        #[test]
        fn random_motion_encodes_within_budget(a in animation()) {
            let opts = EncodeOptions { max_translation_error: 0.002, ..Default::default() };
            match encode_v2(&a, &opts, None) {
                Ok(e) => {
                    prop_assert!(e.report.max_rotation_error_deg <= opts.max_rotation_error_deg);
                    prop_assert!(e.report.max_translation_error <= opts.max_translation_error);
                    let anim = Anim::parse(&e.bytes, retro_anim::Game::Mp1).unwrap();
                    let errors: Vec<_> = verify(&anim, &e.bytes).into_iter().filter(|f| f.severity == Severity::Error).collect();
                    prop_assert!(errors.is_empty(), "{:?}", errors);
                }
                Err(err) => prop_assert!(err.to_string().contains("budget"), "{}", err),
            }
        }
    }
}

#[test]
fn position_budget_tightens_the_channel_budgets() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/vectors");
    let cinf = retro_anim::cinf::Cinf::parse(
        &std::fs::read(dir.join("v2_mf_smooth.cinf")).unwrap(),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    let a = vector("v2_mf_smooth.anim");
    let plain = encode_v2(&a, &EncodeOptions::default(), Some(&cinf)).unwrap();
    let loose = plain.report.max_model_position_error.unwrap();
    let limit = loose * 0.5;
    let opts = EncodeOptions {
        max_position_error: Some(limit),
        ..Default::default()
    };
    let e = encode_v2(&a, &opts, Some(&cinf)).unwrap();
    let got = e.report.max_model_position_error.unwrap();
    assert!(got <= limit, "{got} > {limit}");
    assert!(
        e.report.notes.iter().any(|n| n.contains("tightened")),
        "{:?}",
        e.report.notes
    );
    assert_game_safe(&e.bytes, "position budget");
    // Below what 16-bit quantisation can reach: refused, not exceeded.
    let impossible = EncodeOptions {
        max_position_error: Some(1e-7),
        ..Default::default()
    };
    let err = encode_v2(&a, &impossible, Some(&cinf)).unwrap_err();
    assert!(err.to_string().contains("joint"), "{err}");
}
