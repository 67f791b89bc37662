//! The JSON form of an [`Evnt`] and its timeline: the `json` feature.

use super::{BoolPoi, Evnt, Int32Poi, ParticlePoi, PoiBase, SoundPoi};
use crate::anim::CharAnimTime;
use crate::json::{self, Inline};
use serde::Serialize;
use std::borrow::Cow;

impl Evnt {
    /// A readable JSON form with every field: 1-space indentation, names as strings, times as
    /// `{"seconds": s, "type": t}`, `trailing_ff` = the number of trailing bytes. Version 1 has
    /// no `sound_pois` key, as it has no sound section.
    ///
    /// Needs the `json` feature (on by default).
    pub fn to_json(&self) -> String {
        json::to_string(&EvntJson {
            version: self.version,
            bool_pois: self.bool_pois.iter().map(BoolJson::new).collect(),
            int32_pois: self.int32_pois.iter().map(Int32Json::new).collect(),
            particle_pois: self.particle_pois.iter().map(ParticleJson::new).collect(),
            sound_pois: self
                .has_sounds()
                .then(|| self.sound_pois.iter().map(SoundJson::new).collect()),
            trailing_ff: self.trailing.len(),
        })
    }

    /// Every event in the order it fires (stable by time: bool, int32, particle, then sound
    /// nodes at equal times), for a timeline. Its JSON form (any serde serializer; the crate's
    /// [`json::fragment`] keeps the float spelling) is a list of the POI objects of
    /// [`Evnt::to_json`], each with a `"kind"` member first: `"bool"`, `"int32"`,
    /// `"particle"` or `"sound"`.
    ///
    /// Needs the `json` feature (on by default).
    pub fn timeline(&self) -> Timeline<'_> {
        let mut events: Vec<TimelineEvent<'_>> = self
            .bool_pois
            .iter()
            .map(|p| TimelineEvent::Bool(BoolJson::new(p)))
            .chain(
                self.int32_pois
                    .iter()
                    .map(|p| TimelineEvent::Int32(Int32Json::new(p))),
            )
            .chain(
                self.particle_pois
                    .iter()
                    .map(|p| TimelineEvent::Particle(ParticleJson::new(p))),
            )
            .collect();
        if self.has_sounds() {
            events.extend(
                self.sound_pois
                    .iter()
                    .map(|p| TimelineEvent::Sound(SoundJson::new(p))),
            );
        }
        events.sort_by(|a, b| a.seconds().total_cmp(&b.seconds()));
        Timeline(events)
    }
}

/// [`Evnt::timeline`]: the events in the order they fire, serializable.
///
/// Needs the `json` feature (on by default).
#[derive(Serialize)]
pub struct Timeline<'a>(Vec<TimelineEvent<'a>>);

impl Timeline<'_> {
    /// Number of events.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

/// One event of a [`Timeline`]: its POI's JSON object tagged with its kind.
#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum TimelineEvent<'a> {
    Bool(BoolJson<'a>),
    Int32(Int32Json<'a>),
    Particle(ParticleJson<'a>),
    Sound(SoundJson<'a>),
}

impl TimelineEvent<'_> {
    fn seconds(&self) -> f32 {
        match self {
            TimelineEvent::Bool(p) => p.base.time.0.seconds,
            TimelineEvent::Int32(p) => p.base.time.0.seconds,
            TimelineEvent::Particle(p) => p.base.time.0.seconds,
            TimelineEvent::Sound(p) => p.base.time.0.seconds,
        }
    }
}

/// The JSON form of an [`Evnt`] (borrowed).
#[derive(Serialize)]
struct EvntJson<'a> {
    version: u32,
    bool_pois: Vec<BoolJson<'a>>,
    int32_pois: Vec<Int32Json<'a>>,
    particle_pois: Vec<ParticleJson<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sound_pois: Option<Vec<SoundJson<'a>>>,
    trailing_ff: usize,
}

/// The members every POI starts with.
#[derive(Serialize)]
struct PoiJson<'a> {
    unknown: u16,
    name: Cow<'a, str>,
    poi_type: u16,
    time: Inline<CharAnimTime>,
    index: u32,
    unique: u8,
    weight: f32,
    character_index: i32,
    flags: u32,
}

impl<'a> PoiJson<'a> {
    fn new(b: &'a PoiBase) -> Self {
        PoiJson {
            unknown: b.unknown,
            name: String::from_utf8_lossy(&b.name),
            poi_type: b.poi_type,
            time: Inline(b.time),
            index: b.index,
            unique: b.unique,
            weight: b.weight,
            character_index: b.character_index,
            flags: b.flags,
        }
    }
}

#[derive(Serialize)]
struct BoolJson<'a> {
    #[serde(flatten)]
    base: PoiJson<'a>,
    value: u8,
}

impl<'a> BoolJson<'a> {
    fn new(p: &'a BoolPoi) -> Self {
        BoolJson {
            base: PoiJson::new(&p.base),
            value: p.value,
        }
    }
}

#[derive(Serialize)]
struct Int32Json<'a> {
    #[serde(flatten)]
    base: PoiJson<'a>,
    value: i32,
    locator: Cow<'a, str>,
}

impl<'a> Int32Json<'a> {
    fn new(p: &'a Int32Poi) -> Self {
        Int32Json {
            base: PoiJson::new(&p.base),
            value: p.value,
            locator: String::from_utf8_lossy(&p.locator),
        }
    }
}

#[derive(Serialize)]
struct ParticleJson<'a> {
    #[serde(flatten)]
    base: PoiJson<'a>,
    duration: u32,
    fourcc: Cow<'a, str>,
    id: u32,
    locator: Cow<'a, str>,
    scale: f32,
    parent_mode: u32,
}

impl<'a> ParticleJson<'a> {
    fn new(p: &'a ParticlePoi) -> Self {
        ParticleJson {
            base: PoiJson::new(&p.base),
            duration: p.duration,
            fourcc: String::from_utf8_lossy(&p.fourcc),
            id: p.id,
            locator: String::from_utf8_lossy(&p.locator),
            scale: p.scale,
            parent_mode: p.parent_mode,
        }
    }
}

#[derive(Serialize)]
struct SoundJson<'a> {
    #[serde(flatten)]
    base: PoiJson<'a>,
    sound_id: u32,
    falloff: f32,
    max_distance: f32,
}

impl<'a> SoundJson<'a> {
    fn new(p: &'a SoundPoi) -> Self {
        SoundJson {
            base: PoiJson::new(&p.base),
            sound_id: p.sound_id,
            falloff: p.falloff,
            max_distance: p.max_distance,
        }
    }
}
