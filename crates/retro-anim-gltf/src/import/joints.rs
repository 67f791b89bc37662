//! Which glTF node drives which CINF bone, and the node forest above them.

use super::tracks::to_dquat;
use super::{ImportError, ImportOptions};

use crate::axis::UpAxis;
use crate::skeleton::{SCALED_KEY, SCALED_SUFFIX};
use glam::{DQuat, DVec3};
use retro_anim::cinf::Cinf;
use retro_anim::pose::bone_order;
use std::collections::HashMap;

/// Blender keeps at most this many bytes of a name (`MAX_NAME` − 1): longer joint names come
/// back from it cut short.
const BLENDER_NAME_BYTES: usize = 63;

/// `name` cut to Blender's name length, at a character boundary as Blender cuts UTF-8.
fn blender_truncated(name: &str) -> &str {
    let mut end = name.len().min(BLENDER_NAME_BYTES);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    &name[..end]
}

/// Matches glTF nodes to CINF bones.
/// Returns the matched joints (bone id → node), the `(scaled)` helpers of our export (bone id
/// → node; see `export/scale.rs`) and the names of the joints that match nothing.
#[allow(clippy::type_complexity)]
fn map_joints(
    doc: &gltf::Gltf,
    cinf: &Cinf,
    opts: &ImportOptions,
) -> (HashMap<u32, usize>, HashMap<u32, usize>, Vec<String>) {
    // CINF names, then our exporter's joint names (which win where they differ).
    let names: Vec<(String, u32)> = cinf
        .names
        .iter()
        .map(|n| (n.name_str().into_owned(), n.bone_id))
        .chain(
            crate::skeleton::joint_names(cinf)
                .into_iter()
                .map(|(id, n)| (n, id)),
        )
        .collect();
    let by_name: HashMap<String, u32> = names
        .iter()
        .map(|(n, id)| (n.to_lowercase(), *id))
        .collect();
    // Names Blender would cut short, by their cut form; `None` where two bones share it.
    let mut truncated: HashMap<String, Option<u32>> = HashMap::new();
    for (n, _) in &names {
        if n.len() > BLENDER_NAME_BYTES {
            let id = by_name.get(&n.to_lowercase()).copied();
            truncated
                .entry(blender_truncated(n).to_lowercase())
                .and_modify(|e| {
                    if *e != id {
                        *e = None;
                    }
                })
                .or_insert(id);
        }
    }
    let renames: HashMap<String, String> = opts
        .map
        .iter()
        .map(|(k, v)| (k.to_lowercase(), v.clone()))
        .collect();
    let candidates: Vec<gltf::Node<'_>> = match doc.skins().next() {
        Some(skin) => skin.joints().collect(),
        None => doc.nodes().collect(),
    };
    let mut mapped: HashMap<u32, usize> = HashMap::new();
    let mut scaled: HashMap<u32, usize> = HashMap::new();
    let mut unmapped = Vec::new();
    for node in candidates {
        let name = node.name().unwrap_or("").to_string();
        let extras = node
            .extras()
            .as_ref()
            .and_then(|e| serde_json::from_str::<serde_json::Value>(e.get()).ok());
        // Our export's helper joints for Echoes scale (by extras, or by name from Blender):
        // `<bone> (scaled)` carries the bone's scale.
        let lower = name.to_lowercase();
        let helper_by_extras = extras
            .as_ref()
            .and_then(|v| v.get(SCALED_KEY)?.as_u64())
            .and_then(|id| u32::try_from(id).ok());
        let helper_by_name = || {
            let bone = lower.strip_suffix(SCALED_SUFFIX)?;
            (!by_name.contains_key(&lower)).then(|| by_name.get(bone).copied())?
        };
        if let Some(id) = helper_by_extras.or_else(helper_by_name) {
            if cinf.bone(id).is_some() {
                scaled.entry(id).or_insert(node.index());
            }
            continue;
        }
        let from_extras = extras
            .as_ref()
            .and_then(|v| v["bone_id"].as_u64())
            .and_then(|id| u32::try_from(id).ok())
            .filter(|id| cinf.bone(*id).is_some());
        let from_map = renames.get(&lower).and_then(|target| {
            target
                .parse::<u32>()
                .ok()
                .filter(|id| cinf.bone(*id).is_some())
                .or_else(|| by_name.get(&target.to_lowercase()).copied())
        });
        let id = from_map
            .or(from_extras)
            .or_else(|| by_name.get(&lower).copied())
            .or_else(|| truncated.get(&lower).copied().flatten());
        match id {
            Some(id) if !mapped.contains_key(&id) => {
                mapped.insert(id, node.index());
            }
            _ => unmapped.push(if name.is_empty() {
                format!("node {}", node.index())
            } else {
                name
            }),
        }
    }
    (mapped, scaled, unmapped)
}

/// Each node's depth below its root, every node walked once. glTF validation does not rule out
/// parent loops: a walk stops where it meets itself, the loop's top counting as a root.
fn depths(parent: &[Option<usize>]) -> Vec<usize> {
    const UNSET: usize = usize::MAX;
    let mut depth = vec![UNSET; parent.len()];
    let mut on_walk = vec![false; parent.len()];
    for i in 0..parent.len() {
        let mut walk = Vec::new();
        let mut at = Some(i);
        let mut base = 0;
        while let Some(j) = at {
            if depth[j] != UNSET {
                base = depth[j] + 1;
                break;
            }
            if on_walk[j] {
                break;
            }
            on_walk[j] = true;
            walk.push(j);
            at = parent[j];
        }
        for (k, &j) in walk.iter().rev().enumerate() {
            depth[j] = base + k;
            on_walk[j] = false;
        }
    }
    depth
}

