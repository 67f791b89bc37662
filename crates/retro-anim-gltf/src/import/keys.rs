//! The engine's keys from sampled glTF tracks: read directly where the joints follow the
//! engine's rest convention, else through model space, relative to the glTF rest pose.

use super::joints::Rig;
use super::tracks::{rotation_to_model, sample_rotation, to_dquat, Tracks};
use glam::{DMat3, DMat4, DQuat, DVec3};
use retro_anim::{Quat, Vec3};
use std::collections::HashMap;

/// The general path evaluates every node at or above a joint at every frame; real rigs (a few
/// hundred nodes, at most 65535 frames) stay far below this, a crafted node chain need not.
const MAX_NODE_FRAMES: usize = 20_000_000;

/// Scale factors this close to 1 are float noise (Blender's rest scales are 0.99999994).
pub(super) const UNIT_SCALE_TOLERANCE: f32 = 1e-5;

/// Each bone's keys at every frame, by bone id.
#[derive(Debug, Default)]
pub(super) struct Keys {
    pub(super) rotations: HashMap<u32, Vec<Quat>>,
    pub(super) translations: HashMap<u32, Vec<Vec3>>,
    pub(super) scales: HashMap<u32, Vec<Vec3>>,
}

impl Keys {
    /// Whether the bone has any channel.
    pub(super) fn animates(&self, id: u32) -> bool {
        self.rotations.contains_key(&id)
            || self.translations.contains_key(&id)
            || self.scales.contains_key(&id)
    }
}

fn mul(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}

/// An offset `o` that was scaled by its parent's scale `s`, divided back. On an axis where the
/// scale is zero the offset is gone (every value poses alike) and the rest offset stands in; a
/// scale within 1e-5 of zero counts as zero, since f32 files (Blender writes about 1e-7 for a
/// zero) keep no offset worth dividing out there.
fn unscale(o: DVec3, s: DVec3, rest: DVec3) -> DVec3 {
    let axis = |o: f64, s: f64, r: f64| if s.abs() > 1e-5 { o / s } else { r };
    DVec3::new(
        axis(o.x, s.x, rest.x),
        axis(o.y, s.y, rest.y),
        axis(o.z, s.z, rest.z),
    )
}

fn dvec3(v: [f32; 3]) -> DVec3 {
    DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
}

