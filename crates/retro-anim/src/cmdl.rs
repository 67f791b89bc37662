//! CMDL models, MP1 geometry (containers spec §5): the header, the data sections, the material
//! sets (the words geometry needs parsed, the rest kept raw), the vertex arrays, the surfaces
//! and their GX display lists, decoded into triangles and into a [`Mesh`] an exporter can use.
//!
//! ```
//! use retro_anim::cmdl::Cmdl;
//! let bytes = include_bytes!("../../../tests-data/vectors-character/cmdl_spec_minimal.cmdl");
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
use crate::check::{Finding, Severity};
use crate::error::{Error, Result};
use crate::json;
use crate::math::Vec3;
use crate::Game;
use core::fmt::Write;
use std::collections::HashMap;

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

fn round_up_32(x: usize) -> usize {
    x.saturating_add(31) & !31
}

/// A vertex attribute of a display-list vertex, in display-list order (spec §5.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Attribute {
    /// Position (VA bits 0–1).
    Pos,
    /// Normal (bits 2–3).
    Nrm,
    /// Colour 0 (bits 4–5).
    Clr0,
    /// Colour 1 (bits 6–7; the engine sets no array for it).
    Clr1,
    /// Texture coordinate `n` (0–6; bits 8 + 2n).
    Tex(u8),
}

impl Attribute {
    /// Every attribute the engine applies, in display-list order.
    pub const ALL: [Attribute; ATTRIBUTE_COUNT] = [
        Attribute::Pos,
        Attribute::Nrm,
        Attribute::Clr0,
        Attribute::Clr1,
        Attribute::Tex(0),
        Attribute::Tex(1),
        Attribute::Tex(2),
        Attribute::Tex(3),
        Attribute::Tex(4),
        Attribute::Tex(5),
        Attribute::Tex(6),
    ];

    /// Position in display-list order (and the field number in the VA flags).
    pub fn slot(self) -> usize {
        match self {
            Attribute::Pos => 0,
            Attribute::Nrm => 1,
            Attribute::Clr0 => 2,
            Attribute::Clr1 => 3,
            Attribute::Tex(n) => 4 + n as usize,
        }
    }

    /// The name the JSON uses: `POS`, `NRM`, `CLR0`, `CLR1`, `TEX0` … `TEX6`.
    pub fn name(self) -> &'static str {
        const TEX: [&str; 7] = ["TEX0", "TEX1", "TEX2", "TEX3", "TEX4", "TEX5", "TEX6"];
        match self {
            Attribute::Pos => "POS",
            Attribute::Nrm => "NRM",
            Attribute::Clr0 => "CLR0",
            Attribute::Clr1 => "CLR1",
            Attribute::Tex(n) => TEX.get(n as usize).copied().unwrap_or("TEX?"),
        }
    }
}

/// How a present attribute is stored in a display-list vertex (the 2-bit GX type).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AttrType {
    /// Type 1, the value itself: not supported for these attributes (spec §5.4).
    Direct,
    /// Type 2, an 8-bit index.
    Index8,
    /// Type 3, a big-endian 16-bit index.
    Index16,
}

impl AttrType {
    /// Index width in bits as the JSON gives it (0 for [`AttrType::Direct`]).
    pub fn bits(self) -> u32 {
        match self {
            AttrType::Direct => 0,
            AttrType::Index8 => 8,
            AttrType::Index16 => 16,
        }
    }

    /// Bytes the index takes (None for [`AttrType::Direct`], whose size is not defined here).
    pub fn size(self) -> Option<usize> {
        match self {
            AttrType::Direct => None,
            AttrType::Index8 => Some(1),
            AttrType::Index16 => Some(2),
        }
    }
}

/// The present attributes of VA flags, in display-list order (bits 22–31 are ignored, as the
/// MP1 engine ignores them).
pub fn va_attributes(va_flags: u32) -> Vec<(Attribute, AttrType)> {
    Attribute::ALL
        .iter()
        .filter_map(|&a| {
            let t = match (va_flags >> (2 * a.slot())) & 3 {
                1 => AttrType::Direct,
                2 => AttrType::Index8,
                3 => AttrType::Index16,
                _ => return None,
            };
            Some((a, t))
        })
        .collect()
}

/// Which array a texture coordinate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum UvSource {
    /// The f32 UV array.
    Float,
    /// The u16 short-UV array (TEX0 of a material with [`MATERIAL_LIGHTMAP_UVS`], when the
    /// model has the section).
    Short,
}

impl UvSource {
    /// The JSON spelling: `float_uvs` or `short_uvs`.
    pub fn name(self) -> &'static str {
        match self {
            UvSource::Float => "float_uvs",
            UvSource::Short => "short_uvs",
        }
    }
}

/// How the vertices of one surface are laid out: from its material's VA flags and flags.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct VertexLayout {
    /// Present attributes in display-list order.
    pub attributes: Vec<(Attribute, AttrType)>,
    /// Whether TEX0 reads the short-UV array.
    pub tex0_short_uvs: bool,
}

impl VertexLayout {
    /// Bytes per display-list vertex (direct attributes count 0: they are rejected on parse).
    pub fn vertex_size(&self) -> usize {
        self.attributes
            .iter()
            .map(|(_, t)| t.size().unwrap_or(0))
            .sum()
    }

    /// Whether `a` is present.
    pub fn has(&self, a: Attribute) -> bool {
        self.attributes.iter().any(|&(b, _)| b == a)
    }

    /// The array texture coordinate `n` reads.
    pub fn uv_source(&self, n: u8) -> UvSource {
        if n == 0 && self.tex0_short_uvs {
            UvSource::Short
        } else {
            UvSource::Float
        }
    }

    /// The present texture coordinates and the arrays they read, in order.
    pub fn uv_sources(&self) -> Vec<(u8, UvSource)> {
        self.attributes
            .iter()
            .filter_map(|&(a, _)| match a {
                Attribute::Tex(n) => Some((n, self.uv_source(n))),
                _ => None,
            })
            .collect()
    }

    /// The display-list vertex format the engine's flags imply (spec §5.5): 2 when TEX0 reads
    /// short UVs, 1 for short normals, else 0.
    pub fn expected_vertex_format(&self, short_normals: bool) -> u8 {
        if self.tex0_short_uvs {
            2
        } else if short_normals {
            1
        } else {
            0
        }
    }

