//! A lower bound on the size of any version 2 file that holds a motion clip within a rotation
//! error, next to metaforce's bytes and ours (issue #12's size target):
//! `cargo run --release -p retro-anim --example encoder_bound`.
//!
//! The bound covers every file that stores the clip's frames as its keys, at the clip's frame
//! rate, with rotation integers in the decoder's principal range (|v| ≤ rotDiv, `v = rotDiv`
//! meaning 1.0). Whether frames could be dropped at all is checked separately (below). Within
//! that, it gives every component more freedom than the format does, so no real file is smaller:
//!
//! - Each key's integers are tested as the engine decodes them: every triple (x, y, z) whose
//!   components each lie within the chord `2·sin(θ/4)` of the clip's (or of its negation,
//!   chosen per key), plus FastSinR's largest error, is decoded with FastSinR and w from the
//!   three (its sign bit free), and kept if the rotation is within θ. Each component's tube at
//!   that key is the span of the kept triples' values, so the three components may each take
//!   any value some within-θ triple uses, not only values they could take together. Keys whose
//!   |w| is within the chord are left free, because a decode with w = 0 may point anywhere
//!   after normalising. A first pass with the per-component boxes alone skips the rotDivs that
//!   cannot win.
//! - The per-component widths are the least that any integer path through those tubes needs
//!   (exact, by interval propagation, with the 16-bit wrap), for every rotDiv from 1 to 32767,
//!   and the file takes the best rotDiv. The scan skips a rotDiv once it cannot beat our own
//!   encoder's bits per key: a file that exists.
//! - Translations cost 0 bits; every channel costs 17 descriptor bytes (26 for bone 3, which
//!   must have a translation), one w-sign bit per key, and nothing for a channel that stays
//!   within θ of the identity.
//!
//! Frame dropping: a frame can only be left out if it lies inside a gap (a, b) such that the
//! clip's translations at every frame inside are within twice the translation budget (the
//! README's per-component measure) of the line between a and b, since each stored end may be
//! off by one budget, and the clip's rotations there within a little over 2θ of the engine's
//! blend of the ends. The count of frames that pass that test is printed: 0 means every file
//! must store every frame, and the bound covers every file at the clip's frame rate; otherwise
//! no bound is given.

#[path = "../benches/common/motion.rs"]
mod motion;

use rayon::prelude::*;
use retro_anim::encode::encode_v2;
use retro_anim::math::{fast_sin_r, slerp_engine};
use retro_anim::Animation;
use std::sync::atomic::{AtomicU64, Ordering};

/// An integer interval, inclusive.
type Span = (i64, i64);

/// FastSinR's largest error against `sin` on the principal range, plus float slack.
fn fast_sin_error() -> f64 {
    let n = 2_000_000;
    let worst = (0..=n)
        .map(|i| {
            let a = (-1.0 + 2.0 * i as f64 / n as f64) * std::f64::consts::FRAC_PI_2;
            let a32 = a as f32;
            (f64::from(fast_sin_r(a32)) - f64::from(a32).sin()).abs()
        })
        .fold(0.0, f64::max);
    worst + 1e-6
}

/// The unit quaternions of one channel, (w, x, y, z), in f64.
fn unit_rotations(a: &Animation, c: usize) -> Vec<[f64; 4]> {
    a.channels[c]
        .rotations
        .iter()
        .map(|q| {
            let q = q.map(f64::from);
            let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            q.map(|v| v / n)
        })
        .collect()
}

/// The integers `v` in [-rot_div, rot_div] whose engine-decoded component
/// `FastSinR(fl32(k·v))` is within `chord` of `target`: the candidates from `asin` (widened by
/// FastSinR's error and one integer for the f32 product), each then decoded and tested; the
/// span from the first to the last that passes (a superset, should the decode not be
/// monotonic).
fn preimage(target: f64, chord: f64, e_sin: f64, k: f32, rot_div: i64) -> Option<Span> {
    let kd = f64::from(k);
    let lo = (target - chord - e_sin).clamp(-1.0, 1.0).asin() / kd;
    let hi = (target + chord + e_sin).clamp(-1.0, 1.0).asin() / kd;
    let (lo, hi) = (
        (lo.floor() as i64 - 1).max(-rot_div),
        (hi.ceil() as i64 + 1).min(rot_div),
    );
    let passes = |v: i64| (f64::from(fast_sin_r(k * v as f32)) - target).abs() <= chord;
    let first = (lo..=hi).find(|&v| passes(v))?;
    let last = (first..=hi).rev().find(|&v| passes(v))?;
    Some((first, last))
}

