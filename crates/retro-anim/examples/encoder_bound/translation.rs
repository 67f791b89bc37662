//! Translations: the least bits per key over every multiplier.

use crate::paths::{least_width, normalise, Span};
use rayon::prelude::*;
use retro_anim::Animation;

/// One translation component's targets and the tolerance at each key: the budget (the README's
/// per-component measure, which every Euclidean budget also meets) plus the rounding of the
/// engine's f32 product.
pub(crate) struct Track {
    pub(crate) target: Vec<f64>,
    pub(crate) tol: Vec<f64>,
}

/// The integers v in [-32768, 32768] (either sign of transMult, so one more than s16 holds)
/// for which some multiplier m in [m1, m2] puts `v·m` within `tol` of `t`: a superset, for every
/// m of the interval at once, of the integers that fit at that m.
pub(crate) fn translation_tube(t: f64, tol: f64, m1: f64, m2: f64) -> Vec<Span> {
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
pub(crate) fn translation_bits_in(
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
pub(crate) fn translation_bound(tracks: &[Track]) -> (u64, f64) {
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
pub(crate) type Scored = (u64, (f64, f64), (u64, f64));

/// [`translation_bound`] over the multipliers of one sign.
pub(crate) fn translation_bound_signed(tracks: &[Track], negative: bool) -> (u64, f64) {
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
pub(crate) fn translation_tracks(a: &Animation, budget: f64) -> (Vec<Track>, Vec<usize>) {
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
