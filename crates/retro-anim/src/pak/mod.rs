//! PAK archives of MP1 and MP2 (CONTAINERS.md §1, §2): the name table, the resource table, the
//! data blocks, decompression bounded by the stored size (zlib for MP1, segmented LZO1X for MP2,
//! see [`compression`]), and a writer that follows the §1.10 checklist. The container is the
//! same in both games; the [`Game`] given to [`Pak::parse`] says how compressed blocks read.
//!
//! An unmodified parse writes back byte for byte (§1.11): the data area after the resource table
//! is kept verbatim, so stored compressed streams, 0xFF padding, gaps and odd layouts survive.
//! Editing ([`Pak::with_replaced`], [`Pak::build`]) lays the file out anew, as retail does.
//!
//! ```
//! use retro_anim::pak::{Compression, FourCC, NamedResource, NewResource, Pak};
//! let bytes = include_bytes!("../../../../tests-data/vectors-character/pak_spec_minimal.pak");
//! let pak = Pak::parse(bytes, retro_anim::Game::Mp1)?;
//! assert_eq!(pak.write(), bytes.to_vec()); // byte-exact
//! assert_eq!(&pak.resource_data(0)?[..4], b"ABCD");
//! let edited = pak.with_replaced(0, b"a new texture", Compression::Zlib)?;
//! assert_eq!(&*edited.resource_data(0)?, b"a new texture");
//! let echoes = include_bytes!("../../../../tests-data/vectors-echoes-character/pak_spec_minimal.pak");
//! assert_eq!(retro_anim::pak::sniff_game(echoes), Some(retro_anim::Game::Mp2));
//! let pak = Pak::parse(echoes, retro_anim::Game::Mp2)?;
//! assert_eq!(&*pak.resource_data(0)?, b"Echoes!!");
//! # Ok::<(), retro_anim::Error>(())
//! ```

use crate::bytes::{ByteReader, ByteWriter};
use crate::check::Finding;
use crate::error::{Error, Result};
use crate::Game;
use core::fmt::{self, Write as _};
use std::borrow::Cow;
use std::io::Write as _;

mod build;
pub mod compression;
#[cfg(feature = "json")]
mod json_form;
mod tools;

pub use build::*;
pub use compression::*;
pub use tools::*;

/// The header word every MP1 (and MP2) PAK starts with (§1.2).
pub const PAK_VERSION: u32 = 0x0003_0005;

/// Largest block size the engine's 17-bit `size / 32` field holds: (2^17 − 1) × 32 (§1.6).
pub const MAX_BLOCK_SIZE: u32 = 4_194_272;

/// Offsets must stay below this: the engine keeps `offset / 32` in 23 bits (§1.6).
pub const MAX_OFFSET: u64 = 1 << 28;

/// Bytes of one resource-table entry.
const ENTRY_SIZE: usize = 20;

/// Smallest name-table entry: type, id and an empty name's length word.
const NAME_MIN_SIZE: usize = 12;

/// A four-character code, stored in reading order (`'TXTR'` = `54 58 54 52`).
#[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct FourCC(pub [u8; 4]);

impl FourCC {
    /// The code from its four bytes, for example `FourCC::new(b"TXTR")`.
    pub const fn new(b: &[u8; 4]) -> Self {
        FourCC(*b)
    }

    /// The code as text; bytes outside ASCII become U+FFFD.
    pub fn as_str(&self) -> Cow<'_, str> {
        String::from_utf8_lossy(&self.0)
    }

    /// Whether it is one of the engine's 38 resource types, exactly as the engine spells it
    /// (upper case, §1.6).
    pub fn is_engine_type(&self) -> bool {
        ENGINE_TYPES.contains(self)
    }

    /// Whether it is one of `game`'s engine types: MP1's 38 ([`ENGINE_TYPES`]) or MP2's 46
    /// ([`MP2_ENGINE_TYPES`], which has no EVNT).
    pub fn is_engine_type_of(&self, game: Game) -> bool {
        engine_types(game).contains(self)
    }
}

impl fmt::Display for FourCC {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.as_str())
    }
}

impl std::str::FromStr for FourCC {
    type Err = Error;

    /// Exactly four bytes of text, as written (`"ANIM"`).
    fn from_str(s: &str) -> Result<Self> {
        <[u8; 4]>::try_from(s.as_bytes())
            .map(FourCC)
            .map_err(|_| Error::InvalidInput(format!("resource type {s:?} is not four characters")))
    }
}

