//! The search for the smallest file within the budget: which frames to store, the rotation
//! divisor, the translation multiplier, and the integers of every stored key inside its error
//! tube. Nothing here assumes that the error falls monotonically with the divisor: every
//! candidate is checked frame by frame with the engine's decode and blend, and the finest
//! encoding (the format's floor for the data) is always a fallback.

use super::build::{file_bytes, ChannelInts};
use super::frames::{sample_plan, segment_errors, select_frames};
use super::measure::{rotation_error_deg, translation_error};
use super::prepare::dot;
use super::quantise::{
    decode_rotation, decode_translation, quantise_rotation, quantise_translation, rot_step,
    rotation_tube, solve_path, translation_tube, QRot, ROT_MAX,
};
use crate::animation::Animation;
use crate::math::{lerp_engine, run_fma, slerp_engine, with_fma, FmaKernel, Quat};
use rayon::prelude::*;

/// Rounds of tube shrinking before a candidate is given up.
const REPAIR_ROUNDS: usize = 16;

/// The largest rotation divisor that keeps every integer within ±32767.
pub(crate) fn max_rot_div(a: &Animation) -> u32 {
    let m = a
        .channels
        .iter()
        .flat_map(|c| {
            c.rotations
                .iter()
                .flat_map(|q| q[1..].iter().map(|v| v.abs()))
        })
        .fold(0.0f32, f32::max)
        .min(1.0);
    if m <= 1e-6 {
        return 1 << 22;
    }
    // A small margin: the quantiser searches a few integers around the arcsine estimate.
    let limit = 32760.0 * core::f64::consts::FRAC_PI_2 / f64::from(m).asin();
    limit.clamp(64.0, f64::from(1u32 << 22)) as u32
}

/// The finest translation multiplier that keeps every integer within s16.
pub(crate) fn min_trans_mult(a: &Animation) -> f32 {
    let maxabs = a
        .channels
        .iter()
        .filter_map(|c| c.translations.as_ref())
        .flat_map(|t| t.iter().flatten().map(|v| f64::from(v.abs())))
        .fold(0.0f64, f64::max);
    let m = (maxabs / 32767.0) as f32;
    // Rounded up to the next f32 so that round(value / m) never passes 32767.
    let m = if f64::from(m) * 32767.0 < maxabs {
        f32::from_bits(m.to_bits() + 1)
    } else {
        m
    };
    if m > 0.0 && m.is_finite() {
        m
    } else {
        f32::MIN_POSITIVE.max(1e-30)
    }
}

/// Every key of one channel quantised at one divisor (best integers, no freedom).
pub(crate) struct ChanRot {
    pub(crate) best: Vec<QRot>,
    pub(crate) dec: Vec<Quat>,
    pub(crate) err: Vec<f64>,
}

/// All channels at one divisor.
pub(crate) struct RotQuant {
    pub(crate) rot_div: u32,
    pub(crate) k: f32,
    pub(crate) channels: Vec<ChanRot>,
    /// Largest key error, and where: (error°, channel, key).
    pub(crate) worst: (f64, usize, usize),
}

/// Quantises every key at `rot_div`, each key's search knowing the previous key's decode.
pub(crate) fn quantise_all(a: &Animation, rot_div: u32) -> RotQuant {
    quantise_within(a, rot_div, f64::INFINITY).unwrap_or_else(|| unreachable_quant(rot_div))
}

/// An empty result (never produced: an infinite limit never stops the quantiser).
fn unreachable_quant(rot_div: u32) -> RotQuant {
    RotQuant {
        rot_div,
        k: rot_step(rot_div),
        channels: Vec::new(),
        worst: (f64::INFINITY, 0, 0),
    }
}

/// One channel's keys at one divisor, as an FMA kernel (the encoder's hottest loop).
struct QuantiseChannel<'a> {
    rotations: &'a [Quat],
    /// The engine's blend factor at each frame, every frame stored.
    ts: &'a [f32],
    k: f32,
    limit: f64,
}

