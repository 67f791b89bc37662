//! The GameCube engine's float routines, reproduced operation for operation (spec §5).
//!
//! Every `*` and `+` below is an f32 operation (one rounding each) and every `mul_add` is one
//! fused multiply-add, exactly as the PowerPC code computes them.

/// A quaternion stored w first, the way ANIM files store it.
pub type Quat = [f32; 4];
/// A translation or position.
pub type Vec3 = [f32; 3];

/// The identity rotation.
pub const IDENTITY: Quat = [1.0, 0.0, 0.0, 0.0];

/// A computation whose `f32::mul_add`s should use the CPU's fused multiply-add instructions
/// (see [`run_fma`]). Mark `run` `#[inline(always)]`, and everything it calls that matters:
/// only code inlined into the feature-enabled entry point is compiled with the feature.
pub trait FmaKernel {
    /// What the computation returns.
    type Output;
    /// The computation.
    fn run(self) -> Self::Output;
}

struct Dispatch<K>(K);

impl<K: FmaKernel> pulp::WithSimd for Dispatch<K> {
    type Output = K::Output;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) -> K::Output {
        self.0.run()
    }
}

/// Runs `k` with the CPU's fused multiply-add instructions enabled when it has them (runtime
/// detection): every `f32::mul_add` inlined into `k` then compiles to the hardware instruction
/// instead of a call to the exact software `fmaf`. Both round once, so the results are
/// bit-identical either way; only the speed differs. The detection and the call into the
/// feature-enabled code are `pulp`'s (a safe interface), so this crate keeps
/// `forbid(unsafe_code)`.
#[inline]
pub fn run_fma<K: FmaKernel>(k: K) -> K::Output {
    pulp::Arch::new().dispatch(Dispatch(k))
}

/// [`run_fma`] for a closure: the closure's own body gets the feature only when the compiler
/// inlines it, so hot loops should use a [`FmaKernel`] instead.
#[inline]
pub fn with_fma<R>(f: impl FnOnce() -> R) -> R {
    pulp::Arch::new().dispatch(f)
}

const PI_F: f32 = core::f32::consts::PI;
const TWO_PI_F: f32 = 6.283_185_5;
const INV_TWO_PI_F: f32 = 0.159_154_94;

/// FastSinR (spec §5.1): range reduction, then a 7th-order polynomial.
#[inline(always)]
pub fn fast_sin_r(mut x: f32) -> f32 {
    if f64::from(x.abs()) > f64::from(PI_F) {
        // `as` saturates and maps NaN to 0, so odd inputs cannot panic.
        let n = (x * INV_TWO_PI_F) as i32;
        x = (-(n as f32)).mul_add(TWO_PI_F, x);
        if x > PI_F {
            x -= TWO_PI_F;
        } else if x < -PI_F {
            x += TWO_PI_F;
        }
    }
    const C1: f32 = f32::from_bits(0x3F7F_F347);
    const C2: f32 = f32::from_bits(0xBE2A_34AE);
    const C3: f32 = f32::from_bits(0x3C04_7FCA);
    const C4: f32 = f32::from_bits(0xB920_6873);
    let x2 = x * x;
    let mut acc = x * C1;
    let mut p = x * x2;
    acc = p.mul_add(C2, acc);
    p *= x2;
    acc = p.mul_add(C3, acc);
    p *= x2;
    p.mul_add(C4, acc)
}

/// FastArcCosR (spec §5.2): exact acos near ±1, a polynomial elsewhere.
#[inline(always)]
pub fn fast_arc_cos_r(x: f32) -> f32 {
    if x.abs() > 0.925 {
        return f64::from(x).acos() as f32;
    }
    const A1: f32 = f32::from_bits(0x3FC9_0FDB);
    const A2: f32 = f32::from_bits(0xBF7F_8BD1);
    const A3: f32 = f32::from_bits(0xBE52_CE8C);
    const A4: f32 = f32::from_bits(0x3DE9_FE20);
    const A5: f32 = f32::from_bits(0xBE98_0D88);
    let x2 = x * x;
    let mut acc = x.mul_add(A2, A1);
    let mut p = x * x2;
    acc = p.mul_add(A3, acc);
    p *= x2;
    acc = p.mul_add(A4, acc);
    p *= x2;
    p.mul_add(A5, acc)
}

/// SqrtF (spec §5.3): the engine refines `frsqrte` to the correctly rounded result.
#[inline(always)]
pub fn sqrt_f(x: f32) -> f32 {
    if x == 0.0 {
        0.0
    } else {
        x.sqrt()
    }
}

/// InvSqrtF (spec §5.3): `1 / sqrt(x)` formed in double and rounded once.
#[inline(always)]
pub fn inv_sqrt_f(x: f32) -> f32 {
    (1.0_f64 / f64::from(x).sqrt()) as f32
}

