//! Characters of game archives as glTF: resources looked up across several PAKs (each read
//! with its archive's game, so MP1 and MP2 archives mix), every character of every ANCS with
//! its animations named after the ANCS, and one GLB per character (skeleton, the character's
//! CMDL skinned by its CSKR or the bone mesh, its animations, their events in the extras: MP1's
//! EVNT resources, MP2's event sets embedded in the ANCS).
//!
//! This is what `retroanim extract` and `retroanim view` share: [`list_characters`] finds the
//! characters, [`export_character_glb`] builds one GLB, [`extract_characters`] builds them all
//! in parallel and [`ExtractReport::index_json`] renders the `index.json` of `extract`.
//!
//! A character whose model or skin is in none of the archives (or has id 0 / FFFFFFFF) gets the
//! bone-shaped mesh. One whose model or skin is broken, or does not fit its skeleton, gets the
//! bone mesh too and the problem is listed as a [`Failure`]. A broken animation leaves that
//! animation out; a broken skeleton means no GLB.
//!
//! ```
//! use retro_anim::pak::Pak;
//! use retro_anim_gltf::characters::{
//!     export_character_glb, list_characters, CharacterExportOptions, ResourceSet,
//! };
//! let bytes = include_bytes!("../../../../tests-data/vectors-character/characters.pak");
//! let pak = Pak::parse(bytes, retro_anim::Game::Mp1)?;
//! let set = ResourceSet::from_paks(vec![("characters.pak".into(), pak)]);
//! let characters = list_characters(&set);
//! assert_eq!(characters.characters[0].name, "Humanoid");
//! let export = export_character_glb(&set, &characters.characters[0], &CharacterExportOptions::default());
//! assert_eq!(&export.glb.as_ref().map_err(|e| e.to_string())?[..4], b"glTF");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::names::UniqueStems;
use retro_anim::ancs::{Ancs, CharacterIndex, IndexedAnimation};
use retro_anim::evnt::Evnt;

mod clips;
mod error;
mod extract;
mod glb;
mod resources;

pub use clips::{event_markers, load_clips, AnimationInfo, ClipEvents, EventMarker, LoadedClip};
pub use error::{error_chain, CharacterError, Failure};
pub use extract::{extract_characters, ExtractReport, ExtractedCharacter};
pub use glb::{export_character_glb, CharacterExport, CharacterExportOptions, MeshKind};
pub use resources::ResourceSet;

/// Any error a caller hands in (a sink that writes files, an archive it could not read).
pub type BoxError = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Where [`extract_characters`] hands each GLB: the character and the bytes.
pub type GlbSink<'a> = dyn Fn(&Character, &[u8]) -> Result<(), BoxError> + Sync + 'a;

/// The resource types this module looks up.
pub mod kind {
    use retro_anim::pak::FourCC;
    /// Animation.
    pub const ANIM: FourCC = FourCC(*b"ANIM");
    /// Skeleton.
    pub const CINF: FourCC = FourCC(*b"CINF");
    /// Model.
    pub const CMDL: FourCC = FourCC(*b"CMDL");
    /// Skin rules.
    pub const CSKR: FourCC = FourCC(*b"CSKR");
    /// Events.
    pub const EVNT: FourCC = FourCC(*b"EVNT");
    /// Character set.
    pub const ANCS: FourCC = FourCC(*b"ANCS");
}

/// One distinct ANIM of a character, with the glTF animation name it gets.
#[derive(Debug, Clone, PartialEq)]
pub struct Clip {
    /// The animation's name: the ANCS animation that plays it alone, else `SET_i` for the
    /// i-th ANIM of a blend or random set.
    pub name: String,
    /// ANIM id.
    pub anim: u32,
    /// EVNT id from the ANCS animation-resource table (when it lists the ANIM; MP1).
    pub evnt: Option<u32>,
    /// MP2: the event set the ANCS stores for the meta-animation the name comes from (MP2 has
    /// no EVNT files), as an EVNT; None in MP1 and without an event set.
    pub event_set: Option<EventSet>,
}

