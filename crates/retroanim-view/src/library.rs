//! What the viewer has loaded: archives and loose files in one resource set, the characters
//! found in them, and the JSON and GLBs the page asks for.

use crate::{Inputs, NamedFile, ViewError};
use rayon::prelude::*;
use retro_anim::cinf::Cinf;
use retro_anim::cmdl::Cmdl;
use retro_anim::cskr::Cskr;
use retro_anim::detect::{detect_game, Format};
use retro_anim::pak::{FourCC, Pak};
use retro_anim::{Anim, DecodeMode, Game};
use retro_anim_gltf::characters::{
    error_chain, export_character_glb, kind, list_characters, load_clips, AnimationInfo, Character,
    CharacterExport, CharacterExportOptions, FileNames, LooseFiles, ResourceSet,
};
use serde_json::{json, Value};
use std::fmt;

/// The formats the viewer reads, by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// A game archive.
    Pak,
    /// An animation.
    Anim,
    /// A skeleton.
    Cinf,
    /// A model.
    Cmdl,
    /// Skin rules.
    Cskr,
}

impl FileKind {
    /// The kind a file name's extension says (any case), if it is one of the five.
    pub fn from_name(name: &str) -> Option<FileKind> {
        let ext = name.rsplit_once('.')?.1.to_ascii_lowercase();
        Some(match ext.as_str() {
            "pak" => FileKind::Pak,
            "anim" => FileKind::Anim,
            "cinf" => FileKind::Cinf,
            "cmdl" => FileKind::Cmdl,
            "cskr" => FileKind::Cskr,
            _ => return None,
        })
    }

    /// `"pak"`, `"anim"`, ...
    pub fn name(self) -> &'static str {
        match self {
            FileKind::Pak => "pak",
            FileKind::Anim => "anim",
            FileKind::Cinf => "cinf",
            FileKind::Cmdl => "cmdl",
            FileKind::Cskr => "cskr",
        }
    }

    fn format(self) -> Format {
        match self {
            FileKind::Pak => Format::Pak,
            FileKind::Anim => Format::Anim,
            FileKind::Cinf => Format::Cinf,
            FileKind::Cmdl => Format::Cmdl,
            FileKind::Cskr => Format::Cskr,
        }
    }

    fn fourcc(self) -> FourCC {
        match self {
            FileKind::Pak => kind::ANCS,
            FileKind::Anim => kind::ANIM,
            FileKind::Cinf => kind::CINF,
            FileKind::Cmdl => kind::CMDL,
            FileKind::Cskr => kind::CSKR,
        }
    }
}

/// A file that does not parse. Its message is the line the CLI prints for it (after
/// `retroanim: `): `NAME: error` for an ANIM, `NAME (KIND): error` for the others.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileError {
    /// The file's name.
    pub file: String,
    /// What it was read as.
    pub kind: FileKind,
    /// The reader's error, naming the field and offset.
    pub source: retro_anim::Error,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.kind {
            FileKind::Anim => write!(f, "{}: {}", self.file, self.source),
            FileKind::Pak => write!(f, "{} (PAK): {}", self.file, self.source),
            FileKind::Cinf => write!(f, "{} (CINF): {}", self.file, self.source),
            FileKind::Cmdl => write!(f, "{} (CMDL): {}", self.file, self.source),
            FileKind::Cskr => write!(f, "{} (CSKR): {}", self.file, self.source),
        }
    }
}

// The message already carries the cause, as the CLI's line does.
impl std::error::Error for FileError {}

/// A parsed file, ready to join the set.
enum Parsed {
    Pak(Pak),
    /// A loose file of this kind and game.
    Loose(FileKind, Game),
}