    /// Encodes primitives as a display list in this layout, then pads it with zeros to a
    /// multiple of 32 bytes. Fails when a vertex lacks an index for a present attribute, an
    /// index does not fit its width, a primitive has more than 65535 vertices, or the layout
    /// has a direct attribute.
    pub fn encode(&self, primitives: &[Primitive]) -> Result<Vec<u8>> {
        let mut w = ByteWriter::new();
        for (pi, p) in primitives.iter().enumerate() {
            let n = u16::try_from(p.vertices.len()).map_err(|_| {
                Error::InvalidInput(format!("primitive {pi} has more than 65535 vertices"))
            })?;
            w.u8(p.command);
            w.u16(n);
            for (vi, v) in p.vertices.iter().enumerate() {
                for &(a, t) in &self.attributes {
                    let idx = v.get(a).ok_or_else(|| {
                        Error::InvalidInput(format!(
                            "primitive {pi} vertex {vi} has no {} index",
                            a.name()
                        ))
                    })?;
                    match t {
                        AttrType::Index8 => w.u8(u8::try_from(idx).map_err(|_| {
                            Error::InvalidInput(format!(
                                "primitive {pi} vertex {vi}: {} index {idx} does not fit 8 bits",
                                a.name()
                            ))
                        })?),
                        AttrType::Index16 => w.u16(idx),
                        AttrType::Direct => {
                            return Err(Error::InvalidInput(format!(
                                "{} is a direct attribute, which is not supported",
                                a.name()
                            )))
                        }
                    }
                }
            }
        }
        let mut out = w.into_vec();
        out.resize(round_up_32(out.len()), 0);
        Ok(out)
    }
}

/// The indices of one display-list vertex, by attribute slot ([`Attribute::slot`]); `None`
/// for absent attributes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct VertexIndices(pub [Option<u16>; ATTRIBUTE_COUNT]);

impl VertexIndices {
    /// The index of attribute `a`, if present.
    pub fn get(&self, a: Attribute) -> Option<u16> {
        self.0.get(a.slot()).copied().flatten()
    }

    /// Sets the index of attribute `a`.
    pub fn set(&mut self, a: Attribute, index: Option<u16>) {
        if let Some(slot) = self.0.get_mut(a.slot()) {
            *slot = index;
        }
    }

    /// A vertex with the given `(attribute, index)` pairs.
    pub fn with(pairs: &[(Attribute, u16)]) -> Self {
        let mut v = VertexIndices::default();
        for &(a, i) in pairs {
            v.set(a, Some(i));
        }
        v
    }
}

/// A GX primitive type (`command & 0xF8`, spec §5.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PrimitiveKind {
    /// 0x80: per 4 vertices, triangles (0,1,2) and (0,2,3).
    Quads,
    /// 0x90: per 3 vertices.
    Triangles,
    /// 0x98: one winding kept by swapping the first two corners of odd triangles.
    TriangleStrip,
    /// 0xA0: (v0, vi+1, vi+2).
    TriangleFan,
    /// 0xA8: no triangles.
    Lines,
    /// 0xB0: no triangles.
    LineStrip,
    /// 0xB8: no triangles.
    Points,
}

impl PrimitiveKind {
    /// The primitive of a command byte, if it is one.
    pub fn from_command(command: u8) -> Option<Self> {
        Some(match command & 0xF8 {
            0x80 => PrimitiveKind::Quads,
            0x90 => PrimitiveKind::Triangles,
            0x98 => PrimitiveKind::TriangleStrip,
            0xA0 => PrimitiveKind::TriangleFan,
            0xA8 => PrimitiveKind::Lines,
            0xB0 => PrimitiveKind::LineStrip,
            0xB8 => PrimitiveKind::Points,
            _ => return None,
        })
    }

    /// The command byte with vertex format 0.
    pub fn command(self) -> u8 {
        match self {
            PrimitiveKind::Quads => 0x80,
            PrimitiveKind::Triangles => 0x90,
            PrimitiveKind::TriangleStrip => 0x98,
            PrimitiveKind::TriangleFan => 0xA0,
            PrimitiveKind::Lines => 0xA8,
            PrimitiveKind::LineStrip => 0xB0,
            PrimitiveKind::Points => 0xB8,
        }
    }

    /// The JSON name: `quads`, `triangles`, `triangle_strip`, `triangle_fan`, `lines`,
    /// `line_strip`, `points`.
    pub fn name(self) -> &'static str {
        match self {
            PrimitiveKind::Quads => "quads",
            PrimitiveKind::Triangles => "triangles",
            PrimitiveKind::TriangleStrip => "triangle_strip",
            PrimitiveKind::TriangleFan => "triangle_fan",
            PrimitiveKind::Lines => "lines",
            PrimitiveKind::LineStrip => "line_strip",
            PrimitiveKind::Points => "points",
        }
    }

    /// The triangles of `n` vertices, as corner positions in the vertex list, in GX order
    /// (spec §5.7). Incomplete trailing groups give nothing.
    pub fn triangle_corners(self, n: usize) -> Vec<[usize; 3]> {
        match self {
            PrimitiveKind::Quads => (0..n / 4)
                .flat_map(|q| {
                    let b = 4 * q;
                    [[b, b + 1, b + 2], [b, b + 2, b + 3]]
                })
                .collect(),
            PrimitiveKind::Triangles => (0..n / 3).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect(),
            PrimitiveKind::TriangleStrip => (0..n.saturating_sub(2))
                .map(|i| {
                    if i % 2 == 0 {
                        [i, i + 1, i + 2]
                    } else {
                        [i + 1, i, i + 2]
                    }
                })
                .collect(),
            PrimitiveKind::TriangleFan => (0..n.saturating_sub(2))
                .map(|i| [0, i + 1, i + 2])
                .collect(),
            PrimitiveKind::Lines | PrimitiveKind::LineStrip | PrimitiveKind::Points => Vec::new(),
        }
    }
}

/// One decoded display-list command.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Primitive {
    /// The command byte: primitive (`& 0xF8`) and vertex format (`& 0x07`).
    pub command: u8,
    /// Byte offset of the command within the display list.
    pub offset: usize,
    /// The vertices' indices.
    pub vertices: Vec<VertexIndices>,
}

impl Primitive {
    /// The primitive type (None only for a command byte no parse would accept).
    pub fn kind(&self) -> Option<PrimitiveKind> {
        PrimitiveKind::from_command(self.command)
    }

    /// The vertex format bits (`command & 7`).
    pub fn vertex_format(&self) -> u8 {
        self.command & 7
    }

    /// This primitive's triangles, corners in GX order.
    pub fn triangles(&self) -> Vec<[VertexIndices; 3]> {
        let Some(kind) = self.kind() else {
            return Vec::new();
        };
        kind.triangle_corners(self.vertices.len())
            .iter()
            .filter_map(|c| {
                Some([
                    *self.vertices.get(c[0])?,
                    *self.vertices.get(c[1])?,
                    *self.vertices.get(c[2])?,
                ])
            })
            .collect()
    }
}

/// Whether two corners of a triangle share a position index (strips use these to join runs).
pub fn is_degenerate(t: &[VertexIndices; 3]) -> bool {
    let p = |i: usize| t.get(i).and_then(|v| v.get(Attribute::Pos));
    match (p(0), p(1), p(2)) {
        (Some(a), Some(b), Some(c)) => a == b || b == c || a == c,
        _ => false,
    }
}

