//! Error tubes: how far each stored key's integers may move while its error stays within what
//! the budget leaves it (as a box, or as a slice through the other components), how that room
//! is split between x, y and z, and the path through the tubes whose largest delta (the bit
//! width of every key of the component) is smallest.

use crate::math::{Quat, Vec3};

/// Largest half-width given to a rotation tube, in LSBs.
const ROT_TUBE_MAX: f64 = 4096.0;

/// Each component's share of the room in a cube: 1/√3 of a unit vector.
pub(crate) const CUBE_SHARE: f64 = 0.577_350_269_189_625_8;

/// The dot product of two changes of a quaternion.
fn dot4(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The room one rotation key has, to first order: the change of its decode per LSB of each
/// integer, where (in LSBs from the key's own integers) the exact rotation lies, and how far
/// from it (as |Δq|) the decode may be. A tube is a box of integers around that point whose
/// corners stay within the room.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RotationRoom {
    /// ∂q/∂vⱼ = k·cos(k·vⱼ)·(eⱼ − xⱼ/w · e_w), with the decode's own sign of w.
    cols: [[f64; 4]; 3],
    /// The exact rotation's offset from the integers, in LSBs (least squares in the columns).
    offset: [f64; 3],
    /// Allowed |Δq| from the exact rotation, less the part no integer move can reach.
    room: f64,
}

