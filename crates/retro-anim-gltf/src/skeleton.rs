//! The joint layout a CINF gives (spec §7, ECOSYSTEM §3.1): one joint per bone in
//! [`bone_order`], parents from the parent ids, rest translation `origin − parent origin`,
//! identity rest rotation.

use crate::ExportError;
use retro_anim::cinf::Cinf;
use retro_anim::pose::bone_order;
use retro_anim::Vec3;
use std::collections::{HashMap, HashSet};

/// The name suffix of the helper joint that carries an Echoes bone's scale (and vertices) when
/// the bone's own node cannot (see the export); an import reads it as that bone's scale.
pub(crate) const SCALED_SUFFIX: &str = " (scaled)";
/// That helper's extras key, whose value is the bone id.
pub(crate) const SCALED_KEY: &str = "scaled_joint_of";

/// One joint of the exported skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// CINF bone id.
    pub id: u32,
    /// Node name: the CINF name, or `bone_ID`, made unique.
    pub name: String,
    /// Index of the parent joint in the joint list, `None` for a root.
    pub parent: Option<usize>,
    /// Rest local offset in Retro model axes ([`Cinf::rest_offset`]).
    pub rest: Vec3,
    /// Rest model-space position in Retro axes: the rest offsets summed down the tree in double
    /// precision (what a glTF viewer computes from the node translations).
    pub model: [f64; 3],
}

/// The node name of each bone, in [`bone_order`]: the CINF name when it has one, else
/// `bone_ID`; a name already taken gets `_ID` appended (then a counter), so every joint is
/// unique, as Blender needs for bone names.
pub fn joint_names(cinf: &Cinf) -> Vec<(u32, String)> {
    let mut used: HashSet<String> = HashSet::new();
    bone_order(cinf)
        .into_iter()
        .map(|id| {
            let base = cinf
                .name_of(id)
                .filter(|n| !n.trim().is_empty())
                .unwrap_or_else(|| format!("bone_{id}"));
            let mut name = base.clone();
            let mut n = 1u32;
            while used.contains(&name) {
                name = if n == 1 {
                    format!("{base}_{id}")
                } else {
                    format!("{base}_{id}_{n}")
                };
                n += 1;
            }
            used.insert(name.clone());
            (id, name)
        })
        .collect()
}