impl fmt::Debug for FourCC {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "FourCC({:?})", self.as_str())
    }
}

/// The 38 resource types of the MP1 engine's factory table (§1.6, ASM `CFactoryMgr.s`).
pub const ENGINE_TYPES: [FourCC; 38] = {
    const NAMES: [&[u8; 4]; 38] = [
        b"CLSN", b"CMDL", b"CSKR", b"ANIM", b"CINF", b"TXTR", b"PLTT", b"FONT", b"ANCS", b"EVNT",
        b"MADF", b"MLVL", b"MREA", b"MAPW", b"MAPA", b"SAVW", b"SAVA", b"PART", b"WPSC", b"SWHC",
        b"DPSC", b"ELSC", b"CRSC", b"AFSM", b"DCLN", b"AGSC", b"ATBL", b"CSNG", b"STRG", b"SCAN",
        b"PATH", b"DGRP", b"HMAP", b"CTWK", b"FRME", b"HINT", b"MAPU", b"DUMB",
    ];
    let mut t = [FourCC([0; 4]); 38];
    let mut i = 0;
    while i < 38 {
        t[i] = FourCC(*NAMES[i]);
        i += 1;
    }
    t
};

/// The 46 resource types of the MP2 engine's factory table (§2.1, DEC2 `CFactoryMgr`).
pub const MP2_ENGINE_TYPES: [FourCC; 46] = {
    const NAMES: [&[u8; 4]; 46] = [
        b"CLSN", b"CSPP", b"CMDL", b"CSKR", b"ANIM", b"CINF", b"TXTR", b"PLTT", b"FONT", b"ANCS",
        b"ANMS", b"MADF", b"MLVL", b"MREA", b"MAPW", b"MAPA", b"SAVW", b"SAVA", b"PART", b"WPSC",
        b"SWHC", b"DPSC", b"ELSC", b"CRSC", b"SPSC", b"SRSC", b"AFSM", b"DCLN", b"AGSC", b"ATBL",
        b"CSNG", b"STRG", b"SCAN", b"PATH", b"DGRP", b"HMAP", b"PTLA", b"STLC", b"EGMC", b"RULE",
        b"FSM2", b"CTWK", b"FRME", b"HINT", b"MAPU", b"DUMB",
    ];
    let mut t = [FourCC([0; 4]); 46];
    let mut i = 0;
    while i < 46 {
        t[i] = FourCC(*NAMES[i]);
        i += 1;
    }
    t
};

/// The engine types of `game`.
pub fn engine_types(game: Game) -> &'static [FourCC] {
    match game {
        Game::Mp1 => &ENGINE_TYPES,
        Game::Mp2 => &MP2_ENGINE_TYPES,
    }
}

/// Which game a PAK's bytes belong to, where they tell: the first compressed entry's block
/// (a zlib header is MP1, an LZO segment MP2), else a type only one game has (EVNT is MP1;
/// CSPP, ANMS, SPSC, SRSC, PTLA, STLC, EGMC, RULE, FSM2 are MP2). None when the bytes are not a
/// PAK or do not tell (the container is the same in both games).
pub fn sniff_game(bytes: &[u8]) -> Option<Game> {
    let pak = Pak::parse(bytes, Game::Mp1).ok()?;
    for (i, e) in pak.resources.iter().enumerate() {
        if !e.is_compressed() {
            continue;
        }
        let block = pak.block(i).ok()?;
        if let Some(&[cmf, flg]) = block.get(4..6) {
            if cmf & 0x0F == 8 && (u16::from(cmf) << 8 | u16::from(flg)) % 31 == 0 {
                return Some(Game::Mp1);
            }
        }
        if looks_like_lzo_block(block) {
            return Some(Game::Mp2);
        }
    }
    Game::the_only_fit(|game| {
        pak.resources
            .iter()
            .any(|e| e.kind.is_engine_type_of(game) && !e.kind.is_engine_type_of(other_game(game)))
    })
}

fn other_game(game: Game) -> Game {
    match game {
        Game::Mp1 => Game::Mp2,
        Game::Mp2 => Game::Mp1,
    }
}

/// Types some consumers read in raw parts, which must stay uncompressed (§1.6, §1.10 item 7).
pub const NEVER_COMPRESSED: [FourCC; 4] = [
    FourCC(*b"MREA"),
    FourCC(*b"CTWK"),
    FourCC(*b"MAPA"),
    FourCC(*b"FRME"),
];

