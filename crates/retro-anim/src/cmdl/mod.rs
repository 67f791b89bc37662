//! CMDL models, MP1 geometry (containers spec §5): the header, the data sections, the material
//! sets (the words geometry needs parsed, the rest kept raw), the vertex arrays, the surfaces
//! and their GX display lists, decoded into triangles and into a [`Mesh`] an exporter can use.
//!
//! ```
//! use retro_anim::cmdl::Cmdl;
//! let bytes = include_bytes!("../../../../tests-data/vectors-character/cmdl_spec_minimal.cmdl");
//! let cmdl = Cmdl::parse(bytes, retro_anim::Game::Mp1)?;
//! assert_eq!(cmdl.write(), bytes.to_vec()); // byte-exact
//! let mesh = cmdl.mesh()?;
//! assert_eq!(mesh.surfaces[0].triangles, vec![[0, 1, 2]]);
//! assert_eq!(mesh.surfaces[0].vertices[1].position, [1.0, 0.0, 0.0]);
//! # Ok::<(), retro_anim::Error>(())
//! ```
//!
//! Parsing decodes every display list and checks every index against its array, so a parsed
//! model draws without out-of-range reads. Display lists are decoded with the vertex attribute
//! flags of material set 0, the set the engine draws with by default.

use crate::bytes::{ByteReader, ByteWriter};
use crate::check::Finding;
use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::Game;
use std::collections::HashMap;

mod check;
mod display_list;
#[cfg(feature = "json")]
mod json_form;
mod material;
mod mesh;
mod surface;
mod vertex;

pub use display_list::*;
pub use material::*;
pub use mesh::*;
pub use surface::*;
pub use vertex::*;

/// The magic word at 0x00 (the engine does not check it).
pub const MAGIC: u32 = 0xDEAD_BABE;

/// Model flag set by tools for skinned models (the engine ignores it).
pub const FLAG_SKINNED: u32 = 0x1;

/// Model flag: normals are stored as s16 with 14 fractional bits.
pub const FLAG_SHORT_NORMALS: u32 = 0x2;

/// Model flag: a short-UV section follows the float UVs.
pub const FLAG_SHORT_UVS: u32 = 0x4;

/// Material flag (bit 13): TEX0 of this material's vertices indexes the short-UV array.
pub const MATERIAL_LIGHTMAP_UVS: u32 = 0x2000;

/// Divisor of a stored s16 normal component (14 fractional bits).
pub const SHORT_NORMAL_SCALE: f32 = 16384.0;

/// Divisor of a stored u16 UV component (15 fractional bits, unsigned).
pub const SHORT_UV_SCALE: f32 = 32768.0;

/// Surface header bytes before the extra data.
pub const SURFACE_FIXED_SIZE: usize = 0x2C;

/// Bit 31 of the surface word at 0x10; the low 31 bits are the display-list size.
const NORMAL_HINT_BIT: u32 = 0x8000_0000;

/// Bytes a material needs before its raw body: flags, texture count, VA flags, group index.
const MATERIAL_MIN_SIZE: usize = 16;

/// Number of vertex attributes the MP1 engine applies (POS, NRM, CLR0, CLR1, TEX0–TEX6).
pub const ATTRIBUTE_COUNT: usize = 11;
/// Slots of a [`VertexIndices`]: MP2's twelve 2-bit attributes (TEX7 added) and its eight
/// matrix indices.
pub const SLOT_COUNT: usize = 20;

fn round_up_32(x: usize) -> usize {
    x.saturating_add(31) & !31
}