impl FmaKernel for QuantiseChannel<'_> {
    type Output = Option<ChanRot>;
    #[inline(always)]
    fn run(self) -> Option<ChanRot> {
        let n = self.rotations.len();
        let mut best = Vec::with_capacity(n);
        let mut dec: Vec<Quat> = Vec::with_capacity(n);
        let mut err = Vec::with_capacity(n);
        for (&q, &t) in self.rotations.iter().zip(self.ts) {
            let (b, d) = quantise_rotation(q, self.k, dec.last().map(|&p| (p, t)));
            let e = rotation_error_deg(d, q);
            if e > self.limit {
                return None;
            }
            best.push(b);
            dec.push(d);
            err.push(e);
        }
        Some(ChanRot { best, dec, err })
    }
}

/// [`quantise_all`], giving up (`None`) as soon as one key's error exceeds `limit`.
pub(crate) fn quantise_within(a: &Animation, rot_div: u32, limit: f64) -> Option<RotQuant> {
    let k = rot_step(rot_div);
    let mut worst = (0.0f64, 0, 0);
    let mut channels: Vec<ChanRot> = Vec::with_capacity(a.channels.len());
    let all: Vec<usize> = (0..a.frames.len()).collect();
    let ts: Vec<f32> = sample_plan(a, &all).iter().map(|p| p.1).collect();
    for c in &a.channels {
        let ch = run_fma(QuantiseChannel {
            rotations: &c.rotations,
            ts: &ts,
            k,
            limit,
        })?;
        channels.push(ch);
    }
    for (ci, c) in channels.iter().enumerate() {
        for (i, &e) in c.err.iter().enumerate() {
            if e > worst.0 {
                worst = (e, ci, i);
            }
        }
    }
    Some(RotQuant {
        rot_div,
        k,
        channels,
        worst,
    })
}

/// The per-key error allowance at the stored keys: what the blend of the exact keys leaves of
/// the budget in the segments on either side.
fn allowances(seg: &[(f64, f64)], m: usize, budget: f64, rotation: bool) -> Vec<f64> {
    (0..m)
        .map(|i| {
            let pick = |s: &(f64, f64)| if rotation { s.0 } else { s.1 };
            let before = if i > 0 { pick(&seg[i - 1]) } else { 0.0 };
            let after = seg.get(i).map_or(0.0, pick);
            (budget - before.max(after)).max(0.0)
        })
        .collect()
}

/// The smallest-width rotation integers of one channel at the stored keys `kept`, such that
/// the engine's decode and blend stay within `budget` at every original frame.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_rotation(
    a: &Animation,
    ci: usize,
    q: &ChanRot,
    k: f32,
    kept: &[usize],
    plan: &[(usize, f32)],
    seg: &[(f64, f64)],
    budget: f64,
) -> Option<(Vec<QRot>, u64)> {
    let c = &a.channels[ci];
    let m = kept.len();
    if m < 2 {
        return None;
    }
    if kept.iter().any(|&i| q.err[i] > budget) {
        return None;
    }
    let allow = allowances(seg, m, budget, true);
    let mut h: Vec<i32> = (0..m)
        .map(|i| {
            let key = kept[i];
            rotation_tube(q.dec[key], q.best[key].v, k, (allow[i] - q.err[key]) * 0.95)
        })
        .collect();
    let mut pinned: Vec<Option<QRot>> = vec![None; m];
    let (mut lo, mut hi, mut pref) = (vec![0; m], vec![0; m], vec![0; m]);
    let mut vals: [Vec<i32>; 3] = Default::default();
    let mut keys: Vec<QRot> = Vec::with_capacity(m);
    let mut dec: Vec<Quat> = Vec::with_capacity(m);
    for _ in 0..REPAIR_ROUNDS {
        let mut bits = 1u64;
        for (j, out) in vals.iter_mut().enumerate() {
            for i in 0..m {
                let b = pinned[i].unwrap_or(q.best[kept[i]]);
                let v = b.v[j];
                let hh = if pinned[i].is_some() { 0 } else { h[i] };
                lo[i] = (v - hh).max(-ROT_MAX);
                hi[i] = (v + hh).min(ROT_MAX);
                pref[i] = v;
            }
            bits += u64::from(solve_path(&lo, &hi, &pref, out));
        }
        keys.clear();
        dec.clear();
        for i in 0..m {
            let neg = pinned[i].unwrap_or(q.best[kept[i]]).neg;
            let v = [vals[0][i], vals[1][i], vals[2][i]];
            keys.push(QRot { v, neg });
            dec.push(decode_rotation(k, v, neg));
        }
        let mut changed = false;
        // Hemisphere continuity between stored keys (spec §6), all in one pass: a key in the
        // other hemisphere is pinned to the quantisation that keeps its predecessor's.
        for i in 1..m {
            if dot(dec[i - 1], dec[i]) >= 0.0 {
                continue;
            }
            changed = true;
            if pinned[i].is_none() {
                let (seg_of, t) = plan[kept[i]];
                let t = if seg_of + 1 == i { t } else { 1.0 };
                let (p, d) = quantise_rotation(c.rotations[kept[i]], k, Some((dec[i - 1], t)));
                pinned[i] = Some(p);
                keys[i] = p;
                dec[i] = d;
            } else if h[i - 1] > 0 {
                h[i - 1] = 0;
            } else {
                return None;
            }
        }
        if changed {
            continue;
        }
        // Every original frame, as the engine decodes and blends it.
        let mut bad = vec![false; m];
        let mut any = false;
        for (&(j, t), &want) in plan.iter().zip(&c.rotations) {
            let shown = slerp_engine(dec[j], dec[j + 1], t);
            if rotation_error_deg(shown, want) > budget {
                bad[j] = true;
                bad[j + 1] = true;
                any = true;
            }
        }
        if !any {
            return Some((std::mem::take(&mut keys), bits));
        }
        let mut shrunk = false;
        for i in 0..m {
            if bad[i] && h[i] > 0 && pinned[i].is_none() {
                h[i] /= 2;
                shrunk = true;
            }
        }
        if !shrunk {
            return None;
        }
    }
    None
}

