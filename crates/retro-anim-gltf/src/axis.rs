//! Retro's Z-up axes to glTF's Y-up axes (ECOSYSTEM §3.2), the way Blender's own glTF exporter
//! swizzles (`convert_swizzle_location` / `convert_swizzle_rotation` in glTF-Blender-IO), so that
//! Blender's importer, which applies the inverse, gives back the original Z-up numbers.

use retro_anim::{Quat, Vec3};

/// Which way is up in the written file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UpAxis {
    /// glTF's convention: +Y up, +Z front. Positions `(x, y, z)` become `(x, z, −y)`.
    #[default]
    Y,
    /// Keep Retro's raw Z-up numbers (for debugging; viewers show the model lying on its back).
    Z,
}

impl UpAxis {
    /// A position or direction in Retro model space, in the file's axes.
    pub fn position(self, p: Vec3) -> [f32; 3] {
        match self {
            UpAxis::Y => [p[0], p[2], -p[1]],
            UpAxis::Z => p,
        }
    }

    /// A Retro quaternion `(w, x, y, z)` as glTF stores it: `(x, y, z, w)` in the file's axes.
    pub fn rotation(self, q: Quat) -> [f32; 4] {
        let [w, x, y, z] = q;
        match self {
            UpAxis::Y => [x, z, -y, w],
            UpAxis::Z => [x, y, z, w],
        }
    }

    /// A scale along Retro's axes, along the file's axes (a permutation, no sign).
    pub fn scale(self, s: Vec3) -> [f32; 3] {
        match self {
            UpAxis::Y => [s[0], s[2], s[1]],
            UpAxis::Z => s,
        }
    }

    /// The inverse of [`UpAxis::scale`].
    pub fn scale_to_model(self, s: [f32; 3]) -> Vec3 {
        self.scale(s)
    }

    /// The inverse of [`UpAxis::position`]: a file position back in Retro model space.
    pub fn position_to_model(self, p: [f32; 3]) -> Vec3 {
        match self {
            UpAxis::Y => [p[0], -p[2], p[1]],
            UpAxis::Z => p,
        }
    }

    /// `"Y"` or `"Z"`, as recorded in the file's extras.
    pub fn label(self) -> &'static str {
        match self {
            UpAxis::Y => "Y",
            UpAxis::Z => "Z",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use retro_anim::math::quat_rotate;

    #[test]
    fn swizzle_is_a_rotation_consistent_for_positions_and_quaternions() {
        // Rotating then converting equals converting then rotating with the converted quaternion.
        let q: Quat = {
            let (w, x, y, z) = (0.8f32, 0.2f32, -0.5f32, 0.26f32);
            let n = (w * w + x * x + y * y + z * z).sqrt();
            [w / n, x / n, y / n, z / n]
        };
        let v = [0.3, -1.2, 2.5];
        let a = UpAxis::Y.position(quat_rotate(q, v));
        let g = UpAxis::Y.rotation(q);
        let b = quat_rotate([g[3], g[0], g[1], g[2]], UpAxis::Y.position(v));
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 1e-6, "{a:?} {b:?}");
        }
        // Z up in Retro is Y up in glTF; Retro's forward (+Y) faces glTF's −Z.
        assert_eq!(UpAxis::Y.position([0.0, 0.0, 1.0]), [0.0, 1.0, 0.0]);
        assert_eq!(UpAxis::Y.position([0.0, 1.0, 0.0]), [0.0, 0.0, -1.0]);
    }

    #[test]
    fn position_round_trips_and_keep_z_up_is_identity() {
        for axis in [UpAxis::Y, UpAxis::Z] {
            let p = [1.5, -2.0, 0.25];
            assert_eq!(axis.position_to_model(axis.position(p)), p);
        }
        assert_eq!(
            UpAxis::Z.rotation([1.0, 2.0, 3.0, 4.0]),
            [2.0, 3.0, 4.0, 1.0]
        );
        assert_eq!(
            UpAxis::Y.rotation([1.0, 2.0, 3.0, 4.0]),
            [2.0, 4.0, -3.0, 1.0]
        );
    }
}
