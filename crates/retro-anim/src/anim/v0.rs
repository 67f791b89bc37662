//! Version 0: uncompressed quaternion and translation arrays (spec §3.1), and MP2's variant
//! with rotation, translation and scale index maps and frame-major scale keys (§9.2).

pub mod encode;

use super::CharAnimTime;
use crate::animation::{Animation, Channel};
use crate::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};
use crate::game::Game;
use crate::math::{Quat, Vec3, IDENTITY};

/// Byte offset of the bone map (after the version word and the 0x1C header bytes).
pub const BONE_MAP_OFFSET: usize = 0x20;

/// The raw layout of a version 0 file of either game. Field comments give byte offsets.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimV0 {
    /// The game whose layout the file uses.
    pub game: Game,
    /// 0x04: duration.
    pub duration: CharAnimTime,
    /// 0x0C: seconds between keys.
    pub interval: CharAnimTime,
    /// 0x14: keys per channel (K).
    pub key_count: u32,
    /// 0x18: root bone id (normally 3).
    pub root_bone_id: u32,
    /// 0x20: bone id → channel index; a byte ≥ 0x80 means "not animated". 100 entries in retail.
    pub bone_map: Vec<u8>,
    /// MP2: channel index → rotation track; 0xFF means "no rotation" (MP1 rotates every
    /// channel and stores no map).
    pub rotation_map: Option<Vec<u8>>,
    /// Channel index → translation index; a byte ≥ 0x80 means "no translation". Its length is
    /// the channel count.
    pub translation_map: Vec<u8>,
    /// MP2: channel index → scale track; 0xFF means "no scale".
    pub scale_map: Option<Vec<u8>>,
    /// MP2: scale keys, **frame-major**: key f of scale track s is element `f·S + s`.
    pub scale_keys: Vec<Vec3>,
    /// Rotation keys (w, x, y, z), track-major: track r key f is element `r·K + f` (MP1: one
    /// track per channel).
    pub rotation_keys: Vec<Quat>,
    /// Translation keys, translation-index-major: index j key f is element `j·K + f`.
    pub translation_keys: Vec<Vec3>,
    /// MP1: EVNT asset id; 0 = none. MP2 files have none.
    pub evnt_id: u32,
    /// Bytes after the EVNT id (PAK padding).
    pub trailing: Vec<u8>,
}

/// Offsets of the variable-position fields, computed from a layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct V0Offsets {
    /// The channel count word (MP2: the rotation map's count word).
    pub channel_count: usize,
    /// MP2: the rotation map.
    pub rotation_map: usize,
    /// The translation map.
    pub translation_map: usize,
    /// MP2: the scale map.
    pub scale_map: usize,
    /// MP2: the scale key count word.
    pub scale_count: usize,
    /// The rotation key count word.
    pub rotation_count: usize,
    /// The translation key count word.
    pub translation_count: usize,
    /// The EVNT id (MP1), or where the trailing bytes start (MP2).
    pub evnt: usize,
}

fn read_vec3s(
    r: &mut ByteReader<'_>,
    count: &'static str,
    what: &'static str,
) -> Result<Vec<Vec3>> {
    r.list(count, 12, |r| {
        Ok([r.f32(what)?, r.f32(what)?, r.f32(what)?])
    })
}

fn read_map<'a>(
    r: &mut ByteReader<'a>,
    count: &'static str,
    what: &'static str,
) -> Result<&'a [u8]> {
    let n = r.count(count, 1)?;
    r.take(n, what)
}

/// Whether an MP2 channel-map byte refers to a track: anything but 0xFF, as the pose path reads
/// it (spec §9.2).
fn mp2_map_entry(b: u8) -> Option<usize> {
    (b != 0xFF).then_some(b as usize)
}

/// Whether a map byte refers to an entry (the engine tests the byte as signed).
pub fn map_entry(b: u8) -> Option<usize> {
    if b < 0x80 {
        Some(b as usize)
    } else {
        None
    }
}

impl AnimV0 {
    pub(crate) fn parse_body(r: &mut ByteReader<'_>, game: Game) -> Result<Self> {
        let duration = CharAnimTime::read(r, "duration", "duration type")?;
        let interval = CharAnimTime::read(r, "interval", "interval type")?;
        let key_count = r.u32("key count")?;
        let root_bone_id = r.u32("root bone id")?;
        let bone_map = read_map(r, "bone map length", "bone map")?.to_vec();
        let (rotation_map, translation_map, scale_map, scale_keys) = match game {
            Game::Mp1 => (
                None,
                read_map(r, "channel count", "translation map")?.to_vec(),
                None,
                Vec::new(),
            ),
            Game::Mp2 => {
                let rot = read_map(r, "rotation map length", "rotation map")?.to_vec();
                let tr = read_map(r, "translation map length", "translation map")?.to_vec();
                let sc = read_map(r, "scale map length", "scale map")?.to_vec();
                let keys = read_vec3s(r, "scale key count", "scale key")?;
                (Some(rot), tr, Some(sc), keys)
            }
        };
        let rotation_keys = r.list("rotation key count", 16, |r| {
            Ok([
                r.f32("rotation key w")?,
                r.f32("rotation key x")?,
                r.f32("rotation key y")?,
                r.f32("rotation key z")?,
            ])
        })?;
        let translation_keys = read_vec3s(r, "translation key count", "translation key")?;
        let evnt_id = match game {
            Game::Mp1 => r.u32("EVNT id")?,
            Game::Mp2 => 0,
        };
        let trailing = r.rest().to_vec();
        Ok(AnimV0 {
            game,
            duration,
            interval,
            key_count,
            root_bone_id,
            bone_map,
            rotation_map,
            translation_map,
            scale_map,
            scale_keys,
            rotation_keys,
            translation_keys,
            evnt_id,
            trailing,
        })
    }

