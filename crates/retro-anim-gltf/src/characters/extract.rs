//! Every character's GLB in parallel ([`extract_characters`]) and the `index.json` of
//! `retroanim extract`.

use super::{
    export_character_glb, AnimationInfo, Character, CharacterError, CharacterExport,
    CharacterExportOptions, CharacterSet, EventMarker, Failure, GlbSink, MeshKind, ResourceSet,
};
use rayon::prelude::*;
use retro_anim::json;
use std::borrow::Cow;
use std::collections::BTreeMap;

/// One character's line in an [`ExtractReport`].
#[derive(Debug)]
pub struct ExtractedCharacter {
    /// The character.
    pub character: Character,
    /// Whether its GLB was made and handed to the sink.
    pub written: bool,
    /// Which mesh the GLB holds ([`MeshKind::None`] when none was written).
    pub mesh: MeshKind,
    /// Its clips that decoded.
    pub animations: Vec<AnimationInfo>,
}

/// What [`extract_characters`] did.
#[derive(Debug, Default)]
pub struct ExtractReport {
    /// Every character, in set order.
    pub characters: Vec<ExtractedCharacter>,
    /// Every problem: unreadable ANCS resources first, then character by character.
    pub failures: Vec<Failure>,
    /// What the exports changed or left out, each `CHARACTER: warning`.
    pub warnings: Vec<String>,
}

/// Exports every character of `characters` in parallel. Each GLB made is handed to `sink`
/// (with the character, typically to write `character.file_name`); a sink error is a failure
/// of that character. `progress` is called once per character done, from any thread.
pub fn extract_characters(
    set: &ResourceSet,
    characters: CharacterSet,
    options: &CharacterExportOptions,
    progress: &(dyn Fn() + Sync),
    sink: &GlbSink<'_>,
) -> ExtractReport {
    let results: Vec<(CharacterExport, Result<(), CharacterError>)> = characters
        .characters
        .par_iter()
        .map(|c| {
            let e = export_character_glb(set, c, options);
            let written = match &e.glb {
                Ok(bytes) => sink(c, bytes).map_err(CharacterError::Write),
                Err(_) => Ok(()),
            };
            progress();
            (e, written)
        })
        .collect();
    let mut report = ExtractReport {
        failures: characters.failures,
        ..ExtractReport::default()
    };
    for (c, (e, written)) in characters.characters.into_iter().zip(results) {
        report.failures.extend(e.failures);
        report
            .warnings
            .extend(e.warnings.iter().map(|w| format!("{}: {w}", c.name)));
        let outcome = e.glb.and(written);
        let ok = outcome.is_ok();
        if let Err(error) = outcome {
            report.failures.push(Failure::of(&c.name, error));
        }
        report.characters.push(ExtractedCharacter {
            character: c,
            written: ok,
            mesh: if ok { e.mesh } else { MeshKind::None },
            animations: e.animations,
        });
    }
    report
}

/// `index.json` (serde model, rendered by the core's JSON renderer).
#[derive(serde::Serialize)]
struct IndexJson<'a> {
    characters: json::Lines<Vec<json::Inline<CharacterJson<'a>>>>,
    anims: json::Lines<Vec<json::Inline<AnimJson>>>,
    failures: json::Inline<Vec<String>>,
    warnings: json::Inline<&'a [String]>,
}

#[derive(serde::Serialize)]
struct CharacterJson<'a> {
    name: &'a str,
    skeleton: u32,
    model: u32,
    skin: u32,
    glb: Option<&'a str>,
    mesh: &'a str,
    animations: Vec<AnimationNameJson<'a>>,
    clips: Vec<ClipJson<'a>>,
}

#[derive(serde::Serialize)]
struct AnimationNameJson<'a> {
    name: Cow<'a, str>,
    anim_ids: Vec<u32>,
    kind: Option<&'a str>,
}

/// One exported clip: its GLB animation name, ANIM id, EVNT id (MP1) and its events in time
/// order (MP1 EVNT or MP2 ANCS event set, as in the GLB's extras).
#[derive(serde::Serialize)]
struct ClipJson<'a> {
    name: &'a str,
    anim: u32,
    evnt: Option<u32>,
    events: &'a [EventMarker],
}

#[derive(serde::Serialize)]
struct AnimJson {
    id: u32,
    format_version: u32,
    duration: f32,
}

impl ExtractReport {
    /// The distinct ANIMs exported, by id: (format version, duration).
    pub fn anims(&self) -> BTreeMap<u32, (u32, f32)> {
        self.characters
            .iter()
            .flat_map(|c| &c.animations)
            .map(|a| (a.id, (a.version, a.duration)))
            .collect()
    }

    /// `index.json` of `retroanim extract`: every character (ids, GLB file, mesh, ANCS
    /// animations, and the clips in its GLB with their events), every distinct ANIM, the
    /// failures and the warnings.
    pub fn index_json(&self) -> String {
        let characters = self
            .characters
            .iter()
            .map(|e| {
                let c = &e.character;
                json::Inline(CharacterJson {
                    name: &c.name,
                    skeleton: c.skeleton,
                    model: c.model,
                    skin: c.skin,
                    glb: e.written.then_some(c.file_name.as_str()),
                    mesh: e.mesh.name(),
                    animations: c
                        .animations
                        .iter()
                        .map(|a| AnimationNameJson {
                            name: String::from_utf8_lossy(&a.name),
                            anim_ids: a.anim_ids(),
                            kind: a.kind.map(|k| k.name()),
                        })
                        .collect(),
                    clips: e
                        .animations
                        .iter()
                        .map(|a| ClipJson {
                            name: &a.name,
                            anim: a.id,
                            evnt: a.evnt,
                            events: &a.events,
                        })
                        .collect(),
                })
            })
            .collect();
        let anims = self
            .anims()
            .into_iter()
            .map(|(id, (format_version, duration))| {
                json::Inline(AnimJson {
                    id,
                    format_version,
                    duration,
                })
            })
            .collect();
        json::to_string(&IndexJson {
            characters: json::Lines(characters),
            anims: json::Lines(anims),
            failures: json::Inline(self.failures.iter().map(|f| f.to_string()).collect()),
            warnings: json::Inline(&self.warnings),
        })
    }

    /// Every warning (`PREFIX: warning: ...`) then every failure (`PREFIX: ...`), one a line.
    pub fn write_messages(&self, w: &mut dyn std::io::Write, prefix: &str) -> std::io::Result<()> {
        for m in &self.warnings {
            writeln!(w, "{prefix}: warning: {m}")?;
        }
        for f in &self.failures {
            writeln!(w, "{prefix}: {f}")?;
        }
        Ok(())
    }
}
