//! Sampling an animation at any time, the way the engine computes it: the time → key mapping
//! of version 2 (spec §4.3) and version 0 (§3.2), then `CAnimMathUtils::Slerp` and the fused
//! translation blend (§4.7).

use crate::animation::Animation;
use crate::math::{lerp_engine, slerp_engine, Quat, Vec3};

/// How rotations between two stored keys are blended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// The engine's slerp, which never takes the short arc: keys in opposite hemispheres blend
    /// the long way round, as on the console.
    #[default]
    Engine,
    /// Flip the second key when the two are in opposite hemispheres, so the blend takes the
    /// short arc (what zeus, Blender and most viewers do).
    Smooth,
}

/// Which two stored keys bracket a time, and the blend factor between them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyPair {
    /// The earlier key's index.
    pub prior: usize,
    /// The later key's index.
    pub next: usize,
    /// Blend factor in 0..=1 (version 0: the weight after the engine's snapping rules).
    pub t: f32,
}

/// One channel's value at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChannelSample {
    /// Bone id.
    pub bone_id: u32,
    /// Local rotation (w, x, y, z).
    pub rotation: Quat,
    /// Local translation, if the channel has one.
    pub translation: Option<Vec3>,
    /// Local scale, if the channel has one (MP2).
    pub scale: Option<Vec3>,
}

/// Version 2 (spec §4.3, `CFBFullBodyAspectsForStream`): walk the keyed frames from the start
/// while the time lies beyond the next keyed frame.
fn locate_v2(anim: &Animation, ts: f32) -> KeyPair {
    let frames = &anim.frames;
    if frames.len() < 2 {
        return KeyPair {
            prior: 0,
            next: 0,
            t: 0.0,
        };
    }
    let interval = anim.interval;
    let last_frame = anim.last_frame();
    let mut prior_key = 0usize;
    // The engine's scan for the next set bit has no upper bound; ours stops at the last key.
    while prior_key + 2 < frames.len() {
        let next = frames[prior_key + 1];
        if ts > next as f32 * interval && next < last_frame {
            prior_key += 1;
        } else {
            break;
        }
    }
    let prior = frames[prior_key];
    let next = frames[prior_key + 1];
    let t = ((ts / interval - prior as f32) / (next.wrapping_sub(prior)) as f32).min(1.0);
    KeyPair {
        prior: prior_key,
        next: prior_key + 1,
        t,
    }
}

/// Version 0 (spec §3.2, `GetSegStatementSet`) with one documented change: the engine takes the
/// interval's reciprocal with the hardware estimate `fres` (≈12 bits); we use the exact
/// `1 / interval`, as the shared vectors do.
fn locate_v0(anim: &Animation, ts: f32) -> KeyPair {
    let k = anim.frames.len();
    if k == 0 {
        return KeyPair {
            prior: 0,
            next: 0,
            t: 0.0,
        };
    }
    let r = 1.0f32 / anim.interval;
    // The engine would read past the keys for times beyond the last; clamp instead.
    let frame = ((ts * r) as u32 as usize).min(k - 1);
    let mut rem = ts - anim.interval * frame as f32;
    if rem.abs() < 1e-5f32 {
        rem = 0.0;
    }
    let w = (rem * r).clamp(0.0, 1.0);
    // Past the last key the engine blends back to key 0.
    let next = if frame == k - 1 { 0 } else { frame + 1 };
    KeyPair {
        prior: frame,
        next,
        t: w,
    }
}

/// The bracketing keys and blend factor at `ts` seconds.
pub fn locate(anim: &Animation, ts: f32) -> KeyPair {
    if anim.format_version == 0 {
        locate_v0(anim, ts)
    } else {
        locate_v2(anim, ts)
    }
}

fn blend_rotation(a: Quat, b: Quat, t: f32, mode: Interpolation) -> Quat {
    let b = match mode {
        Interpolation::Engine => b,
        Interpolation::Smooth => {
            let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
            if dot < 0.0 {
                [-b[0], -b[1], -b[2], -b[3]]
            } else {
                b
            }
        }
    };
    slerp_engine(a, b, t)
}

/// Samples every channel at `ts` seconds.
pub fn sample(anim: &Animation, ts: f32, mode: Interpolation) -> Vec<ChannelSample> {
    let kp = locate(anim, ts);
    anim.channels
        .iter()
        .map(|c| sample_channel(anim.format_version, c, kp, mode))
        .collect()
}

/// Samples one channel with a precomputed key pair.
pub fn sample_channel(
    format_version: u32,
    c: &crate::animation::Channel,
    kp: KeyPair,
    mode: Interpolation,
) -> ChannelSample {
    let rot = |i: usize| c.rotations.get(i).copied().unwrap_or(crate::math::IDENTITY);
    let vec = |keys: &Option<Vec<Vec3>>, i: usize, default: f32| {
        keys.as_ref()
            .map(|t| t.get(i).copied().unwrap_or([default; 3]))
    };
    // Translation and scale blend alike (spec §9.1); a missing scale key reads as 1.
    let blend_vec = |keys: &Option<Vec<Vec3>>, default: f32, key: Option<usize>| match key {
        Some(k) => vec(keys, k, default),
        None => vec(keys, kp.prior, default)
            .zip(vec(keys, kp.next, default))
            .map(|(a, b)| lerp_engine(a, b, kp.t)),
    };
    // Version 0 snaps to a key near either end before blending.
    let snapped = if format_version != 0 {
        None
    } else if 1.0 - kp.t < 1e-4f32 {
        Some(kp.next)
    } else if kp.t < 1e-4f32 {
        Some(kp.prior)
    } else {
        None
    };
    let rotation = match snapped {
        Some(k) => rot(k),
        None => blend_rotation(rot(kp.prior), rot(kp.next), kp.t, mode),
    };
    ChannelSample {
        bone_id: c.bone_id,
        rotation,
        translation: blend_vec(&c.translations, 0.0, snapped),
        scale: blend_vec(&c.scales, 1.0, snapped),
    }
}

/// The time of each stored key (frame index × interval).
pub fn key_times(anim: &Animation) -> Vec<f32> {
    anim.frames
        .iter()
        .map(|&f| f as f32 * anim.interval)
        .collect()
}
