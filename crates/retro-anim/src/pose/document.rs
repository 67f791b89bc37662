//! The pose document (`NAME.pose.json` of the vectors): local and model-space transforms of
//! every bone at a list of times.

use super::rig::{BonePose, Rig};
use super::sample::sample;
use super::{PoseMode, PoseOptions};
use crate::animation::Animation;
use crate::cinf::Cinf;
use crate::cskr::{bone_transforms_scaled, Cskr};
use crate::error::{Error, Result};
use crate::game::Game;
use crate::math::{Vec3, IDENTITY};

/// What to pose: times, and how.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PoseRequest {
    /// Times in seconds, in the order given.
    pub times: Vec<f32>,
    /// Also sample every frame slot ([`Animation::frame_times`]), after `times`.
    pub every_frame: bool,
    /// Root-motion rule and rotation blend.
    pub options: PoseOptions,
    /// The skeleton's file name, for the document's `cinf` member.
    pub skeleton_name: Option<String>,
}

/// Sampled (and, with a rig, posed) bones at each requested time.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseDocument {
    /// The animation's game (MP2 documents list scale).
    pub game: Game,
    /// The sample times.
    pub times: Vec<f32>,
    /// The skeleton's file name, if posed on one.
    pub skeleton_name: Option<String>,
    /// The mode, if posed on a skeleton.
    pub mode: Option<PoseMode>,
    /// MP2: whether the animation has scale data (then model scale is reported).
    pub animated_scale: bool,
    /// Per time, every bone (skeleton order with a rig, channel order without).
    pub samples: Vec<(f32, Vec<BonePose>)>,
    /// What a front end should warn about: animated bones the skeleton lacks (not in the JSON).
    pub notes: Vec<String>,
}

impl PoseDocument {
    /// The model's `positions` skinned by `cskr` at every sample, as the engine skins them
    /// ([`Cskr::skin_positions_scaled`], so Echoes' animated scale counts): one list per time,
    /// in the model's position order. `None` when the document was not posed on a skeleton
    /// (`cinf`, the one it was posed on, gives the bones' rest origins).
    pub fn skinned_positions(
        &self,
        cskr: &Cskr,
        positions: &[Vec3],
        cinf: &Cinf,
    ) -> Option<Vec<Vec<Vec3>>> {
        self.mode?;
        let skin = |bones: &[BonePose]| {
            cskr.skin_positions_scaled(positions, cinf, &bone_transforms_scaled(bones))
        };
        Some(self.samples.iter().map(|(_, bones)| skin(bones)).collect())
    }
}

/// Samples `anim` at the requested times: model space on `rig` when given, local values in
/// channel order otherwise. Fails when no time is requested, or a time is NaN or infinite.
pub fn pose_document(
    anim: &Animation,
    rig: Option<&Rig>,
    request: &PoseRequest,
) -> Result<PoseDocument> {
    let mut times = request.times.clone();
    if request.every_frame {
        times.extend(anim.frame_times());
    }
    if times.is_empty() {
        return Err(Error::InvalidInput(
            "give at least one time (or every frame)".into(),
        ));
    }
    if let Some(t) = times.iter().find(|t| !t.is_finite()) {
        return Err(Error::InvalidInput(format!(
            "time {t} is not a finite number of seconds"
        )));
    }
    let samples = times
        .iter()
        .map(|&t| {
            let bones = match rig {
                Some(r) => r.pose(anim, t, &request.options),
                None => sample(anim, t, request.options.interpolation)
                    .into_iter()
                    .map(|s| BonePose {
                        id: s.bone_id,
                        rotation: s.rotation,
                        translation: s.translation,
                        scale: s.scale,
                        model_rotation: IDENTITY,
                        model_translation: [0.0; 3],
                        model_scale: [1.0; 3],
                        model_translation_scaled: [0.0; 3],
                    })
                    .collect(),
            };
            (t, bones)
        })
        .collect();
    Ok(PoseDocument {
        game: anim.game,
        times,
        skeleton_name: rig.and(request.skeleton_name.clone()),
        mode: rig.map(|_| request.options.mode),
        animated_scale: rig.is_some() && anim.channels.iter().any(|c| c.scales.is_some()),
        samples,
        notes: rig.map(|r| r.unknown_bone_notes(anim)).unwrap_or_default(),
    })
}