/// A parsed MP1 CMDL; writes back byte for byte.
///
/// The arrays hold every entry their section has room for, including entries the 32-byte
/// padding makes up; [`Cmdl::counts`] gives the counts the display lists use.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cmdl {
    /// The game whose layout the file uses (version 2 is MP1, version 4 MP2).
    pub game: Game,
    /// 0x00: magic, normally [`MAGIC`] (kept as stored).
    pub magic: u32,
    /// 0x04: version; 2 for MP1 (1 is read too: it has no material-set count).
    pub version: u32,
    /// 0x08: model flags ([`FLAG_SHORT_NORMALS`], [`FLAG_SHORT_UVS`], [`FLAG_SKINNED`]).
    pub flags: u32,
    /// 0x0C: bounding box minimum.
    pub bounds_min: Vec3,
    /// 0x18: bounding box maximum.
    pub bounds_max: Vec3,
    /// Bytes between the section-size table and the first section (zero padding to 32).
    pub header_padding: Vec<u8>,
    /// The material sets (the first is the one drawn by default).
    pub material_sets: Vec<MaterialSet>,
    /// Bind-pose positions.
    pub positions: Vec<Vec3>,
    /// Normals in their stored form.
    pub normals: NormalArray,
    /// RGBA8 colours.
    pub colors: Vec<[u8; 4]>,
    /// f32 UVs.
    pub float_uvs: Vec<[f32; 2]>,
    /// u16 UVs (15 fractional bits); present when the model flag [`FLAG_SHORT_UVS`] is set.
    pub short_uvs: Option<Vec<[u16; 2]>>,
    /// Tail bytes of each array section.
    pub array_padding: ArrayPadding,
    /// The surface table's end offsets as stored (tools' data; the engine ignores them).
    pub surface_end_offsets: Vec<u32>,
    /// Bytes after the surface table's offsets up to its section end.
    pub surface_table_padding: Vec<u8>,
    /// The surfaces, one section each.
    pub surfaces: Vec<Surface>,
    /// Sections after the last surface (none in well-formed files), kept raw.
    pub extra_sections: Vec<Vec<u8>>,
    /// Bytes after the last section (PAK padding), kept verbatim.
    pub trailing: Vec<u8>,
}

/// A reader over `data[..end]` positioned at `start`, so reads report file offsets and stop
/// at the section end.
fn section_reader(data: &[u8], start: usize, end: usize) -> ByteReader<'_> {
    let mut r = ByteReader::new(data.get(..end).unwrap_or(data));
    let _ = r.take(start.min(end), "section start");
    r
}

/// Adds the section to an error raised inside it: running out of bytes there is the section
/// ending early, not the file.
fn in_section(e: Error, what: &str) -> Error {
    match e {
        Error::UnexpectedEof {
            field,
            offset,
            needed,
            available,
        } => Error::Inconsistent {
            field,
            offset,
            reason: format!(
                "{what} ends before this field: it needs {needed} bytes, {available} are left in the section"
            ),
        },
        Error::CountTooLarge {
            field,
            offset,
            count,
            max,
        } => Error::Inconsistent {
            field,
            offset,
            reason: format!("{what}: the count is {count}, but the rest of the section holds at most {max}"),
        },
        other => other.within(what),
    }
}

fn read_vec3(r: &mut ByteReader<'_>, field: &'static str) -> Result<Vec3> {
    Ok([r.f32(field)?, r.f32(field)?, r.f32(field)?])
}

