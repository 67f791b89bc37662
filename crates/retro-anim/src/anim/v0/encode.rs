//! The version 0 encoder: float keys stored as they are (spec §3.1).

use crate::anim::v0::AnimV0;
use crate::anim::v2::encode::{finish, prepare::prepare, Encoded};
use crate::anim::{Anim, CharAnimTime};
use crate::animation::Animation;
use crate::cinf::Cinf;
use crate::error::{Error, Result};
use crate::pose::ROOT_MOTION_BONE;
use crate::sample::{sample, Interpolation};

/// Encodes a version 0 file (spec §3.1): a 100-entry bone map, the translation map indexed by
/// channel, channel-major keys, EVNT 0 for none. Keys must sit on every frame 0..K; other
/// inputs are resampled at every frame slot with the engine's interpolation.
pub fn encode_v0(input: &Animation, skeleton: Option<&Cinf>) -> Result<Encoded> {
    let mut notes = Vec::new();
    let mut a = prepare(input, &mut notes)?;
    let last = a.frames.last().copied().unwrap_or(0);
    if a.frames.len() as u64 != u64::from(last) + 1 {
        if last > 1 << 16 {
            return Err(Error::InvalidInput(format!(
                "{last} frames are too many to resample"
            )));
        }
        let frames: Vec<u32> = (0..=last).collect();
        let samples: Vec<Vec<_>> = frames
            .iter()
            .map(|&f| sample(&a, f as f32 * a.interval, Interpolation::Engine))
            .collect();
        for (ci, c) in a.channels.iter_mut().enumerate() {
            c.rotations = samples.iter().map(|s| s[ci].rotation).collect();
            if c.translations.is_some() {
                c.translations = Some(
                    samples
                        .iter()
                        .map(|s| s[ci].translation.unwrap_or([0.0; 3]))
                        .collect(),
                );
            }
        }
        a.frames = frames;
        notes.push(format!(
            "resampled at every frame slot (0..={last}): version 0 stores every frame"
        ));
    }
    let k = a.frames.len();
    let mut bone_map = vec![0xFFu8; 100];
    let mut translation_map = Vec::with_capacity(a.channels.len());
    let mut rotation_keys = Vec::with_capacity(a.channels.len() * k);
    let mut translation_keys = Vec::new();
    let mut t_index = 0u8;
    for (ci, c) in a.channels.iter().enumerate() {
        bone_map[c.bone_id as usize] = ci as u8;
        rotation_keys.extend_from_slice(&c.rotations);
        match &c.translations {
            Some(t) => {
                translation_map.push(t_index);
                t_index += 1;
                translation_keys.extend_from_slice(t);
            }
            None => translation_map.push(0xFF),
        }
    }
    let evnt_id = if a.evnt_id == 0xFFFF_FFFF {
        0
    } else {
        a.evnt_id
    };
    let v0 = AnimV0 {
        scale_map: None,
        game: crate::Game::Mp1,
        rotation_map: None,
        scale_keys: Vec::new(),
        // Keys cover 0..K−1; the engine blends the last key back to key 0 after that.
        duration: CharAnimTime::from_seconds((k - 1) as f32 * a.interval),
        interval: CharAnimTime::from_seconds(a.interval),
        key_count: k as u32,
        root_bone_id: ROOT_MOTION_BONE,
        bone_map,
        translation_map,
        rotation_keys,
        translation_keys,
        evnt_id,
        trailing: Vec::new(),
    };
    finish(&a, Anim::V0(v0), notes, skeleton)
}
