//! ANIM + CINF (+ EVNT) (+ CMDL + CSKR) → one glTF document: joints, skin, the bone mesh or the
//! character's skinned mesh, one animation per ANIM.

use crate::axis::UpAxis;
use crate::buffer::{Bin, Use};
use crate::character::{CharacterModel, SkinnedMesh};
use crate::mesh::bone_mesh;
use crate::skeleton::{joints, Joint};
use crate::ExportError;
use gltf_json as json;
use json::validation::{Checked, USize64};
use retro_anim::animation::{Animation, Channel};
use retro_anim::cinf::Cinf;
use retro_anim::cskr::skin_origin_for;
use retro_anim::evnt::Evnt;
use retro_anim::sample::{key_times, locate, sample_channel, Interpolation};
use retro_anim::DecodeMode;
use retro_anim::{Quat, Vec3, IDENTITY};
use serde_json::{json, Value};
use std::collections::{HashMap, HashSet};

/// Baking stops here: beyond it a damaged frame bitmap would make gigabytes of keys.
pub const MAX_BAKED_FRAMES: usize = 100_000;

/// Which times the samplers hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sampling {
    /// Exactly the stored keys (frame × interval), LINEAR between them: lossless.
    #[default]
    Keys,
    /// Every frame slot, sampled with the engine's interpolation (for tools that want dense
    /// keys, and to keep the console's long-way blends between keys in opposite hemispheres).
    EveryFrame,
}

/// How the document is built.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportOptions {
    /// Axis convention of the file (default: Y up, as Blender's exporter writes).
    pub up_axis: UpAxis,
    /// Keys as stored, or every frame.
    pub sampling: Sampling,
    /// Leave out the root-motion bone's channel ([`Game::root_bone`](retro_anim::Game::root_bone):
    /// MP1 bone 3), so the character plays in place and that node keeps its rest pose, as
    /// `retroanim pose` shows it. Default `false`: the channel is exported like any other and
    /// the character moves through the scene as it does in the game.
    pub in_place: bool,
    /// Export MP2 scale channels (default `true`). `false` leaves them out, as the engine does
    /// for a character whose ANCS turns animated scale off.
    pub keep_scale: bool,
    /// Add the bone-shaped mesh (skinned to the joints) when there is no character model; a
    /// model given to [`export_character`] replaces it.
    pub bone_mesh: bool,
    /// Skeleton file name, recorded in the root extras.
    pub skeleton_source: Option<String>,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            up_axis: UpAxis::Y,
            sampling: Sampling::Keys,
            in_place: false,
            keep_scale: true,
            bone_mesh: true,
            skeleton_source: None,
        }
    }
}

/// An EVNT file whose events go into an animation's extras.
#[derive(Debug, Clone, Copy)]
pub struct EventSource<'a> {
    /// The parsed events.
    pub evnt: &'a Evnt,
    /// Its file name, recorded next to the events.
    pub source: &'a str,
}

/// One ANIM to export as one glTF animation.
#[derive(Debug, Clone)]
pub struct AnimationSource<'a> {
    /// The glTF animation name (made unique within the document).
    pub name: String,
    /// The ANIM file name, recorded in the extras.
    pub source: String,
    /// The decoded animation.
    pub animation: &'a Animation,
    /// How it was decoded, recorded in the extras.
    pub decode_mode: DecodeMode,
    /// Events to list in the extras.
    pub events: Option<EventSource<'a>>,
}

/// A finished glTF document: the JSON root and the bytes of its one buffer.
#[derive(Debug, Clone)]
pub struct GltfDocument {
    /// The glTF JSON (buffer 0 has no URI; [`GltfDocument::to_gltf`] sets one).
    pub root: json::Root,
    /// Buffer 0, padded to a multiple of 4 bytes.
    pub bin: Vec<u8>,
    /// Things the export left out or changed, in words (bones missing from the skeleton,
    /// zero quaternions, ...).
    pub warnings: Vec<String>,
}

/// The frame-slot times `retroanim pose --every-frame` samples: `0, interval, 2·interval, …`
/// up to the last keyed frame (v2) or the last key (v0). Empty for a non-positive interval.
pub fn every_frame_times(anim: &Animation) -> Vec<f32> {
    frame_slot_count(anim)
        .map(|n| (0..n).map(|f| f as f32 * anim.interval).collect())
        .unwrap_or_default()
}

