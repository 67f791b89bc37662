//! Rotations: how a key's error is measured, and the integers each component may take.

use crate::paths::{normalise, Span};
use retro_anim::encode::rotation_error_deg;
use retro_anim::math::{fast_sin_r, sqrt_f};
use retro_anim::Animation;

/// How a key's rotation error is measured.
#[derive(Clone, Copy)]
pub(crate) struct Rule {
    /// The budget, radians.
    pub(crate) theta: f64,
    /// How far each component of a decode within the budget can be from the key's (or its
    /// negation's).
    half: f64,
    /// With `--stretch`: the encoder's own measure, where a decode longer than 1 (w clamped
    /// to 0) counts its length; else the README's, which normalises the decode.
    stretch: bool,
}

impl Rule {
    pub(crate) fn new(theta_deg: f64, stretch: bool) -> Rule {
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

/// The angle between two unit quaternions, in radians.
pub(crate) fn angle(a: [f64; 4], b: [f64; 4]) -> f64 {
    let dot: f64 = (0..4).map(|i| a[i] * b[i]).sum();
    2.0 * dot.abs().min(1.0).acos()
}

/// FastSinR's largest error against `sin` on the principal range, plus float slack.
pub(crate) fn fast_sin_error() -> f64 {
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
pub(crate) fn unit_rotations(a: &Animation, c: usize) -> Vec<[f64; 4]> {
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
pub(crate) fn preimage(target: f64, chord: f64, e_sin: f64, k: f32, rot_div: i64) -> Option<Span> {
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

/// The tubes of one component for one rotDiv.
pub(crate) fn tubes(
    rots: &[[f64; 4]],
    comp: usize,
    rule: Rule,
    e_sin: f64,
    rot_div: i64,
) -> Vec<Vec<Span>> {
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
pub(crate) const MAX_TRIPLES: i64 = 200_000;

/// One key's tubes for x, y and z from the triples that decode within θ as a whole: for each
/// sign, every triple of the per-component tubes is decoded as the engine does (w from the
/// three, its sign bit free) and kept if the rotation is within θ; each component's tube is the
/// span of the kept triples' values. None if no triple is within θ (this rotDiv cannot hold the
/// key). Keys the README's measure leaves free stay free, as in [`tubes`].
pub(crate) fn key_tubes(
    q: [f64; 4],
    rule: Rule,
    e_sin: f64,
    rot_div: i64,
) -> Option<[Vec<Span>; 3]> {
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
