//! Which frames to store (spec §4.3, §14.3): the engine interpolates the dropped ones, so a
//! frame may go when the engine's blend of its neighbours reproduces it.

use super::build::duration_for;
use super::measure::{rotation_error_deg, Walker};
use super::prepare::dot;
use super::{Budget, VectorNorm};
use crate::animation::{Animation, Channel};
use crate::math::{lerp_engine, slerp_engine, Vec3};

/// Smallest quaternion dot product accepted across a gap, so that moving the keys a little
/// (quantisation) cannot put them in opposite hemispheres.
const GAP_DOT: f32 = 0.02;

/// The engine's blend factor for frame `f` between stored frames `p` and `n` (spec §4.3).
#[inline]
pub(crate) fn blend_t(f: u32, p: u32, n: u32, interval: f32) -> f32 {
    let ts = f as f32 * interval;
    ((ts / interval - p as f32) / (n - p) as f32).min(1.0)
}

/// A channel's vector tracks (translation, scale) with their budgets.
pub(crate) fn vectors(c: &Channel, b: Budget) -> [(Option<&[Vec3]>, f64); 2] {
    [
        (c.translations.as_deref(), b.trans),
        (c.scales.as_deref(), b.scale),
    ]
}

/// Whether the engine's blend of keys `i` and `j` reproduces every key between them.
fn segment_ok(a: &Animation, i: usize, j: usize, b: Budget) -> bool {
    let (p, n) = (a.frames[i], a.frames[j]);
    a.channels.iter().all(|c| {
        let (ra, rb) = (c.rotations[i], c.rotations[j]);
        if j > i + 1 && dot(ra, rb) < GAP_DOT {
            return false;
        }
        let vecs = vectors(c, b);
        (i + 1..j).all(|f| {
            let t = blend_t(a.frames[f], p, n, a.interval);
            rotation_error_deg(slerp_engine(ra, rb, t), c.rotations[f]) <= b.rot
                && vecs.iter().all(|&(o, bv)| {
                    o.is_none_or(|o| b.norm.distance(lerp_engine(o[i], o[j], t), o[f]) <= bv)
                })
        })
    })
}

/// Greedy selection: from each stored key, jump as far as interpolation allows. The reach is
/// found by doubling, then bisection, so the work is about keys × channels × log(gap).
pub(crate) fn select_frames(a: &Animation, b: Budget) -> Vec<usize> {
    let k = a.frames.len();
    let mut kept = vec![0usize];
    let mut i = 0;
    while i + 1 < k {
        // `good` is known to work; `bad` is known not to (or is past the end).
        let (mut good, mut bad, mut step) = (i + 1, k, 1);
        loop {
            let j = (i + 2 * step).min(k - 1);
            if j <= good {
                break;
            }
            if segment_ok(a, i, j, b) {
                good = j;
                step *= 2;
            } else {
                bad = j;
                break;
            }
        }
        while bad - good > 1 {
            let mid = good + (bad - good) / 2;
            if segment_ok(a, i, mid, b) {
                good = mid;
            } else {
                bad = mid;
            }
        }
        kept.push(good);
        i = good;
    }
    kept
}

/// Per channel and stored segment, the largest error of the blend of the exact keys:
/// `[rotation°, translation, scale]` (the last two in `norm`), indexed by the segment's first
/// stored key.
pub(crate) fn segment_errors(
    a: &Animation,
    kept: &[usize],
    norm: VectorNorm,
) -> Vec<Vec<[f64; 3]>> {
    a.channels
        .iter()
        .map(|c| {
            kept.windows(2)
                .map(|w| {
                    let (i, j) = (w[0], w[1]);
                    let (p, n) = (a.frames[i], a.frames[j]);
                    let mut e = [0.0f64; 3];
                    for f in i + 1..j {
                        let t = blend_t(a.frames[f], p, n, a.interval);
                        e[0] = e[0].max(rotation_error_deg(
                            slerp_engine(c.rotations[i], c.rotations[j], t),
                            c.rotations[f],
                        ));
                        for (slot, o) in [(1, &c.translations), (2, &c.scales)] {
                            if let Some(o) = o {
                                e[slot] =
                                    e[slot].max(norm.distance(lerp_engine(o[i], o[j], t), o[f]));
                            }
                        }
                    }
                    e
                })
                .collect()
        })
        .collect()
}

/// Where the engine samples each original frame once `kept` are the stored keys: the stored
/// segment (its first key's ordinal) and the blend factor, from the file's own time mapping
/// (spec §4.3), float rounding included.
pub(crate) fn sample_plan(a: &Animation, kept: &[usize]) -> Vec<(usize, f32)> {
    let frames: Vec<u32> = kept.iter().map(|&i| a.frames[i]).collect();
    let last = frames.last().copied().unwrap_or(0);
    let mut walker = Walker::new(&frames, duration_for(last, a.interval), a.interval);
    a.frames
        .iter()
        .map(|&f| {
            let kp = walker.locate(f as f32 * a.interval);
            (kp.prior, kp.t)
        })
        .collect()
}
