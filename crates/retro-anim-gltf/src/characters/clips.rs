//! A character's clips: decoding its ANIMs, attaching their events (MP1 EVNT resources, MP2
//! ANCS event sets) and describing them for a list or a timeline.

use super::{kind, Character, CharacterError, Clip, Failure, ResourceSet};
use retro_anim::anim::CharAnimTime;
use retro_anim::evnt::Evnt;
use retro_anim::json;
use retro_anim::{Anim, Animation, DecodeMode};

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