impl RotationRoom {
    /// The room of the key `v` (decoded as `decoded` at step `k`) of the exact rotation `exact`,
    /// when its error may be up to `budget_deg`. `None` when the decode already uses the budget,
    /// and near 180° (small w), where the w rebuilt from x, y and z is too ill-conditioned for a
    /// first-order tube.
    pub(crate) fn new(
        exact: Quat,
        decoded: Quat,
        v: [i32; 3],
        k: f32,
        budget_deg: f64,
    ) -> Option<Self> {
        let sw = f64::from(decoded[0]);
        if sw.abs() < 0.05 || budget_deg <= 0.0 {
            return None;
        }
        let kd = f64::from(k);
        let cols: [[f64; 4]; 3] = core::array::from_fn(|j| {
            let s = kd * (kd * f64::from(v[j])).cos();
            let mut c = [0.0; 4];
            c[j + 1] = s;
            c[0] = -s * f64::from(decoded[j + 1]) / sw;
            c
        });
        // The exact rotation in the decode's hemisphere, as a change of the decode.
        let same = exact.iter().zip(&decoded).map(|(a, b)| a * b).sum::<f32>() >= 0.0;
        let e: [f64; 4] = core::array::from_fn(|i| {
            let x = f64::from(exact[i]);
            (if same { x } else { -x }) - f64::from(decoded[i])
        });
        // Normal equations (JᵀJ)·δ = Jᵀe, by Cramer's rule.
        let g: [[f64; 3]; 3] =
            core::array::from_fn(|r| core::array::from_fn(|c| dot4(&cols[r], &cols[c])));
        let b: [f64; 3] = core::array::from_fn(|r| dot4(&cols[r], &e));
        let det3 = |m: [[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let det = det3(g);
        let mut offset = [0.0; 3];
        if det.abs() > 1e-30 {
            for (j, o) in offset.iter_mut().enumerate() {
                let mut mj = g;
                for (row, bj) in mj.iter_mut().zip(b) {
                    row[j] = bj;
                }
                *o = (det3(mj) / det).clamp(-ROT_TUBE_MAX, ROT_TUBE_MAX);
            }
        }
        let res: [f64; 4] =
            core::array::from_fn(|i| e[i] - (0..3).map(|j| cols[j][i] * offset[j]).sum::<f64>());
        // Rotation angle = 2·|Δq| for small changes.
        let r = budget_deg.to_radians() / 2.0;
        let room2 = r * r - dot4(&res, &res);
        let reach = (0..4)
            .map(|i| (0..3).map(|j| cols[j][i] * offset[j]).sum::<f64>().powi(2))
            .sum::<f64>();
        // The key's own integers must lie in the room (they are within the budget).
        if room2 <= reach {
            return None;
        }
        Some(Self {
            cols,
            offset,
            room: room2.sqrt(),
        })
    }

    /// The largest first-order |Δq| over the corners of the box with half-widths `h`.
    fn corner(&self, h: [f64; 3]) -> f64 {
        let mut worst = 0.0f64;
        for signs in [
            [1.0, 1.0, 1.0],
            [1.0, 1.0, -1.0],
            [1.0, -1.0, 1.0],
            [1.0, -1.0, -1.0],
        ] {
            let mut s = [0.0f64; 4];
            for ((col, sg), hj) in self.cols.iter().zip(signs).zip(h) {
                for (x, c) in s.iter_mut().zip(col) {
                    *x += sg * hj * c;
                }
            }
            worst = worst.max(s.iter().map(|x| x * x).sum::<f64>().sqrt());
        }
        worst
    }

    fn col_norm(&self, j: usize) -> f64 {
        self.cols[j].iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// Half-widths scaled so that the box's corners are exactly at the edge of the room.
    fn fit(&self, h: [f64; 3]) -> [f64; 3] {
        let c = self.corner(h);
        if c <= 0.0 {
            return [0.0; 3];
        }
        let s = self.room / c;
        h.map(|x| (x * s).clamp(0.0, ROT_TUBE_MAX))
    }

    /// The cube: one half-width for x, y and z.
    pub(crate) fn cube(&self) -> [f64; 3] {
        self.fit([1.0; 3])
    }

    /// Component `j`'s half-width when it gets the share `u` of the room (of a unit vector),
    /// taking the columns as orthogonal: the cheap estimate a split is chosen by.
    pub(crate) fn share(&self, j: usize, u: f64) -> f64 {
        let n = self.col_norm(j);
        if n <= 0.0 {
            return ROT_TUBE_MAX;
        }
        (u * self.room / n).clamp(0.0, ROT_TUBE_MAX)
    }

    /// The box whose components get the shares `u` of the room, fitted exactly to it.
    pub(crate) fn split(&self, u: [f64; 3]) -> [f64; 3] {
        let h = core::array::from_fn(|j| {
            let n = self.col_norm(j);
            if n > 0.0 {
                u[j] / n
            } else {
                0.0
            }
        });
        self.fit(h)
    }

    /// Component `j`'s integers that keep the key within the room (to first order) while the
    /// other two stay at `at`: the slice of the room through `at`, for the key's own integers
    /// `v`. It always holds `at[j]`, and is wider than a box's side where the other two use
    /// less than their share.
    pub(crate) fn slice(&self, v: [i32; 3], at: [i32; 3], j: usize) -> (i32, i32) {
        let mut u = [0.0f64; 4];
        for o in (0..3).filter(|&o| o != j) {
            let d = f64::from(at[o]) - f64::from(v[o]) - self.offset[o];
            for (x, c) in u.iter_mut().zip(&self.cols[o]) {
                *x += c * d;
            }
        }
        let c = &self.cols[j];
        let (a, b) = (dot4(c, c), dot4(&u, c));
        let disc = b * b - a * (dot4(&u, &u) - self.room * self.room);
        if a <= 0.0 || disc < 0.0 {
            return (at[j], at[j]);
        }
        let r = disc.sqrt();
        let mid = f64::from(v[j]) + self.offset[j];
        let t = |x: f64| (x / a).clamp(-ROT_TUBE_MAX, ROT_TUBE_MAX);
        let lo = (mid + t(-b - r)).ceil();
        let hi = (mid + t(-b + r)).floor();
        ((lo as i32).min(at[j]), (hi as i32).max(at[j]))
    }

    /// Component `j`'s integers for key integer `v` and half-width `half`, with the box drawn
    /// `s` of the way from the key's integers (0) to the exact rotation (1) and shrunk by `s`:
    /// every such box is within the room to first order, and at 0 it is the key alone.
    pub(crate) fn range(&self, v: i32, j: usize, half: f64, s: f64) -> (i32, i32) {
        let c = f64::from(v) + s * self.offset[j];
        let (lo, hi) = ((c - s * half).ceil(), (c + s * half).floor());
        if lo > hi {
            let r = c.round() as i32;
            (r, r)
        } else {
            (lo as i32, hi as i32)
        }
    }
}

/// Bisection steps for the smallest share that reaches a width.
const SHARE_STEPS: usize = 6;

/// How a key's room is best split between x, y and z, when not as a cube: `width(j, u)` is
/// component `j`'s bit width when every key gives it the share `u` of its room. Every key's
/// bits are the sum of the three widths, and one wide component (a bone turning about one
/// axis) gains from room the others do not need. Each width falls in steps as its share grows,
/// so for the widths near the cube's the smallest share reaching each is found; the
/// combination with the fewest bits whose shares fit the room (Σu² ≤ 1) wins, and its spare
/// room is shared in proportion. `None` when no split has fewer bits than the cube.
pub(crate) fn split_room(mut width: impl FnMut(usize, f64) -> u8) -> Option<[f64; 3]> {
    let full: [u8; 3] = core::array::from_fn(|j| width(j, 1.0));
    let cube: [u8; 3] = core::array::from_fn(|j| width(j, CUBE_SHARE));
    if full == cube {
        return None;
    }
    let levels: [Vec<(u8, f64)>; 3] = core::array::from_fn(|j| {
        let none = width(j, 0.0);
        let mut out = Vec::new();
        for b in full[j]..=none.min(cube[j] + 2) {
            if b >= none {
                out.push((b, 0.0));
                break;
            }
            let (mut lo, mut hi) = if b >= cube[j] {
                (0.0, CUBE_SHARE)
            } else {
                (CUBE_SHARE, 1.0)
            };
            for _ in 0..SHARE_STEPS {
                let mid = 0.5 * (lo + hi);
                if width(j, mid) <= b {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            out.push((b, hi));
        }
        out
    });
    let mut best: Option<(u32, f64, [f64; 3])> = None;
    for &(bx, ux) in &levels[0] {
        for &(by, uy) in &levels[1] {
            for &(bz, uz) in &levels[2] {
                let s = ux * ux + uy * uy + uz * uz;
                let bits = u32::from(bx) + u32::from(by) + u32::from(bz);
                if s <= 1.0 && best.is_none_or(|b| bits < b.0 || (bits == b.0 && s < b.1)) {
                    best = Some((bits, s, [ux, uy, uz]));
                }
            }
        }
    }
    let (bits, s, u) = best?;
    let cube_bits: u32 = cube.iter().map(|&b| u32::from(b)).sum();
    if bits >= cube_bits || s <= 0.0 {
        return None;
    }
    let g = s.sqrt().recip();
    Some(u.map(|x| x * g))
}

/// The integer box of a translation key with half-widths `half` (model units) around `t` at
/// multiplier `mult`. A component whose range holds no integer keeps `best`'s.
pub(crate) fn translation_box(
    t: Vec3,
    mult: f32,
    half: [f64; 3],
    best: [i32; 3],
) -> [(i32, i32); 3] {
    let m = f64::from(mult);
    core::array::from_fn(|j| {
        let c = f64::from(t[j]);
        let lo = ((c - half[j]) / m).ceil().max(-32768.0);
        let hi = ((c + half[j]) / m).floor().min(32767.0);
        if lo > hi {
            (best[j], best[j])
        } else {
            (lo as i32, hi as i32)
        }
    })
}

/// The delta range a width allows: `[−2^(b−1), 2^(b−1) − 1]`, and {0} for width 0.
#[inline]
pub(crate) fn delta_range(bits: u8) -> (i64, i64) {
    if bits == 0 {
        (0, 0)
    } else {
        let h = 1i64 << (bits - 1);
        (-h, h - 1)
    }
}

/// Widest delta a component may need: 17 bits hold any difference of two s16 values.
pub(crate) const MAX_BITS: u8 = 17;

/// Chooses one integer per key inside `[lo, hi]` so that the bit width (of the largest delta)
/// is smallest, preferring `pref` where there is a choice. Returns the width and fills `out`.
/// Every tube must contain its `pref`.
pub(crate) fn solve_path(lo: &[i32], hi: &[i32], pref: &[i32], out: &mut Vec<i32>) -> u8 {
    let m = lo.len();
    out.clear();
    if m == 0 {
        return 0;
    }
    let mut reach: Vec<(i64, i64)> = Vec::with_capacity(m);
    let feasible = |bits: u8, reach: &mut Vec<(i64, i64)>| -> bool {
        let (dmin, dmax) = delta_range(bits);
        reach.clear();
        let mut r = (i64::from(lo[0]), i64::from(hi[0]));
        reach.push(r);
        for i in 1..m {
            let a = i64::from(lo[i]).max(r.0 + dmin);
            let b = i64::from(hi[i]).min(r.1 + dmax);
            if a > b {
                return false;
            }
            r = (a, b);
            reach.push(r);
        }
        true
    };
    // The smallest feasible width, by bisection (feasibility is monotone in the width).
    let (mut lo_b, mut hi_b) = (0u8, MAX_BITS);
    while lo_b < hi_b {
        let mid = (lo_b + hi_b) / 2;
        if feasible(mid, &mut reach) {
            hi_b = mid;
        } else {
            lo_b = mid + 1;
        }
    }
    let bits = lo_b;
    let ok = feasible(bits, &mut reach);
    debug_assert!(ok);
    let (dmin, dmax) = delta_range(bits);
    out.resize(m, 0);
    let mut v = i64::from(pref[m - 1]).clamp(reach[m - 1].0, reach[m - 1].1);
    out[m - 1] = v as i32;
    for i in (0..m - 1).rev() {
        let a = reach[i].0.max(v - dmax);
        let b = reach[i].1.min(v - dmin);
        v = i64::from(pref[i]).clamp(a, b.max(a));
        out[i] = v as i32;
    }
    bits
}

/// Reusable buffers for the paths of one track's three components through boxes around its
/// keys' own integers.
#[derive(Default)]
pub(crate) struct Paths {
    lo: Vec<i32>,
    hi: Vec<i32>,
    pref: Vec<i32>,
    /// The last path found.
    pub(crate) out: Vec<i32>,
}

impl Paths {
    /// Component `j`'s width through the ranges `range(i)` around `centre[i][j]`, each clamped
    /// to `[-max, max]`; the path is left in `out`.
    pub(crate) fn width(
        &mut self,
        centre: &[[i32; 3]],
        j: usize,
        max: i32,
        mut range: impl FnMut(usize) -> (i32, i32),
    ) -> u8 {
        self.lo.clear();
        self.hi.clear();
        self.pref.clear();
        for (i, c) in centre.iter().enumerate() {
            let (a, b) = range(i);
            self.lo.push(a.max(-max));
            self.hi.push(b.min(max));
            self.pref.push(c[j]);
        }
        solve_path(&self.lo, &self.hi, &self.pref, &mut self.out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::VectorNorm;
    use super::*;

    fn translation_tube(t: Vec3, mult: f32, budget: f64, norm: VectorNorm) -> [(i32, i32); 3] {
        translation_box(t, mult, [norm.box_half_width(budget); 3], [0; 3])
    }

    /// Every point of a translation tube is within the budget in its norm, and the per-component
    /// tube is the wider one: √3 times, up to the integer grid.
    #[test]
    fn translation_tubes_hold_points_within_the_budget_in_their_norm() {
        let (t, mult, budget) = ([0.0123f32, -0.5, 2.0], 1e-4f32, 0.002);
        for norm in [VectorNorm::Euclidean, VectorNorm::Component] {
            let tube = translation_tube(t, mult, budget, norm);
            let corner = |pick: [bool; 3]| -> Vec3 {
                core::array::from_fn(|j| {
                    let (lo, hi) = tube[j];
                    (if pick[j] { hi } else { lo }) as f32 * mult
                })
            };
            for bits in 0..8 {
                let c = corner([bits & 1 != 0, bits & 2 != 0, bits & 4 != 0]);
                assert!(
                    norm.distance(c, t) <= budget * (1.0 + 1e-5),
                    "{norm:?} {c:?}"
                );
            }
        }
        let e = translation_tube(t, mult, budget, VectorNorm::Euclidean);
        let c = translation_tube(t, mult, budget, VectorNorm::Component);
        for j in 0..3 {
            let (we, wc) = (e[j].1 - e[j].0, c[j].1 - c[j].0);
            assert!(
                (f64::from(wc) / f64::from(we) - 3f64.sqrt()).abs() < 0.05,
                "{we} {wc}"
            );
        }
        // A range too narrow for any integer keeps the given one.
        assert_eq!(
            translation_box([0.5, 0.0, 0.0], 1.0, [0.1; 3], [7, 8, 9])[0],
            (7, 7)
        );
        assert_eq!(
            VectorNorm::Component.distance([1.0, -2.0, 0.5], [0.0; 3]),
            2.0
        );
        assert_eq!(
            VectorNorm::Euclidean.distance([3.0, 0.0, -4.0], [0.0; 3]),
            5.0
        );
        for n in [VectorNorm::Euclidean, VectorNorm::Component] {
            assert_eq!(VectorNorm::from_name(n.name()), Some(n));
        }
        assert_eq!(VectorNorm::from_name("manhattan"), None);
    }

    #[test]
    fn path_stays_in_tubes_and_minimises_width() {
        // A noisy ramp: the tube absorbs the noise, so deltas of 1 suffice (2 bits).
        let ideal: Vec<i32> = (0..50)
            .map(|i| i + if i % 2 == 0 { 3 } else { -3 })
            .collect();
        let lo: Vec<i32> = ideal.iter().map(|v| v - 3).collect();
        let hi: Vec<i32> = ideal.iter().map(|v| v + 3).collect();
        let mut out = Vec::new();
        let bits = solve_path(&lo, &hi, &ideal, &mut out);
        assert_eq!(bits, 2);
        let (dmin, dmax) = delta_range(bits);
        for i in 0..out.len() {
            assert!(lo[i] <= out[i] && out[i] <= hi[i]);
            if i > 0 {
                let d = i64::from(out[i] - out[i - 1]);
                assert!(dmin <= d && d <= dmax);
            }
        }
        // Without a tube the noise costs 4 bits.
        let bits = solve_path(&ideal, &ideal, &ideal, &mut out);
        assert_eq!(bits, 4);
        assert_eq!(out, ideal);
        // A constant inside every tube: width 0.
        let bits = solve_path(&[0, 2, 1], &[5, 3, 4], &[0, 2, 1], &mut out);
        assert_eq!((bits, out.as_slice()), (0, &[2, 2, 2][..]));
    }

    /// Every corner of the cube and of a split, drawn to the exact rotation, decodes (with the
    /// engine's rules) within the budget of it; the estimate a split is chosen by is never
    /// below the fitted box; drawn back to the key, the box is the key alone.
    #[test]
    fn rotation_boxes_fit_their_room() {
        use super::super::measure::rotation_error_deg;
        use crate::anim::v2::encode::quantise::{decode_rotation, rot_step};
        let (rot_div, budget) = (4000u32, 0.3);
        let k = rot_step(rot_div);
        let v = [900, -300, 1500];
        let d = decode_rotation(k, v, false);
        // The exact rotation lies a fraction of an LSB away from the integers.
        let frac = [0.3, -0.4, 0.2];
        let xyz: [f64; 3] =
            core::array::from_fn(|j| (f64::from(k) * (f64::from(v[j]) + frac[j])).sin());
        let w = (1.0 - xyz.iter().map(|x| x * x).sum::<f64>()).sqrt();
        let exact = [w as f32, xyz[0] as f32, xyz[1] as f32, xyz[2] as f32];
        let room = RotationRoom::new(exact, d, v, k, budget).unwrap();
        // In LSBs from the decode (FastSinR is not quite sin): asin(x)/k per component.
        for j in 0..3 {
            let want =
                ((f64::from(exact[j + 1])).asin() - f64::from(d[j + 1]).asin()) / f64::from(k);
            assert!(
                (room.offset[j] - want).abs() < 0.02,
                "{:?} {want}",
                room.offset
            );
            assert!((want - frac[j]).abs() < 0.3, "{want}");
        }
        let cube = room.cube();
        assert!(
            cube[0] > 2.0 && cube[0] == cube[1] && cube[1] == cube[2],
            "{cube:?}"
        );
        for h in [
            cube,
            room.split([CUBE_SHARE; 3]),
            room.split([0.9, 0.3, 0.3162]),
            room.split([0.1, 0.2, 0.9747]),
        ] {
            let r: [(i32, i32); 3] = core::array::from_fn(|j| room.range(v[j], j, h[j], 1.0));
            for pick in 0..8 {
                let c: [i32; 3] =
                    core::array::from_fn(|j| if pick >> j & 1 == 0 { r[j].0 } else { r[j].1 });
                let e = rotation_error_deg(decode_rotation(k, c, false), exact);
                assert!(e <= budget * 1.01, "{h:?} {c:?}: {e}");
            }
            for j in 0..3 {
                assert_eq!(room.range(v[j], j, h[j], 0.0), (v[j], v[j]));
            }
        }
        for u in [[0.9, 0.3, 0.3162], [0.1, 0.2, 0.9747]] {
            let h = room.split(u);
            for (j, &hj) in h.iter().enumerate() {
                let est = room.share(j, u[j]);
                assert!(
                    hj <= est * (1.0 + 1e-12) && est <= 2.0 * hj,
                    "{u:?} {j}: {est} {hj}"
                );
            }
        }
        let h = room.split([0.9, 0.3, 0.3162]);
        assert!(h[0] > 2.0 * h[1] && h[0] > 2.0 * h[2], "{h:?}");
        // A slice holds the cube's side through any point of the cube (the cube is inside the
        // room), and through the key's own integers it is wider (the other two use almost none
        // of the room); the ends of every slice stay within the budget.
        let corner: [i32; 3] = core::array::from_fn(|j| room.range(v[j], j, cube[j], 1.0).1);
        for (at, wider) in [(v, true), (corner, false)] {
            for j in 0..3 {
                let (lo, hi) = room.slice(v, at, j);
                let side = room.range(v[j], j, cube[j], 1.0);
                assert!(lo <= at[j] && at[j] <= hi, "{at:?} {j}: {lo}..{hi}");
                assert!(
                    lo <= side.0 && side.1 <= hi,
                    "{at:?} {j}: {lo}..{hi} {side:?}"
                );
                if wider {
                    assert!(hi - lo > side.1 - side.0 + 2, "{j}: {lo}..{hi} {side:?}");
                }
                for x in [lo, hi] {
                    let mut c = at;
                    c[j] = x;
                    let e = rotation_error_deg(decode_rotation(k, c, false), exact);
                    assert!(e <= budget * 1.01, "{at:?} {j} {c:?}: {e}");
                }
            }
        }
        // No room near 180°, nor when the key's own error uses the budget.
        let half = decode_rotation(k, [ROT_HALF, 0, 0], false);
        assert!(RotationRoom::new(half, half, [ROT_HALF, 0, 0], k, 1.0).is_none());
        let e = rotation_error_deg(d, exact);
        assert!(RotationRoom::new(exact, d, v, k, e * 0.99).is_none());
        assert!(RotationRoom::new(exact, d, v, k, e * 1.2).is_some());
    }

    /// 90° in integers at rotDiv 4000 (the first component alone: w = 0).
    const ROT_HALF: i32 = 4000;

    /// One component whose noise the cube's range cannot absorb but a larger share can, and two
    /// that stay flat with almost no room: the split gives the first nearly all of it.
    #[test]
    fn the_room_goes_where_it_saves_bits() {
        // Noise of ±5 around a ramp: 2 bits within a range of 5, 4 bits without.
        let noisy: Vec<i32> = (0..40)
            .map(|i| i + if i % 2 == 0 { 5 } else { -5 })
            .collect();
        let width = |j: usize, u: f64| -> u8 {
            let h = (u * 8.0) as i32; // A full share gives ±8, the cube's ±4.
            let mut out = Vec::new();
            if j == 0 {
                let lo: Vec<i32> = noisy.iter().map(|v| v - h).collect();
                let hi: Vec<i32> = noisy.iter().map(|v| v + h).collect();
                solve_path(&lo, &hi, &noisy, &mut out)
            } else {
                let flat = vec![0; 40];
                solve_path(&flat, &flat, &flat, &mut out)
            }
        };
        let u = split_room(width).expect("a split pays");
        assert!((u.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-9);
        assert!(width(0, u[0]) < width(0, CUBE_SHARE), "{u:?}");
        // Nothing to gain: no split.
        assert_eq!(split_room(|_, _| 3), None);
    }
}
