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
//! let bytes = include_bytes!("../../../tests-data/vectors-character/characters.pak");
//! let pak = Pak::parse(bytes, retro_anim::Game::Mp1)?;
//! let set = ResourceSet::from_paks(vec![("characters.pak".into(), pak)]);
//! let characters = list_characters(&set);
//! assert_eq!(characters.characters[0].name, "Humanoid");
//! let export = export_character_glb(&set, &characters.characters[0], &CharacterExportOptions::default());
//! assert_eq!(&export.glb.as_ref().map_err(|e| e.to_string())?[..4], b"glTF");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::{
    export_character, skinned_mesh, AnimationSource, CharacterModel, EventSource, ExportError,
    ExportOptions, Sampling, UpAxis,
};
use rayon::prelude::*;
use retro_anim::ancs::{Ancs, CharacterIndex, IndexedAnimation};
use retro_anim::anim::CharAnimTime;
use retro_anim::cinf::Cinf;
use retro_anim::cmdl::Cmdl;
use retro_anim::cskr::Cskr;
use retro_anim::detect::Format;
use retro_anim::evnt::Evnt;
use retro_anim::json;
use retro_anim::pak::{FourCC, Pak};
use retro_anim::{Anim, Animation, DecodeMode, Game};
use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::fmt;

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

/// Where one resource's bytes are.
#[derive(Debug, Clone, Copy)]
enum Location {
    /// Archive index, resource index.
    Pak(usize, usize),
    /// Index into the loose files.
    Loose(usize),
}

/// A loose file added by [`ResourceSet::add_file`].
#[derive(Debug, Clone)]
struct LooseFile {
    name: String,
    bytes: Vec<u8>,
    game: Game,
}

/// Every resource of several archives (and loose files), by type and id; the first one added
/// under a (type, id) wins, as when a game searches its archives in order. Each resource is
/// parsed with its archive's game ([`Pak::game`]), so one set can hold both games' archives.
#[derive(Debug, Default)]
pub struct ResourceSet {
    paks: Vec<(String, Pak)>,
    loose: Vec<LooseFile>,
    index: HashMap<(FourCC, u32), Location>,
}

impl ResourceSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// The resources of these archives, each with the label its errors carry (its path).
    pub fn from_paks(paks: Vec<(String, Pak)>) -> Self {
        let mut set = Self::new();
        for (label, pak) in paks {
            set.add_pak(label, pak);
        }
        set
    }

    /// Adds an archive after the others (its resources lose to ones already in the set).
    pub fn add_pak(&mut self, label: String, pak: Pak) {
        let p = self.paks.len();
        for (r, e) in pak.resources().iter().enumerate() {
            self.index
                .entry((e.kind, e.id))
                .or_insert(Location::Pak(p, r));
        }
        self.paks.push((label, pak));
    }

    /// Adds one loose file (a resource that is in no archive) under a fresh id, which it
    /// returns; `name` is its file name, recorded in the exports. Its game is the one its bytes
    /// tell ([`retro_anim::detect::detect_game`]); [`ResourceSet::add_file_as`] names it.
    pub fn add_file(&mut self, kind: FourCC, name: String, bytes: Vec<u8>) -> u32 {
        let game = Format::from_fourcc(&kind.0)
            .map_or(Game::Mp1, |f| retro_anim::detect::detect_game(&bytes, f));
        self.add_file_as(kind, name, bytes, game)
    }

    /// [`ResourceSet::add_file`] for a file of `game`.
    pub fn add_file_as(&mut self, kind: FourCC, name: String, bytes: Vec<u8>, game: Game) -> u32 {
        // Ids counted down from just below FFFFFFFF (which means "none" in an ANCS).
        let mut id = u32::MAX - 1 - self.loose.len() as u32;
        while self.index.contains_key(&(kind, id)) {
            id = id.wrapping_sub(1);
        }
        self.index
            .insert((kind, id), Location::Loose(self.loose.len()));
        self.loose.push(LooseFile { name, bytes, game });
        id
    }

    /// The archives, in the order they were added, with their labels.
    pub fn paks(&self) -> &[(String, Pak)] {
        &self.paks
    }

    /// The game whose layout a resource is read with: its archive's, or the loose file's.
    pub fn game_of(&self, kind: FourCC, id: u32) -> Option<Game> {
        match self.index.get(&(kind, id))? {
            Location::Pak(p, _) => Some(self.paks[*p].1.game()),
            Location::Loose(i) => Some(self.loose[*i].game),
        }
    }

    /// Whether any archive (or loose file) holds this resource.
    pub fn contains(&self, kind: FourCC, id: u32) -> bool {
        self.index.contains_key(&(kind, id))
    }

    /// The resource's bytes (inflated when its archive compresses it).
    pub fn get(&self, kind: FourCC, id: u32) -> Result<Cow<'_, [u8]>, CharacterError> {
        match self.index.get(&(kind, id)) {
            None => Err(CharacterError::Missing { kind, id }),
            Some(Location::Loose(i)) => Ok(Cow::Borrowed(&self.loose[*i].bytes)),
            Some(Location::Pak(p, r)) => self.paks[*p]
                .1
                .resource_data(*r)
                .map_err(|source| CharacterError::Read { kind, id, source }),
        }
    }

    /// The file name exports record for a resource: `ID.TYPE` (`A1E00001.ANIM`) for one from
    /// an archive, the file's own name for a loose one.
    pub fn source_name(&self, kind: FourCC, id: u32) -> String {
        match self.index.get(&(kind, id)) {
            Some(Location::Loose(i)) => self.loose[*i].name.clone(),
            _ => format!("{id:08X}.{}", kind.as_str()),
        }
    }

    /// Parses a resource with `parse` for its game ([`ResourceSet::game_of`]), its errors
    /// named by type and id.
    fn parse<T>(
        &self,
        kind: FourCC,
        id: u32,
        parse: impl FnOnce(&[u8], Game) -> retro_anim::Result<T>,
    ) -> Result<T, CharacterError> {
        let bytes = self.get(kind, id)?;
        let game = self.game_of(kind, id).unwrap_or_default();
        parse(&bytes, game).map_err(|source| CharacterError::Parse { kind, id, source })
    }
}

