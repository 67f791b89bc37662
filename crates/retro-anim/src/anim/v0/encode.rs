//! The version 0 encoder: float keys stored as they are (spec §3.1; MP2 §9.2).

use crate::anim::v0::AnimV0;
use crate::anim::v2::encode::prepare::{continuous_hemispheres, prepare};
use crate::anim::v2::encode::{finish, Encoded, VectorNorm};
use crate::anim::{Anim, CharAnimTime};
use crate::animation::{Animation, Channel};
use crate::cinf::Cinf;
use crate::error::{Error, Result};
use crate::game::Game;
use crate::sample::{sample, Interpolation};

/// Encodes a version 0 file of the input's game. MP1 (spec §3.1): a 100-entry bone map, the
/// translation map indexed by channel, channel-major keys, EVNT 0 for none. MP2 (§9.2): the
/// canonical maps both engine readers agree on (bone i → channel i, every channel rotated,
/// translation and scale tracks counting up in channel order, 0xFF for none), frame-major
/// scale keys, no EVNT id. Keys must sit on every frame 0..K; other inputs are resampled at
/// every frame slot with the engine's interpolation.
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
            continuous_hemispheres(&mut c.rotations);
            if c.translations.is_some() {
                c.translations = Some(
                    samples
                        .iter()
                        .map(|s| s[ci].translation.unwrap_or([0.0; 3]))
                        .collect(),
                );
            }
            if c.scales.is_some() {
                c.scales = Some(
                    samples
                        .iter()
                        .map(|s| s[ci].scale.unwrap_or([1.0; 3]))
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
    let v0 = layout_v0(
        a.game,
        &a.channels,
        k,
        // Keys cover 0..K−1; the engine blends the last key back to key 0 after that.
        CharAnimTime::from_seconds((k - 1) as f32 * a.interval),
        CharAnimTime::from_seconds(a.interval),
        a.evnt_id,
    );
    finish(&a, Anim::V0(v0), notes, skeleton, VectorNorm::Euclidean)
}

/// Lays out `k` keys of `channels` as a version 0 file of `game` in the canonical form
/// [`encode_v0`] describes (channel order kept; MP2 needs channel i to animate bone i).
pub(crate) fn layout_v0(
    game: Game,
    channels: &[Channel],
    k: usize,
    duration: CharAnimTime,
    interval: CharAnimTime,
    evnt_id: u32,
) -> AnimV0 {
    let mut bone_map = vec![0xFFu8; 100];
    let mut translation_map = Vec::with_capacity(channels.len());
    let mut scale_map = Vec::with_capacity(channels.len());
    let mut rotation_keys = Vec::with_capacity(channels.len() * k);
    let mut translation_keys = Vec::new();
    let mut scaled: Vec<&[crate::math::Vec3]> = Vec::new();
    let mut translated = 0u8;
    for (ci, c) in channels.iter().enumerate() {
        bone_map[c.bone_id as usize] = ci as u8;
        rotation_keys.extend_from_slice(&c.rotations);
        match &c.translations {
            Some(t) => {
                // Tracks count up in channel order (spec §9.2), whatever the key count.
                translation_map.push(translated);
                translated += 1;
                translation_keys.extend_from_slice(t);
            }
            None => translation_map.push(0xFF),
        }
        match &c.scales {
            Some(t) => {
                scale_map.push(scaled.len() as u8);
                scaled.push(t);
            }
            None => scale_map.push(0xFF),
        }
    }
    let mp2 = game == Game::Mp2;
    // MP2 scale keys are frame-major: key f of track s at f·S + s.
    let scale_keys = (0..k)
        .flat_map(|f| scaled.iter().map(move |t| t[f]))
        .collect();
    let evnt_id = if mp2 || evnt_id == 0xFFFF_FFFF {
        0
    } else {
        evnt_id
    };
    AnimV0 {
        game,
        rotation_map: mp2.then(|| (0..channels.len() as u8).collect()),
        scale_map: mp2.then_some(scale_map),
        scale_keys: if mp2 { scale_keys } else { Vec::new() },
        duration,
        interval,
        key_count: k as u32,
        root_bone_id: game.root_bone(),
        bone_map,
        translation_map,
        rotation_keys,
        translation_keys,
        evnt_id,
        trailing: Vec::new(),
    }
}
