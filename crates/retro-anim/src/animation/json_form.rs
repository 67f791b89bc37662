//! The canonical JSON form of an [`Animation`] (the vectors' `NAME.engine.json` /
//! `NAME.precise.json`): the `json` feature.

use super::{Animation, Channel};
use crate::error::{Error, Result};
use crate::game::Game;
use crate::json::Rows;
use crate::math::{Quat, Vec3};
use serde::{Deserialize, Serialize};

impl Animation {
    /// The canonical JSON form. With `with_ints`, version 2 channels also list their
    /// accumulators, as the vectors' engine files do.
    ///
    /// Needs the `json` feature (on by default).
    pub fn to_json(&self, with_ints: bool) -> String {
        crate::json::to_string(&AnimationJson::new(self, with_ints))
    }

    /// Writes [`Animation::to_json`]'s text to `w` as it is rendered, without holding it all.
    ///
    /// Needs the `json` feature (on by default).
    pub fn write_json<W: std::io::Write>(&self, w: W, with_ints: bool) -> std::io::Result<()> {
        crate::json::to_writer(w, &AnimationJson::new(self, with_ints))
    }

    /// Reads the canonical JSON form (what [`Animation::to_json`] and `retroanim dump` print;
    /// the `*_ints` members are ignored). Missing `game` means MP1; missing `format_version`
    /// means 2; missing `root_bone_id` means the game's root bone.
    ///
    /// Needs the `json` feature (on by default).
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
    rotation: Rows<'a, f32, 4>,
    translation: Option<Rows<'a, f32, 3>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scale: Option<Option<Rows<'a, f32, 3>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rotation_ints: Option<Option<Rows<'a, i16, 4>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    translation_ints: Option<Option<Rows<'a, i16, 3>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scale_ints: Option<Option<Rows<'a, i16, 3>>>,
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
                    rotation: Rows(&c.rotations),
                    translation: c.translations.as_deref().map(Rows),
                    scale: mp2.then(|| c.scales.as_deref().map(Rows)),
                    rotation_ints: ints.then(|| c.rotation_ints.as_deref().map(Rows)),
                    translation_ints: ints.then(|| c.translation_ints.as_deref().map(Rows)),
                    scale_ints: (ints && mp2).then(|| c.scale_ints.as_deref().map(Rows)),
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
