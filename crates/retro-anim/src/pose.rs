//! Posing an animation on a CINF skeleton (spec §7): local transforms per bone, then model
//! space down the hierarchy; and root motion (§4.9).

use crate::animation::Animation;
use crate::cinf::Cinf;
use crate::math::{quat_conj, quat_mul, quat_rotate, Quat, Vec3, IDENTITY};
use crate::sample::{locate, sample, sample_channel, Interpolation};
use glam::{DQuat, DVec3};

/// The root-motion bone of MP1, hard-coded in the engine's reader.
pub const ROOT_MOTION_BONE: u32 = 3;

/// What happens to bone 3.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PoseMode {
    /// As the engine poses: bone 3 keeps identity and its rest offset; its channel is root
    /// motion only.
    #[default]
    Engine,
    /// Apply bone 3's channel as its local transform (the character walks in place of the actor).
    Baked,
}

/// One bone of a posed skeleton.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BonePose {
    /// Bone id.
    pub id: u32,
    /// Sampled local rotation (identity for bones without a channel).
    pub rotation: Quat,
    /// Sampled local translation, if the bone's channel has one.
    pub translation: Option<Vec3>,
    /// Model-space rotation.
    pub model_rotation: Quat,
    /// Model-space position of the joint.
    pub model_translation: Vec3,
}

fn dquat(q: Quat) -> DQuat {
    DQuat::from_xyzw(
        f64::from(q[1]),
        f64::from(q[2]),
        f64::from(q[3]),
        f64::from(q[0]),
    )
}

/// The order bones are listed in: the CINF build order, then any bone not in it.
pub fn bone_order(cinf: &Cinf) -> Vec<u32> {
    let ids: std::collections::HashSet<u32> = cinf.bones.iter().map(|b| b.id).collect();
    let mut seen = std::collections::HashSet::with_capacity(cinf.bones.len());
    let mut order: Vec<u32> = Vec::with_capacity(cinf.bones.len());
    for &id in &cinf.build_order {
        if ids.contains(&id) && seen.insert(id) {
            order.push(id);
        }
    }
    for b in &cinf.bones {
        if seen.insert(b.id) {
            order.push(b.id);
        }
    }
    order
}

/// Poses `anim` at `ts` seconds on `cinf`. Model-space values are computed in double precision
/// from the f32 local values and rounded once, as the shared vectors are.
pub fn pose(
    anim: &Animation,
    cinf: &Cinf,
    ts: f32,
    mode: PoseMode,
    interp: Interpolation,
) -> Vec<BonePose> {
    let kp = locate(anim, ts);
    let order = bone_order(cinf);
    // Local transforms per bone id (ids are < 256 as the engine keeps one byte; larger ids are
    // looked up by value).
    let channels: std::collections::HashMap<u32, &crate::animation::Channel> =
        anim.channels.iter().rev().map(|c| (c.bone_id, c)).collect();
    let local: Vec<(u32, Quat, Option<Vec3>)> = order
        .iter()
        .map(|&id| match channels.get(&id).copied() {
            Some(c) => {
                let s = sample_channel(anim.format_version, c, kp, interp);
                (id, s.rotation, s.translation)
            }
            None => (id, IDENTITY, None),
        })
        .collect();
    // Parent index and rest offset per listed bone, looked up once (a CINF may list many).
    let positions: std::collections::HashMap<u32, usize> =
        order.iter().enumerate().map(|(i, &b)| (b, i)).collect();
    let bones: std::collections::HashMap<u32, &crate::cinf::Bone> =
        cinf.bones.iter().rev().map(|b| (b.id, b)).collect();
    let parent: Vec<Option<usize>> = order
        .iter()
        .map(|id| {
            let b = bones.get(id)?;
            if b.parent_id == crate::cinf::SENTINEL_PARENT {
                return None;
            }
            positions.get(&b.parent_id).copied()
        })
        .collect();
    let rest: Vec<Vec3> = order
        .iter()
        .enumerate()
        .map(|(i, id)| {
            let o = bones.get(id).map_or([0.0; 3], |b| b.origin);
            match parent[i].and_then(|p| bones.get(&order[p])) {
                Some(p) => [o[0] - p.origin[0], o[1] - p.origin[1], o[2] - p.origin[2]],
                None => o,
            }
        })
        .collect();
    let mut model: Vec<Option<(DQuat, DVec3)>> = vec![None; order.len()];
    // Resolve each bone after its parent; the chain is bounded by the bone count, so a cyclic
    // skeleton ends instead of looping.
    for start in 0..order.len() {
        let mut chain = vec![start];
        while let Some(&i) = chain.last() {
            if model[i].is_some() || chain.len() > order.len() {
                break;
            }
            match parent[i] {
                Some(p) if model[p].is_none() && !chain.contains(&p) => chain.push(p),
                _ => break,
            }
        }
        for &i in chain.iter().rev() {
            if model[i].is_some() {
                continue;
            }
            let id = order[i];
            let (_, rot, tr) = local[i];
            let posed = !(mode == PoseMode::Engine && id == ROOT_MOTION_BONE);
            let (q, offset) = if posed {
                (rot, tr.unwrap_or(rest[i]))
            } else {
                (IDENTITY, rest[i])
            };
            let (pr, pp) = parent[i]
                .and_then(|p| model[p])
                .unwrap_or((DQuat::IDENTITY, DVec3::ZERO));
            // Unnormalised products on purpose: the engine composes the keys as they are.
            let r = pr * dquat(q);
            let o = pr
                * DVec3::new(
                    f64::from(offset[0]),
                    f64::from(offset[1]),
                    f64::from(offset[2]),
                );
            model[i] = Some((r, pp + o));
        }
    }
    local
        .iter()
        .zip(model)
        .map(|(&(id, rotation, translation), m)| {
            let (r, p) = m.unwrap_or((DQuat::IDENTITY, DVec3::ZERO));
            BonePose {
                id,
                rotation,
                translation,
                model_rotation: [r.w as f32, r.x as f32, r.y as f32, r.z as f32],
                model_translation: [p.x as f32, p.y as f32, p.z as f32],
            }
        })
        .collect()
}

/// How the actor moves between two times: bone 3's rotation delta `R1·conj(R0)` and its
/// translation delta in the new frame, `conj(R1)·(P1 − P0)` (spec §4.9).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootMotion {
    /// Rotation delta (w, x, y, z).
    pub rotation: Quat,
    /// Translation delta.
    pub translation: Vec3,
}

/// Root motion between `t0` and `t1`, or `None` if the animation has no bone 3 channel.
pub fn root_motion(
    anim: &Animation,
    t0: f32,
    t1: f32,
    interp: Interpolation,
) -> Option<RootMotion> {
    let at = |t: f32| {
        sample(anim, t, interp)
            .into_iter()
            .find(|s| s.bone_id == ROOT_MOTION_BONE)
    };
    let (a, b) = (at(t0)?, at(t1)?);
    let p0 = a.translation.unwrap_or([0.0; 3]);
    let p1 = b.translation.unwrap_or([0.0; 3]);
    let dp = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]];
    Some(RootMotion {
        rotation: quat_mul(b.rotation, quat_conj(a.rotation)),
        translation: quat_rotate(quat_conj(b.rotation), dp),
    })
}
