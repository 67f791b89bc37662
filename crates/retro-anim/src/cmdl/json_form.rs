//! The canonical JSON form (`NAME.cmdl.json` of the test vectors).

use super::*;
use crate::json::{self, Lines, Object};
use serde::Serialize;

impl Cmdl {
    /// The canonical JSON form (`NAME.cmdl.json` of the character vectors), byte for byte.
    ///
    /// Needs the `json` feature (on by default).
    pub fn to_json(&self) -> String {
        let counts = self.counts();
        json::to_string(&CmdlJson {
            version: self.version,
            flags: self.flags,
            short_normals: self.flags & FLAG_SHORT_NORMALS != 0,
            has_short_uvs: self.flags & FLAG_SHORT_UVS != 0,
            bounds: BoundsJson {
                min: self.bounds_min,
                max: self.bounds_max,
            },
            section_sizes: self.section_sizes(),
            section_capacity: self.capacity(),
            counts,
            arrays: ArraysJson {
                positions: take(&self.positions, counts.positions),
                normals: (0..counts.normals)
                    .filter_map(|i| self.normals.get(i))
                    .collect(),
                colors: take(&self.colors, counts.colors),
                float_uvs: take(&self.float_uvs, counts.float_uvs),
                short_uvs: self.short_uvs.as_ref().map(|su| {
                    take(su, counts.short_uvs.unwrap_or(0))
                        .iter()
                        .map(|uv| uv.map(|c| f32::from(c) / SHORT_UV_SCALE))
                        .collect()
                }),
            },
            material_sets: self.material_sets.iter().map(material_set_json).collect(),
            surface_end_offsets: &self.surface_end_offsets,
            surfaces: self
                .surfaces
                .iter()
                .map(|sf| self.surface_json(sf))
                .collect(),
        })
    }

    fn surface_json<'a>(&'a self, sf: &'a Surface) -> SurfaceJson<'a> {
        let layout = self.layout_for(sf.material_index).unwrap_or_default();
        let used = display_list_used(sf, &layout);
        let decoded = sf.decoded_triangles();
        let tris: Vec<[VertexIndices; 3]> = decoded
            .iter()
            .filter(|t| !is_degenerate(t))
            .copied()
            .collect();
        // A missing value prints as an empty corner.
        let corners = |f: &dyn Fn(&VertexIndices) -> Option<Vec3>| -> CornerRows<Vec<f32>> {
            Lines(
                tris.iter()
                    .map(|t| t.map(|v| f(&v).map_or_else(Vec::new, |p| p.to_vec())))
                    .collect(),
            )
        };
        let uv_sources = layout.uv_sources();
        let triangles = TrianglesJson {
            indices: Object(
                layout
                    .attributes
                    .iter()
                    .map(|&(a, _)| {
                        let rows = tris
                            .iter()
                            .map(|t| t.map(|v| v.get(a).unwrap_or(0)))
                            .collect();
                        (a.name(), rows)
                    })
                    .collect(),
            ),
            positions: layout.has(Attribute::Pos).then(|| {
                corners(&|v| {
                    v.get(Attribute::Pos)
                        .and_then(|i| self.positions.get(i as usize))
                        .copied()
                })
            }),
            normals: layout.has(Attribute::Nrm).then(|| {
                corners(&|v| {
                    v.get(Attribute::Nrm)
                        .and_then(|i| self.normals.get(i as usize))
                })
            }),
            colors: layout.has(Attribute::Clr0).then(|| {
                Lines(
                    tris.iter()
                        .map(|t| {
                            t.map(|v| {
                                v.get(Attribute::Clr0)
                                    .and_then(|i| self.colors.get(i as usize))
                                    .copied()
                                    .unwrap_or_default()
                            })
                        })
                        .collect(),
                )
            }),
            uvs: (!uv_sources.is_empty()).then(|| {
                Object(
                    uv_sources
                        .iter()
                        .map(|&(n, _)| {
                            let rows = tris
                                .iter()
                                .map(|t| {
                                    t.map(|v| {
                                        v.get(Attribute::Tex(n))
                                            .and_then(|i| self.uv(&layout, n, i))
                                            .unwrap_or_default()
                                    })
                                })
                                .collect();
                            (Attribute::Tex(n).name(), Lines(rows))
                        })
                        .collect(),
                )
            }),
        };
        SurfaceJson {
            matrix_bank: sf.mp2_header.map(|(bank, _)| bank),
            surface_group: sf.mp2_header.map(|(_, group)| group),
            material_index: sf.material_index,
            center: sf.center,
            normal: sf.normal,
            normal_hint: sf.normal_hint,
            extra_size: sf.extra.len(),
            header_size: sf.header_size(),
            display_list_size: sf.display_list.len(),
            display_list_used: used,
            display_list_padding_zero: sf
                .display_list
                .get(used..)
                .is_none_or(|t| t.iter().all(|&b| b == 0)),
            attributes: attributes_json(&layout.attributes),
            uv_sources: uv_sources.iter().map(|(_, src)| src.name()).collect(),
            primitives: sf
                .primitives
                .iter()
                .map(|p| PrimitiveJson {
                    command: p.command,
                    primitive: p.kind().map_or("unknown", PrimitiveKind::name),
                    vertex_format: p.vertex_format(),
                    vertex_count: p.vertices.len(),
                })
                .collect(),
            triangles_decoded: decoded.len(),
            degenerate_dropped: decoded.len() - tris.len(),
            triangle_count: tris.len(),
            triangles,
        }
    }
}

