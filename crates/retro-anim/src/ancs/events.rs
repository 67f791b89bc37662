//! MP2 event sets (§6.3): the animation events of Echoes, stored in the ANCS's animation set
//! (one per meta-animation) instead of in EVNT files. The body is MP1's EVNT body with MP2's
//! node differences: a name hash from node version 3, particle and sound nodes naming a bone by
//! segment id, and a sound tail from node version 2.

use super::*;
use crate::evnt::{BoolPoi, Evnt, Int32Poi, ParticlePoi, PoiBase, SoundPoi};

/// Smallest node base: version, empty name, type, time, index, unique, weight, character
/// index, flags.
const NODE_MIN_SIZE: usize = 2 + 1 + 2 + 8 + 4 + 1 + 4 + 4 + 4;
/// Smallest event set: version and three empty lists.
pub(crate) const EVENT_SET_MIN_SIZE: usize = 16;

/// The fields every event node starts with (DEC2 `CPOINode`).
#[derive(Debug, Clone, PartialEq)]
pub struct EventNode {
    /// The node's version (1–3 seen; from 3 a name hash follows the name).
    pub version: u16,
    /// The node's name (raw bytes, no NUL).
    pub name: Vec<u8>,
    /// The stored hash of the name (node version ≥ 3 only).
    pub name_hash: Option<u32>,
    /// The POI type (as MP1: 0 Loop, 1 EmptyBool, 2 EmptyInt32, 5 Particle, 6 UserEvent, 8 Sound…).
    pub poi_type: u16,
    /// When the event fires.
    pub time: CharAnimTime,
    /// s32 index.
    pub index: i32,
    /// The "unique" flag byte, raw.
    pub unique: u8,
    /// Weight.
    pub weight: f32,
    /// Character index (−1 = all).
    pub character_index: i32,
    /// Flags word.
    pub flags: u32,
}

/// A bool node (loop events).
#[derive(Debug, Clone, PartialEq)]
pub struct BoolNode {
    /// Common fields.
    pub base: EventNode,
    /// The value byte, raw.
    pub value: u8,
}

/// An int32 node (user events).
#[derive(Debug, Clone, PartialEq)]
pub struct Int32Node {
    /// Common fields.
    pub base: EventNode,
    /// s32 value.
    pub value: i32,
    /// Locator name (raw bytes, no NUL).
    pub locator: Vec<u8>,
}

/// A particle node (effect events).
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleNode {
    /// Common fields.
    pub base: EventNode,
    /// Duration in frames.
    pub duration: u32,
    /// Particle asset type, for example `PART`.
    pub kind: FourCC,
    /// Particle asset id.
    pub id: u32,
    /// Bone (segment) id the effect is attached to.
    pub bone_id: u32,
    /// Scale.
    pub scale: f32,
    /// 0 Initial, 1 ContinuousEmitter, 2 ContinuousSystem.
    pub parent_mode: u32,
}

/// The sound-node fields stored when the node's version is above 1 (with the `json` feature it
/// serializes as its members of the JSON form).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
pub struct SoundTail {
    /// Bone (segment) id.
    pub bone_id: u32,
    /// Pitch at the start.
    pub pitch_start: u16,
    /// Pitch at the end.
    pub pitch_end: u16,
    /// Pitch ramp duration.
    pub pitch_duration: f32,
}

/// A sound node.
#[derive(Debug, Clone, PartialEq)]
pub struct SoundNode {
    /// Common fields.
    pub base: EventNode,
    /// s32 sound id.
    pub sound_id: i32,
    /// Falloff.
    pub falloff: f32,
    /// Maximum distance.
    pub max_distance: f32,
    /// Present when the node's version is above 1.
    pub tail: Option<SoundTail>,
}

/// One event set (DEC2 `CAnimPOIData`).
#[derive(Debug, Clone, PartialEq)]
pub struct EventSet {
    /// Set version: 1 has no sound list.
    pub version: u32,
    /// Bool nodes.
    pub bool_nodes: Vec<BoolNode>,
    /// Int32 nodes.
    pub int32_nodes: Vec<Int32Node>,
    /// Particle nodes.
    pub particle_nodes: Vec<ParticleNode>,
    /// Sound nodes (version > 1).
    pub sound_nodes: Option<Vec<SoundNode>>,
}

impl EventNode {
    fn read(r: &mut ByteReader<'_>) -> Result<Self> {
        let version = r.u16("event node version")?;
        let name = r.cstring("event node name")?;
        let name_hash = if version >= 3 {
            Some(r.u32("event node name hash")?)
        } else {
            None
        };
        Ok(EventNode {
            version,
            name,
            name_hash,
            poi_type: r.u16("event node type")?,
            time: CharAnimTime::read(r, "event node time", "event node time type")?,
            index: r.i32("event node index")?,
            unique: r.u8("event node unique flag")?,
            weight: r.f32("event node weight")?,
            character_index: r.i32("event node character index")?,
            flags: r.u32("event node flags")?,
        })
    }

    fn write(&self, w: &mut ByteWriter) {
        w.u16(self.version);
        w.cstring(&self.name);
        if self.version >= 3 {
            w.u32(self.name_hash.unwrap_or(0));
        }
        w.u16(self.poi_type);
        self.time.write(w);
        w.i32(self.index);
        w.u8(self.unique);
        w.f32(self.weight);
        w.i32(self.character_index);
        w.u32(self.flags);
    }

    /// The MP1 POI base with the same values (the node version in `unknown`; the name hash
    /// has no MP1 place).
    fn to_poi(&self) -> PoiBase {
        PoiBase {
            unknown: self.version,
            name: self.name.clone(),
            poi_type: self.poi_type,
            time: self.time,
            index: self.index as u32,
            unique: self.unique,
            weight: self.weight,
            character_index: self.character_index,
            flags: self.flags,
        }
    }
}

