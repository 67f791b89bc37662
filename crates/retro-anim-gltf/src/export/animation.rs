//! One glTF animation per ANIM: samplers at the chosen times, in glTF's axes, MP2's engine
//! scales turned into the file's inherited ones.

use super::keys::{enforce_continuity, normalize, sanitize, Fixes};
use super::{
    every_frame_times, extras, frame_slot_count, short, AnimationSource, Builder, Sampling, Track,
    MAX_BAKED_FRAMES,
};
use crate::axis::UpAxis;
use crate::buffer::Use;
use crate::ExportError;
use gltf_json as json;
use json::validation::Checked;
use retro_anim::animation::{Animation, Channel};
use retro_anim::sample::{key_times, locate, sample_channel, Interpolation};
use retro_anim::DecodeMode;
use retro_anim::{Quat, Vec3, IDENTITY};
use serde_json::json;
use std::collections::{HashMap, HashSet};

impl Builder<'_> {
    pub(super) fn animation(
        &mut self,
        src: &AnimationSource<'_>,
        name: String,
    ) -> Result<(), ExportError> {
        let anim = src.animation;
        if !(anim.interval > 0.0 && anim.interval.is_finite()) {
            return Err(ExportError::BadInterval {
                animation: name,
                interval: anim.interval,
            });
        }
        let times = match self.options.sampling {
            Sampling::Keys => key_times(anim),
            Sampling::EveryFrame => {
                let n = frame_slot_count(anim).unwrap_or(0);
                if n > MAX_BAKED_FRAMES {
                    return Err(ExportError::Encode(format!(
                        "{name}: {n} frame slots to bake, more than the {MAX_BAKED_FRAMES} allowed"
                    )));
                }
                every_frame_times(anim)
            }
        };
        for i in 1..times.len() {
            if times[i].is_nan() || times[i] <= times[i - 1] || !times[i].is_finite() {
                return Err(ExportError::TimesNotIncreasing {
                    animation: name,
                    index: i,
                });
            }
        }
        let index: HashMap<u32, usize> = self
            .joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.id, i))
            .collect();
        let mut seen: HashSet<u32> = HashSet::new();
        let mut tracks: Vec<Track> = Vec::new();
        let root_bone = anim.game.root_bone();
        let mut root_motion = "none in the animation";
        let mut fixes = Fixes::default();
        for c in &anim.channels {
            if !seen.insert(c.bone_id) {
                self.warnings.push(format!(
                    "{name}: bone {} has a second channel; only the first is exported (as the engine reads it)",
                    c.bone_id
                ));
                continue;
            }
            let in_place = c.bone_id == root_bone && self.options.in_place;
            if c.bone_id == root_bone {
                root_motion = if in_place {
                    "left out (in place): the root-motion bone keeps its rest pose"
                } else {
                    "exported as the root-motion bone's own channels"
                };
            }
            // In place the root's scale stays: the engine scales its children's offsets by it.
            if in_place && c.scales.is_none() {
                continue;
            }
            let Some(&joint) = index.get(&c.bone_id) else {
                self.warnings.push(format!(
                    "{name}: bone {} is animated but the skeleton has no such bone; its channel is left out",
                    c.bone_id
                ));
                continue;
            };
            let c = sanitize(c, &name, &mut fixes)?;
            let mut track = self.track(anim, &c, joint, &times, &name);
            if in_place {
                track.rotations.clear();
                track.translations = None;
                track.scale_only = true;
            }
            tracks.push(track);
        }
        if times.is_empty() {
            self.warnings.push(format!(
                "{name}: the animation has no keys; it is exported as the rest pose at time 0"
            ));
        }
        let times = if times.is_empty() { vec![0.0] } else { times };
        let mut tracks_ok = Vec::with_capacity(tracks.len());
        for mut t in tracks {
            let bone_id = self.joints[t.joint].id;
            for (k, q) in t.rotations.iter_mut().enumerate() {
                if q.iter().any(|c| !c.is_finite()) {
                    return Err(ExportError::NonFiniteKey {
                        animation: name,
                        bone_id,
                        key: k,
                        what: "rotation",
                    });
                }
            }
            if let Some(tr) = &t.translations {
                if let Some(k) = tr.iter().position(|v| v.iter().any(|c| !c.is_finite())) {
                    return Err(ExportError::NonFiniteKey {
                        animation: name,
                        bone_id,
                        key: k,
                        what: "translation",
                    });
                }
            }
            if !t.scale_only {
                t.rotations.resize(times.len(), IDENTITY);
            }
            if let Some(tr) = &mut t.translations {
                // The core's sampler reads a missing translation key as zero; so do we.
                tr.resize(times.len(), [0.0; 3]);
            }
            if let Some(sc) = &mut t.scales {
                sc.resize(times.len(), [1.0; 3]);
            }
            tracks_ok.push(t);
        }
        if !self.options.keep_scale && tracks_ok.iter().any(|t| t.scales.is_some()) {
            for t in &mut tracks_ok {
                t.scales = None;
            }
            self.warnings.push(format!(
                "{name}: scale channels left out (the character's animated scale is off, so the engine ignores them)"
            ));
            // An in-place root kept only for its scale has nothing left.
            tracks_ok.retain(|t| !t.scale_only);
        }
        let (scale_note, helper_keys) = self.file_scales(&mut tracks_ok, times.len());
        // glTF needs at least one channel per animation: a pose with nothing animated keeps the
        // first joint at its (identity) rest rotation.
        let static_pose = tracks_ok.is_empty();
        if static_pose {
            let joint = self
                .joints
                .iter()
                .position(|j| !(self.options.in_place && j.id == root_bone))
                .unwrap_or(0);
            tracks_ok.push(Track {
                joint,
                rotations: vec![IDENTITY; times.len()],
                translations: None,
                scales: None,
                scale_only: false,
            });
        }
        let axis = self.options.up_axis;
        let input = self.bin.floats(
            &mut self.root,
            &times.iter().map(|&t| [t]).collect::<Vec<_>>(),
            Use::Other,
            true,
        );
        let mut samplers = Vec::new();
        let mut channels = Vec::new();
        for t in &tracks_ok {
            let node = self.nodes[t.joint];
            if !t.scale_only {
                // Blends of unit keys are unit within rounding; stored keys pass through unchanged.
                let mut q: Vec<Quat> = t
                    .rotations
                    .iter()
                    .map(|&q| normalize(q).unwrap_or(IDENTITY))
                    .collect();
                enforce_continuity(&mut q);
                let out: Vec<[f32; 4]> = q.iter().map(|&q| axis.rotation(q)).collect();
                let output = self.bin.floats(&mut self.root, &out, Use::Other, false);
                push_channel(
                    &mut samplers,
                    &mut channels,
                    input,
                    output,
                    node,
                    json::animation::Property::Rotation,
                );
            }
            let vectors = [
                (
                    &t.translations,
                    UpAxis::position as fn(UpAxis, Vec3) -> [f32; 3],
                    json::animation::Property::Translation,
                ),
                (&t.scales, UpAxis::scale, json::animation::Property::Scale),
            ];
            for (track, to_gltf, property) in vectors {
                let Some(track) = track else { continue };
                let out: Vec<[f32; 3]> = track.iter().map(|&v| to_gltf(axis, v)).collect();
                let output = self.bin.floats(&mut self.root, &out, Use::Other, false);
                push_channel(&mut samplers, &mut channels, input, output, node, property);
            }
        }
        // Echoes' scale helper joints (see `scale.rs`), keyed in every animation so that
        // switching animations never leaves one scaled.
        for (node, keys) in helper_keys {
            let out: Vec<[f32; 3]> = keys.iter().map(|&v| axis.scale(v)).collect();
            let output = self.bin.floats(&mut self.root, &out, Use::Other, false);
            push_channel(
                &mut samplers,
                &mut channels,
                input,
                output,
                node,
                json::animation::Property::Scale,
            );
        }
        if fixes.zero > 0 {
            self.warnings.push(format!(
                "{name}: {} rotation keys are zero quaternions; exported as identity",
                fixes.zero
            ));
        }
        let mut ex = json!({
            "source": src.source,
            "format_version": anim.format_version,
            "duration": short(anim.duration),
            "key_interval": short(anim.interval),
            "fps": (anim.fps() * 1000.0).round() / 1000.0,
            "looping": anim.looping,
            "evnt_id": anim.evnt_id,
            "evnt_id_hex": format!("0x{:08X}", anim.evnt_id),
            "root_bone_id": anim.root_bone_id,
            "root_motion_bone": root_bone,
            "root_motion": root_motion,
            "decode_mode": match src.decode_mode {
                DecodeMode::Engine => "engine",
                DecodeMode::Precise => "precise",
            },
            "in_place": self.options.in_place,
            "sampling": match self.options.sampling {
                Sampling::Keys => "keys",
                Sampling::EveryFrame => "every_frame",
            },
            "interpolation": match self.options.sampling {
                Sampling::Keys => "LINEAR between the stored keys (shortest arc: hemisphere continuity enforced)",
                Sampling::EveryFrame => "engine slerp baked at every frame slot",
            },
            "key_count": anim.key_count(),
            "keyed_frames": anim.frames,
            "rotations_renormalized": fixes.renormalized,
            "static_pose": static_pose,
        });
        if let (Some(note), Some(m)) = (scale_note, ex.as_object_mut()) {
            m.insert("animated_scale".into(), json!(note));
        }
        if let (Some(e), Some(m)) = (src.events, ex.as_object_mut()) {
            m.insert("events_source".into(), json!(e.source));
            m.insert("evnt_version".into(), json!(e.evnt.version));
            m.insert(
                "events".into(),
                retro_anim::json::to_value(&e.evnt.timeline()),
            );
        }
        self.root.push(json::Animation {
            extensions: None,
            extras: extras(&ex)?,
            channels,
            name: Some(name),
            samplers,
        });
        Ok(())
    }

    /// One channel's local values at `times`: the stored keys, or the engine's blend at every
    /// frame slot.
    fn track(
        &mut self,
        anim: &Animation,
        c: &Channel,
        joint: usize,
        times: &[f32],
        name: &str,
    ) -> Track {
        match self.options.sampling {
            Sampling::Keys => Track {
                joint,
                rotations: c.rotations.iter().take(times.len()).copied().collect(),
                translations: c
                    .translations
                    .as_ref()
                    .map(|t| t.iter().take(times.len()).copied().collect()),
                scales: c
                    .scales
                    .as_ref()
                    .map(|t| t.iter().take(times.len()).copied().collect()),
                scale_only: false,
            },
            Sampling::EveryFrame => {
                let mut undefined = 0usize;
                let samples: Vec<_> = times
                    .iter()
                    .map(|&t| {
                        let kp = locate(anim, t);
                        let s = sample_channel(anim.format_version, c, kp, Interpolation::Engine);
                        if s.rotation.iter().all(|x| x.is_finite()) {
                            s
                        } else {
                            // The engine's slerp of exactly opposite keys (q, −q) divides by
                            // zero; both are the same rotation, which the short arc keeps.
                            undefined += 1;
                            sample_channel(anim.format_version, c, kp, Interpolation::Smooth)
                        }
                    })
                    .collect();
                if undefined > 0 {
                    self.warnings.push(format!(
                        "{name}: bone {}: the engine's blend is undefined at {undefined} frame(s) (exactly opposite keys); baked with the short-arc blend there",
                        c.bone_id
                    ));
                }
                Track {
                    joint,
                    rotations: samples.iter().map(|s| s.rotation).collect(),
                    translations: c.translations.as_ref().map(|_| {
                        samples
                            .iter()
                            .map(|s| s.translation.unwrap_or([0.0; 3]))
                            .collect()
                    }),
                    scales: c.scales.as_ref().map(|_| {
                        samples
                            .iter()
                            .map(|s| s.scale.unwrap_or([1.0; 3]))
                            .collect()
                    }),
                    scale_only: false,
                }
            }
        }
    }
}

pub(super) fn push_channel(
    samplers: &mut Vec<json::animation::Sampler>,
    channels: &mut Vec<json::animation::Channel>,
    input: json::Index<json::Accessor>,
    output: json::Index<json::Accessor>,
    node: json::Index<json::Node>,
    path: json::animation::Property,
) {
    let sampler = json::Index::new(samplers.len() as u32);
    samplers.push(json::animation::Sampler {
        extensions: None,
        extras: None,
        input,
        interpolation: Checked::Valid(json::animation::Interpolation::Linear),
        output,
    });
    channels.push(json::animation::Channel {
        sampler,
        target: json::animation::Target {
            extensions: None,
            extras: None,
            node,
            path: Checked::Valid(path),
        },
        extensions: None,
        extras: None,
    });
}