/// The smallest-width translation integers of one channel at the stored keys.
pub(crate) fn solve_translation(
    a: &Animation,
    ci: usize,
    mult: f32,
    kept: &[usize],
    plan: &[(usize, f32)],
    seg: &[(f64, f64)],
    budget: f64,
) -> Option<(Vec<[i32; 3]>, u64)> {
    let t = a.channels[ci].translations.as_ref()?;
    let m = kept.len();
    if m < 2 {
        return None;
    }
    let best: Vec<[i32; 3]> = kept
        .iter()
        .map(|&i| quantise_translation(t[i], mult))
        .collect();
    if kept
        .iter()
        .zip(&best)
        .any(|(&i, &b)| translation_error(decode_translation(b, mult), t[i]) > budget)
    {
        return None;
    }
    let allow = allowances(seg, m, budget, false);
    let mut scale = vec![0.95f64; m];
    let (mut lo, mut hi, mut pref) = (vec![0; m], vec![0; m], vec![0; m]);
    let mut vals: [Vec<i32>; 3] = Default::default();
    let mut dec = Vec::with_capacity(m);
    for _ in 0..REPAIR_ROUNDS {
        let tubes: Vec<Option<[(i32, i32); 3]>> = (0..m)
            .map(|i| {
                (scale[i] > 0.0)
                    .then(|| translation_tube(t[kept[i]], mult, allow[i] * scale[i]))
                    .flatten()
            })
            .collect();
        let mut bits = 0u64;
        for (j, out) in vals.iter_mut().enumerate() {
            for i in 0..m {
                let b = best[i][j];
                (lo[i], hi[i]) = tubes[i].map_or((b, b), |tb| tb[j]);
                pref[i] = b;
            }
            bits += u64::from(solve_path(&lo, &hi, &pref, out));
        }
        dec.clear();
        dec.extend((0..m).map(|i| decode_translation([vals[0][i], vals[1][i], vals[2][i]], mult)));
        let mut bad = vec![false; m];
        let mut any = false;
        for (&(j, tt), &want) in plan.iter().zip(t) {
            if translation_error(lerp_engine(dec[j], dec[j + 1], tt), want) > budget {
                bad[j] = true;
                bad[j + 1] = true;
                any = true;
            }
        }
        if !any {
            let keys = (0..m)
                .map(|i| [vals[0][i], vals[1][i], vals[2][i]])
                .collect();
            return Some((keys, bits));
        }
        let mut shrunk = false;
        for i in 0..m {
            if bad[i] && scale[i] > 0.0 {
                scale[i] = if scale[i] < 0.05 { 0.0 } else { scale[i] * 0.5 };
                shrunk = true;
            }
        }
        if !shrunk {
            return None;
        }
    }
    None
}

