//! ANIM + CINF (+ EVNT) (+ CMDL + CSKR) → one glTF document: joints, skin, the bone mesh or the
//! character's skinned mesh, one animation per ANIM.

mod animation;
mod keys;
mod mesh;
mod scale;

pub use keys::enforce_continuity;

use crate::axis::UpAxis;
use crate::buffer::{Bin, Use};
use crate::character::CharacterModel;
use crate::skeleton::{joints, Joint};
use crate::ExportError;
use gltf_json as json;
use json::validation::USize64;
use retro_anim::animation::Animation;
use retro_anim::cinf::Cinf;
use retro_anim::cskr::skin_origin_for;
use retro_anim::evnt::Evnt;
use retro_anim::{DecodeMode, Game};
use retro_anim::{Quat, Vec3};
use serde_json::{json, Value};
use std::collections::HashSet;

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

struct Builder<'a> {
    root: json::Root,
    bin: Bin,
    joints: &'a [Joint],
    nodes: Vec<json::Index<json::Node>>,
    /// Echoes' scale helper joints (see `scale.rs`), the skin's last joints in this order.
    helpers: Vec<scale::Helper>,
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
    /// Only the scale is exported (an in-place root, or a bone the file leaves alone under a
    /// scaled parent); `rotations` is empty.
    scale_only: bool,
}

/// A note for each file of another game than the skeleton's (loose files of both games, say):
/// each is read as its own game and posed the skeleton's way, which neither game does.
fn mixed_games(
    cinf: &Cinf,
    model: Option<&CharacterModel<'_>>,
    animations: &[AnimationSource<'_>],
    options: &ExportOptions,
) -> Vec<String> {
    let skeleton = match &options.skeleton_source {
        Some(s) => format!("the skeleton ({s})"),
        None => "the skeleton".to_string(),
    };
    let note = |what: String, game: Game| {
        format!(
            "{what} is a {} file, {skeleton} a {} one: neither game plays them together",
            game.title(),
            cinf.game.title()
        )
    };
    let mut notes: Vec<String> = animations
        .iter()
        .filter(|a| a.animation.game != cinf.game)
        .map(|a| {
            let what = if a.source.is_empty() || a.source == a.name {
                a.name.clone()
            } else {
                format!("{}: {}", a.name, a.source)
            };
            note(what, a.animation.game)
        })
        .collect();
    if let Some(m) = model {
        for (game, source, what) in [
            (m.cmdl.game, m.model_source, "the model"),
            (m.cskr.game(), m.skin_source, "the skin"),
        ] {
            if game != cinf.game {
                notes.push(note(
                    format!("{}: {}", m.name, source.unwrap_or(what)),
                    game,
                ));
            }
        }
    }
    notes
}

/// Builds the document: one joint node per CINF bone (named from the CINF, rest translation
/// `origin − parent origin`, identity rotation), Echoes' scale helper joints where the
/// animations need them (after the CINF's in the skin), a skin whose inverse bind matrices
/// undo the rest positions, the bone mesh, and one animation per entry of `animations`.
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
        helpers: Vec::new(),
        options,
        warnings: mixed_games(cinf, model, animations, options),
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
    b.add_scale_helpers(cinf, animations)?;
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
    let skin_joints = joints
        .iter()
        .chain(b.helpers.iter().map(|h| &joints[h.joint]));
    let ibms: Vec<[f32; 16]> = skin_joints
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
        joints: b
            .nodes
            .iter()
            .copied()
            .chain(b.helpers.iter().map(|h| h.node))
            .collect(),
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
