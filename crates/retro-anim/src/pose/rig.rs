//! A skeleton prepared for posing: joint order, parents and rest offsets, built once.

use super::sample::{locate, sample_channel, ChannelSample};
use super::{PoseMode, PoseOptions};
use crate::animation::Animation;
use crate::cinf::Cinf;
use crate::game::Game;
use crate::math::{Quat, Vec3, IDENTITY};
use glam::{DQuat, DVec3};
use std::collections::HashMap;

/// One bone of a posed skeleton.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BonePose {
    /// Bone id.
    pub id: u32,
    /// Sampled local rotation (identity for bones without a channel or rotation track).
    pub rotation: Quat,
    /// Sampled local translation, if the bone's channel has one.
    pub translation: Option<Vec3>,
    /// Sampled local scale, if the bone's channel has one (MP2).
    pub scale: Option<Vec3>,
    /// Model-space rotation.
    pub model_rotation: Quat,
    /// Model-space position of the joint.
    pub model_translation: Vec3,
    /// MP2 with animated scale: the scale of the bone's own matrix (1 for the root).
    pub model_scale: Vec3,
    /// MP2 with animated scale: the joint position when children's offsets are scaled by their
    /// parent's scale (spec §9.3); equal to `model_translation` without scale data.
    pub model_translation_scaled: Vec3,
}

/// One joint of a [`Rig`].
#[derive(Debug, Clone, PartialEq)]
struct Joint {
    id: u32,
    /// Index of the parent joint, if the parent is a joint posed before this one.
    parent: Option<usize>,
    /// Rest local offset (origin − parent origin, or the origin without a parent bone).
    rest: Vec3,
}

/// A skeleton ready to pose many times: the joint list, parents and rest offsets are worked out
/// once from the CINF (the viewer poses every frame).
///
/// MP1 (spec §7) poses the tree by bone id: joints are listed in the CINF's build order, then
/// any other bone; channels bind to bones by id; bone 3 is root motion. MP2 (§9.3) poses the
/// engine's linear joint array: joint i is bone i for i in 0..N (N = the segment-list count),
/// channel i drives joint i whatever id it stores, and bone 0 is root motion at the origin.
#[derive(Debug, Clone, PartialEq)]
pub struct Rig {
    game: Game,
    joints: Vec<Joint>,
    /// Joint indices with every parent before its children.
    order: Vec<usize>,
    index: HashMap<u32, usize>,
}

fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dquat(q: Quat) -> DQuat {
    DQuat::from_xyzw(
        f64::from(q[1]),
        f64::from(q[2]),
        f64::from(q[3]),
        f64::from(q[0]),
    )
}

fn dvec(v: Vec3) -> DVec3 {
    DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
}

fn fquat(q: DQuat) -> Quat {
    [q.w as f32, q.x as f32, q.y as f32, q.z as f32]
}

fn fvec(v: DVec3) -> Vec3 {
    [v.x as f32, v.y as f32, v.z as f32]
}

impl Rig {
    /// Prepares `cinf` for posing with its game's rules.
    pub fn new(cinf: &Cinf) -> Rig {
        match cinf.game {
            Game::Mp1 => Rig::tree(cinf),
            Game::Mp2 => Rig::linear(cinf),
        }
    }

    fn tree(cinf: &Cinf) -> Rig {
        let mut ids: Vec<u32> = Vec::with_capacity(cinf.bones.len());
        let mut index: HashMap<u32, usize> = HashMap::with_capacity(cinf.bones.len());
        let bones: HashMap<u32, &crate::cinf::Bone> =
            cinf.bones.iter().rev().map(|b| (b.id, b)).collect();
        for id in cinf
            .build_order
            .iter()
            .chain(cinf.bones.iter().map(|b| &b.id))
        {
            if bones.contains_key(id) && !index.contains_key(id) {
                index.insert(*id, ids.len());
                ids.push(*id);
            }
        }
        let sentinel = cinf.game.root_parent();
        let joints: Vec<Joint> = ids
            .iter()
            .map(|id| {
                let b = bones[id];
                let parent = (b.parent_id != sentinel)
                    .then(|| index.get(&b.parent_id).copied())
                    .flatten();
                let rest = match parent {
                    Some(p) => sub(b.origin, bones[&ids[p]].origin),
                    None => b.origin,
                };
                Joint {
                    id: *id,
                    parent,
                    rest,
                }
            })
            .collect();
        let order = parents_first(&joints);
        Rig {
            game: cinf.game,
            joints,
            order,
            index,
        }
    }

    fn linear(cinf: &Cinf) -> Rig {
        let n = cinf.build_order.len();
        let bones: HashMap<u32, &crate::cinf::Bone> =
            cinf.bones.iter().rev().map(|b| (b.id, b)).collect();
        let sentinel = cinf.game.root_parent();
        let mut joints = Vec::with_capacity(n);
        for i in 0..n as u32 {
            let (origin, parent_id) = bones
                .get(&i)
                .map_or(([0.0; 3], sentinel), |b| (b.origin, b.parent_id));
            // The engine builds index by index; a parent that is not an earlier joint is
            // treated as no parent.
            let parent = (parent_id != sentinel && parent_id < i && bones.contains_key(&parent_id))
                .then_some(parent_id as usize);
            let rest = match parent.and_then(|p| bones.get(&(p as u32))) {
                Some(p) => sub(origin, p.origin),
                None => origin,
            };
            joints.push(Joint {
                id: i,
                parent,
                rest,
            });
        }
        let index = joints.iter().enumerate().map(|(i, j)| (j.id, i)).collect();
        Rig {
            game: cinf.game,
            order: (0..joints.len()).collect(),
            joints,
            index,
        }
    }