fn frame_slot_count(anim: &Animation) -> Option<usize> {
    if !(anim.interval > 0.0 && anim.interval.is_finite()) {
        return None;
    }
    let n = if anim.format_version == 0 {
        anim.frames.len() as u64
    } else {
        // `as` saturates; the last keyed frame bounds the count by the file's own bitmap.
        let last = (0.5f32 + anim.duration / anim.interval) as u32;
        u64::from(last.min(anim.frames.last().copied().unwrap_or(0))) + 1
    };
    usize::try_from(n).ok()
}

/// A float as the shortest decimal that reads back as the same f32 (extras are for people and
/// for tools that parse them back into f32).
pub(crate) fn short(x: f32) -> Value {
    if !x.is_finite() {
        return Value::Null;
    }
    x.to_string()
        .parse::<f64>()
        .ok()
        .and_then(serde_json::Number::from_f64)
        .map(Value::Number)
        .unwrap_or(Value::Null)
}

fn extras(v: &Value) -> Result<json::Extras, ExportError> {
    serde_json::value::to_raw_value(v)
        .map(Some)
        .map_err(|e| ExportError::Encode(e.to_string()))
}

/// Keys this close to unit length are kept bit for bit: decoded keys are unit within f32
/// rounding, the validator allows far more, and an import gives them back exactly.
const UNIT_TOLERANCE: f64 = 1e-6;

/// `Some(unit quaternion)` (the key itself when already unit within [`UNIT_TOLERANCE`]), or
/// `None` when the norm is zero (no direction to keep).
fn normalize(q: Quat) -> Option<Quat> {
    let n = q.iter().map(|c| f64::from(*c).powi(2)).sum::<f64>().sqrt();
    if n < 1e-12 {
        return None;
    }
    if (n - 1.0).abs() <= UNIT_TOLERANCE {
        return Some(q);
    }
    Some(q.map(|c| (f64::from(c) / n) as f32))
}

/// Flips each key into the hemisphere of the key before it (dot ≥ 0), so viewers that blend
/// component-wise (Blender's fcurves) or nlerp do not spin the long way (ECOSYSTEM §3.3).
pub fn enforce_continuity(keys: &mut [Quat]) {
    for i in 1..keys.len() {
        let (a, b) = (keys[i - 1], keys[i]);
        let dot: f32 = (0..4).map(|k| a[k] * b[k]).sum();
        if dot < 0.0 {
            keys[i] = b.map(|c| -c);
        }
    }
}

/// What [`sanitize`] changed.
#[derive(Default)]
struct Fixes {
    /// Keys scaled to unit length (off by more than [`UNIT_TOLERANCE`]).
    renormalized: usize,
    /// Zero-length keys, replaced by the identity.
    zero: usize,
}

/// The channel with unit rotation keys (glTF requires them, and the engine's slerp of a
/// non-unit key is not a rotation); NaN or infinite keys are an error.
fn sanitize(c: &Channel, name: &str, fixes: &mut Fixes) -> Result<Channel, ExportError> {
    let bad = |key: usize, what: &'static str| ExportError::NonFiniteKey {
        animation: name.to_string(),
        bone_id: c.bone_id,
        key,
        what,
    };
    if let Some(k) = c
        .rotations
        .iter()
        .position(|q| q.iter().any(|x| !x.is_finite()))
    {
        return Err(bad(k, "rotation"));
    }
    if let Some(t) = &c.translations {
        if let Some(k) = t.iter().position(|v| v.iter().any(|x| !x.is_finite())) {
            return Err(bad(k, "translation"));
        }
    }
    if let Some(t) = &c.scales {
        if let Some(k) = t
            .iter()
            .position(|v| v.iter().any(|x| !x.is_finite() || *x == 0.0))
        {
            return Err(bad(k, "scale (zero or not finite)"));
        }
    }
    let mut out = c.clone();
    for q in &mut out.rotations {
        match normalize(*q) {
            Some(u) => {
                if u != *q {
                    fixes.renormalized += 1;
                }
                *q = u;
            }
            None => {
                fixes.zero += 1;
                *q = IDENTITY;
            }
        }
    }
    Ok(out)
}

struct Builder<'a> {
    root: json::Root,
    bin: Bin,
    joints: &'a [Joint],
    nodes: Vec<json::Index<json::Node>>,
    options: &'a ExportOptions,
    warnings: Vec<String>,
}

