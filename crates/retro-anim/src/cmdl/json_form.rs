//! The canonical JSON form (`NAME.cmdl.json` of the test vectors).

use super::*;

impl Cmdl {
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

    pub(crate) fn surface_json(&self, sf: &Surface) -> String {
        let layout = self.layout_for(sf.material_index).unwrap_or_default();
        let used = display_list_used(sf, &layout);
        let padding_zero = sf
            .display_list
            .get(used..)
            .is_none_or(|t| t.iter().all(|&b| b == 0));
        let mut s = String::from("  {\n");
        if let Some((bank, group)) = sf.mp2_header {
            let _ = write!(
                s,
                "   \"matrix_bank\": {bank},\n   \"surface_group\": {group},\n"
            );
        }
        let _ = write!(
            s,
            "   \"material_index\": {},\n   \"center\": {},\n   \"normal\": {},\n   \"normal_hint\": {},\n   \"extra_size\": {},\n   \"header_size\": {},\n   \"display_list_size\": {},\n   \"display_list_used\": {used},\n   \"display_list_padding_zero\": {padding_zero},\n   \"attributes\": ",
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

/// `[\n item,\n item\n<indent>]`, or `[]` when empty; items carry their own indentation.
pub(crate) fn push_objects(s: &mut String, indent: &str, items: &[String]) {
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

pub(crate) fn push_attributes(s: &mut String, attrs: &[(Attribute, AttrType)]) {
    s.push('[');
    for (i, (a, t)) in attrs.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        let _ = write!(s, "[{},{}]", json::string(a.name()), t.bits());
    }
    s.push(']');
}

pub(crate) fn material_set_json(set: &MaterialSet) -> String {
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
            let _ = write!(t, ",\n     \"tex0_short_uv\": {}", m.lightmap_uvs());
            if let Some(w) = m.mp2_words {
                let _ = write!(t, ",\n     \"mp2_words\": [{},{}]", w[0], w[1]);
            }
            t.push_str("\n    }");
            t
        })
        .collect();
    push_objects(&mut s, "   ", &mats);
    s.push_str("\n  }");
    s
}