/// One material: the words geometry needs, then the rest of its bytes verbatim.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Material {
    /// +0x00: material flags ([`MATERIAL_LIGHTMAP_UVS`] and the others of spec §5.3).
    pub flags: u32,
    /// +0x08: indices into the set's texture list.
    pub texture_indices: Vec<u32>,
    /// Vertex attribute flags (spec §5.4).
    pub va_flags: u32,
    /// Group index.
    pub group_index: u32,
    /// Everything after the group index up to the material's end (konst colours, blend modes,
    /// TEV stages, texgens, UV animations), kept raw.
    pub body: Vec<u8>,
}

impl Material {
    /// Bytes this material takes.
    pub fn size(&self) -> usize {
        MATERIAL_MIN_SIZE + 4 * self.texture_indices.len() + self.body.len()
    }

    /// The present attributes of its VA flags.
    pub fn attributes(&self) -> Vec<(Attribute, AttrType)> {
        va_attributes(self.va_flags)
    }

    /// Whether the material asks for short UVs on TEX0 ([`MATERIAL_LIGHTMAP_UVS`]).
    pub fn lightmap_uvs(&self) -> bool {
        self.flags & MATERIAL_LIGHTMAP_UVS != 0
    }
}

/// One material set: the texture list and the materials.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MaterialSet {
    /// TXTR asset ids.
    pub textures: Vec<u32>,
    /// The materials, in order.
    pub materials: Vec<Material>,
    /// Bytes after the last material up to the section end (zero padding), kept verbatim.
    pub padding: Vec<u8>,
}

impl MaterialSet {
    /// The end-offset table (end of material i relative to the first material's start), as
    /// the writer stores it.
    pub fn end_offsets(&self) -> Vec<u32> {
        let mut end = 0usize;
        self.materials
            .iter()
            .map(|m| {
                end += m.size();
                end as u32
            })
            .collect()
    }

    /// Bytes this set's section takes.
    pub fn size(&self) -> usize {
        8 + 4 * self.textures.len()
            + 4 * self.materials.len()
            + self.materials.iter().map(Material::size).sum::<usize>()
            + self.padding.len()
    }
}

/// The normal array in its stored form.
#[derive(Debug, Clone, PartialEq)]
pub enum NormalArray {
    /// f32 x, y, z (stride 12).
    Float(Vec<Vec3>),
    /// s16 x, y, z with 14 fractional bits (stride 6; model flag [`FLAG_SHORT_NORMALS`]).
    Short(Vec<[i16; 3]>),
}

impl Default for NormalArray {
    fn default() -> Self {
        NormalArray::Float(Vec::new())
    }
}

impl NormalArray {
    /// Entries the section holds (padding included).
    pub fn len(&self) -> usize {
        match self {
            NormalArray::Float(v) => v.len(),
            NormalArray::Short(v) => v.len(),
        }
    }

    /// Whether the section holds no entry.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Normal `i` decoded (s16 / 16384 for the short form).
    pub fn get(&self, i: usize) -> Option<Vec3> {
        match self {
            NormalArray::Float(v) => v.get(i).copied(),
            NormalArray::Short(v) => v
                .get(i)
                .map(|n| n.map(|c| f32::from(c) / SHORT_NORMAL_SCALE)),
        }
    }

    /// Bytes per entry.
    pub fn stride(&self) -> usize {
        match self {
            NormalArray::Float(_) => 12,
            NormalArray::Short(_) => 6,
        }
    }
}

/// One surface: its header, its display list (raw, for writing) and the decoded primitives.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    /// +0x00: centre.
    pub center: Vec3,
    /// +0x0C: material index into the current material set.
    pub material_index: u32,
    /// Bit 31 of the word at +0x10 (retail files set it).
    pub normal_hint: bool,
    /// +0x14, +0x18: words the engine overwrites with pointers at load (0 in files).
    pub pointer_storage: [u32; 2],
    /// +0x20: normal (for reflections).
    pub normal: Vec3,
    /// +0x2C: extra data (`extraSize` at +0x1C is its length).
    pub extra: Vec<u8>,
    /// Bytes between the extra data and the display list (zero padding to 32).
    pub header_padding: Vec<u8>,
    /// The display list as stored, padding included (its length is the size at +0x10).
    pub display_list: Vec<u8>,
    /// Bytes after the display list up to the section end.
    pub padding: Vec<u8>,
    /// The display list decoded (up to the first 0x00 command or its end). The writer emits
    /// [`Surface::display_list`]; use [`VertexLayout::encode`] to rebuild it after edits.
    pub primitives: Vec<Primitive>,
}

impl Surface {
    /// Offset of the display list from the surface start: `ROUND_UP_32(0x2C + extraSize)`.
    pub fn header_size(&self) -> usize {
        round_up_32(SURFACE_FIXED_SIZE + self.extra.len())
    }

    /// Bytes this surface's section takes.
    pub fn size(&self) -> usize {
        self.header_size() + self.display_list.len() + self.padding.len()
    }

    /// Every triangle of the display list (degenerate ones included), corners in GX order.
    pub fn decoded_triangles(&self) -> Vec<[VertexIndices; 3]> {
        self.primitives
            .iter()
            .flat_map(Primitive::triangles)
            .collect()
    }

    /// The triangles without the degenerate ones ([`is_degenerate`]), corners in GX order.
    pub fn triangles(&self) -> Vec<[VertexIndices; 3]> {
        let mut t = self.decoded_triangles();
        t.retain(|t| !is_degenerate(t));
        t
    }
}

/// Bytes after each vertex array's entries up to its section end (the part of the 32-byte
/// padding too short for another entry), kept verbatim.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ArrayPadding {
    /// After the positions.
    pub positions: Vec<u8>,
    /// After the normals.
    pub normals: Vec<u8>,
    /// After the colours.
    pub colors: Vec<u8>,
    /// After the float UVs.
    pub float_uvs: Vec<u8>,
    /// After the short UVs.
    pub short_uvs: Vec<u8>,
}

/// Entries per vertex array: what a section holds, or what the display lists use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ArrayCounts {
    /// Positions.
    pub positions: usize,
    /// Normals.
    pub normals: usize,
    /// Colours.
    pub colors: usize,
    /// Float UVs.
    pub float_uvs: usize,
    /// Short UVs (None when the model has no short-UV section).
    pub short_uvs: Option<usize>,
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
        Error::BadValue {
            field,
            offset,
            reason,
        } => Error::BadValue {
            field,
            offset,
            reason: format!("{what}: {reason}"),
        },
        Error::Inconsistent {
            field,
            offset,
            reason,
        } => Error::Inconsistent {
            field,
            offset,
            reason: format!("{what}: {reason}"),
        },
        other => other,
    }
}

fn read_vec3(r: &mut ByteReader<'_>, field: &'static str) -> Result<Vec3> {
    Ok([r.f32(field)?, r.f32(field)?, r.f32(field)?])
}