/// The vectors' JSON form of a [`PoseDocument`]: the `json` feature.
#[cfg(feature = "json")]
mod json_form {
    use super::{PoseDocument, PoseMode};
    use crate::game::Game;
    use crate::math::{Quat, Vec3};
    use serde::Serialize;

    impl PoseDocument {
        /// The vectors' JSON form.
        ///
        /// Needs the `json` feature (on by default).
        pub fn to_json(&self) -> String {
            self.render(None)
        }

        /// [`PoseDocument::to_json`] with each sample's skinned model positions (as
        /// [`PoseDocument::skinned_positions`] gives them, one list per sample) as its
        /// `vertices` member, as in the skin vectors.
        pub fn to_json_with_vertices(&self, vertices: &[Vec<Vec3>]) -> String {
            self.render(Some(vertices))
        }

        fn render(&self, vertices: Option<&[Vec<Vec3>]>) -> String {
            let mp2 = self.game == Game::Mp2;
            let model_space = self.mode.map(|m| match (self.game, m) {
                (Game::Mp1, PoseMode::Engine) => "engine (bone 3 not posed)",
                (Game::Mp1, PoseMode::Baked) => "baked (bone 3 posed)",
                (Game::Mp2, PoseMode::Engine) => "engine-linear (bone 0 not posed)",
                (Game::Mp2, PoseMode::Baked) => "baked-linear (bone 0 posed)",
            });
            let scaled = mp2 && self.animated_scale;
            let doc = DocJson {
                times: &self.times,
                cinf: self.skeleton_name.as_deref(),
                model_space,
                animated_scale: mp2.then_some(
                    scaled.then_some("model_scale and model_translation_scaled: animated scale on"),
                ),
                samples: self
                    .samples
                    .iter()
                    .enumerate()
                    .map(|(i, (t, bones))| SampleJson {
                        time: *t,
                        vertices: vertices.and_then(|v| v.get(i)).map(Vec::as_slice),
                        bones: bones
                            .iter()
                            .map(|b| BoneJson {
                                id: b.id,
                                rotation: b.rotation,
                                translation: b.translation,
                                scale: mp2.then_some(b.scale),
                                model_rotation: self.mode.map(|_| b.model_rotation),
                                model_translation: self.mode.map(|_| b.model_translation),
                                model_scale: scaled.then_some(b.model_scale),
                                model_translation_scaled: scaled
                                    .then_some(b.model_translation_scaled),
                            })
                            .collect(),
                    })
                    .collect(),
            };
            crate::json::to_string(&doc)
        }
    }

    #[derive(Serialize)]
    struct DocJson<'a> {
        times: &'a [f32],
        cinf: Option<&'a str>,
        model_space: Option<&'static str>,
        #[serde(skip_serializing_if = "Option::is_none")]
        animated_scale: Option<Option<&'static str>>,
        samples: Vec<SampleJson<'a>>,
    }

    #[derive(Serialize)]
    struct SampleJson<'a> {
        time: f32,
        bones: Vec<BoneJson>,
        #[serde(skip_serializing_if = "Option::is_none")]
        vertices: Option<&'a [Vec3]>,
    }

    #[derive(Serialize)]
    struct BoneJson {
        id: u32,
        rotation: Quat,
        translation: Option<Vec3>,
        #[serde(skip_serializing_if = "Option::is_none")]
        scale: Option<Option<Vec3>>,
        #[serde(skip_serializing_if = "Option::is_none")]
        model_rotation: Option<Quat>,
        #[serde(skip_serializing_if = "Option::is_none")]
        model_translation: Option<Vec3>,
        #[serde(skip_serializing_if = "Option::is_none")]
        model_scale: Option<Vec3>,
        #[serde(skip_serializing_if = "Option::is_none")]
        model_translation_scaled: Option<Vec3>,
    }
}
