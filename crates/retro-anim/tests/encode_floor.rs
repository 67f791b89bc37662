//! The encoder never refuses a budget at or above the format's floor for the data, and never
//! exceeds a budget: checked on random character-like clips (keys near 180°, whole tracks at
//! |w| ≈ 0, long walks, noise) with the engine's decode sampled at every original frame, and on
//! every clip of the motion set at the default budget.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

#[path = "../benches/common/motion.rs"]
mod motion;

use proptest::prelude::*;
use retro_anim::encode::{
    encode_v2, floor, rotation_error_deg, EncodeOptions, Encoded, VectorNorm,
};
use retro_anim::sample::{sample, Interpolation};
use retro_anim::verify::{verify, Severity};
use retro_anim::{Anim, Animation, Channel, DecodeMode};
use test_support::axis_angle;

/// The largest rotation (°) and translation errors of an encoded file (the translation's in
/// `norm`), measured here from the bytes with the public decoder and sampler (independently of
/// the encoder's own report).
fn engine_errors(original: &Animation, bytes: &[u8], norm: VectorNorm) -> (f64, f64) {
    let dec = Anim::parse(bytes, retro_anim::Game::Mp1)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let (mut r, mut t) = (0.0f64, 0.0f64);
    for (fi, &f) in original.frames.iter().enumerate() {
        let got = sample(&dec, f as f32 * original.interval, Interpolation::Engine);
        for c in &original.channels {
            let s = got.iter().find(|s| s.bone_id == c.bone_id).unwrap();
            r = r.max(rotation_error_deg(s.rotation, c.rotations[fi]));
            if let Some(tr) = &c.translations {
                let have = s.translation.unwrap();
                let d = (0..3).map(|j| (f64::from(have[j]) - f64::from(tr[fi][j])).abs());
                t = t.max(match norm {
                    VectorNorm::Euclidean => d.map(|x| x * x).sum::<f64>().sqrt(),
                    VectorNorm::Component => d.fold(0.0, f64::max),
                });
            }
        }
    }
    (r, t)
}

/// Checks one encode: within budget by the independent measurement, game-safe, byte-exact.
fn check(a: &Animation, e: &Encoded, br: f64, bt: f64, what: &str) {
    let (r, t) = engine_errors(a, &e.bytes, e.report.vector_norm);
    assert!(r <= br && t <= bt, "{what}: {r}° / {t} above {br}° / {bt}");
    let anim = Anim::parse(&e.bytes, retro_anim::Game::Mp1).unwrap();
    assert_eq!(anim.write(), e.bytes, "{what}: rewrite");
    let errors: Vec<_> = verify(&anim, &e.bytes)
        .into_iter()
        .filter(|f| f.severity == Severity::Error)
        .collect();
    assert!(errors.is_empty(), "{what}: {errors:#?}");
}

/// What a bone does in a random clip.
#[derive(Debug, Clone, Copy)]
enum Track {
    /// Sums of sines, like a limb in a gait.
    Swing,
    /// Held within `off`° of 180° while the axis sweeps (|w| ≈ 0 throughout).
    HalfTurn { off: f64 },
    /// Spinning through 180° and beyond.
    Spin,
}

#[derive(Debug, Clone)]
struct Spec {
    frames: u32,
    walk: f64,
    noise: f64,
    seed: u64,
    tracks: Vec<Track>,
}

fn track() -> impl Strategy<Value = Track> {
    prop_oneof![
        3 => Just(Track::Swing),
        1 => (0.0f64..1.5).prop_map(|off| Track::HalfTurn { off }),
        1 => Just(Track::Spin),
    ]
}

fn spec() -> impl Strategy<Value = Spec> {
    (
        4u32..48,
        prop_oneof![Just(0.0), 0.0f64..2.0, 5.0f64..40.0],
        prop_oneof![Just(0.0), 0.0f64..0.3],
        any::<u64>(),
        prop::collection::vec(track(), 1..5),
    )
        .prop_map(|(frames, walk, noise, seed, tracks)| Spec {
            frames,
            walk,
            noise,
            seed,
            tracks,
        })
}

