//! The search for the smallest file within the budget: which frames to store, the rotation
//! divisor, the translation multiplier, and the integers of every stored key inside its error
//! tube. Nothing here assumes that the error falls monotonically with the divisor: every
//! candidate is checked frame by frame with the engine's decode and blend, and the finest
//! encoding (the format's floor for the data) is always a fallback.

use super::build::{file_bytes, ChannelInts};
use super::frames::{sample_plan, segment_errors, select_frames};
use super::limits::{max_rot_div, min_scale_mult, min_trans_mult, NO_SCALE_MULT};
use super::quantise::{quantise_translation, rot_step, QRot, HALF_TURN_W};
use super::solve::{
    a_hard_key_fails, quantise_all, quantise_channels, search_target, solve_rotation, solve_vector,
    RotQuant, Target,
};
use super::{Budget, VectorNorm};
use crate::animation::{Animation, Channel};
use crate::game::Game;
use crate::math::{with_fma, Vec3};
use rayon::prelude::*;
use std::sync::Arc;

/// Divisors tried between the coarsest grid divisor that fits and the one below it.
const REFINE_TRIES: u32 = 24;

/// One complete encoding: stored keys and every channel's integers.
pub(crate) struct Candidate {
    pub(crate) kept: Vec<usize>,
    pub(crate) rot_div: u32,
    pub(crate) mult: f32,
    pub(crate) scale_mult: f32,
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

/// Multipliers worth trying: from the one whose rounding uses the whole budget (in `norm`) down
/// by factors of 1.25, never below what keeps s16.
fn mult_grid(budget: f64, norm: VectorNorm, m_min: f32) -> Vec<f32> {
    let hi = 2.0 * norm.box_half_width(budget);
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
fn key_sets(a: &Animation, b: Budget, keep_all: bool) -> Vec<Vec<usize>> {
    let all: Vec<usize> = (0..a.frames.len()).collect();
    if keep_all || a.frames.len() <= 2 {
        return vec![all];
    }
    // (rotation share, vector share): translations often share one coarse multiplier (set by
    // the root's range), which leaves them less room for interpolation.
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
        .map(|&(sr, sv)| {
            with_fma(|| {
                select_frames(
                    a,
                    Budget {
                        rot: b.rot * sr,
                        trans: b.trans * sv,
                        scale: b.scale * sv,
                        norm: b.norm,
                    },
                )
            })
        })
        .collect();
    sets.push(all);
    sets.sort();
    sets.dedup();
    sets
}

/// One key set's rotation keys for every channel at one divisor, with each channel's bits, and
/// their total.
type RotKeys = (u64, Vec<(Vec<QRot>, u64)>);
/// A key set's best divisor so far: its bits, its quantisation and its keys.
type BestRot = Option<(u64, Arc<RotQuant>, RotKeys)>;
/// Per channel, the integers of one kind of vector track (`None` where it has none).
type VecKeys = Vec<Option<Vec<[i32; 3]>>>;
/// Per key set: the segment errors of the exact keys and the sample plan.
type SetPlan = (Vec<Vec<[f64; 3]>>, Vec<(usize, f32)>);
/// One key set as the solvers take it: stored keys, sample plan, segment errors.
type SetRef<'a> = (&'a [usize], &'a [(usize, f32)], &'a [Vec<[f64; 3]>]);

/// Each channel's rotation at `rq` for the stored keys `kept`, in parallel (key sets differ in
/// size, and a few sets on their own leave cores idle); `None` where one does not fit.
fn solve_channels<'a>(
    a: &'a Animation,
    rq: &'a RotQuant,
    (kept, plan, seg): SetRef<'a>,
    budget: f64,
    split: bool,
) -> impl IndexedParallelIterator<Item = Option<(Vec<QRot>, u64)>> + 'a {
    rq.channels
        .par_iter()
        .zip(seg)
        .enumerate()
        .map(move |(ci, (cq, cs))| {
            with_fma(|| solve_rotation(a, ci, cq, rq.k, kept, plan, cs, budget, split))
        })
}

/// Every channel's rotation at `rq` for the stored keys `kept`, if all fit the budget (cubic
/// rooms: see [`split_rotations`]).
fn solve_rotations(a: &Animation, rq: &RotQuant, set: SetRef, budget: f64) -> Option<RotKeys> {
    let keys: Vec<(Vec<QRot>, u64)> =
        solve_channels(a, rq, set, budget, false).collect::<Option<_>>()?;
    Some((keys.iter().map(|k| k.1).sum(), keys))
}