/// Parses a file as `kind` of `game` (when the user named one, else the game its bytes tell):
/// the whole check an upload gets before it is kept.
fn check(file: &NamedFile, kind: FileKind, game: Option<Game>) -> Result<Parsed, FileError> {
    let err = |source| FileError {
        file: file.name.clone(),
        kind,
        source,
    };
    let b = &file.bytes;
    let game = game.unwrap_or_else(|| detect_game(b, kind.format()));
    match kind {
        FileKind::Pak => return Pak::parse(b, game).map(Parsed::Pak).map_err(err),
        FileKind::Anim => Anim::parse(b, game)
            .and_then(|a| a.decode(DecodeMode::Engine).map(drop))
            .map_err(err)?,
        FileKind::Cinf => Cinf::parse(b, game).map(drop).map_err(err)?,
        FileKind::Cmdl => Cmdl::parse(b, game).map(drop).map_err(err)?,
        FileKind::Cskr => Cskr::parse(b, game).map(drop).map_err(err)?,
    }
    Ok(Parsed::Loose(kind, game))
}

/// A file's name without its folders and extension.
fn stem(name: &str) -> String {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    match base.rsplit_once('.') {
        Some((s, _)) if !s.is_empty() => s.to_string(),
        _ => base.to_string(),
    }
}

/// Everything loaded, with the character list derived from it.
pub(crate) struct Library {
    /// The game every file is read as ([`Inputs::game`]); None: each file's own.
    game: Option<Game>,
    set: ResourceSet,
    loose: LooseFiles,
    characters: Vec<Character>,
    failures: Vec<String>,
    /// Bumped on every change, so the page knows its list is stale.
    generation: u64,
    /// The last `characters_json`, until the next change.
    listing: Option<Value>,
}

impl Library {
    /// Parses the inputs; the first file that does not parse is the error.
    pub(crate) fn load(inputs: Inputs) -> Result<Library, ViewError> {
        if !inputs.anims.is_empty() && inputs.skeleton.is_none() {
            return Err(ViewError::NoSkeleton);
        }
        if inputs.model.is_some() != inputs.skin.is_some() {
            return Err(ViewError::ModelWithoutSkin);
        }
        let mut lib = Library {
            game: inputs.game,
            set: ResourceSet::new(),
            loose: LooseFiles::default(),
            characters: Vec::new(),
            failures: Vec::new(),
            generation: 0,
            listing: None,
        };
        let files = inputs
            .paks
            .into_iter()
            .map(|f| (f, FileKind::Pak))
            .chain(inputs.skeleton.map(|f| (f, FileKind::Cinf)))
            .chain(inputs.model.map(|f| (f, FileKind::Cmdl)))
            .chain(inputs.skin.map(|f| (f, FileKind::Cskr)))
            .chain(inputs.anims.into_iter().map(|f| (f, FileKind::Anim)));
        for (f, k) in files {
            let parsed = check(&f, k, lib.game).map_err(ViewError::File)?;
            lib.insert(f, parsed);
        }
        lib.relist();
        Ok(lib)
    }

    /// Adds an uploaded file: its kind from its extension, parsed before it is kept.
    pub(crate) fn upload(&mut self, file: NamedFile) -> Result<FileKind, String> {
        let kind = FileKind::from_name(&file.name).ok_or_else(|| {
            format!(
                "{}: not a .pak, .anim, .cinf, .cmdl or .cskr file",
                file.name
            )
        })?;
        let parsed = check(&file, kind, self.game).map_err(|e| e.to_string())?;
        self.insert(file, parsed);
        self.relist();
        Ok(kind)
    }

    fn insert(&mut self, file: NamedFile, parsed: Parsed) {
        match parsed {
            Parsed::Pak(pak) => self.set.add_pak(file.name, pak),
            Parsed::Loose(k, game) => {
                let stem = stem(&file.name);
                let id = self
                    .set
                    .add_file_as(k.fourcc(), file.name, file.bytes, game);
                let l = &mut self.loose;
                match k {
                    FileKind::Cinf => l.skeleton = Some((id, stem)),
                    FileKind::Cmdl => l.model = Some(id),
                    FileKind::Cskr => l.skin = Some(id),
                    FileKind::Anim => l.anims.push((id, stem)),
                    FileKind::Pak => {}
                }
            }
        }
    }

