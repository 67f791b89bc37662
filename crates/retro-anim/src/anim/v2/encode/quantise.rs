//! Integers for keys: the engine-in-the-loop rotation quantiser (spec §14.3) and the
//! translation quantiser. The room around them is in `tube`.

use super::measure::rotation_error_deg;
use super::prepare::dot;
use crate::anim::v2::dequantise_rotation;
use crate::math::{fast_sin_r, sqrt_f, Quat, Vec3};

/// Largest rotation integer (spec §14.2 item 4).
pub(crate) const ROT_MAX: i32 = 32767;

/// The engine's rotation step `k = f32(π/2) / f32(rotDiv)`.
#[inline]
pub(crate) fn rot_step(rot_div: u32) -> f32 {
    core::f32::consts::FRAC_PI_2 / rot_div as f32
}

/// The engine's decode of one rotation key.
#[inline]
pub(crate) fn decode_rotation(k: f32, v: [i32; 3], neg: bool) -> Quat {
    dequantise_rotation(k, fast_sin_r, v[0] as i16, v[1] as i16, v[2] as i16, neg)
}

/// One quantised rotation key.
#[derive(Debug, Clone, Copy)]
pub(crate) struct QRot {
    pub(crate) v: [i32; 3],
    pub(crate) neg: bool,
}

/// The integer whose FastSinR is closest to `c`: the arcsine estimate, corrected by Newton
/// steps on FastSinR itself (near ±1 its error spans many steps), then the neighbours.
#[inline(always)]
fn nearest(c: f32, k: f32) -> i32 {
    let kd = f64::from(k);
    let est = (f64::from(c).clamp(-1.0, 1.0).asin() / kd).round();
    let mut v = est.clamp(-f64::from(ROT_MAX), f64::from(ROT_MAX)) as i32;
    for _ in 0..4 {
        let slope = kd * (kd * f64::from(v)).cos();
        if slope < 1e-12 {
            break;
        }
        let step = (f64::from(c - fast_sin_r(k * v as f32)) / slope)
            .round()
            .clamp(-256.0, 256.0) as i32;
        if step == 0 {
            break;
        }
        v = (v + step).clamp(-ROT_MAX, ROT_MAX);
    }
    let mut bv = v;
    let mut be = f32::INFINITY;
    for x in (v - 2).max(-ROT_MAX)..=(v + 2).min(ROT_MAX) {
        let e = (fast_sin_r(k * x as f32) - c).abs();
        if e < be {
            be = e;
            bv = x;
        }
    }
    bv
}

/// Keys with |w| at most this go through the near-180° search ([`half_turn`]); above it the
/// 27 neighbours of the nearest integers are scored.
pub(crate) const HALF_TURN_W: f32 = 0.3;

/// Rings of the near-180° search: its work per key is bounded by (2·R + 1)² pairs.
const HALF_TURN_RINGS: i32 = 40;

/// The integers whose engine decode is closest to `q` (spec §14.3: round, then search the
/// neighbours jointly, since w depends on all three). With `prev` (the previous stored key's
/// decode), candidates whose decode lies in the other hemisphere are avoided: keys exactly 90°
/// apart (dot 0) would otherwise blend the long way round.
///
/// `prev` also carries the engine's blend factor at this key's frame: where float rounding
/// leaves it just below 1, the engine shows a blend of the previous key and this one (and, for
/// keys slightly longer than 1, the previous key itself), so that is what is scored.
///
/// Near 180° (small w) the w rebuilt from x, y, z is ill-conditioned, and the search there stops
/// as soon as a candidate is within `target_deg` (the best one otherwise, within a bounded
/// number of rings; see [`half_turn`]).
#[inline(always)]
pub(crate) fn quantise_rotation(
    q: Quat,
    k: f32,
    prev: Option<(Quat, f32)>,
    next: Option<Quat>,
    target_deg: f64,
) -> (QRot, Quat) {
    let (choice, decoded, _) = quantise_within(q, k, prev, next, target_deg, f64::INFINITY);
    (choice, decoded)
}