impl Cmdl {
    /// Parses a whole CMDL: header, every section, and every surface's display list (decoded
    /// with material set 0 and checked against the arrays). Bytes after the last section are
    /// kept as [`Cmdl::trailing`].
    pub fn parse(data: &[u8], game: Game) -> Result<Self> {
        let mut r = ByteReader::new(data);
        let magic = r.u32("CMDL magic")?;
        let version = r.u32("CMDL version")?;
        let known = match game {
            Game::Mp1 => version == 1 || version == 2,
            // Version 3 is the Echoes demo, 4 the game (§6.2).
            Game::Mp2 => version == 3 || version == 4,
        };
        if !known {
            return Err(Error::UnknownVersion {
                format: "CMDL",
                offset: 4,
                found: version,
            });
        }
        let flags = r.u32("CMDL flags")?;
        let bounds_min = read_vec3(&mut r, "CMDL bounds")?;
        let bounds_max = read_vec3(&mut r, "CMDL bounds")?;
        let n = r.count("CMDL section count", 4)?;
        let (set_count, set_count_at) = if version >= 2 {
            let at = r.offset();
            (r.u32("CMDL material set count")? as usize, at)
        } else {
            (1, 0x24)
        };
        let sizes_at = r.offset();
        let mut sizes = Vec::with_capacity(n);
        for _ in 0..n {
            sizes.push(r.u32("CMDL section size")? as usize);
        }
        let table_end = r.offset();
        let header_padding = r
            .take(round_up_32(table_end) - table_end, "CMDL header padding")?
            .to_vec();
        let has_short_uvs = flags & FLAG_SHORT_UVS != 0;
        // Checked before the sets are allocated (version 1 has no count word to blame).
        if version >= 2 && set_count > n {
            return Err(Error::Inconsistent {
                field: "CMDL material set count",
                offset: set_count_at,
                reason: format!("{set_count} material sets, but only {n} sections"),
            });
        }
        let table_index = set_count + 4 + usize::from(has_short_uvs);
        if table_index >= n {
            return Err(Error::Inconsistent {
                field: "CMDL section count",
                offset: 0x24,
                reason: format!(
                    "{n} sections, but {set_count} material set(s), the vertex arrays and the surface table need {}",
                    table_index + 1
                ),
            });
        }
        let name = |i: usize| -> String {
            if i < set_count {
                format!("material set {i}")
            } else if i == table_index {
                "surface table".into()
            } else if i > table_index {
                format!("surface {}", i - table_index - 1)
            } else {
                let k = i - set_count;
                ["positions", "normals", "colors", "float UVs", "short UVs"]
                    .get(k)
                    .copied()
                    .unwrap_or("?")
                    .into()
            }
        };
        // Every section must lie inside the file before any is read.
        let mut bounds = Vec::with_capacity(n);
        let mut pos = r.offset();
        for (i, &size) in sizes.iter().enumerate() {
            let end = pos.saturating_add(size);
            if end > data.len() {
                return Err(Error::Inconsistent {
                    field: "CMDL section size",
                    offset: sizes_at + 4 * i,
                    reason: format!(
                        "section {i} ({}, {size} bytes at 0x{pos:X}) runs past the end of the file ({} bytes)",
                        name(i),
                        data.len()
                    ),
                });
            }
            bounds.push((pos, end));
            pos = end;
        }
        let last_end = pos;
        let what = |i: usize| -> String {
            let (s, e) = bounds.get(i).copied().unwrap_or((0, 0));
            format!("section {i} ({}, {} bytes at 0x{s:X})", name(i), e - s)
        };
        let sec = |i: usize| bounds.get(i).copied().unwrap_or((0, 0));

        let mut material_sets = Vec::with_capacity(set_count);
        for i in 0..set_count {
            let (s, e) = sec(i);
            material_sets
                .push(parse_material_set(data, s, e, game).map_err(|er| in_section(er, &what(i)))?);
        }
        let arr = |k: usize| -> &[u8] {
            let (s, e) = sec(set_count + k);
            data.get(s..e).unwrap_or(&[])
        };
        let mut array_padding = ArrayPadding::default();
        let b = arr(0);
        let positions: Vec<Vec3> = b.chunks_exact(12).map(f32s::<3>).collect();
        array_padding.positions = b.chunks_exact(12).remainder().to_vec();
        let b = arr(1);
        let normals = if flags & FLAG_SHORT_NORMALS != 0 {
            array_padding.normals = b.chunks_exact(6).remainder().to_vec();
            NormalArray::Short(
                b.chunks_exact(6)
                    .map(|c| be16s::<3>(c).map(|v| v as i16))
                    .collect(),
            )
        } else {
            array_padding.normals = b.chunks_exact(12).remainder().to_vec();
            NormalArray::Float(b.chunks_exact(12).map(f32s::<3>).collect())
        };
        let b = arr(2);
        let colors: Vec<[u8; 4]> = b.chunks_exact(4).map(bytes_n::<4>).collect();
        array_padding.colors = b.chunks_exact(4).remainder().to_vec();
        let b = arr(3);
        let float_uvs: Vec<[f32; 2]> = b.chunks_exact(8).map(f32s::<2>).collect();
        array_padding.float_uvs = b.chunks_exact(8).remainder().to_vec();
        let short_uvs = if has_short_uvs {
            let b = arr(4);
            array_padding.short_uvs = b.chunks_exact(4).remainder().to_vec();
            Some(b.chunks_exact(4).map(be16s::<2>).collect::<Vec<_>>())
        } else {
            None
        };

        let (ts, te) = sec(table_index);
        let mut tr = section_reader(data, ts, te);
        let (surface_end_offsets, surface_count) = (|| -> Result<(Vec<u32>, usize)> {
            let sn = tr.count("surface count", 4)?;
            let mut v = Vec::with_capacity(sn);
            for _ in 0..sn {
                v.push(tr.u32("surface end offset")?);
            }
            Ok((v, sn))
        })()
        .map_err(|e| in_section(e, &what(table_index)))?;
        let surface_table_padding = tr.rest().to_vec();
        let first_surface = table_index + 1;
        if surface_count > n - first_surface {
            return Err(Error::Inconsistent {
                field: "surface count",
                offset: ts,
                reason: format!(
                    "{surface_count} surfaces, but only {} sections follow the surface table",
                    n - first_surface
                ),
            });
        }
        let mut cmdl = Cmdl {
            game,
            magic,
            version,
            flags,
            bounds_min,
            bounds_max,
            header_padding,
            material_sets,
            positions,
            normals,
            colors,
            float_uvs,
            short_uvs,
            array_padding,
            surface_end_offsets,
            surface_table_padding,
            surfaces: Vec::with_capacity(surface_count),
            extra_sections: Vec::new(),
            trailing: data.get(last_end..).unwrap_or(&[]).to_vec(),
        };
        for j in 0..surface_count {
            let i = first_surface + j;
            let (s, e) = sec(i);
            let mut surface =
                parse_surface(data, s, e, game).map_err(|er| in_section(er, &what(i)))?;
            let layout = cmdl.layout_for(surface.material_index).map_err(|er| {
                in_section(
                    match er {
                        Error::BadValue { reason, .. } => Error::BadValue {
                            field: "surface material index",
                            offset: s + 0x0C,
                            reason,
                        },
                        other => other,
                    },
                    &format!("surface {j}"),
                )
            })?;
            let dl_at = s + surface.header_size();
            surface.primitives = decode_display_list(&surface.display_list, &layout, dl_at)
                .map_err(|er| in_section(er, &format!("surface {j}")))?;
            cmdl.check_indices(j, &surface, &layout, dl_at)?;
            cmdl.surfaces.push(surface);
        }
        for i in first_surface + surface_count..n {
            let (s, e) = sec(i);
            cmdl.extra_sections
                .push(data.get(s..e).unwrap_or(&[]).to_vec());
        }
        Ok(cmdl)
    }

