//! Posing an animation on a CINF skeleton (spec §7): local transforms per bone, then model
//! space down the hierarchy; and root motion (§4.9).

use crate::animation::Animation;
use crate::cinf::Cinf;
use crate::math::{quat_conj, quat_mul, quat_rotate, Quat, Vec3, IDENTITY};
use crate::sample::{locate, sample, sample_channel, Interpolation};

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

fn d(q: [f32; 4]) -> [f64; 4] {
    q.map(f64::from)
}

fn qmul64(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    let [aw, ax, ay, az] = a;
    let [bw, bx, by, bz] = b;
    [
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ]
}

fn rotate64(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let [w, x, y, z] = q;
    let tx = 2.0 * (y * v[2] - z * v[1]);
    let ty = 2.0 * (z * v[0] - x * v[2]);
    let tz = 2.0 * (x * v[1] - y * v[0]);
    [
        v[0] + w * tx + (y * tz - z * ty),
        v[1] + w * ty + (z * tx - x * tz),
        v[2] + w * tz + (x * ty - y * tx),
    ]
}

/// The order bones are listed in: the CINF build order, then any bone not in it.
pub fn bone_order(cinf: &Cinf) -> Vec<u32> {
    let mut order: Vec<u32> = Vec::with_capacity(cinf.bones.len());
    for &id in &cinf.build_order {
        if cinf.bone(id).is_some() && !order.contains(&id) {
            order.push(id);
        }
    }
    for b in &cinf.bones {
        if !order.contains(&b.id) {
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
    let local: Vec<(u32, Quat, Option<Vec3>)> = order
        .iter()
        .map(|&id| match anim.channel(id) {
            Some(c) => {
                let s = sample_channel(anim.format_version, c, kp, interp);
                (id, s.rotation, s.translation)
            }
            None => (id, IDENTITY, None),
        })
        .collect();
    let index_of = |id: u32| order.iter().position(|&b| b == id);
    let mut model: Vec<Option<([f64; 4], [f64; 3])>> = vec![None; order.len()];
    // Resolve each bone after its parent; the chain is bounded by the bone count, so a cyclic
    // skeleton ends instead of looping.
    for start in 0..order.len() {
        let mut chain = vec![start];
        while let Some(&i) = chain.last() {
            if model[i].is_some() || chain.len() > order.len() {
                break;
            }
            match cinf.parent_of(order[i]).and_then(index_of) {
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
            let rest = cinf.rest_offset(id);
            let (q, offset) = if posed {
                (rot, tr.unwrap_or(rest))
            } else {
                (IDENTITY, rest)
            };
            let (pr, pp) = cinf
                .parent_of(id)
                .and_then(index_of)
                .and_then(|p| model[p])
                .unwrap_or(([1.0, 0.0, 0.0, 0.0], [0.0; 3]));
            let r = qmul64(pr, d(q));
            let o = rotate64(pr, offset.map(f64::from));
            model[i] = Some((r, [pp[0] + o[0], pp[1] + o[1], pp[2] + o[2]]));
        }
    }
    local
        .iter()
        .zip(model)
        .map(|(&(id, rotation, translation), m)| {
            let (r, p) = m.unwrap_or(([1.0, 0.0, 0.0, 0.0], [0.0; 3]));
            BonePose {
                id,
                rotation,
                translation,
                model_rotation: r.map(|x| x as f32),
                model_translation: p.map(|x| x as f32),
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