/// One channel's translation integers at the stored keys, if it has translation.
type TransKeys = Option<Vec<[i32; 3]>>;

/// One complete encoding: stored keys and every channel's integers.
pub(crate) struct Candidate {
    pub(crate) kept: Vec<usize>,
    pub(crate) rot_div: u32,
    pub(crate) mult: f32,
    pub(crate) channels: Vec<ChannelInts>,
    pub(crate) bytes: u64,
}

/// Rotation divisors worth trying for a budget: from a little under the one whose rounding
/// alone uses the whole budget, up by factors of 1.25, and the largest one.
fn rot_div_grid(budget_deg: f64, r_max: u32) -> Vec<u32> {
    let b = budget_deg.to_radians().max(1e-12);
    // Rounding error of the full angle ≈ k·√3 with k = π/(2R).
    let r0 = (0.5 * core::f64::consts::PI * 3f64.sqrt() / b).clamp(64.0, f64::from(r_max));
    let mut out = Vec::new();
    let mut r = r0 * 0.7;
    while r <= f64::from(r_max) && r <= r0 * 24.0 {
        out.push((r as u32).clamp(64, r_max));
        r *= 1.25;
    }
    out.push(r_max);
    out.sort_unstable();
    out.dedup();
    out
}

/// Translation multipliers worth trying: from the one whose rounding uses the whole budget down
/// by factors of 1.25, never below what keeps s16.
fn mult_grid(budget: f64, m_min: f32) -> Vec<f32> {
    let hi = 2.0 * budget / 3f64.sqrt();
    let mut out = Vec::new();
    let mut m = hi;
    while m >= f64::from(m_min) && m >= hi / 40.0 {
        out.push(m as f32);
        m /= 1.25;
    }
    out.push(m_min);
    out
}

/// Key sets to try: every frame, and the greedy selections at several shares of the budget
/// given to interpolation.
fn key_sets(a: &Animation, br: f64, bt: f64, keep_all: bool) -> Vec<Vec<usize>> {
    let all: Vec<usize> = (0..a.frames.len()).collect();
    if keep_all || a.frames.len() <= 2 {
        return vec![all];
    }
    // (rotation share, translation share): translations often share one coarse multiplier
    // (set by the root's range), which leaves them less room for interpolation.
    let shares = [
        (0.3, 0.3),
        (0.5, 0.5),
        (0.65, 0.4),
        (0.8, 0.5),
        (0.9, 0.3),
        (0.8, 0.8),
    ];
    let mut sets: Vec<Vec<usize>> = shares
        .par_iter()
        .map(|&(sr, st)| with_fma(|| select_frames(a, br * sr, bt * st)))
        .collect();
    sets.push(all);
    sets.sort();
    sets.dedup();
    sets
}