    /// Lists the characters again after a change.
    fn relist(&mut self) {
        let listed = list_characters(&self.set);
        self.failures = listed.failures.iter().map(|f| f.to_string()).collect();
        self.characters = listed.characters;
        if !self.loose.is_empty() {
            let mut names = FileNames::default();
            for c in &self.characters {
                names.next(&c.name);
            }
            let file_name = names.next(&self.loose.name());
            self.characters
                .push(Character::from_loose(&self.loose, file_name));
        }
        self.generation += 1;
        self.listing = None;
    }

    /// Every character with its animations (names, ids, version, duration, keyed frames,
    /// events), as the page lists them.
    pub(crate) fn characters_json(&mut self) -> Value {
        if let Some(v) = &self.listing {
            return v.clone();
        }
        let set = &self.set;
        let characters: Vec<Value> = self
            .characters
            .par_iter()
            .enumerate()
            .map(|(i, c)| character_json(set, i, c))
            .collect();
        let v = json!({
            "generation": self.generation,
            "characters": characters,
            "failures": self.failures,
        });
        self.listing = Some(v.clone());
        v
    }

    /// The GLB of one character playing one of its animations.
    pub(crate) fn glb(
        &self,
        character: usize,
        anim: u32,
        decode_mode: DecodeMode,
        root_motion: bool,
    ) -> Option<CharacterExport> {
        let c = self.characters.get(character)?;
        if !c.clips.iter().any(|k| k.anim == anim) {
            return None;
        }
        let options = CharacterExportOptions {
            decode_mode,
            in_place: !root_motion,
            only: Some(vec![anim]),
            ..CharacterExportOptions::default()
        };
        Some(export_character_glb(&self.set, c, &options))
    }

    /// The change counter.
    pub(crate) fn generation(&self) -> u64 {
        self.generation
    }
}

fn info_json(a: &AnimationInfo) -> Value {
    json!({
        "name": a.name,
        "id": a.id,
        "version": a.version,
        "duration": a.duration,
        "interval": a.interval,
        "looping": a.looping,
        "frames": a.frames,
        "evnt": a.evnt,
        "events": retro_anim::json::to_value(&a.events),
    })
}

fn character_json(set: &ResourceSet, index: usize, c: &Character) -> Value {
    let absent = |id: u32| id == 0 || id == u32::MAX;
    let has_model = !absent(c.model)
        && !absent(c.skin)
        && set.contains(kind::CMDL, c.model)
        && set.contains(kind::CSKR, c.skin);
    let animations: Vec<Value> = c
        .clips
        .iter()
        .map(|clip| {
            let (loaded, failures) = load_clips(set, c, DecodeMode::Engine, Some(&[clip.anim]));
            // The failures name the character; the list is already under it.
            let problems: Vec<String> = failures.iter().map(|f| error_chain(&f.error)).collect();
            match loaded.first() {
                Some(l) => {
                    let mut v = info_json(&AnimationInfo::of(l));
                    v["problems"] = json!(problems);
                    v
                }
                None => json!({
                    "name": clip.name,
                    "id": clip.anim,
                    "error": problems.join("; "),
                }),
            }
        })
        .collect();
    let note = if !set.contains(kind::CINF, c.skeleton) {
        Some(if c.archive.is_none() {
            "drop the skeleton (.cinf) these animations play on".to_string()
        } else {
            format!("CINF 0x{:08X} is in none of the archives", c.skeleton)
        })
    } else {
        None
    };
    json!({
        "index": index,
        "name": c.name,
        "file_name": c.file_name,
        "archive": c.archive,
        "skeleton": c.skeleton,
        "model": c.model,
        "skin": c.skin,
        "mesh": if has_model { "model" } else { "bones" },
        "note": note,
        "ancs_animations": c.animations.iter().map(|a| json!({
            "name": String::from_utf8_lossy(&a.name),
            "anim_ids": a.anim_ids(),
            "kind": a.kind.map(|k| k.name()),
        })).collect::<Vec<_>>(),
        "animations": animations,
    })
}
