//! Reading the bitstream (spec §4.5), accumulating (§4.6) and dequantising keys.

use super::{AnimV2, KeyBlock};
use crate::anim::DecodeMode;
use crate::animation::{Animation, Channel};
use crate::bits::BitReader;
use crate::error::{Error, Result};
use crate::math::{fast_sin_r, sqrt_f, IDENTITY};

/// The raw deltas of one channel for keys 1..=K.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelDeltas {
    /// `[dX, dY, dZ, wsign]` per key (empty for an MP2 channel without rotation).
    pub rotation: Vec<[i32; 4]>,
    /// `[dX, dY, dZ]` per key, if the channel has translation.
    pub translation: Option<Vec<[i32; 3]>>,
    /// `[dX, dY, dZ]` per key, if the channel has scale (MP2).
    pub scale: Option<Vec<[i32; 3]>>,
}

/// The accumulated 16-bit integers of one channel for keys 0..=K.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelInts {
    /// `[X, Y, Z, wsign]` per key, if the channel has rotation (always in MP1).
    pub rotation: Option<Vec<[i16; 4]>>,
    /// `[X, Y, Z]` per key, if the channel has translation.
    pub translation: Option<Vec<[i16; 3]>>,
    /// `[X, Y, Z]` per key, if the channel has scale (MP2).
    pub scale: Option<Vec<[i16; 3]>>,
}

fn read_xyz(bits: &mut BitReader<'_>, b: &KeyBlock) -> Option<[i32; 3]> {
    let mut v = [0i32; 3];
    for (slot, comp) in v.iter_mut().zip(&b.components) {
        *slot = bits.read_signed(u32::from(comp.bits))?;
    }
    Some(v)
}

/// Key 0 from the descriptor, then each delta added with the engine's 16-bit wrap.
fn accumulate_xyz(b: Option<KeyBlock>, deltas: &[[i32; 3]]) -> Vec<[i16; 3]> {
    let mut acc = b.map_or([0; 3], |b| b.components.map(|x| x.initial));
    let mut out = Vec::with_capacity(deltas.len() + 1);
    out.push(acc);
    for v in deltas {
        for j in 0..3 {
            acc[j] = i32::from(acc[j]).wrapping_add(v[j]) as i16;
        }
        out.push(acc);
    }
    out
}