fn parse_material_set(data: &[u8], start: usize, end: usize) -> Result<MaterialSet> {
    let mut r = section_reader(data, start, end);
    let n = r.count("material set texture count", 4)?;
    let mut textures = Vec::with_capacity(n);
    for _ in 0..n {
        textures.push(r.u32("material set texture id")?);
    }
    let count_at = r.offset();
    // Each material needs its end offset and at least its four fixed words.
    let n = r.count("material count", 4 + MATERIAL_MIN_SIZE)?;
    let mut ends = Vec::with_capacity(n);
    for _ in 0..n {
        ends.push(r.u32("material end offset")?);
    }
    let base = r.offset();
    let mut materials = Vec::with_capacity(n);
    let mut prev = 0usize;
    for (i, &e) in ends.iter().enumerate() {
        let e = e as usize;
        let field_at = count_at + 4 + 4 * i;
        if e < prev {
            return Err(Error::BadValue {
                field: "material end offset",
                offset: field_at,
                reason: format!("material {i} ends at +0x{e:X}, before its start +0x{prev:X}"),
            });
        }
        let m_end = base.saturating_add(e);
        if m_end > end {
            return Err(Error::BadValue {
                field: "material end offset",
                offset: field_at,
                reason: format!(
                    "material {i} ends at 0x{m_end:X}, past the end of its section (0x{end:X})"
                ),
            });
        }
        let m_start = base + prev;
        let what = format!("material {i} (bytes 0x{m_start:X}..0x{m_end:X})");
        let mut mr = section_reader(data, m_start, m_end);
        let m = (|| -> Result<Material> {
            let flags = mr.u32("material flags")?;
            let tn = mr.count("material texture count", 4)?;
            let mut texture_indices = Vec::with_capacity(tn);
            for _ in 0..tn {
                texture_indices.push(mr.u32("material texture index")?);
            }
            let va_flags = mr.u32("material vertex attribute flags")?;
            let group_index = mr.u32("material group index")?;
            Ok(Material {
                flags,
                texture_indices,
                va_flags,
                group_index,
                body: mr.rest().to_vec(),
            })
        })()
        .map_err(|e| in_section(e, &what))?;
        materials.push(m);
        prev = e;
    }
    let padding = data.get(base + prev..end).unwrap_or(&[]).to_vec();
    Ok(MaterialSet {
        textures,
        materials,
        padding,
    })
}

fn parse_surface(data: &[u8], start: usize, end: usize) -> Result<Surface> {
    let mut r = section_reader(data, start, end);
    let center = read_vec3(&mut r, "surface center")?;
    let material_index = r.u32("surface material index")?;
    let word = r.u32("surface display list size")?;
    let pointer_storage = [
        r.u32("surface pointer storage")?,
        r.u32("surface pointer storage")?,
    ];
    let extra_at = r.offset();
    let extra_size = r.u32("surface extra size")?;
    let normal = read_vec3(&mut r, "surface normal")?;
    r.check_count("surface extra size", extra_at, u64::from(extra_size), 1)?;
    let extra = r.take(extra_size as usize, "surface extra data")?.to_vec();
    let header_size = round_up_32(SURFACE_FIXED_SIZE + extra.len());
    let header_padding = r
        .take(
            header_size - SURFACE_FIXED_SIZE - extra.len(),
            "surface header padding",
        )?
        .to_vec();
    let dl_size = (word & !NORMAL_HINT_BIT) as usize;
    let dl_at = r.offset();
    if dl_size > r.remaining() {
        return Err(Error::Inconsistent {
            field: "surface display list size",
            offset: start + 0x10,
            reason: format!(
                "the display list of 0x{dl_size:X} bytes at 0x{dl_at:X} runs past the end of its section (0x{end:X}, 0x{:X} bytes after the header)",
                r.remaining()
            ),
        });
    }
    let display_list = r.take(dl_size, "surface display list")?.to_vec();
    let padding = r.rest().to_vec();
    Ok(Surface {
        center,
        material_index,
        normal_hint: word & NORMAL_HINT_BIT != 0,
        pointer_storage,
        normal,
        extra,
        header_padding,
        display_list,
        padding,
        primitives: Vec::new(),
    })
}

/// Decodes a display list (spec §5.7) with `layout`: commands until a 0x00 byte or the end.
/// `dl_at` is the list's file offset, for errors.
pub fn decode_display_list(
    dl: &[u8],
    layout: &VertexLayout,
    dl_at: usize,
) -> Result<Vec<Primitive>> {
    let vsize = layout.vertex_size();
    let mut out = Vec::new();
    let mut pos = 0usize;
    while let Some(&command) = dl.get(pos) {
        if command == 0 {
            break;
        }
        if PrimitiveKind::from_command(command).is_none() {
            return Err(Error::BadValue {
                field: "display list command",
                offset: dl_at + pos,
                reason: format!(
                    "command 0x{command:02X} at display-list offset 0x{pos:X} is not a primitive (0x80-0xB8)"
                ),
            });
        }
        let n = match dl.get(pos + 1..pos + 3) {
            Some(&[a, b]) => u16::from_be_bytes([a, b]) as usize,
            _ => {
                return Err(Error::Inconsistent {
                    field: "display list vertex count",
                    offset: dl_at + pos + 1,
                    reason: format!(
                    "the display list ends (0x{:X} bytes) inside the primitive at offset 0x{pos:X}",
                    dl.len()
                ),
                })
            }
        };
        // Zero-byte vertices would let three bytes claim 65535 vertices: nothing in the input
        // could justify the allocation, and no GX vertex lacks every indexed attribute.
        if vsize == 0 && n > 0 {
            return Err(Error::BadValue {
                field: "display list vertex count",
                offset: dl_at + pos + 1,
                reason: format!(
                    "{n} vertices at display-list offset 0x{pos:X}, but the material's vertex layout has no indexed attribute (0 bytes per vertex)"
                ),
            });
        }
        let body = pos + 3;
        let need = n * vsize;
        let Some(bytes) = dl.get(body..body + need) else {
            return Err(Error::Inconsistent {
                field: "display list vertex count",
                offset: dl_at + pos + 1,
                reason: format!(
                    "{n} vertices of {vsize} bytes at display-list offset 0x{body:X} run past its end (0x{:X} bytes)",
                    dl.len()
                ),
            });
        };
        let mut vertices = Vec::with_capacity(n);
        let mut k = 0usize;
        for _ in 0..n {
            let mut v = VertexIndices::default();
            for &(a, t) in &layout.attributes {
                let idx = match t {
                    AttrType::Index8 => bytes.get(k).map(|&b| u16::from(b)),
                    AttrType::Index16 => match bytes.get(k..k + 2) {
                        Some(&[hi, lo]) => Some(u16::from_be_bytes([hi, lo])),
                        _ => None,
                    },
                    AttrType::Direct => None,
                };
                k += t.size().unwrap_or(0);
                v.set(a, idx);
            }
            vertices.push(v);
        }
        out.push(Primitive {
            command,
            offset: pos,
            vertices,
        });
        pos = body + need;
    }
    Ok(out)
}