/// The events an MP2 ANCS embeds for one meta-animation ([`Ancs::events_for_meta`]).
#[derive(Debug, Clone, PartialEq)]
pub struct EventSet {
    /// The ANCS id.
    pub ancs: u32,
    /// The meta-animation's index in its animation set.
    pub meta_index: u32,
    /// The events, in EVNT form.
    pub evnt: Evnt,
}

impl EventSet {
    /// How exports name the events' source: `ANCS_ID.ANCS#event_set_N`.
    pub fn source(&self) -> String {
        format!("{:08X}.ANCS#event_set_{}", self.ancs, self.meta_index)
    }
}

/// One character: its resources and its animations.
#[derive(Debug, Clone, PartialEq)]
pub struct Character {
    /// The name (ANCS character name, or what the caller chose for loose files).
    pub name: String,
    /// A file name unique among the set's characters: the name with characters other than
    /// letters, digits, `-` and `_` replaced by `_`, numbered when repeated, `.glb`.
    pub file_name: String,
    /// CINF id.
    pub skeleton: u32,
    /// CMDL id (0 or FFFFFFFF: none).
    pub model: u32,
    /// CSKR id (0 or FFFFFFFF: none).
    pub skin: u32,
    /// The ANCS animations as the ANCS resolves them (empty for loose files).
    pub animations: Vec<IndexedAnimation>,
    /// The distinct ANIMs, each once, in the order they are exported.
    pub clips: Vec<Clip>,
    /// The label of the archive whose ANCS lists it (none for loose files).
    pub archive: Option<String>,
    /// Whether the engine applies the clips' scale channels (MP2's ANCS flag; `true` for loose
    /// files, where nothing says otherwise). When `false` the export leaves them out, with a
    /// warning, so the GLB moves as the game shows the character.
    pub animated_scale: bool,
}

impl Character {
    /// A character of an ANCS, its distinct ANIMs named after its animations: first the ones
    /// an animation plays alone (a Play), then those only a blend or random set uses, named
    /// after the set with their position in it.
    pub fn from_index(c: &CharacterIndex, file_name: String) -> Self {
        Character::from_index_with_events(c, file_name, &|_| None)
    }

    /// [`Character::from_index`] with each clip's MP2 event set: `events(meta_index)` gives
    /// the set of the meta-animation the clip's name comes from.
    pub fn from_index_with_events(
        c: &CharacterIndex,
        file_name: String,
        events: &dyn Fn(u32) -> Option<EventSet>,
    ) -> Self {
        let mut clips: Vec<Clip> = Vec::new();
        for single in [true, false] {
            for a in &c.animations {
                if (a.anims.len() == 1) != single {
                    continue;
                }
                let an = String::from_utf8_lossy(&a.name);
                for (i, r) in a.anims.iter().enumerate() {
                    if !clips.iter().any(|k| k.anim == r.anim) {
                        let name = if single {
                            an.to_string()
                        } else {
                            format!("{an}_{i}")
                        };
                        clips.push(Clip {
                            name,
                            anim: r.anim,
                            evnt: r.evnt,
                            event_set: a.meta_index.and_then(events),
                        });
                    }
                }
            }
        }
        Character {
            name: String::from_utf8_lossy(&c.name).into_owned(),
            file_name,
            skeleton: c.cinf,
            model: c.cmdl,
            skin: c.cskr,
            animations: c.animations.clone(),
            clips,
            archive: None,
            animated_scale: c.animated_scale.unwrap_or(true),
        }
    }
}

/// Files that are in no archive, played as one character: the ids [`ResourceSet::add_file`]
/// gave them, with the names their clips and the character take.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LooseFiles {
    /// The CINF's id and the character's name (its file's stem, say).
    pub skeleton: Option<(u32, String)>,
    /// The CMDL's id.
    pub model: Option<u32>,
    /// The CSKR's id.
    pub skin: Option<u32>,
    /// Each ANIM's id and clip name, in the order they are exported.
    pub anims: Vec<(u32, String)>,
}

