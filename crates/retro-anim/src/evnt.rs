//! EVNT event files (spec §11): MP1 `CAnimPOIData`, the points of interest an animation fires
//! (loop points, user events, particle effects and, from version 2, sounds).
//!
//! ```
//! use retro_anim::evnt::Evnt;
//! let evnt = Evnt { version: 1, ..Evnt::default() };
//! let bytes = evnt.write();
//! assert_eq!(bytes.len(), 16); // version word and three empty sections: no sound section in v1
//! assert_eq!(Evnt::parse(&bytes)?, evnt);
//! # Ok::<(), retro_anim::Error>(())
//! ```

use crate::anim::CharAnimTime;
use crate::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};

#[cfg(feature = "json")]
mod json_form;
#[cfg(feature = "json")]
pub use json_form::Timeline;

/// Smallest [`PoiBase`]: two u16s, an empty name's NUL, the time, index, unique, weight,
/// character index and flags.
const BASE_MIN_SIZE: usize = 2 + 1 + 2 + 8 + 4 + 1 + 4 + 4 + 4;
const BOOL_MIN_SIZE: usize = BASE_MIN_SIZE + 1;
const INT32_MIN_SIZE: usize = BASE_MIN_SIZE + 4 + 1;
const PARTICLE_MIN_SIZE: usize = BASE_MIN_SIZE + 4 + 4 + 4 + 1 + 4 + 4;
const SOUND_MIN_SIZE: usize = BASE_MIN_SIZE + 4 + 4 + 4;

/// The fields every POI node starts with (`CPOINode`).
#[derive(Debug, Clone, PartialEq)]
pub struct PoiBase {
    /// u16, constructed as 1 by the engine.
    pub unknown: u16,
    /// The node's name (raw bytes, no NUL).
    pub name: Vec<u8>,
    /// 0 Loop, 1 EmptyBool, 2 EmptyInt32, 4 SoundInt32, 5 Particle, 6 UserEvent, 7 RandRate,
    /// 8 Sound.
    pub poi_type: u16,
    /// When the event fires.
    pub time: CharAnimTime,
    /// u32 index.
    pub index: u32,
    /// The "unique" / save-state flag byte.
    pub unique: u8,
    /// Weight.
    pub weight: f32,
    /// Character index (−1 = all).
    pub character_index: i32,
    /// Flags word.
    pub flags: u32,
}

impl Default for PoiBase {
    fn default() -> Self {
        PoiBase {
            unknown: 1,
            name: Vec::new(),
            poi_type: 0,
            time: CharAnimTime::from_seconds(0.0),
            index: 0,
            unique: 0,
            weight: 1.0,
            character_index: -1,
            flags: 0,
        }
    }
}

impl PoiBase {
    /// The name as text; bytes that are not UTF-8 become U+FFFD.
    pub fn name_str(&self) -> String {
        String::from_utf8_lossy(&self.name).into_owned()
    }

    fn read(r: &mut ByteReader<'_>) -> Result<Self> {
        Ok(PoiBase {
            unknown: r.u16("POI unknown")?,
            name: r.cstring("POI name")?,
            poi_type: r.u16("POI type")?,
            time: CharAnimTime::read(r, "POI time", "POI time type")?,
            index: r.u32("POI index")?,
            unique: r.u8("POI unique flag")?,
            weight: r.f32("POI weight")?,
            character_index: r.i32("POI character index")?,
            flags: r.u32("POI flags")?,
        })
    }

    fn write(&self, w: &mut ByteWriter) {
        w.u16(self.unknown);
        w.cstring(&self.name);
        w.u16(self.poi_type);
        self.time.write(w);
        w.u32(self.index);
        w.u8(self.unique);
        w.f32(self.weight);
        w.i32(self.character_index);
        w.u32(self.flags);
    }
}

/// A bool POI (loop events): the base and a value byte.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoolPoi {
    /// Common fields.
    pub base: PoiBase,
    /// u8 value.
    pub value: u8,
}

/// An int32 POI (user events).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Int32Poi {
    /// Common fields.
    pub base: PoiBase,
    /// s32 value (for UserEvent, the EUserEventType enum: 0 Projectile … 34 EffectOff).
    pub value: i32,
    /// Locator name (raw bytes, no NUL).
    pub locator: Vec<u8>,
}

/// A particle POI (effect events).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ParticlePoi {
    /// Common fields.
    pub base: PoiBase,
    /// Duration in frames.
    pub duration: u32,
    /// Particle asset type, for example `PART`.
    pub fourcc: [u8; 4],
    /// Particle asset id.
    pub id: u32,
    /// Bone or locator name (raw bytes, no NUL).
    pub locator: Vec<u8>,
    /// Scale.
    pub scale: f32,
    /// 0 Initial, 1 ContinuousEmitter, 2 ContinuousSystem.
    pub parent_mode: u32,
}

/// A sound POI (version 2 only).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SoundPoi {
    /// Common fields.
    pub base: PoiBase,
    /// Sound id (tools mask it to 16 bits; 0xFFFF = none).
    pub sound_id: u32,
    /// Falloff.
    pub falloff: f32,
    /// Maximum distance.
    pub max_distance: f32,
}

