//! A small bone-shaped mesh, one piece per bone, so any viewer shows the skeleton move without
//! the character's own mesh: an octahedral marker on each joint (rigidly skinned to it) and, for
//! each bone with a parent, a Blender-style octahedral link from the parent's joint to its own.
//! The link's head and waist follow the parent joint and its tip follows the bone's joint, so
//! the figure stays connected even where an animation translates a bone.

use crate::skeleton::Joint;

/// Flat-shaded, non-indexed triangles in Retro model axes (bind pose = rest pose).
#[derive(Debug, Default)]
pub(crate) struct BoneMesh {
    pub(crate) positions: Vec<[f32; 3]>,
    pub(crate) normals: Vec<[f32; 3]>,
    /// Index into the joint list of the one joint each vertex follows.
    pub(crate) joint: Vec<u16>,
}

type V = [f64; 3];

fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V, s: f64) -> V {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn cross(a: V, b: V) -> V {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn len(a: V) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

impl BoneMesh {
    /// Adds one triangle whose vertices follow joints `j`, with its face normal. Triangles too
    /// small to have a normal are left out (they would show nothing and fail the unit-normal
    /// rule).
    fn tri(&mut self, p: [V; 3], j: [u16; 3]) {
        let n = cross(sub(p[1], p[0]), sub(p[2], p[0]));
        let l = len(n);
        if l.is_nan() || l <= 1e-12 {
            return;
        }
        let n = scale(n, 1.0 / l);
        let n32 = n.map(|c| c as f32);
        // Renormalise after rounding so the validator's unit-length check holds.
        let l32 = (n32[0] * n32[0] + n32[1] * n32[1] + n32[2] * n32[2]).sqrt();
        let n32 = n32.map(|c| c / l32);
        for k in 0..3 {
            self.positions.push(p[k].map(|c| c as f32));
            self.normals.push(n32);
            self.joint.push(j[k]);
        }
    }

    /// An octahedron from `head` to `tip` with its waist at 10% of the way; the head and waist
    /// follow `jh`, the tip follows `jt`.
    fn link(&mut self, head: V, tip: V, width: f64, jh: u16, jt: u16) {
        let d = sub(tip, head);
        let l = len(d);
        if l.is_nan() || l <= 1e-9 {
            return;
        }
        let axis = scale(d, 1.0 / l);
        // Any vector not parallel to the axis gives the waist's plane.
        let helper = if axis[2].abs() < 0.9 {
            [0.0, 0.0, 1.0]
        } else {
            [1.0, 0.0, 0.0]
        };
        let u = {
            let c = cross(axis, helper);
            scale(c, 1.0 / len(c))
        };
        let v = cross(axis, u);
        let w = width.min(0.2 * l);
        let mid = add(head, scale(d, 0.1));
        let ring = [
            add(mid, scale(u, w)),
            add(mid, scale(v, w)),
            add(mid, scale(u, -w)),
            add(mid, scale(v, -w)),
        ];
        for k in 0..4 {
            let (a, b) = (ring[k], ring[(k + 1) % 4]);
            self.tri([head, b, a], [jh, jh, jh]);
            self.tri([a, b, tip], [jh, jh, jt]);
        }
    }

    /// A small octahedron around `c` following joint `j`.
    fn marker(&mut self, c: V, r: f64, j: u16) {
        let px = add(c, [r, 0.0, 0.0]);
        let nx = add(c, [-r, 0.0, 0.0]);
        let py = add(c, [0.0, r, 0.0]);
        let ny = add(c, [0.0, -r, 0.0]);
        let pz = add(c, [0.0, 0.0, r]);
        let nz = add(c, [0.0, 0.0, -r]);
        let ring = [px, py, nx, ny];
        for k in 0..4 {
            let (a, b) = (ring[k], ring[(k + 1) % 4]);
            self.tri([a, b, pz], [j, j, j]);
            self.tri([b, a, nz], [j, j, j]);
        }
    }
}

/// The mesh for `joints` (at most 65 536 of them, so indices fit in u16).
pub(crate) fn bone_mesh(joints: &[Joint]) -> BoneMesh {
    let mut lengths: Vec<f64> = joints
        .iter()
        .filter_map(|j| {
            let p = joints.get(j.parent?)?;
            let l = len(sub(j.model, p.model));
            (l > 1e-9 && l.is_finite()).then_some(l)
        })
        .collect();
    lengths.sort_by(f64::total_cmp);
    // Size the pieces from the typical bone, so tiny and huge skeletons both look like bones.
    let typical = lengths.get(lengths.len() / 2).copied().unwrap_or(0.1);
    let marker = 0.06 * typical;
    let width = 0.08 * typical;
    let mut m = BoneMesh::default();
    for (i, j) in joints.iter().enumerate() {
        let Ok(ji) = u16::try_from(i) else {
            break;
        };
        m.marker(j.model, marker, ji);
        if let Some(p) = j.parent {
            if let (Some(parent), Ok(pi)) = (joints.get(p), u16::try_from(p)) {
                m.link(parent.model, j.model, width, pi, ji);
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bone_gets_a_marker_and_a_link_to_its_parent() {
        let joints = vec![
            Joint {
                id: 3,
                name: "a".into(),
                parent: None,
                rest: [0.0; 3],
                model: [0.0; 3],
            },
            Joint {
                id: 4,
                name: "b".into(),
                parent: Some(0),
                rest: [0.0, 0.0, 1.0],
                model: [0.0, 0.0, 1.0],
            },
        ];
        let m = bone_mesh(&joints);
        // Two markers and one link, 8 triangles each.
        assert_eq!(m.positions.len(), 3 * 8 * 3);
        assert_eq!(m.normals.len(), m.positions.len());
        for n in &m.normals {
            let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            assert!((l - 1.0).abs() < 1e-6);
        }
        // The link's tip (the child's joint) follows the child.
        let tips: Vec<usize> = (0..m.positions.len())
            .filter(|&k| m.positions[k] == [0.0, 0.0, 1.0])
            .collect();
        assert!(!tips.is_empty());
        assert!(tips.iter().all(|&k| m.joint[k] == 1));
    }
}
