//! Whether any frame of a clip could be left out at all.

use crate::rotation::{angle, unit_rotations};
use retro_anim::math::slerp_engine;
use retro_anim::Animation;

/// The engine's blend (`CAnimMathUtils::Slerp`) of two keys, the second in the first's
/// hemisphere (as an encoder stores them).
pub(crate) fn blend(a: [f64; 4], b: [f64; 4], t: f64) -> [f64; 4] {
    let dot: f64 = (0..4).map(|i| a[i] * b[i]).sum();
    let b = if dot < 0.0 { b.map(|v| -v) } else { b };
    slerp_engine(a.map(|v| v as f32), b.map(|v| v as f32), t as f32).map(f64::from)
}

/// Frames that pass the necessary test for being left out (see the module text): inside some
/// gap, every translation within twice its budget of the line and every rotation within a
/// little over twice θ of the engine's blend of the gap's ends (each end may be θ off; the
/// margin covers the blend moving a little more than its ends do, for gaps up to 30°; larger
/// gaps pass).
pub(crate) fn droppable_frames(a: &Animation, theta_deg: f64, translation_budget: f64) -> usize {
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