impl Cmdl {
    /// Parses a whole CMDL: header, every section, and every surface's display list (decoded
    /// with material set 0 and checked against the arrays). Bytes after the last section are
    /// kept as [`Cmdl::trailing`].
    pub fn parse(data: &[u8], game: Game) -> Result<Self> {
        let mut r = ByteReader::new(data);
        let magic = r.u32("CMDL magic")?;
        let version = r.u32("CMDL version")?;
        if version != 1 && version != 2 {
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
                .push(parse_material_set(data, s, e).map_err(|er| in_section(er, &what(i)))?);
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
            let mut surface = parse_surface(data, s, e).map_err(|er| in_section(er, &what(i)))?;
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
        let attributes = m.attributes();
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

    fn array_len(&self, a: Attribute, layout: &VertexLayout) -> Option<(usize, &'static str)> {
        Some(match a {
            Attribute::Pos => (self.positions.len(), "positions"),
            Attribute::Nrm => (self.normals.len(), "normals"),
            Attribute::Clr0 => (self.colors.len(), "colors"),
            // The engine sets no array for colour 1: nothing to check against.
            Attribute::Clr1 => return None,
            Attribute::Tex(n) => match (layout.uv_source(n), &self.short_uvs) {
                (UvSource::Short, Some(s)) => (s.len(), "short_uvs"),
                _ => (self.float_uvs.len(), "float_uvs"),
            },
        })
    }

    fn check_indices(
        &self,
        j: usize,
        s: &Surface,
        layout: &VertexLayout,
        dl_at: usize,
    ) -> Result<()> {
        let vsize = layout.vertex_size();
        for p in &s.primitives {
            for (vi, v) in p.vertices.iter().enumerate() {
                let mut k = 0usize;
                for &(a, t) in &layout.attributes {
                    let at = dl_at + p.offset + 3 + vi * vsize + k;
                    k += t.size().unwrap_or(0);
                    let (Some(idx), Some((len, array))) = (v.get(a), self.array_len(a, layout))
                    else {
                        continue;
                    };
                    if idx as usize >= len {
                        return Err(Error::BadValue {
                            field: "display list index",
                            offset: at,
                            reason: format!(
                                "surface {j}: {} index {idx} (primitive at display-list offset 0x{:X}, vertex {vi}) is outside the {array} array ({len} entries in its section)",
                                a.name(),
                                p.offset
                            ),
                        });
                    }
                }
            }
        }
        Ok(())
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
                        Attribute::Clr1 => continue,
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
            w.bytes(&s.extra);
            push_padding(
                &mut w,
                &s.header_padding,
                s.header_size() - SURFACE_FIXED_SIZE - s.extra.len(),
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

    /// The decoded geometry, one [`MeshSurface`] per surface. Each distinct index combination
    /// of a surface becomes one vertex (in first-use order) and keeps its position index, so
    /// skin weights can be looked up through [`crate::cskr::Cskr::weights_for`]. Degenerate
    /// triangles are dropped; corners stay in GX order (see [`MeshSurface::reversed_triangles`]).
    /// A surface without positions gives no vertices.
    pub fn mesh(&self) -> Result<Mesh> {
        let mut surfaces = Vec::with_capacity(self.surfaces.len());
        for (j, s) in self.surfaces.iter().enumerate() {
            let layout = self
                .layout_for(s.material_index)
                .map_err(|e| in_section(e, &format!("surface {j}")))?;
            let uv_sources = layout.uv_sources();
            let mut out = MeshSurface {
                material_index: s.material_index,
                uv_sources: uv_sources.clone(),
                vertices: Vec::new(),
                triangles: Vec::new(),
            };
            if layout.has(Attribute::Pos) {
                let mut seen: HashMap<VertexIndices, u32> = HashMap::new();
                for t in s.triangles() {
                    let mut tri = [0u32; 3];
                    for (slot, v) in tri.iter_mut().zip(&t) {
                        if let Some(&i) = seen.get(v) {
                            *slot = i;
                            continue;
                        }
                        let vertex = self
                            .mesh_vertex(v, &layout, &uv_sources)
                            .map_err(|e| in_section(e, &format!("surface {j}")))?;
                        let i = out.vertices.len() as u32;
                        out.vertices.push(vertex);
                        seen.insert(*v, i);
                        *slot = i;
                    }
                    out.triangles.push(tri);
                }
            }
            surfaces.push(out);
        }
        Ok(Mesh { surfaces })
    }

    fn mesh_vertex(
        &self,
        v: &VertexIndices,
        layout: &VertexLayout,
        uv_sources: &[(u8, UvSource)],
    ) -> Result<MeshVertex> {
        let missing = |a: Attribute, i: u16| Error::BadValue {
            field: "display list index",
            offset: 0,
            reason: format!("{} index {i} is outside its array", a.name()),
        };
        let pi = v.get(Attribute::Pos).unwrap_or(0);
        let position = *self
            .positions
            .get(pi as usize)
            .ok_or_else(|| missing(Attribute::Pos, pi))?;
        let normal = match v.get(Attribute::Nrm) {
            Some(i) => Some(
                self.normals
                    .get(i as usize)
                    .ok_or_else(|| missing(Attribute::Nrm, i))?,
            ),
            None => None,
        };
        let color = match v.get(Attribute::Clr0) {
            Some(i) => Some(
                *self
                    .colors
                    .get(i as usize)
                    .ok_or_else(|| missing(Attribute::Clr0, i))?,
            ),
            None => None,
        };
        let mut uvs = Vec::with_capacity(uv_sources.len());
        for &(n, _) in uv_sources {
            let a = Attribute::Tex(n);
            let i = v.get(a).unwrap_or(0);
            uvs.push(self.uv(layout, n, i).ok_or_else(|| missing(a, i))?);
        }
        Ok(MeshVertex {
            indices: *v,
            position_index: u32::from(pi),
            position,
            normal,
            color,
            uvs,
        })
    }

    /// Texture coordinate `n` at index `i`, decoded from the array the layout selects.
    pub fn uv(&self, layout: &VertexLayout, n: u8, i: u16) -> Option<[f32; 2]> {
        match (layout.uv_source(n), &self.short_uvs) {
            (UvSource::Short, Some(s)) => s
                .get(i as usize)
                .map(|uv| uv.map(|c| f32::from(c) / SHORT_UV_SCALE)),
            _ => self.float_uvs.get(i as usize).copied(),
        }
    }

    /// Checks what parsing does not: the magic, section sizes that are multiples of 32, stored
    /// surface end offsets against the computed ones, display-list vertex formats against the
    /// model and material flags (spec §5.5), colour-1 attributes (no array), non-zero pointer
    /// words and non-zero display-list padding. All are warnings: the engine copes.
    pub fn validate(&self) -> Vec<Finding> {
        let mut out = Vec::new();
        let mut warn = |rule: &'static str, offset: usize, message: String| {
            out.push(Finding {
                severity: Severity::Warning,
                rule,
                offset,
                message,
            });
        };
        if self.magic != MAGIC {
            warn(
                "magic",
                0,
                format!("magic is 0x{:08X}, not 0x{MAGIC:08X}", self.magic),
            );
        }
        let sizes = self.section_sizes();
        let table = if self.version >= 2 { 0x2C } else { 0x28 };
        let mut start = round_up_32(table + 4 * sizes.len());
        let mut starts = Vec::with_capacity(sizes.len());
        for (i, &s) in sizes.iter().enumerate() {
            if s % 32 != 0 {
                warn(
                    "section-alignment",
                    table + 4 * i,
                    format!("section {i} is {s} bytes, not a multiple of 32"),
                );
            }
            starts.push(start);
            start += s;
        }
        let computed = self.computed_surface_end_offsets();
        if computed != self.surface_end_offsets {
            let first = self.material_sets.len() + 4 + usize::from(self.short_uvs.is_some());
            warn(
                "surface-end-offsets",
                starts.get(first).map_or(0, |s| s + 4),
                format!(
                    "stored surface end offsets {:?} differ from the computed {computed:?}",
                    self.surface_end_offsets
                ),
            );
        }
        let first_surface = self.material_sets.len() + 5 + usize::from(self.short_uvs.is_some());
        let short_normals = matches!(self.normals, NormalArray::Short(_));
        for (j, s) in self.surfaces.iter().enumerate() {
            let at = starts.get(first_surface + j).copied().unwrap_or(0);
            if s.pointer_storage != [0, 0] {
                warn(
                    "surface-pointer-words",
                    at + 0x14,
                    format!("surface {j}'s words at +0x14/+0x18 are not 0"),
                );
            }
            let Ok(layout) = self.layout_for(s.material_index) else {
                continue;
            };
            if layout.has(Attribute::Clr1) {
                warn(
                    "clr1-attribute",
                    at + 0x0C,
                    format!("surface {j}'s material has CLR1 indices, but the engine sets no array for them"),
                );
            }
            let want = layout.expected_vertex_format(short_normals);
            let dl_at = at + s.header_size();
            for p in &s.primitives {
                if p.vertex_format() != want {
                    warn(
                        "vertex-format",
                        dl_at + p.offset,
                        format!(
                            "surface {j}: command 0x{:02X} selects vertex format {}, the flags imply {want}",
                            p.command,
                            p.vertex_format()
                        ),
                    );
                }
            }
            let used = display_list_used(s, &layout);
            if let Some(k) = s
                .display_list
                .get(used..)
                .and_then(|t| t.iter().position(|&b| b != 0))
            {
                warn(
                    "display-list-padding",
                    dl_at + used + k,
                    format!("surface {j}'s display list has non-zero bytes after its last command"),
                );
            }
        }
        out.sort_by_key(|f| f.offset);
        out
    }

    /// The canonical JSON form (`NAME.cmdl.json` of the character vectors), byte for byte.
    pub fn to_json(&self) -> String {
        let mut s = String::with_capacity(4096);
        let cap = self.capacity();
        let counts = self.counts();
        let _ = write!(
            s,
            "{{\n \"version\": {},\n \"flags\": {},\n \"short_normals\": {},\n \"has_short_uvs\": {},\n \"bounds\": {{\n  \"min\": ",
            self.version,
            self.flags,
            self.flags & FLAG_SHORT_NORMALS != 0,
            self.flags & FLAG_SHORT_UVS != 0,
        );
        json::push_f32_array(&mut s, &self.bounds_min);
        s.push_str(",\n  \"max\": ");
        json::push_f32_array(&mut s, &self.bounds_max);
        s.push_str("\n },\n \"section_sizes\": ");
        json::push_int_array(&mut s, &self.section_sizes());
        for (key, c) in [("section_capacity", cap), ("counts", counts)] {
            let _ = write!(
                s,
                ",\n \"{key}\": {{\n  \"positions\": {},\n  \"normals\": {},\n  \"colors\": {},\n  \"float_uvs\": {}",
                c.positions, c.normals, c.colors, c.float_uvs
            );
            if let Some(n) = c.short_uvs {
                let _ = write!(s, ",\n  \"short_uvs\": {n}");
            }
            s.push_str("\n }");
        }
        s.push_str(",\n \"arrays\": {\n  \"positions\": ");
        json::push_f32_rows(&mut s, take(&self.positions, counts.positions));
        s.push_str(",\n  \"normals\": ");
        let normals: Vec<Vec3> = (0..counts.normals)
            .filter_map(|i| self.normals.get(i))
            .collect();
        json::push_f32_rows(&mut s, &normals);
        s.push_str(",\n  \"colors\": ");
        json::push_int_rows(&mut s, take(&self.colors, counts.colors));
        s.push_str(",\n  \"float_uvs\": ");
        json::push_f32_rows(&mut s, take(&self.float_uvs, counts.float_uvs));
        if let Some(su) = &self.short_uvs {
            let decoded: Vec<[f32; 2]> = take(su, counts.short_uvs.unwrap_or(0))
                .iter()
                .map(|uv| uv.map(|c| f32::from(c) / SHORT_UV_SCALE))
                .collect();
            s.push_str(",\n  \"short_uvs\": ");
            json::push_f32_rows(&mut s, &decoded);
        }
        s.push_str("\n },\n \"material_sets\": ");
        let sets: Vec<String> = self.material_sets.iter().map(material_set_json).collect();
        push_objects(&mut s, " ", &sets);
        s.push_str(",\n \"surface_end_offsets\": ");
        json::push_int_array(&mut s, &self.surface_end_offsets);
        s.push_str(",\n \"surfaces\": ");
        let surfaces: Vec<String> = self
            .surfaces
            .iter()
            .map(|sf| self.surface_json(sf))
            .collect();
        push_objects(&mut s, " ", &surfaces);
        s.push_str("\n}\n");
        s
    }

    fn surface_json(&self, sf: &Surface) -> String {
        let layout = self.layout_for(sf.material_index).unwrap_or_default();
        let used = display_list_used(sf, &layout);
        let padding_zero = sf
            .display_list
            .get(used..)
            .is_none_or(|t| t.iter().all(|&b| b == 0));
        let mut s = String::new();
        let _ = write!(
            s,
            "  {{\n   \"material_index\": {},\n   \"center\": {},\n   \"normal\": {},\n   \"normal_hint\": {},\n   \"extra_size\": {},\n   \"header_size\": {},\n   \"display_list_size\": {},\n   \"display_list_used\": {used},\n   \"display_list_padding_zero\": {padding_zero},\n   \"attributes\": ",
            sf.material_index,
            json::f32_array(&sf.center),
            json::f32_array(&sf.normal),
            sf.normal_hint,
            sf.extra.len(),
            sf.header_size(),
            sf.display_list.len(),
        );
        push_attributes(&mut s, &layout.attributes);
        s.push_str(",\n   \"uv_sources\": [");
        for (i, (_, src)) in layout.uv_sources().iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            s.push_str(&json::string(src.name()));
        }
        s.push_str("],\n   \"primitives\": ");
        let prims: Vec<String> = sf
            .primitives
            .iter()
            .map(|p| {
                format!(
                    "    {{\n     \"command\": {},\n     \"primitive\": {},\n     \"vertex_format\": {},\n     \"vertex_count\": {}\n    }}",
                    p.command,
                    json::string(p.kind().map_or("unknown", PrimitiveKind::name)),
                    p.vertex_format(),
                    p.vertices.len()
                )
            })
            .collect();
        push_objects(&mut s, "   ", &prims);
        let decoded = sf.decoded_triangles();
        let tris: Vec<[VertexIndices; 3]> = decoded
            .iter()
            .filter(|t| !is_degenerate(t))
            .copied()
            .collect();
        let _ = write!(
            s,
            ",\n   \"triangles_decoded\": {},\n   \"degenerate_dropped\": {},\n   \"triangle_count\": {},\n   \"triangles\": {{\n    \"indices\": {{",
            decoded.len(),
            decoded.len() - tris.len(),
            tris.len()
        );
        for (i, &(a, _)) in layout.attributes.iter().enumerate() {
            s.push_str(if i == 0 { "\n" } else { ",\n" });
            let rows: Vec<[u16; 3]> = tris
                .iter()
                .map(|t| t.map(|v| v.get(a).unwrap_or(0)))
                .collect();
            let _ = write!(s, "     {}: ", json::string(a.name()));
            json::push_int_rows(&mut s, &rows);
        }
        s.push_str(if layout.attributes.is_empty() {
            "}"
        } else {
            "\n    }"
        });
        let corner_rows = |f: &dyn Fn(&VertexIndices) -> Vec<f32>| -> Vec<String> {
            tris.iter()
                .map(|t| {
                    let mut row = String::from("     [");
                    for (k, v) in t.iter().enumerate() {
                        if k > 0 {
                            row.push(',');
                        }
                        json::push_f32_array(&mut row, &f(v));
                    }
                    row.push(']');
                    row
                })
                .collect()
        };
        if layout.has(Attribute::Pos) {
            s.push_str(",\n    \"positions\": ");
            let rows = corner_rows(&|v| {
                v.get(Attribute::Pos)
                    .and_then(|i| self.positions.get(i as usize))
                    .map_or_else(Vec::new, |p| p.to_vec())
            });
            push_objects(&mut s, "    ", &rows);
        }
        if layout.has(Attribute::Nrm) {
            s.push_str(",\n    \"normals\": ");
            let rows = corner_rows(&|v| {
                v.get(Attribute::Nrm)
                    .and_then(|i| self.normals.get(i as usize))
                    .map_or_else(Vec::new, |n| n.to_vec())
            });
            push_objects(&mut s, "    ", &rows);
        }
        if layout.has(Attribute::Clr0) {
            s.push_str(",\n    \"colors\": ");
            let rows: Vec<String> = tris
                .iter()
                .map(|t| {
                    let c: Vec<[u8; 4]> = t
                        .iter()
                        .map(|v| {
                            v.get(Attribute::Clr0)
                                .and_then(|i| self.colors.get(i as usize))
                                .copied()
                                .unwrap_or_default()
                        })
                        .collect();
                    let mut row = String::from("     ");
                    json::push_int_rows(&mut row, &c);
                    row
                })
                .collect();
            push_objects(&mut s, "    ", &rows);
        }
        let uvs = layout.uv_sources();
        if !uvs.is_empty() {
            s.push_str(",\n    \"uvs\": {");
            for (i, &(n, _)) in uvs.iter().enumerate() {
                s.push_str(if i == 0 { "\n" } else { ",\n" });
                let _ = write!(s, "     {}: ", json::string(Attribute::Tex(n).name()));
                let rows: Vec<String> = tris
                    .iter()
                    .map(|t| {
                        let mut row = String::from("      [");
                        for (k, v) in t.iter().enumerate() {
                            if k > 0 {
                                row.push(',');
                            }
                            let uv = v
                                .get(Attribute::Tex(n))
                                .and_then(|i| self.uv(&layout, n, i))
                                .unwrap_or_default();
                            json::push_f32_array(&mut row, &uv);
                        }
                        row.push(']');
                        row
                    })
                    .collect();
                push_objects(&mut s, "     ", &rows);
            }
            s.push_str("\n    }");
        }
        s.push_str("\n   }\n  }");
        s
    }
}

/// Bytes of the display list before the first 0x00 command or its end (decoding stops at the
/// first 0x00, so with no primitive that is 0).
fn display_list_used(s: &Surface, layout: &VertexLayout) -> usize {
    s.primitives.last().map_or(0, |p| {
        p.offset + 3 + p.vertices.len() * layout.vertex_size()
    })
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

fn take<T>(v: &[T], n: usize) -> &[T] {
    v.get(..n).unwrap_or(v)
}

/// Writes the stored padding when it still has the right length, else zeros.
fn push_padding(w: &mut ByteWriter, stored: &[u8], len: usize) {
    if stored.len() == len {
        w.bytes(stored);
    } else {
        w.bytes(&vec![0; len]);
    }
}

/// `[\n item,\n item\n<indent>]`, or `[]` when empty; items carry their own indentation.
fn push_objects(s: &mut String, indent: &str, items: &[String]) {
    if items.is_empty() {
        s.push_str("[]");
        return;
    }
    s.push_str("[\n");
    for (i, it) in items.iter().enumerate() {
        if i > 0 {
            s.push_str(",\n");
        }
        s.push_str(it);
    }
    s.push('\n');
    s.push_str(indent);
    s.push(']');
}

fn push_attributes(s: &mut String, attrs: &[(Attribute, AttrType)]) {
    s.push('[');
    for (i, (a, t)) in attrs.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let _ = write!(s, "[{},{}]", json::string(a.name()), t.bits());
    }
    s.push(']');
}

fn material_set_json(set: &MaterialSet) -> String {
    let mut s = String::from("  {\n   \"textures\": ");
    json::push_int_array(&mut s, &set.textures);
    s.push_str(",\n   \"materials\": ");
    let mats: Vec<String> = set
        .materials
        .iter()
        .map(|m| {
            let mut t = format!(
                "    {{\n     \"flags\": {},\n     \"texture_indices\": {},\n     \"va_flags\": {},\n     \"group_index\": {},\n     \"attributes\": ",
                m.flags,
                json::int_array(&m.texture_indices),
                m.va_flags,
                m.group_index
            );
            push_attributes(&mut t, &m.attributes());
            let _ = write!(t, ",\n     \"tex0_short_uv\": {}\n    }}", m.lightmap_uvs());
            t
        })
        .collect();
    push_objects(&mut s, "   ", &mats);
    s.push_str("\n  }");
    s
}

/// Decoded geometry of a model, one entry per surface.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    /// The surfaces in file order.
    pub surfaces: Vec<MeshSurface>,
}

/// One surface as an indexed triangle list.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MeshSurface {
    /// Material index into material set 0.
    pub material_index: u32,
    /// The texture coordinates each vertex carries (`TEXn`, source array), in the order of
    /// [`MeshVertex::uvs`].
    pub uv_sources: Vec<(u8, UvSource)>,
    /// The distinct vertices, in first-use order.
    pub vertices: Vec<MeshVertex>,
    /// Triangles as indices into [`MeshSurface::vertices`], corners in GX order (clockwise
    /// front faces), degenerate ones dropped.
    pub triangles: Vec<[u32; 3]>,
}