/// At a key set's chosen divisor, each channel re-solved with its rooms split unevenly between
/// x, y and z where that has fewer bits (too costly to try at every divisor of the search).
fn split_rotations(
    a: &Animation,
    rq: &RotQuant,
    set: SetRef,
    budget: f64,
    keys: &mut [(Vec<QRot>, u64)],
) {
    solve_channels(a, rq, set, budget, true)
        .zip(keys)
        .for_each(|(kb, old)| {
            if let Some(kb) = kb.filter(|kb| kb.1 < old.1) {
                *old = kb;
            }
        });
}

/// One key set's integers for the vector tracks of one kind (`slot` 1 translation, 2 scale)
/// at the multiplier with the fewest bits: (multiplier, keys per channel).
fn solve_vectors(
    a: &Animation,
    slot: usize,
    (budget, norm): (f64, VectorNorm),
    m_min: Option<f32>,
    kept: &[usize],
    plan: &[(usize, f32)],
    seg: &[Vec<[f64; 3]>],
) -> Option<(f32, VecKeys)> {
    let Some(m_min) = m_min else {
        return Some((NO_SCALE_MULT, vec![None; a.channels.len()]));
    };
    fn track(c: &Channel, slot: usize) -> Option<&[Vec3]> {
        match slot {
            1 => c.translations.as_deref(),
            _ => c.scales.as_deref(),
        }
    }
    // Per channel, its keys and their bits.
    type Tracks = Vec<Option<(Vec<[i32; 3]>, u64)>>;
    let mut best: Option<(u64, f32, Tracks)> = None;
    let mut worse = 0;
    for mult in mult_grid(budget, norm, m_min) {
        let mut bits = 0u64;
        let mut keys: Tracks = Vec::with_capacity(a.channels.len());
        let mut ok = true;
        for (c, cs) in a.channels.iter().zip(seg) {
            let Some(t) = track(c, slot) else {
                keys.push(None);
                continue;
            };
            match solve_vector(t, slot, mult, kept, plan, cs, (budget, norm), false) {
                Some(kb) => {
                    bits += kb.1;
                    keys.push(Some(kb));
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
        if best.as_ref().is_none_or(|b| bits < b.0) {
            best = Some((bits, mult, keys));
            worse = 0;
        } else {
            worse += 1;
            if worse >= 4 {
                break;
            }
        }
    }
    let (_, mult, mut keys) = best?;
    // At the chosen multiplier, a Euclidean budget's room may go unevenly to x, y and z (too
    // costly to try at every multiplier of the grid).
    if norm == VectorNorm::Euclidean {
        for ((c, cs), k) in a.channels.iter().zip(seg).zip(keys.iter_mut()) {
            let (Some(t), Some(old)) = (track(c, slot), k.as_mut()) else {
                continue;
            };
            if let Some(kb) = solve_vector(t, slot, mult, kept, plan, cs, (budget, norm), true) {
                if kb.1 < old.1 {
                    *old = kb;
                }
            }
        }
    }
    Some((mult, keys.into_iter().map(|k| k.map(|kb| kb.0)).collect()))
}

/// Assembles a candidate from its parts, with its exact size.
#[allow(clippy::too_many_arguments)]
fn assemble(
    a: &Animation,
    game: Game,
    kept: &[usize],
    rot_div: u32,
    rot: Vec<Vec<QRot>>,
    (mult, trans): (f32, VecKeys),
    (scale_mult, scale): (f32, VecKeys),
) -> Candidate {
    let mut channels: Vec<ChannelInts> = a
        .channels
        .iter()
        .zip(rot.into_iter().zip(trans.into_iter().zip(scale)))
        .map(|(c, (rot, (trans, scale)))| ChannelInts {
            bone_id: c.bone_id,
            rot: Some(rot),
            trans,
            scale,
        })
        .collect();
    ChannelInts::drop_identity_rotations(&mut channels, game);
    let last = kept.last().map_or(0, |&i| a.frames[i]);
    let bytes = file_bytes(game, last, &channels);
    Candidate {
        kept: kept.to_vec(),
        rot_div,
        mult,
        scale_mult,
        channels,
        bytes,
    }
}

/// Which rotation divisors a search tries.
#[derive(Clone, Copy, PartialEq)]
enum Divisors {
    /// The grid around the budget's divisor, refined below the coarsest that fits.
    Grid,
    /// The floor scan's divisors near the largest, finest first, until one fits: below the
    /// every-frame floor only a set that drops the hardest keys can fit, and where keys near
    /// 180° fit jumps with the divisor.
    NearFloor,
}

/// The smallest candidate within the budget, if the search finds one.
pub(crate) fn search(a: &Animation, b: Budget, keep_all: bool) -> Option<Candidate> {
    search_over(a, b, keep_all, Divisors::Grid)
}

/// A budget below the every-frame floor: the divisors near the largest, with frame dropping.
pub(crate) fn search_below_floor(a: &Animation, b: Budget) -> Option<Candidate> {
    search_over(a, b, false, Divisors::NearFloor)
}

fn search_over(a: &Animation, b: Budget, keep_all: bool, which: Divisors) -> Option<Candidate> {
    let r_max = max_rot_div(a);
    let sets = key_sets(a, b, keep_all);
    let grid = match which {
        Divisors::Grid => rot_div_grid(b.rot, r_max),
        Divisors::NearFloor => floor_divisors(r_max),
    };
    // Frames that some key set does not store (the every-frame set aside: it fails wherever a
    // key is above the budget).
    let mut droppable = vec![false; a.frames.len()];
    for kept in sets.iter().filter(|s| s.len() < a.frames.len()) {
        let mut stored = vec![false; a.frames.len()];
        kept.iter().for_each(|&i| stored[i] = true);
        droppable.iter_mut().zip(stored).for_each(|(d, s)| *d |= !s);
    }
    let prepared: Vec<SetPlan> = sets
        .par_iter()
        .map(|kept| with_fma(|| (segment_errors(a, kept, b.norm), sample_plan(a, kept))))
        .collect();
    // Rotation: per key set, the divisor with the fewest bits. Divisors are quantised once for
    // every set, coarsest first (channels in parallel), and given up at the first key above
    // the budget; a set stops looking after three divisors that do not beat its best.
    let mut best_r: Vec<BestRot> = std::iter::repeat_with(|| None).take(sets.len()).collect();
    let mut worse = vec![0usize; sets.len()];
    // One divisor for every live set: `None` when some key every set stores is above the
    // budget, else whether some set found an encoding at it.
    // Keys that made a divisor fail (channel, key): a divisor is first tried on them alone.
    let mut hard: Vec<(usize, usize)> = Vec::new();
    let try_div =
        |r: u32, worse: &mut [usize], best_r: &mut [BestRot], hard: &mut Vec<(usize, usize)>| {
            let rq = Arc::new(quantise_channels(
                a,
                r,
                b.rot,
                &droppable,
                search_target(b.rot),
            ));
            if !rq.channels.iter().all(|c| c.err.len() == a.frames.len()) {
                if let Some(at) = rq.failed_key().filter(|at| !hard.contains(at)) {
                    hard.push(at);
                }
                return None;
            }
            let found: Vec<Option<RotKeys>> = sets
                .par_iter()
                .zip(&prepared)
                .zip(&*worse)
                .map(|((kept, (seg, plan)), &w)| {
                    (w < 3)
                        .then(|| solve_rotations(a, &rq, (kept, plan, seg), b.rot))
                        .flatten()
                })
                .collect();
            let mut any = false;
            for ((slot, w), f) in best_r.iter_mut().zip(worse.iter_mut()).zip(found) {
                let Some((bits, keys)) = f else {
                    if slot.is_some() {
                        *w += 1;
                    }
                    continue;
                };
                any = true;
                if slot.as_ref().is_none_or(|s| bits < s.0) {
                    *slot = Some((bits, Arc::clone(&rq), (bits, keys)));
                    *w = 0;
                } else {
                    *w += 1;
                }
            }
            Some(any)
        };
    let mut coarsest: Option<usize> = None;
    let mut misses = 0;
    for (gi, &r) in grid.iter().enumerate() {
        if worse.iter().all(|&w| w >= 3) {
            break;
        }
        match try_div(r, &mut worse, &mut best_r, &mut hard) {
            Some(true) if coarsest.is_none() => {
                coarsest = Some(gi);
                if which == Divisors::NearFloor {
                    break;
                }
            }
            // Below the floor, a divisor that quantises but fits no set costs a full pass;
            // the number of those is bounded.
            Some(false) if which == Divisors::NearFloor => {
                misses += 1;
                if misses >= FLOOR_PASSES {
                    break;
                }
            }
            _ => {}
        }
    }
    // The coarsest divisor that fits usually gives the fewest bits, and the grid's steps of
    // 1.25 leave room below it: whether a key near 180° fits jumps with the divisor, so the
    // gap is scanned upwards (no bisection), stopping at the first divisor that fits.
    if let Some(gi) = coarsest.filter(|&gi| gi > 0 && which == Divisors::Grid) {
        let (lo, hi) = (grid[gi - 1], grid[gi]);
        let stride = ((hi - lo) / REFINE_TRIES).max(1);
        worse.iter_mut().for_each(|w| *w = 0);
        let mut r = lo + stride;
        let mut chosen = hi;
        while r < hi {
            if try_div(r, &mut worse, &mut best_r, &mut hard) == Some(true) {
                chosen = r;
                break;
            }
            r += stride;
        }
        // Coarser divisors than the grid's first fit can fit too (a key near 180° fits at
        // some divisors and not at their neighbours, often at one divisor alone): every
        // divisor below it, coarsest first, each tried alone on the keys near 180° and those
        // that broke earlier divisors before a full pass. The candidates those tries score are
        // bounded in proportion to the keys.
        seed_hard_keys(a, &droppable, &mut hard);
        let keys: usize = a.channels.iter().map(|c| c.rotations.len()).sum();
        let cap = SCAN_WORK_PER_KEY
            .saturating_mul(keys as u64)
            .max(SCAN_WORK_MIN);
        let (mut passes, mut work) = (0, 0);
        for r in dense_scan(grid[0], chosen) {
            if passes >= COARSE_PASSES || work >= cap {
                break;
            }
            if a_hard_key_fails(a, &hard, (rot_step(r), b.rot), |_, _| None, &mut work) {
                continue;
            }
            passes += 1;
            worse.iter_mut().for_each(|w| *w = 0);
            if try_div(r, &mut worse, &mut best_r, &mut hard) == Some(true) {
                break;
            }
        }
    }
    let m_min = Some(min_trans_mult(a));
    let s_min = min_scale_mult(a);
    let results: Vec<Option<Candidate>> = sets
        .par_iter()
        .zip(&prepared)
        .zip(best_r)
        .map(|((kept, (seg, plan)), rot)| {
            let (_, rq, (_, mut rkeys)) = rot?;
            with_fma(|| {
                split_rotations(a, &rq, (kept, plan, seg), b.rot, &mut rkeys);
                let rkeys = rkeys.into_iter().map(|k| k.0).collect();
                let trans = solve_vectors(a, 1, (b.trans, b.norm), m_min, kept, plan, seg)?;
                let scale = solve_vectors(a, 2, (b.scale, b.norm), s_min, kept, plan, seg)?;
                Some(assemble(a, a.game, kept, rq.rot_div, rkeys, trans, scale))
            })
        })
        .collect();
    results
        .into_iter()
        .flatten()
        .min_by_key(|c| (c.bytes, c.kept.len()))
}

/// Full passes the scan below the grid's first fit may make.
const COARSE_PASSES: usize = 16;
/// Divisors that scan tries at most.
const COARSE_TRIES: usize = 8192;
/// Keys near 180° that scan tries every divisor on first.
const SEED_KEYS: usize = 64;
/// ...or one per this many keys of the clip, if more (long clips pass near 180° more often).
const KEYS_PER_SEED: usize = 512;
/// Candidates that scan's tries on single keys may score, per key of the clip...
const SCAN_WORK_PER_KEY: u64 = 200;
/// ...and at least.
const SCAN_WORK_MIN: u64 = 250_000;

/// Every divisor from `lo` up to (not including) `hi`, at most [`COARSE_TRIES`] of them
/// (evenly thinned when there are more).
fn dense_scan(lo: u32, hi: u32) -> Vec<u32> {
    let step = (hi.saturating_sub(lo) as usize)
        .div_ceil(COARSE_TRIES)
        .max(1);
    (lo..hi).step_by(step).collect()
}

/// Adds to `hard` the keys whose fit jumps most with the divisor: those the near-180° search
/// places (|w| at most [`HALF_TURN_W`]), smallest |w| first, at most [`SEED_KEYS`]. Keys at
/// frames some key set leaves out are not added: such a set may fit where they do not.
fn seed_hard_keys(a: &Animation, droppable: &[bool], hard: &mut Vec<(usize, usize)>) {
    let mut near: Vec<(f32, (usize, usize))> = a
        .channels
        .iter()
        .enumerate()
        .flat_map(|(ci, c)| {
            c.rotations.iter().enumerate().filter_map(move |(key, q)| {
                if droppable.get(key).copied().unwrap_or(true) {
                    return None;
                }
                let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
                let w = q[0].abs() / n;
                (w <= HALF_TURN_W).then_some((w, (ci, key)))
            })
        })
        .filter(|(_, at)| !hard.contains(at))
        .collect();
    near.sort_by(|x, y| x.0.total_cmp(&y.0));
    let keys: usize = a.channels.iter().map(|c| c.rotations.len()).sum();
    let seeds = SEED_KEYS.max(keys / KEYS_PER_SEED);
    hard.extend(near.into_iter().take(seeds).map(|(_, at)| at));
}

/// How much finer than the best so far a divisor's floor must be to be worth a full pass.
const FLOOR_GAIN: f64 = 0.97;
/// Divisors the floor scan tries, spread over the top [`FLOOR_SPAN`] of the range.
const FLOOR_TRIES: u32 = 256;
/// The share of the divisor range below the largest that the floor scan covers.
const FLOOR_SPAN: f64 = 0.15;
/// Full passes over the keys the floor scan may make after the first.
const FLOOR_PASSES: usize = 8;

/// The divisors the floor scan tries: the largest, then [`FLOOR_TRIES`] evenly spread below it
/// over the top [`FLOOR_SPAN`] of the range.
fn floor_divisors(r_max: u32) -> Vec<u32> {
    let lowest = (f64::from(r_max) * (1.0 - FLOOR_SPAN)).max(64.0) as u32;
    let stride = ((r_max - lowest.min(r_max)) / FLOOR_TRIES).max(1);
    core::iter::once(r_max)
        .chain(
            (1..=FLOOR_TRIES).map_while(|i| r_max.checked_sub(i * stride).filter(|&r| r >= lowest)),
        )
        .collect()
}

/// The finest encoding the search knows for the data: every frame, each key's best integers
/// at the divisor whose worst key is best (of those tried near the largest), and the finest
/// multipliers that keep s16. Near 180° a key's error jumps with the divisor (the lattice of
/// x² + y² + z² must land on the key's w), so many divisors are tried; the work stays bounded:
/// each divisor is first tried on the keys that have set or broken a floor before (alone,
/// their predecessors' decodes at the best divisor standing in), and only one that passes gets
/// a full pass, given up at the first key that cannot beat the best floor so far. At most
/// [`FLOOR_PASSES`] such passes are made.
pub(crate) fn floor_candidate(a: &Animation) -> Candidate {
    let r_max = max_rot_div(a);
    let all: Vec<usize> = (0..a.frames.len()).collect();
    let mut best = quantise_all(a, r_max, Target::RunningMax);
    let mut hard: Vec<(usize, usize)> = vec![(best.worst.1, best.worst.2)];
    let mut passes = 0;
    for r in floor_divisors(r_max).into_iter().skip(1) {
        if best.worst.0 <= 1e-9 || passes >= FLOOR_PASSES || best.channels.is_empty() {
            break;
        }
        let limit = best.worst.0 * FLOOR_GAIN;
        let b = &best;
        let prev =
            |ci: usize, key: usize| key.checked_sub(1).map(|p| (b.channels[ci].dec[p], 1.0f32));
        if a_hard_key_fails(a, &hard, (rot_step(r), limit), prev, &mut 0) {
            continue;
        }
        passes += 1;
        let q = quantise_channels(a, r, limit, &[], Target::RunningMax);
        match q.failed_key() {
            Some(at) => hard.push(at),
            None if q.channels.iter().all(|c| c.err.len() == all.len()) => {
                hard.push((q.worst.1, q.worst.2));
                best = q;
            }
            None => {}
        }
        hard.sort_unstable();
        hard.dedup();
    }
    let rq = best;
    let m_min = min_trans_mult(a);
    let s_min = min_scale_mult(a);
    let ints = |t: &Option<Vec<Vec3>>, m: f32| {
        t.as_ref()
            .map(|t| t.iter().map(|&v| quantise_translation(v, m)).collect())
    };
    let mut channels: Vec<ChannelInts> = a
        .channels
        .iter()
        .zip(rq.channels)
        .map(|(c, q)| ChannelInts {
            bone_id: c.bone_id,
            rot: Some(q.best),
            trans: ints(&c.translations, m_min),
            scale: s_min.and_then(|m| ints(&c.scales, m)),
        })
        .collect();
    ChannelInts::drop_identity_rotations(&mut channels, a.game);
    let last = a.frames.last().copied().unwrap_or(0);
    let bytes = file_bytes(a.game, last, &channels);
    Candidate {
        kept: all,
        rot_div: rq.rot_div,
        mult: m_min,
        scale_mult: s_min.unwrap_or(NO_SCALE_MULT),
        channels,
        bytes,
    }
}
