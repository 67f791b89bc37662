//! A small bone-shaped mesh, one piece per bone, so any viewer shows the skeleton move without
//! the character's own mesh: an octahedral marker on each joint (rigidly skinned to it) and, for
//! each bone with a parent, a Blender-style octahedral link from the parent's joint to its own.
//! The link's head and waist follow the parent joint and its tip follows the bone's joint, so
//! the figure stays connected even where an animation translates a bone.

use crate::skeleton::Joint;
use glam::DVec3;

/// Flat-shaded, non-indexed triangles in Retro model axes (bind pose = rest pose).
#[derive(Debug, Default)]
pub(crate) struct BoneMesh {
    pub(crate) positions: Vec<[f32; 3]>,
    pub(crate) normals: Vec<[f32; 3]>,
    /// Index into the joint list of the one joint each vertex follows.
    pub(crate) joint: Vec<u16>,
}

impl BoneMesh {
    /// Adds one triangle whose vertices follow joints `j`, with its face normal. Triangles too
    /// small to have a normal are left out (they would show nothing and fail the unit-normal
    /// rule).
    fn tri(&mut self, p: [DVec3; 3], j: [u16; 3]) {
        let n = (p[1] - p[0]).cross(p[2] - p[0]);
        let l = n.length();
        if l.is_nan() || l <= 1e-12 {
            return;
        }
        let n32 = (n * (1.0 / l)).as_vec3();
        // Renormalise after rounding so the validator's unit-length check holds.
        let n32 = (n32 / n32.length()).to_array();
        for k in 0..3 {
            self.positions.push(p[k].as_vec3().to_array());
            self.normals.push(n32);
            self.joint.push(j[k]);
        }
    }

    /// An octahedron from `head` to `tip` with its waist at 10% of the way; the head and waist
    /// follow `jh`, the tip follows `jt`.
    fn link(&mut self, head: DVec3, tip: DVec3, width: f64, jh: u16, jt: u16) {
        let d = tip - head;
        let l = d.length();
        if l.is_nan() || l <= 1e-9 {
            return;
        }
        let axis = d * (1.0 / l);
        // Any vector not parallel to the axis gives the waist's plane.
        let helper = if axis.z.abs() < 0.9 {
            DVec3::Z
        } else {
            DVec3::X
        };
        let u = {
            let c = axis.cross(helper);
            c * (1.0 / c.length())
        };
        let v = axis.cross(u);
        let w = width.min(0.2 * l);
        let mid = head + d * 0.1;
        let ring = [mid + u * w, mid + v * w, mid + u * -w, mid + v * -w];
        for k in 0..4 {
            let (a, b) = (ring[k], ring[(k + 1) % 4]);
            self.tri([head, b, a], [jh, jh, jh]);
            self.tri([a, b, tip], [jh, jh, jt]);
        }
    }

    /// A small octahedron around `c` following joint `j`.
    fn marker(&mut self, c: DVec3, r: f64, j: u16) {
        let px = c + DVec3::new(r, 0.0, 0.0);
        let nx = c + DVec3::new(-r, 0.0, 0.0);
        let py = c + DVec3::new(0.0, r, 0.0);
        let ny = c + DVec3::new(0.0, -r, 0.0);
        let pz = c + DVec3::new(0.0, 0.0, r);
        let nz = c + DVec3::new(0.0, 0.0, -r);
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
            let l = DVec3::from(j.model).distance(DVec3::from(p.model));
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
        m.marker(DVec3::from(j.model), marker, ji);
        if let Some(p) = j.parent {
            if let (Some(parent), Ok(pi)) = (joints.get(p), u16::try_from(p)) {
                m.link(
                    DVec3::from(parent.model),
                    DVec3::from(j.model),
                    width,
                    pi,
                    ji,
                );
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