impl MeshSurface {
    /// The triangles with their winding reversed (`a, c, b`), for counter-clockwise formats
    /// such as glTF (spec §5.7; the engine's cull setting is not confirmed, §9).
    pub fn reversed_triangles(&self) -> Vec<[u32; 3]> {
        self.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect()
    }
}

/// One vertex of a [`MeshSurface`].
#[derive(Debug, Clone, PartialEq)]
pub struct MeshVertex {
    /// The display-list indices it came from.
    pub indices: VertexIndices,
    /// Index into the position array: the CSKR rule whose range holds it skins this vertex.
    pub position_index: u32,
    /// Bind-pose position.
    pub position: Vec3,
    /// Normal, decoded (s16 / 16384 for short normals), if the surface has normals.
    pub normal: Option<Vec3>,
    /// RGBA8 colour 0, if present.
    pub color: Option<[u8; 4]>,
    /// Texture coordinates in the order of [`MeshSurface::uv_sources`].
    pub uvs: Vec<[f32; 2]>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 384-byte model of spec §7, built from the struct.
    fn minimal() -> Cmdl {
        let layout = VertexLayout {
            attributes: va_attributes(0xF),
            tex0_short_uvs: false,
        };
        let v = |p: u16| VertexIndices::with(&[(Attribute::Pos, p), (Attribute::Nrm, 0)]);
        let prims = vec![Primitive {
            command: 0x90,
            offset: 0,
            vertices: vec![v(0), v(1), v(2)],
        }];
        let display_list = layout.encode(&prims).unwrap();
        let third = f32::from_bits(0x3EAA_AAAB);
        Cmdl {
            magic: MAGIC,
            version: 2,
            flags: 0,
            bounds_min: [0.0; 3],
            bounds_max: [1.0, 1.0, 0.0],
            header_padding: vec![0; 24],
            material_sets: vec![MaterialSet {
                textures: vec![],
                materials: vec![Material {
                    flags: 0,
                    texture_indices: vec![],
                    va_flags: 0xF,
                    group_index: 0,
                    // blend 0, 1 colour channel (flags 0), 0 TEV stages, 0 texgens, UV-anim 4/0
                    body: [0u32, 1, 0, 0, 0, 4, 0]
                        .iter()
                        .flat_map(|w| w.to_be_bytes())
                        .collect(),
                }],
                padding: vec![0; 8],
            }],
            positions: vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            normals: NormalArray::Float(vec![[0.0, 0.0, 1.0]]),
            array_padding: ArrayPadding {
                positions: vec![0; 28],
                normals: vec![0; 20],
                ..ArrayPadding::default()
            },
            surface_end_offsets: vec![0x60],
            surface_table_padding: vec![0; 24],
            surfaces: vec![Surface {
                center: [third, third, 0.0],
                material_index: 0,
                normal_hint: true,
                pointer_storage: [0, 0],
                normal: [0.0, 0.0, 1.0],
                extra: vec![],
                header_padding: vec![0; 20],
                display_list,
                padding: vec![],
                primitives: prims,
            }],
            ..Cmdl::default()
        }
    }

