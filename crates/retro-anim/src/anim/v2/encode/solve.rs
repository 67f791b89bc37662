//! One channel's integers at one divisor or multiplier: every key quantised on its own, then
//! the path through each key's error tube (see `tube`) whose widest delta is smallest, with the
//! tubes shrunk back towards the key's own integers where the blend between stored keys misses
//! the budget.

use super::frames::sample_plan;
use super::measure::rotation_error_deg;
use super::prepare::dot;
use super::quantise::{
    decode_rotation, decode_translation, fits_within, quantise_rotation, quantise_translation,
    rot_step, QRot, ROT_MAX,
};
use super::tube::{solve_path, split_room, translation_box, Paths, RotationRoom};
use super::VectorNorm;
use crate::animation::Animation;
use crate::math::{lerp_engine, run_fma, slerp_engine, with_fma, FmaKernel, Quat, Vec3};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Rounds of tube shrinking before a candidate is given up.
const REPAIR_ROUNDS: usize = 16;
/// Passes over x, y and z that widen one component's tubes to the room's slices.
const DESCENT_ROUNDS: usize = 3;

/// Every key of one channel quantised at one divisor (best integers, no freedom).
pub(crate) struct ChanRot {
    pub(crate) best: Vec<QRot>,
    pub(crate) dec: Vec<Quat>,
    pub(crate) err: Vec<f64>,
    /// The key above the limit that stopped the channel, if one did.
    pub(crate) failed_at: Option<usize>,
}

/// All channels at one divisor.
pub(crate) struct RotQuant {
    pub(crate) rot_div: u32,
    pub(crate) k: f32,
    pub(crate) channels: Vec<ChanRot>,
    /// Largest key error, and where: (error°, channel, key).
    pub(crate) worst: (f64, usize, usize),
}

impl RotQuant {
    /// The key above the limit that stopped the quantisation, if one did: (channel, key).
    pub(super) fn failed_key(&self) -> Option<(usize, usize)> {
        self.channels
            .iter()
            .enumerate()
            .find_map(|(ci, c)| c.failed_at.map(|k| (ci, k)))
    }
}

/// Whether one of the `hard` keys (channel, key), quantised alone at step `k` with `prev` as
/// its predecessor's decode, is above `limit`: a cheap test that rules a divisor out before
/// a full pass. The candidates it scores are added to `work`.
pub(super) fn a_hard_key_fails(
    a: &Animation,
    hard: &[(usize, usize)],
    (k, limit): (f32, f64),
    prev: impl Fn(usize, usize) -> Option<(Quat, f32)>,
    work: &mut u64,
) -> bool {
    hard.iter().any(|&(ci, key)| {
        let q = a.channels[ci].rotations[key];
        let (fits, w) = with_fma(|| fits_within(q, k, prev(ci, key), limit));
        *work += w;
        !fits
    })
}

/// How far the quantiser searches keys near 180° (see `quantise_rotation`).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Target {
    /// Stop at the first candidate within this many degrees.
    Fixed(f64),
    /// Stop at the first candidate no worse than the channel's worst key so far: the largest
    /// error is all the floor needs.
    RunningMax,
}

/// One channel's keys at one divisor, as an FMA kernel (the encoder's hottest loop).
struct QuantiseChannel<'a> {
    rotations: &'a [Quat],
    /// The engine's blend factor at each frame, every frame stored.
    ts: &'a [f32],
    k: f32,
    limit: f64,
    /// Frames some key set leaves out: a key above the limit there is kept (its error recorded)
    /// instead of giving the divisor up, since a set that drops it may still fit.
    droppable: &'a [bool],
    target: Target,
    /// Set when another channel has given up.
    stop: &'a AtomicBool,
}