/// The smallest candidate within the budget, if the search finds one.
pub(crate) fn search(a: &Animation, br: f64, bt: f64, keep_all: bool) -> Option<Candidate> {
    let r_max = max_rot_div(a);
    let m_min = min_trans_mult(a);
    let sets = key_sets(a, br, bt, keep_all);
    let grid = rot_div_grid(br, r_max);
    // Quantised lazily (the first key set to need a divisor computes it) and given up at the
    // first key above the budget.
    let quants: Vec<std::sync::OnceLock<Option<RotQuant>>> =
        grid.iter().map(|_| std::sync::OnceLock::new()).collect();
    let mults = mult_grid(bt, m_min);
    let nch = a.channels.len();
    let desc: u64 = a
        .channels
        .iter()
        .map(|c| 17 + if c.translations.is_some() { 9 } else { 0 })
        .sum();
    let results: Vec<Option<Candidate>> = sets
        .par_iter()
        .map(|kept| {
            with_fma(|| {
                let seg = segment_errors(a, kept);
                let plan = sample_plan(a, kept);
                // Rotation: the divisor with the fewest bits.
                let mut best_r: Option<(u64, usize, Vec<Vec<QRot>>)> = None;
                let mut worse = 0;
                for (qi, (&r, cell)) in grid.iter().zip(&quants).enumerate() {
                    let Some(rq) = cell.get_or_init(|| quantise_within(a, r, br)) else {
                        continue;
                    };
                    let mut bits = 0u64;
                    let mut keys = Vec::with_capacity(nch);
                    let mut ok = true;
                    for (ci, (cq, cs)) in rq.channels.iter().zip(&seg).enumerate() {
                        match solve_rotation(a, ci, cq, rq.k, kept, &plan, cs, br) {
                            Some((kk, b)) => {
                                bits += b;
                                keys.push(kk);
                            }
                            None => {
                                ok = false;
                                break;
                            }
                        }
                    }
                    if !ok {
                        continue;
                    }
                    if best_r.as_ref().is_none_or(|b| bits < b.0) {
                        best_r = Some((bits, qi, keys));
                        worse = 0;
                    } else {
                        worse += 1;
                        if worse >= 3 {
                            break;
                        }
                    }
                }
                let (rbits, qi, rkeys) = best_r?;
                // Translation: the multiplier with the fewest bits.
                let mut best_t: Option<(u64, f32, Vec<TransKeys>)> = None;
                let mut worse = 0;
                for &mult in &mults {
                    let mut bits = 0u64;
                    let mut keys = Vec::with_capacity(nch);
                    let mut ok = true;
                    for (ci, cs) in seg.iter().enumerate() {
                        if a.channels[ci].translations.is_none() {
                            keys.push(None);
                            continue;
                        }
                        match solve_translation(a, ci, mult, kept, &plan, cs, bt) {
                            Some((kk, b)) => {
                                bits += b;
                                keys.push(Some(kk));
                            }
                            None => {
                                ok = false;
                                break;
                            }
                        }
                    }
                    if !ok {
                        continue;
                    }
                    if best_t.as_ref().is_none_or(|b| bits < b.0) {
                        best_t = Some((bits, mult, keys));
                        worse = 0;
                    } else {
                        worse += 1;
                        if worse >= 4 {
                            break;
                        }
                    }
                }
                let (tbits, mult, tkeys) = best_t?;
                let last = a.frames[*kept.last()?];
                let bytes = file_bytes(last, (kept.len() - 1) as u64, desc, rbits + tbits);
                let channels = a
                    .channels
                    .iter()
                    .zip(rkeys.into_iter().zip(tkeys))
                    .map(|(c, (rot, trans))| ChannelInts {
                        bone_id: c.bone_id,
                        rot,
                        trans,
                    })
                    .collect();
                Some(Candidate {
                    kept: kept.clone(),
                    rot_div: grid[qi],
                    mult,
                    channels,
                    bytes,
                })
            })
        })
        .collect();
    results
        .into_iter()
        .flatten()
        .min_by_key(|c| (c.bytes, c.kept.len()))
}

/// The divisors the floor scan tries: down from the largest.
fn floor_grid(r_max: u32) -> Vec<u32> {
    // Fine steps near the top, where the errors are smallest, then coarser ones.
    let mut out = Vec::new();
    let mut r = f64::from(r_max);
    while r >= 64.0 {
        out.push(r as u32);
        r *= if out.len() < 16 { 0.995 } else { 0.88 };
    }
    out.dedup();
    out
}

/// The finest encoding the search knows for the data: every frame, the best integers of every
/// key at the divisor whose worst key is best, and the finest multiplier that keeps s16.
pub(crate) fn floor_candidate(a: &Animation) -> Candidate {
    let r_max = max_rot_div(a);
    let m_min = min_trans_mult(a);
    let grid = floor_grid(r_max);
    let best = grid.par_iter().map(|&r| quantise_all(a, r)).min_by(|x, y| {
        x.worst
            .0
            .total_cmp(&y.worst.0)
            .then(y.rot_div.cmp(&x.rot_div))
    });
    let rq = best.unwrap_or_else(|| quantise_all(a, r_max));
    let kept: Vec<usize> = (0..a.frames.len()).collect();
    let channels = a
        .channels
        .iter()
        .zip(rq.channels)
        .map(|(c, q)| ChannelInts {
            bone_id: c.bone_id,
            rot: q.best,
            trans: c
                .translations
                .as_ref()
                .map(|t| t.iter().map(|&v| quantise_translation(v, m_min)).collect()),
        })
        .collect();
    Candidate {
        kept,
        rot_div: rq.rot_div,
        mult: m_min,
        channels,
        bytes: 0,
    }
}
