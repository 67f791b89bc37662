//! Version 2: the bitstream-compressed layout (spec §4).

pub mod encode;

use crate::animation::{Animation, Channel};
use crate::bits::BitReader;
use crate::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};
use crate::math::{fast_sin_r, sqrt_f};

use super::DecodeMode;

/// Byte offset of the frame bitmap's bit count.
pub const BITMAP_COUNT_OFFSET: usize = 0x30;
/// Byte offset of the first bitmap word.
pub const BITMAP_OFFSET: usize = 0x34;

/// One delta-coded component: its key-0 value and its delta bit width.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Component {
    /// The value of key 0.
    pub initial: i16,
    /// Bits per delta (0 = constant).
    pub bits: u8,
}

/// A rotation or translation block of a channel descriptor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyBlock {
    /// Stored key count (non-zero; a zero count means the block is absent).
    pub key_count: u16,
    /// x, y, z.
    pub components: [Component; 3],
}

/// A channel descriptor (spec §4.2): 17 bytes, or 26 with translation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChannelDescriptor {
    /// +0: bone id (the engine keeps the low byte).
    pub bone_id: u32,
    /// +4: rotation block, absent when its count is 0.
    pub rotation: Option<KeyBlock>,
    /// Translation block, absent when its count is 0.
    pub translation: Option<KeyBlock>,
}

impl ChannelDescriptor {
    /// Bytes this descriptor occupies.
    pub fn size(&self) -> usize {
        8 + if self.rotation.is_some() { 9 } else { 0 }
            + if self.translation.is_some() { 9 } else { 0 }
    }

    /// Offset, from the descriptor's start, of the bit count of component `j` of the rotation
    /// (or, with `translation`, the translation) block.
    pub fn bit_count_offset(&self, translation: bool, j: usize) -> usize {
        let block = if translation {
            8 + if self.rotation.is_some() { 9 } else { 0 }
        } else {
            6
        };
        block + 3 * j + 2
    }

    /// Bits this channel adds to every key (spec §4.4).
    pub fn bits_per_key(&self) -> u64 {
        let sum = |b: &KeyBlock| b.components.iter().map(|c| u64::from(c.bits)).sum::<u64>();
        self.rotation.as_ref().map_or(0, |b| 1 + sum(b)) + self.translation.as_ref().map_or(0, sum)
    }
}

/// The raw deltas of one channel for keys 1..=K.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelDeltas {
    /// `[dX, dY, dZ, wsign]` per key.
    pub rotation: Vec<[i32; 4]>,
    /// `[dX, dY, dZ]` per key, if the channel has translation.
    pub translation: Option<Vec<[i32; 3]>>,
}

/// The accumulated 16-bit integers of one channel for keys 0..=K.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelInts {
    /// `[X, Y, Z, wsign]` per key.
    pub rotation: Vec<[i16; 4]>,
    /// `[X, Y, Z]` per key, if the channel has translation.
    pub translation: Option<Vec<[i16; 3]>>,
}

/// The raw layout of a version 2 file. Field comments give byte offsets.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimV2 {
    /// 0x04: bytes the engine allocates for its copy of the data (§4.8).
    pub scratch_size: u32,
    /// 0x08: EVNT asset id; 0 = none.
    pub evnt_id: u32,
    /// 0x0C: header word 0 (`x0_`), 1 in every known file.
    pub header_word0: u32,
    /// 0x10: duration in seconds.
    pub duration: f32,
    /// 0x14: seconds per frame slot.
    pub interval: f32,
    /// 0x18: root bone id (3 in practice; unused by the MP1 decoder).
    pub root_bone_id: u32,
    /// 0x1C: non-zero = looping.
    pub looping: u32,
    /// 0x20: rotation divisor, the integer that stands for a component of 1.0.
    pub rotation_divisor: u32,
    /// 0x24: model units per translation LSB.
    pub translation_multiplier: f32,
    /// 0x28: copy of the channel count.
    pub header_channel_count: u32,
    /// 0x2C: header word 8 (`x20_`), 1 in every known file.
    pub header_word8: u32,
    /// 0x30: number of frame slots in the bitmap (B).
    pub bitmap_bit_count: u32,
    /// 0x34: the frame bitmap, ⌈B/32⌉ words (bits above B kept as stored).
    pub key_bitmap: Vec<u32>,
    /// The word after the bitmap, which the engine reads and discards.
    pub ignored_word: u32,
    /// Channel descriptors.
    pub channels: Vec<ChannelDescriptor>,
    /// The bitstream words, unused bits included.
    pub bitstream: Vec<u32>,
    /// Bytes after the bitstream (PAK padding).
    pub trailing: Vec<u8>,
}

