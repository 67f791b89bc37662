//! The encoders' input, cleaned up: unit quaternions, continuous hemispheres, key 0 with w ≥ 0,
//! bone 3 present with a translation (spec §6, §14.2).

use crate::animation::{Animation, Channel};
use crate::error::{Error, Result};
use crate::math::Quat;
use crate::pose::ROOT_MOTION_BONE;

/// The last frame a version 2 bitmap may key: beyond this the bitmap alone (4 bits per 32 frames)
/// outgrows anything a clip needs (about 38 hours at 30 fps).
pub(crate) const MAX_FRAME: u32 = 1 << 22;

/// `a·b` in the order `verify` and the hemisphere rule use.
#[inline]
pub(crate) fn dot(a: Quat, b: Quat) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// Checks and normalises the input; `notes` collects what had to change.
pub(crate) fn prepare(input: &Animation, notes: &mut Vec<String>) -> Result<Animation> {
    if input.frames.is_empty() {
        return Err(Error::InvalidInput("the animation has no keys".into()));
    }
    if input.channels.is_empty() {
        return Err(Error::InvalidInput("the animation has no channels".into()));
    }
    if !(input.interval.is_finite() && input.interval > 0.0) {
        return Err(Error::InvalidInput(format!(
            "interval {} is not a positive number",
            input.interval
        )));
    }
    if input.frames.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::InvalidInput(
            "frames must be strictly increasing".into(),
        ));
    }
    if input.frames[0] != 0 {
        return Err(Error::InvalidInput(
            "the first key must be at frame 0".into(),
        ));
    }
    if let Some(&last) = input.frames.last().filter(|&&f| f > MAX_FRAME) {
        return Err(Error::InvalidInput(format!(
            "the last key is at frame {last}; version 2 encoding is limited to frame {MAX_FRAME}"
        )));
    }
    let k = input.frames.len();
    let mut seen = [false; 100];
    let mut a = input.clone();
    if k == 1 {
        // A still pose: version 2 needs a key after frame 0, so hold the pose for one frame.
        a.frames.push(1);
        a.duration = a.interval;
        for c in &mut a.channels {
            if let Some(&r) = c.rotations.first() {
                c.rotations.push(r);
            }
            if let Some(t) = c.translations.as_mut() {
                if let Some(&v) = t.first() {
                    t.push(v);
                }
            }
        }
        notes.push("a single key: held for one frame (version 2 needs a key after frame 0)".into());
    }
    let k = a.frames.len();
    for c in &mut a.channels {
        if c.bone_id >= 100 {
            return Err(Error::InvalidInput(format!(
                "bone id {} is not below 100",
                c.bone_id
            )));
        }
        if std::mem::replace(&mut seen[c.bone_id as usize], true) {
            return Err(Error::InvalidInput(format!(
                "bone {} has two channels",
                c.bone_id
            )));
        }
        if c.rotations.len() != k || c.translations.as_ref().is_some_and(|t| t.len() != k) {
            return Err(Error::InvalidInput(format!(
                "bone {} has {} rotation keys for {k} frames",
                c.bone_id,
                c.rotations.len()
            )));
        }
        let mut prev: Option<Quat> = None;
        for (i, q) in c.rotations.iter_mut().enumerate() {
            if q.iter().any(|v| !v.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "bone {} key {i}: rotation is not finite",
                    c.bone_id
                )));
            }
            let n = q
                .iter()
                .map(|&v| f64::from(v) * f64::from(v))
                .sum::<f64>()
                .sqrt();
            // Already unit to f32 precision: keep the stored floats exactly (version 0).
            let n = if (n - 1.0).abs() < 1e-6 { 1.0 } else { n };
            if n < 1e-6 {
                return Err(Error::InvalidInput(format!(
                    "bone {} key {i}: rotation has zero length",
                    c.bone_id
                )));
            }
            let mut u = q.map(|v| (f64::from(v) / n) as f32);
            // Key 0 has no sign bit (w ≥ 0); later keys follow the previous one's hemisphere.
            let flip = match prev {
                None => u[0] < 0.0,
                Some(p) => dot(p, u) < 0.0,
            };
            if flip {
                u = u.map(|v| -v);
            }
            *q = u;
            prev = Some(u);
        }
        if let Some(t) = &c.translations {
            if t.iter().flatten().any(|v| !v.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "bone {}: translation is not finite",
                    c.bone_id
                )));
            }
        }
        c.rotation_ints = None;
        c.translation_ints = None;
    }
    match a
        .channels
        .iter_mut()
        .find(|c| c.bone_id == ROOT_MOTION_BONE)
    {
        Some(c) if c.translations.is_none() => {
            c.translations = Some(vec![[0.0; 3]; k]);
            notes.push(
                "bone 3 had no translation; added a zero one (the engine reads it for root motion)"
                    .into(),
            );
        }
        Some(_) => {}
        None => {
            a.channels.push(Channel {
                scale_ints: None,
                scales: None,
                bone_id: ROOT_MOTION_BONE,
                rotations: vec![[1.0, 0.0, 0.0, 0.0]; k],
                translations: Some(vec![[0.0; 3]; k]),
                rotation_ints: None,
                translation_ints: None,
            });
            notes.push("added a still bone 3 channel (the engine reads it for root motion)".into());
        }
    }
    Ok(a)
}