/// The local values of one exported channel at every sampler time, in Retro axes.
struct Track {
    joint: usize,
    rotations: Vec<Quat>,
    translations: Option<Vec<Vec3>>,
    /// The engine's local scale of the bone (MP2), one per key.
    scales: Option<Vec<Vec3>>,
}

impl Builder<'_> {
    fn animation(&mut self, src: &AnimationSource<'_>, name: String) -> Result<(), ExportError> {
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
            if c.bone_id == root_bone {
                if self.options.in_place {
                    root_motion = "left out (in place): the root-motion bone keeps its rest pose";
                    continue;
                }
                root_motion = "exported as the root-motion bone's own channels";
            }
            let Some(&joint) = index.get(&c.bone_id) else {
                self.warnings.push(format!(
                    "{name}: bone {} is animated but the skeleton has no such bone; its channel is left out",
                    c.bone_id
                ));
                continue;
            };
            let c = sanitize(c, &name, &mut fixes)?;
            tracks.push(self.track(anim, &c, joint, &times, &name));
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
            t.rotations.resize(times.len(), IDENTITY);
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
        }
        let scale_note = self.file_scales(&mut tracks_ok, times.len(), &name);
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
            // Blends of unit keys are unit within rounding; stored keys pass through unchanged.
            let mut q: Vec<Quat> = t
                .rotations
                .iter()
                .map(|&q| normalize(q).unwrap_or(IDENTITY))
                .collect();
            enforce_continuity(&mut q);
            let out: Vec<[f32; 4]> = q.iter().map(|&q| axis.rotation(q)).collect();
            let output = self.bin.floats(&mut self.root, &out, Use::Other, false);
            let node = self.nodes[t.joint];
            push_channel(
                &mut samplers,
                &mut channels,
                input,
                output,
                node,
                json::animation::Property::Rotation,
            );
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

    /// Turns the engine's MP2 scales into glTF's: in glTF a child inherits its parent's scale,
    /// while the engine scales only a bone's own matrix and its children's offsets (spec §9.3).
    /// So each joint's file scale is its own over its parent's, `s_i ⊘ s_p` (joints under a
    /// scaled parent get a scale channel even without one of their own), which reproduces the
    /// engine's bones exactly when a scaled parent's scale is uniform. Returns the extras note,
    /// or `None` when the animation has no scale.
    fn file_scales(&mut self, tracks: &mut [Track], keys: usize, name: &str) -> Option<String> {
        if tracks.iter().all(|t| t.scales.is_none()) {
            return None;
        }
        let by_joint: HashMap<usize, Vec<Vec3>> = tracks
            .iter()
            .filter_map(|t| t.scales.clone().map(|s| (t.joint, s)))
            .collect();
        let mut sheared = Vec::new();
        for t in tracks.iter_mut() {
            let parent = self.joints[t.joint].parent.and_then(|p| by_joint.get(&p));
            let Some(ps) = parent else { continue };
            let own = t.scales.take().unwrap_or_else(|| vec![[1.0; 3]; keys]);
            let non_uniform = ps
                .iter()
                .any(|s| (s[0] - s[1]).abs() > 1e-6 || (s[1] - s[2]).abs() > 1e-6);
            if non_uniform
                && t.rotations
                    .iter()
                    .any(|q| q[1..].iter().any(|c| c.abs() > 1e-6))
            {
                sheared.push(self.joints[t.joint].id);
            }
            t.scales = Some(
                own.iter()
                    .zip(ps)
                    .map(|(s, p)| [s[0] / p[0], s[1] / p[1], s[2] / p[2]])
                    .collect(),
            );
        }
        if !sheared.is_empty() {
            self.warnings.push(format!(
                "{name}: bones {sheared:?} rotate under a parent with non-uniform scale; glTF's inherited scale shears them, so the bones below them differ from the engine's"
            ));
        }
        Some(
            "each joint's scale is its own over its parent's (the engine does not inherit scale)"
                .into(),
        )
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
                }
            }
        }
    }

    fn mesh(&mut self, skin: json::Index<json::Skin>) -> Option<json::Index<json::Node>> {
        let axis = self.options.up_axis;
        let m = bone_mesh(self.joints);
        if m.positions.is_empty() {
            return None;
        }
        let positions: Vec<[f32; 3]> = m.positions.iter().map(|&p| axis.position(p)).collect();
        let normals: Vec<[f32; 3]> = m.normals.iter().map(|&n| axis.position(n)).collect();
        // One influence per vertex; unused slots are joint 0 with weight 0, as the validator
        // asks (no duplicate used joints, no non-zero joint with zero weight).
        let joints: Vec<[u16; 4]> = m.joint.iter().map(|&j| [j, 0, 0, 0]).collect();
        let weights: Vec<[f32; 4]> = m.joint.iter().map(|_| [1.0, 0.0, 0.0, 0.0]).collect();
        let pos = self
            .bin
            .floats(&mut self.root, &positions, Use::Vertex, true);
        let nor = self
            .bin
            .floats(&mut self.root, &normals, Use::Vertex, false);
        let joi = self.bin.joints(&mut self.root, &joints, self.joints.len());
        let wei = self
            .bin
            .floats(&mut self.root, &weights, Use::Vertex, false);
        let material = self.root.push(json::Material {
            name: Some("bone".into()),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor([0.85, 0.78, 0.62, 1.0]),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(0.7),
                ..Default::default()
            },
            ..Default::default()
        });
        let mut attributes = std::collections::BTreeMap::new();
        use json::mesh::Semantic;
        attributes.insert(Checked::Valid(Semantic::Positions), pos);
        attributes.insert(Checked::Valid(Semantic::Normals), nor);
        attributes.insert(Checked::Valid(Semantic::Joints(0)), joi);
        attributes.insert(Checked::Valid(Semantic::Weights(0)), wei);
        let mesh = self.root.push(json::Mesh {
            extensions: None,
            extras: None,
            name: Some("bones".into()),
            primitives: vec![json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: None,
                indices: None,
                material: Some(material),
                mode: Checked::Valid(json::mesh::Mode::Triangles),
                targets: None,
            }],
            weights: None,
        });
        // Skinned mesh nodes must be scene roots without transforms (validator warnings
        // NODE_SKINNED_MESH_NON_ROOT and NODE_SKINNED_MESH_LOCAL_TRANSFORMS).
        Some(self.root.push(json::Node {
            mesh: Some(mesh),
            skin: Some(skin),
            name: Some("bones".into()),
            ..Default::default()
        }))
    }

    /// The character's own mesh: one primitive per CMDL surface, one material per CMDL
    /// material index (a neutral colour: materials and textures are not converted).
    fn character_mesh(
        &mut self,
        skin: json::Index<json::Skin>,
        model: &CharacterModel<'_>,
        mesh: &SkinnedMesh,
    ) -> Result<json::Index<json::Node>, ExportError> {
        use json::mesh::Semantic;
        let axis = self.options.up_axis;
        let mut materials: std::collections::BTreeMap<u32, json::Index<json::Material>> =
            std::collections::BTreeMap::new();
        let mut used: Vec<u32> = mesh.primitives.iter().map(|p| p.material_index).collect();
        used.sort_unstable();
        used.dedup();
        for m in used {
            let cmdl_material = model
                .cmdl
                .material_sets
                .first()
                .and_then(|set| set.materials.get(m as usize));
            let ex = json!({
                "cmdl_material_index": m,
                "cmdl_material_flags": cmdl_material.map(|x| x.flags),
                "note": "CMDL materials and textures are not converted; a neutral colour keeps the surfaces apart",
            });
            let index = self.root.push(json::Material {
                name: Some(format!("material_{m}")),
                pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                    base_color_factor: json::material::PbrBaseColorFactor([0.8, 0.8, 0.8, 1.0]),
                    metallic_factor: json::material::StrengthFactor(0.0),
                    roughness_factor: json::material::StrengthFactor(0.8),
                    ..Default::default()
                },
                extras: extras(&ex)?,
                ..Default::default()
            });
            materials.insert(m, index);
        }
        let mut primitives = Vec::with_capacity(mesh.primitives.len());
        for p in &mesh.primitives {
            let positions: Vec<[f32; 3]> = p.positions.iter().map(|&v| axis.position(v)).collect();
            let pos = self
                .bin
                .floats(&mut self.root, &positions, Use::Vertex, true);
            let mut attributes = std::collections::BTreeMap::new();
            attributes.insert(Checked::Valid(Semantic::Positions), pos);
            if let Some(normals) = &p.normals {
                let n: Vec<[f32; 3]> = normals.iter().map(|&v| axis.position(v)).collect();
                let nor = self.bin.floats(&mut self.root, &n, Use::Vertex, false);
                attributes.insert(Checked::Valid(Semantic::Normals), nor);
            }
            for (k, (_, _, uv)) in p.uvs.iter().enumerate() {
                let Ok(set) = u32::try_from(k) else { break };
                let acc = self.bin.floats(&mut self.root, uv, Use::Vertex, false);
                attributes.insert(Checked::Valid(Semantic::TexCoords(set)), acc);
            }
            let joi = self
                .bin
                .joints(&mut self.root, &p.joints, self.joints.len());
            attributes.insert(Checked::Valid(Semantic::Joints(0)), joi);
            let wei = self
                .bin
                .floats(&mut self.root, &p.weights, Use::Vertex, false);
            attributes.insert(Checked::Valid(Semantic::Weights(0)), wei);
            let indices = self
                .bin
                .indices(&mut self.root, &p.triangles, p.positions.len());
            let ex = json!({
                "cmdl_surface": p.surface,
                "cmdl_material_index": p.material_index,
                "uv_sources": p.uvs.iter().map(|(t, src, _)| json!({
                    "attribute": format!("TEX{t}"),
                    "array": src.name(),
                })).collect::<Vec<_>>(),
            });
            primitives.push(json::mesh::Primitive {
                attributes,
                extensions: None,
                extras: extras(&ex)?,
                indices: Some(indices),
                material: materials.get(&p.material_index).copied(),
                mode: Checked::Valid(json::mesh::Mode::Triangles),
                targets: None,
            });
        }
        let ex = json!({
            "model_source": model.model_source,
            "skin_source": model.skin_source,
            "skinning": match model.cskr.game() {
                retro_anim::Game::Mp1 => "engine rule (ANIM spec 7): R_b (v - origin_b) + P_b, origin 0 for bone 3 (its inverse bind matrix is the identity); the first 3 weights of the position's CSKR rule, normalised",
                retro_anim::Game::Mp2 => "engine rule (CONTAINERS spec 6.1): R_b (v - origin_b) + P_b with every bone's CINF origin; the rule of a corner through its surface's matrix bank and PNMTXIDX slot; one weight binds fully to its bone, none to the unposed root bone 0, two or three are normalised",
            },
            "winding": "GX triangles reversed to counter-clockwise",
            "empty_surfaces": mesh.empty_surfaces,
        });
        let mesh_index = self.root.push(json::Mesh {
            extensions: None,
            extras: extras(&ex)?,
            name: Some(model.name.to_string()),
            primitives,
            weights: None,
        });
        // A scene root without a transform, as for the bone mesh (validator warnings
        // NODE_SKINNED_MESH_NON_ROOT and NODE_SKINNED_MESH_LOCAL_TRANSFORMS).
        Ok(self.root.push(json::Node {
            mesh: Some(mesh_index),
            skin: Some(skin),
            name: Some(model.name.to_string()),
            ..Default::default()
        }))
    }
}

