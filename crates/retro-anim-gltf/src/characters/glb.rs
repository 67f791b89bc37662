//! One character's GLB: its skeleton, its model (or the bone mesh) and its clips.

use super::{kind, load_clips, AnimationInfo, Character, CharacterError, Failure, ResourceSet};
use crate::{
    export_character, skinned_mesh, AnimationSource, CharacterModel, EventSource, ExportOptions,
    Sampling, UpAxis,
};
use retro_anim::cinf::Cinf;
use retro_anim::cmdl::Cmdl;
use retro_anim::cskr::Cskr;
use retro_anim::DecodeMode;

/// Which mesh a character's GLB got.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshKind {
    /// The character's CMDL skinned by its CSKR.
    Model,
    /// The bone-shaped mesh.
    Bones,
    /// No GLB was made.
    None,
}

impl MeshKind {
    /// `"model"`, `"bones"` or `"none"`.
    pub fn name(self) -> &'static str {
        match self {
            MeshKind::Model => "model",
            MeshKind::Bones => "bones",
            MeshKind::None => "none",
        }
    }
}

/// How a character is exported.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CharacterExportOptions {
    /// How version 2 keys are decoded (default: as the engine does).
    pub decode_mode: DecodeMode,
    /// Leave out the root-motion bone's channel so the character plays in place (default
    /// `false`: it moves through the scene as in the game; see [`ExportOptions::in_place`]).
    pub in_place: bool,
    /// Keys as stored (default) or every frame.
    pub sampling: Sampling,
    /// Axis convention (default Y up).
    pub up_axis: UpAxis,
    /// Only these ANIM ids (default: every clip).
    pub only: Option<Vec<u32>>,
}

impl Default for CharacterExportOptions {
    fn default() -> Self {
        CharacterExportOptions {
            decode_mode: DecodeMode::Engine,
            in_place: false,
            sampling: Sampling::Keys,
            up_axis: UpAxis::Y,
            only: None,
        }
    }
}

/// One character's export.
#[derive(Debug)]
pub struct CharacterExport {
    /// The GLB, or why none could be made (the skeleton is broken, the export failed).
    pub glb: Result<Vec<u8>, CharacterError>,
    /// Which mesh it holds.
    pub mesh: MeshKind,
    /// The clips that decoded, in export order.
    pub animations: Vec<AnimationInfo>,
    /// What the export left out or changed (not failures).
    pub warnings: Vec<String>,
    /// Animations, events or the model that could not be used (the GLB's own error is in
    /// `glb`).
    pub failures: Vec<Failure>,
}

/// The character's CMDL and CSKR: `Ok(None)` when it has none in the set (the bone mesh stands
/// in), `Err` when one is there but cannot be read.
fn load_model(set: &ResourceSet, c: &Character) -> Result<Option<(Cmdl, Cskr)>, CharacterError> {
    let absent = |id: u32| id == 0 || id == u32::MAX;
    if absent(c.model)
        || absent(c.skin)
        || !set.contains(kind::CMDL, c.model)
        || !set.contains(kind::CSKR, c.skin)
    {
        return Ok(None);
    }
    let cmdl = set.parse(kind::CMDL, c.model, Cmdl::parse)?;
    let cskr = set.parse(kind::CSKR, c.skin, Cskr::parse)?;
    Ok(Some((cmdl, cskr)))
}

/// One GLB for one character: its skeleton, its model (or the bone mesh) and its clips.
pub fn export_character_glb(
    set: &ResourceSet,
    character: &Character,
    options: &CharacterExportOptions,
) -> CharacterExport {
    let c = character;
    let (clips, mut failures) = load_clips(set, c, options.decode_mode, options.only.as_deref());
    let animations = clips.iter().map(AnimationInfo::of).collect();
    let mut warnings = Vec::new();
    let mut mesh = MeshKind::Bones;
    let glb = set
        .parse(kind::CINF, c.skeleton, Cinf::parse)
        .and_then(|cinf| {
            let sources: Vec<AnimationSource<'_>> = clips
                .iter()
                .map(|k| AnimationSource {
                    name: k.clip.name.clone(),
                    source: set.source_name(kind::ANIM, k.clip.anim),
                    animation: &k.animation,
                    decode_mode: options.decode_mode,
                    events: k.events.as_ref().map(|e| EventSource {
                        evnt: &e.evnt,
                        source: &e.source,
                    }),
                })
                .collect();
            let opts = ExportOptions {
                up_axis: options.up_axis,
                sampling: options.sampling,
                in_place: options.in_place,
                keep_scale: c.animated_scale,
                skeleton_source: Some(set.source_name(kind::CINF, c.skeleton)),
                ..ExportOptions::default()
            };
            // The model is checked on its own first, so that a bad model falls back to the
            // bone mesh while a bad animation still fails the character.
            let model = load_model(set, c).and_then(|m| match m {
                Some((cmdl, cskr)) => match skinned_mesh(&cinf, &cmdl, &cskr) {
                    Ok(_) => Ok(Some((cmdl, cskr))),
                    Err(source) => Err(CharacterError::Skin {
                        model: c.model,
                        skin: c.skin,
                        skeleton: c.skeleton,
                        source,
                    }),
                },
                None => Ok(None),
            });
            let model = model.unwrap_or_else(|error| {
                failures.push(Failure {
                    character: Some(c.name.clone()),
                    error,
                    bone_mesh_fallback: true,
                });
                None
            });
            let model_source = set.source_name(kind::CMDL, c.model);
            let skin_source = set.source_name(kind::CSKR, c.skin);
            let character = model.as_ref().map(|(cmdl, cskr)| CharacterModel {
                cmdl,
                cskr,
                name: &c.name,
                model_source: Some(&model_source),
                skin_source: Some(&skin_source),
            });
            if character.is_some() {
                mesh = MeshKind::Model;
            }
            export_character(&cinf, character.as_ref(), &sources, &opts)
                .and_then(|doc| {
                    warnings.extend(doc.warnings.iter().cloned());
                    doc.to_glb()
                })
                .map_err(CharacterError::Export)
        });
    if glb.is_err() {
        mesh = MeshKind::None;
    }
    CharacterExport {
        glb,
        mesh,
        animations,
        warnings,
        failures,
    }
}
