//! Checks: display-list indices against their arrays (on parse) and the engine's rules
//! (`validate`).

use super::*;

impl Cmdl {
    pub(crate) fn array_len(
        &self,
        a: Attribute,
        layout: &VertexLayout,
    ) -> Option<(usize, &'static str)> {
        Some(match a {
            Attribute::Pos => (self.positions.len(), "positions"),
            Attribute::Nrm => (self.normals.len(), "normals"),
            Attribute::Clr0 => (self.colors.len(), "colors"),
            // The engine sets no array for colour 1, and matrix indices are values: nothing
            // to check against.
            Attribute::Clr1 | Attribute::PnMtxIdx | Attribute::TexMtxIdx(_) => return None,
            Attribute::Tex(n) => match (layout.uv_source(n), &self.short_uvs) {
                (UvSource::Short, Some(s)) => (s.len(), "short_uvs"),
                _ => (self.float_uvs.len(), "float_uvs"),
            },
        })
    }

    pub(crate) fn check_indices(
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

    /// Checks what parsing does not: the magic, section sizes that are multiples of 32, stored
    /// surface end offsets against the computed ones, display-list vertex formats against the
    /// model and material flags (spec §5.5), colour-1 attributes (no array), non-zero pointer
    /// words and non-zero display-list padding. All are warnings: the engine copes.
    pub fn validate(&self) -> Vec<Finding> {
        let mut out = Vec::new();
        let mut warn = |rule: &'static str, offset: usize, message: String| {
            out.push(Finding::warning(rule, offset, message));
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
}
