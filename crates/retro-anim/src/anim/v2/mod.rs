//! Version 2: the bitstream-compressed layout (spec §4; MP2 §9.1).
//!
//! Both games share the bitstream, the accumulators and the dequantisation; MP2 changes the
//! header (two bytes where MP1 has the EVNT id and a word, a scale multiplier, no ignored word
//! after the bitmap) and the descriptors (a one-byte id, optional rotation, a scale block).

mod decode;
pub mod encode;

pub use decode::{dequantise_rotation, ChannelDeltas, ChannelInts};

use crate::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};
use crate::game::Game;

/// Byte offset of the frame bitmap's bit count (MP1; see [`AnimV2::bitmap_count_offset`]).
pub const BITMAP_COUNT_OFFSET: usize = 0x30;
/// Byte offset of the first bitmap word (MP1; see [`AnimV2::bitmap_offset`]).
pub const BITMAP_OFFSET: usize = 0x34;
/// MP2's bitmap bit count offset.
const MP2_BITMAP_COUNT_OFFSET: usize = 0x2E;

/// Which block of a channel descriptor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    /// Rotation: x, y, z (w is rebuilt).
    Rotation,
    /// Translation.
    Translation,
    /// Scale (MP2).
    Scale,
}

impl Block {
    /// Lower-case name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Block::Rotation => "rotation",
            Block::Translation => "translation",
            Block::Scale => "scale",
        }
    }
}

/// One delta-coded component: its key-0 value and its delta bit width.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Component {
    /// The value of key 0.
    pub initial: i16,
    /// Bits per delta (0 = constant).
    pub bits: u8,
}

/// A rotation, translation or scale block of a channel descriptor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyBlock {
    /// Stored key count (non-zero; a zero count means the block is absent).
    pub key_count: u16,
    /// x, y, z.
    pub components: [Component; 3],
}

/// A channel descriptor (spec §4.2, §9.1). MP1: u32 id and two blocks, 17 or 26 bytes; MP2:
/// u8 id and three blocks, 7 + 9 per non-empty block.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ChannelDescriptor {
    /// Bone id (MP1 stores a u32, of which the engine keeps the low byte; MP2 stores a u8).
    pub bone_id: u32,
    /// Rotation block, absent when its count is 0 (MP1 decoders need it on every channel).
    pub rotation: Option<KeyBlock>,
    /// Translation block, absent when its count is 0.
    pub translation: Option<KeyBlock>,
    /// Scale block (MP2 only), absent when its count is 0.
    pub scale: Option<KeyBlock>,
}

impl ChannelDescriptor {
    /// Bytes this descriptor occupies in a file of `game`.
    pub fn size(&self, game: Game) -> usize {
        let blocks = [self.rotation, self.translation, self.scale];
        let data = 9 * blocks.iter().filter(|b| b.is_some()).count();
        match game {
            Game::Mp1 => 8 + data,
            Game::Mp2 => 7 + data,
        }
    }

    /// The block of this kind.
    pub fn block(&self, block: Block) -> Option<&KeyBlock> {
        match block {
            Block::Rotation => self.rotation.as_ref(),
            Block::Translation => self.translation.as_ref(),
            Block::Scale => self.scale.as_ref(),
        }
    }

    /// Offset, from the descriptor's start, of `block`'s key count in a file of `game`.
    pub fn count_offset(&self, game: Game, block: Block) -> usize {
        let id = match game {
            Game::Mp1 => 4,
            Game::Mp2 => 1,
        };
        let before: &[Option<KeyBlock>] = match block {
            Block::Rotation => &[],
            Block::Translation => &[self.rotation][..],
            Block::Scale => &[self.rotation, self.translation][..],
        };
        id + before
            .iter()
            .map(|b| if b.is_some() { 11 } else { 2 })
            .sum::<usize>()
    }

    /// Offset, from the descriptor's start, of the bit count of component `j` of `block`.
    pub fn bit_count_offset(&self, game: Game, block: Block, j: usize) -> usize {
        self.count_offset(game, block) + 2 + 3 * j + 2
    }

    /// Bits this channel adds to every key (spec §4.4, §9.1): a w-sign bit and the rotation
    /// widths when it has rotation, then the translation and scale widths.
    pub fn bits_per_key(&self) -> u64 {
        let sum = |b: &KeyBlock| b.components.iter().map(|c| u64::from(c.bits)).sum::<u64>();
        self.rotation.as_ref().map_or(0, |b| 1 + sum(b))
            + self.translation.as_ref().map_or(0, sum)
            + self.scale.as_ref().map_or(0, sum)
    }
}