    pub(crate) fn write_body(&self, w: &mut ByteWriter) {
        let map = |w: &mut ByteWriter, m: &[u8]| {
            w.u32(m.len() as u32);
            w.bytes(m);
        };
        let vec3s = |w: &mut ByteWriter, v: &[Vec3]| {
            w.u32(v.len() as u32);
            for t in v {
                for &c in t {
                    w.f32(c);
                }
            }
        };
        self.duration.write(w);
        self.interval.write(w);
        w.u32(self.key_count);
        w.u32(self.root_bone_id);
        map(w, &self.bone_map);
        if let Some(m) = &self.rotation_map {
            map(w, m);
        }
        map(w, &self.translation_map);
        if let Some(m) = &self.scale_map {
            map(w, m);
            vec3s(w, &self.scale_keys);
        }
        w.u32(self.rotation_keys.len() as u32);
        for q in &self.rotation_keys {
            for &c in q {
                w.f32(c);
            }
        }
        vec3s(w, &self.translation_keys);
        if self.game == Game::Mp1 {
            w.u32(self.evnt_id);
        }
        w.bytes(&self.trailing);
    }

    /// File offsets of the fields that follow the variable-length maps.
    pub fn offsets(&self) -> V0Offsets {
        let channel_count = BONE_MAP_OFFSET + self.bone_map.len();
        let rotation_map = channel_count + 4;
        let translation_map = rotation_map + self.rotation_map.as_ref().map_or(0, |m| m.len() + 4);
        let scale_map = translation_map + self.translation_map.len() + 4;
        let scale_count = scale_map + self.scale_map.as_ref().map_or(0, Vec::len);
        let rotation_count = match self.game {
            Game::Mp1 => translation_map + self.translation_map.len(),
            Game::Mp2 => scale_count + 4 + 12 * self.scale_keys.len(),
        };
        let translation_count = rotation_count + 4 + 16 * self.rotation_keys.len();
        let evnt = translation_count + 4 + 12 * self.translation_keys.len();
        V0Offsets {
            channel_count,
            rotation_map,
            translation_map,
            scale_map,
            scale_count,
            rotation_count,
            translation_count,
            evnt,
        }
    }

    /// Number of channels that have a translation.
    pub fn translated_channel_count(&self) -> usize {
        let present = match self.game {
            Game::Mp1 => map_entry,
            Game::Mp2 => mp2_map_entry,
        };
        self.translation_map
            .iter()
            .filter(|&&b| present(b).is_some())
            .count()
    }

    /// Number of channels with a rotation track (every channel in MP1).
    pub fn rotated_channel_count(&self) -> usize {
        match &self.rotation_map {
            None => self.translation_map.len(),
            Some(m) => m.iter().filter(|&&b| mp2_map_entry(b).is_some()).count(),
        }
    }

    /// Number of channels with a scale track (MP2).
    pub fn scaled_channel_count(&self) -> usize {
        self.scale_map.as_ref().map_or(0, |m| {
            m.iter().filter(|&&b| mp2_map_entry(b).is_some()).count()
        })
    }

    /// Bits each frame takes: an f32 quaternion per rotated channel and an f32 vector per
    /// translated or scaled channel.
    pub fn bits_per_frame(&self) -> u64 {
        (self.rotated_channel_count() * 128
            + (self.translated_channel_count() + self.scaled_channel_count()) * 96) as u64
    }

    /// For each channel, the bone slot whose map byte points at it (the first such slot).
    pub fn channel_bones(&self) -> Vec<Option<u32>> {
        let mut bones = vec![None; self.translation_map.len()];
        for (bone, &b) in self.bone_map.iter().enumerate() {
            if let Some(ch) = map_entry(b) {
                if let Some(slot) = bones.get_mut(ch) {
                    if slot.is_none() {
                        *slot = Some(bone as u32);
                    }
                }
            }
        }
        bones
    }