/// One entry of the named-resource table (§1.3).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NamedResource {
    /// The resource type.
    pub kind: FourCC,
    /// The resource id.
    pub id: u32,
    /// The name bytes (no terminator; raw, so round trips are exact).
    pub name: Vec<u8>,
}

impl NamedResource {
    /// The name as text; bytes that are not UTF-8 become U+FFFD.
    pub fn name_str(&self) -> Cow<'_, str> {
        String::from_utf8_lossy(&self.name)
    }
}

/// One 20-byte entry of the resource table (§1.4), as stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ResourceEntry {
    /// +0x00: 0 = stored, any other value = zlib (kept raw for byte-exact output).
    pub compressed_flag: u32,
    /// +0x04: the resource type.
    pub kind: FourCC,
    /// +0x08: the resource id.
    pub id: u32,
    /// +0x0C: bytes the block occupies, padding included.
    pub size: u32,
    /// +0x10: file offset of the block.
    pub offset: u32,
}

impl ResourceEntry {
    /// Whether the block holds a zlib stream (the engine tests `compressed != 0`).
    pub fn is_compressed(&self) -> bool {
        self.compressed_flag != 0
    }
}

/// A parsed MP1 PAK. The fields are private so that the tables and the kept data area cannot
/// drift apart; edits go through [`Pak::with_replaced`] and [`Pak::build`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Pak {
    game: Game,
    version: u32,
    unused: u32,
    names: Vec<NamedResource>,
    resources: Vec<ResourceEntry>,
    /// File offset where `data` starts: the end of the resource table.
    data_start: usize,
    /// Everything after the resource table, verbatim (gap, blocks, anything between or after).
    data: Vec<u8>,
}

fn round_up_32(x: usize) -> usize {
    x.div_ceil(32).saturating_mul(32)
}

impl Pak {
    /// Parses a whole PAK. Fails on a wrong header word, a count the file cannot hold, or an
    /// entry whose block lies outside the data area; engine limits that do not stop reading
    /// (alignment, sizes, types) are left to [`Pak::validate`].
    pub fn parse(data: &[u8], game: Game) -> Result<Self> {
        let mut r = ByteReader::new(data);
        let version = r.u32("PAK version")?;
        if version != PAK_VERSION {
            return Err(Error::UnknownVersion {
                format: "PAK",
                offset: 0,
                found: version,
            });
        }
        let unused = r.u32("PAK unused header word")?;
        let names = r.list("name count", NAME_MIN_SIZE, |r| {
            let kind = FourCC(r.take(4, "name type")?.try_into().unwrap_or_default());
            let id = r.u32("name id")?;
            let len_off = r.offset();
            let len = r.u32("name length")?;
            let len = usize::try_from(len).map_err(|_| Error::CountTooLarge {
                field: "name length",
                offset: len_off,
                count: u64::from(len),
                max: r.remaining() as u64,
            })?;
            let name = r.take(len, "name")?.to_vec();
            Ok(NamedResource { kind, id, name })
        })?;
        let resources = r.list("resource count", ENTRY_SIZE, |r| {
            let compressed_flag = r.u32("resource compressed flag")?;
            let kind = FourCC(r.take(4, "resource type")?.try_into().unwrap_or_default());
            let id = r.u32("resource id")?;
            let size = r.u32("resource size")?;
            let offset = r.u32("resource offset")?;
            Ok(ResourceEntry {
                compressed_flag,
                kind,
                id,
                size,
                offset,
            })
        })?;
        let data_start = r.offset();
        let pak = Pak {
            game,
            version,
            unused,
            names,
            resources,
            data_start,
            data: r.rest().to_vec(),
        };
        for i in 0..pak.resources.len() {
            pak.block(i)?;
        }
        Ok(pak)
    }

    /// Writes the file: the header, both tables and the kept data area. For an unmodified
    /// parse this is the input, byte for byte.
    pub fn write(&self) -> Vec<u8> {
        let mut w = ByteWriter::new();
        self.write_tables(&mut w);
        w.bytes(&self.data);
        w.into_vec()
    }

