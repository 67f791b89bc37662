//! The bone map between the games and the CINF conversion (spec §0.2, §8, §8.1).

use super::Converted;
use crate::cinf::{Bone, BoneName, Cinf};
use crate::error::{Error, Result};
use crate::game::Game;
use crate::math::IDENTITY;
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};

/// Echoes ids stop below its sentinels (97 the root's parent, 99 none): at most 97 bones.
const MP2_MAX_BONES: usize = 97;

/// How one skeleton's bone ids change between the games.
///
/// - Metroid Prime → Echoes: Echoes poses joint i from channel i with every parent before its
///   child (spec §8.1, §9.3), so bones are numbered 0, 1, 2, … from bone 3 (the root) in an
///   order where each parent comes first, lowest id first. A skeleton whose ids already run
///   3, 4, 5, … with parents first gets MP1 id − 3, as in retail (§0.2); a gap closes up
///   (3, 4, 6 → 0, 1, 2, as RDS's retail comparison shows).
/// - Echoes → Metroid Prime: id + 3, so Echoes' bone 0 becomes Metroid Prime's root bone 3.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoneMap {
    /// The skeleton's game.
    pub from: Game,
    /// The game converted to.
    pub to: Game,
    /// (source id, target id) for every bone of the skeleton, in target id order.
    pub pairs: Vec<(u32, u32)>,
}

impl BoneMap {
    /// The map for `cinf`'s bones. Fails when `cinf` is already of `to`, or when its bones
    /// cannot be numbered for `to` (named: duplicate ids, no root-motion bone at the root
    /// (MP1 3, Echoes 0), parents that loop, more than 97 bones for Echoes, Echoes ids past 96).
    pub fn for_skeleton(cinf: &Cinf, to: Game) -> Result<BoneMap> {
        if cinf.game == to {
            return Err(invalid(format!(
                "the skeleton is already a {} skeleton",
                to.title()
            )));
        }
        let mut parents = BTreeMap::new();
        for b in &cinf.bones {
            if parents.insert(b.id, b.parent_id).is_some() {
                return Err(invalid(format!(
                    "bone id {} appears twice in the skeleton",
                    b.id
                )));
            }
        }
        let order = parents_first(&parents, cinf.game)?;
        let pairs = match to {
            Game::Mp2 => {
                if order.len() > MP2_MAX_BONES {
                    return Err(invalid(format!(
                        "Echoes holds at most {MP2_MAX_BONES} bones (ids 0–96); this skeleton has {}",
                        order.len()
                    )));
                }
                order.into_iter().zip(0..).collect()
            }
            Game::Mp1 => parents
                .keys()
                .map(|&id| match id.checked_add(3).filter(|&t| t < 100) {
                    Some(t) => Ok((id, t)),
                    None => Err(invalid(format!(
                        "bone {id} has no Metroid Prime id (Echoes id + 3 must stay below 100)"
                    ))),
                })
                .collect::<Result<Vec<_>>>()?,
        };
        Ok(BoneMap {
            from: cinf.game,
            to,
            pairs,
        })
    }

    /// The target id of source bone `id`, if the skeleton has that bone.
    pub fn target_of(&self, id: u32) -> Option<u32> {
        self.pairs.iter().find(|p| p.0 == id).map(|p| p.1)
    }

    /// The source id of target bone `id`, if any.
    pub fn source_of(&self, id: u32) -> Option<u32> {
        self.pairs.iter().find(|p| p.1 == id).map(|p| p.0)
    }

    /// A parent or linked id in the target game: a bone's new id, the root's sentinel for the
    /// source's sentinel, else None.
    fn link(&self, id: u32) -> Option<u32> {
        self.target_of(id)
            .or_else(|| (id == self.from.root_parent()).then(|| self.to.root_parent()))
    }
}

fn invalid(s: String) -> Error {
    Error::InvalidInput(s)
}