impl FmaKernel for QuantiseChannel<'_> {
    /// The keys up to the first one above the limit (all of them when none is).
    type Output = ChanRot;
    #[inline(always)]
    fn run(self) -> ChanRot {
        let n = self.rotations.len();
        let mut out = ChanRot {
            best: Vec::with_capacity(n),
            dec: Vec::with_capacity(n),
            err: Vec::with_capacity(n),
            failed_at: None,
        };
        let mut worst = 0.0f64;
        for (i, (&q, &t)) in self.rotations.iter().zip(self.ts).enumerate() {
            if i % 256 == 255 && self.stop.load(Ordering::Relaxed) {
                break;
            }
            let target = match self.target {
                Target::Fixed(d) => d,
                Target::RunningMax => worst,
            };
            // The next frame shown blended just short of 1 with this key (spec §4.3 rounding).
            let next = self
                .ts
                .get(i + 1)
                .filter(|&&t| t < f32::from_bits(0x3F7F_FF58))
                .map(|_| self.rotations[i + 1]);
            let prev = out.dec.last().map(|&p| (p, t));
            let (b, d) = quantise_rotation(q, self.k, prev, next, target);
            let e = rotation_error_deg(d, q);
            if e > self.limit && !self.droppable.get(i).copied().unwrap_or(false) {
                self.stop.store(true, Ordering::Relaxed);
                out.failed_at = Some(i);
                break;
            }
            worst = worst.max(e);
            out.best.push(b);
            out.dec.push(d);
            out.err.push(e);
        }
        out
    }
}

/// Every key at `rot_div` with no limit (see [`quantise_channels`]).
pub(crate) fn quantise_all(a: &Animation, rot_div: u32, target: Target) -> RotQuant {
    quantise_channels(a, rot_div, f64::INFINITY, &[], target)
}

/// Every key at `rot_div` (channels in parallel, each key's search knowing the previous key's
/// decode); a channel stops early at a key above `limit` that is not `droppable` (its
/// `failed_at`), or when another channel has, leaving it shorter than the clip.
pub(super) fn quantise_channels(
    a: &Animation,
    rot_div: u32,
    limit: f64,
    droppable: &[bool],
    target: Target,
) -> RotQuant {
    let k = rot_step(rot_div);
    let all: Vec<usize> = (0..a.frames.len()).collect();
    let ts: Vec<f32> = sample_plan(a, &all).iter().map(|p| p.1).collect();
    let stop = AtomicBool::new(false);
    let channels: Vec<ChanRot> = a
        .channels
        .par_iter()
        .map(|c| {
            run_fma(QuantiseChannel {
                rotations: &c.rotations,
                ts: &ts,
                k,
                limit,
                droppable,
                target,
                stop: &stop,
            })
        })
        .collect();
    let mut worst = (0.0f64, 0, 0);
    for (ci, c) in channels.iter().enumerate() {
        for (i, &e) in c.err.iter().enumerate() {
            if e > worst.0 {
                worst = (e, ci, i);
            }
        }
    }
    RotQuant {
        rot_div,
        k,
        channels,
        worst,
    }
}

/// The per-key error allowance at the stored keys: what the blend of the exact keys leaves of
/// the budget in the segments on either side (`slot` 0 rotation, 1 translation, 2 scale).
pub(super) fn allowances(seg: &[[f64; 3]], m: usize, budget: f64, slot: usize) -> Vec<f64> {
    (0..m)
        .map(|i| {
            let before = if i > 0 { seg[i - 1][slot] } else { 0.0 };
            let after = seg.get(i).map_or(0.0, |s| s[slot]);
            (budget - before.max(after)).max(0.0)
        })
        .collect()
}

/// The key-search target near 180° while searching a budget: well inside it, so that
/// interpolation keeps most of the budget.
pub(crate) fn search_target(budget: f64) -> Target {
    Target::Fixed(0.25 * budget)
}

