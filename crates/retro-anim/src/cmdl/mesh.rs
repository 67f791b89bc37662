//! Mesh building: the decoded geometry an exporter uses.

use super::*;

impl Cmdl {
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
                matrix_bank: s.matrix_bank(),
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

    pub(crate) fn mesh_vertex(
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
    /// MP2: the surface's matrix bank (§6.1); a vertex's PNMTXIDX selects a slot in it.
    pub matrix_bank: Option<i16>,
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