/// Whether some integers put `q`'s engine decode within `limit_deg` (after a key whose decode
/// and blend factor are `prev`), and the candidates that took to find out: [`quantise_rotation`]'s
/// search, which near 180° also skips every candidate that cannot come within the limit, so
/// that a key that fits nowhere is given up quickly.
#[inline(always)]
pub(crate) fn fits_within(
    q: Quat,
    k: f32,
    prev: Option<(Quat, f32)>,
    limit_deg: f64,
) -> (bool, u64) {
    let (_, d, work) = quantise_within(q, k, prev, None, limit_deg, limit_deg);
    (rotation_error_deg(d, q) <= limit_deg, work)
}

/// [`quantise_rotation`], where near 180° candidates that cannot come within `give_up_deg`
/// are not looked at (the best of the others is returned), and the candidates it scored.
#[inline(always)]
fn quantise_within(
    q: Quat,
    k: f32,
    prev: Option<(Quat, f32)>,
    next: Option<Quat>,
    target_deg: f64,
    give_up_deg: f64,
) -> (QRot, Quat, u64) {
    let blend = prev.filter(|&(_, t)| t < f32::from_bits(0x3F7F_FF58));
    let prev = prev.map(|(p, _)| p);
    let neg = q[0] < 0.0;
    let w = q[0].abs();
    let centre: [i32; 3] = core::array::from_fn(|j| nearest(q[j + 1], k));
    let mut s = Scorer {
        q64: composed(q),
        next: next.map(composed),
        prev,
        blend,
        best: (false, f64::NEG_INFINITY),
        choice: QRot { v: centre, neg },
        decoded: decode_rotation(k, centre, neg),
        work: 0,
    };
    let sin = |v: i32| fast_sin_r(k * v as f32);
    if w > HALF_TURN_W {
        let tab: [[f32; 3]; 3] =
            core::array::from_fn(|j| core::array::from_fn(|i| sin(centre[j] + i as i32 - 1)));
        for (dx, &x) in tab[0].iter().enumerate() {
            for (dy, &y) in tab[1].iter().enumerate() {
                for (dz, &z) in tab[2].iter().enumerate() {
                    let v = [
                        centre[0] + dx as i32 - 1,
                        centre[1] + dy as i32 - 1,
                        centre[2] + dz as i32 - 1,
                    ];
                    if v.iter().all(|c| c.abs() <= ROT_MAX) {
                        s.consider(v, [x, y, z], neg);
                    }
                }
            }
        }
        return (s.choice, s.decoded, s.work);
    }
    half_turn(&mut s, q, k, centre, (target_deg, give_up_deg));
    (s.choice, s.decoded, s.work)
}

/// A key as [`dist2`] compares with it: unit, and its own length (at least 1), which a decode
/// may reach before its length counts (see
/// [`rotation_error_deg`](super::measure::rotation_error_deg)).
fn composed(q: Quat) -> ([f64; 4], f64) {
    let q = q.map(f64::from);
    let n = q.iter().map(|x| x * x).sum::<f64>().sqrt();
    if n > 0.0 && n.is_finite() {
        (q.map(|x| x / n), n.max(1.0))
    } else {
        (q, 1.0)
    }
}

/// The error of showing `d` (as decoded, possibly longer than 1) for the unit `q` of length
/// `len` (from [`composed`]), as `tan²(θ/4)` of
/// [`rotation_error_deg`](super::measure::rotation_error_deg)'s angle θ: `|d − q|² / |d + q|²`
/// against the nearer of `±q`. Unlike a dot product this keeps its precision for tiny errors.
#[inline(always)]
fn dist2(d: [f64; 4], (q, len): &([f64; 4], f64)) -> f64 {
    let n2: f64 = d.iter().map(|x| x * x).sum();
    if !(n2 > 0.0 && n2.is_finite()) {
        return f64::INFINITY;
    }
    // The scale that takes `d` to what is compared (as `rotation_error_deg` does): its length
    // over `len` when that is above 1, else its direction. For a unit key (`len` = 1, which is
    // every key the encoder sees) that is `d` itself, up to f32 rounding of a unit decode.
    let f = if *len <= 1.0 + 1e-6 {
        1.0
    } else if n2 > len * len {
        1.0 / len
    } else {
        1.0 / n2.sqrt()
    };
    let dot: f64 = d.iter().zip(q).map(|(a, b)| a * b).sum();
    let s = if dot < 0.0 { -1.0 } else { 1.0 };
    let diff: f64 = d
        .iter()
        .zip(q)
        .map(|(a, b)| (a * f - s * b) * (a * f - s * b))
        .sum();
    // |a + b|² = 2|a|² + 2|b|² − |a − b|², with |b| = 1.
    let sum = 2.0 * n2 * f * f + 2.0 - diff;
    if sum <= 0.0 {
        return f64::INFINITY;
    }
    diff / sum
}