/// The smallest-width rotation integers of one channel at the stored keys `kept`, such that
/// the engine's decode and blend stay within `budget` at every original frame. With `refine`,
/// each key's room may be split unevenly between x, y and z (see [`split_room`]), and each
/// component's tubes are then widened to the slices of the room through the other two's
/// integers where that narrows its path.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_rotation(
    a: &Animation,
    ci: usize,
    q: &ChanRot,
    k: f32,
    kept: &[usize],
    plan: &[(usize, f32)],
    seg: &[[f64; 3]],
    budget: f64,
    refine: bool,
) -> Option<(Vec<QRot>, u64)> {
    let c = &a.channels[ci];
    let m = kept.len();
    if m < 2 {
        return None;
    }
    if kept.iter().any(|&i| q.err[i] > budget) {
        return None;
    }
    let allow = allowances(seg, m, budget, 0);
    let centre: Vec<[i32; 3]> = kept.iter().map(|&key| q.best[key].v).collect();
    let rooms: Vec<Option<RotationRoom>> = (0..m)
        .map(|i| {
            let key = kept[i];
            RotationRoom::new(c.rotations[key], q.dec[key], centre[i], k, allow[i] * 0.95)
        })
        .collect();
    // Component j's integers at key i for half-widths `half(i)`, drawn `s` of the way to the
    // exact rotation.
    let range = |i: usize, j: usize, half: f64, s: f64| {
        rooms[i].map_or((centre[i][j], centre[i][j]), |r| {
            r.range(centre[i][j], j, half, s)
        })
    };
    let mut paths = Paths::default();
    let boxes_bits = |h: &[[f64; 3]], paths: &mut Paths| -> u32 {
        (0..3)
            .map(|j| u32::from(paths.width(&centre, j, ROT_MAX, |i| range(i, j, h[i][j], 1.0))))
            .sum()
    };
    let mut h: Vec<[f64; 3]> = rooms
        .iter()
        .map(|r| r.map_or([0.0; 3], |r| r.cube()))
        .collect();
    // A cube spends the room evenly; one wide component may put it to better use.
    let split = refine
        .then(|| {
            split_room(|j, u| {
                paths.width(&centre, j, ROT_MAX, |i| {
                    range(i, j, rooms[i].map_or(0.0, |r| r.share(j, u)), 1.0)
                })
            })
        })
        .flatten();
    if let Some(u) = split {
        let hs: Vec<[f64; 3]> = rooms
            .iter()
            .map(|r| r.map_or([0.0; 3], |r| r.split(u)))
            .collect();
        if boxes_bits(&hs, &mut paths) < boxes_bits(&h, &mut paths) {
            h = hs;
        }
    }
    // How far each key's box is drawn towards the exact rotation (halved where the blend
    // misses the budget; 0 is the key's own integers).
    let mut s = vec![1.0f64; m];
    let mut pinned: Vec<Option<QRot>> = vec![None; m];
    let (mut lo, mut hi, mut pref) = (vec![0; m], vec![0; m], vec![0; m]);
    let mut vals: [Vec<i32>; 3] = Default::default();
    let mut keys: Vec<QRot> = Vec::with_capacity(m);
    let mut dec: Vec<Quat> = Vec::with_capacity(m);
    let Target::Fixed(target) = search_target(budget) else {
        return None;
    };
    let mut widths = [0u8; 3];
    for _ in 0..REPAIR_ROUNDS {
        for (j, out) in vals.iter_mut().enumerate() {
            for i in 0..m {
                (lo[i], hi[i]) = match pinned[i] {
                    Some(p) => (p.v[j], p.v[j]),
                    None => range(i, j, h[i][j], s[i]),
                };
                lo[i] = lo[i].max(-ROT_MAX);
                hi[i] = hi[i].min(ROT_MAX);
                pref[i] = pinned[i].map_or(centre[i][j], |p| p.v[j]);
            }
            widths[j] = solve_path(&lo, &hi, &pref, out);
        }
        if refine {
            // Each component in turn through the room's slices at the other two's integers.
            let mut path = Vec::with_capacity(m);
            for _ in 0..DESCENT_ROUNDS {
                let mut gained = false;
                for j in 0..3 {
                    for i in 0..m {
                        let at = [vals[0][i], vals[1][i], vals[2][i]];
                        (lo[i], hi[i]) = match (pinned[i], rooms[i]) {
                            (None, Some(r)) if s[i] >= 1.0 => r.slice(centre[i], at, j),
                            _ => (at[j], at[j]),
                        };
                        lo[i] = lo[i].max(-ROT_MAX);
                        hi[i] = hi[i].min(ROT_MAX);
                        pref[i] = at[j];
                    }
                    let w = solve_path(&lo, &hi, &pref, &mut path);
                    if w < widths[j] {
                        widths[j] = w;
                        core::mem::swap(&mut vals[j], &mut path);
                        gained = true;
                    }
                }
                if !gained {
                    break;
                }
            }
        }
        let bits = 1 + widths.iter().map(|&w| u64::from(w)).sum::<u64>();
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
                let (p, d) =
                    quantise_rotation(c.rotations[kept[i]], k, Some((dec[i - 1], t)), None, target);
                pinned[i] = Some(p);
                keys[i] = p;
                dec[i] = d;
            } else if s[i - 1] > 0.0 {
                s[i - 1] = 0.0;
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
            if bad[i] && s[i] > 0.0 && pinned[i].is_none() {
                s[i] = if s[i] < 0.05 { 0.0 } else { s[i] * 0.5 };
                shrunk = true;
            }
        }
        if !shrunk {
            return None;
        }
    }
    None
}

