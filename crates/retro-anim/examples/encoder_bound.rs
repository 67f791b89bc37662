//! A lower bound on the size of any version 2 file that holds a motion clip within a rotation
//! error, next to metaforce's bytes and ours (issue #12's size target):
//! `cargo run --release -p retro-anim --example encoder_bound [-- [<folder of clips>] [--stretch]]`.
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
//! - With `--stretch`, rotations are measured as the encoder measures them
//!   (`rotation_error_deg`): a decode longer than 1 (w clamped to 0 near 180°) counts its
//!   length, since the engine scales everything below the bone by it. Then no key is free, and
//!   each component's box is 2·tan(θ/4)/(1 − tan(θ/4)) wide on either side, which holds every
//!   decode within θ by that measure, however long. That is a bound for files within the budget
//!   as the encoder counts it, not as the README does.
//! - The per-component widths are the least that any integer path through those tubes needs
//!   (exact, by interval propagation, with the 16-bit wrap), for every rotDiv from 1 to 32767,
//!   and the file takes the best rotDiv. The scan skips a rotDiv once it cannot beat our own
//!   encoder's bits per key: a file that exists.
//! - Translations: each component's tube at a key holds the integers that some multiplier of
//!   an interval puts within the translation budget of the clip (per component, which every
//!   Euclidean budget also meets), and the least path widths over those tubes bound every
//!   multiplier of the interval at once. A branch and bound over the multipliers of either sign
//!   (halving every interval whose bound could still beat the best exact multiplier found) gives
//!   the least translation bits of any file. A channel whose translation stays inside a box of
//!   twice the budget costs nothing (it could rest on its skeleton's offset), except bone 3's.
//! - Every channel costs 8 descriptor bytes and 9 per key block it stores, one w-sign bit per
//!   key with a rotation, and nothing for a channel that stays within θ of the identity and
//!   needs no translation.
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
use retro_anim::anim::v2::KeyBlock;
use retro_anim::encode::encode_v2;
use retro_anim::encode::rotation_error_deg;
use retro_anim::math::{fast_sin_r, slerp_engine, sqrt_f};
use retro_anim::{Anim, Animation};
use std::sync::atomic::{AtomicU64, Ordering};

/// An integer interval, inclusive.
type Span = (i64, i64);

/// How a key's rotation error is measured.
#[derive(Clone, Copy)]
struct Rule {
    /// The budget, radians.
    theta: f64,
    /// How far each component of a decode within the budget can be from the key's (or its
    /// negation's).
    half: f64,
    /// With `--stretch`: the encoder's own measure, where a decode longer than 1 (w clamped
    /// to 0) counts its length; else the README's, which normalises the decode.
    stretch: bool,
}

impl Rule {
    fn new(theta_deg: f64, stretch: bool) -> Rule {
        let theta = theta_deg.to_radians();
        // Unit against unit: the chord. Longer than 1 (only with the stretch counted): the
        // decode d has |d − q| ≤ t·|d + q| with t = tan(θ/4), so |d| ≤ (1 + t)/(1 − t) and
        // |d − q| ≤ 2t/(1 − t).
        let t = (theta / 4.0).tan();
        let half = if stretch {
            2.0 * t / (1.0 - t)
        } else {
            2.0 * (theta / 4.0).sin()
        };
        Rule {
            theta,
            half,
            stretch,
        }
    }