/// Builds the joint list, rejecting skeletons glTF cannot express (no bones, a parent loop,
/// non-finite rest positions).
pub fn joints(cinf: &Cinf) -> Result<Vec<Joint>, ExportError> {
    let names = joint_names(cinf);
    if names.is_empty() {
        return Err(ExportError::EmptySkeleton);
    }
    let index: HashMap<u32, usize> = names
        .iter()
        .enumerate()
        .map(|(i, (id, _))| (*id, i))
        .collect();
    // MP2 builds its linear joint array in id order: a parent that is not a smaller id is no
    // parent there (spec §9.3), as `retro_anim::pose::Rig` poses it.
    let linear = cinf.game == retro_anim::Game::Mp2;
    let parents: Vec<Option<usize>> = names
        .iter()
        .map(|(id, _)| {
            cinf.parent_of(*id)
                .filter(|p| !linear || p < id)
                .and_then(|p| index.get(&p).copied())
        })
        .collect();
    // Walk each chain once: reaching a bone already on the current walk is a loop. Finished
    // bones are not walked again, so this is linear even for long chains.
    let mut state = vec![0u8; names.len()]; // 0 unseen, 1 on this walk, 2 done
    for i in 0..names.len() {
        let mut walk = Vec::new();
        let mut at = i;
        loop {
            match state[at] {
                2 => break,
                1 => {
                    return Err(ExportError::SkeletonCycle {
                        bone_id: names[at].0,
                    })
                }
                _ => {}
            }
            state[at] = 1;
            walk.push(at);
            match parents[at] {
                Some(p) => at = p,
                None => break,
            }
        }
        for j in walk {
            state[j] = 2;
        }
    }
    for (id, _) in &names {
        if let Some(b) = cinf.bone(*id) {
            if b.origin.iter().any(|c| !c.is_finite()) {
                return Err(ExportError::NonFiniteOrigin { bone_id: *id });
            }
        }
    }
    let rest: Vec<Vec3> = names
        .iter()
        .enumerate()
        .map(|(i, (id, _))| match parents[i] {
            Some(_) => cinf.rest_offset(*id),
            // No parent joint (or, in MP2, a parent the linear array ignores): the origin.
            None => cinf.bone(*id).map_or([0.0; 3], |b| b.origin),
        })
        .collect();
    let mut model: Vec<Option<[f64; 3]>> = vec![None; names.len()];
    for i in 0..names.len() {
        // Walk up to the first resolved ancestor, then fill back down (the tree has no loops).
        let mut chain = vec![i];
        while let Some(&j) = chain.last() {
            match parents[j] {
                Some(p) if model[p].is_none() => chain.push(p),
                _ => break,
            }
        }
        for &j in chain.iter().rev() {
            if model[j].is_some() {
                continue;
            }
            let base = parents[j].and_then(|p| model[p]).unwrap_or([0.0; 3]);
            let r = rest[j].map(f64::from);
            model[j] = Some([base[0] + r[0], base[1] + r[1], base[2] + r[2]]);
        }
    }
    Ok(names
        .into_iter()
        .enumerate()
        .map(|(i, (id, name))| Joint {
            id,
            name,
            parent: parents[i],
            rest: rest[i],
            model: model[i].unwrap_or([0.0; 3]),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use retro_anim::cinf::{Bone, BoneName};

    fn bone(id: u32, parent_id: u32, origin: [f32; 3]) -> Bone {
        Bone {
            rotations: None,
            id,
            parent_id,
            origin,
            linked_ids: vec![],
        }
    }

    #[test]
    fn names_are_unique_and_fall_back_to_ids() {
        let cinf = Cinf {
            game: retro_anim::Game::Mp1,
            bones: vec![
                bone(3, 2, [0.0; 3]),
                bone(4, 3, [0.0; 3]),
                bone(5, 3, [0.0; 3]),
            ],
            build_order: vec![3, 4, 5],
            names: vec![
                BoneName {
                    name: b"arm".to_vec(),
                    bone_id: 4,
                },
                BoneName {
                    name: b"arm".to_vec(),
                    bone_id: 5,
                },
            ],
            trailing: vec![],
        };
        let names: Vec<String> = joint_names(&cinf).into_iter().map(|x| x.1).collect();
        assert_eq!(names, ["bone_3", "arm", "arm_5"]);
    }

    #[test]
    fn rest_positions_sum_to_the_origins() {
        let cinf = Cinf {
            bones: vec![
                bone(3, 2, [0.0, 0.0, 1.0]),
                bone(4, 3, [0.0, 0.5, 1.0]),
                bone(5, 4, [0.25, 0.5, 1.5]),
            ],
            build_order: vec![5, 4, 3],
            ..Cinf::default()
        };
        let j = joints(&cinf).unwrap();
        assert_eq!(j.iter().map(|j| j.id).collect::<Vec<_>>(), [5, 4, 3]);
        assert_eq!(j[0].parent, Some(1));
        assert_eq!(j[2].parent, None);
        assert_eq!(j[0].rest, [0.25, 0.0, 0.5]);
        assert_eq!(j[0].model, [0.25, 0.5, 1.5]);
    }

    #[test]
    fn loops_and_empty_skeletons_are_errors() {
        let cinf = Cinf {
            bones: vec![bone(4, 5, [0.0; 3]), bone(5, 4, [0.0; 3])],
            build_order: vec![4, 5],
            ..Cinf::default()
        };
        assert!(matches!(
            joints(&cinf),
            Err(ExportError::SkeletonCycle { .. })
        ));
        let own = Cinf {
            bones: vec![bone(4, 4, [0.0; 3])],
            ..Cinf::default()
        };
        assert!(matches!(
            joints(&own),
            Err(ExportError::SkeletonCycle { .. })
        ));
        assert_eq!(joints(&Cinf::default()), Err(ExportError::EmptySkeleton));
    }
}