impl EventSet {
    pub(crate) fn read(r: &mut ByteReader<'_>) -> Result<Self> {
        let version = r.u32("event set version")?;
        let bool_nodes = r.list("bool node count", NODE_MIN_SIZE + 1, |r| {
            Ok(BoolNode {
                base: EventNode::read(r)?,
                value: r.u8("bool node value")?,
            })
        })?;
        let int32_nodes = r.list("int32 node count", NODE_MIN_SIZE + 5, |r| {
            Ok(Int32Node {
                base: EventNode::read(r)?,
                value: r.i32("int32 node value")?,
                locator: r.cstring("int32 node locator")?,
            })
        })?;
        let particle_nodes = r.list("particle node count", NODE_MIN_SIZE + 24, |r| {
            Ok(ParticleNode {
                base: EventNode::read(r)?,
                duration: r.u32("particle node duration")?,
                kind: FourCC(
                    r.take(4, "particle node type")?
                        .try_into()
                        .unwrap_or_default(),
                ),
                id: r.u32("particle node id")?,
                bone_id: r.u32("particle node bone id")?,
                scale: r.f32("particle node scale")?,
                parent_mode: r.u32("particle node parent mode")?,
            })
        })?;
        let sound_nodes = if version > 1 {
            Some(r.list("sound node count", NODE_MIN_SIZE + 12, |r| {
                let base = EventNode::read(r)?;
                let sound_id = r.i32("sound node id")?;
                let falloff = r.f32("sound node falloff")?;
                let max_distance = r.f32("sound node max distance")?;
                let tail = if base.version > 1 {
                    Some(SoundTail {
                        bone_id: r.u32("sound node bone id")?,
                        pitch_start: r.u16("sound node pitch start")?,
                        pitch_end: r.u16("sound node pitch end")?,
                        pitch_duration: r.f32("sound node pitch duration")?,
                    })
                } else {
                    None
                };
                Ok(SoundNode {
                    base,
                    sound_id,
                    falloff,
                    max_distance,
                    tail,
                })
            })?)
        } else {
            None
        };
        Ok(EventSet {
            version,
            bool_nodes,
            int32_nodes,
            particle_nodes,
            sound_nodes,
        })
    }

    pub(crate) fn write(&self, w: &mut ByteWriter) {
        w.u32(self.version);
        w.u32(self.bool_nodes.len() as u32);
        for n in &self.bool_nodes {
            n.base.write(w);
            w.u8(n.value);
        }
        w.u32(self.int32_nodes.len() as u32);
        for n in &self.int32_nodes {
            n.base.write(w);
            w.i32(n.value);
            w.cstring(&n.locator);
        }
        w.u32(self.particle_nodes.len() as u32);
        for n in &self.particle_nodes {
            n.base.write(w);
            w.u32(n.duration);
            w.bytes(&n.kind.0);
            w.u32(n.id);
            w.u32(n.bone_id);
            w.f32(n.scale);
            w.u32(n.parent_mode);
        }
        if self.version > 1 {
            let none = Vec::new();
            let sounds = self.sound_nodes.as_ref().unwrap_or(&none);
            w.u32(sounds.len() as u32);
            for n in sounds {
                n.base.write(w);
                w.i32(n.sound_id);
                w.f32(n.falloff);
                w.f32(n.max_distance);
                if n.base.version > 1 {
                    let t = n.tail.unwrap_or(SoundTail {
                        bone_id: 0,
                        pitch_start: 0,
                        pitch_end: 0,
                        pitch_duration: 0.0,
                    });
                    w.u32(t.bone_id);
                    w.u16(t.pitch_start);
                    w.u16(t.pitch_end);
                    w.f32(t.pitch_duration);
                }
            }
        }
    }

    /// The same events as an MP1 [`Evnt`], so that everything that shows or exports EVNT
    /// events (the glTF extras, `dump`) handles MP2 events the same way. What MP1 has no place
    /// for is written into the nearest field: the node version into [`PoiBase::unknown`], a
    /// particle's bone id into its locator as the decimal segment id; a node's name hash and a
    /// sound node's tail (bone id, pitch ramp) are left out.
    pub fn to_evnt(&self) -> Evnt {
        Evnt {
            version: self.version,
            bool_pois: self
                .bool_nodes
                .iter()
                .map(|n| BoolPoi {
                    base: n.base.to_poi(),
                    value: n.value,
                })
                .collect(),
            int32_pois: self
                .int32_nodes
                .iter()
                .map(|n| Int32Poi {
                    base: n.base.to_poi(),
                    value: n.value,
                    locator: n.locator.clone(),
                })
                .collect(),
            particle_pois: self
                .particle_nodes
                .iter()
                .map(|n| ParticlePoi {
                    base: n.base.to_poi(),
                    duration: n.duration,
                    fourcc: n.kind.0,
                    id: n.id,
                    locator: n.bone_id.to_string().into_bytes(),
                    scale: n.scale,
                    parent_mode: n.parent_mode,
                })
                .collect(),
            sound_pois: self
                .sound_nodes
                .iter()
                .flatten()
                .map(|n| SoundPoi {
                    base: n.base.to_poi(),
                    sound_id: n.sound_id as u32,
                    falloff: n.falloff,
                    max_distance: n.max_distance,
                })
                .collect(),
            trailing: Vec::new(),
        }
    }

    /// Every node of the set, in list order (bool, int32, particle, sound).
    pub fn node_count(&self) -> usize {
        self.bool_nodes.len()
            + self.int32_nodes.len()
            + self.particle_nodes.len()
            + self.sound_nodes.as_ref().map_or(0, Vec::len)
    }
}
