//! ANIM conversion (spec §9.1, §9.2, §9.5): channels renumbered and put in the target game's
//! order, its descriptors and header written, the stored keys carried over as they are.

use super::{BoneMap, ConvertOptions, Converted};
use crate::anim::v0::encode::layout_v0;
use crate::anim::v2::encode::build::{build_v2, ChannelInts, Header};
use crate::anim::v2::encode::quantise::QRot;
use crate::anim::{Anim, AnimV0, AnimV2, DecodeMode};
use crate::animation::Channel;
use crate::error::{Error, Result};
use crate::game::Game;
use crate::math::IDENTITY;
use std::collections::BTreeMap;

/// Rewrites `anim` for `map.to` through the skeleton's bone map.
///
/// - Channels are renumbered; a channel for a bone the skeleton lacks is left out (noted). An
///   Echoes channel is bone i by its place, as the engine poses it, whatever id it stores.
/// - Echoes: channel i animates bone i, so bones without data get empty channels; Metroid
///   Prime: channels in id order, each with a rotation (the identity where Echoes had none).
/// - The target's root (MP1 bone 3, Echoes bone 0) always has a channel with rotation and
///   translation, as the engine reads both for root motion (zero translation added if needed).
/// - Version 2 keeps every stored integer, the divisor, the multipliers, the frame bitmap, the
///   duration and the loop flag, so the target decodes the same values; widths are re-derived
///   (never wider than needed). Version 0 keeps every float and both time words.
/// - Converting to Metroid Prime, Echoes scale keys of exactly 1 go; other scale refuses the
///   file unless [`ConvertOptions::drop_scale`]. An MP1 EVNT id cannot go to Echoes (noted).
pub fn convert_anim(anim: &Anim, map: &BoneMap, opts: &ConvertOptions) -> Result<Converted<Anim>> {
    if anim.game() != map.from {
        return Err(Error::InvalidInput(format!(
            "the animation is a {} file, the skeleton a {} one",
            anim.game().title(),
            map.from.title()
        )));
    }
    let decoded = anim.decode(DecodeMode::Engine)?;
    let k = decoded.frames.len();
    let v2 = matches!(anim, Anim::V2(_));
    let mut notes = Vec::new();
    let mut channels: BTreeMap<u32, Channel> = BTreeMap::new();
    for (i, c) in decoded.channels.iter().enumerate() {
        // Echoes poses channel i as bone i whatever id it stores (spec §9.1, §9.3).
        let bone = match map.from {
            Game::Mp1 => c.bone_id,
            Game::Mp2 => i as u32,
        };
        if bone != c.bone_id {
            notes.push(format!(
                "channel {i} stores bone id {}; Echoes poses it as bone {i}, and so it is converted",
                c.bone_id
            ));
        }
        let Some(id) = map.target_of(bone) else {
            notes.push(format!(
                "the channel of bone {bone} left out: the skeleton has no such bone"
            ));
            continue;
        };
        let mut c = c.clone();
        c.bone_id = id;
        if map.to == Game::Mp1 {
            if !drop_scale(&mut c, map, opts, &mut notes)? {
                continue;
            }
            if c.rotation_ints.is_none() && v2 {
                c.rotation_ints = Some(vec![[0; 4]; k]);
            }
        }
        if channels.contains_key(&id) {
            // Ids should be unique (spec §14.2); the pose reads the first, as `Rig` does.
            notes.push(format!(
                "a second channel of bone {bone} left out: posing reads the first"
            ));
            continue;
        }
        channels.insert(id, c);
    }
    let root = map.to.root_bone();
    let rc = channels.entry(root).or_insert_with(|| Channel {
        bone_id: root,
        rotations: vec![IDENTITY; k],
        rotation_ints: v2.then(|| vec![[0; 4]; k]),
        ..Channel::default()
    });
    if v2 && rc.rotation_ints.is_none() {
        rc.rotation_ints = Some(vec![[0; 4]; k]);
    }
    if rc.translations.is_none() {
        rc.translations = Some(vec![[0.0; 3]; k]);
        rc.translation_ints = v2.then(|| vec![[0; 3]; k]);
        notes.push(format!(
            "root bone {root} had no translation; added a zero one (the engine reads it for root motion)"
        ));
    }
    if map.to == Game::Mp2 {
        // Channel i is bone i: fill the ids without data with empty channels.
        let last = channels.keys().next_back().copied().unwrap_or(0);
        for id in 0..=last {
            channels.entry(id).or_insert_with(|| Channel {
                bone_id: id,
                // Version 2 writes no block for it; version 0 stores the identity.
                rotations: if v2 { Vec::new() } else { vec![IDENTITY; k] },
                ..Channel::default()
            });
        }
    }
    if map.from == Game::Mp1 && decoded.evnt_id != 0 && decoded.evnt_id != u32::MAX {
        notes.push(format!(
            "EVNT {:08X} left out: Echoes keeps an animation's events in the ANCS",
            decoded.evnt_id
        ));
    }
    let channels: Vec<Channel> = channels.into_values().collect();
    let value = match anim {
        Anim::V2(a) => Anim::V2(convert_v2(a, &channels, map.to, opts)?),
        Anim::V0(a) => Anim::V0(convert_v0(a, &channels, map.to, opts)),
    };
    Ok(Converted { value, notes })
}

