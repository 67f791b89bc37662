//! Decoded keys made fit for glTF: unit quaternions, one hemisphere, finite values.

use crate::ExportError;
use retro_anim::animation::Channel;
use retro_anim::{Quat, IDENTITY};

/// Keys this close to unit length are kept bit for bit: decoded keys are unit within f32
/// rounding, the validator allows far more, and an import gives them back exactly.
pub(super) const UNIT_TOLERANCE: f64 = 1e-6;

/// `Some(unit quaternion)` (the key itself when already unit within [`UNIT_TOLERANCE`]), or
/// `None` when the norm is zero (no direction to keep).
pub(super) fn normalize(q: Quat) -> Option<Quat> {
    let n = q.iter().map(|c| f64::from(*c).powi(2)).sum::<f64>().sqrt();
    if n < 1e-12 {
        return None;
    }
    if (n - 1.0).abs() <= UNIT_TOLERANCE {
        return Some(q);
    }
    Some(q.map(|c| (f64::from(c) / n) as f32))
}

/// Flips each key into the hemisphere of the key before it (dot ≥ 0), so viewers that blend
/// component-wise (Blender's fcurves) or nlerp do not spin the long way (ECOSYSTEM §3.3).
pub fn enforce_continuity(keys: &mut [Quat]) {
    for i in 1..keys.len() {
        let (a, b) = (keys[i - 1], keys[i]);
        let dot: f32 = (0..4).map(|k| a[k] * b[k]).sum();
        if dot < 0.0 {
            keys[i] = b.map(|c| -c);
        }
    }
}

/// What [`sanitize`] changed.
#[derive(Default)]
pub(super) struct Fixes {
    /// Keys scaled to unit length (off by more than [`UNIT_TOLERANCE`]).
    pub(super) renormalized: usize,
    /// Zero-length keys, replaced by the identity.
    pub(super) zero: usize,
}

/// The channel with unit rotation keys (glTF requires them, and the engine's slerp of a
/// non-unit key is not a rotation); NaN or infinite keys are an error.
pub(super) fn sanitize(c: &Channel, name: &str, fixes: &mut Fixes) -> Result<Channel, ExportError> {
    let bad = |key: usize, what: &'static str| ExportError::NonFiniteKey {
        animation: name.to_string(),
        bone_id: c.bone_id,
        key,
        what,
    };
    if let Some(k) = c
        .rotations
        .iter()
        .position(|q| q.iter().any(|x| !x.is_finite()))
    {
        return Err(bad(k, "rotation"));
    }
    if let Some(t) = &c.translations {
        if let Some(k) = t.iter().position(|v| v.iter().any(|x| !x.is_finite())) {
            return Err(bad(k, "translation"));
        }
    }
    if let Some(t) = &c.scales {
        if let Some(k) = t.iter().position(|v| v.iter().any(|x| !x.is_finite())) {
            return Err(bad(k, "scale"));
        }
    }
    let mut out = c.clone();
    for q in &mut out.rotations {
        match normalize(*q) {
            Some(u) => {
                if u != *q {
                    fixes.renormalized += 1;
                }
                *q = u;
            }
            None => {
                fixes.zero += 1;
                *q = IDENTITY;
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuity_flips_into_the_previous_hemisphere() {
        let mut k = vec![
            [1.0, 0.0, 0.0, 0.0],
            [-0.9, 0.0, 0.0, -0.43589],
            [0.8, 0.0, 0.0, 0.6],
        ];
        enforce_continuity(&mut k);
        assert_eq!(k[1], [0.9, 0.0, 0.0, 0.43589]);
        assert_eq!(k[2], [0.8, 0.0, 0.0, 0.6]);
    }

    #[test]
    fn normalize_handles_zero_and_scales() {
        assert_eq!(normalize([0.0; 4]), None);
        assert_eq!(normalize([2.0, 0.0, 0.0, 0.0]), Some([1.0, 0.0, 0.0, 0.0]));
        // Unit within f32 rounding: kept bit for bit.
        let q = [0.117_178_41, 0.667_317_3, -0.725_640_4, 0.120_012_21];
        assert_eq!(normalize(q), Some(q));
    }
}