/// The [`dist2`] of a rotation error of `deg` degrees.
fn dist2_of_deg(deg: f64) -> f64 {
    let h = (deg.clamp(0.0, 180.0).to_radians() / 4.0).tan();
    h * h
}

/// The candidates of one key and the best so far.
struct Scorer {
    /// The key, unit, and its length (at least 1).
    q64: ([f64; 4], f64),
    /// The next original key, when the engine shows it blended just short of 1 with this one:
    /// a decode longer than 1 (w clamped to 0) can then have a dot product of 1 with the next
    /// stored key, and the engine shows this key there instead.
    next: Option<([f64; 4], f64)>,
    prev: Option<Quat>,
    blend: Option<(Quat, f32)>,
    /// (keeps the hemisphere, −squared distance).
    best: (bool, f64),
    choice: QRot,
    decoded: Quat,
    /// Candidates scored.
    work: u64,
}

impl Scorer {
    /// Scores integers `v` whose FastSinR values are `s` with w's sign `sign`.
    #[inline(always)]
    fn consider(&mut self, v: [i32; 3], s: [f32; 3], sign: bool) {
        self.work += 1;
        // The engine's w (spec §4.6): clamped to 0 when x² + y² + z² ≥ 1, which is the closest
        // the lattice gets to keys at exactly 180°.
        let ss = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
        let w32 = sqrt_f((1.0 - ss).max(0.0));
        let d = [if sign { -w32 } else { w32 }, s[0], s[1], s[2]];
        let keeps = self.prev.is_none_or(|p| dot(p, d) >= 0.0);
        // The decode itself (what later frames blend from), and what this frame shows.
        let mut e = dist2(d.map(f64::from), &self.q64);
        if let Some((p, t)) = self.blend {
            let shown = crate::math::slerp_engine(p, d, t);
            e = e.max(dist2(shown.map(f64::from), &self.q64));
        }
        if let Some(n) = self.next.filter(|_| ss > 1.0) {
            e = e.max(dist2(d.map(f64::from), &n));
        }
        if (keeps, -e) > self.best {
            self.best = (keeps, -e);
            self.choice = QRot { v, neg: sign };
            self.decoded = d;
        }
    }
}

/// Where FastSinR peaks (1.0000002): it rises (up to f32 rounding) from 0 to here.
const SIN_PEAK_ARG: f32 = f32::from_bits(0x3FC8_F8DF);

