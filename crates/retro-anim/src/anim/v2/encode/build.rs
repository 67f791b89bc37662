//! Assembling a version 2 file from the integers of the stored keys (spec §4.1–§4.5).

use super::quantise::QRot;
use crate::anim::v2::{AnimV2, ChannelDescriptor, Component, KeyBlock};
use crate::bits::{signed_width, BitWriter};
use crate::error::{Error, Result};
use crate::pose::ROOT_MOTION_BONE;

/// One channel's integers at the stored keys.
#[derive(Debug, Clone)]
pub(crate) struct ChannelInts {
    pub(crate) bone_id: u32,
    /// Rotation per stored key.
    pub(crate) rot: Vec<QRot>,
    /// Translation per stored key, if the channel has one.
    pub(crate) trans: Option<Vec<[i32; 3]>>,
}

/// File-wide settings.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Header {
    pub(crate) interval: f32,
    pub(crate) rot_div: u32,
    pub(crate) mult: f32,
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
    let last = frames[k];
    let mut descriptors = Vec::with_capacity(channels.len());
    let mut all_widths: Vec<([u8; 3], Option<[u8; 3]>)> = Vec::with_capacity(channels.len());
    for c in channels {
        let rb = widths(c.rot.iter().map(|r| r.v), h.min_bits);
        let tb = c
            .trans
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
            scale: None,
            bone_id: c.bone_id,
            rotation: Some(block(c.rot[0].v, rb)),
            translation: c.trans.as_ref().zip(tb).map(|(t, bits)| block(t[0], bits)),
        });
        all_widths.push((rb, tb));
    }
    let mut w = BitWriter::new();
    for key in 1..=k {
        for (c, (rb, tb)) in channels.iter().zip(&all_widths) {
            let (cur, prev) = (c.rot[key], c.rot[key - 1]);
            w.write_bits(1, u32::from(cur.neg));
            let mut put = |bits: &[u8; 3], cur: [i32; 3], prev: [i32; 3]| {
                for ((&b, c), p) in bits.iter().zip(cur).zip(prev) {
                    w.write_signed(u32::from(b), c.wrapping_sub(p));
                }
            };
            put(rb, cur.v, prev.v);
            if let (Some(t), Some(tb)) = (&c.trans, tb) {
                put(tb, t[key], t[key - 1]);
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
    let mut v2 = AnimV2 {
        game: crate::Game::Mp1,
        header_bytes: [0; 2],
        scale_multiplier: 0.0,
        scratch_size: 0,
        evnt_id: h.evnt_id,
        header_word0: 1,
        duration: duration_for(last, h.interval),
        interval: h.interval,
        root_bone_id: ROOT_MOTION_BONE,
        looping: u32::from(h.looping),
        rotation_divisor: h.rot_div,
        translation_multiplier: h.mult,
        header_channel_count: n,
        header_word8: 1,
        bitmap_bit_count: b,
        key_bitmap,
        ignored_word: n,
        channels: descriptors,
        bitstream,
        trailing: Vec::new(),
    };
    // RDS's rule (spec §4.8): the byte span from the scratch word to the end, always ≥ Need.
    v2.scratch_size = u32::try_from(v2.scratch_need() + 12)
        .map_err(|_| Error::InvalidInput("the animation is too large for version 2".into()))?;
    Ok(v2)
}

/// The file size a set of widths gives, without building it (spec §4.1, §4.4).
pub(crate) fn file_bytes(last_frame: u32, key_count: u64, descriptor_bytes: u64, bits: u64) -> u64 {
    let header = 0x34;
    let bitmap = 4 * u64::from(last_frame + 1).div_ceil(32);
    header + bitmap + 8 + descriptor_bytes + 4 * (bits * key_count).div_ceil(32)
}
