//! What an exported document holds, for the one-line report `export-gltf` prints.

use crate::GltfDocument;
use gltf_json as json;

/// Sizes of an exported document.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DocumentCounts {
    /// Joints of the (first) skin, Echoes' scale helpers included.
    pub joints: usize,
    /// Of those, the helper joints that carry Echoes scale (`<bone> (scaled)`).
    pub scale_helpers: usize,
    /// Animations.
    pub animations: usize,
    /// Key times over every animation (each animation's first sampler).
    pub key_times: usize,
    /// Mesh vertices (POSITION accessors).
    pub vertices: u64,
    /// Mesh triangles.
    pub triangles: u64,
}

impl GltfDocument {
    /// Counts joints, animations, key times, vertices and triangles.
    pub fn counts(&self) -> DocumentCounts {
        let root = &self.root;
        let count = |i: Option<&json::Index<json::Accessor>>| {
            i.and_then(|i| root.accessors.get(i.value()))
                .map_or(0, |a| a.count.0)
        };
        let mut c = DocumentCounts {
            joints: root.skins.first().map_or(0, |s| s.joints.len()),
            scale_helpers: root.skins.first().map_or(0, |s| {
                let helper = |j: &json::Index<json::Node>| {
                    let extras = root.nodes.get(j.value()).and_then(|n| n.extras.as_ref());
                    extras.is_some_and(|e| e.get().contains(crate::skeleton::SCALED_KEY))
                };
                s.joints.iter().filter(|j| helper(j)).count()
            }),
            animations: root.animations.len(),
            key_times: root
                .animations
                .iter()
                .filter_map(|a| a.samplers.first())
                .map(|s| count(Some(&s.input)) as usize)
                .sum(),
            ..DocumentCounts::default()
        };
        let positions = json::validation::Checked::Valid(json::mesh::Semantic::Positions);
        for p in root.meshes.iter().flat_map(|m| &m.primitives) {
            c.vertices += count(p.attributes.get(&positions));
            c.triangles += count(p.indices.as_ref()) / 3;
        }
        c
    }
}