/// `CAnimMathUtils::Slerp` (spec §5.4), the blend the pose path uses. It never takes the short
/// arc: keys in opposite hemispheres blend the long way round, as on the console.
#[inline]
pub fn slerp_engine(a: Quat, b: Quat, t: f32) -> Quat {
    if t <= f32::from_bits(0x3727_C5AC) {
        return a;
    }
    if t >= f32::from_bits(0x3F7F_FF58) {
        return b;
    }
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    let d = aw.mul_add(bw, az.mul_add(bz, ax.mul_add(bx, ay * by)));
    if d >= 1.0 {
        return a;
    }
    let (w, x, y, z);
    if d > f32::from_bits(0x3F73_3333) {
        x = ax + t * (bx - ax);
        y = ay + t * (by - ay);
        z = az + t * (bz - az);
        w = t.mul_add(bw - aw, aw);
    } else {
        let th = fast_arc_cos_r(d);
        let sa = fast_sin_r(th * (1.0 - t));
        let sb = fast_sin_r(th * t);
        x = sa * ax + sb * bx;
        y = sa * ay + sb * by;
        z = sa * az + sb * bz;
        w = sa.mul_add(aw, sb * bw);
    }
    let n = w.mul_add(w, z.mul_add(z, x.mul_add(x, y * y)));
    let s = inv_sqrt_f(n);
    [w * s, x * s, y * s, z * s]
}

/// The engine's translation blend: `a·(1−t) + b·t` with one fused multiply-add per component.
#[inline(always)]
pub fn lerp_engine(a: Vec3, b: Vec3, t: f32) -> Vec3 {
    let u = 1.0 - t;
    [
        a[0].mul_add(u, b[0] * t),
        a[1].mul_add(u, b[1] * t),
        a[2].mul_add(u, b[2] * t),
    ]
}

/// Hamilton product `a·b` of two w-first quaternions.
pub fn quat_mul(a: Quat, b: Quat) -> Quat {
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]
}

/// Rotates `v` by the (unit) quaternion `q`.
pub fn quat_rotate(q: Quat, v: Vec3) -> Vec3 {
    let [w, x, y, z] = q;
    // t = 2 (q.xyz × v); v' = v + w t + q.xyz × t
    let tx = 2.0 * (y * v[2] - z * v[1]);
    let ty = 2.0 * (z * v[0] - x * v[2]);
    let tz = 2.0 * (x * v[1] - y * v[0]);
    [
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    ]
}

/// Conjugate of a quaternion.
pub fn quat_conj(q: Quat) -> Quat {
    [q[0], -q[1], -q[2], -q[3]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_sin_matches_spec_example() {
        // Spec §4.10: integer 10922 at rotDiv 32767 decodes to 0x3EFFF822 through FastSinR.
        let k = core::f32::consts::FRAC_PI_2 / 32767.0;
        assert_eq!(fast_sin_r(k * 10922.0).to_bits(), 0x3EFF_F822);
        assert_eq!(fast_sin_r(k * 3641.0).to_bits(), 0x3E31_CB50);
        assert_eq!(fast_sin_r(0.0), 0.0);
    }

    #[test]
    fn fast_sin_reduces_large_inputs() {
        for &x in &[4.0f32, -4.0, 10.0, -100.0, 1000.0] {
            assert!((fast_sin_r(x) - x.sin()).abs() < 1e-3, "{x}");
        }
        // Non-finite inputs give some value, never a panic.
        let _ = fast_sin_r(f32::NAN);
        let _ = fast_sin_r(f32::INFINITY);
    }

    #[test]
    fn slerp_spec_example() {
        let a = [
            f32::from_bits(0x3F7C_1C9B),
            0.0,
            0.0,
            f32::from_bits(0x3E31_CB50),
        ];
        let b = [
            f32::from_bits(0x3F5D_B61D),
            0.0,
            0.0,
            f32::from_bits(0x3EFF_F822),
        ];
        let r = slerp_engine(a, b, 0.25);
        assert_eq!(r[0].to_bits(), 0x3F77_4783);
        assert_eq!(r[3].to_bits(), 0x3E84_7F80);
    }
}

#[cfg(test)]
mod fma_tests {
    use super::*;

    struct Sines<'a>(&'a [f32]);

    impl FmaKernel for Sines<'_> {
        type Output = Vec<u32>;
        #[inline(always)]
        fn run(self) -> Vec<u32> {
            let mut out = Vec::with_capacity(self.0.len());
            for &x in self.0 {
                out.push(fast_sin_r(x).to_bits());
            }
            out
        }
    }

    #[test]
    fn hardware_and_software_fma_agree_bit_for_bit() {
        // Every rotation angle of rotDiv 32767 and some large arguments (range reduction).
        let k = core::f32::consts::FRAC_PI_2 / 32767.0;
        let xs: Vec<f32> = (-32768..=32767)
            .map(|v| k * v as f32)
            .chain((0..2000).map(|i| i as f32 * 0.37 - 370.0))
            .collect();
        let soft: Vec<u32> = xs.iter().map(|&x| fast_sin_r(x).to_bits()).collect();
        assert_eq!(run_fma(Sines(&xs)), soft);
        assert_eq!(with_fma(|| Sines(&xs).run()), soft);
    }
}
