//! The encoders' input, cleaned up: unit quaternions, continuous hemispheres, key 0 with w ≥ 0,
//! the game's root bone present with a translation (MP1 bone 3, MP2 bone 0), and in MP2 one
//! channel per bone id in order (spec §6, §9.1, §14.2).

use crate::animation::{Animation, Channel};
use crate::error::{Error, Result};
use crate::game::Game;
use crate::math::{Quat, IDENTITY};

/// The last frame a version 2 bitmap may key: beyond this the bitmap alone (4 bits per 32 frames)
/// outgrows anything a clip needs (about 38 hours at 30 fps).
pub(crate) const MAX_FRAME: u32 = 1 << 22;

/// `a·b` in the order `verify` and the hemisphere rule use.
#[inline]
pub(crate) fn dot(a: Quat, b: Quat) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// `q` or `-q` (the same rotation): key 0 with w ≥ 0 (it has no sign bit), a later key in its
/// predecessor's hemisphere (the engine's slerps take no shortest path, spec §6).
fn follow_hemisphere(prev: Option<Quat>, q: Quat) -> Quat {
    let flip = match prev {
        None => q[0] < 0.0,
        Some(p) => dot(p, q) < 0.0,
    };
    if flip {
        q.map(|v| -v)
    } else {
        q
    }
}

/// Puts every key of a track in its predecessor's hemisphere (key 0 at w ≥ 0), e.g. after
/// resampling, which gives each sample its own sign.
pub(crate) fn continuous_hemispheres(rotations: &mut [Quat]) {
    let mut prev = None;
    for q in rotations {
        *q = follow_hemisphere(prev, *q);
        prev = Some(*q);
    }
}

/// Adds a key at `frame` (after the last) that repeats every channel's last key.
fn hold_last_key(a: &mut Animation, frame: u32) {
    a.frames.push(frame);
    for c in &mut a.channels {
        if let Some(&r) = c.rotations.last() {
            c.rotations.push(r);
        }
        for t in [c.translations.as_mut(), c.scales.as_mut()]
            .into_iter()
            .flatten()
        {
            if let Some(&v) = t.last() {
                t.push(v);
            }
        }
    }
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
            "the last key is at frame {last}; the encoder is limited to frame {MAX_FRAME}"
        )));
    }
    let mut seen = [false; 100];
    let mut a = input.clone();
    let last = a.frames[a.frames.len() - 1];
    // The engine plays a file to its last keyed slot (spec §4.3), so a duration past the last
    // key is kept by holding the last pose there.
    if input.duration.is_finite() && input.duration >= 0.0 {
        // The slot the engine ends at, in its f32 arithmetic (saturating when huge).
        let end = (0.5f32 + input.duration / input.interval) as u32;
        if end > MAX_FRAME {
            return Err(Error::InvalidInput(format!(
                "the duration ({} s) reaches frame {end}; the encoder is limited to frame {MAX_FRAME}",
                input.duration
            )));
        }
        if end > last {
            hold_last_key(&mut a, end);
            notes.push(format!(
                "the last key is held to the duration ({} s, frame {end})",
                input.duration
            ));
        } else if end < last {
            notes.push(format!(
                "the duration ({} s) ends before the last key (frame {last}); the file runs to its last key",
                input.duration
            ));
        }
    } else {
        notes.push(format!(
            "duration {} ignored; the file runs to its last key",
            input.duration
        ));
    }
    if a.frames.len() == 1 {
        // A still pose: version 2 needs a key after frame 0, so hold the pose for one frame.
        hold_last_key(&mut a, 1);
        a.duration = a.interval;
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
        for (what, n) in [
            ("rotation", Some(c.rotations.len())),
            ("translation", c.translations.as_ref().map(Vec::len)),
            ("scale", c.scales.as_ref().map(Vec::len)),
        ] {
            if let Some(n) = n.filter(|&n| n != k) {
                return Err(Error::InvalidInput(format!(
                    "bone {} has {n} {what} keys for {k} frames",
                    c.bone_id
                )));
            }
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
            let u = q.map(|v| (f64::from(v) / n) as f32);
            *q = follow_hemisphere(prev, u);
            prev = Some(*q);
        }
        for (what, t) in [("translation", &c.translations), ("scale", &c.scales)] {
            if t.iter().flatten().flatten().any(|v| !v.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "bone {}: {what} is not finite",
                    c.bone_id
                )));
            }
        }
        c.rotation_ints = None;
        c.translation_ints = None;
        c.scale_ints = None;
    }
    let root = a.game.root_bone();
    match a.game {
        Game::Mp1 => {
            let dropped = a
                .channels
                .iter_mut()
                .filter_map(|c| c.scales.take())
                .count();
            if dropped > 0 {
                notes.push("scale keys dropped: Metroid Prime ANIM files have no scale".into());
            }
        }
        Game::Mp2 => {
            for c in &mut a.channels {
                // A scale of exactly 1 everywhere is what the engine uses without a block.
                if c.scales
                    .as_ref()
                    .is_some_and(|s| s.iter().all(|v| *v == [1.0; 3]))
                {
                    c.scales = None;
                }
            }
        }
    }
    match a.channels.iter_mut().find(|c| c.bone_id == root) {
        Some(c) if c.translations.is_none() => {
            c.translations = Some(vec![[0.0; 3]; k]);
            notes.push(format!(
                "bone {root} had no translation; added a zero one (the engine reads it for root motion)"
            ));
        }
        Some(_) => {}
        None => {
            a.channels.push(Channel {
                bone_id: root,
                rotations: vec![IDENTITY; k],
                translations: Some(vec![[0.0; 3]; k]),
                ..Channel::default()
            });
            notes.push(format!(
                "added a still bone {root} channel (the engine reads it for root motion)"
            ));
        }
    }
    if a.game == Game::Mp2 {
        order_by_bone(&mut a, notes);
    }
    Ok(a)
}

/// MP2: channel i describes bone i (spec §9.1), so channels are sorted by id and every missing
/// id below the largest gets an empty channel (the identity, no translation, no scale).
fn order_by_bone(a: &mut Animation, notes: &mut Vec<String>) {
    let k = a.frames.len();
    a.channels.sort_by_key(|c| c.bone_id);
    let max = a.channels.last().map_or(0, |c| c.bone_id);
    let mut missing = Vec::new();
    let mut out = Vec::with_capacity(max as usize + 1);
    let mut given = std::mem::take(&mut a.channels).into_iter().peekable();
    for id in 0..=max {
        match given.next_if(|c| c.bone_id == id) {
            Some(c) => out.push(c),
            None => {
                missing.push(id.to_string());
                out.push(Channel {
                    bone_id: id,
                    rotations: vec![IDENTITY; k],
                    ..Channel::default()
                });
            }
        }
    }
    a.channels = out;
    if !missing.is_empty() {
        notes.push(format!(
            "empty channels for bones {} (in MP2, channel i describes bone i)",
            missing.join(", ")
        ));
    }
}