/// Takes scale out of a channel bound for Metroid Prime; false when nothing is left of it.
fn drop_scale(
    c: &mut Channel,
    map: &BoneMap,
    opts: &ConvertOptions,
    notes: &mut Vec<String>,
) -> Result<bool> {
    let source = map.source_of(c.bone_id).unwrap_or(c.bone_id);
    if let Some((key, s)) = c
        .scales
        .iter()
        .flatten()
        .enumerate()
        .find(|(_, s)| **s != [1.0; 3])
    {
        let what = format!(
            "bone {source} is scaled ({}, {}, {} at key {key}) and Metroid Prime has no scale",
            s[0], s[1], s[2]
        );
        if !opts.drop_scale {
            return Err(Error::InvalidInput(format!(
                "{what}; leave it out with drop_scale (--drop-scale)"
            )));
        }
        notes.push(format!("{what}: left out"));
    }
    let had_motion = c.rotation_ints.is_some() || c.translations.is_some();
    // A version 0 channel has no ints; an identity rotation at every key does nothing either.
    let rotated_v0 = c.rotation_ints.is_none() && c.rotations.iter().any(|q| *q != IDENTITY);
    c.scales = None;
    c.scale_ints = None;
    Ok(had_motion || rotated_v0 || c.bone_id == Game::Mp1.root_bone())
}

fn ints3(v: &[[i16; 3]]) -> Vec<[i32; 3]> {
    v.iter().map(|x| x.map(i32::from)).collect()
}

fn convert_v2(a: &AnimV2, channels: &[Channel], to: Game, opts: &ConvertOptions) -> Result<AnimV2> {
    let ints: Vec<ChannelInts> = channels
        .iter()
        .map(|c| ChannelInts {
            bone_id: c.bone_id,
            rot: c.rotation_ints.as_ref().map(|r| {
                r.iter()
                    .map(|q| QRot {
                        v: [q[0], q[1], q[2]].map(i32::from),
                        neg: q[3] != 0,
                    })
                    .collect()
            }),
            trans: c.translation_ints.as_deref().map(ints3),
            scale: c.scale_ints.as_deref().map(ints3),
        })
        .collect();
    let frames = a.keyed_frames();
    let mut out = build_v2(
        &frames,
        &ints,
        Header {
            game: to,
            interval: a.interval,
            rot_div: a.rotation_divisor,
            mult: a.translation_multiplier,
            scale_mult: a.scale_multiplier,
            looping: a.looping != 0,
            evnt_id: opts.evnt_id,
            min_bits: 0,
        },
    )?;
    // The time mapping reads these as stored (spec §4.3); the bitstream does not depend on them.
    out.duration = a.duration;
    out.looping = a.looping;
    out.bitmap_bit_count = a.bitmap_bit_count;
    out.key_bitmap = a.key_bitmap.clone();
    out.scratch_size = u32::try_from(out.standard_scratch_size())
        .map_err(|_| Error::InvalidInput("the animation is too large for version 2".into()))?;
    Ok(out)
}

fn convert_v0(a: &AnimV0, channels: &[Channel], to: Game, opts: &ConvertOptions) -> AnimV0 {
    layout_v0(
        to,
        channels,
        a.key_count as usize,
        a.duration,
        a.interval,
        opts.evnt_id,
    )
}