/// The smallest integer `c ≥ 0` whose FastSinR value reaches `x` at step `k` (the one where
/// FastSinR peaks when none does), by bisection on the rising part around the arcsine estimate.
#[inline(always)]
fn rising_sin(x: f64, k: f32) -> i32 {
    let top = (f64::from(SIN_PEAK_ARG) / f64::from(k)).min(f64::from(ROT_MAX)) as i32;
    let f = |c: i32| f64::from(fast_sin_r(k * c as f32));
    let est = ((x.min(1.0).asin() / f64::from(k)) as i32).clamp(0, top);
    let (mut lo, mut hi) = ((est - 64).max(0), (est + 64).min(top));
    if f(lo) >= x {
        lo = 0;
    }
    if f(hi) < x {
        hi = top;
    }
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if f(mid) >= x {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}

/// The search near 180°: the two smaller components run over square rings of growing radius
/// around their nearest integers, and the largest one is solved for the length that gives the
/// key's w. Moving the two smaller components moves the decode away from the key by at least
/// their own distance (`|d̂ − q̂|² ≥ (d̂₁ − q₁)² + (d̂₂ − q₂)²`), so a pair that cannot beat the
/// best so far (or come within `give_up_deg`) is skipped, and the search ends at the first ring
/// where none can, at `target_deg`, or after [`HALF_TURN_RINGS`] rings.
#[inline(always)]
fn half_turn(
    s: &mut Scorer,
    q: Quat,
    k: f32,
    centre: [i32; 3],
    (target_deg, give_up_deg): (f64, f64),
) {
    let neg = q[0] < 0.0;
    let w = q[0].abs();
    let sin = |v: i32| fast_sin_r(k * v as f32);
    // Close to w = 0 the sign bit is free: both are tried (the hemisphere rule picks).
    let signs: &[bool] = if w < 0.05 { &[neg, !neg] } else { &[neg] };
    let big = (0..3)
        .max_by(|&a, &b| q[a + 1].abs().total_cmp(&q[b + 1].abs()))
        .unwrap_or(0);
    let (o1, o2) = ((big + 1) % 3, (big + 2) % 3);
    let target_ss = 1.0 - f64::from(w) * f64::from(w);
    let sb = if q[big + 1] < 0.0 { -1.0 } else { 1.0 };
    let good = -dist2_of_deg(target_deg);
    let hopeless = if give_up_deg.is_finite() {
        -dist2_of_deg(give_up_deg)
    } else {
        f64::NEG_INFINITY
    };
    let inv_sum = 1.0 / (2.0 + 2.0 * f64::from(k)).powi(2);
    let (t1, t2) = (s.q64.0[o1 + 1], s.q64.0[o2 + 1]);
    let lo = |c: i32, r: i32| (c - r).max(-ROT_MAX);
    let hi = |c: i32, r: i32| (c + r).min(ROT_MAX);
    for r in 0..=HALF_TURN_RINGS {
        if s.best.0 && s.best.1 >= good {
            return;
        }
        if r > 8 && !s.best.0 {
            // Nothing keeps the hemisphere close by; farther candidates would not either.
            return;
        }
        let mut ring_best = f64::NEG_INFINITY;
        for a in lo(centre[o1], r)..=hi(centre[o1], r) {
            let xa = sin(a);
            let edge = (a - centre[o1]).abs() == r;
            let mut visit = |b: i32, s: &mut Scorer| {
                if b.abs() > ROT_MAX {
                    return;
                }
                let xb = sin(b);
                let (fa, fb) = (f64::from(xa), f64::from(xb));
                let sq = |x: f64| x * x;
                // |d ∓ q̂|² is at least what the two smaller components contribute, and
                // |d ± q̂| at most 1 + |d| ≤ 2 + 2k (the candidates below are at most a step
                // or two of the big component longer than 1).
                let near = sq(fa - t1) + sq(fb - t2);
                let far = sq(fa + t1) + sq(fb + t2);
                let bound = -near.min(far) * inv_sum;
                ring_best = ring_best.max(bound);
                if bound < hopeless || (s.best.0 && bound <= s.best.1) {
                    return;
                }
                let left = 1.0 - fa * fa - fb * fb;
                // The integers around the length that gives the key's w, and (for keys near
                // w = 0) the first ones long enough for the engine to clamp w to 0.
                let c = rising_sin(((left - 1.0 + target_ss).max(0.0)).sqrt(), k);
                let c0 = (w < 0.01).then(|| rising_sin(left.max(0.0).sqrt(), k));
                let mut cs = [c - 1, c, c + 1, c0.unwrap_or(c), c0.map_or(c, |c| c + 1)];
                cs.sort_unstable();
                let mut last = None;
                for cc in cs {
                    if last == Some(cc) {
                        continue;
                    }
                    last = Some(cc);
                    let cc = (sb * f64::from(cc)) as i32;
                    if cc.abs() > ROT_MAX {
                        continue;
                    }
                    let xc = sin(cc);
                    let mut v = [0; 3];
                    let mut s3 = [0.0; 3];
                    (v[big], v[o1], v[o2]) = (cc, a, b);
                    (s3[big], s3[o1], s3[o2]) = (xc, xa, xb);
                    for &sign in signs {
                        s.consider(v, s3, sign);
                    }
                }
            };
            // On the ring: every b on its first and last rows, the two ends on the others.
            if edge {
                for b in lo(centre[o2], r)..=hi(centre[o2], r) {
                    visit(b, s);
                }
            } else {
                visit(centre[o2] - r, s);
                visit(centre[o2] + r, s);
            }
        }
        // Farther rings lie farther from the key's two smaller components.
        if r > 0 && (ring_best < hopeless || (s.best.0 && ring_best <= s.best.1)) {
            return;
        }
    }
}

/// The integers of a translation at multiplier `mult`, rounded and clamped to s16.
#[inline]
pub(crate) fn quantise_translation(t: Vec3, mult: f32) -> [i32; 3] {
    t.map(|c| {
        (f64::from(c) / f64::from(mult))
            .round()
            .clamp(-32768.0, 32767.0) as i32
    })
}

/// The engine's decode of one translation key.
#[inline]
pub(crate) fn decode_translation(v: [i32; 3], mult: f32) -> Vec3 {
    v.map(|x| x as f32 * mult)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_turn_keys_are_found() {
        // 180° about an axis sweeping in the xy plane: w = 0 exactly.
        let k = rot_step(32767);
        for i in 0..50 {
            let a = f64::from(i) * 0.031;
            let q = [0.0, a.cos() as f32, a.sin() as f32, 0.0];
            let (_, d) = quantise_rotation(q, k, None, None, 0.0);
            let e = super::super::measure::rotation_error_deg(d, q);
            assert!(e < 0.01, "{i}: {e}");
            // Just after a key in the same hemisphere, a blend factor of 0.99998 must still
            // show this key, not the previous one (keys longer than 1 have dot ≥ 1 with it).
            let (_, d2) = quantise_rotation(q, k, Some((d, 0.999_98)), None, 0.0);
            let b = f64::from(i) * 0.031 + 0.02;
            let next = [0.0, b.cos() as f32, b.sin() as f32, 0.0];
            let (_, dn) = quantise_rotation(next, k, Some((d2, 0.999_98)), None, 0.0);
            let shown = crate::math::slerp_engine(d2, dn, 0.999_98);
            let e = super::super::measure::rotation_error_deg(shown, next);
            assert!(e < 0.05, "{i}: {e}");
        }
    }

    #[test]
    fn giving_up_early_never_changes_whether_a_key_fits() {
        // Keys within 35° of 180° (the near-180° search), at divisors and limits where some
        // fit and some do not: the pruned search says "fits" exactly when the full one's best
        // is within the limit, and scores no more candidates.
        let mut rng = test_support::XorShift::new(0x2545_F491_4F6C_DD1D);
        let mut rnd = move || rng.unit();
        let (mut fit, mut missed) = (0, 0);
        for _ in 0..400 {
            let axis = [rnd() - 0.5, rnd() - 0.5, rnd() - 0.5];
            let n = axis.iter().map(|v| v * v).sum::<f64>().sqrt();
            let half = (180.0 - 35.0 * rnd()).to_radians() / 2.0;
            let q = [
                half.cos() as f32,
                (half.sin() * axis[0] / n) as f32,
                (half.sin() * axis[1] / n) as f32,
                (half.sin() * axis[2] / n) as f32,
            ];
            let k = rot_step(200 + (rnd() * 30_000.0) as u32);
            let limit = 0.002 + 0.08 * rnd();
            let (fits, work) = fits_within(q, k, None, limit);
            let (_, _, full) = quantise_within(q, k, None, None, limit, f64::INFINITY);
            let (_, d) = quantise_rotation(q, k, None, None, limit);
            let best = rotation_error_deg(d, q);
            assert_eq!(
                fits,
                best <= limit,
                "{q:?} at k {k}, limit {limit}: best {best}"
            );
            assert!(work <= full, "{work} > {full}");
            if fits {
                fit += 1;
            } else {
                missed += 1;
            }
        }
        // Both verdicts are exercised.
        assert!(fit > 40 && missed > 40, "{fit} fit, {missed} do not");
    }
}