/// Why one resource, animation or character could not be used. Each variant's message is its
/// own layer; [`std::error::Error::source`] gives the cause, and a [`Failure`] prints the
/// whole chain on one line.
#[derive(Debug)]
#[non_exhaustive]
pub enum CharacterError {
    /// The resource is in none of the archives.
    Missing {
        /// Its type.
        kind: FourCC,
        /// Its id.
        id: u32,
    },
    /// The archive's entry cannot be read (its block or zlib stream is broken).
    Read {
        /// Its type.
        kind: FourCC,
        /// Its id.
        id: u32,
        /// The archive reader's error.
        source: retro_anim::Error,
    },
    /// The resource's bytes do not parse (or an ANIM does not decode).
    Parse {
        /// Its type.
        kind: FourCC,
        /// Its id.
        id: u32,
        /// The reader's error, naming the field and offset.
        source: retro_anim::Error,
    },
    /// The EVNT an animation names cannot be had (events are named once more, after the
    /// animation's reference to them).
    Events {
        /// The EVNT id.
        id: u32,
        /// Why: [`CharacterError::Missing`] or [`CharacterError::Read`].
        source: Box<CharacterError>,
    },
    /// An ANCS of an archive cannot be read or parsed.
    Ancs {
        /// The archive's label.
        archive: String,
        /// The ANCS id.
        id: u32,
        /// The reader's error.
        source: retro_anim::Error,
    },
    /// The character's model and skin do not fit its skeleton (or the model's geometry cannot
    /// be decoded).
    Skin {
        /// CMDL id.
        model: u32,
        /// CSKR id.
        skin: u32,
        /// CINF id.
        skeleton: u32,
        /// The exporter's error.
        source: ExportError,
    },
    /// The glTF document cannot be built.
    Export(ExportError),
    /// The caller's sink (writing the GLB) failed; shows the sink's error as it is.
    Write(BoxError),
    /// Any other error a caller adds to a report (an archive it could not read); shows it as
    /// it is.
    Other(BoxError),
}

impl fmt::Display for CharacterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CharacterError::Missing { kind, id } => {
                write!(f, "{} 0x{id:08X} is in none of the archives", kind.as_str())
            }
            CharacterError::Read { kind, id, .. } | CharacterError::Parse { kind, id, .. } => {
                write!(f, "{} 0x{id:08X}", kind.as_str())
            }
            CharacterError::Events { id, .. } => write!(f, "EVNT 0x{id:08X}"),
            CharacterError::Ancs { archive, id, .. } => write!(f, "{archive}: ANCS 0x{id:08X}"),
            CharacterError::Skin {
                model,
                skin,
                skeleton,
                ..
            } => write!(
                f,
                "CMDL 0x{model:08X} + CSKR 0x{skin:08X} on CINF 0x{skeleton:08X}"
            ),
            CharacterError::Export(_) => write!(f, "glTF export"),
            CharacterError::Write(e) | CharacterError::Other(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for CharacterError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            CharacterError::Missing { .. } => None,
            CharacterError::Read { source, .. }
            | CharacterError::Parse { source, .. }
            | CharacterError::Ancs { source, .. } => Some(source),
            CharacterError::Events { source, .. } => Some(source.as_ref()),
            CharacterError::Skin { source, .. } => Some(source),
            CharacterError::Export(e) => Some(e),
            // Transparent: the caller's error is shown itself, so its cause comes next.
            CharacterError::Write(e) | CharacterError::Other(e) => e.source(),
        }
    }
}

