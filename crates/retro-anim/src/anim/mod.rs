//! ANIM files (spec §1): the version word, then a version 0 or version 2 body.

pub mod v0;
pub mod v2;
/// Engine-rule checks for ANIM files (spec §14.2, §9).
pub mod verify;

use crate::animation::Animation;
use crate::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};
use crate::game::Game;

pub use v0::AnimV0;
pub use v2::{AnimV2, Block, ChannelDescriptor, Component, KeyBlock};

/// How version 2 integers become floats (spec §4.6, §16).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DecodeMode {
    /// What the GameCube shows: FastSinR and the engine's exact f32 operation order.
    #[default]
    Engine,
    /// The C library's `sinf` in place of FastSinR, as metaforce and PrimeWorldEditor decode.
    Precise,
}

/// `CCharAnimTime` as stored in version 0 (spec §1.2): seconds and a type word. Its JSON form
/// (serde, with the `json` feature) is `{"seconds": s, "type": t}`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
pub struct CharAnimTime {
    /// Seconds.
    pub seconds: f32,
    /// 0 NonZero, 1 ZeroIncreasing, 2 ZeroSteady, 3 ZeroDecreasing, 4 Infinity.
    #[cfg_attr(feature = "json", serde(rename = "type"))]
    pub kind: u32,
}

impl CharAnimTime {
    /// The type word the engine's float constructor gives `seconds`.
    pub fn from_seconds(seconds: f32) -> Self {
        let kind = if seconds == 0.0 { 2 } else { 0 };
        CharAnimTime { seconds, kind }
    }

    pub(crate) fn read(
        r: &mut ByteReader<'_>,
        secs: &'static str,
        kind: &'static str,
    ) -> Result<Self> {
        Ok(CharAnimTime {
            seconds: r.f32(secs)?,
            kind: r.u32(kind)?,
        })
    }

    pub(crate) fn write(&self, w: &mut ByteWriter) {
        w.f32(self.seconds);
        w.u32(self.kind);
    }
}

/// A parsed ANIM file of either game: the raw layout, which writes back byte for byte.
#[derive(Debug, Clone, PartialEq)]
pub enum Anim {
    /// Version 0: plain quaternion and translation arrays.
    V0(AnimV0),
    /// Version 2: the compressed bitstream.
    V2(AnimV2),
}

impl Anim {
    /// Parses a whole ANIM file of `game` (trailing PAK padding is kept).
    pub fn parse(data: &[u8], game: Game) -> Result<Self> {
        let mut r = ByteReader::new(data);
        let version = r.u32("version")?;
        match version {
            0 => Ok(Anim::V0(AnimV0::parse_body(&mut r, game)?)),
            2 => Ok(Anim::V2(AnimV2::parse_body(&mut r, game)?)),
            found => Err(Error::UnknownVersion {
                format: "ANIM",
                offset: 0,
                found,
            }),
        }
    }

    /// Writes the file back, reproducing the parsed bytes exactly.
    pub fn write(&self) -> Vec<u8> {
        let mut w = ByteWriter::new();
        match self {
            Anim::V0(a) => {
                w.u32(0);
                a.write_body(&mut w);
            }
            Anim::V2(a) => {
                w.u32(2);
                a.write_body(&mut w);
            }
        }
        w.into_vec()
    }

    /// The format version word.
    pub fn version(&self) -> u32 {
        match self {
            Anim::V0(_) => 0,
            Anim::V2(_) => 2,
        }
    }

    /// Decodes every key to floats. Version 0 gives its stored floats in both modes.
    pub fn decode(&self, mode: DecodeMode) -> Result<Animation> {
        match self {
            Anim::V0(a) => a.decode(),
            Anim::V2(a) => a.decode(mode),
        }
    }

    /// The game whose layout the file uses.
    pub fn game(&self) -> Game {
        match self {
            Anim::V0(a) => a.game,
            Anim::V2(a) => a.game,
        }
    }

    /// Trailing bytes after the last field (normally 0xFF padding from a PAK).
    pub fn trailing(&self) -> &[u8] {
        match self {
            Anim::V0(a) => &a.trailing,
            Anim::V2(a) => &a.trailing,
        }
    }
}
