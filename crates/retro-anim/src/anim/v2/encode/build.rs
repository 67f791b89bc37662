//! Assembling a version 2 file from the integers of the stored keys (spec §4.1–§4.5).

use super::quantise::QRot;
use crate::anim::v2::{AnimV2, ChannelDescriptor, Component, KeyBlock};
use crate::bits::{signed_width, BitWriter};
use crate::error::{Error, Result};
use crate::game::Game;

/// One channel's integers at the stored keys.
#[derive(Debug, Clone)]
pub(crate) struct ChannelInts {
    pub(crate) bone_id: u32,
    /// Rotation per stored key (MP2: `None` writes no rotation block, the identity).
    pub(crate) rot: Option<Vec<QRot>>,
    /// Translation per stored key, if the channel has one.
    pub(crate) trans: Option<Vec<[i32; 3]>>,
    /// Scale per stored key, if the channel has one (MP2).
    pub(crate) scale: Option<Vec<[i32; 3]>>,
}

impl ChannelInts {
    /// MP2 channels after the first whose every stored key decodes to the identity (integers
    /// 0, w positive) need no rotation block: the engine then uses the identity itself, so the
    /// decode is the same.
    pub(crate) fn drop_identity_rotations(channels: &mut [ChannelInts], game: Game) {
        if game != Game::Mp2 {
            return;
        }
        for c in channels.iter_mut().skip(1) {
            if c.rot
                .as_ref()
                .is_some_and(|r| r.iter().all(|q| q.v == [0; 3] && !q.neg))
            {
                c.rot = None;
            }
        }
    }
}

/// File-wide settings.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Header {
    pub(crate) game: Game,
    pub(crate) interval: f32,
    pub(crate) rot_div: u32,
    pub(crate) mult: f32,
    /// MP2's scale multiplier (0 in MP1, which has none).
    pub(crate) scale_mult: f32,
    pub(crate) looping: bool,
    pub(crate) evnt_id: u32,
    /// Smallest width written (metaforce never writes 0).
    pub(crate) min_bits: u32,
}

fn widths(values: impl Iterator<Item = [i32; 3]> + Clone, min: u32) -> [u8; 3] {
    core::array::from_fn(|j| {
        let mut prev: Option<i32> = None;
        let mut w = 0u32;
        for v in values.clone() {
            if let Some(p) = prev {
                w = w.max(signed_width(v[j].wrapping_sub(p)));
            }
            prev = Some(v[j]);
        }
        w.max(min).min(32) as u8
    })
}

/// A duration whose `round(duration / interval)` is `last` (spec §4.3), as close to
/// `last × interval` as f32 allows.
pub(crate) fn duration_for(last: u32, interval: f32) -> f32 {
    let mut d = last as f32 * interval;
    let frame = |d: f32| (0.5f32 + d / interval) as u32;
    for _ in 0..64 {
        match frame(d).cmp(&last) {
            core::cmp::Ordering::Equal => break,
            core::cmp::Ordering::Less => d = f32::from_bits(d.to_bits() + 1),
            core::cmp::Ordering::Greater => d = f32::from_bits(d.to_bits().saturating_sub(1)),
        }
    }
    d
}