/// Offsets of the variable-position fields.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct V2Offsets {
    /// The ignored word after the bitmap.
    pub ignored_word: usize,
    /// The channel count.
    pub channel_count: usize,
    /// Each descriptor.
    pub descriptors: Vec<usize>,
    /// The first bitstream word.
    pub bitstream: usize,
    /// The end of the bitstream.
    pub end: usize,
}

fn read_block(
    r: &mut ByteReader<'_>,
    count: &'static str,
    names: [&'static str; 2],
) -> Result<Option<KeyBlock>> {
    let key_count = r.u16(count)?;
    if key_count == 0 {
        return Ok(None);
    }
    let mut components = [Component::default(); 3];
    for c in &mut components {
        c.initial = r.i16(names[0])?;
        c.bits = r.u8(names[1])?;
    }
    Ok(Some(KeyBlock {
        key_count,
        components,
    }))
}

fn write_block(w: &mut ByteWriter, b: &Option<KeyBlock>) {
    match b {
        None => w.u16(0),
        Some(b) => {
            w.u16(b.key_count);
            for c in &b.components {
                w.i16(c.initial);
                w.u8(c.bits);
            }
        }
    }
}

/// The engine's word count for a bitstream (spec §4.4), computed in f32 as the game does.
pub fn bitstream_words(bits_per_key: u64, key_count: u64) -> u64 {
    let total = bits_per_key.saturating_mul(key_count).saturating_add(31);
    ((total as f32) * 0.03125) as u64
}

impl AnimV2 {
    pub(crate) fn parse_body(r: &mut ByteReader<'_>) -> Result<Self> {
        let scratch_size = r.u32("scratch size")?;
        let evnt_id = r.u32("EVNT id")?;
        let header_word0 = r.u32("header word 0")?;
        let duration = r.f32("duration")?;
        let interval = r.f32("interval")?;
        let root_bone_id = r.u32("root bone id")?;
        let looping = r.u32("looping")?;
        let rotation_divisor = r.u32("rotation divisor")?;
        let translation_multiplier = r.f32("translation multiplier")?;
        let header_channel_count = r.u32("header channel count")?;
        let header_word8 = r.u32("header word 8")?;
        let bitmap_bit_count = r.u32("bitmap bit count")?;
        let nwords = u64::from(bitmap_bit_count).div_ceil(32);
        r.check_count("bitmap bit count", BITMAP_COUNT_OFFSET, nwords, 4)?;
        let mut key_bitmap = Vec::with_capacity(nwords as usize);
        for _ in 0..nwords {
            key_bitmap.push(r.u32("frame bitmap")?);
        }
        let ignored_word = r.u32("word after the bitmap")?;
        let n = r.count("channel count", 8)?;
        let mut channels = Vec::with_capacity(n);
        for _ in 0..n {
            let bone_id = r.u32("descriptor bone id")?;
            let rotation = read_block(
                r,
                "descriptor rotation key count",
                ["rotation initial value", "rotation bit count"],
            )?;
            let translation = read_block(
                r,
                "descriptor translation key count",
                ["translation initial value", "translation bit count"],
            )?;
            channels.push(ChannelDescriptor {
                bone_id,
                rotation,
                translation,
            });
        }
        let bits_per_key: u64 = channels.iter().map(|c| c.bits_per_key()).sum();
        let k = channels
            .first()
            .and_then(|c| c.rotation)
            .map_or(0, |b| u64::from(b.key_count));
        let w = bitstream_words(bits_per_key, k);
        let at = r.offset();
        if w.saturating_mul(4) > r.remaining() as u64 {
            return Err(Error::UnexpectedEof {
                field: "bitstream",
                offset: at,
                needed: w.saturating_mul(4).min(usize::MAX as u64) as usize,
                available: r.remaining(),
            });
        }
        let mut bitstream = Vec::with_capacity(w as usize);
        for _ in 0..w {
            bitstream.push(r.u32("bitstream")?);
        }
        let trailing = r.rest().to_vec();
        Ok(AnimV2 {
            scratch_size,
            evnt_id,
            header_word0,
            duration,
            interval,
            root_bone_id,
            looping,
            rotation_divisor,
            translation_multiplier,
            header_channel_count,
            header_word8,
            bitmap_bit_count,
            key_bitmap,
            ignored_word,
            channels,
            bitstream,
            trailing,
        })
    }

    pub(crate) fn write_body(&self, w: &mut ByteWriter) {
        w.u32(self.scratch_size);
        w.u32(self.evnt_id);
        w.u32(self.header_word0);
        w.f32(self.duration);
        w.f32(self.interval);
        w.u32(self.root_bone_id);
        w.u32(self.looping);
        w.u32(self.rotation_divisor);
        w.f32(self.translation_multiplier);
        w.u32(self.header_channel_count);
        w.u32(self.header_word8);
        w.u32(self.bitmap_bit_count);
        for &b in &self.key_bitmap {
            w.u32(b);
        }
        w.u32(self.ignored_word);
        w.u32(self.channels.len() as u32);
        for c in &self.channels {
            w.u32(c.bone_id);
            write_block(w, &c.rotation);
            write_block(w, &c.translation);
        }
        for &b in &self.bitstream {
            w.u32(b);
        }
        w.bytes(&self.trailing);
    }

    /// File offsets of the fields after the bitmap.
    pub fn offsets(&self) -> V2Offsets {
        let ignored_word = BITMAP_OFFSET + 4 * self.key_bitmap.len();
        let channel_count = ignored_word + 4;
        let mut at = channel_count + 4;
        let mut descriptors = Vec::with_capacity(self.channels.len());
        for c in &self.channels {
            descriptors.push(at);
            at += c.size();
        }
        V2Offsets {
            ignored_word,
            channel_count,
            descriptors,
            bitstream: at,
            end: at + 4 * self.bitstream.len(),
        }
    }

    /// The key count the decoder uses: the first channel's rotation count (spec §4.2).
    pub fn key_count(&self) -> u32 {
        self.channels
            .first()
            .and_then(|c| c.rotation)
            .map_or(0, |b| u32::from(b.key_count))
    }

    /// Bits each key occupies in the stream.
    pub fn bits_per_key(&self) -> u64 {
        self.channels.iter().map(|c| c.bits_per_key()).sum()
    }

    /// Whether bit `i` of the frame bitmap is set.
    pub fn frame_bit(&self, i: u32) -> bool {
        self.key_bitmap
            .get((i / 32) as usize)
            .is_some_and(|w| w >> (i % 32) & 1 != 0)
    }

    /// The frames that carry a key: the set bits below the bit count.
    pub fn keyed_frames(&self) -> Vec<u32> {
        let mut out = Vec::new();
        for (wi, &word) in self.key_bitmap.iter().enumerate() {
            let mut w = word;
            while w != 0 {
                let b = w.trailing_zeros();
                let i = wi as u32 * 32 + b;
                if i < self.bitmap_bit_count {
                    out.push(i);
                }
                w &= w - 1;
            }
        }
        out
    }

    /// The bytes the engine copies into its scratch buffer (spec §4.8, "Need").
    pub fn scratch_need(&self) -> u64 {
        let desc: usize = self.channels.iter().map(|c| c.size()).sum();
        36 + 4
            + 4 * self.key_bitmap.len() as u64
            + 4
            + desc as u64
            + 4 * self.bitstream.len() as u64
    }

    /// Checks that the descriptors can be decoded by the MP1 reader: every channel has a
    /// rotation block and no width exceeds 32 bits.
    pub fn check_decodable(&self) -> Result<()> {
        let off = self.offsets();
        for (i, c) in self.channels.iter().enumerate() {
            if c.rotation.is_none() {
                return Err(Error::BadValue {
                    field: "descriptor rotation key count",
                    offset: off.descriptors[i] + 4,
                    reason: format!(
                        "channel {i} (bone {}) has no rotation; the MP1 decoder reads rotation fields for every channel",
                        c.bone_id
                    ),
                });
            }
            for (block, translation) in [(c.rotation, false), (c.translation, true)] {
                let Some(b) = block else { continue };
                for (j, comp) in b.components.iter().enumerate() {
                    if comp.bits > 32 {
                        return Err(Error::BadValue {
                            field: "bit count",
                            offset: off.descriptors[i] + c.bit_count_offset(translation, j),
                            reason: format!(
                                "channel {i} {} component {j} has {} bits; at most 32 are possible",
                                if translation {
                                    "translation"
                                } else {
                                    "rotation"
                                },
                                comp.bits
                            ),
                        });
                    }
                }
            }
        }
        Ok(())
    }

    /// Reads the raw deltas of keys 1..=K: per channel, rotation `[dX, dY, dZ, wsign]` and
    /// translation `[dX, dY, dZ]` (spec §4.5).
    pub fn deltas(&self) -> Result<Vec<ChannelDeltas>> {
        self.check_decodable()?;
        let stream_offset = self.offsets().bitstream;
        let k = self.key_count();
        let mut out: Vec<ChannelDeltas> = self
            .channels
            .iter()
            .map(|c| ChannelDeltas {
                rotation: Vec::with_capacity(k as usize),
                translation: c.translation.map(|_| Vec::with_capacity(k as usize)),
            })
            .collect();
        if self.bits_per_key().saturating_mul(u64::from(k)) <= 32 * self.bitstream.len() as u64 {
            // Every field is known to be there: read without per-field checks.
            let mut bits = FastBits::new(&self.bitstream);
            for _ in 1..=k {
                for (c, d) in self.channels.iter().zip(out.iter_mut()) {
                    if let Some(b) = &c.rotation {
                        let s = bits.read(1) as i32;
                        let [x, y, z] = b.components.map(|comp| bits.signed(comp.bits));
                        d.rotation.push([x, y, z, s]);
                    }
                    if let (Some(b), Some(tv)) = (&c.translation, d.translation.as_mut()) {
                        tv.push(b.components.map(|comp| bits.signed(comp.bits)));
                    }
                }
            }
            return Ok(out);
        }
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
                    let mut v = [0i32; 4];
                    for (slot, comp) in v.iter_mut().zip(&b.components) {
                        *slot = bits
                            .read_signed(u32::from(comp.bits))
                            .ok_or_else(|| overrun(&bits))?;
                    }
                    v[3] = s as i32;
                    d.rotation.push(v);
                }
                if let (Some(b), Some(tv)) = (&c.translation, d.translation.as_mut()) {
                    let mut v = [0i32; 3];
                    for (slot, comp) in v.iter_mut().zip(&b.components) {
                        *slot = bits
                            .read_signed(u32::from(comp.bits))
                            .ok_or_else(|| overrun(&bits))?;
                    }
                    tv.push(v);
                }
            }
        }
        Ok(out)
    }

    /// Reads the bitstream into the engine's 16-bit wrapping accumulators (spec §4.6): per
    /// channel and key, rotation `[X, Y, Z, wsign]` and translation `[X, Y, Z]`.
    pub fn accumulate(&self) -> Result<Vec<ChannelInts>> {
        self.check_decodable()?;
        let k = self.key_count();
        if self.bits_per_key().saturating_mul(u64::from(k)) <= 32 * self.bitstream.len() as u64 {
            // Every field is there: read and accumulate in one pass (the decoder's hot path).
            let init = |b: Option<KeyBlock>| b.map_or([0; 3], |b| b.components.map(|x| x.initial));
            let mut acc: Vec<([i16; 3], [i16; 3])> = self
                .channels
                .iter()
                .map(|c| (init(c.rotation), init(c.translation)))
                .collect();
            let mut out: Vec<ChannelInts> = self
                .channels
                .iter()
                .zip(&acc)
                .map(|(c, (r, t))| {
                    let mut rotation = Vec::with_capacity(k as usize + 1);
                    rotation.push([r[0], r[1], r[2], 0]);
                    ChannelInts {
                        rotation,
                        translation: c.translation.map(|_| {
                            let mut v = Vec::with_capacity(k as usize + 1);
                            v.push(*t);
                            v
                        }),
                    }
                })
                .collect();
            let mut bits = FastBits::new(&self.bitstream);
            let add = |a: i16, d: i32| i32::from(a).wrapping_add(d) as i16;
            for _ in 1..=k {
                for ((c, o), (ra, ta)) in
                    self.channels.iter().zip(out.iter_mut()).zip(acc.iter_mut())
                {
                    if let Some(b) = &c.rotation {
                        let s = bits.read(1) as i16;
                        for (a, comp) in ra.iter_mut().zip(&b.components) {
                            *a = add(*a, bits.signed(comp.bits));
                        }
                        o.rotation.push([ra[0], ra[1], ra[2], s]);
                    }
                    if let (Some(b), Some(tv)) = (&c.translation, o.translation.as_mut()) {
                        for (a, comp) in ta.iter_mut().zip(&b.components) {
                            *a = add(*a, bits.signed(comp.bits));
                        }
                        tv.push(*ta);
                    }
                }
            }
            return Ok(out);
        }
        let deltas = self.deltas()?;
        Ok(self
            .channels
            .iter()
            .zip(deltas)
            .map(|(c, d)| {
                let init =
                    |b: Option<KeyBlock>| b.map_or([0; 3], |b| b.components.map(|x| x.initial));
                let mut acc = init(c.rotation);
                let mut rotation = Vec::with_capacity(d.rotation.len() + 1);
                rotation.push([acc[0], acc[1], acc[2], 0]);
                for v in &d.rotation {
                    for j in 0..3 {
                        acc[j] = i32::from(acc[j]).wrapping_add(v[j]) as i16;
                    }
                    rotation.push([acc[0], acc[1], acc[2], v[3] as i16]);
                }
                let translation = d.translation.map(|tv| {
                    let mut acc = init(c.translation);
                    let mut out = Vec::with_capacity(tv.len() + 1);
                    out.push(acc);
                    for v in &tv {
                        for j in 0..3 {
                            acc[j] = i32::from(acc[j]).wrapping_add(v[j]) as i16;
                        }
                        out.push(acc);
                    }
                    out
                });
                ChannelInts {
                    rotation,
                    translation,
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
                offset: BITMAP_OFFSET,
                reason: format!(
                    "{} frames are keyed, but the first channel's key count {k} needs {}",
                    frames.len(),
                    k + 1
                ),
            });
        }
        let ints = self.accumulate()?;
        let kq = core::f32::consts::FRAC_PI_2 / (self.rotation_divisor as f32);
        let tm = self.translation_multiplier;
        let mut rotations: Vec<Vec<[f32; 4]>> = Vec::with_capacity(ints.len());
        match mode {
            // The hot loop, with FastSinR's fused multiply-adds on the hardware when it has them.
            DecodeMode::Engine => {
                rotations = crate::math::run_fma(EngineRotations { k: kq, ints: &ints });
            }
            DecodeMode::Precise => {
                for c in &ints {
                    rotations.push(dequantise_all(kq, f32::sin, &c.rotation));
                }
            }
        }
        let mut channels = Vec::with_capacity(self.channels.len());
        for (
            (c, rotations),
            ChannelInts {
                rotation: rv,
                translation: tv,
            },
        ) in self.channels.iter().zip(rotations).zip(ints)
        {
            let translations = tv.as_ref().map(|tv| {
                tv.iter()
                    .map(|t| t.map(|v| f32::from(v) * tm))
                    .collect::<Vec<_>>()
            });
            channels.push(Channel {
                bone_id: c.bone_id,
                rotations,
                translations,
                rotation_ints: Some(rv),
                translation_ints: tv,
            });
        }
        Ok(Animation {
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

/// The bit reader of [`AnimV2::deltas`] once the stream is known to hold every field: a 64-bit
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
    type Output = Vec<Vec<[f32; 4]>>;
    #[inline(always)]
    fn run(self) -> Self::Output {
        let mut out = Vec::with_capacity(self.ints.len());
        for c in self.ints {
            out.push(dequantise_all(self.k, fast_sin_r, &c.rotation));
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