fn trs(node: &gltf::Node<'_>) -> (DVec3, DQuat, DVec3) {
    let (t, r, s) = node.transform().decomposed();
    (
        DVec3::new(f64::from(t[0]), f64::from(t[1]), f64::from(t[2])),
        to_dquat(r),
        DVec3::new(f64::from(s[0]), f64::from(s[1]), f64::from(s[2])),
    )
}

/// The skeleton, the file's joints matched to it, and the glTF node forest above them: what
/// every animation of one import shares.
pub(super) struct Rig<'a> {
    pub(super) cinf: &'a Cinf,
    pub(super) axis: UpAxis,
    /// CINF bones, parents first.
    pub(super) order: Vec<u32>,
    /// Bone id → the glTF node that drives it.
    pub(super) mapped: HashMap<u32, usize>,
    /// Bone id → its `(scaled)` helper node, which carries the bone's Echoes scale.
    pub(super) scaled: HashMap<u32, usize>,
    pub(super) unmapped_joints: Vec<String>,
    pub(super) unmapped_bones: Vec<(u32, String)>,
    /// Each node's parent.
    pub(super) parent: Vec<Option<usize>>,
    /// The matched joints and the nodes above them (only they move them), parents first.
    pub(super) topo: Vec<usize>,
    /// Each node's rest translation, rotation and scale.
    pub(super) rest: Vec<(DVec3, DQuat, DVec3)>,
    /// Whether the joints already follow the engine's convention (identity rest rotations,
    /// unit scale, the CINF hierarchy, nothing above the roots), as our exporter writes them.
    pub(super) direct_rest: bool,
}

impl<'a> Rig<'a> {
    /// Matches the joints; an error when none matches a bone.
    pub(super) fn new(
        doc: &gltf::Gltf,
        cinf: &'a Cinf,
        opts: &ImportOptions,
        axis: UpAxis,
    ) -> Result<Self, ImportError> {
        let (mapped, scaled, unmapped_joints) = map_joints(doc, cinf, opts);
        if mapped.is_empty() {
            return Err(ImportError::NoMatchingJoints(format!(
                "none of the file's joints ({}) matches a bone of the skeleton; use --map to rename",
                unmapped_joints.join(", ")
            )));
        }
        let order = bone_order(cinf);
        let unmapped_bones: Vec<(u32, String)> = order
            .iter()
            .filter(|id| !mapped.contains_key(id))
            .map(|&id| (id, cinf.name_of(id).unwrap_or_else(|| format!("bone_{id}"))))
            .collect();
        let nodes: Vec<gltf::Node<'_>> = doc.nodes().collect();
        let mut parent: Vec<Option<usize>> = vec![None; nodes.len()];
        for n in &nodes {
            for c in n.children() {
                if let Some(p) = parent.get_mut(c.index()) {
                    *p = Some(n.index());
                }
            }
        }
        let depth = depths(&parent);
        let mut relevant = vec![false; nodes.len()];
        for &n in mapped.values().chain(scaled.values()) {
            let mut at = Some(n);
            while let Some(j) = at.filter(|&j| !relevant[j]) {
                relevant[j] = true;
                at = parent[j];
            }
        }
        let mut topo: Vec<usize> = (0..nodes.len()).filter(|&i| relevant[i]).collect();
        topo.sort_by_key(|&i| depth[i]);
        let rest: Vec<(DVec3, DQuat, DVec3)> = nodes.iter().map(trs).collect();
        let is_rest_identity = |(t, r, s): (DVec3, DQuat, DVec3)| {
            t == DVec3::ZERO && r == DQuat::IDENTITY && s == DVec3::ONE
        };
        let direct_rest = order.iter().all(|id| mapped.contains_key(id))
            && order.iter().all(|&id| {
                let n = mapped[&id];
                let (_, r, s) = rest[n];
                let parent_ok = match cinf.parent_of(id) {
                    Some(p) => parent[n] == mapped.get(&p).copied(),
                    // Bounded: a parent loop would never reach a root.
                    None => std::iter::successors(parent[n], |&u| parent[u])
                        .take(nodes.len())
                        .all(|u| is_rest_identity(rest[u])),
                };
                r == DQuat::IDENTITY && s == DVec3::ONE && parent_ok
            });
        Ok(Rig {
            cinf,
            axis,
            order,
            mapped,
            scaled,
            unmapped_joints,
            unmapped_bones,
            parent,
            topo,
            rest,
            direct_rest,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depths_walk_each_node_once_and_stop_on_loops() {
        // 0 ← 1 ← 2, 3 alone, 4 ⇄ 5.
        let parent = [None, Some(0), Some(1), None, Some(5), Some(4)];
        let d = depths(&parent);
        assert_eq!(d[..4], [0, 1, 2, 0]);
        assert_eq!(d[4].abs_diff(d[5]), 1);
        // A long chain is linear work.
        let chain: Vec<Option<usize>> = (0..200_000usize).map(|i| i.checked_sub(1)).collect();
        assert_eq!(depths(&chain)[199_999], 199_999);
    }
}
