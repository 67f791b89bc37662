//! Surfaces (§5.6, §6.2): the header and the display list of one surface section.

use super::*;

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
    /// MP2: +0x2C `s16` matrix bank (§6.1) and +0x2E `u16` surface group (meaning open).
    pub mp2_header: Option<(i16, u16)>,
    /// +0x2C (MP2: +0x30): extra data (`extraSize` at +0x1C is its length).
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
    /// Bytes of the header before the extra data: 0x2C, MP2 0x30.
    pub fn fixed_size(&self) -> usize {
        SURFACE_FIXED_SIZE + if self.mp2_header.is_some() { 4 } else { 0 }
    }

    /// Offset of the display list from the surface start: `ROUND_UP_32(0x2C + extraSize)`
    /// (MP2: `0x30 + extraSize`).
    pub fn header_size(&self) -> usize {
        round_up_32(self.fixed_size() + self.extra.len())
    }

    /// MP2: the matrix bank whose rules skin this surface's vertices (None for MP1).
    pub fn matrix_bank(&self) -> Option<i16> {
        self.mp2_header.map(|(b, _)| b)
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

pub(crate) fn parse_surface(data: &[u8], start: usize, end: usize, game: Game) -> Result<Surface> {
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
    let mp2_header = if game == Game::Mp2 {
        Some((r.i16("surface matrix bank")?, r.u16("surface group")?))
    } else {
        None
    };
    let fixed = r.offset() - start;
    r.check_count("surface extra size", extra_at, u64::from(extra_size), 1)?;
    let extra = r.take(extra_size as usize, "surface extra data")?.to_vec();
    let header_size = round_up_32(fixed + extra.len());
    let header_padding = r
        .take(header_size - fixed - extra.len(), "surface header padding")?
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
        mp2_header,
        extra,
        header_padding,
        display_list,
        padding,
        primitives: Vec::new(),
    })
}