    /// Keys the README's measure leaves free: a decode with w clamped to 0 has any length, so
    /// after normalising its integers may lie anywhere along its direction.
    fn free(&self, q: [f64; 4]) -> bool {
        !self.stretch && q[0].abs() <= self.half + 1e-6
    }
}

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
fn tubes(rots: &[[f64; 4]], comp: usize, rule: Rule, e_sin: f64, rot_div: i64) -> Vec<Vec<Span>> {
    let k = std::f32::consts::FRAC_PI_2 / rot_div as f32;
    rots.iter()
        .map(|&q| {
            if rule.free(q) {
                return vec![(-rot_div, rot_div)];
            }
            let spans = [1.0, -1.0]
                .into_iter()
                .filter_map(|s| preimage(s * q[comp], rule.half, e_sin, k, rot_div))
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
/// key). Keys the README's measure leaves free stay free, as in [`tubes`].
fn key_tubes(q: [f64; 4], rule: Rule, e_sin: f64, rot_div: i64) -> Option<[Vec<Span>; 3]> {
    let free = || vec![(-rot_div, rot_div)];
    if rule.free(q) {
        return Some([free(), free(), free()]);
    }
    let q32 = q.map(|v| v as f32);
    let theta_deg = rule.theta.to_degrees();
    let k = std::f32::consts::FRAC_PI_2 / rot_div as f32;
    let mut out: [Vec<Span>; 3] = Default::default();
    for s in [1.0, -1.0] {
        let boxes: Option<Vec<Span>> = (1..4)
            .map(|i| preimage(s * q[i], rule.half, e_sin, k, rot_div))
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
                    let within = if rule.stretch {
                        // As the engine decodes (f32, w clamped to 0 when x² + y² + z² ≥ 1)
                        // and as the encoder measures; the sign of w is free.
                        let (fx, fy, fz) = (dx as f32, dy as f32, dz as f32);
                        let w = sqrt_f((1.0 - (fx * fx + fy * fy + fz * fz)).max(0.0));
                        [w, -w]
                            .iter()
                            .any(|&w| rotation_error_deg([w, fx, fy, fz], q32) <= theta_deg + 1e-6)
                    } else {
                        let ss = dx * dx + dy * dy + dz * dz;
                        let w = (1.0 - ss).max(0.0).sqrt().copysign(s * q[0]);
                        let n = (w * w + ss).sqrt();
                        let d = [w / n, dx / n, dy / n, dz / n];
                        // The slack covers the engine's f32 square root against this f64 one.
                        angle(d, q) <= rule.theta + 1e-6
                    };
                    if within {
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

/// One translation component's targets and the tolerance at each key: the budget (the README's
/// per-component measure, which every Euclidean budget also meets) plus the rounding of the
/// engine's f32 product.
struct Track {
    target: Vec<f64>,
    tol: Vec<f64>,
}

/// The integers v in [-32768, 32768] (either sign of transMult, so one more than s16 holds)
/// for which some multiplier m in [m1, m2] puts `v·m` within `tol` of `t`: a superset, for every
/// m of the interval at once, of the integers that fit at that m.
fn translation_tube(t: f64, tol: f64, m1: f64, m2: f64) -> Vec<Span> {
    let mut spans = Vec::new();
    // v > 0: v·m runs over [v·m1, v·m2].
    let (lo, hi) = (
        ((t - tol) / m2).ceil().max(1.0),
        ((t + tol) / m1).floor().min(32768.0),
    );
    if lo <= hi {
        spans.push((lo as i64, hi as i64));
    }
    // v < 0: v·m runs over [v·m2, v·m1].
    let (lo, hi) = (
        ((t - tol) / m1).ceil().max(-32768.0),
        ((t + tol) / m2).floor().min(-1.0),
    );
    if lo <= hi {
        spans.push((lo as i64, hi as i64));
    }
    if t.abs() <= tol {
        spans.push((0, 0));
    }
    normalise(spans)
}

/// The least translation bits per key over every multiplier in [m1, m2], or in [−m2, −m1] with
/// `negative` (a lower bound for each of them); None if no multiplier there holds every track,
/// and `cap` once the sum reaches it.
fn translation_bits_in(
    tracks: &[Track],
    m1: f64,
    m2: f64,
    negative: bool,
    cap: u64,
) -> Option<u64> {
    let mut bits = 0u64;
    for tr in tracks {
        let tubes: Vec<Vec<Span>> = tr
            .target
            .iter()
            .zip(&tr.tol)
            .map(|(&t, &e)| {
                // v·(−m) = (−v)·m. The two's-complement widths are not symmetric, so a path and
                // its negation may differ by a bit.
                let tube = translation_tube(t, e, m1, m2);
                if negative {
                    normalise(tube.into_iter().map(|(a, b)| (-b, -a)).collect())
                } else {
                    tube
                }
            })
            .collect();
        bits += u64::from(least_width(&tubes)?);
        if bits >= cap {
            return Some(cap);
        }
    }
    Some(bits)
}

/// The least translation bits per key of any file, over every multiplier, with a multiplier that
/// reaches it (up to the search's resolution), by branch and bound: each interval of
/// multipliers gets the bound of [`translation_bits_in`]; the intervals that could still hold
/// something below the best multiplier found so far are halved, until none is left or they are
/// a few f32 steps wide (then the smallest interval bound is the answer).
fn translation_bound(tracks: &[Track]) -> (u64, f64) {
    let (pos, neg) = (
        translation_bound_signed(tracks, false),
        translation_bound_signed(tracks, true),
    );
    if neg.0 < pos.0 {
        (neg.0, -neg.1)
    } else {
        pos
    }
}

/// An interval of multipliers with its bound, and the exact bits at its midpoint.
type Scored = (u64, (f64, f64), (u64, f64));

/// [`translation_bound`] over the multipliers of one sign.
fn translation_bound_signed(tracks: &[Track], negative: bool) -> (u64, f64) {
    // A multiplier must let s16 reach the largest value, and one above the largest value leaves
    // only 0 (which holds nothing that moves more than the budget from the origin).
    let reach = |f: fn(f64, f64) -> f64| {
        tracks
            .iter()
            .flat_map(|t| {
                t.target
                    .iter()
                    .zip(&t.tol)
                    .map(move |(&v, &e)| f(v.abs(), e))
            })
            .fold(0.0, f64::max)
    };
    let (m_lo, m_hi) = (reach(|v, e| (v - e) / 32768.0), reach(|v, e| v + e));
    if m_lo <= 0.0 {
        // Every value is within the budget of 0: the multiplier 0 stores nothing.
        return (0, 0.0);
    }
    let exact = |m: f64| translation_bits_in(tracks, m, m, negative, u64::MAX).unwrap_or(u64::MAX);
    let n = 4096;
    let ratio = (m_hi / m_lo).powf(1.0 / n as f64);
    let mut leaves: Vec<(f64, f64)> = (0..n)
        .map(|i| (m_lo * ratio.powi(i), m_lo * ratio.powi(i + 1)))
        .collect();
    let mut best = (u64::MAX, 0.0);
    let mut floor = u64::MAX;
    while !leaves.is_empty() {
        let cap = best.0;
        let scored: Vec<Scored> = leaves
            .par_iter()
            .filter_map(|&(a, b)| {
                let g = translation_bits_in(tracks, a, b, negative, cap)?;
                let mid = (a * b).sqrt();
                Some((g, (a, b), (exact(mid), mid)))
            })
            .collect();
        for s in &scored {
            if s.2 .0 < best.0 {
                best = s.2;
            }
        }
        let mut next = Vec::new();
        for (g, (a, b), _) in scored {
            if g >= best.0 {
                continue;
            }
            // A few f32 steps wide: the interval's bound is as good as the search gets.
            if b - a <= a * 1e-6 {
                floor = floor.min(g);
                continue;
            }
            let mid = (a * b).sqrt();
            next.push((a, mid));
            next.push((mid, b));
        }
        leaves = next;
    }
    (floor.min(best.0), best.1)
}

/// The translation tracks of `a` that any file must store: every component of a channel whose
/// translation leaves a box of twice the budget (a channel that stays inside one could rest on
/// its skeleton's offset), and all of bone 3's.
fn translation_tracks(a: &Animation, budget: f64) -> (Vec<Track>, Vec<usize>) {
    let mut tracks = Vec::new();
    let mut channels = Vec::new();
    for (c, ch) in a.channels.iter().enumerate() {
        let Some(t) = &ch.translations else { continue };
        let spread = (0..3).any(|j| {
            let (lo, hi) = t.iter().fold((f64::MAX, f64::MIN), |(lo, hi), v| {
                (lo.min(f64::from(v[j])), hi.max(f64::from(v[j])))
            });
            hi - lo > 2.0 * budget
        });
        if !spread && ch.bone_id != 3 {
            continue;
        }
        channels.push(c);
        for j in 0..3 {
            let target: Vec<f64> = t.iter().map(|v| f64::from(v[j])).collect();
            let tol = target
                .iter()
                .map(|v| budget + (v.abs() + budget) * f64::from(f32::EPSILON) + 1e-9)
                .collect();
            tracks.push(Track { target, tol });
        }
    }
    (tracks, channels)
}

/// The bound in bytes, with the rotDiv that gives it and its rotation bits per key, for a file
/// whose translations need at least `trans_bits` per key on the channels `translated`.
fn bound(
    a: &Animation,
    rule: Rule,
    e_sin: f64,
    cutoff: u64,
    (trans_bits, translated): (u64, &[usize]),
) -> (u64, i64, u64) {
    let theta = rule.theta;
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
    let best = AtomicU64::new(cutoff.saturating_sub(trans_bits));
    let bits_at = |rot_div: i64, exact: bool| -> Option<u64> {
        let mut bits = 0u64;
        for &c in &moving {
            bits += 1;
            let per_key: Vec<[Vec<Span>; 3]> = if exact {
                channels[c]
                    .iter()
                    .map(|&q| key_tubes(q, rule, e_sin, rot_div))
                    .collect::<Option<_>>()?
            } else {
                Vec::new()
            };
            for comp in 1..4 {
                let t = if exact {
                    per_key.iter().map(|k| k[comp - 1].clone()).collect()
                } else {
                    tubes(&channels[c], comp, rule, e_sin, rot_div)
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
    let (rot_bits, rot_div) = found.unwrap_or((cutoff.saturating_sub(trans_bits), 0));
    let keys = a.frames.len() as u64 - 1;
    let bitmap_words = (u64::from(*a.frames.last().expect("frames")) + 1).div_ceil(32);
    // A descriptor is 8 bytes and 9 per key block; a channel with neither block can go.
    let descriptors: u64 = (0..a.channels.len())
        .map(|c| {
            let blocks = u64::from(moving.contains(&c)) + u64::from(translated.contains(&c));
            if blocks == 0 {
                0
            } else {
                8 + 9 * blocks
            }
        })
        .sum();
    let bits = rot_bits + trans_bits;
    let bytes = 0x34 + 4 * bitmap_words + 8 + descriptors + 4 * (bits * keys).div_ceil(32);
    (bytes, rot_div, rot_bits)
}

/// Our file's rotation bits (w sign and widths) and translation bits per key.
fn our_bits(anim: &Anim) -> (u64, u64) {
    let Anim::V2(v2) = anim else {
        return (0, 0);
    };
    let widths = |b: &Option<KeyBlock>| {
        b.as_ref()
            .map_or(0, |b| b.components.iter().map(|c| u64::from(c.bits)).sum())
    };
    v2.channels.iter().fold((0, 0), |(r, t), c| {
        (
            r + widths(&c.rotation) + u64::from(c.rotation.is_some()),
            t + widths(&c.translation),
        )
    })
}

fn main() {
    motion::use_dir_from_args();
    let stretch = std::env::args().any(|a| a == "--stretch");
    let e_sin = fast_sin_error();
    println!("FastSinR's largest error on the principal range: {e_sin:.3e}");
    println!(
        "Rotations measured {}.",
        if stretch {
            "as the encoder measures them (a decode longer than 1 counts its length)"
        } else {
            "as the motion README does (the decode normalised)"
        }
    );
    println!();
    println!("| clip | rotation error | droppable frames | lower bound | metaforce rules | ours | bound / metaforce | ours / metaforce | ours / bound |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for name in motion::clip_names() {
        let a = motion::clip(&name);
        let base = motion::baseline(&a);
        let same = motion::budget_at_baseline(&name, &a, &base);
        let theta = same.max_rotation_error_deg;
        let ours = encode_v2(&a, &same, None).expect("encodes");
        let (our_rot, our_trans) = our_bits(&ours.anim);
        let dropped = droppable_frames(&a, theta, same.max_translation_error);
        let mf = base.report.bytes as f64;
        let ours_bytes = ours.report.bytes as f64;
        // With frames that might be left out, the every-frame bound says nothing.
        let (bound_cell, ratio_cells) = if dropped == 0 {
            let (tracks, translated) = translation_tracks(&a, same.max_translation_error);
            let (trans_bits, mult) = translation_bound(&tracks);
            let (bytes, rot_div, rot_bits) = bound(
                &a,
                Rule::new(theta, stretch),
                e_sin,
                ours.report.bits_per_key,
                (trans_bits, &translated),
            );
            let at = if rot_div == 0 {
                "no rotDiv beats our file".to_string()
            } else {
                format!("rotDiv {rot_div}")
            };
            (
                format!(
                    "{bytes} B ({at}, transMult {mult:.4e}; {rot_bits} + {trans_bits} bits/key)"
                ),
                format!(
                    "{:.3} | {:.3} | {:.3}",
                    bytes as f64 / mf,
                    ours_bytes / mf,
                    ours_bytes / bytes as f64
                ),
            )
        } else {
            ("—".to_string(), format!("— | {:.3} | —", ours_bytes / mf))
        };
        println!(
            "| {name} | {theta:.4}° | {dropped} of {} | {bound_cell} | {} B | {} B ({our_rot} + {our_trans} bits/key) | {ratio_cells} |",
            a.frames.len(),
            base.report.bytes,
            ours.report.bytes,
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
                t.iter().all(|&(a, b)| b - a < 100)
                    && t.iter().any(|&(a, b)| a <= want && want <= b),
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
}
