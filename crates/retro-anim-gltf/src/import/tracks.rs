//! Reading and sampling glTF animation samplers (LINEAR, STEP, CUBICSPLINE), and the axis
//! change into Retro's frame.

use super::keys::UNIT_SCALE_TOLERANCE;
use super::{anim_name, ImportError};

use crate::axis::UpAxis;
use crate::read::check_accessor;
use glam::{DMat3, DQuat, DVec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::animation::util::ReadOutputs;
use gltf::animation::{Interpolation as GInterp, Property};
use retro_anim::Quat;
use std::collections::HashMap;

/// A sampled property: key times and values (CUBICSPLINE: in-tangent, value, out-tangent per
/// key).
#[derive(Debug, Clone)]
pub(super) struct Track<const N: usize> {
    times: Vec<f32>,
    values: Vec<[f32; N]>,
    interp: GInterp,
}

impl<const N: usize> Track<N> {
    fn check(&self, what: &str) -> Result<(), ImportError> {
        let per = if self.interp == GInterp::CubicSpline {
            3
        } else {
            1
        };
        if self.times.is_empty() || self.values.len() != per * self.times.len() {
            return Err(ImportError::BadKeys(format!(
                "{what}: {} times but {} values",
                self.times.len(),
                self.values.len()
            )));
        }
        if self.times.iter().any(|t| !t.is_finite())
            || self.values.iter().flatten().any(|v| !v.is_finite())
        {
            return Err(ImportError::BadKeys(format!(
                "{what}: NaN or infinite keys"
            )));
        }
        if self.times.windows(2).any(|w| w[1] < w[0]) {
            return Err(ImportError::BadKeys(format!("{what}: times go backwards")));
        }
        Ok(())
    }

    /// The key value (CUBICSPLINE: the middle of the triplet).
    fn value(&self, i: usize) -> [f32; N] {
        let i = if self.interp == GInterp::CubicSpline {
            3 * i + 1
        } else {
            i
        };
        self.values.get(i).copied().unwrap_or([0.0; N])
    }

    /// Segment and fraction at `t`; `None` when `t` hits a key exactly (or lies outside).
    fn locate(&self, t: f32) -> Result<usize, (usize, f64)> {
        let n = self.times.len();
        if t <= self.times[0] {
            return Ok(0);
        }
        if t >= self.times[n - 1] {
            return Ok(n - 1);
        }
        // First key time above t.
        let hi = self.times.partition_point(|&x| x <= t);
        let lo = hi - 1;
        if self.times[lo] == t {
            return Ok(lo);
        }
        let span = f64::from(self.times[hi]) - f64::from(self.times[lo]);
        let s = if span > 0.0 {
            (f64::from(t) - f64::from(self.times[lo])) / span
        } else {
            0.0
        };
        Err((lo, s))
    }

    pub(super) fn sample_vec(&self, t: f32) -> [f32; N] {
        match self.locate(t) {
            Ok(i) => self.value(i),
            Err((lo, s)) => match self.interp {
                GInterp::Step => self.value(lo),
                GInterp::Linear => {
                    let (a, b) = (self.value(lo), self.value(lo + 1));
                    core::array::from_fn(|j| {
                        (f64::from(a[j]) + (f64::from(b[j]) - f64::from(a[j])) * s) as f32
                    })
                }
                GInterp::CubicSpline => self.hermite(lo, s),
            },
        }
    }

    fn hermite(&self, lo: usize, s: f64) -> [f32; N] {
        let td = f64::from(self.times[lo + 1]) - f64::from(self.times[lo]);
        let v0 = self.values[3 * lo + 1];
        let b0 = self.values[3 * lo + 2];
        let a1 = self.values[3 * (lo + 1)];
        let v1 = self.values[3 * (lo + 1) + 1];
        let (s2, s3) = (s * s, s * s * s);
        core::array::from_fn(|j| {
            ((2.0 * s3 - 3.0 * s2 + 1.0) * f64::from(v0[j])
                + (s3 - 2.0 * s2 + s) * td * f64::from(b0[j])
                + (-2.0 * s3 + 3.0 * s2) * f64::from(v1[j])
                + (s3 - s2) * td * f64::from(a1[j])) as f32
        })
    }
}

/// glTF rotation (x, y, z, w) at `t`: LINEAR is a shortest-path slerp, as the glTF spec says.
pub(super) fn sample_rotation(track: &Track<4>, t: f32) -> [f32; 4] {
    let q = match (track.interp, track.locate(t)) {
        (_, Ok(i)) => return track.value(i),
        (GInterp::Linear, Err((lo, s))) => {
            let a = to_dquat(track.value(lo));
            let b = to_dquat(track.value(lo + 1));
            let b = if a.dot(b) < 0.0 { -b } else { b };
            let r = a.slerp(b, s);
            [r.x as f32, r.y as f32, r.z as f32, r.w as f32]
        }
        _ => track.sample_vec(t),
    };
    let n = q.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>().sqrt();
    if n > 0.0 {
        q.map(|v| (f64::from(v) / n) as f32)
    } else {
        [0.0, 0.0, 0.0, 1.0]
    }
}

pub(super) fn to_dquat(q: [f32; 4]) -> DQuat {
    let q = DQuat::from_xyzw(
        f64::from(q[0]),
        f64::from(q[1]),
        f64::from(q[2]),
        f64::from(q[3]),
    );
    let l = q.length();
    if l > 0.0 {
        q / l
    } else {
        DQuat::IDENTITY
    }
}

/// The swizzle's inverse for rotations: glTF (x, y, z, w) → Retro (w, x, y, z).
pub(super) fn rotation_to_model(axis: UpAxis, q: [f32; 4]) -> Quat {
    let [x, y, z, w] = q;
    match axis {
        UpAxis::Y => [w, x, -z, y],
        UpAxis::Z => [w, x, y, z],
    }
}

/// glTF axes → Retro axes as a matrix (the inverse of the exporter's swizzle).
pub(super) fn basis(axis: UpAxis) -> DMat3 {
    match axis {
        // (x, y, z)_gltf = (x, z, −y)_retro, so retro = (x, −z, y)_gltf.
        UpAxis::Y => DMat3::from_cols(
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(0.0, -1.0, 0.0),
        ),
        UpAxis::Z => DMat3::IDENTITY,
    }
}

/// The sampled properties of one animation, by node index, and notes on what was skipped.
pub(super) struct Tracks {
    pub(super) rot: HashMap<usize, Track<4>>,
    pub(super) tra: HashMap<usize, Track<3>>,
    /// Only scale tracks with a key away from unit scale (Blender writes unit ones for every
    /// bone).
    pub(super) scale: HashMap<usize, Track<3>>,
    pub(super) notes: Vec<String>,
}

impl Tracks {
    /// The earliest key time (infinite when there is none) and the latest (0 when none).
    pub(super) fn span(&self) -> (f32, f32) {
        let firsts = self.rot.values().flat_map(|t| t.times.first().copied());
        let firsts = firsts.chain(self.tra.values().flat_map(|t| t.times.first().copied()));
        let firsts = firsts.chain(self.scale.values().flat_map(|t| t.times.first().copied()));
        let lasts = self.rot.values().flat_map(|t| t.times.last().copied());
        let lasts = lasts.chain(self.tra.values().flat_map(|t| t.times.last().copied()));
        let lasts = lasts.chain(self.scale.values().flat_map(|t| t.times.last().copied()));
        (
            firsts.fold(f32::INFINITY, f32::min),
            lasts.fold(0.0f32, f32::max),
        )
    }
}

pub(super) fn read_tracks(
    anim: &gltf::Animation<'_>,
    buffers: &[Vec<u8>],
    game: retro_anim::Game,
) -> Result<Tracks, ImportError> {
    let mut rot = HashMap::new();
    let mut tra = HashMap::new();
    let mut scale = HashMap::new();
    let mut notes = Vec::new();
    let name = anim_name(anim);
    for ch in anim.channels() {
        let node = ch.target().node();
        let what = format!(
            "animation \"{name}\", node \"{}\"",
            node.name().unwrap_or("?")
        );
        let property = ch.target().property();
        if property == Property::MorphTargetWeights {
            notes.push(format!("{what}: morph weights ignored"));
            continue;
        }
        // What the crate's readers take for granted.
        let sampler = ch.sampler();
        check_accessor(
            &sampler.input(),
            buffers,
            Dimensions::Scalar,
            &[DataType::F32],
        )?;
        let (dimensions, types) = match property {
            Property::Rotation => (
                Dimensions::Vec4,
                &[
                    DataType::F32,
                    DataType::I8,
                    DataType::U8,
                    DataType::I16,
                    DataType::U16,
                ][..],
            ),
            _ => (Dimensions::Vec3, &[DataType::F32][..]),
        };
        check_accessor(&sampler.output(), buffers, dimensions, types)?;
        let reader = ch.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
        let times: Vec<f32> = reader
            .read_inputs()
            .ok_or_else(|| ImportError::BadKeys(format!("{name}: a sampler has no input")))?
            .collect();
        let interp = sampler.interpolation();
        match reader.read_outputs() {
            Some(ReadOutputs::Rotations(r)) => {
                let t = Track {
                    times,
                    values: r.into_f32().collect(),
                    interp,
                };
                t.check(&what)?;
                rot.insert(node.index(), t);
            }
            Some(ReadOutputs::Translations(v)) => {
                let t = Track {
                    times,
                    values: v.collect(),
                    interp,
                };
                t.check(&what)?;
                tra.insert(node.index(), t);
            }
            Some(ReadOutputs::Scales(v)) => {
                let t = Track {
                    times,
                    values: v.collect(),
                    interp,
                };
                t.check(&what)?;
                // Unit scale keys change nothing; only real scaling is worth a note.
                let scaled = t
                    .values
                    .iter()
                    .flatten()
                    .any(|c| (c - 1.0).abs() > UNIT_SCALE_TOLERANCE);
                if scaled {
                    if game == retro_anim::Game::Mp1 {
                        notes.push(format!(
                            "{what}: scale keys dropped (MP1 bones do not scale); the positions \
                             they give the joints below are kept"
                        ));
                    }
                    scale.insert(node.index(), t);
                }
            }
            Some(ReadOutputs::MorphTargetWeights(_)) => {
                notes.push(format!("{what}: morph weights ignored"));
            }
            None => {
                return Err(ImportError::BadKeys(format!(
                    "{what}: unreadable output accessor"
                )))
            }
        }
    }
    Ok(Tracks {
        rot,
        tra,
        scale,
        notes,
    })
}

/// Each key flipped into the hemisphere of the key before it: q and −q are the same
/// rotation, and glTF's LINEAR takes the short way between them, but the engine's slerp does
/// not (spec §4.7), so a sign change between frames would spin the bone the long way round.
pub(super) fn continuous(mut keys: Vec<Quat>) -> Vec<Quat> {
    for i in 1..keys.len() {
        let (a, b) = (keys[i - 1], keys[i]);
        if (0..4).map(|k| a[k] * b[k]).sum::<f32>() < 0.0 {
            keys[i] = b.map(|c| -c);
        }
    }
    keys
}