    /// The vertex layout of material `material_index` of set 0: its VA flags, and whether its
    /// TEX0 reads the short-UV array. Fails for a missing material or a direct attribute.
    pub fn layout_for(&self, material_index: u32) -> Result<VertexLayout> {
        let m = self
            .material_sets
            .first()
            .and_then(|s| s.materials.get(material_index as usize))
            .ok_or_else(|| Error::BadValue {
                field: "material index",
                offset: 0,
                reason: format!(
                    "material {material_index} is not in material set 0 ({} materials)",
                    self.material_sets.first().map_or(0, |s| s.materials.len())
                ),
            })?;
        let attributes = va_attributes_for(self.game, m.va_flags);
        if let Some((a, _)) = attributes.iter().find(|(_, t)| *t == AttrType::Direct) {
            return Err(Error::BadValue {
                field: "material vertex attribute flags",
                offset: 0,
                reason: format!(
                    "material {material_index}'s {} is 'direct' (VA type 1, flags 0x{:08X}), which is not supported",
                    a.name(),
                    m.va_flags
                ),
            });
        }
        Ok(VertexLayout {
            attributes,
            tex0_short_uvs: m.lightmap_uvs() && self.short_uvs.is_some(),
        })
    }

    /// The layout surface `i` was decoded with.
    pub fn surface_layout(&self, i: usize) -> Result<VertexLayout> {
        let s = self
            .surfaces
            .get(i)
            .ok_or_else(|| Error::InvalidInput(format!("no surface {i}")))?;
        self.layout_for(s.material_index)
    }