/// A parsed MP1 EVNT file: the raw layout, which writes back byte for byte.
#[derive(Debug, Clone, PartialEq)]
pub struct Evnt {
    /// Format version: 1 (no sound section) or 2.
    pub version: u32,
    /// Bool POIs.
    pub bool_pois: Vec<BoolPoi>,
    /// Int32 POIs.
    pub int32_pois: Vec<Int32Poi>,
    /// Particle POIs.
    pub particle_pois: Vec<ParticlePoi>,
    /// Sound POIs; only stored when `version >= 2` ([`Evnt::write`] ignores them otherwise).
    pub sound_pois: Vec<SoundPoi>,
    /// Bytes after the last section (normally 0xFF PAK padding), kept verbatim.
    pub trailing: Vec<u8>,
}

impl Default for Evnt {
    fn default() -> Self {
        Evnt {
            version: 2,
            bool_pois: Vec::new(),
            int32_pois: Vec::new(),
            particle_pois: Vec::new(),
            sound_pois: Vec::new(),
            trailing: Vec::new(),
        }
    }
}

impl Evnt {
    /// Whether this version stores a sound section.
    pub fn has_sounds(&self) -> bool {
        self.version >= 2
    }

    /// Parses a whole EVNT file. Versions other than 1 and 2 give [`Error::UnknownVersion`].
    pub fn parse(data: &[u8]) -> Result<Self> {
        let mut r = ByteReader::new(data);
        let version = r.u32("EVNT version")?;
        if !(1..=2).contains(&version) {
            return Err(Error::UnknownVersion {
                format: "EVNT",
                offset: 0,
                found: version,
            });
        }
        let bool_pois = r.list("bool POI count", BOOL_MIN_SIZE, |r| {
            Ok(BoolPoi {
                base: PoiBase::read(r)?,
                value: r.u8("bool POI value")?,
            })
        })?;
        let int32_pois = r.list("int32 POI count", INT32_MIN_SIZE, |r| {
            Ok(Int32Poi {
                base: PoiBase::read(r)?,
                value: r.i32("int32 POI value")?,
                locator: r.cstring("int32 POI locator")?,
            })
        })?;
        let particle_pois = r.list("particle POI count", PARTICLE_MIN_SIZE, |r| {
            let base = PoiBase::read(r)?;
            let duration = r.u32("particle POI duration")?;
            let mut fourcc = [0u8; 4];
            fourcc.copy_from_slice(r.take(4, "particle POI type")?);
            Ok(ParticlePoi {
                base,
                duration,
                fourcc,
                id: r.u32("particle POI id")?,
                locator: r.cstring("particle POI locator")?,
                scale: r.f32("particle POI scale")?,
                parent_mode: r.u32("particle POI parent mode")?,
            })
        })?;
        // Version 1 files end after the particles: no count word at all.
        let sound_pois = if version >= 2 {
            r.list("sound POI count", SOUND_MIN_SIZE, |r| {
                Ok(SoundPoi {
                    base: PoiBase::read(r)?,
                    sound_id: r.u32("sound POI id")?,
                    falloff: r.f32("sound POI falloff")?,
                    max_distance: r.f32("sound POI max distance")?,
                })
            })?
        } else {
            Vec::new()
        };
        let trailing = r.rest().to_vec();
        Ok(Evnt {
            version,
            bool_pois,
            int32_pois,
            particle_pois,
            sound_pois,
            trailing,
        })
    }