/// An error and its causes on one line (the core's [`retro_anim::error::chain`]).
pub use retro_anim::error::chain as error_chain;

/// One problem of an export, as `extract` lists it: `CHARACTER: error chain`, with `; exported
/// with the bone mesh` when a broken model was replaced.
#[derive(Debug)]
pub struct Failure {
    /// The character's name (none for problems outside any character).
    pub character: Option<String>,
    /// What went wrong.
    pub error: CharacterError,
    /// The character's model was broken and the bone mesh was exported instead.
    pub bone_mesh_fallback: bool,
}

impl Failure {
    fn of(character: &str, error: CharacterError) -> Self {
        Failure {
            character: Some(character.to_string()),
            error,
            bone_mesh_fallback: false,
        }
    }

    /// A problem found outside this module (an archive the caller could not read).
    pub fn other(error: BoxError) -> Self {
        Failure {
            character: None,
            error: CharacterError::Other(error),
            bone_mesh_fallback: false,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(c) = &self.character {
            write!(f, "{c}: ")?;
        }
        f.write_str(&error_chain(&self.error))?;
        if self.bone_mesh_fallback {
            f.write_str("; exported with the bone mesh")?;
        }
        Ok(())
    }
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

/// The characters of a [`ResourceSet`] and the ANCS resources that could not be read.
#[derive(Debug, Default)]
pub struct CharacterSet {
    /// Every character of every ANCS, archive by archive, in file order.
    pub characters: Vec<Character>,
    /// ANCS resources that could not be read (their characters are missing above).
    pub failures: Vec<Failure>,
}

/// `s` made safe as a file name: letters, digits, `-` and `_` kept, anything else `_`.
fn safe_name(s: &str) -> String {
    let t: String = s
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if t.is_empty() {
        "character".into()
    } else {
        t
    }
}

/// Gives each name its unique GLB file name (`Name.glb`, then `Name_2.glb`, ...).
#[derive(Debug, Default)]
pub struct FileNames(HashMap<String, u32>);

impl FileNames {
    /// The next file name for a character called `name`.
    pub fn next(&mut self, name: &str) -> String {
        let base = safe_name(name);
        let n = self.0.entry(base.clone()).or_insert(0);
        *n += 1;
        if *n == 1 {
            format!("{base}.glb")
        } else {
            format!("{base}_{n}.glb")
        }
    }
}

/// Every character of every ANCS in the set, archive by archive, each with a unique GLB name.
pub fn list_characters(set: &ResourceSet) -> CharacterSet {
    let mut out = CharacterSet::default();
    let mut names = FileNames::default();
    for (label, pak) in &set.paks {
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

/// One EVNT event, for a timeline. Its JSON form is the POI object of `dump`'s EVNT form
/// reduced to `kind`, `name`, `poi_type` and `time` (`{"seconds", "type"}`).
#[derive(Debug, Clone, PartialEq)]
pub struct EventMarker {
    /// When it fires, in seconds.
    pub time: f32,
    /// The time's type word (`CharAnimTime::kind`).
    pub time_type: u32,
    /// `"bool"`, `"int32"`, `"particle"` or `"sound"`.
    pub kind: &'static str,
    /// The node's name.
    pub name: String,
    /// The stored POI type (0 Loop, 1 EmptyBool, 2 EmptyInt32, 4 SoundInt32, 5 Particle,
    /// 6 UserEvent, 7 RandRate, 8 Sound).
    pub poi_type: u16,
}

impl serde::Serialize for EventMarker {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        #[derive(serde::Serialize)]
        struct View<'a> {
            kind: &'a str,
            name: &'a str,
            poi_type: u16,
            time: json::Inline<CharAnimTime>,
        }
        View {
            kind: self.kind,
            name: &self.name,
            poi_type: self.poi_type,
            time: json::Inline(CharAnimTime {
                seconds: self.time,
                kind: self.time_type,
            }),
        }
        .serialize(s)
    }
}

/// Every event of an EVNT in time order.
pub fn event_markers(evnt: &Evnt) -> Vec<EventMarker> {
    let mark = |b: &retro_anim::evnt::PoiBase, kind| EventMarker {
        time: b.time.seconds,
        time_type: b.time.kind,
        kind,
        name: b.name_str(),
        poi_type: b.poi_type,
    };
    let mut all: Vec<EventMarker> = evnt
        .bool_pois
        .iter()
        .map(|p| mark(&p.base, "bool"))
        .chain(evnt.int32_pois.iter().map(|p| mark(&p.base, "int32")))
        .chain(evnt.particle_pois.iter().map(|p| mark(&p.base, "particle")))
        .collect();
    if evnt.has_sounds() {
        all.extend(evnt.sound_pois.iter().map(|p| mark(&p.base, "sound")));
    }
    all.sort_by(|a, b| a.time.total_cmp(&b.time));
    all
}

/// One decoded clip of a character with its events.
#[derive(Debug, Clone)]
pub struct LoadedClip {
    /// The clip.
    pub clip: Clip,
    /// The ANIM's format version (0 or 2).
    pub version: u32,
    /// The decoded keys.
    pub animation: Animation,
    /// Its events, when it has any and they could be read.
    pub events: Option<ClipEvents>,
}

/// A clip's events: an MP1 EVNT resource, or an MP2 ANCS event set.
#[derive(Debug, Clone, PartialEq)]
pub struct ClipEvents {
    /// The EVNT id (MP1); None for an MP2 event set.
    pub evnt_id: Option<u32>,
    /// The file name the exports record (`ID.EVNT`, `ID.ANCS#event_set_N`).
    pub source: String,
    /// The events.
    pub evnt: Evnt,
}

impl LoadedClip {
    /// The EVNT id: the ANCS table's when it gives one (not 0), else the ANIM's own.
    fn evnt_id(clip: &Clip, animation: &Animation) -> Option<u32> {
        clip.evnt
            .filter(|&e| e != 0)
            .or(Some(animation.evnt_id).filter(|&e| e != 0))
    }
}

/// Reads and decodes a character's clips. A clip whose ANIM fails is left out with a failure;
/// one whose EVNT fails keeps its keys without events, with a failure. Failures in clip order.
pub fn load_clips(
    set: &ResourceSet,
    character: &Character,
    decode_mode: DecodeMode,
    only: Option<&[u32]>,
) -> (Vec<LoadedClip>, Vec<Failure>) {
    let mut clips = Vec::new();
    let mut failures = Vec::new();
    for clip in &character.clips {
        if only.is_some_and(|o| !o.contains(&clip.anim)) {
            continue;
        }
        let decoded = set.parse(kind::ANIM, clip.anim, |b, game| {
            let a = Anim::parse(b, game)?;
            Ok((a.version(), a.decode(decode_mode)?))
        });
        let (version, animation) = match decoded {
            Ok(d) => d,
            Err(e) => {
                failures.push(Failure::of(&character.name, e));
                continue;
            }
        };
        let embedded = clip.event_set.as_ref().map(|e| ClipEvents {
            evnt_id: None,
            source: e.source(),
            evnt: e.evnt.clone(),
        });
        let events = embedded.or_else(|| {
            let id = LoadedClip::evnt_id(clip, &animation)?;
            match set.parse(kind::EVNT, id, |b, _| Evnt::parse(b)) {
                Ok(evnt) => Some(ClipEvents {
                    evnt_id: Some(id),
                    source: set.source_name(kind::EVNT, id),
                    evnt,
                }),
                Err(e) => {
                    let e = match e {
                        CharacterError::Parse { .. } => e,
                        other => CharacterError::Events {
                            id,
                            source: Box::new(other),
                        },
                    };
                    failures.push(Failure::of(&character.name, e));
                    None
                }
            }
        });
        clips.push(LoadedClip {
            clip: clip.clone(),
            version,
            animation,
            events,
        });
    }
    (clips, failures)
}

/// What one clip is, for a list or a timeline.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimationInfo {
    /// The clip's name.
    pub name: String,
    /// ANIM id.
    pub id: u32,
    /// Format version (0 or 2).
    pub version: u32,
    /// Seconds.
    pub duration: f32,
    /// Seconds between frame slots.
    pub interval: f32,
    /// The looping flag (version 2 only).
    pub looping: Option<bool>,
    /// The frame index of each key.
    pub frames: Vec<u32>,
    /// The EVNT id when it has events.
    pub evnt: Option<u32>,
    /// Its events in time order.
    pub events: Vec<EventMarker>,
}

impl AnimationInfo {
    /// The summary of a loaded clip.
    pub fn of(c: &LoadedClip) -> Self {
        AnimationInfo {
            name: c.clip.name.clone(),
            id: c.clip.anim,
            version: c.version,
            duration: c.animation.duration,
            interval: c.animation.interval,
            looping: c.animation.looping,
            frames: c.animation.frames.clone(),
            evnt: c.events.as_ref().and_then(|e| e.evnt_id),
            events: c
                .events
                .as_ref()
                .map(|e| event_markers(&e.evnt))
                .unwrap_or_default(),
        }
    }
}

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
