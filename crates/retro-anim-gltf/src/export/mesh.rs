//! The mesh a document's skin deforms: the bone mesh, or the character's CMDL skinned by its
//! CSKR.

use super::{extras, Builder};
use crate::buffer::Use;
use crate::character::{CharacterModel, SkinnedMesh};
use crate::mesh::bone_mesh;
use crate::ExportError;
use gltf_json as json;
use json::validation::Checked;
use serde_json::json;

impl Builder<'_> {
    pub(super) fn mesh(
        &mut self,
        skin: json::Index<json::Skin>,
    ) -> Option<json::Index<json::Node>> {
        let axis = self.options.up_axis;
        let m = bone_mesh(self.joints);
        if m.positions.is_empty() {
            return None;
        }
        let positions: Vec<[f32; 3]> = m.positions.iter().map(|&p| axis.position(p)).collect();
        let normals: Vec<[f32; 3]> = m.normals.iter().map(|&n| axis.position(n)).collect();
        // One influence per vertex; unused slots are joint 0 with weight 0, as the validator
        // asks (no duplicate used joints, no non-zero joint with zero weight).
        let joints: Vec<[u16; 4]> = m.joint.iter().map(|&j| [j, 0, 0, 0]).collect();
        let weights: Vec<[f32; 4]> = m.joint.iter().map(|_| [1.0, 0.0, 0.0, 0.0]).collect();
        let joints = self.skin_joints(&joints, &weights);
        let pos = self
            .bin
            .floats(&mut self.root, &positions, Use::Vertex, true);
        let nor = self
            .bin
            .floats(&mut self.root, &normals, Use::Vertex, false);
        let count = self.skin_joint_count();
        let joi = self.bin.joints(&mut self.root, &joints, count);
        let wei = self
            .bin
            .floats(&mut self.root, &weights, Use::Vertex, false);
        let material = self.root.push(json::Material {
            name: Some("bone".into()),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor([0.85, 0.78, 0.62, 1.0]),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(0.7),
                ..Default::default()
            },
            ..Default::default()
        });
        let mut attributes = std::collections::BTreeMap::new();
        use json::mesh::Semantic;
        attributes.insert(Checked::Valid(Semantic::Positions), pos);
        attributes.insert(Checked::Valid(Semantic::Normals), nor);
        attributes.insert(Checked::Valid(Semantic::Joints(0)), joi);
        attributes.insert(Checked::Valid(Semantic::Weights(0)), wei);
        let mesh = self.root.push(json::Mesh {
            extensions: None,
            extras: None,
            name: Some("bones".into()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: None,
                indices: None,
                material: Some(material),
                mode: Checked::Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        });
        // Skinned mesh nodes must be scene roots without transforms (validator warnings
        // NODE_SKINNED_MESH_NON_ROOT and NODE_SKINNED_MESH_LOCAL_TRANSFORMS).
        Some(self.root.push(json::Node {
            mesh: Some(mesh),
            skin: Some(skin),
            name: Some("bones".into()),
            ..Default::default()
        }))
    }

    /// The character's own mesh: one primitive per CMDL surface, one material per CMDL
    /// material index (a neutral colour: materials and textures are not converted).
    pub(super) fn character_mesh(
        &mut self,
        skin: json::Index<json::Skin>,
        model: &CharacterModel<'_>,
        mesh: &SkinnedMesh,
    ) -> Result<json::Index<json::Node>, ExportError> {
        use json::mesh::Semantic;
        let axis = self.options.up_axis;
        let mut materials: std::collections::BTreeMap<u32, json::Index<json::Material>> =
            std::collections::BTreeMap::new();
        let mut used: Vec<u32> = mesh.primitives.iter().map(|p| p.material_index).collect();
        used.sort_unstable();
        used.dedup();
        for m in used {
            let cmdl_material = model
                .cmdl
                .material_sets
                .first()
                .and_then(|set| set.materials.get(m as usize));
            let ex = json!({
                "cmdl_material_index": m,
                "cmdl_material_flags": cmdl_material.map(|x| x.flags),
                "note": "CMDL materials and textures are not converted; a neutral colour keeps the surfaces apart",
            });
            let index = self.root.push(json::Material {
                name: Some(format!("material_{m}")),
                pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                    base_color_factor: json::material::PbrBaseColorFactor([0.8, 0.8, 0.8, 1.0]),
                    metallic_factor: json::material::StrengthFactor(0.0),
                    roughness_factor: json::material::StrengthFactor(0.8),
                    ..Default::default()
                },
                extras: extras(&ex)?,
                ..Default::default()
            });
            materials.insert(m, index);
        }
        let mut primitives = Vec::with_capacity(mesh.primitives.len());
        for p in &mesh.primitives {
            let positions: Vec<[f32; 3]> = p.positions.iter().map(|&v| axis.position(v)).collect();
            let pos = self
                .bin
                .floats(&mut self.root, &positions, Use::Vertex, true);
            let mut attributes = std::collections::BTreeMap::new();
            attributes.insert(Checked::Valid(Semantic::Positions), pos);
            if let Some(normals) = &p.normals {
                let n: Vec<[f32; 3]> = normals.iter().map(|&v| axis.position(v)).collect();
                let nor = self.bin.floats(&mut self.root, &n, Use::Vertex, false);
                attributes.insert(Checked::Valid(Semantic::Normals), nor);
            }
            for (k, (_, _, uv)) in p.uvs.iter().enumerate() {
                let Ok(set) = u32::try_from(k) else { break };
                let acc = self.bin.floats(&mut self.root, uv, Use::Vertex, false);
                attributes.insert(Checked::Valid(Semantic::TexCoords(set)), acc);
            }
            let joints = self.skin_joints(&p.joints, &p.weights);
            let count = self.skin_joint_count();
            let joi = self.bin.joints(&mut self.root, &joints, count);
            attributes.insert(Checked::Valid(Semantic::Joints(0)), joi);
            let wei = self
                .bin
                .floats(&mut self.root, &p.weights, Use::Vertex, false);
            attributes.insert(Checked::Valid(Semantic::Weights(0)), wei);
            let indices = self
                .bin
                .indices(&mut self.root, &p.triangles, p.positions.len());
            let ex = json!({
                "cmdl_surface": p.surface,
                "cmdl_material_index": p.material_index,
                "uv_sources": p.uvs.iter().map(|(t, src, _)| json!({
                    "attribute": format!("TEX{t}"),
                    "array": src.name(),
                })).collect::<Vec<_>>(),
            });
            primitives.push(json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: extras(&ex)?,
                indices: Some(indices),
                material: materials.get(&p.material_index).copied(),
                mode: Checked::Valid(json::mesh::Mode::Triangles),
                targets: None,
            });
        }
        let ex = json!({
            "model_source": model.model_source,
            "skin_source": model.skin_source,
            "skinning": match model.cskr.game() {
                retro_anim::Game::Mp1 => "engine rule (ANIM spec 7): R_b (v - origin_b) + P_b, origin 0 for bone 3 (its inverse bind matrix is the identity); the first 3 weights of the position's CSKR rule, normalised",
                retro_anim::Game::Mp2 => "engine rule (CONTAINERS spec 6.1): R_b (v - origin_b) + P_b with every bone's CINF origin; the rule of a corner through its surface's matrix bank and PNMTXIDX slot; one weight binds fully to its bone, none to the unposed root bone 0, two or three are normalised",
            },
            "winding": "GX triangles reversed to counter-clockwise",
            "empty_surfaces": mesh.empty_surfaces,
        });
        let mesh_index = self.root.push(json::Mesh {
            extensions: None,
            extras: extras(&ex)?,
            name: Some(model.name.to_string()),
            primitives,
            weights: None,
        });
        // A scene root without a transform, as for the bone mesh (validator warnings
        // NODE_SKINNED_MESH_NON_ROOT and NODE_SKINNED_MESH_LOCAL_TRANSFORMS).
        Ok(self.root.push(json::Node {
            mesh: Some(mesh_index),
            skin: Some(skin),
            name: Some(model.name.to_string()),
            ..Default::default()
        }))
    }
}
