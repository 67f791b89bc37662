//! The decoded animation model shared by both versions.

use crate::math::{Quat, Vec3};

/// A decoded animation: times, keyed frames, and per channel its keys as floats.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// 0 or 2.
    pub format_version: u32,
    /// Seconds.
    pub duration: f32,
    /// Seconds between frame slots.
    pub interval: f32,
    /// The stored root bone id (the MP1 engine hard-codes bone 3 for root motion).
    pub root_bone_id: u32,
    /// The EVNT asset id; 0 means none.
    pub evnt_id: u32,
    /// Looping flag (version 2 only).
    pub looping: Option<bool>,
    /// The frame index of each key (v0: 0..K; v2: the set bits of the frame bitmap).
    pub frames: Vec<u32>,
    /// Channels in file order.
    pub channels: Vec<Channel>,
}

/// One animated bone.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Bone (segment) id.
    pub bone_id: u32,
    /// One rotation per key, (w, x, y, z), local to the parent bone.
    pub rotations: Vec<Quat>,
    /// One translation per key, if the channel has them.
    pub translations: Option<Vec<Vec3>>,
    /// Version 2 only: the engine's 16-bit accumulators per key, `[X, Y, Z, wsign]`.
    pub rotation_ints: Option<Vec<[i16; 4]>>,
    /// Version 2 only: the translation accumulators per key.
    pub translation_ints: Option<Vec<[i16; 3]>>,
}

impl Animation {
    /// Number of keys per channel.
    pub fn key_count(&self) -> usize {
        self.frames.len()
    }

    /// The channel animating `bone_id`, if any.
    pub fn channel(&self, bone_id: u32) -> Option<&Channel> {
        self.channels.iter().find(|c| c.bone_id == bone_id)
    }

    /// Frames per second implied by the interval.
    pub fn fps(&self) -> f64 {
        if self.interval > 0.0 {
            1.0 / f64::from(self.interval)
        } else {
            0.0
        }
    }
}