    /// Decodes to the model: the stored floats, regrouped per channel.
    pub fn decode(&self) -> Result<Animation> {
        let off = self.offsets();
        let k = self.key_count as usize;
        let c = self.translation_map.len();
        let t = self.translated_channel_count();
        let rc = self.rotated_channel_count();
        let sc = self.scaled_channel_count();
        // With no channels nothing bounds K; refuse counts no stored data can justify.
        if c == 0 && k > (1 << 16) {
            return Err(Error::Inconsistent {
                field: "key count",
                offset: 0x14,
                reason: format!("{k} keys but no channels"),
            });
        }
        for (field, at, map) in [
            ("rotation map", off.rotation_map, &self.rotation_map),
            ("scale map", off.scale_map, &self.scale_map),
        ] {
            if let Some(m) = map {
                check_mp2_map(field, at, m, c)?;
            }
        }
        if self.game == Game::Mp2 {
            check_mp2_map(
                "translation map",
                off.translation_map,
                &self.translation_map,
                c,
            )?;
        }
        for (field, at, stored, tracks, what) in [
            (
                "rotation key count",
                off.rotation_count,
                self.rotation_keys.len(),
                rc,
                "rotated",
            ),
            (
                "translation key count",
                off.translation_count,
                self.translation_keys.len(),
                t,
                "translated",
            ),
            (
                "scale key count",
                off.scale_count,
                self.scale_keys.len(),
                sc,
                "scaled",
            ),
        ] {
            if (tracks as u64) * (k as u64) != stored as u64 {
                return Err(Error::Inconsistent {
                    field,
                    offset: at,
                    reason: format!(
                        "{stored} keys stored, but {tracks} {what} channels × {k} keys need {}",
                        (tracks as u64) * (k as u64)
                    ),
                });
            }
        }
        for (bone, &b) in self.bone_map.iter().enumerate() {
            if let Some(ch) = map_entry(b) {
                if ch >= c {
                    return Err(Error::Inconsistent {
                        field: "bone map",
                        offset: BONE_MAP_OFFSET + bone,
                        reason: format!("bone {bone} points at channel {ch}, but there are {c}"),
                    });
                }
            }
        }
        let bones = self.channel_bones();
        let mut channels = Vec::with_capacity(c);
        for (ch, bone) in bones.iter().enumerate() {
            let bone_id = bone.ok_or_else(|| Error::Inconsistent {
                field: "bone map",
                offset: BONE_MAP_OFFSET,
                reason: format!("no bone points at channel {ch}"),
            })?;
            let rotation_track = match &self.rotation_map {
                None => Some(ch),
                Some(m) => mp2_map_entry(m[ch]),
            };
            let rotations = match rotation_track {
                Some(r) => self.rotation_keys[r * k..(r + 1) * k].to_vec(),
                None => vec![IDENTITY; k],
            };
            let translation_track = match self.game {
                Game::Mp1 => map_entry(self.translation_map[ch]),
                Game::Mp2 => mp2_map_entry(self.translation_map[ch]),
            };
            let translations = match translation_track {
                None => None,
                Some(j) if j < t => Some(self.translation_keys[j * k..(j + 1) * k].to_vec()),
                Some(j) => {
                    return Err(Error::Inconsistent {
                        field: "translation map",
                        offset: off.translation_map + ch,
                        reason: format!(
                            "channel {ch} points at translation {j}, but only {t} channels are translated"
                        ),
                    })
                }
            };
            // Frame-major: key f of track s is element f·S + s (the engine's order, §9.2).
            let scales = self
                .scale_map
                .as_ref()
                .and_then(|m| mp2_map_entry(m[ch]))
                .map(|s| (0..k).map(|f| self.scale_keys[f * sc + s]).collect());
            channels.push(Channel {
                bone_id,
                rotations,
                translations,
                scales,
                ..Channel::default()
            });
        }
        Ok(Animation {
            game: self.game,
            format_version: 0,
            duration: self.duration.seconds,
            interval: self.interval.seconds,
            root_bone_id: self.root_bone_id,
            evnt_id: self.evnt_id,
            looping: None,
            frames: (0..self.key_count).collect(),
            channels,
        })
    }
}

/// An MP2 channel map must have one entry per channel, and its tracks must count 0, 1, 2, … in
/// channel order, "none" being exactly 0xFF (what both engine readers agree on, spec §9.2).
fn check_mp2_map(field: &'static str, at: usize, map: &[u8], channels: usize) -> Result<()> {
    if map.len() != channels {
        return Err(Error::Inconsistent {
            field,
            offset: at - 4,
            reason: format!(
                "{} entries, but the translation map gives {channels} channels",
                map.len()
            ),
        });
    }
    let mut next = 0usize;
    for (i, &b) in map.iter().enumerate() {
        if let Some(track) = mp2_map_entry(b) {
            if track != next {
                return Err(Error::Inconsistent {
                    field,
                    offset: at + i,
                    reason: format!(
                        "channel {i} names track {track}, but tracks must count up in channel order (expected {next})"
                    ),
                });
            }
            next += 1;
        }
    }
    Ok(())
}