    #[test]
    fn spec_minimal_from_structs() {
        let c = minimal();
        let bytes = c.write();
        assert_eq!(bytes.len(), 384);
        let want = include_bytes!("../../../tests-data/vectors-character/cmdl_spec_minimal.cmdl");
        assert_eq!(bytes, want.to_vec());
        let back = Cmdl::parse(&bytes, crate::Game::Mp1).unwrap();
        // Parsing reads the padding-made positions too; the struct had only the real ones.
        assert_eq!(back.positions.len(), 5);
        assert_eq!(back.counts().positions, 3);
        assert_eq!(back.write(), bytes);
        assert!(back.validate().is_empty(), "{:?}", back.validate());
    }

    #[test]
    fn triangle_corners_follow_spec() {
        use PrimitiveKind::*;
        assert_eq!(Quads.triangle_corners(5), vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(Triangles.triangle_corners(7), vec![[0, 1, 2], [3, 4, 5]]);
        assert_eq!(
            TriangleStrip.triangle_corners(5),
            vec![[0, 1, 2], [2, 1, 3], [2, 3, 4]]
        );
        assert_eq!(
            TriangleFan.triangle_corners(5),
            vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]
        );
        for k in [Lines, LineStrip, Points] {
            assert!(k.triangle_corners(9).is_empty());
        }
        assert!(TriangleStrip.triangle_corners(2).is_empty());
        assert_eq!(PrimitiveKind::from_command(0x9A), Some(TriangleStrip));
        assert_eq!(PrimitiveKind::from_command(0x88), None);
        assert_eq!(PrimitiveKind::from_command(0x00), None);
    }

