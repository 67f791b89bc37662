//! The decoded animation model shared by both versions and both games, and its canonical JSON
//! form (the vectors' `NAME.engine.json` / `NAME.precise.json`).

use crate::error::{Error, Result};
use crate::game::Game;
use crate::math::{Quat, Vec3};
use serde::{Deserialize, Serialize};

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

    /// The canonical JSON form. With `with_ints`, version 2 channels also list their
    /// accumulators, as the vectors' engine files do.
    pub fn to_json(&self, with_ints: bool) -> String {
        crate::json::to_string(&AnimationJson::new(self, with_ints))
    }

    /// Reads the canonical JSON form (what [`Animation::to_json`] and `retroanim dump` print;
    /// the `*_ints` members are ignored). Missing `game` means MP1; missing `format_version`
    /// means 2; missing `root_bone_id` means the game's root bone.
    pub fn from_json(text: &str) -> Result<Animation> {
        let doc: AnimationIn = serde_json::from_str(text).map_err(|e| Error::Json {
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        })?;
        let game = doc.game.unwrap_or_default();
        let keys = doc.frames.len();
        let mut channels = Vec::with_capacity(doc.bones.len());
        for (i, b) in doc.bones.into_iter().enumerate() {
            let rotations = b.rotation;
            for (what, n) in [
                ("rotation", Some(rotations.len())),
                ("translation", b.translation.as_ref().map(Vec::len)),
                ("scale", b.scale.as_ref().map(Vec::len)),
            ] {
                if let Some(n) = n.filter(|&n| n != keys) {
                    return Err(Error::InvalidInput(format!(
                        "bones[{i}].{what} has {n} keys but \"frames\" lists {keys}"
                    )));
                }
            }
            channels.push(Channel {
                bone_id: b.id,
                rotations,
                translations: b.translation,
                scales: b.scale,
                ..Channel::default()
            });
        }
        Ok(Animation {
            game,
            format_version: doc.format_version.unwrap_or(2),
            duration: doc.duration,
            interval: doc.interval,
            root_bone_id: doc.root_bone_id.unwrap_or(game.root_bone()),
            evnt_id: doc.evnt.unwrap_or(0),
            looping: doc.looping,
            frames: doc.frames,
            channels,
        })
    }
}

/// The decoded form as the vectors print it (borrowed, so large files are not copied).
#[derive(Serialize)]
struct AnimationJson<'a> {
    #[serde(skip_serializing_if = "Option::is_none")]
    game: Option<Game>,
    format_version: u32,
    duration: f32,
    interval: f32,
    root_bone_id: u32,
    evnt: Option<u32>,
    looping: Option<bool>,
    frames: &'a [u32],
    bones: Vec<BoneJson<'a>>,
}

#[derive(Serialize)]
struct BoneJson<'a> {
    id: u32,
    rotation: &'a [Quat],
    translation: Option<&'a [Vec3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scale: Option<Option<&'a [Vec3]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rotation_ints: Option<Option<&'a [[i16; 4]]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    translation_ints: Option<Option<&'a [[i16; 3]]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scale_ints: Option<Option<&'a [[i16; 3]]>>,
}

impl<'a> AnimationJson<'a> {
    fn new(a: &'a Animation, with_ints: bool) -> Self {
        let mp2 = a.game == Game::Mp2;
        let ints = with_ints && a.format_version == 2;
        AnimationJson {
            // MP1 documents predate the member; MP2 ones start with it.
            game: mp2.then_some(a.game),
            format_version: a.format_version,
            duration: a.duration,
            interval: a.interval,
            root_bone_id: a.root_bone_id,
            evnt: (!mp2).then_some(a.evnt_id),
            looping: a.looping,
            frames: &a.frames,
            bones: a
                .channels
                .iter()
                .map(|c| BoneJson {
                    id: c.bone_id,
                    rotation: &c.rotations,
                    translation: c.translations.as_deref(),
                    scale: mp2.then_some(c.scales.as_deref()),
                    rotation_ints: ints.then_some(c.rotation_ints.as_deref()),
                    translation_ints: ints.then_some(c.translation_ints.as_deref()),
                    scale_ints: (ints && mp2).then_some(c.scale_ints.as_deref()),
                })
                .collect(),
        }
    }
}

/// What [`Animation::from_json`] reads.
#[derive(Deserialize)]
struct AnimationIn {
    #[serde(default)]
    game: Option<Game>,
    #[serde(default)]
    format_version: Option<u32>,
    duration: f32,
    interval: f32,
    #[serde(default)]
    root_bone_id: Option<u32>,
    #[serde(default)]
    evnt: Option<u32>,
    #[serde(default)]
    looping: Option<bool>,
    frames: Vec<u32>,
    bones: Vec<BoneIn>,
}

#[derive(Deserialize)]
struct BoneIn {
    id: u32,
    rotation: Vec<Quat>,
    #[serde(default)]
    translation: Option<Vec<Vec3>>,
    #[serde(default)]
    scale: Option<Vec<Vec3>>,
}