    /// Entries each array section holds (`floor(size / stride)`: padding-made entries too).
    pub fn capacity(&self) -> ArrayCounts {
        ArrayCounts {
            positions: self.positions.len(),
            normals: self.normals.len(),
            colors: self.colors.len(),
            float_uvs: self.float_uvs.len(),
            short_uvs: self.short_uvs.as_ref().map(Vec::len),
        }
    }

    /// The true array counts: 1 + the largest index any display list uses (0 when none does).
    pub fn counts(&self) -> ArrayCounts {
        let mut c = ArrayCounts {
            short_uvs: self.short_uvs.as_ref().map(|_| 0),
            ..ArrayCounts::default()
        };
        for s in &self.surfaces {
            let Ok(layout) = self.layout_for(s.material_index) else {
                continue;
            };
            for v in s.primitives.iter().flat_map(|p| &p.vertices) {
                for &(a, _) in &layout.attributes {
                    let Some(i) = v.get(a) else { continue };
                    let n = i as usize + 1;
                    let slot = match a {
                        Attribute::Pos => &mut c.positions,
                        Attribute::Nrm => &mut c.normals,
                        Attribute::Clr0 => &mut c.colors,
                        Attribute::Clr1 | Attribute::PnMtxIdx | Attribute::TexMtxIdx(_) => continue,
                        Attribute::Tex(t) => match (layout.uv_source(t), c.short_uvs.as_mut()) {
                            (UvSource::Short, Some(s)) => s,
                            _ => &mut c.float_uvs,
                        },
                    };
                    *slot = (*slot).max(n);
                }
            }
        }
        c
    }

    /// Each section's size, in file order (what the section-size table holds).
    pub fn section_sizes(&self) -> Vec<usize> {
        let mut v: Vec<usize> = self.material_sets.iter().map(MaterialSet::size).collect();
        let p = &self.array_padding;
        v.push(12 * self.positions.len() + p.positions.len());
        v.push(self.normals.stride() * self.normals.len() + p.normals.len());
        v.push(4 * self.colors.len() + p.colors.len());
        v.push(8 * self.float_uvs.len() + p.float_uvs.len());
        if let Some(s) = &self.short_uvs {
            v.push(4 * s.len() + p.short_uvs.len());
        }
        v.push(4 + 4 * self.surfaces.len() + self.surface_table_padding.len());
        v.extend(self.surfaces.iter().map(Surface::size));
        v.extend(self.extra_sections.iter().map(Vec::len));
        v
    }

    /// The surface end offsets a writer computes: the end of each surface section relative to
    /// the first surface's start.
    pub fn computed_surface_end_offsets(&self) -> Vec<u32> {
        let mut end = 0usize;
        self.surfaces
            .iter()
            .map(|s| {
                end += s.size();
                end as u32
            })
            .collect()
    }