/// `[["POS",16],…]`: each attribute's name and its VA type bits.
fn attributes_json(attrs: &[(Attribute, AttrType)]) -> Vec<(&'static str, u32)> {
    attrs.iter().map(|&(a, t)| (a.name(), t.bits())).collect()
}

fn material_set_json(set: &MaterialSet) -> MaterialSetJson<'_> {
    MaterialSetJson {
        textures: &set.textures,
        materials: set
            .materials
            .iter()
            .map(|m| MaterialJson {
                flags: m.flags,
                texture_indices: &m.texture_indices,
                va_flags: m.va_flags,
                group_index: m.group_index,
                attributes: attributes_json(&m.attributes()),
                tex0_short_uv: m.lightmap_uvs(),
                mp2_words: m.mp2_words,
            })
            .collect(),
    }
}

/// The JSON form of a [`Cmdl`] (borrowed where the model holds the values as printed).
#[derive(Serialize)]
struct CmdlJson<'a> {
    version: u32,
    flags: u32,
    short_normals: bool,
    has_short_uvs: bool,
    bounds: BoundsJson,
    section_sizes: Vec<usize>,
    section_capacity: ArrayCounts,
    counts: ArrayCounts,
    arrays: ArraysJson<'a>,
    material_sets: Vec<MaterialSetJson<'a>>,
    surface_end_offsets: &'a [u32],
    surfaces: Vec<SurfaceJson<'a>>,
}

#[derive(Serialize)]
struct BoundsJson {
    min: Vec3,
    max: Vec3,
}

/// The arrays up to the counts the display lists use (normals and short UVs decoded).
#[derive(Serialize)]
struct ArraysJson<'a> {
    positions: &'a [Vec3],
    normals: Vec<Vec3>,
    colors: &'a [[u8; 4]],
    float_uvs: &'a [[f32; 2]],
    #[serde(skip_serializing_if = "Option::is_none")]
    short_uvs: Option<Vec<[f32; 2]>>,
}

#[derive(Serialize)]
struct MaterialSetJson<'a> {
    textures: &'a [u32],
    materials: Vec<MaterialJson<'a>>,
}

#[derive(Serialize)]
struct MaterialJson<'a> {
    flags: u32,
    texture_indices: &'a [u32],
    va_flags: u32,
    group_index: u32,
    attributes: Vec<(&'static str, u32)>,
    tex0_short_uv: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    mp2_words: Option<[u32; 2]>,
}

#[derive(Serialize)]
struct SurfaceJson<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    matrix_bank: Option<i16>,
    #[serde(skip_serializing_if = "Option::is_none")]
    surface_group: Option<u16>,
    material_index: u32,
    center: Vec3,
    normal: Vec3,
    normal_hint: bool,
    extra_size: usize,
    header_size: usize,
    display_list_size: usize,
    display_list_used: usize,
    display_list_padding_zero: bool,
    attributes: Vec<(&'static str, u32)>,
    uv_sources: Vec<&'static str>,
    primitives: Vec<PrimitiveJson>,
    triangles_decoded: usize,
    degenerate_dropped: usize,
    triangle_count: usize,
    triangles: TrianglesJson<'a>,
}

#[derive(Serialize)]
struct PrimitiveJson {
    command: u8,
    primitive: &'static str,
    vertex_format: u8,
    vertex_count: usize,
}

/// One row per triangle, one value per corner, a row per line.
type CornerRows<T> = Lines<Vec<[T; 3]>>;

/// The non-degenerate triangles: per attribute the corner indices, then the corners' values.
#[derive(Serialize)]
struct TrianglesJson<'a> {
    indices: Object<&'a str, Vec<[u16; 3]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    positions: Option<CornerRows<Vec<f32>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    normals: Option<CornerRows<Vec<f32>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    colors: Option<CornerRows<[u8; 4]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    uvs: Option<Object<&'a str, CornerRows<[f32; 2]>>>,
}

/// The first `n` entries of `v` (all of it when shorter).
fn take<T>(v: &[T], n: usize) -> &[T] {
    v.get(..n).unwrap_or(v)
}