/// Assembles the file: `frames` are the stored frame numbers (frame 0 first).
pub(crate) fn build_v2(frames: &[u32], channels: &[ChannelInts], h: Header) -> Result<AnimV2> {
    let k = frames.len().saturating_sub(1);
    if k == 0 {
        return Err(Error::InvalidInput(
            "version 2 needs at least one key after frame 0".into(),
        ));
    }
    let key_count = u16::try_from(k).map_err(|_| {
        Error::InvalidInput(format!(
            "{k} keys after frame 0; version 2 holds at most 65535"
        ))
    })?;
    if channels.first().is_none_or(|c| c.rot.is_none()) {
        return Err(Error::InvalidInput(
            "the first channel needs rotation (its key count is the file's)".into(),
        ));
    }
    let last = frames[k];
    let mut descriptors = Vec::with_capacity(channels.len());
    type Widths = [Option<[u8; 3]>; 3];
    let mut all_widths: Vec<Widths> = Vec::with_capacity(channels.len());
    for c in channels {
        let rb = c
            .rot
            .as_ref()
            .map(|r| widths(r.iter().map(|r| r.v), h.min_bits));
        let tb = c
            .trans
            .as_ref()
            .map(|t| widths(t.iter().copied(), h.min_bits));
        let sb = c
            .scale
            .as_ref()
            .map(|t| widths(t.iter().copied(), h.min_bits));
        let block = |init: [i32; 3], bits: [u8; 3]| KeyBlock {
            key_count,
            components: core::array::from_fn(|j| Component {
                initial: init[j] as i16,
                bits: bits[j],
            }),
        };
        descriptors.push(ChannelDescriptor {
            bone_id: c.bone_id,
            rotation: c.rot.as_ref().zip(rb).map(|(r, bits)| block(r[0].v, bits)),
            translation: c.trans.as_ref().zip(tb).map(|(t, bits)| block(t[0], bits)),
            scale: c.scale.as_ref().zip(sb).map(|(t, bits)| block(t[0], bits)),
        });
        all_widths.push([rb, tb, sb]);
    }
    let mut w = BitWriter::new();
    let put = |w: &mut BitWriter, bits: &[u8; 3], cur: [i32; 3], prev: [i32; 3]| {
        for ((&b, c), p) in bits.iter().zip(cur).zip(prev) {
            w.write_signed(u32::from(b), c.wrapping_sub(p));
        }
    };
    for key in 1..=k {
        for (c, [rb, tb, sb]) in channels.iter().zip(&all_widths) {
            // Rotation with its w-sign bit, then translation, then scale (spec §4.5, §9.1).
            if let (Some(r), Some(rb)) = (&c.rot, rb) {
                w.write_bits(1, u32::from(r[key].neg));
                put(&mut w, rb, r[key].v, r[key - 1].v);
            }
            for (t, tb) in [(&c.trans, tb), (&c.scale, sb)] {
                if let (Some(t), Some(tb)) = (t, tb) {
                    put(&mut w, tb, t[key], t[key - 1]);
                }
            }
        }
    }
    let bitstream = w.finish();
    let b = last + 1;
    let mut key_bitmap = vec![0u32; b.div_ceil(32) as usize];
    for &f in frames {
        key_bitmap[(f / 32) as usize] |= 1 << (f % 32);
    }
    let n = descriptors.len() as u32;
    let mp1 = h.game == Game::Mp1;
    let mut v2 = AnimV2 {
        game: h.game,
        // MP2's two header bytes are 01 01 in every known file (spec §9.1).
        header_bytes: if mp1 { [0; 2] } else { [1; 2] },
        scale_multiplier: if mp1 { 0.0 } else { h.scale_mult },
        scratch_size: 0,
        evnt_id: if mp1 { h.evnt_id } else { 0 },
        header_word0: u32::from(mp1),
        duration: duration_for(last, h.interval),
        interval: h.interval,
        root_bone_id: h.game.root_bone(),
        looping: u32::from(h.looping),
        rotation_divisor: h.rot_div,
        translation_multiplier: h.mult,
        header_channel_count: n,
        header_word8: 1,
        bitmap_bit_count: b,
        key_bitmap,
        ignored_word: if mp1 { n } else { 0 },
        channels: descriptors,
        bitstream,
        trailing: Vec::new(),
    };
    // Retro's rule (spec §4.8, §9.1): the byte span from the scratch word to the end.
    v2.scratch_size = u32::try_from(v2.standard_scratch_size())
        .map_err(|_| Error::InvalidInput("the animation is too large for version 2".into()))?;
    Ok(v2)
}

/// The file size of a candidate, without building it (spec §4.1, §4.4, §9.1).
pub(crate) fn file_bytes(game: Game, last_frame: u32, channels: &[ChannelInts]) -> u64 {
    let key_count = channels
        .first()
        .and_then(|c| c.rot.as_ref())
        .map_or(0, |r| r.len().saturating_sub(1)) as u64;
    let mut bits = 0u64;
    let mut desc = 0u64;
    for c in channels {
        let sum = |w: [u8; 3]| w.iter().map(|&b| u64::from(b)).sum::<u64>();
        let mut blocks = 0;
        if let Some(r) = &c.rot {
            bits += 1 + sum(widths(r.iter().map(|r| r.v), 0));
            blocks += 1;
        }
        for t in [&c.trans, &c.scale].into_iter().flatten() {
            bits += sum(widths(t.iter().copied(), 0));
            blocks += 1;
        }
        desc += match game {
            Game::Mp1 => 8 + 9 * blocks,
            Game::Mp2 => 7 + 9 * blocks,
        };
    }
    // Version word, scratch, the header proper and the bitmap count; MP1's word after the
    // bitmap; the channel count.
    let header = match game {
        Game::Mp1 => 0x34 + 4,
        Game::Mp2 => 0x32,
    };
    let bitmap = 4 * u64::from(last_frame + 1).div_ceil(32);
    header + bitmap + 4 + desc + 4 * (bits * key_count).div_ceil(32)
}