    /// The game whose posing rules apply.
    pub fn game(&self) -> Game {
        self.game
    }

    /// The joints' bone ids, in the order poses list them.
    pub fn bone_ids(&self) -> impl Iterator<Item = u32> + '_ {
        self.joints.iter().map(|j| j.id)
    }

    /// Whether the skeleton has a joint for `id`.
    pub fn has_bone(&self, id: u32) -> bool {
        self.index.contains_key(&id)
    }

    /// The bones `anim` animates that the skeleton does not have, once each in channel order:
    /// the engine ignores their channels, so posing does too.
    pub fn unknown_bones(&self, anim: &Animation) -> Vec<u32> {
        let mut out: Vec<u32> = Vec::new();
        for c in &anim.channels {
            if !self.has_bone(c.bone_id) && !out.contains(&c.bone_id) {
                out.push(c.bone_id);
            }
        }
        out
    }

    /// One note per bone of [`Rig::unknown_bones`], for a front end to show as a warning.
    pub fn unknown_bone_notes(&self, anim: &Animation) -> Vec<String> {
        self.unknown_bones(anim)
            .into_iter()
            .map(|b| {
                format!("bone {b} is animated but the skeleton has no such bone; it is not posed")
            })
            .collect()
    }

    /// Poses `anim` at `ts` seconds. Model-space values are computed in double precision from the
    /// f32 local values and rounded once, as the shared vectors are.
    pub fn pose(&self, anim: &Animation, ts: f32, opts: &PoseOptions) -> Vec<BonePose> {
        let kp = locate(anim, ts);
        let mut local: Vec<Option<ChannelSample>> = vec![None; self.joints.len()];
        match self.game {
            Game::Mp1 => {
                // By id; with a repeated id the first channel wins.
                for c in anim.channels.iter().rev() {
                    if let Some(&j) = self.index.get(&c.bone_id) {
                        local[j] = Some(sample_channel(
                            anim.format_version,
                            c,
                            kp,
                            opts.interpolation,
                        ));
                    }
                }
            }
            Game::Mp2 => {
                for (slot, c) in local.iter_mut().zip(&anim.channels) {
                    *slot = Some(sample_channel(
                        anim.format_version,
                        c,
                        kp,
                        opts.interpolation,
                    ));
                }
            }
        }
        let root = self.game.root_bone();
        let mut model = vec![(DQuat::IDENTITY, DVec3::ZERO, DVec3::ZERO); self.joints.len()];
        for &i in &self.order {
            let joint = &self.joints[i];
            let s = local[i];
            let (q, offset) = match s {
                _ if opts.mode == PoseMode::Engine && joint.id == root => match self.game {
                    Game::Mp1 => (IDENTITY, joint.rest),
                    // MP2 puts the root at the origin whatever its rest position (§9.3).
                    Game::Mp2 => {
                        model[i] = (DQuat::IDENTITY, DVec3::ZERO, DVec3::ZERO);
                        continue;
                    }
                },
                Some(s) => (s.rotation, s.translation.unwrap_or(joint.rest)),
                None => (IDENTITY, joint.rest),
            };
            let (pr, pp, pps) = joint
                .parent
                .map_or((DQuat::IDENTITY, DVec3::ZERO, DVec3::ZERO), |p| model[p]);
            let parent_scale = joint
                .parent
                .and_then(|p| local[p])
                .and_then(|s| s.scale)
                .map_or(DVec3::ONE, dvec);
            // Unnormalised products on purpose: the engine composes the keys as they are.
            let o = dvec(offset);
            model[i] = (pr * dquat(q), pp + pr * o, pps + pr * (o * parent_scale));
        }
        self.joints
            .iter()
            .zip(local)
            .zip(model)
            .map(|((j, s), (r, p, ps))| {
                let (rotation, translation, scale) = s.map_or((IDENTITY, None, None), |s| {
                    (s.rotation, s.translation, s.scale)
                });
                // The root's own matrix stays unscaled (spec §9.3), whether or not its root
                // motion is applied: its scale only reaches its children's offsets.
                let model_scale = match scale {
                    Some(v) if j.id != root => v,
                    _ => [1.0; 3],
                };
                BonePose {
                    id: j.id,
                    rotation,
                    translation,
                    scale,
                    model_rotation: fquat(r),
                    model_translation: fvec(p),
                    model_scale,
                    model_translation_scaled: fvec(ps),
                }
            })
            .collect()
    }
}

/// Joint indices ordered so that each parent comes before its children. A parent chain that
/// loops is cut where it closes, so every joint appears once.
fn parents_first(joints: &[Joint]) -> Vec<usize> {
    let mut done = vec![false; joints.len()];
    let mut on_chain = vec![false; joints.len()];
    let mut order = Vec::with_capacity(joints.len());
    let mut chain = Vec::new();
    for start in 0..joints.len() {
        let mut i = start;
        while !done[i] && !on_chain[i] {
            on_chain[i] = true;
            chain.push(i);
            match joints[i].parent {
                Some(p) => i = p,
                None => break,
            }
        }
        while let Some(i) = chain.pop() {
            on_chain[i] = false;
            done[i] = true;
            order.push(i);
        }
    }
    order
}