fn push_channel(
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

/// Builds the document: one joint node per CINF bone (named from the CINF, rest translation
/// `origin − parent origin`, identity rotation), a skin whose inverse bind matrices undo the
/// rest positions, the bone mesh, and one animation per entry of `animations`.
pub fn export(
    cinf: &Cinf,
    animations: &[AnimationSource<'_>],
    options: &ExportOptions,
) -> Result<GltfDocument, ExportError> {
    export_character(cinf, None, animations, options)
}

/// [`export`] with the character's own mesh: with `model`, its CMDL geometry skinned by its
/// CSKR (see [`crate::character`]) takes the bone mesh's place, and the skin's inverse bind
/// matrices are `translate(−skin origin)` (the CINF origin, 0 for bone 3), so the file skins
/// exactly as the engine does. Without `model` this is [`export`].
pub fn export_character(
    cinf: &Cinf,
    model: Option<&CharacterModel<'_>>,
    animations: &[AnimationSource<'_>],
    options: &ExportOptions,
) -> Result<GltfDocument, ExportError> {
    let joints = joints(cinf)?;
    let axis = options.up_axis;
    // Build the geometry first: a bad skin fails before any work is done.
    let skinned = match model {
        Some(m) => Some(crate::character::build(&joints, cinf, m.cmdl, m.cskr)?),
        None => None,
    };
    let mut b = Builder {
        root: json::Root::default(),
        bin: Bin::default(),
        joints: &joints,
        nodes: Vec::new(),
        options,
        warnings: Vec::new(),
    };
    b.root.asset.generator = Some(format!("retro-anim-gltf {}", env!("CARGO_PKG_VERSION")));
    // Joint nodes first, so node i is joint i.
    for j in &joints {
        let translation = axis.position(j.rest);
        let node = b.root.push(json::Node {
            name: Some(j.name.clone()),
            translation: (translation != [0.0; 3]).then_some(translation),
            extras: extras(&json!({ "bone_id": j.id }))?,
            ..Default::default()
        });
        b.nodes.push(node);
    }
    for (i, j) in joints.iter().enumerate() {
        if let Some(p) = j.parent {
            let child = b.nodes[i];
            b.root.nodes[p]
                .children
                .get_or_insert_with(Vec::new)
                .push(child);
        }
    }
    let roots: Vec<json::Index<json::Node>> = joints
        .iter()
        .enumerate()
        .filter(|(_, j)| j.parent.is_none())
        .map(|(i, _)| b.nodes[i])
        .collect();
    // A skin's joints need one common root: gather a forest under a plain node.
    let (scene_roots, skeleton) = if roots.len() == 1 {
        (roots.clone(), roots[0])
    } else {
        let top = b.root.push(json::Node {
            name: Some("skeleton".into()),
            children: Some(roots),
            ..Default::default()
        });
        (vec![top], top)
    };
    let ibms: Vec<[f32; 16]> = joints
        .iter()
        .map(|j| {
            // The character's skin subtracts the engine's skin origin (0 for bone 3); the bone
            // mesh is built around the joints' rest positions.
            let rest = if skinned.is_some() {
                skin_origin_for(cinf.game, cinf, j.id)
            } else {
                j.model.map(|c| c as f32)
            };
            let p = axis.position(rest);
            [
                1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -p[0], -p[1], -p[2],
                1.0,
            ]
        })
        .collect();
    let ibm = b.bin.floats(&mut b.root, &ibms, Use::Other, false);
    let skin = b.root.push(json::Skin {
        extensions: None,
        extras: None,
        inverse_bind_matrices: Some(ibm),
        joints: b.nodes.clone(),
        name: Some("skeleton".into()),
        skeleton: Some(skeleton),
    });
    let mut scene_nodes = scene_roots;
    let mut mesh_kind = "none";
    if let (Some(m), Some(sk)) = (model, &skinned) {
        b.warnings.extend(sk.warnings.iter().cloned());
        scene_nodes.push(b.character_mesh(skin, m, sk)?);
        mesh_kind = "character";
    } else if options.bone_mesh {
        if joints.len() > usize::from(u16::MAX) + 1 {
            b.warnings.push(format!(
                "{} bones are more than a 16-bit joint index holds; no bone mesh",
                joints.len()
            ));
        } else if let Some(mesh_node) = b.mesh(skin) {
            scene_nodes.push(mesh_node);
            mesh_kind = "bones";
        }
    }
    let mut used: HashSet<String> = HashSet::new();
    for src in animations {
        // Blender makes one action per name: keep names unique.
        let mut name = src.name.clone();
        let mut n = 2;
        while used.contains(&name) {
            name = format!("{}_{n}", src.name);
            n += 1;
        }
        used.insert(name.clone());
        b.animation(src, name)?;
    }
    b.root.push(json::Scene {
        extensions: None,
        extras: None,
        name: Some("retroanim".into()),
        nodes: scene_nodes,
    });
    b.root.scene = Some(json::Index::new(0));
    b.root.extras = extras(&json!({
        "generator": "retroanim",
        "skeleton_source": options.skeleton_source,
        "up_axis": axis.label(),
        "source_axes": "Metroid Prime model space: right-handed, Z up, +Y forward",
        "root_motion_bone": cinf.game.root_bone(),
        "bone_ids": joints.iter().map(|j| j.id).collect::<Vec<_>>(),
        "mesh": mesh_kind,
        "model_source": model.and_then(|m| m.model_source),
        "skin_source": model.and_then(|m| m.skin_source),
    }))?;
    let mut bin = b.bin.data;
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    b.root.push(json::Buffer {
        byte_length: USize64::from(bin.len()),
        name: None,
        uri: None,
        extensions: None,
        extras: None,
    });
    Ok(GltfDocument {
        root: b.root,
        bin,
        warnings: b.warnings,
    })
}

impl GltfDocument {
    /// The document as one binary `.glb` (framed by the gltf crate: header, JSON chunk padded
    /// with spaces, BIN chunk padded with zeros, both 4-byte aligned).
    pub fn to_glb(&self) -> Result<Vec<u8>, ExportError> {
        let json = self
            .root
            .to_vec()
            .map_err(|e| ExportError::Encode(e.to_string()))?;
        // The container's lengths are 32-bit: the 12-byte header, two 8-byte chunk headers and
        // the padded chunks must fit.
        let length = [json.len(), self.bin.len()]
            .iter()
            .try_fold(12usize, |n, &c| {
                n.checked_add(8)?
                    .checked_add(c.checked_next_multiple_of(4)?)
            })
            .and_then(|n| u32::try_from(n).ok())
            .ok_or(ExportError::TooLarge)?;
        let glb = gltf::binary::Glb {
            header: gltf::binary::Header {
                magic: *b"glTF",
                version: 2,
                length,
            },
            json: json.into(),
            bin: Some(self.bin.as_slice().into()),
        };
        glb.to_vec().map_err(|e| ExportError::Encode(e.to_string()))
    }

    /// The document as `.gltf` JSON text whose buffer lives in a separate file named `bin_uri`
    /// beside it (any file name: it is percent-encoded into a relative URI here), and that
    /// file's bytes.
    pub fn to_gltf(&self, bin_uri: &str) -> Result<(String, Vec<u8>), ExportError> {
        let mut root = self.root.clone();
        if let Some(buf) = root.buffers.first_mut() {
            buf.uri = Some(crate::buffer::encode_uri_path(bin_uri));
        }
        let text = root
            .to_string_pretty()
            .map_err(|e| ExportError::Encode(e.to_string()))?;
        Ok((text, self.bin.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn continuity_flips_into_the_previous_hemisphere() {
        let mut k = vec![
            [1.0, 0.0, 0.0, 0.0],
            [-0.9, 0.0, 0.0, -0.43589],
            [0.8, 0.0, 0.0, 0.6],
        ];
        enforce_continuity(&mut k);
        assert_eq!(k[1], [0.9, 0.0, 0.0, 0.43589]);
        assert_eq!(k[2], [0.8, 0.0, 0.0, 0.6]);
    }

    #[test]
    fn normalize_handles_zero_and_scales() {
        assert_eq!(normalize([0.0; 4]), None);
        assert_eq!(normalize([2.0, 0.0, 0.0, 0.0]), Some([1.0, 0.0, 0.0, 0.0]));
        // Unit within f32 rounding: kept bit for bit.
        let q = [0.117_178_41, 0.667_317_3, -0.725_640_4, 0.120_012_21];
        assert_eq!(normalize(q), Some(q));
    }

    #[test]
    fn glb_frames_the_json_and_the_buffer() {
        let mut root = json::Root::default();
        root.asset.generator = Some("x".into()); // an odd JSON length, to be padded
        let doc = GltfDocument {
            root,
            bin: vec![1, 2, 3, 4, 5, 6, 7, 8],
            warnings: Vec::new(),
        };
        let glb = doc.to_glb().unwrap();
        let js = doc.root.to_vec().unwrap();
        let padded = js.len().next_multiple_of(4);
        assert_ne!(padded, js.len());
        assert_eq!(&glb[..8], b"glTF\x02\0\0\0");
        assert_eq!(glb.len(), 12 + 8 + padded + 8 + 8);
        assert_eq!(glb[8..12], (glb.len() as u32).to_le_bytes());
        assert_eq!(glb[12..16], (padded as u32).to_le_bytes());
        assert_eq!(&glb[16..20], b"JSON");
        assert_eq!(&glb[20..20 + js.len()], &js[..]);
        assert!(glb[20 + js.len()..20 + padded].iter().all(|&b| b == b' '));
        let bin = &glb[20 + padded..];
        assert_eq!(bin[..4], 8u32.to_le_bytes());
        assert_eq!(&bin[4..8], b"BIN\0");
        assert_eq!(&bin[8..], &doc.bin[..]);
        let back = gltf::binary::Glb::from_slice(&glb).unwrap();
        assert_eq!(back.bin.as_deref(), Some(&doc.bin[..]));
    }

    #[test]
    fn short_floats_read_back_as_the_same_f32() {
        let x = 1.0f32 / 30.0;
        let v = short(x);
        assert_eq!(v.to_string(), "0.033333335");
        assert_eq!(v.as_f64().unwrap() as f32, x);
        assert_eq!(short(f32::NAN), Value::Null);
    }
}