    /// Writes the file back, reproducing the parsed bytes exactly. The sound section is written
    /// only when `version >= 2`.
    pub fn write(&self) -> Vec<u8> {
        let mut w = ByteWriter::new();
        w.u32(self.version);
        w.u32(self.bool_pois.len() as u32);
        for p in &self.bool_pois {
            p.base.write(&mut w);
            w.u8(p.value);
        }
        w.u32(self.int32_pois.len() as u32);
        for p in &self.int32_pois {
            p.base.write(&mut w);
            w.i32(p.value);
            w.cstring(&p.locator);
        }
        w.u32(self.particle_pois.len() as u32);
        for p in &self.particle_pois {
            p.base.write(&mut w);
            w.u32(p.duration);
            w.bytes(&p.fourcc);
            w.u32(p.id);
            w.cstring(&p.locator);
            w.f32(p.scale);
            w.u32(p.parent_mode);
        }
        if self.has_sounds() {
            w.u32(self.sound_pois.len() as u32);
            for p in &self.sound_pois {
                p.base.write(&mut w);
                w.u32(p.sound_id);
                w.f32(p.falloff);
                w.f32(p.max_distance);
            }
        }
        w.bytes(&self.trailing);
        w.into_vec()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base(name: &[u8], poi_type: u16, seconds: f32) -> PoiBase {
        PoiBase {
            name: name.to_vec(),
            poi_type,
            time: CharAnimTime::from_seconds(seconds),
            ..PoiBase::default()
        }
    }

    fn sample(version: u32) -> Evnt {
        Evnt {
            version,
            bool_pois: vec![BoolPoi {
                base: base(b"loop", 0, 0.5),
                value: 1,
            }],
            int32_pois: vec![Int32Poi {
                base: base(b"", 6, 0.25),
                value: -7,
                locator: b"hand".to_vec(),
            }],
            particle_pois: vec![ParticlePoi {
                base: base(b"dust", 5, 1.0),
                duration: 30,
                fourcc: *b"PART",
                id: 0xDEAD_BEEF,
                locator: Vec::new(),
                scale: 2.0,
                parent_mode: 1,
            }],
            sound_pois: if version >= 2 {
                vec![SoundPoi {
                    base: base(b"step", 8, 0.75),
                    sound_id: 0x1234,
                    falloff: 0.5,
                    max_distance: 40.0,
                }]
            } else {
                Vec::new()
            },
            trailing: vec![0xFF; 5],
        }
    }

    #[test]
    fn exact_layout_of_one_bool_poi() {
        let e = Evnt {
            version: 1,
            bool_pois: vec![BoolPoi {
                base: base(b"ab", 0, 0.0),
                value: 9,
            }],
            ..Evnt::default()
        };
        let mut want = vec![0, 0, 0, 1, 0, 0, 0, 1];
        want.extend_from_slice(&[0, 1, b'a', b'b', 0, 0, 0]); // unknown, name, type
        want.extend_from_slice(&[0, 0, 0, 0, 0, 0, 0, 2]); // time 0.0, ZeroSteady
        want.extend_from_slice(&[0, 0, 0, 0, 0]); // index, unique
        want.extend_from_slice(&1.0f32.to_be_bytes());
        want.extend_from_slice(&[0xFF; 4]); // character index −1
        want.extend_from_slice(&[0, 0, 0, 0, 9]); // flags, value
        want.extend_from_slice(&[0; 8]); // int32 and particle counts; v1: no sound count
        assert_eq!(e.write(), want);
        assert_eq!(Evnt::parse(&want), Ok(e));
    }

    #[test]
    fn round_trips_both_versions() {
        for v in [1, 2] {
            let e = sample(v);
            let bytes = e.write();
            assert_eq!(Evnt::parse(&bytes), Ok(e));
            assert_eq!(Evnt::parse(&bytes).map(|e| e.write()), Ok(bytes));
        }
    }

    #[test]
    fn version_1_has_no_sound_section() {
        let v1 = sample(1).write();
        let mut v2 = sample(2);
        v2.sound_pois.clear();
        let v2 = v2.write();
        assert_eq!(v2.len(), v1.len() + 4);
        // A v1 file's trailing bytes are not read as a sound count.
        let e = Evnt::parse(&v1);
        assert_eq!(e.map(|e| e.trailing.len()), Ok(5));
    }

    #[test]
    fn unknown_versions_are_refused() {
        for v in [0u32, 3, 0xFFFF_FFFF] {
            let mut bytes = sample(2).write();
            bytes[..4].copy_from_slice(&v.to_be_bytes());
            assert_eq!(
                Evnt::parse(&bytes),
                Err(Error::UnknownVersion {
                    format: "EVNT",
                    offset: 0,
                    found: v
                })
            );
        }
    }

    #[test]
    fn every_truncation_fails() {
        for v in [1, 2] {
            let mut e = sample(v);
            e.trailing.clear();
            let bytes = e.write();
            for n in 0..bytes.len() {
                assert!(Evnt::parse(&bytes[..n]).is_err(), "v{v} length {n}");
            }
        }
    }

    #[test]
    fn huge_count_fails_before_allocating() {
        let mut bytes = vec![0, 0, 0, 2, 0xFF, 0xFF, 0xFF, 0xFF];
        bytes.extend_from_slice(&[0; 40]);
        assert!(matches!(
            Evnt::parse(&bytes),
            Err(Error::CountTooLarge {
                field: "bool POI count",
                offset: 4,
                ..
            })
        ));
    }

    #[cfg(feature = "json")]
    #[test]
    fn json_lists_every_field() {
        let j = sample(2).to_json();
        assert!(j.starts_with("{\n \"version\": 2,\n \"bool_pois\": [\n  {\n   \"unknown\": 1,\n"));
        assert!(j.contains("   \"time\": {\"seconds\": 0.5, \"type\": 0},\n"));
        assert!(j.contains("   \"fourcc\": \"PART\",\n"));
        assert!(j.contains("   \"id\": 3735928559,\n"));
        assert!(j.contains("   \"name\": \"\",\n"));
        assert!(j.contains("   \"max_distance\": 40.0\n  }\n ],\n"));
        assert!(j.ends_with(" \"trailing_ff\": 5\n}\n"));
        let j1 = Evnt {
            version: 1,
            ..Evnt::default()
        }
        .to_json();
        assert_eq!(
            j1,
            "{\n \"version\": 1,\n \"bool_pois\": [],\n \"int32_pois\": [],\n \"particle_pois\": [],\n \"trailing_ff\": 0\n}\n"
        );
    }
}