    fn write_tables(&self, w: &mut ByteWriter) {
        w.u32(self.version);
        w.u32(self.unused);
        w.u32(self.names.len() as u32);
        for n in &self.names {
            w.bytes(&n.kind.0);
            w.u32(n.id);
            w.u32(n.name.len() as u32);
            w.bytes(&n.name);
        }
        w.u32(self.resources.len() as u32);
        for e in &self.resources {
            w.u32(e.compressed_flag);
            w.bytes(&e.kind.0);
            w.u32(e.id);
            w.u32(e.size);
            w.u32(e.offset);
        }
    }

    /// The game whose compression the compressed entries use (zlib for MP1, LZO for MP2).
    pub fn game(&self) -> Game {
        self.game
    }

    /// The header word (always [`PAK_VERSION`] for a parsed file).
    pub fn version(&self) -> u32 {
        self.version
    }

    /// The second header word (0 in retail; read and ignored by the engine).
    pub fn unused(&self) -> u32 {
        self.unused
    }

    /// The named-resource table, in file order.
    pub fn names(&self) -> &[NamedResource] {
        &self.names
    }

    /// The resource table, in file order.
    pub fn resources(&self) -> &[ResourceEntry] {
        &self.resources
    }

    /// File offset just past the resource table.
    pub fn table_end(&self) -> usize {
        self.data_start
    }

    /// Bytes between the end of the resource table and the first block (the lowest offset);
    /// the whole rest of the file when there is no resource.
    pub fn header_gap(&self) -> usize {
        self.resources
            .iter()
            .map(|e| (e.offset as usize).saturating_sub(self.data_start))
            .min()
            .unwrap_or(self.data.len())
    }

    /// The index of the first entry with this type and id.
    pub fn find(&self, kind: FourCC, id: u32) -> Option<usize> {
        self.resources
            .iter()
            .position(|e| e.kind == kind && e.id == id)
    }

    /// The first entry with this id, whatever its type.
    pub fn find_id(&self, id: u32) -> Option<usize> {
        self.resources.iter().position(|e| e.id == id)
    }

    /// The first named entry whose name equals `name` ignoring ASCII case, as the engine's
    /// `GetResIdByName` looks names up (§1.9).
    pub fn find_name(&self, name: &str) -> Option<&NamedResource> {
        self.names
            .iter()
            .find(|n| n.name.eq_ignore_ascii_case(name.as_bytes()))
    }

    /// The stored block of entry `index`: `size` bytes at `offset`, padding included.
    pub fn block(&self, index: usize) -> Result<&[u8]> {
        let e = self.entry(index)?;
        let start = (e.offset as usize).checked_sub(self.data_start);
        let block = start.and_then(|s| self.data.get(s..s.checked_add(e.size as usize)?));
        block.ok_or_else(|| Error::BadValue {
            field: "resource offset",
            offset: self.entry_offset(index) + 16,
            reason: format!(
                "resource {index} ({} 0x{:08X}) block 0x{:X}+0x{:X} lies outside the data area \
                 0x{:X}..0x{:X}",
                e.kind,
                e.id,
                e.offset,
                e.size,
                self.data_start,
                self.data_start + self.data.len()
            ),
        })
    }

