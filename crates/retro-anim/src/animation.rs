//! The decoded animation model shared by both versions and both games, and its canonical JSON
//! form (the vectors' `NAME.engine.json` / `NAME.precise.json`).

use crate::game::Game;
use crate::math::{Quat, Vec3};

mod arrays;
#[cfg(feature = "json")]
mod json_form;

pub use arrays::KeyArrays;

/// A decoded animation: times, keyed frames, and per channel its keys as floats.
#[derive(Debug, Clone, PartialEq)]
pub struct Animation {
    /// The game whose layout the file used.
    pub game: Game,
    /// 0 or 2.
    pub format_version: u32,
    /// Seconds.
    pub duration: f32,
    /// Seconds between frame slots.
    pub interval: f32,
    /// The stored root bone id (the MP1 engine hard-codes bone 3 for root motion, MP2 uses 0).
    pub root_bone_id: u32,
    /// The EVNT asset id; 0 means none. MP2 files hold none (their events live in the ANCS).
    pub evnt_id: u32,
    /// Looping flag (version 2 only).
    pub looping: Option<bool>,
    /// The frame index of each key (v0: 0..K; v2: the set bits of the frame bitmap).
    pub frames: Vec<u32>,
    /// Channels in file order.
    pub channels: Vec<Channel>,
}

impl Default for Animation {
    fn default() -> Self {
        Animation {
            game: Game::Mp1,
            format_version: 2,
            duration: 0.0,
            interval: 0.0,
            root_bone_id: Game::Mp1.root_bone(),
            evnt_id: 0,
            looping: None,
            frames: Vec::new(),
            channels: Vec::new(),
        }
    }
}

/// One animated bone.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Channel {
    /// Bone (segment) id.
    pub bone_id: u32,
    /// One rotation per key, (w, x, y, z), local to the parent bone. An MP2 channel without a
    /// rotation track holds the identity at every key (what the engine uses).
    pub rotations: Vec<Quat>,
    /// One translation per key, if the channel has them.
    pub translations: Option<Vec<Vec3>>,
    /// One scale per key, if the channel has them (MP2 only).
    pub scales: Option<Vec<Vec3>>,
    /// Version 2 only: the engine's 16-bit accumulators per key, `[X, Y, Z, wsign]` (`None`
    /// for an MP2 channel without a rotation track).
    pub rotation_ints: Option<Vec<[i16; 4]>>,
    /// Version 2 only: the translation accumulators per key.
    pub translation_ints: Option<Vec<[i16; 3]>>,
    /// Version 2 only: the scale accumulators per key.
    pub scale_ints: Option<Vec<[i16; 3]>>,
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

    /// The frame of the duration, `round(duration / interval)` as the engine computes it (the
    /// last frame a version 2 bitmap must key). `as` saturates, so odd values cannot panic.
    pub fn last_frame(&self) -> u32 {
        (0.5f32 + self.duration / self.interval) as u32
    }

    /// The time of every frame slot (0, interval, 2·interval, …), bounded by the file's own
    /// frames: version 0 has one slot per key, version 2 ends at its last keyed frame (or the
    /// duration's frame, if earlier). Empty when the interval is not a positive number.
    pub fn frame_times(&self) -> Vec<f32> {
        if !(self.interval > 0.0 && self.interval.is_finite()) {
            return Vec::new();
        }
        let slots = if self.format_version == 0 {
            self.frames.len() as u64
        } else {
            let last = self.frames.last().copied().unwrap_or(0);
            u64::from(self.last_frame().min(last)) + 1
        };
        (0..slots).map(|f| f as f32 * self.interval).collect()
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