    #[test]
    fn va_flags_decode() {
        let a = va_attributes(0x0000_0B0B);
        assert_eq!(
            a,
            vec![
                (Attribute::Pos, AttrType::Index16),
                (Attribute::Nrm, AttrType::Index8),
                (Attribute::Tex(0), AttrType::Index16),
                (Attribute::Tex(1), AttrType::Index8),
            ]
        );
        // Bits 22 and up are ignored.
        assert!(va_attributes(0xFFC0_0000).is_empty());
        assert_eq!(
            va_attributes(0x0030_0000),
            vec![(Attribute::Tex(6), AttrType::Index16)]
        );
    }

    #[test]
    fn display_list_errors_name_their_offset() {
        let layout = VertexLayout {
            attributes: va_attributes(0x3),
            tex0_short_uvs: false,
        };
        let e = decode_display_list(&[0x90, 0x00, 0x03, 0, 0], &layout, 0x100).unwrap_err();
        assert!(
            matches!(e, Error::Inconsistent { offset: 0x101, .. }),
            "{e}"
        );
        let e = decode_display_list(&[0x90, 0x00], &layout, 0x100).unwrap_err();
        assert!(
            matches!(e, Error::Inconsistent { offset: 0x101, .. }),
            "{e}"
        );
        let e = decode_display_list(&[0x48, 0, 0], &layout, 0x100).unwrap_err();
        assert!(matches!(e, Error::BadValue { offset: 0x100, .. }), "{e}");
        // A list without a NOP ends at its end.
        let p = decode_display_list(&[0xB8, 0x00, 0x01, 0x00, 0x07], &layout, 0).unwrap();
        assert_eq!(p[0].vertices[0].get(Attribute::Pos), Some(7));
    }
}