/// A clip from a spec: bone 3 walks (its translation), the other bones follow their tracks.
fn clip(s: &Spec) -> Animation {
    let mut rng = test_support::XorShift::new(s.seed);
    let mut rnd = move || rng.unit() - 0.5;
    let n = s.frames as usize;
    let mut channels = vec![Channel {
        scale_ints: None,
        scales: None,
        bone_id: 3,
        rotations: (0..n)
            .map(|f| axis_angle([0.0, 0.0, 1.0], 5.0 * (f as f64 * 0.1).sin()))
            .collect(),
        translations: Some(
            (0..n)
                .map(|f| {
                    let t = f as f64 / 30.0;
                    [
                        (s.walk * t) as f32,
                        (0.03 * (8.0 * t).sin()) as f32,
                        (0.9 + 0.02 * (16.0 * t).cos()) as f32,
                    ]
                })
                .collect(),
        ),
        rotation_ints: None,
        translation_ints: None,
    }];
    for (b, tr) in s.tracks.iter().enumerate() {
        let ph = rnd() * 6.0;
        let rotations = (0..n)
            .map(|f| {
                let t = f as f64 / 30.0;
                let jitter = s.noise * rnd();
                match *tr {
                    Track::Swing => axis_angle(
                        [(t + ph).sin(), (1.3 * t + ph).cos(), 0.5],
                        40.0 * (2.0 * t + ph).sin() + 15.0 * (5.1 * t).sin() + jitter,
                    ),
                    Track::HalfTurn { off } => axis_angle(
                        [
                            (0.4 * t + ph).cos(),
                            (0.4 * t + ph).sin(),
                            0.3 * (0.7 * t).sin(),
                        ],
                        180.0 - off + jitter,
                    ),
                    Track::Spin => axis_angle([0.2, 0.3, 1.0], 200.0 * t + ph * 30.0 + jitter),
                }
            })
            .collect();
        let translations = (b % 2 == 1).then(|| {
            (0..n)
                .map(|f| {
                    let t = f as f32 / 30.0;
                    [0.1 + 0.05 * t.sin(), 0.2, 0.01 * (7.0 * t).cos()]
                })
                .collect()
        });
        channels.push(Channel {
            scale_ints: None,
            scales: None,
            bone_id: 4 + b as u32,
            rotations,
            translations,
            rotation_ints: None,
            translation_ints: None,
        });
    }
    Animation {
        game: retro_anim::Game::Mp1,
        format_version: 0,
        duration: (n.max(2) - 1) as f32 / 30.0,
        interval: 1.0 / 30.0,
        root_bone_id: 3,
        evnt_id: 0,
        looping: Some(false),
        frames: (0..s.frames).collect(),
        channels,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(24), ..ProptestConfig::default() })]

    /// At the floor, a little above it, and at a loose budget: always encoded, never above,
    /// with translations measured either way.
    #[test]
    fn budgets_at_or_above_the_floor_are_met(s in spec(), over in 0.0f64..2.0, loose in 0.02f64..2.0, component in any::<bool>()) {
        let a = clip(&s);
        let norm = if component { VectorNorm::Component } else { VectorNorm::Euclidean };
        let fl = floor(&a, norm).unwrap();
        prop_assert!(fl.rotation_deg.is_finite() && fl.translation.is_finite());
        for (br, bt) in [
            (fl.rotation_deg, fl.translation),
            (fl.rotation_deg * (1.0 + over), fl.translation * (1.0 + over)),
            (loose.max(fl.rotation_deg), (loose * 0.01).max(fl.translation)),
        ] {
            let opts = EncodeOptions {
                max_rotation_error_deg: br,
                max_translation_error: bt,
                vector_norm: norm,
                ..Default::default()
            };
            let e = encode_v2(&a, &opts, None);
            prop_assert!(e.is_ok(), "{:?} at {}° / {} {:?} (floor {})", e.err(), br, bt, norm, fl);
            let e = e.unwrap();
            prop_assert_eq!(e.report.vector_norm, norm);
            check(&a, &e, br, bt, "random clip");
        }
        // Below the floor: refused, naming the floor.
        if fl.rotation_deg > 1e-6 {
            let opts = EncodeOptions {
                max_rotation_error_deg: fl.rotation_deg * 0.5,
                max_translation_error: 1.0,
                keep_all_frames: true,
                ..Default::default()
            };
            if let Err(err) = encode_v2(&a, &opts, None) {
                let msg = err.to_string();
                prop_assert!(msg.contains("floor") && msg.contains(&format!("bone {}", fl.rotation_bone)), "{}", msg);
            }
            // With frame dropping a file below the every-frame floor may exist: met if found,
            // else refused naming the floor.
            let br = fl.rotation_deg * (0.6 + 0.4 * over / 2.0);
            let opts = EncodeOptions {
                max_rotation_error_deg: br,
                max_translation_error: 1.0,
                ..Default::default()
            };
            match encode_v2(&a, &opts, None) {
                Ok(e) => check(&a, &e, br, 1.0, "random clip below the every-frame floor"),
                Err(err) => {
                    let msg = err.to_string();
                    prop_assert!(msg.contains("floor") && msg.contains("leaves frames out"), "{}", msg);
                }
            }
        }
    }
}

/// A clip of the motion set encoded with default options, checked by [`check`].
fn default_encode(name: &str) -> (Animation, Encoded) {
    let a = motion::clip(name);
    let opts = EncodeOptions::default();
    let e = encode_v2(&a, &opts, None).unwrap_or_else(|err| panic!("{name}: {err}"));
    check(
        &a,
        &e,
        opts.max_rotation_error_deg,
        opts.max_translation_error,
        name,
    );
    (a, e)
}

#[test]
fn motion_clips_at_the_default_budget() {
    for name in motion::clip_names() {
        default_encode(&name);
    }
}

