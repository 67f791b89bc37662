//! Vertex formats (§5.4, §5.5, §6.2): the attributes of the VA flags, their index types, the
//! UV sources, the vertex layout of a surface, and the stored arrays.

use super::*;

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
    /// Texture coordinate `n` (0–6, MP2 also 7; bits 8 + 2n).
    Tex(u8),
    /// MP2: the position/normal matrix index, a one-byte GX matrix slot `3k` (VA bit 24).
    PnMtxIdx,
    /// MP2: texture matrix index `n` (0–6; VA bit 25 + n), a one-byte value.
    TexMtxIdx(u8),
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

    /// MP2's attributes in display-list (GX) order: the matrix indices first, then MP1's
    /// eleven and TEX7 (§6.2).
    pub const MP2_ALL: [Attribute; SLOT_COUNT] = [
        Attribute::PnMtxIdx,
        Attribute::TexMtxIdx(0),
        Attribute::TexMtxIdx(1),
        Attribute::TexMtxIdx(2),
        Attribute::TexMtxIdx(3),
        Attribute::TexMtxIdx(4),
        Attribute::TexMtxIdx(5),
        Attribute::TexMtxIdx(6),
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
        Attribute::Tex(7),
    ];

    /// Index into [`VertexIndices`]: for POS … TEX7 also the 2-bit field number in the VA
    /// flags (bits `2·slot`); the matrix indices come after them.
    pub fn slot(self) -> usize {
        match self {
            Attribute::Pos => 0,
            Attribute::Nrm => 1,
            Attribute::Clr0 => 2,
            Attribute::Clr1 => 3,
            Attribute::Tex(n) => 4 + n as usize,
            Attribute::PnMtxIdx => 12,
            Attribute::TexMtxIdx(n) => 13 + n as usize,
        }
    }

    /// Whether it is a one-byte matrix index (no array behind it).
    pub fn is_matrix_index(self) -> bool {
        matches!(self, Attribute::PnMtxIdx | Attribute::TexMtxIdx(_))
    }

    /// The name the JSON uses: `POS`, `NRM`, `CLR0`, `CLR1`, `TEX0` … `TEX7`, `PNMTXIDX`,
    /// `TEX0MTXIDX` … `TEX6MTXIDX`.
    pub fn name(self) -> &'static str {
        const TEX: [&str; 8] = [
            "TEX0", "TEX1", "TEX2", "TEX3", "TEX4", "TEX5", "TEX6", "TEX7",
        ];
        const MTX: [&str; 7] = [
            "TEX0MTXIDX",
            "TEX1MTXIDX",
            "TEX2MTXIDX",
            "TEX3MTXIDX",
            "TEX4MTXIDX",
            "TEX5MTXIDX",
            "TEX6MTXIDX",
        ];
        match self {
            Attribute::Pos => "POS",
            Attribute::Nrm => "NRM",
            Attribute::Clr0 => "CLR0",
            Attribute::Clr1 => "CLR1",
            Attribute::Tex(n) => TEX.get(n as usize).copied().unwrap_or("TEX?"),
            Attribute::PnMtxIdx => "PNMTXIDX",
            Attribute::TexMtxIdx(n) => MTX.get(n as usize).copied().unwrap_or("TEX?MTXIDX"),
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
    /// MP2's matrix-index attributes: a one-byte value (VA bits 24–31).
    Byte,
}

impl AttrType {
    /// Index width in bits as the JSON gives it (0 for [`AttrType::Direct`]).
    pub fn bits(self) -> u32 {
        match self {
            AttrType::Direct => 0,
            AttrType::Index8 | AttrType::Byte => 8,
            AttrType::Index16 => 16,
        }
    }

    /// Bytes the index takes (None for [`AttrType::Direct`], whose size is not defined here).
    pub fn size(self) -> Option<usize> {
        match self {
            AttrType::Direct => None,
            AttrType::Index8 | AttrType::Byte => Some(1),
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

/// The present attributes of VA flags for `game`, in display-list order: MP1 as
/// [`va_attributes`]; MP2 (§6.2) the one-bit matrix indices of bits 24–31 first, then twelve
/// 2-bit fields POS … TEX7.
pub fn va_attributes_for(game: Game, va_flags: u32) -> Vec<(Attribute, AttrType)> {
    if game == Game::Mp1 {
        return va_attributes(va_flags);
    }
    Attribute::MP2_ALL
        .iter()
        .filter_map(|&a| {
            let t = match a {
                Attribute::PnMtxIdx => (va_flags >> 24) & 1,
                Attribute::TexMtxIdx(n) => (va_flags >> (25 + u32::from(n))) & 1,
                _ => (va_flags >> (2 * a.slot())) & 3,
            };
            let t = match (a.is_matrix_index(), t) {
                (true, 1) => AttrType::Byte,
                (false, 1) => AttrType::Direct,
                (false, 2) => AttrType::Index8,
                (false, 3) => AttrType::Index16,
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
                        AttrType::Index8 | AttrType::Byte => {
                            w.u8(u8::try_from(idx).map_err(|_| {
                                Error::InvalidInput(format!(
                                "primitive {pi} vertex {vi}: {} index {idx} does not fit 8 bits",
                                a.name()
                            ))
                            })?)
                        }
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
pub struct VertexIndices(pub [Option<u16>; SLOT_COUNT]);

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

/// Entries per vertex array: what a section holds, or what the display lists use. With the
/// `json` feature it serializes as the `section_capacity` and `counts` members of the JSON form.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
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
    #[cfg_attr(feature = "json", serde(skip_serializing_if = "Option::is_none"))]
    pub short_uvs: Option<usize>,
}