/// The raw layout of a version 2 file of either game. Field comments give MP1 byte offsets;
/// fields one game lacks hold 0 and are not written for it.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimV2 {
    /// The game whose layout the file uses.
    pub game: Game,
    /// 0x04: bytes the engine allocates for its copy of the data (§4.8, §9.1).
    pub scratch_size: u32,
    /// MP1 0x08: EVNT asset id; 0 = none. MP2 files have none.
    pub evnt_id: u32,
    /// MP1 0x0C: header word 0 (`x0_`), 1 in every known file.
    pub header_word0: u32,
    /// MP2 0x08, 0x09: the header bytes A and B (`01 01` in every known file).
    pub header_bytes: [u8; 2],
    /// 0x10 (MP2 0x0A): duration in seconds.
    pub duration: f32,
    /// 0x14: seconds per frame slot.
    pub interval: f32,
    /// 0x18: root bone id (MP1 3, MP2 0 in practice; unused by the decoders).
    pub root_bone_id: u32,
    /// 0x1C: non-zero = looping.
    pub looping: u32,
    /// 0x20: rotation divisor, the integer that stands for a component of 1.0.
    pub rotation_divisor: u32,
    /// 0x24: model units per translation LSB.
    pub translation_multiplier: f32,
    /// MP2 0x22: scale units per LSB.
    pub scale_multiplier: f32,
    /// 0x28: copy of the channel count.
    pub header_channel_count: u32,
    /// 0x2C: header word 8 (`x20_`, MP2 `x24_`), 1 in every known file.
    pub header_word8: u32,
    /// 0x30: number of frame slots in the bitmap (B).
    pub bitmap_bit_count: u32,
    /// 0x34: the frame bitmap, ⌈B/32⌉ words (bits above B kept as stored).
    pub key_bitmap: Vec<u32>,
    /// MP1: the word after the bitmap, which the engine reads and discards.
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
    /// The ignored word after the bitmap (MP1; MP2: where it would be, the channel count).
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
    pub(crate) fn parse_body(r: &mut ByteReader<'_>, game: Game) -> Result<Self> {
        let scratch_size = r.u32("scratch size")?;
        let (evnt_id, header_word0, header_bytes) = match game {
            Game::Mp1 => (r.u32("EVNT id")?, r.u32("header word 0")?, [0; 2]),
            Game::Mp2 => (0, 0, [r.u8("header byte A")?, r.u8("header byte B")?]),
        };
        let duration = r.f32("duration")?;
        let interval = r.f32("interval")?;
        let root_bone_id = r.u32("root bone id")?;
        let looping = r.u32("looping")?;
        let rotation_divisor = r.u32("rotation divisor")?;
        let translation_multiplier = r.f32("translation multiplier")?;
        let scale_multiplier = match game {
            Game::Mp1 => 0.0,
            Game::Mp2 => r.f32("scale multiplier")?,
        };
        let header_channel_count = r.u32("header channel count")?;
        let header_word8 = r.u32("header word 8")?;
        let count_at = r.offset();
        let bitmap_bit_count = r.u32("bitmap bit count")?;
        let nwords = u64::from(bitmap_bit_count).div_ceil(32);
        r.check_count("bitmap bit count", count_at, nwords, 4)?;
        let mut key_bitmap = Vec::with_capacity(nwords as usize);
        for _ in 0..nwords {
            key_bitmap.push(r.u32("frame bitmap")?);
        }
        let ignored_word = match game {
            Game::Mp1 => r.u32("word after the bitmap")?,
            Game::Mp2 => 0,
        };
        let channel_count_at = r.offset();
        let channels = r.list("channel count", 7, |r| {
            let bone_id = match game {
                Game::Mp1 => r.u32("descriptor bone id")?,
                Game::Mp2 => u32::from(r.u8("descriptor bone id")?),
            };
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
            let scale = match game {
                Game::Mp1 => None,
                Game::Mp2 => read_block(
                    r,
                    "descriptor scale key count",
                    ["scale initial value", "scale bit count"],
                )?,
            };
            Ok(ChannelDescriptor {
                bone_id,
                rotation,
                translation,
                scale,
            })
        })?;
        if game == Game::Mp2 {
            check_mp2_counts(&channels, channel_count_at)?;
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
        let trailing_at = r.offset();
        let trailing = r.rest().to_vec();
        if game == Game::Mp2 {
            if let Some(i) = trailing.iter().position(|&b| b != 0xFF) {
                return Err(Error::BadValue {
                    field: "trailing bytes",
                    offset: trailing_at + i,
                    reason: "data after the bitstream is not 0xFF padding".into(),
                });
            }
        }
        Ok(AnimV2 {
            game,
            scratch_size,
            evnt_id,
            header_word0,
            header_bytes,
            duration,
            interval,
            root_bone_id,
            looping,
            rotation_divisor,
            translation_multiplier,
            scale_multiplier,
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
        match self.game {
            Game::Mp1 => {
                w.u32(self.evnt_id);
                w.u32(self.header_word0);
            }
            Game::Mp2 => {
                w.u8(self.header_bytes[0]);
                w.u8(self.header_bytes[1]);
            }
        }
        w.f32(self.duration);
        w.f32(self.interval);
        w.u32(self.root_bone_id);
        w.u32(self.looping);
        w.u32(self.rotation_divisor);
        w.f32(self.translation_multiplier);
        if self.game == Game::Mp2 {
            w.f32(self.scale_multiplier);
        }
        w.u32(self.header_channel_count);
        w.u32(self.header_word8);
        w.u32(self.bitmap_bit_count);
        for &b in &self.key_bitmap {
            w.u32(b);
        }
        if self.game == Game::Mp1 {
            w.u32(self.ignored_word);
        }
        w.u32(self.channels.len() as u32);
        for c in &self.channels {
            match self.game {
                Game::Mp1 => w.u32(c.bone_id),
                Game::Mp2 => w.u8(c.bone_id as u8),
            }
            write_block(w, &c.rotation);
            write_block(w, &c.translation);
            if self.game == Game::Mp2 {
                write_block(w, &c.scale);
            }
        }
        for &b in &self.bitstream {
            w.u32(b);
        }
        w.bytes(&self.trailing);
    }

    /// Offset of the bitmap's bit count.
    pub fn bitmap_count_offset(&self) -> usize {
        match self.game {
            Game::Mp1 => BITMAP_COUNT_OFFSET,
            Game::Mp2 => MP2_BITMAP_COUNT_OFFSET,
        }
    }

    /// Offset of the first bitmap word.
    pub fn bitmap_offset(&self) -> usize {
        self.bitmap_count_offset() + 4
    }

    /// File offsets of the fields after the bitmap.
    pub fn offsets(&self) -> V2Offsets {
        let ignored_word = self.bitmap_offset() + 4 * self.key_bitmap.len();
        let channel_count = match self.game {
            Game::Mp1 => ignored_word + 4,
            Game::Mp2 => ignored_word,
        };
        let mut at = channel_count + 4;
        let mut descriptors = Vec::with_capacity(self.channels.len());
        for c in &self.channels {
            descriptors.push(at);
            at += c.size(self.game);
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

    /// The bytes the engine copies into its scratch buffer (spec §4.8, §9.1: "Need").
    pub fn scratch_need(&self) -> u64 {
        let desc: usize = self.channels.iter().map(|c| c.size(self.game)).sum();
        let header = match self.game {
            Game::Mp1 => 36,
            Game::Mp2 => 40,
        };
        header
            + 4
            + 4 * self.key_bitmap.len() as u64
            + 4
            + desc as u64
            + 4 * self.bitstream.len() as u64
    }

    /// What the file's scratch field holds when Retro's tools write it: Need + 12 (MP1, §4.8)
    /// or Need + 2 (MP2, §9.1). Encoders write this.
    pub fn standard_scratch_size(&self) -> u64 {
        self.scratch_need()
            + match self.game {
                Game::Mp1 => 12,
                Game::Mp2 => 2,
            }
    }

    /// Checks that the descriptors can be decoded: no width exceeds 32 bits, and in MP1 every
    /// channel has a rotation block.
    pub fn check_decodable(&self) -> Result<()> {
        let off = self.offsets();
        for (i, c) in self.channels.iter().enumerate() {
            if c.rotation.is_none() && self.game == Game::Mp1 {
                return Err(Error::BadValue {
                    field: "descriptor rotation key count",
                    offset: off.descriptors[i] + 4,
                    reason: format!(
                        "channel {i} (bone {}) has no rotation; the MP1 decoder reads rotation fields for every channel",
                        c.bone_id
                    ),
                });
            }
            for block in [Block::Rotation, Block::Translation, Block::Scale] {
                let Some(b) = c.block(block) else { continue };
                for (j, comp) in b.components.iter().enumerate() {
                    if comp.bits > 32 {
                        return Err(Error::BadValue {
                            field: "bit count",
                            offset: off.descriptors[i] + c.bit_count_offset(self.game, block, j),
                            reason: format!(
                                "channel {i} {} component {j} has {} bits; at most 32 are possible",
                                block.name(),
                                comp.bits
                            ),
                        });
                    }
                }
            }
        }
        Ok(())
    }
}

/// MP2 rules a strict reader enforces (spec §9.1): the first channel has rotation (its count is
/// the key count K), and every other count is 0 or K.
fn check_mp2_counts(channels: &[ChannelDescriptor], channel_count_at: usize) -> Result<()> {
    let Some(first) = channels.first() else {
        return Ok(());
    };
    let first_at = channel_count_at + 4;
    let Some(k) = first.rotation.map(|b| b.key_count) else {
        return Err(Error::BadValue {
            field: "descriptor rotation key count",
            offset: first_at + first.count_offset(Game::Mp2, Block::Rotation),
            reason: "the first channel has no rotation; its rotation count is the file's key count"
                .into(),
        });
    };
    let mut at = first_at;
    for (i, c) in channels.iter().enumerate() {
        for block in [Block::Rotation, Block::Translation, Block::Scale] {
            if let Some(b) = c.block(block).filter(|b| b.key_count != k) {
                return Err(Error::Inconsistent {
                    field: "descriptor key count",
                    offset: at + c.count_offset(Game::Mp2, block),
                    reason: format!(
                        "channel {i} {} has {} keys, but the first channel's rotation has {k}",
                        block.name(),
                        b.key_count
                    ),
                });
            }
        }
        at += c.size(Game::Mp2);
    }
    Ok(())
}
