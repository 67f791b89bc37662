//! The interval, path and tube routines against cases worked by hand.

use super::*;
use crate::rotation::preimage;
use crate::translation::{translation_tube, Track};
use retro_anim::math::fast_sin_r;

#[test]
fn the_width_is_that_of_the_best_path_through_the_tubes() {
    // Through single points the deltas are 5: width 4 ([-8, 7]).
    assert_eq!(
        least_width(&[vec![(0, 0)], vec![(5, 5)], vec![(10, 10)]]),
        Some(4)
    );
    // With room in each tube, 2 → 5 → 8 needs only deltas of 3: width 3 ([-4, 3]).
    assert_eq!(
        least_width(&[vec![(0, 2)], vec![(4, 6)], vec![(8, 10)]]),
        Some(3)
    );
    // A constant fits width 0, and a tube of two pieces lets the path take the near one.
    assert_eq!(
        least_width(&[vec![(7, 7)], vec![(-50, -40), (7, 9)]]),
        Some(0)
    );
    // The accumulators wrap: 32767 + 1 is -32768, so width 2 ([-2, 1]) is enough.
    assert_eq!(
        least_width(&[vec![(32767, 32767)], vec![(-32768, -32768)]]),
        Some(2)
    );
    assert_eq!(least_width(&[vec![(0, 0)], vec![]]), None);
}

#[test]
fn a_preimage_holds_exactly_the_integers_that_decode_close_enough() {
    let (rot_div, chord) = (2000i64, 4e-4);
    let k = std::f32::consts::FRAC_PI_2 / rot_div as f32;
    let decode = |v: i64| f64::from(fast_sin_r(k * v as f32));
    let target = decode(700) + 1e-5;
    let (lo, hi) = preimage(target, chord, fast_sin_error(), k, rot_div).expect("some fit");
    assert!(lo <= 700 && 700 <= hi);
    for v in lo - 3..=hi + 3 {
        let inside = (lo..=hi).contains(&v);
        assert_eq!((decode(v) - target).abs() <= chord, inside, "v = {v}");
    }
    // Past 1 nothing decodes within the chord.
    assert_eq!(preimage(1.5, chord, fast_sin_error(), k, rot_div), None);
}

#[test]
fn a_key_keeps_the_triples_within_the_error() {
    // A 20° turn about x: the triples within 0.1° keep y and z at 0 and x near the
    // integer of sin(10°).
    let half = 10f64.to_radians();
    let q = [half.cos(), half.sin(), 0.0, 0.0];
    let rot_div = 4000;
    let rule = Rule::new(0.1, false);
    let [x, y, z] = key_tubes(q, rule, fast_sin_error(), rot_div).expect("fits");
    let want = (half / (std::f64::consts::FRAC_PI_2 / rot_div as f64)).round() as i64;
    assert!(
        x.iter().any(|&(a, b)| a <= want && want <= b),
        "{x:?} {want}"
    );
    assert!(x.iter().all(|&(a, b)| b - a < 10), "{x:?}");
    for t in [y, z] {
        assert!(
            t.iter().all(|&(a, b)| a <= 0 && 0 <= b && b - a < 10),
            "{t:?}"
        );
    }
    // At rotDiv 10 one step is 18° of rotation: no triple is within 0.1°.
    assert!(key_tubes(q, rule, fast_sin_error(), 10).is_none());
    // The encoder's measure gives the same tubes for a key far from 180°.
    let stretch = Rule::new(0.1, true);
    let same = key_tubes(q, stretch, fast_sin_error(), rot_div).expect("fits");
    assert_eq!(
        same,
        key_tubes(q, rule, fast_sin_error(), rot_div).expect("fits")
    );
}

#[test]
fn a_key_at_half_a_turn_is_free_only_when_the_decode_is_normalised() {
    // 180° about (0.6, 0.8, 0): w = 0. Normalised, any length along the axis would do, so
    // the key is left free; counting the stretch, each component stays near the axis's.
    let q = [0.0, 0.6, 0.8, 0.0];
    let rot_div = 4000i64;
    let readme = key_tubes(q, Rule::new(0.5, false), fast_sin_error(), rot_div).expect("fits");
    assert!(readme.iter().all(|t| t == &vec![(-rot_div, rot_div)]));
    let engine = key_tubes(q, Rule::new(0.5, true), fast_sin_error(), rot_div).expect("fits");
    let k = std::f64::consts::FRAC_PI_2 / rot_div as f64;
    for (t, c) in engine.iter().zip([0.6f64, 0.8, 0.0]) {
        let want = (c.asin() / k).round() as i64;
        // Either sign of the key: within a few dozen steps of ±the component, never free.
        assert!(
            t.iter().all(|&(a, b)| b - a < 100) && t.iter().any(|&(a, b)| a <= want && want <= b),
            "{t:?} {want}"
        );
    }
}

#[test]
fn a_translation_tube_holds_every_integer_that_fits_somewhere_in_its_interval() {
    let (t, tol) = (0.3712, 0.0005);
    // One multiplier: exactly the integers within the tolerance.
    let m = 0.001;
    let tube = translation_tube(t, tol, m, m);
    for v in -500i64..=500 {
        let inside = tube.iter().any(|&(a, b)| a <= v && v <= b);
        assert_eq!((v as f64 * m - t).abs() <= tol, inside, "v = {v}");
    }
    // An interval: every integer that fits at any multiplier of it.
    let (m1, m2) = (0.001, 0.00103);
    let tube = translation_tube(t, tol, m1, m2);
    for v in -500i64..=500 {
        let fits = (0..=1000).any(|i| {
            let m = m1 + (m2 - m1) * f64::from(i) / 1000.0;
            (v as f64 * m - t).abs() <= tol
        });
        if fits {
            assert!(tube.iter().any(|&(a, b)| a <= v && v <= b), "v = {v}");
        }
    }
    // A value within the tolerance of 0 may be stored as 0 at any multiplier.
    assert!(translation_tube(0.0002, tol, 5.0, 6.0).contains(&(0, 0)));
}

#[test]
fn the_translation_bound_takes_the_best_multiplier_of_either_sign() {
    let track = |target: Vec<f64>| Track {
        tol: vec![0.0005; target.len()],
        target,
    };
    // A ramp of 0.01 a key: at −0.01 every delta is −1, which one bit holds ({−1, 0}); at
    // +0.01 the deltas are +1 and need two. A constant 0.2 costs nothing at −0.01 (−20).
    let ramp = track((0..50).map(|k| 0.01 * f64::from(k)).collect());
    let still = track(vec![0.2; 50]);
    let (bits, mult) = translation_bound(&[ramp, still]);
    assert_eq!(bits, 1);
    assert!((mult + 0.01).abs() < 1e-5, "{mult}");
    // Nothing away from 0: no bits, no multiplier.
    assert_eq!(translation_bound(&[track(vec![0.0001; 10])]), (0, 0.0));
}