impl AnimV2 {
    /// Reads the raw deltas of keys 1..=K: per channel and key, rotation `[dX, dY, dZ, wsign]`,
    /// then translation and scale `[dX, dY, dZ]` where the channel has them (spec §4.5, §9.1).
    pub fn deltas(&self) -> Result<Vec<ChannelDeltas>> {
        self.check_decodable()?;
        let stream_offset = self.offsets().bitstream;
        let k = self.key_count();
        let cap = k as usize;
        let mut out: Vec<ChannelDeltas> = self
            .channels
            .iter()
            .map(|c| ChannelDeltas {
                rotation: Vec::with_capacity(if c.rotation.is_some() { cap } else { 0 }),
                translation: c.translation.map(|_| Vec::with_capacity(cap)),
                scale: c.scale.map(|_| Vec::with_capacity(cap)),
            })
            .collect();
        let mut bits = BitReader::new(&self.bitstream);
        for key in 1..=k {
            for (ch, (c, d)) in self.channels.iter().zip(out.iter_mut()).enumerate() {
                let overrun = |bits: &BitReader<'_>| Error::BitstreamOverrun {
                    bit_offset: bits.bit_offset(),
                    stream_offset,
                    key,
                    channel: ch,
                };
                if let Some(b) = &c.rotation {
                    let s = bits.read_bits(1).ok_or_else(|| overrun(&bits))?;
                    let [x, y, z] = read_xyz(&mut bits, b).ok_or_else(|| overrun(&bits))?;
                    d.rotation.push([x, y, z, s as i32]);
                }
                if let (Some(b), Some(tv)) = (&c.translation, d.translation.as_mut()) {
                    tv.push(read_xyz(&mut bits, b).ok_or_else(|| overrun(&bits))?);
                }
                if let (Some(b), Some(sv)) = (&c.scale, d.scale.as_mut()) {
                    sv.push(read_xyz(&mut bits, b).ok_or_else(|| overrun(&bits))?);
                }
            }
        }
        Ok(out)
    }

    /// Reads the bitstream into the engine's 16-bit wrapping accumulators (spec §4.6): per
    /// channel and key, rotation `[X, Y, Z, wsign]`, translation and scale `[X, Y, Z]`.
    pub fn accumulate(&self) -> Result<Vec<ChannelInts>> {
        let deltas = self.deltas()?;
        Ok(self
            .channels
            .iter()
            .zip(deltas)
            .map(|(c, d)| {
                let rotation = c.rotation.map(|b| {
                    let xyz: Vec<[i32; 3]> =
                        d.rotation.iter().map(|v| [v[0], v[1], v[2]]).collect();
                    accumulate_xyz(Some(b), &xyz)
                        .into_iter()
                        .enumerate()
                        .map(|(i, [x, y, z])| {
                            // Key 0 has no sign bit: w is positive.
                            let s = if i == 0 {
                                0
                            } else {
                                d.rotation[i - 1][3] as i16
                            };
                            [x, y, z, s]
                        })
                        .collect()
                });
                ChannelInts {
                    rotation,
                    translation: d.translation.map(|tv| accumulate_xyz(c.translation, &tv)),
                    scale: d.scale.map(|sv| accumulate_xyz(c.scale, &sv)),
                }
            })
            .collect())
    }

    /// Decodes every key to floats in the given mode.
    pub fn decode(&self, mode: DecodeMode) -> Result<Animation> {
        let frames = self.keyed_frames();
        let k = self.key_count();
        if frames.len() != k as usize + 1 {
            return Err(Error::Inconsistent {
                field: "frame bitmap",
                offset: self.bitmap_offset(),
                reason: format!(
                    "{} frames are keyed, but the first channel's key count {k} needs {}",
                    frames.len(),
                    k + 1
                ),
            });
        }
        let ints = self.accumulate()?;
        let kq = core::f32::consts::FRAC_PI_2 / (self.rotation_divisor as f32);
        let sin: fn(f32) -> f32 = match mode {
            DecodeMode::Engine => fast_sin_r,
            DecodeMode::Precise => f32::sin,
        };
        let scaled = |v: &[[i16; 3]], mult: f32| -> Vec<[f32; 3]> {
            v.iter().map(|t| t.map(|x| f32::from(x) * mult)).collect()
        };
        let mut channels = Vec::with_capacity(self.channels.len());
        for (c, ints) in self.channels.iter().zip(ints) {
            let rotations = match &ints.rotation {
                Some(rv) => rv
                    .iter()
                    .map(|&[x, y, z, s]| dequantise_rotation(kq, sin, x, y, z, s != 0))
                    .collect(),
                // An MP2 channel without rotation uses the identity (§9.1).
                None => vec![IDENTITY; frames.len()],
            };
            channels.push(Channel {
                bone_id: c.bone_id,
                rotations,
                translations: ints
                    .translation
                    .as_deref()
                    .map(|t| scaled(t, self.translation_multiplier)),
                scales: ints
                    .scale
                    .as_deref()
                    .map(|t| scaled(t, self.scale_multiplier)),
                rotation_ints: ints.rotation,
                translation_ints: ints.translation,
                scale_ints: ints.scale,
            });
        }
        Ok(Animation {
            game: self.game,
            format_version: 2,
            duration: self.duration,
            interval: self.interval,
            root_bone_id: self.root_bone_id,
            evnt_id: self.evnt_id,
            looping: Some(self.looping != 0),
            frames,
            channels,
        })
    }
}

/// One rotation key from its integers (spec §4.6), in the engine's float order.
#[inline]
pub fn dequantise_rotation(
    k: f32,
    sin: fn(f32) -> f32,
    x: i16,
    y: i16,
    z: i16,
    negative_w: bool,
) -> [f32; 4] {
    let x = sin(k * f32::from(x));
    let y = sin(k * f32::from(y));
    let z = sin(k * f32::from(z));
    let ss = x * x + y * y + z * z;
    let w = sqrt_f((1.0 - ss).max(0.0));
    [if negative_w { -w } else { w }, x, y, z]
}
