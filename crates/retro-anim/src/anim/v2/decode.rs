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
        self.check_decodable()?;
        if self.stream_is_complete() {
            return Ok(self.accumulate_complete());
        }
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

    /// Whether the bitstream holds every field of every key, so reads need no checks.
    fn stream_is_complete(&self) -> bool {
        self.bits_per_key()
            .saturating_mul(u64::from(self.key_count()))
            <= 32 * self.bitstream.len() as u64
    }

    /// [`AnimV2::accumulate`] in one pass over a complete stream (the decoder's hot path).
    fn accumulate_complete(&self) -> Vec<ChannelInts> {
        let k = self.key_count() as usize;
        let init = |b: &KeyBlock| b.components.map(|x| x.initial);
        let start = |b: &Option<KeyBlock>| {
            b.as_ref().map(|b| {
                let mut v = Vec::with_capacity(k + 1);
                v.push(init(b));
                v
            })
        };
        let mut out: Vec<ChannelInts> = self
            .channels
            .iter()
            .map(|c| ChannelInts {
                rotation: c.rotation.as_ref().map(|b| {
                    let mut v = Vec::with_capacity(k + 1);
                    let [x, y, z] = init(b);
                    v.push([x, y, z, 0]);
                    v
                }),
                translation: start(&c.translation),
                scale: start(&c.scale),
            })
            .collect();
        let mut bits = FastBits::new(&self.bitstream);
        let add = |a: i16, d: i32| i32::from(a).wrapping_add(d) as i16;
        let step = |bits: &mut FastBits<'_>, b: &KeyBlock, last: [i16; 3]| {
            let mut v = last;
            for (a, comp) in v.iter_mut().zip(&b.components) {
                *a = add(*a, bits.signed(comp.bits));
            }
            v
        };
        for _ in 0..k {
            for (c, o) in self.channels.iter().zip(out.iter_mut()) {
                if let (Some(b), Some(rv)) = (&c.rotation, o.rotation.as_mut()) {
                    let s = bits.read(1) as i16;
                    let last = rv.last().map_or([0; 3], |r| [r[0], r[1], r[2]]);
                    let [x, y, z] = step(&mut bits, b, last);
                    rv.push([x, y, z, s]);
                }
                for (b, v) in [
                    (&c.translation, &mut o.translation),
                    (&c.scale, &mut o.scale),
                ] {
                    if let (Some(b), Some(v)) = (b, v.as_mut()) {
                        let last = v.last().copied().unwrap_or([0; 3]);
                        v.push(step(&mut bits, b, last));
                    }
                }
            }
        }
        out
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
        let rotations: Vec<Option<Vec<[f32; 4]>>> = match mode {
            // The hot loop, with FastSinR's fused multiply-adds on the hardware when it has them.
            DecodeMode::Engine => crate::math::run_fma(EngineRotations { k: kq, ints: &ints }),
            DecodeMode::Precise => ints
                .iter()
                .map(|c| {
                    c.rotation
                        .as_deref()
                        .map(|r| dequantise_all(kq, f32::sin, r))
                })
                .collect(),
        };
        let scaled = |v: &[[i16; 3]], mult: f32| -> Vec<[f32; 3]> {
            v.iter().map(|t| t.map(|x| f32::from(x) * mult)).collect()
        };
        let mut channels = Vec::with_capacity(self.channels.len());
        for ((c, ints), rotations) in self.channels.iter().zip(ints).zip(rotations) {
            // An MP2 channel without rotation uses the identity (§9.1).
            let rotations = rotations.unwrap_or_else(|| vec![IDENTITY; frames.len()]);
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

/// The bit reader of the hot path once the stream is known to hold every field: a 64-bit
/// buffer refilled a word at a time (spec §4.5 bit order), widths at most 32.
struct FastBits<'a> {
    words: &'a [u32],
    next: usize,
    buf: u64,
    have: u32,
}

impl<'a> FastBits<'a> {
    fn new(words: &'a [u32]) -> Self {
        FastBits {
            words,
            next: 0,
            buf: 0,
            have: 0,
        }
    }

    #[inline(always)]
    fn read(&mut self, n: u32) -> u32 {
        if self.have < n {
            let w = self.words.get(self.next).copied().unwrap_or(0);
            self.buf |= u64::from(w) << self.have;
            self.have += 32;
            self.next += 1;
        }
        let v = self.buf & ((1u64 << n) - 1);
        self.buf >>= n;
        self.have -= n;
        v as u32
    }

    #[inline(always)]
    fn signed(&mut self, n: u8) -> i32 {
        let n = u32::from(n);
        if n == 0 {
            return 0;
        }
        let v = u64::from(self.read(n));
        ((v << (64 - n)) as i64 >> (64 - n)) as i32
    }
}

/// The engine decode of every channel's rotation keys, as one FMA kernel.
struct EngineRotations<'a> {
    k: f32,
    ints: &'a [ChannelInts],
}

impl crate::math::FmaKernel for EngineRotations<'_> {
    type Output = Vec<Option<Vec<[f32; 4]>>>;
    #[inline(always)]
    fn run(self) -> Self::Output {
        let mut out = Vec::with_capacity(self.ints.len());
        for c in self.ints {
            out.push(
                c.rotation
                    .as_deref()
                    .map(|r| dequantise_all(self.k, fast_sin_r, r)),
            );
        }
        out
    }
}

/// Every rotation key of a channel (the decoder's hot loop; inlined into the FMA path).
#[inline(always)]
fn dequantise_all(k: f32, sin: impl Fn(f32) -> f32 + Copy, rv: &[[i16; 4]]) -> Vec<[f32; 4]> {
    let mut out = Vec::with_capacity(rv.len());
    for &[x, y, z, s] in rv {
        out.push(dequantise_rotation(k, sin, x, y, z, s != 0));
    }
    out
}

/// One rotation key from its integers (spec §4.6), in the engine's float order.
#[inline(always)]
pub fn dequantise_rotation(
    k: f32,
    sin: impl Fn(f32) -> f32,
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