impl Rig<'_> {
    /// The joints' own keys, moved into Retro axes. On MP2 the scales too: glTF children
    /// inherit their parent's scale, the engine's do not, so a joint's world scale `G` is its
    /// file scale times its parent's `G` (the export's inverse), and the bone's engine scale is
    /// `G`, times its `(scaled)` helper's scale where it has one; below such a bone the offsets
    /// were keyed times its scale (see `export/scale.rs`), and are divided back.
    pub(super) fn direct_keys(&self, tracks: &Tracks, times: &[f32], mp2: bool) -> Keys {
        let axis = self.axis;
        let mut keys = Keys::default();
        let sample = |n: Option<&usize>| -> Option<Vec<Vec3>> {
            let t = tracks.scale.get(n?)?;
            Some(
                times
                    .iter()
                    .map(|&x| axis.scale_to_model(t.sample_vec(x)))
                    .collect(),
            )
        };
        let times_of = |a: Option<&Vec<Vec3>>, b: Option<Vec<Vec3>>| match (a, b) {
            (Some(a), Some(b)) => Some(a.iter().zip(&b).map(|(a, b)| mul(*a, *b)).collect()),
            (Some(a), None) => Some(a.clone()),
            (None, b) => b,
        };
        // Each bone's G, and the ratio s ⊘ G of the bones with a helper.
        let mut world: HashMap<u32, Vec<Vec3>> = HashMap::new();
        let mut helper: HashMap<u32, Vec<Vec3>> = HashMap::new();
        if mp2 {
            for &id in &self.order {
                let own = sample(self.mapped.get(&id));
                let parent = self.cinf.parent_of(id).and_then(|p| world.get(&p));
                if let Some(g) = times_of(parent, own) {
                    world.insert(id, g);
                }
                if let Some(h) = sample(self.scaled.get(&id)) {
                    helper.insert(id, h);
                }
            }
            for &id in &self.order {
                if let Some(e) = times_of(world.get(&id), helper.get(&id).cloned()) {
                    keys.scales.insert(id, e);
                }
            }
            // A scale that stays 1 is no scale channel.
            keys.scales.retain(|_, v| {
                v.iter()
                    .flatten()
                    .any(|c| (c - 1.0).abs() > UNIT_SCALE_TOLERANCE)
            });
        }
        for &id in &self.order {
            let n = self.mapped[&id];
            if let Some(t) = tracks.rot.get(&n) {
                let r = times
                    .iter()
                    .map(|&x| rotation_to_model(axis, sample_rotation(t, x)));
                keys.rotations.insert(id, r.collect());
            }
            if let Some(t) = tracks.tra.get(&n) {
                let mut p: Vec<Vec3> = times
                    .iter()
                    .map(|&x| axis.position_to_model(t.sample_vec(x)))
                    .collect();
                // Below a bone with a helper the offset was keyed times s ⊘ G, also where the
                // bone had no translation of its own (then it comes back as its rest offset).
                let mut at_rest = false;
                if let Some(h) = self.cinf.parent_of(id).and_then(|q| helper.get(&q)) {
                    let rest = self.cinf.rest_offset(id);
                    for (p, h) in p.iter_mut().zip(h) {
                        let o = unscale(dvec3(*p), dvec3(*h), dvec3(rest));
                        *p = [o.x as f32, o.y as f32, o.z as f32];
                    }
                    at_rest = p.iter().flatten().zip(rest.iter().cycle()).all(|(v, r)| {
                        (v - r).abs() <= 4.0 * f32::EPSILON * r.abs().max(f32::MIN_POSITIVE)
                    });
                }
                if !at_rest {
                    keys.translations.insert(id, p);
                }
            }
        }
        keys
    }

    /// Whether the model-space path may evaluate the rig at `frames` frames; else the limit.
    pub(super) fn check_model_space_work(&self, frames: usize) -> Result<(), String> {
        if self.topo.len().saturating_mul(frames) > MAX_NODE_FRAMES {
            return Err(format!(
                "{} nodes over the joints at {frames} frames is more than an import evaluates \
                 ({MAX_NODE_FRAMES} node-frames)",
                self.topo.len()
            ));
        }
        Ok(())
    }

    /// World matrices (for positions) and the product of the local rotations down the tree
    /// (the fallback rotation where a zero scale leaves the matrix none), at `time` or at rest.
    fn world(&self, tracks: &Tracks, time: Option<f32>) -> (Vec<DMat4>, Vec<DQuat>) {
        let nodes = self.rest.len();
        let mut w = vec![DMat4::IDENTITY; nodes];
        let mut wr = vec![DQuat::IDENTITY; nodes];
        for &i in &self.topo {
            let (mut t, mut r, mut s) = self.rest[i];
            if let Some(x) = time {
                if let Some(sc) = tracks.scale.get(&i) {
                    s = dvec3(sc.sample_vec(x));
                }
                if let Some(tr) = tracks.tra.get(&i) {
                    t = dvec3(tr.sample_vec(x));
                }
                if let Some(rt) = tracks.rot.get(&i) {
                    r = to_dquat(sample_rotation(rt, x));
                }
            }
            let local = DMat4::from_scale_rotation_translation(s, r, t);
            (w[i], wr[i]) = match self.parent[i] {
                Some(p) => (w[p] * local, wr[p] * r),
                None => (local, r),
            };
        }
        (w, wr)
    }

    /// Keys from the joints' model-space transforms relative to the glTF rest pose
    /// (`A = W · W_rest⁻¹`, in Retro axes; `P` = the joint's world position), turned into engine
    /// locals down the CINF tree; bones no joint drives follow their parent. Callers check
    /// [`Rig::check_model_space_work`] first.
    ///
    /// An engine bone's matrix is `U · diag(s)` with an identity rest rotation, so `A` is that
    /// whatever frame the joint itself uses (Blender's bones): `s` is the length of A's columns
    /// and `U` the columns normalised. On MP2 (`mp2`) `s` is the bone's engine scale: the engine
    /// scales a bone's own matrix and its children's offsets (spec §9.3), so an offset is
    /// divided by its parent's scale.
    pub(super) fn model_space_keys(&self, tracks: &Tracks, times: &[f32], mp2: bool) -> Keys {
        let c = super::tracks::basis(self.axis);
        let c_inv = c.transpose();
        let (rest_world, rest_chain) = self.world(tracks, None);
        let rest_inv: Vec<Option<DMat3>> = rest_world
            .iter()
            .map(|m| {
                let m = DMat3::from_mat4(*m);
                (m.determinant().abs() > 1e-18).then(|| m.inverse())
            })
            .collect();
        let mut model: HashMap<u32, (Vec<DQuat>, Vec<DVec3>)> = HashMap::new();
        let mut scales: HashMap<u32, Vec<DVec3>> = HashMap::new();
        for &x in times {
            let (w, chain) = self.world(tracks, Some(x));
            for (&id, &n) in &self.mapped {
                let rel = rest_inv[n].map(|ri| c * (DMat3::from_mat4(w[n]) * ri) * c_inv);
                let (rotation, scale) = rel.and_then(rotation_and_scale).unwrap_or_else(|| {
                    // A zero scale leaves no rotation in the matrix: the chain of local ones,
                    // and the scale the columns still show (zero on a collapsed axis).
                    let r = chain[n] * rest_chain[n].inverse();
                    let rm = c * DMat3::from_quat(r) * c_inv;
                    let s = rel.map_or(DVec3::ZERO, column_lengths);
                    (DQuat::from_mat3(&rm).normalize(), s)
                });
                let p = w[n].w_axis.truncate();
                let e = model.entry(id).or_default();
                e.0.push(rotation);
                e.1.push(c * p);
                if mp2 {
                    // A `(scaled)` helper's matrix is the bone's U · diag(s) where the
                    // joint's own is U alone.
                    let helper = self.scaled.get(&id).and_then(|&h| {
                        let rel = c * (DMat3::from_mat4(w[h]) * rest_inv[h]?) * c_inv;
                        Some(
                            rotation_and_scale(rel).map_or_else(|| column_lengths(rel), |(_, s)| s),
                        )
                    });
                    scales.entry(id).or_default().push(helper.unwrap_or(scale));
                }
            }
        }
        // A scale that stays 1 is no scale channel (and divides no offset).
        let unit = f64::from(UNIT_SCALE_TOLERANCE);
        scales.retain(|_, v| {
            v.iter()
                .any(|s| (*s - DVec3::ONE).abs().max_element() > unit)
        });
        let mut keys = Keys::default();
        let mut engine: HashMap<u32, (Vec<DQuat>, Vec<DVec3>)> = HashMap::new();
        let k = times.len();
        for &id in &self.order {
            let par = self
                .cinf
                .parent_of(id)
                .and_then(|p| engine.get(&p).cloned());
            let (pr, pp) = par.unwrap_or((vec![DQuat::IDENTITY; k], vec![DVec3::ZERO; k]));
            let rest_off = dvec3(self.cinf.rest_offset(id));
            let (mr, mp) = match model.get(&id) {
                Some(m) => m.clone(),
                None => (
                    pr.clone(),
                    (0..k).map(|i| pp[i] + pr[i] * rest_off).collect(),
                ),
            };
            let parent_scale = self.cinf.parent_of(id).and_then(|p| scales.get(&p));
            if let Some(&node) = self.mapped.get(&id) {
                let mut q = Vec::with_capacity(k);
                let mut off = Vec::with_capacity(k);
                // Our export keys every offset below a bone with a `(scaled)` helper: only
                // one that leaves the rest offset is the bone's own.
                let mut moved = tracks.tra.contains_key(&node)
                    && !self
                        .cinf
                        .parent_of(id)
                        .is_some_and(|p| self.scaled.contains_key(&p));
                for i in 0..k {
                    let inv = pr[i].inverse();
                    let l = (inv * mr[i]).normalize();
                    q.push([l.w as f32, l.x as f32, l.y as f32, l.z as f32]);
                    let mut o = inv * (mp[i] - pp[i]);
                    if let Some(ps) = parent_scale {
                        o = unscale(o, ps[i], rest_off);
                    }
                    moved |= (o - rest_off).length() > 1e-5;
                    off.push([o.x as f32, o.y as f32, o.z as f32]);
                }
                keys.rotations.insert(id, q);
                if moved {
                    keys.translations.insert(id, off);
                }
            }
            engine.insert(id, (mr, mp));
        }
        for (id, v) in scales {
            let v = v.iter().map(|s| [s.x as f32, s.y as f32, s.z as f32]);
            keys.scales.insert(id, v.collect());
        }
        keys
    }
}

