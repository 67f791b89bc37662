//! Root motion (spec §4.9): how the actor moves between two times.

use super::sample::{sample, Interpolation};
use crate::animation::Animation;
use crate::math::{quat_conj, quat_mul, quat_rotate, Quat, Vec3};

/// The root bone's rotation delta `R1·conj(R0)` and its translation delta in the new frame,
/// `conj(R1)·(P1 − P0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootMotion {
    /// Rotation delta (w, x, y, z).
    pub rotation: Quat,
    /// Translation delta.
    pub translation: Vec3,
}

/// Root motion between `t0` and `t1`, or `None` if the animation has no channel for its game's
/// root bone (MP1 bone 3, MP2 bone 0).
pub fn root_motion(
    anim: &Animation,
    t0: f32,
    t1: f32,
    interp: Interpolation,
) -> Option<RootMotion> {
    let root = anim.game.root_bone();
    let at = |t: f32| {
        sample(anim, t, interp)
            .into_iter()
            .find(|s| s.bone_id == root)
    };
    let (a, b) = (at(t0)?, at(t1)?);
    let p0 = a.translation.unwrap_or([0.0; 3]);
    let p1 = b.translation.unwrap_or([0.0; 3]);
    let dp = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]];
    Some(RootMotion {
        rotation: quat_mul(b.rotation, quat_conj(a.rotation)),
        translation: quat_rotate(quat_conj(b.rotation), dp),
    })
}