/// The bones with every parent before its child, lowest id first, the game's root-motion bone
/// (MP1 3, Echoes 0) first: Kahn's order over the parent tree. Fails when that bone is missing
/// or has a parent, or when parents loop.
fn parents_first(parents: &BTreeMap<u32, u32>, game: Game) -> Result<Vec<u32>> {
    let root = game.root_bone();
    match parents.get(&root) {
        None => {
            return Err(invalid(format!(
                "the skeleton has no bone {root}, the root in {}",
                game.title()
            )))
        }
        Some(p) if parents.contains_key(p) && *p != root => {
            return Err(invalid(format!(
                "bone {root} (the root-motion bone) has parent bone {p}; it must be the root"
            )))
        }
        Some(_) => {}
    }
    let mut children: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    let mut ready = BinaryHeap::new();
    for (&id, &p) in parents {
        if parents.contains_key(&p) && p != id {
            children.entry(p).or_default().push(id);
        } else if id != root {
            ready.push(Reverse(id));
        }
    }
    let mut order = Vec::with_capacity(parents.len());
    let mut next = Some(root);
    while let Some(id) = next.take().or_else(|| ready.pop().map(|r| r.0)) {
        order.push(id);
        for &c in children.get(&id).into_iter().flatten() {
            ready.push(Reverse(c));
        }
    }
    if order.len() < parents.len() {
        let stuck: Vec<String> = parents
            .keys()
            .filter(|id| !order.contains(id))
            .map(u32::to_string)
            .collect();
        return Err(invalid(format!(
            "bones {} do not reach the root (their parents form a loop)",
            stuck.join(", ")
        )));
    }
    Ok(order)
}

/// Rewrites `cinf` for `map.to`: ids, parents and linked ids through the map (the root's
/// sentinel 2 ↔ 97), bones in target id order, the segment list (Echoes: every bone, 0..N−1),
/// names, and each bone's two rest quaternions (identity for Echoes, which never poses with
/// them; left out for Metroid Prime, which has none).
pub fn convert_cinf(cinf: &Cinf, map: &BoneMap) -> Result<Converted<Cinf>> {
    if cinf.game != map.from {
        return Err(invalid(format!(
            "the skeleton is a {} skeleton, the bone map is for {}",
            cinf.game.title(),
            map.from.title()
        )));
    }
    let mut notes = Vec::new();
    let mut bones = Vec::with_capacity(map.pairs.len());
    let mut turned = Vec::new();
    for &(src, dst) in &map.pairs {
        let Some(b) = cinf.bone(src) else {
            return Err(invalid(format!("the skeleton has no bone {src}")));
        };
        let linked_ids = b
            .linked_ids
            .iter()
            .map(|&l| {
                map.link(l).ok_or_else(|| {
                    invalid(format!(
                        "bone {src} links to {l}, which is neither a bone nor the root's parent"
                    ))
                })
            })
            .collect::<Result<Vec<_>>>()?;
        bones.push(Bone {
            id: dst,
            parent_id: map
                .target_of(b.parent_id)
                .filter(|_| b.parent_id != src)
                .unwrap_or(map.to.root_parent()),
            origin: b.origin,
            rotations: (map.to == Game::Mp2).then_some([IDENTITY; 2]),
            linked_ids,
        });
        if b.rotations.is_some_and(|r| r != [IDENTITY; 2]) && map.to == Game::Mp1 {
            turned.push(src.to_string());
        }
    }
    if !turned.is_empty() {
        notes.push(format!(
            "the rest quaternions of bones {} left out (Metroid Prime has none; Echoes never poses with them)",
            turned.join(", ")
        ));
    }
    let root = map.from.root_bone();
    if let Some(o) = cinf.bone(root).map(|b| b.origin).filter(|o| *o != [0.0; 3]) {
        notes.push(format!(
            "root bone {root} rests at ({}, {}, {}), not the origin: Metroid Prime poses its root there, Echoes at the origin, so the converted character is drawn elsewhere (retail roots rest at the origin)",
            o[0], o[1], o[2]
        ));
    }
    let build_order = match map.to {
        Game::Mp2 => {
            let missing: Vec<String> = map
                .pairs
                .iter()
                .filter(|p| !cinf.build_order.contains(&p.0))
                .map(|p| p.0.to_string())
                .collect();
            if !missing.is_empty() {
                notes.push(format!(
                    "bones {} were not in the segment list; Echoes poses every bone",
                    missing.join(", ")
                ));
            }
            map.pairs.iter().map(|p| p.1).collect()
        }
        Game::Mp1 => cinf
            .build_order
            .iter()
            .map(|&id| {
                map.target_of(id).ok_or_else(|| {
                    invalid(format!(
                        "the segment list names bone {id}, which the skeleton lacks"
                    ))
                })
            })
            .collect::<Result<Vec<_>>>()?,
    };
    let names = cinf
        .names
        .iter()
        .map(|n| {
            map.target_of(n.bone_id)
                .map(|bone_id| BoneName {
                    name: n.name.clone(),
                    bone_id,
                })
                .ok_or_else(|| {
                    invalid(format!(
                        "the name \"{}\" is for bone {}, which the skeleton lacks",
                        n.name_str(),
                        n.bone_id
                    ))
                })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(Converted {
        value: Cinf {
            game: map.to,
            bones,
            build_order,
            names,
            trailing: Vec::new(),
        },
        notes,
    })
}