/// The lengths of `m`'s columns: the scale of `U · diag(s)` up to sign, also when an axis has
/// collapsed (a zero scale) and no rotation can be read.
fn column_lengths(m: DMat3) -> DVec3 {
    DVec3::new(m.x_axis.length(), m.y_axis.length(), m.z_axis.length())
}

/// `U` and `s` of `m = U · diag(s)`, or of the nearest such when `m` is not one (glTF's
/// inherited non-uniform scale shears; Blender keeps a joint's scale along its own axes): `U`
/// is the rotation of m's polar decomposition `m = U · P` and `s` the diagonal of `P`. A
/// mirroring matrix gets a negative x scale, as glam's decomposition does. `None` when m is
/// singular.
fn rotation_and_scale(m: DMat3) -> Option<(DQuat, DVec3)> {
    let det = m.determinant();
    if !det.is_finite() || det.abs() <= 1e-18 {
        return None;
    }
    let flip = if det < 0.0 {
        DMat3::from_diagonal(DVec3::new(-1.0, 1.0, 1.0))
    } else {
        DMat3::IDENTITY
    };
    let a = m * flip;
    let (x, y, z) = (a.x_axis, a.y_axis, a.z_axis);
    let lengths = DVec3::new(x.length(), y.length(), z.length());
    let skew = [(x, y), (y, z), (z, x)]
        .iter()
        .map(|(p, q)| p.dot(*q).abs() / (p.length() * q.length()))
        .fold(0.0, f64::max);
    // Orthogonal columns (a bone's U · diag(s), the usual case, to f32 rounding): U is them
    // normalised, within 1e-6 radians of the polar factor.
    if skew <= 1e-6 {
        let u = DMat3::from_cols(x / lengths.x, y / lengths.y, z / lengths.z);
        let q = DQuat::from_mat3(&u).normalize();
        let s = lengths * DVec3::new(flip.x_axis.x, 1.0, 1.0);
        return (q.is_finite() && s.is_finite()).then_some((q, s));
    }
    // Else Newton's iteration for the polar factor, scaled so that ill-conditioned matrices
    // (scales far apart) converge as fast as even ones.
    let norm = |x: &DMat3| {
        (x.x_axis.length_squared() + x.y_axis.length_squared() + x.z_axis.length_squared()).sqrt()
    };
    let mut u = a;
    for _ in 0..64 {
        let inv_t = u.inverse().transpose();
        let gamma = (norm(&inv_t) / norm(&u)).sqrt();
        let next = (u * gamma + inv_t * (1.0 / gamma)) * 0.5;
        let step = norm(&(next - u));
        u = next;
        if step <= 1e-13 * norm(&u) {
            break;
        }
    }
    let p = u.transpose() * a;
    let s = DVec3::new(p.x_axis.x, p.y_axis.y, p.z_axis.z) * DVec3::new(flip.x_axis.x, 1.0, 1.0);
    let q = DQuat::from_mat3(&u).normalize();
    (q.is_finite() && s.is_finite()).then_some((q, s))
}

