//! Echoes' animated scale in glTF. The engine scales a bone's own matrix (its vertices) and its
//! children's offsets, and nothing inherits it (spec §9.3); glTF's node scale scales
//! everything below the node. So each joint's node carries a world scale `G` that the export
//! chooses, written as the ratio `G_i ⊘ G_parent`:
//!
//! - usually `G = s`, the bone's engine scale: its vertices and its children's offsets scale
//!   with the node, as in the engine, and a rotated child of a node with an even scale does
//!   not shear;
//! - `G = 1` for a bone with children whose scale is uneven or zero somewhere (glTF would shear
//!   or collapse them), and for the root (bone 0), whose own matrix the engine never scales:
//!   the bone's scale goes to a helper joint `<bone> (scaled)` below it, which holds the bone's
//!   vertices (the root's stay on the root), and its children's offsets are keyed as `t ⊙ s`.
//!
//! Every joint then sits where the engine puts it at the keys, and every vertex too. Imports
//! read a helper as its bone's scale.

use super::{AnimationSource, Builder, ExportOptions, Track};
use crate::skeleton::{Joint, SCALED_KEY, SCALED_SUFFIX};
use crate::ExportError;
use gltf_json as json;
use retro_anim::cinf::Cinf;
use retro_anim::{Game, Vec3};
use serde_json::json;
use std::collections::{HashMap, HashSet};

/// Scale factors further apart than this are an uneven scale.
const UNEVEN: f32 = 1e-6;

/// A helper joint of the skin (after the CINF's joints, in this order).
#[derive(Debug, Clone, Copy)]
pub(super) struct Helper {
    /// The joint it belongs to.
    pub(super) joint: usize,
    /// Whether the bone's vertices are skinned to the helper instead of the joint.
    pub(super) vertices: bool,
    pub(super) node: json::Index<json::Node>,
}

/// Whether a glTF node could not carry `s` for children: uneven (a rotated child would shear)
/// or zero on some axis (every child would collapse, where the engine keeps their matrices).
fn not_for_children(s: &Vec3) -> bool {
    (s[0] - s[1]).abs() > UNEVEN || (s[1] - s[2]).abs() > UNEVEN || s.contains(&0.0)
}

