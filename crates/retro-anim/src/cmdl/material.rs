//! Material sets (§5.3, §6.2): the words geometry needs, the rest kept raw.

use super::*;

/// One material: the words geometry needs, then the rest of its bytes verbatim.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Material {
    /// +0x00: material flags ([`MATERIAL_LIGHTMAP_UVS`] and the others of spec §5.3).
    pub flags: u32,
    /// +0x08: indices into the set's texture list.
    pub texture_indices: Vec<u32>,
    /// Vertex attribute flags (spec §5.4).
    pub va_flags: u32,
    /// MP2: the two words between the VA flags and the group index (meaning open, §6.2).
    pub mp2_words: Option<[u32; 2]>,
    /// Group index.
    pub group_index: u32,
    /// Everything after the group index up to the material's end (konst colours, blend modes,
    /// TEV stages, texgens, UV animations), kept raw.
    pub body: Vec<u8>,
}

impl Material {
    /// Bytes this material takes.
    pub fn size(&self) -> usize {
        MATERIAL_MIN_SIZE
            + 4 * self.texture_indices.len()
            + if self.mp2_words.is_some() { 8 } else { 0 }
            + self.body.len()
    }

    /// The present attributes of its VA flags.
    pub fn attributes(&self) -> Vec<(Attribute, AttrType)> {
        let game = if self.mp2_words.is_some() {
            Game::Mp2
        } else {
            Game::Mp1
        };
        va_attributes_for(game, self.va_flags)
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

pub(crate) fn parse_material_set(
    data: &[u8],
    start: usize,
    end: usize,
    game: Game,
) -> Result<MaterialSet> {
    let mut r = section_reader(data, start, end);
    let textures = r.list("material set texture count", 4, |r| {
        r.u32("material set texture id")
    })?;
    let count_at = r.offset();
    // Each material needs its end offset and at least its four fixed words.
    let ends = r.list("material count", 4 + MATERIAL_MIN_SIZE, |r| {
        r.u32("material end offset")
    })?;
    let base = r.offset();
    let mut materials = Vec::with_capacity(ends.len());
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
            let mp2_words = if game == Game::Mp2 {
                Some([mr.u32("material MP2 word")?, mr.u32("material MP2 word")?])
            } else {
                None
            };
            let group_index = mr.u32("material group index")?;
            Ok(Material {
                flags,
                texture_indices,
                va_flags,
                mp2_words,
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
