//! Laying out new PAKs (§1.10): [`Pak::build`] and [`Pak::with_replaced`].

use super::*;

/// How [`Pak::build`] and [`Pak::with_replaced`] store a resource.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Compression {
    /// The raw bytes, flag 0.
    Stored,
    /// `u32 size` + a zlib stream (level 9), flag 1: MP1 only.
    Zlib,
    /// `u32 size` + one LZO1X segment per 0x4000-byte piece (§2.2), flag 1: MP2 only.
    Lzo,
    /// The game's compression where §1.8's rule (MP2: §2.1's, with SPSC and SRSC) asks for
    /// it: always for TXTR CMDL CSKR ANCS ANIM FONT, from 0x400 bytes for the particle types,
    /// never otherwise; and only if it saves at least one 32-byte block (PWE).
    Auto,
}

/// A resource to lay out with [`Pak::build`].
#[derive(Debug, Clone, Copy)]
pub struct NewResource<'a> {
    /// The resource type (one of [`ENGINE_TYPES`]).
    pub kind: FourCC,
    /// The resource id.
    pub id: u32,
    /// The uncompressed resource bytes.
    pub data: &'a [u8],
    /// How to store it.
    pub compression: Compression,
}

impl Pak {
    /// Lays out a new PAK following §1.10: header `00030005 00000000`, the names, the table,
    /// zero padding to 32, then one block per resource in order, each 0xFF-padded to 32.
    /// Rejects types outside [`ENGINE_TYPES`], compressing a [`NEVER_COMPRESSED`] type, and
    /// blocks or offsets beyond the engine's limits.
    pub fn build(
        game: Game,
        names: Vec<NamedResource>,
        resources: &[NewResource<'_>],
    ) -> Result<Pak> {
        let mut blocks = Vec::with_capacity(resources.len());
        for (i, res) in resources.iter().enumerate() {
            if !res.kind.is_engine_type_of(game) {
                return Err(Error::InvalidInput(format!(
                    "resource {i}: type {:?} is not one of the {} engine's {} types",
                    res.kind.as_str(),
                    game.title(),
                    engine_types(game).len()
                )));
            }
            let (flag, block) = encode_block(game, res.kind, res.data, res.compression)?;
            blocks.push((flag, res.kind, res.id, Cow::Owned(block)));
        }
        layout(game, PAK_VERSION, 0, names, blocks)
    }

    /// A new PAK with entry `index`'s data replaced, laid out anew as [`Pak::build`] does. Every
    /// other entry keeps its type, id, raw flag and stored block bytes; names, table order and
    /// the second header word are kept. A stored block gets 0xFF padding to 32 bytes, so
    /// [`Pak::resource_data`] returns `data` followed by that padding; a compressed one
    /// returns exactly `data`.
    pub fn with_replaced(
        &self,
        index: usize,
        data: &[u8],
        compression: Compression,
    ) -> Result<Pak> {
        let target = *self.entry(index)?;
        let mut blocks = Vec::with_capacity(self.resources.len());
        for (i, e) in self.resources.iter().enumerate() {
            if i == index {
                let (flag, block) = encode_block(self.game, target.kind, data, compression)?;
                blocks.push((flag, e.kind, e.id, Cow::Owned(block)));
            } else {
                blocks.push((
                    e.compressed_flag,
                    e.kind,
                    e.id,
                    Cow::Borrowed(self.block(i)?),
                ));
            }
        }
        layout(
            self.game,
            self.version,
            self.unused,
            self.names.clone(),
            blocks,
        )
    }
}

/// One block to lay out: raw flag, type, id and the block bytes before padding.
type Block<'a> = (u32, FourCC, u32, Cow<'a, [u8]>);