/// The smallest-width integers of one vector track (translation or scale, `slot` 1 or 2) at
/// the stored keys, at multiplier `mult`, within `budget` in `norm`. With `split`, a Euclidean
/// budget's room may be split unevenly between x, y and z (see [`split_room`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_vector(
    t: &[Vec3],
    slot: usize,
    mult: f32,
    kept: &[usize],
    plan: &[(usize, f32)],
    seg: &[[f64; 3]],
    (budget, norm): (f64, VectorNorm),
    split: bool,
) -> Option<(Vec<[i32; 3]>, u64)> {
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
        .any(|(&i, &b)| norm.distance(decode_translation(b, mult), t[i]) > budget)
    {
        return None;
    }
    let allow = allowances(seg, m, budget, slot);
    let mut scale = vec![0.95f64; m];
    // Each component's share of a key's room: all of it per component; in a Euclidean budget
    // the cube's, or a split that gives a wide component more.
    let mut shares = [norm.box_half_width(1.0); 3];
    if split && norm == VectorNorm::Euclidean {
        let mut paths = Paths::default();
        let split = split_room(|j, u| {
            paths.width(&best, j, i32::MAX, |i| {
                let half = [u * allow[i] * scale[i]; 3];
                translation_box(t[kept[i]], mult, half, best[i])[j]
            })
        });
        if let Some(u) = split {
            shares = u;
        }
    }
    let (mut lo, mut hi, mut pref) = (vec![0; m], vec![0; m], vec![0; m]);
    let mut vals: [Vec<i32>; 3] = Default::default();
    let mut dec = Vec::with_capacity(m);
    for _ in 0..REPAIR_ROUNDS {
        let tubes: Vec<[(i32, i32); 3]> = (0..m)
            .map(|i| {
                let half = shares.map(|u| u * allow[i] * scale[i]);
                translation_box(t[kept[i]], mult, half, best[i])
            })
            .collect();
        let mut bits = 0u64;
        for (j, out) in vals.iter_mut().enumerate() {
            for i in 0..m {
                (lo[i], hi[i]) = tubes[i][j];
                pref[i] = best[i][j];
            }
            bits += u64::from(solve_path(&lo, &hi, &pref, out));
        }
        dec.clear();
        dec.extend((0..m).map(|i| decode_translation([vals[0][i], vals[1][i], vals[2][i]], mult)));
        let mut bad = vec![false; m];
        let mut any = false;
        for (&(j, tt), &want) in plan.iter().zip(t) {
            if norm.distance(lerp_engine(dec[j], dec[j + 1], tt), want) > budget {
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