impl LooseFiles {
    /// Whether no file is there.
    pub fn is_empty(&self) -> bool {
        self.skeleton.is_none()
            && self.model.is_none()
            && self.skin.is_none()
            && self.anims.is_empty()
    }

    /// The character's name: the skeleton's, or `"loose files"` without one.
    pub fn name(&self) -> String {
        self.skeleton
            .as_ref()
            .map_or_else(|| "loose files".to_string(), |(_, s)| s.clone())
    }
}

impl Character {
    /// The loose files as one character, named [`LooseFiles::name`] (without a skeleton its
    /// export fails, naming the missing CINF). Nothing says whether the engine applies scale
    /// channels, so they are kept.
    pub fn from_loose(files: &LooseFiles, file_name: String) -> Self {
        Character {
            name: files.name(),
            file_name,
            skeleton: files.skeleton.as_ref().map_or(0, |(id, _)| *id),
            model: files.model.unwrap_or(0),
            skin: files.skin.unwrap_or(0),
            animations: Vec::new(),
            clips: files
                .anims
                .iter()
                .map(|(id, name)| Clip {
                    name: name.clone(),
                    anim: *id,
                    evnt: None,
                    event_set: None,
                })
                .collect(),
            archive: None,
            animated_scale: true,
        }
    }
}

/// The characters of a [`ResourceSet`] and the ANCS resources that could not be read.
#[derive(Debug, Default)]
pub struct CharacterSet {
    /// Every character of every ANCS, archive by archive, in file order.
    pub characters: Vec<Character>,
    /// ANCS resources that could not be read (their characters are missing above).
    pub failures: Vec<Failure>,
}

/// Gives each character its own GLB file name (`Name.glb`, then `Name_2.glb`, ...; see
/// [`UniqueStems`]).
#[derive(Debug, Default)]
pub struct FileNames(UniqueStems);

impl FileNames {
    /// The next file name for a character called `name`.
    pub fn next(&mut self, name: &str) -> String {
        format!("{}.glb", self.0.next(name, "character"))
    }
}

/// Every character of every ANCS in the set, archive by archive, each with a unique GLB name.
pub fn list_characters(set: &ResourceSet) -> CharacterSet {
    let mut out = CharacterSet::default();
    let mut names = FileNames::default();
    for (label, pak) in set.paks() {
        for (ri, e) in pak.resources().iter().enumerate() {
            if e.kind != kind::ANCS {
                continue;
            }
            let ancs = pak
                .resource_data(ri)
                .and_then(|b| Ancs::parse(&b, pak.game()))
                .map_err(|source| CharacterError::Ancs {
                    archive: label.clone(),
                    id: e.id,
                    source,
                });
            match ancs {
                Ok(a) => out.characters.extend(a.character_index().iter().map(|c| {
                    let file = names.next(&String::from_utf8_lossy(&c.name));
                    let events = |meta_index| {
                        a.events_for_meta(meta_index).map(|evnt| EventSet {
                            ancs: e.id,
                            meta_index,
                            evnt,
                        })
                    };
                    Character {
                        archive: Some(label.clone()),
                        ..Character::from_index_with_events(c, file, &events)
                    }
                })),
                Err(error) => out.failures.push(Failure {
                    character: None,
                    error,
                    bone_mesh_fallback: false,
                }),
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::FileNames;

    #[test]
    fn every_character_gets_its_own_file() {
        // A repeated name, a name that already ends in `_2`, names that differ in case only
        // and a name with nothing usable would have written over each other.
        let mut names = FileNames::default();
        let got: Vec<_> = ["Walk", "Walk", "Walk_2", "RUN", "run", "", "Émile"]
            .into_iter()
            .map(|n| names.next(n))
            .collect();
        assert_eq!(
            got,
            [
                "Walk.glb",
                "Walk_2.glb",
                "Walk_2_2.glb",
                "RUN.glb",
                "run_2.glb",
                "character.glb",
                "_mile.glb"
            ]
        );
    }
}