/// The §1.10 layout: tables, zero gap to 32, blocks in table order padded with 0xFF to 32.
pub(crate) fn layout(
    game: Game,
    version: u32,
    unused: u32,
    names: Vec<NamedResource>,
    blocks: Vec<Block<'_>>,
) -> Result<Pak> {
    let too_many = |what: &str| Error::InvalidInput(format!("too many {what} for a PAK"));
    u32::try_from(names.len()).map_err(|_| too_many("names"))?;
    u32::try_from(blocks.len()).map_err(|_| too_many("resources"))?;
    let mut table_end = 8 + 4 + 4 + ENTRY_SIZE * blocks.len();
    for n in &names {
        u32::try_from(n.name.len()).map_err(|_| too_many("name bytes"))?;
        table_end += NAME_MIN_SIZE + n.name.len();
    }
    let first = round_up_32(table_end);
    let mut data = vec![0u8; first - table_end];
    let mut resources = Vec::with_capacity(blocks.len());
    for (i, (flag, kind, id, block)) in blocks.into_iter().enumerate() {
        let offset = table_end + data.len();
        let size = round_up_32(block.len());
        if size > MAX_BLOCK_SIZE as usize {
            return Err(Error::InvalidInput(format!(
                "resource {i} ({kind} 0x{id:08X}): a block of {size} bytes exceeds the engine's \
                 {MAX_BLOCK_SIZE}"
            )));
        }
        if offset as u64 >= MAX_OFFSET {
            return Err(Error::InvalidInput(format!(
                "resource {i} ({kind} 0x{id:08X}) would start at 0x{offset:X}, beyond the \
                 engine's 256 MiB"
            )));
        }
        data.extend_from_slice(&block);
        data.resize(data.len() + (size - block.len()), 0xFF);
        resources.push(ResourceEntry {
            compressed_flag: flag,
            kind,
            id,
            size: size as u32,
            offset: offset as u32,
        });
    }
    Ok(Pak {
        game,
        version,
        unused,
        names,
        resources,
        data_start: table_end,
        data,
    })
}

/// Whether §1.8's rule compresses a `len`-byte resource of type `kind` (before the PWE
/// "saves a block" check).
pub fn compressed_by_default(kind: FourCC, len: usize) -> bool {
    match &kind.0 {
        b"TXTR" | b"CMDL" | b"CSKR" | b"ANCS" | b"ANIM" | b"FONT" => true,
        b"PART" | b"ELSC" | b"SWHC" | b"WPSC" | b"DPSC" | b"CRSC" | b"SPSC" | b"SRSC" => {
            len >= 0x400
        }
        _ => false,
    }
}

/// The flag and the unpadded block for `data` stored as `compression` asks.
pub(crate) fn encode_block(
    game: Game,
    kind: FourCC,
    data: &[u8],
    compression: Compression,
) -> Result<(u32, Vec<u8>)> {
    let compress = |data: &[u8]| match game {
        Game::Mp1 => compress_block(data),
        Game::Mp2 => compress_lzo_block(data),
    };
    match compression {
        Compression::Stored => Ok((0, data.to_vec())),
        Compression::Zlib | Compression::Lzo => {
            let wanted = if compression == Compression::Zlib {
                Game::Mp1
            } else {
                Game::Mp2
            };
            if wanted != game {
                let name = |g| if g == Game::Mp1 { "zlib" } else { "LZO" };
                return Err(Error::InvalidInput(format!(
                    "{} PAKs compress with {}, not {}",
                    game.title(),
                    name(game),
                    name(wanted)
                )));
            }
            if NEVER_COMPRESSED.contains(&kind) {
                return Err(Error::InvalidInput(format!(
                    "{kind} resources are read in parts by the engine and must stay uncompressed"
                )));
            }
            Ok((1, compress(data)?))
        }
        Compression::Auto => {
            if compressed_by_default(kind, data.len()) {
                let block = compress(data)?;
                if round_up_32(block.len()) < round_up_32(data.len()) {
                    return Ok((1, block));
                }
            }
            Ok((0, data.to_vec()))
        }
    }
}