/// Sorted, merged.
fn normalise(mut spans: Vec<Span>) -> Vec<Span> {
    spans.sort_unstable();
    let mut out: Vec<Span> = Vec::with_capacity(spans.len());
    for s in spans {
        match out.last_mut() {
            Some(last) if s.0 <= last.1 + 1 => last.1 = last.1.max(s.1),
            _ => out.push(s),
        }
    }
    out
}

/// Whether some integer path runs through every tube with deltas in [lo, hi] (mod 2¹⁶, as the
/// engine's accumulators wrap).
fn path_exists(tubes: &[Vec<Span>], lo: i64, hi: i64) -> bool {
    let mut reach = tubes[0].clone();
    for tube in &tubes[1..] {
        let mut next = Vec::new();
        for &(a, b) in &reach {
            for shift in [-65536, 0, 65536] {
                next.push((a + lo + shift, b + hi + shift));
            }
        }
        let next = normalise(next);
        let mut kept = Vec::new();
        for &(a, b) in &next {
            for &(c, d) in tube {
                let (s, e) = (a.max(c), b.min(d));
                if s <= e {
                    kept.push((s, e));
                }
            }
        }
        reach = normalise(kept);
        if reach.is_empty() {
            return false;
        }
    }
    true
}

/// The least two's-complement width (0..=16) of a path through the tubes; None if no width
/// works (an empty tube).
fn least_width(tubes: &[Vec<Span>]) -> Option<u32> {
    if tubes.iter().any(|t| t.is_empty()) {
        return None;
    }
    let fits = |w: u32| {
        let (lo, hi) = if w == 0 {
            (0, 0)
        } else {
            (-(1i64 << (w - 1)), (1i64 << (w - 1)) - 1)
        };
        path_exists(tubes, lo, hi)
    };
    // A wider range admits every path a narrower one does, so bisect.
    let (mut lo, mut hi) = (0u32, 16u32);
    if !fits(hi) {
        return None;
    }
    while lo < hi {
        let mid = (lo + hi) / 2;
        if fits(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    Some(lo)
}

/// The tubes of one component for one rotDiv.
fn tubes(rots: &[[f64; 4]], comp: usize, chord: f64, e_sin: f64, rot_div: i64) -> Vec<Vec<Span>> {
    let k = std::f32::consts::FRAC_PI_2 / rot_div as f32;
    rots.iter()
        .map(|q| {
            if q[0].abs() <= chord + 1e-6 {
                return vec![(-rot_div, rot_div)];
            }
            let spans = [1.0, -1.0]
                .into_iter()
                .filter_map(|s| preimage(s * q[comp], chord, e_sin, k, rot_div))
                .collect();
            normalise(spans)
        })
        .collect()
}

/// Most integer triples one key's exact pass decodes; a key with more keeps its per-component
/// tubes (a superset, so the bound stays a bound).
const MAX_TRIPLES: i64 = 200_000;

/// One key's tubes for x, y and z from the triples that decode within θ as a whole: for each
/// sign, every triple of the per-component tubes is decoded as the engine does (w from the
/// three, its sign bit free) and kept if the rotation is within θ; each component's tube is the
/// span of the kept triples' values. None if no triple is within θ (this rotDiv cannot hold the
/// key). Keys whose |w| is within the chord stay free, as in [`tubes`].
fn key_tubes(
    q: [f64; 4],
    theta: f64,
    chord: f64,
    e_sin: f64,
    rot_div: i64,
) -> Option<[Vec<Span>; 3]> {
    let free = || vec![(-rot_div, rot_div)];
    if q[0].abs() <= chord + 1e-6 {
        return Some([free(), free(), free()]);
    }
    let k = std::f32::consts::FRAC_PI_2 / rot_div as f32;
    let mut out: [Vec<Span>; 3] = Default::default();
    for s in [1.0, -1.0] {
        let boxes: Option<Vec<Span>> = (1..4)
            .map(|i| preimage(s * q[i], chord, e_sin, k, rot_div))
            .collect();
        let Some(boxes) = boxes else { continue };
        let count: i64 = boxes.iter().map(|b| b.1 - b.0 + 1).product();
        if count > MAX_TRIPLES {
            for (o, b) in out.iter_mut().zip(&boxes) {
                o.push(*b);
            }
            continue;
        }
        let decode = |v: i64| f64::from(fast_sin_r(k * v as f32));
        let mut hull: [Option<Span>; 3] = [None; 3];
        for x in boxes[0].0..=boxes[0].1 {
            let dx = decode(x);
            for y in boxes[1].0..=boxes[1].1 {
                let dy = decode(y);
                for z in boxes[2].0..=boxes[2].1 {
                    let dz = decode(z);
                    let ss = dx * dx + dy * dy + dz * dz;
                    let w = (1.0 - ss).max(0.0).sqrt().copysign(s * q[0]);
                    let n = (w * w + ss).sqrt();
                    let d = [w / n, dx / n, dy / n, dz / n];
                    // The slack covers the engine's f32 square root against this f64 one.
                    if angle(d, q) <= theta + 1e-6 {
                        for (h, v) in hull.iter_mut().zip([x, y, z]) {
                            *h = Some(h.map_or((v, v), |(a, b)| (a.min(v), b.max(v))));
                        }
                    }
                }
            }
        }
        for (o, h) in out.iter_mut().zip(hull) {
            o.extend(h);
        }
    }
    if out.iter().any(|o| o.is_empty()) {
        return None;
    }
    Some(out.map(normalise))
}

/// The angle between two unit quaternions, in radians.
fn angle(a: [f64; 4], b: [f64; 4]) -> f64 {
    let dot: f64 = (0..4).map(|i| a[i] * b[i]).sum();
    2.0 * dot.abs().min(1.0).acos()
}

/// The engine's blend (`CAnimMathUtils::Slerp`) of two keys, the second in the first's
/// hemisphere (as an encoder stores them).
fn blend(a: [f64; 4], b: [f64; 4], t: f64) -> [f64; 4] {
    let dot: f64 = (0..4).map(|i| a[i] * b[i]).sum();
    let b = if dot < 0.0 { b.map(|v| -v) } else { b };
    slerp_engine(a.map(|v| v as f32), b.map(|v| v as f32), t as f32).map(f64::from)
}

/// Frames that pass the necessary test for being left out (see the module text): inside some
/// gap, every translation within twice its budget of the line and every rotation within a
/// little over twice θ of the engine's blend of the gap's ends (each end may be θ off; the
/// margin covers the blend moving a little more than its ends do, for gaps up to 30°; larger
/// gaps pass).
fn droppable_frames(a: &Animation, theta_deg: f64, translation_budget: f64) -> usize {
    let theta = theta_deg.to_radians();
    let tracks: Vec<&Vec<[f32; 3]>> = a
        .channels
        .iter()
        .filter_map(|c| c.translations.as_ref())
        .collect();
    let rotations: Vec<Vec<[f64; 4]>> = (0..a.channels.len())
        .map(|c| unit_rotations(a, c))
        .collect();
    let n = a.frames.len();
    let fits = |lo: usize, hi: usize| {
        let line = tracks.iter().all(|t| {
            (lo + 1..hi).all(|i| {
                let u = (i - lo) as f64 / (hi - lo) as f64;
                (0..3).all(|j| {
                    let (p, q) = (f64::from(t[lo][j]), f64::from(t[hi][j]));
                    (p + (q - p) * u - f64::from(t[i][j])).abs() <= 2.0 * translation_budget + 1e-6
                })
            })
        });
        line && rotations.iter().all(|r| {
            angle(r[lo], r[hi]) > 30f64.to_radians()
                || (lo + 1..hi).all(|i| {
                    let u = (i - lo) as f64 / (hi - lo) as f64;
                    angle(blend(r[lo], r[hi], u), r[i]) <= 2.1 * theta + 1e-5
                })
        })
    };
    (1..n.saturating_sub(1))
        .filter(|&j| (0..j).any(|lo| (j + 1..n).any(|hi| fits(lo, hi))))
        .count()
}

/// The bound in bytes, with the rotDiv that gives it and its bits per key.
fn bound(a: &Animation, theta_deg: f64, e_sin: f64, cutoff: u64) -> (u64, i64, u64) {
    let theta = theta_deg.to_radians();
    let chord = 2.0 * (theta / 4.0).sin();
    let channels: Vec<Vec<[f64; 4]>> = (0..a.channels.len())
        .map(|c| unit_rotations(a, c))
        .collect();
    // A channel that never leaves the identity by more than θ could be left out.
    let moving: Vec<usize> = (0..channels.len())
        .filter(|&c| {
            a.channels[c].bone_id == 3
                || channels[c]
                    .iter()
                    .any(|q| 2.0 * q[0].abs().min(1.0).acos() > theta)
        })
        .collect();
    // Every rotDiv, in parallel. A rotDiv stops as soon as it cannot beat the best so far,
    // which starts at `cutoff` (a file that exists): first with per-component tubes, then,
    // if it still can, with each key's exact tubes (never wider, so never fewer bits).
    let best = AtomicU64::new(cutoff);
    let bits_at = |rot_div: i64, exact: bool| -> Option<u64> {
        let mut bits = 0u64;
        for &c in &moving {
            bits += 1;
            let per_key: Vec<[Vec<Span>; 3]> = if exact {
                channels[c]
                    .iter()
                    .map(|&q| key_tubes(q, theta, chord, e_sin, rot_div))
                    .collect::<Option<_>>()?
            } else {
                Vec::new()
            };
            for comp in 1..4 {
                let t = if exact {
                    per_key.iter().map(|k| k[comp - 1].clone()).collect()
                } else {
                    tubes(&channels[c], comp, chord, e_sin, rot_div)
                };
                bits += u64::from(least_width(&t)?);
            }
            if bits >= best.load(Ordering::Relaxed) {
                return None;
            }
        }
        Some(bits)
    };
    let found = (1..=32767i64)
        .into_par_iter()
        .filter_map(|rot_div| {
            bits_at(rot_div, false)?;
            let bits = bits_at(rot_div, true)?;
            best.fetch_min(bits, Ordering::Relaxed);
            Some((bits, rot_div))
        })
        .min();
    // Nothing below the cutoff: the bound is the cutoff itself.
    let (bits, rot_div) = found.unwrap_or((cutoff, 0));
    let keys = a.frames.len() as u64 - 1;
    let bitmap_words = (u64::from(*a.frames.last().expect("frames")) + 1).div_ceil(32);
    let descriptors: u64 = moving
        .iter()
        .map(|&c| if a.channels[c].bone_id == 3 { 26 } else { 17 })
        .sum();
    let bytes = 0x34 + 4 * bitmap_words + 8 + descriptors + 4 * (bits * keys).div_ceil(32);
    (bytes, rot_div, bits)
}

fn main() {
    let e_sin = fast_sin_error();
    println!("FastSinR's largest error on the principal range: {e_sin:.3e}");
    println!();
    println!("| clip | rotation error | droppable frames | lower bound | metaforce rules | ours | bound / metaforce | ours / metaforce |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- |");
    for name in motion::clip_names() {
        let a = motion::clip(&name);
        let base = motion::baseline(&a);
        let same = motion::budget_at_baseline(&name, &base);
        let theta = same.max_rotation_error_deg;
        let ours = encode_v2(&a, &same, None).expect("encodes");
        let dropped = droppable_frames(&a, theta, same.max_translation_error);
        let mf = base.report.bytes as f64;
        // With frames that might be left out, the every-frame bound says nothing.
        let (bound_cell, ratio_cell) = if dropped == 0 {
            let (bytes, rot_div, bits) = bound(&a, theta, e_sin, ours.report.bits_per_key);
            let at = if rot_div == 0 {
                "no rotDiv beats our file".to_string()
            } else {
                format!("rotDiv {rot_div}")
            };
            (
                format!("{bytes} B ({at}, {bits} bits/key)"),
                format!("{:.3}", bytes as f64 / mf),
            )
        } else {
            ("—".to_string(), "—".to_string())
        };
        println!(
            "| {name} | {theta:.4}° | {dropped} of {} | {bound_cell} | {} B | {} B | {ratio_cell} | {:.3} |",
            a.frames.len(),
            base.report.bytes,
            ours.report.bytes,
            ours.report.bytes as f64 / mf,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let theta = 0.1f64.to_radians();
        let chord = 2.0 * (theta / 4.0).sin();
        let [x, y, z] = key_tubes(q, theta, chord, fast_sin_error(), rot_div).expect("fits");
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
        assert!(key_tubes(q, theta, chord, fast_sin_error(), 10).is_none());
    }
}