/// The helpers the document needs, as (joint, takes its vertices): none unless the skeleton is
/// Echoes' and scale is exported.
fn needed(
    cinf: &Cinf,
    joints: &[Joint],
    animations: &[AnimationSource<'_>],
    options: &ExportOptions,
) -> Vec<(usize, bool)> {
    if cinf.game != Game::Mp2 || !options.keep_scale {
        return Vec::new();
    }
    let index: HashMap<u32, usize> = joints.iter().enumerate().map(|(i, j)| (j.id, i)).collect();
    let mut scaled = vec![false; joints.len()];
    let mut awkward = vec![false; joints.len()];
    for a in animations {
        let mut seen = HashSet::new();
        for c in &a.animation.channels {
            // The engine reads a bone's first channel only, as the export does.
            if !seen.insert(c.bone_id) {
                continue;
            }
            let (Some(s), Some(&j)) = (&c.scales, index.get(&c.bone_id)) else {
                continue;
            };
            scaled[j] = true;
            awkward[j] |= s.iter().any(not_for_children);
        }
    }
    let mut parents = vec![false; joints.len()];
    for j in joints {
        if let Some(p) = j.parent {
            parents[p] = true;
        }
    }
    let root = cinf.game.root_bone();
    let out: Vec<(usize, bool)> = (0..joints.len())
        .filter_map(|i| {
            let is_root = joints[i].id == root && joints[i].parent.is_none();
            let helper = scaled[i] && (is_root || (awkward[i] && parents[i]));
            helper.then_some((i, !is_root))
        })
        .collect();
    // Skin joints are 16-bit indices; a skeleton that full gets no helpers.
    if joints.len() + out.len() > usize::from(u16::MAX) + 1 {
        return Vec::new();
    }
    out
}

impl Builder<'_> {
    /// Adds the helper joints `animations` need below their joints' nodes (call once, after the
    /// joint nodes).
    pub(super) fn add_scale_helpers(
        &mut self,
        cinf: &Cinf,
        animations: &[AnimationSource<'_>],
    ) -> Result<(), ExportError> {
        let names: HashSet<String> = self.joints.iter().map(|j| j.name.clone()).collect();
        for (joint, vertices) in needed(cinf, self.joints, animations, self.options) {
            let j = &self.joints[joint];
            let mut name = format!("{}{SCALED_SUFFIX}", j.name);
            while names.contains(&name) {
                name.push('_');
            }
            let node = self.root.push(json::Node {
                name: Some(name),
                extras: super::extras(&json!({ SCALED_KEY: j.id }))?,
                ..Default::default()
            });
            self.root.nodes[self.nodes[joint].value()]
                .children
                .get_or_insert_with(Vec::new)
                .push(node);
            self.helpers.push(Helper {
                joint,
                vertices,
                node,
            });
        }
        Ok(())
    }

    /// How many joints the skin has: the CINF's and the helpers.
    pub(super) fn skin_joint_count(&self) -> usize {
        self.joints.len() + self.helpers.len()
    }

    /// `joints` of skinned vertices with the influences of bones whose vertices a helper holds
    /// moved to it.
    pub(super) fn skin_joints(&self, joints: &[[u16; 4]], weights: &[[f32; 4]]) -> Vec<[u16; 4]> {
        // `needed` keeps every skin index within u16.
        let moved: HashMap<u16, u16> = self
            .helpers
            .iter()
            .enumerate()
            .filter(|(_, h)| h.vertices)
            .map(|(k, h)| (h.joint as u16, (self.joints.len() + k) as u16))
            .collect();
        if moved.is_empty() {
            return joints.to_vec();
        }
        joints
            .iter()
            .zip(weights)
            .map(|(j, w)| {
                std::array::from_fn(|k| match moved.get(&j[k]) {
                    Some(&h) if w[k] != 0.0 => h,
                    _ => j[k],
                })
            })
            .collect()
    }

    /// Turns the engine's scales of one animation (`tracks`, `keys` keys each) into the file's
    /// (see the module doc): each node's scale `G_i ⊘ G_parent` (a scale-only track for a bone
    /// the file does not animate), the offsets of children of unscaled nodes times their
    /// parent's scale, and each helper's keys, which it returns. The `String` is the extras
    /// note, `None` when the animation has no scale.
    #[allow(clippy::type_complexity)]
    pub(super) fn file_scales(
        &mut self,
        tracks: &mut Vec<Track>,
        keys: usize,
    ) -> (Option<String>, Vec<(json::Index<json::Node>, Vec<Vec3>)>) {
        let engine: HashMap<usize, Vec<Vec3>> = tracks
            .iter()
            .filter_map(|t| t.scales.clone().map(|s| (t.joint, s)))
            .collect();
        let ones = vec![[1.0; 3]; keys];
        let helper_keys = self
            .helpers
            .iter()
            .map(|h| (h.node, engine.get(&h.joint).unwrap_or(&ones).clone()))
            .collect();
        if engine.is_empty() {
            return (None, helper_keys);
        }
        let unscaled: HashSet<usize> = self.helpers.iter().map(|h| h.joint).collect();
        let world = |j: usize| (!unscaled.contains(&j)).then(|| engine.get(&j)).flatten();
        let mut at: HashMap<usize, usize> = tracks
            .iter()
            .enumerate()
            .map(|(k, t)| (t.joint, k))
            .collect();
        let mut track_of = |tracks: &mut Vec<Track>, j: usize| -> usize {
            *at.entry(j).or_insert_with(|| {
                tracks.push(Track {
                    joint: j,
                    rotations: Vec::new(),
                    translations: None,
                    scales: None,
                    scale_only: true,
                });
                tracks.len() - 1
            })
        };
        for (j, joint) in self.joints.iter().enumerate() {
            let parent = joint.parent;
            let (own, up) = (world(j), parent.and_then(world));
            let file = match (own, up) {
                (None, None) => None,
                (Some(o), None) => Some(o.clone()),
                (o, Some(p)) => Some(
                    (0..keys)
                        .map(|k| {
                            let o = o.map_or([1.0; 3], |o| o[k]);
                            [o[0] / p[k][0], o[1] / p[k][1], o[2] / p[k][2]]
                        })
                        .collect(),
                ),
            };
            if file.is_some() || engine.contains_key(&j) {
                let k = track_of(tracks, j);
                tracks[k].scales = file;
            }
            // Under an unscaled node the offset carries the parent's scale.
            let Some(ps) = parent
                .filter(|p| unscaled.contains(p))
                .and_then(|p| engine.get(&p))
            else {
                continue;
            };
            let rest = joint.rest;
            let k = track_of(tracks, j);
            let t = tracks[k]
                .translations
                .take()
                .unwrap_or_else(|| vec![rest; keys]);
            tracks[k].translations = Some(
                t.iter()
                    .zip(ps)
                    .map(|(t, s)| [t[0] * s[0], t[1] * s[1], t[2] * s[2]])
                    .collect(),
            );
        }
        // A track left with nothing to key (an in-place root whose scale went to its helper).
        tracks.retain(|t| !(t.scale_only && t.translations.is_none() && t.scales.is_none()));
        let mut note = String::from(
            "each joint's scale is its own over its parent's (the engine does not inherit scale)",
        );
        if !unscaled.is_empty() {
            note.push_str(
                "; the root, and a bone with children whose scale is uneven or zero, have their scale on a helper joint '<bone> (scaled)' (which holds the bone's vertices, but for the root's), and their children's offsets keyed times that scale",
            );
        }
        (Some(note), helper_keys)
    }
}