    /// The resource bytes of entry `index`: the inflated data of a compressed entry (exactly its
    /// stored uncompressed size), or the whole block, padding included, of a stored one.
    pub fn resource_data(&self, index: usize) -> Result<Cow<'_, [u8]>> {
        let e = self.entry(index)?;
        let block = self.block(index)?;
        if !e.is_compressed() {
            return Ok(Cow::Borrowed(block));
        }
        let at = e.offset as usize;
        // MP2 errors name the resource: its segments' offsets alone do not.
        let data = match self.game {
            Game::Mp1 => inflate_block(block, at)?,
            Game::Mp2 => {
                decompress_lzo_block(block, at)
                    .map_err(|err| in_resource(err, index, e))?
                    .data
            }
        };
        Ok(Cow::Owned(data))
    }

    /// The LZO segments of a compressed MP2 entry (None for stored entries and MP1 PAKs).
    pub fn segments(&self, index: usize) -> Result<Option<Vec<Segment>>> {
        let e = self.entry(index)?;
        if self.game != Game::Mp2 || !e.is_compressed() {
            return Ok(None);
        }
        let block = self.block(index)?;
        decompress_lzo_block(block, e.offset as usize)
            .map(|b| Some(b.segments))
            .map_err(|err| in_resource(err, index, e))
    }

    fn entry(&self, index: usize) -> Result<&ResourceEntry> {
        self.resources.get(index).ok_or_else(|| {
            Error::InvalidInput(format!(
                "resource index {index}, but the PAK has {} resources",
                self.resources.len()
            ))
        })
    }

    /// File offset of resource-table entry `index`.
    pub fn entry_offset(&self, index: usize) -> usize {
        let table = self
            .data_start
            .saturating_sub(ENTRY_SIZE.saturating_mul(self.resources.len()));
        table.saturating_add(ENTRY_SIZE.saturating_mul(index))
    }

    /// Checks the engine limits of §1.6 and §1.7 that parsing does not enforce: offsets and
    /// sizes multiples of 32, sizes below 4 MiB, offsets below 256 MiB, engine FourCCs in upper
    /// case, compressed blocks that inflate to exactly their stored size, names that have a
    /// resource entry. Findings come in file order.
    pub fn validate(&self) -> Vec<Finding> {
        let mut out = Vec::new();
        let mut name_off = 12;
        for n in &self.names {
            if self.find(n.kind, n.id).is_none() {
                out.push(Finding::error(
                    "name-without-resource",
                    name_off,
                    format!(
                        "name {} ({} 0x{:08X}) has no resource entry",
                        crate::text::string(&n.name_str()),
                        n.kind,
                        n.id
                    ),
                ));
            }
            name_off += NAME_MIN_SIZE + n.name.len();
        }
        for (i, e) in self.resources.iter().enumerate() {
            let at = self.entry_offset(i);
            let what = format!("resource {i} ({} 0x{:08X})", e.kind, e.id);
            let mut push = |rule: &'static str, offset: usize, message: String| {
                out.push(Finding::error(rule, offset, message));
            };
            if !e.kind.is_engine_type_of(self.game) {
                let upper = FourCC(e.kind.0.map(|b| b.to_ascii_uppercase()));
                if upper.is_engine_type_of(self.game) {
                    push(
                        "fourcc-case",
                        at + 4,
                        format!("{what}: type is not upper case (the engine's table is)"),
                    );
                } else {
                    push(
                        "fourcc-unknown",
                        at + 4,
                        format!(
                            "{what}: type is not one of the {} engine's {} types, so it is misread",
                            self.game.title(),
                            engine_types(self.game).len()
                        ),
                    );
                }
            }
            if e.size % 32 != 0 {
                push(
                    "size-alignment",
                    at + 12,
                    format!(
                        "{what}: size 0x{:X} is not a multiple of 32 (the engine drops the rest)",
                        e.size
                    ),
                );
            }
            if e.size > MAX_BLOCK_SIZE {
                push(
                    "size-limit",
                    at + 12,
                    format!(
                        "{what}: size {} exceeds the engine's {MAX_BLOCK_SIZE} bytes",
                        e.size
                    ),
                );
            }
            if e.offset % 32 != 0 {
                push(
                    "offset-alignment",
                    at + 16,
                    format!("{what}: offset 0x{:X} is not a multiple of 32", e.offset),
                );
            }
            if u64::from(e.offset) >= MAX_OFFSET {
                push(
                    "offset-limit",
                    at + 16,
                    format!(
                        "{what}: offset 0x{:X} is beyond the engine's 256 MiB",
                        e.offset
                    ),
                );
            }
            if e.is_compressed() {
                if let Err(err) = self.resource_data(i) {
                    match self.game {
                        Game::Mp1 => push("zlib", e.offset as usize, format!("{what}: {err}")),
                        Game::Mp2 => push("lzo", e.offset as usize, format!("{err}")),
                    }
                }
            }
        }
        out
    }
}

/// SHA-256 of `data`, for the listing's checksums.
pub fn sha256(data: &[u8]) -> [u8; 32] {
    use sha2::Digest;
    sha2::Sha256::digest(data).into()
}

/// [`sha256`] as 64 lower-case hex digits.
pub fn sha256_hex(data: &[u8]) -> String {
    let mut s = String::with_capacity(64);
    for b in sha256(data) {
        let _ = write!(s, "{b:02x}");
    }
    s
}

/// Names the resource in an error raised while decoding its block.
fn in_resource(e: Error, index: usize, entry: &ResourceEntry) -> Error {
    e.within(&format!(
        "resource {index} ({} 0x{:08X})",
        entry.kind, entry.id
    ))
}

#[cfg(test)]
mod tests;
