//! Version 0: uncompressed quaternion and translation arrays (spec §3.1).

pub mod encode;

use super::CharAnimTime;
use crate::animation::{Animation, Channel};
use crate::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};
use crate::math::{Quat, Vec3};

/// Byte offset of the bone map (after the version word and the 0x1C header bytes).
pub const BONE_MAP_OFFSET: usize = 0x20;

/// The raw layout of a version 0 file. Field comments give byte offsets.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimV0 {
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
    /// Channel index → translation index; a byte ≥ 0x80 means "no translation". Its length is
    /// the channel count.
    pub translation_map: Vec<u8>,
    /// Rotation keys (w, x, y, z), channel-major: channel c key f is element `c·K + f`.
    pub rotation_keys: Vec<Quat>,
    /// Translation keys, translation-index-major: index j key f is element `j·K + f`.
    pub translation_keys: Vec<Vec3>,
    /// EVNT asset id; 0 = none.
    pub evnt_id: u32,
    /// Bytes after the EVNT id (PAK padding).
    pub trailing: Vec<u8>,
}

/// Offsets of the variable-position fields, computed from a layout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct V0Offsets {
    /// The channel count word.
    pub channel_count: usize,
    /// The translation map.
    pub translation_map: usize,
    /// The rotation key count word.
    pub rotation_count: usize,
    /// The translation key count word.
    pub translation_count: usize,
    /// The EVNT id.
    pub evnt: usize,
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
    pub(crate) fn parse_body(r: &mut ByteReader<'_>) -> Result<Self> {
        let duration = CharAnimTime::read(r, "duration", "duration type")?;
        let interval = CharAnimTime::read(r, "interval", "interval type")?;
        let key_count = r.u32("key count")?;
        let root_bone_id = r.u32("root bone id")?;
        let n = r.count("bone map length", 1)?;
        let bone_map = r.take(n, "bone map")?.to_vec();
        let c = r.count("channel count", 1)?;
        let translation_map = r.take(c, "translation map")?.to_vec();
        let qn = r.count("rotation key count", 16)?;
        let mut rotation_keys = Vec::with_capacity(qn);
        for _ in 0..qn {
            rotation_keys.push([
                r.f32("rotation key w")?,
                r.f32("rotation key x")?,
                r.f32("rotation key y")?,
                r.f32("rotation key z")?,
            ]);
        }
        let tn = r.count("translation key count", 12)?;
        let mut translation_keys = Vec::with_capacity(tn);
        for _ in 0..tn {
            translation_keys.push([
                r.f32("translation key x")?,
                r.f32("translation key y")?,
                r.f32("translation key z")?,
            ]);
        }
        let evnt_id = r.u32("EVNT id")?;
        let trailing = r.rest().to_vec();
        Ok(AnimV0 {
            duration,
            interval,
            key_count,
            root_bone_id,
            bone_map,
            translation_map,
            rotation_keys,
            translation_keys,
            evnt_id,
            trailing,
        })
    }

    pub(crate) fn write_body(&self, w: &mut ByteWriter) {
        self.duration.write(w);
        self.interval.write(w);
        w.u32(self.key_count);
        w.u32(self.root_bone_id);
        w.u32(self.bone_map.len() as u32);
        w.bytes(&self.bone_map);
        w.u32(self.translation_map.len() as u32);
        w.bytes(&self.translation_map);
        w.u32(self.rotation_keys.len() as u32);
        for q in &self.rotation_keys {
            for &c in q {
                w.f32(c);
            }
        }
        w.u32(self.translation_keys.len() as u32);
        for t in &self.translation_keys {
            for &c in t {
                w.f32(c);
            }
        }
        w.u32(self.evnt_id);
        w.bytes(&self.trailing);
    }

    /// File offsets of the fields that follow the variable-length maps.
    pub fn offsets(&self) -> V0Offsets {
        let channel_count = BONE_MAP_OFFSET + self.bone_map.len();
        let translation_map = channel_count + 4;
        let rotation_count = translation_map + self.translation_map.len();
        let translation_count = rotation_count + 4 + 16 * self.rotation_keys.len();
        let evnt = translation_count + 4 + 12 * self.translation_keys.len();
        V0Offsets {
            channel_count,
            translation_map,
            rotation_count,
            translation_count,
            evnt,
        }
    }

    /// Number of channels that have a translation.
    pub fn translated_channel_count(&self) -> usize {
        self.translation_map
            .iter()
            .filter(|&&b| map_entry(b).is_some())
            .count()
    }

    /// Bits each frame takes: an f32 quaternion per channel and an f32 vector per translated
    /// channel.
    pub fn bits_per_frame(&self) -> u64 {
        (self.translation_map.len() * 128 + self.translated_channel_count() * 96) as u64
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
        // With no channels nothing bounds K; refuse counts no stored data can justify.
        if c == 0 && k > (1 << 16) {
            return Err(Error::Inconsistent {
                field: "key count",
                offset: 0x14,
                reason: format!("{k} keys but no channels"),
            });
        }
        if (c as u64) * (k as u64) != self.rotation_keys.len() as u64 {
            return Err(Error::Inconsistent {
                field: "rotation key count",
                offset: off.rotation_count,
                reason: format!(
                    "{} keys stored, but {c} channels × {k} keys need {}",
                    self.rotation_keys.len(),
                    (c as u64) * (k as u64)
                ),
            });
        }
        if (t as u64) * (k as u64) != self.translation_keys.len() as u64 {
            return Err(Error::Inconsistent {
                field: "translation key count",
                offset: off.translation_count,
                reason: format!(
                    "{} keys stored, but {t} translated channels × {k} keys need {}",
                    self.translation_keys.len(),
                    (t as u64) * (k as u64)
                ),
            });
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
            let rotations = self.rotation_keys[ch * k..(ch + 1) * k].to_vec();
            let translations = match map_entry(self.translation_map[ch]) {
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
            channels.push(Channel {
                bone_id,
                rotations,
                translations,
                rotation_ints: None,
                translation_ints: None,
            });
        }
        Ok(Animation {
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