#[cfg(test)]
mod tests {
    use super::rotation_and_scale;
    use glam::{DMat3, DQuat, DVec3};

    #[test]
    fn a_bone_matrix_gives_its_rotation_and_scale_back() {
        let u = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 2.1);
        for s in [DVec3::new(0.3, 1.0, 4.0), DVec3::new(-2.0, 0.5, 1.5)] {
            let (q, got) =
                rotation_and_scale(DMat3::from_quat(u) * DMat3::from_diagonal(s)).unwrap();
            assert!(q.dot(u).abs() > 1.0 - 1e-12, "{q:?} vs {u:?}");
            assert!((got - s).abs().max_element() < 1e-12, "{got:?} vs {s:?}");
        }
        assert!(rotation_and_scale(DMat3::from_diagonal(DVec3::new(1.0, 0.0, 1.0))).is_none());
    }

    #[test]
    fn a_collapsed_axis_still_shows_the_other_scales() {
        let u = DMat3::from_quat(DQuat::from_axis_angle(DVec3::Y, 0.9));
        let m = u * DMat3::from_diagonal(DVec3::new(0.0, 2.0, 0.5));
        assert!(rotation_and_scale(m).is_none());
        let s = super::column_lengths(m);
        assert!(
            (s - DVec3::new(0.0, 2.0, 0.5)).abs().max_element() < 1e-12,
            "{s:?}"
        );
    }

    #[test]
    fn a_scale_along_turned_axes_keeps_the_rotation() {
        // U · (C · S · Cᵀ): a scale along other axes than the bone's; the rotation is still U.
        let u = DQuat::from_axis_angle(DVec3::Z, 0.7);
        let c = DMat3::from_quat(DQuat::from_axis_angle(
            DVec3::new(1.0, 1.0, 0.0).normalize(),
            0.4,
        ));
        let p = c * DMat3::from_diagonal(DVec3::new(0.5, 1.0, 3.0)) * c.transpose();
        let (q, _) = rotation_and_scale(DMat3::from_quat(u) * p).unwrap();
        assert!(q.dot(u).abs() > 1.0 - 1e-12, "{q:?} vs {u:?}");
    }
}