    /// Writes the file back, reproducing the parsed bytes exactly. Section sizes and counts
    /// come from the content; the stored surface end offsets are written as they are (computed
    /// ones for surfaces beyond them), paddings as stored when their length still fits.
    pub fn write(&self) -> Vec<u8> {
        let sizes = self.section_sizes();
        let mut w = ByteWriter::new();
        w.u32(self.magic);
        w.u32(self.version);
        w.u32(self.flags);
        for &c in self.bounds_min.iter().chain(&self.bounds_max) {
            w.f32(c);
        }
        w.u32(sizes.len() as u32);
        if self.version >= 2 {
            w.u32(self.material_sets.len() as u32);
        }
        for &s in &sizes {
            w.u32(s as u32);
        }
        let pad = round_up_32(w.len()) - w.len();
        push_padding(&mut w, &self.header_padding, pad);
        for set in &self.material_sets {
            w.u32(set.textures.len() as u32);
            for &t in &set.textures {
                w.u32(t);
            }
            w.u32(set.materials.len() as u32);
            for e in set.end_offsets() {
                w.u32(e);
            }
            for m in &set.materials {
                w.u32(m.flags);
                w.u32(m.texture_indices.len() as u32);
                for &t in &m.texture_indices {
                    w.u32(t);
                }
                w.u32(m.va_flags);
                if let Some(words) = m.mp2_words {
                    w.u32(words[0]);
                    w.u32(words[1]);
                }
                w.u32(m.group_index);
                w.bytes(&m.body);
            }
            w.bytes(&set.padding);
        }
        let p = &self.array_padding;
        for v in &self.positions {
            for &c in v {
                w.f32(c);
            }
        }
        w.bytes(&p.positions);
        match &self.normals {
            NormalArray::Float(v) => {
                for n in v {
                    for &c in n {
                        w.f32(c);
                    }
                }
            }
            NormalArray::Short(v) => {
                for n in v {
                    for &c in n {
                        w.i16(c);
                    }
                }
            }
        }
        w.bytes(&p.normals);
        for c in &self.colors {
            w.bytes(c);
        }
        w.bytes(&p.colors);
        for uv in &self.float_uvs {
            w.f32(uv[0]);
            w.f32(uv[1]);
        }
        w.bytes(&p.float_uvs);
        if let Some(s) = &self.short_uvs {
            for uv in s {
                w.u16(uv[0]);
                w.u16(uv[1]);
            }
            w.bytes(&p.short_uvs);
        }
        w.u32(self.surfaces.len() as u32);
        let computed = self.computed_surface_end_offsets();
        for (i, &c) in computed.iter().enumerate() {
            w.u32(self.surface_end_offsets.get(i).copied().unwrap_or(c));
        }
        w.bytes(&self.surface_table_padding);
        for s in &self.surfaces {
            for &c in &s.center {
                w.f32(c);
            }
            w.u32(s.material_index);
            let hint = if s.normal_hint { NORMAL_HINT_BIT } else { 0 };
            w.u32((s.display_list.len() as u32 & !NORMAL_HINT_BIT) | hint);
            w.u32(s.pointer_storage[0]);
            w.u32(s.pointer_storage[1]);
            w.u32(s.extra.len() as u32);
            for &c in &s.normal {
                w.f32(c);
            }
            if let Some((bank, group)) = s.mp2_header {
                w.i16(bank);
                w.u16(group);
            }
            w.bytes(&s.extra);
            push_padding(
                &mut w,
                &s.header_padding,
                s.header_size() - s.fixed_size() - s.extra.len(),
            );
            w.bytes(&s.display_list);
            w.bytes(&s.padding);
        }
        for e in &self.extra_sections {
            w.bytes(e);
        }
        w.bytes(&self.trailing);
        w.into_vec()
    }
}

/// The first `N` bytes of `c` (zeros where `c` is shorter).
fn bytes_n<const N: usize>(c: &[u8]) -> [u8; N] {
    let mut out = [0u8; N];
    for (o, &b) in out.iter_mut().zip(c) {
        *o = b;
    }
    out
}

/// `N` big-endian f32s from the start of `c`.
fn f32s<const N: usize>(c: &[u8]) -> [f32; N] {
    let mut out = [0.0f32; N];
    for (o, b) in out.iter_mut().zip(c.chunks_exact(4)) {
        *o = f32::from_be_bytes(bytes_n::<4>(b));
    }
    out
}

/// `N` big-endian u16s from the start of `c`.
fn be16s<const N: usize>(c: &[u8]) -> [u16; N] {
    let mut out = [0u16; N];
    for (o, b) in out.iter_mut().zip(c.chunks_exact(2)) {
        *o = u16::from_be_bytes(bytes_n::<2>(b));
    }
    out
}

/// Writes the stored padding when it still has the right length, else zeros.
fn push_padding(w: &mut ByteWriter, stored: &[u8], len: usize) {
    if stored.len() == len {
        w.bytes(stored);
    } else {
        w.bytes(&vec![0; len]);
    }
}

/// Which game a CMDL belongs to, from its version word at 0x04: 1 and 2 are MP1, 3 (the
/// Echoes demo) and 4 MP2. None for anything else or a file too short to hold it.
pub fn sniff_game(bytes: &[u8]) -> Option<Game> {
    match bytes.get(4..8)? {
        [0, 0, 0, 1 | 2] => Some(Game::Mp1),
        [0, 0, 0, 3 | 4] => Some(Game::Mp2),
        _ => None,
    }
}

#[cfg(test)]
mod tests;