/// Measured per component (the motion README's measure), the same translation budget leaves
/// each component √3 times the room it has as a distance: the walk at the baseline's error
/// comes out smaller, and within the budget by that measure.
#[test]
fn a_per_component_budget_gives_a_smaller_file_within_it() {
    let name = "walk24x120";
    let a = motion::clip(name);
    let base = motion::baseline(&a);
    let component = motion::budget_at_baseline(name, &a, &base);
    assert_eq!(component.vector_norm, VectorNorm::Component);
    let euclidean = EncodeOptions {
        vector_norm: VectorNorm::Euclidean,
        ..component.clone()
    };
    let (br, bt) = (
        component.max_rotation_error_deg,
        component.max_translation_error,
    );
    let c = encode_v2(&a, &component, None).unwrap();
    let e = encode_v2(&a, &euclidean, None).unwrap();
    check(&a, &c, br, bt, "per component");
    check(&a, &e, br, bt, "as a distance");
    assert!(
        c.report.bytes < e.report.bytes,
        "{} B per component, {} B as a distance",
        c.report.bytes,
        e.report.bytes
    );
}

/// On the idle clip one bone near 180° (bone 13, |w| down to 0.0017) fits the divisor grid's
/// steps of 1.25 first at 20,747, but fits at about half that too, where the other bones need
/// only 5,658: the scan below the grid's first fit must find such a divisor (it takes the file
/// from 9,670 to 8,990 bytes), and the budget must still hold.
#[test]
fn a_coarser_divisor_than_the_grids_first_fit_is_found() {
    let (_, e) = default_encode("idle20x90");
    let r = e.report.rotation_divisor.unwrap();
    assert!(r < 16_000, "rotation divisor {r}");
}

/// The 180° sweep's every-frame floor is above the default budget (near |w| ≈ 0 the 16-bit
/// lattice cannot place w finely enough), yet the default encode succeeds: the file leaves out
/// frames whose keys set the floor and shows them through the neighbours' blend. With every
/// frame kept it is refused, naming the bone and frame that set the floor, and at the floor it
/// encodes.
#[test]
fn the_sweep_meets_the_default_budget_below_its_every_frame_floor() {
    let opts = EncodeOptions::default();
    let (a, e) = default_encode("sweep180x300");
    let fl = floor(&a, VectorNorm::Euclidean).unwrap();
    assert!(fl.rotation_deg > opts.max_rotation_error_deg, "floor {fl}");
    assert!(
        e.report.frames_kept < e.report.frames_total,
        "{:?}",
        e.report
    );

    let all = EncodeOptions {
        keep_all_frames: true,
        ..opts.clone()
    };
    let msg = encode_v2(&a, &all, None).unwrap_err().to_string();
    assert!(
        msg.contains(&format!("bone {}", fl.rotation_bone))
            && msg.contains(&format!("frame {}", fl.rotation_frame)),
        "{msg}"
    );
    let at = EncodeOptions {
        max_rotation_error_deg: fl.rotation_deg,
        ..all
    };
    let e = encode_v2(&a, &at, None).unwrap();
    check(
        &a,
        &e,
        fl.rotation_deg,
        opts.max_translation_error,
        "sweep at the floor",
    );
}

/// A decode whose x² + y² + z² exceeds 1 (w clamped to 0) is composed as it is, so the engine
/// scales everything below the bone by |q|². The error measure counts that extra length, so the
/// encoder cannot hide a stretch behind a small angle: on the 180° sweep at a coarse budget every
/// stored key stays within it as a displacement too (|q|² − 1 radians moves a point one unit
/// away as far as that angle). Before the measure counted it, keys here reached |q|² = 1.03.
#[test]
fn keys_longer_than_one_count_their_stretch() {
    let half_turn = [0.0, 0.6, 0.0, 0.8];
    let longer = [0.0, 0.6 * 1.01, 0.0, 0.8 * 1.01];
    let e = rotation_error_deg(longer, half_turn);
    let stretch = (1.01f64 * 1.01 - 1.0).to_degrees();
    assert!(
        (e - stretch).abs() < 0.01 * stretch,
        "{e}° for a stretch of {stretch}°"
    );
    // Neither a unit key nor a wanted key's own length counts.
    // (The two differ in direction by f32 rounding only.)
    assert_eq!(rotation_error_deg(half_turn, half_turn), 0.0);
    assert_eq!(rotation_error_deg(longer, longer), 0.0);
    assert!(rotation_error_deg(half_turn, longer) < 1e-5);

    let a = motion::clip("sweep180x300");
    for budget in [0.2, 1.0, 1.7] {
        let opts = EncodeOptions {
            max_rotation_error_deg: budget,
            ..EncodeOptions::default()
        };
        let e = encode_v2(&a, &opts, None).unwrap();
        check(&a, &e, budget, opts.max_translation_error, "sweep");
        let dec = Anim::parse(&e.bytes, retro_anim::Game::Mp1)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        let worst = dec
            .channels
            .iter()
            .flat_map(|c| &c.rotations)
            .map(|q| q.iter().map(|&v| f64::from(v).powi(2)).sum::<f64>() - 1.0)
            .fold(0.0f64, f64::max);
        assert!(
            worst <= budget.to_radians(),
            "{budget}°: a key with |q|² − 1 = {worst}"
        );
    }
}
