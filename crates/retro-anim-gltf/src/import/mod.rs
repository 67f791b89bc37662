//! glTF → decoded animation on a CINF skeleton (the way back into the game).
//!
//! Joints are matched to CINF bones (our exporter's `bone_id` extras, a rename map, then names,
//! case-insensitively). Samplers (LINEAR, STEP, CUBICSPLINE) are evaluated on the key interval.
//! The engine's convention is identity rest rotations and translations as absolute offsets from
//! the parent joint (spec §7), so joint transforms are taken relative to the glTF rest pose in
//! model space: `W · W_rest⁻¹ = R · diag(s)` (Echoes' scale `s` along the bone's axes, whatever
//! frame the joint uses), `P` = the joint's world position; engine locals follow from the CINF
//! hierarchy. Files whose joints already follow that convention (ours) are read
//! directly, which keeps keys bit-exact.
//!
//! What Blender's exporter adds is handled there too: joints with Blender's rest rotations
//! (its bone heuristics) and an armature node above them go through the model-space
//! conversion; its unit scale channels on every bone are ignored, while real scaling, which
//! MP1 bones cannot store, still moves the joints below it to where the glTF shows them; names
//! longer than Blender's 63 bytes come back cut short and are matched by that cut form. Keys
//! are kept in one hemisphere, since the engine's slerp does not take the short way.

mod joints;
mod keys;
mod tracks;

use crate::axis::UpAxis;
use crate::buffer::{resolve_uri, BufferUri};
use crate::read::contained;
use joints::Rig;
use retro_anim::cinf::Cinf;
use retro_anim::{Animation, Channel};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use tracks::{continuous, read_tracks};

/// Why an import failed.
#[derive(Debug, Clone, PartialEq)]
pub enum ImportError {
    /// The file is not glTF/GLB the reader accepts.
    Gltf(String),
    /// The file is one of the game's own formats (an ANIM given where a glTF was wanted).
    GameFile(retro_anim::detect::Format),
    /// A buffer could not be loaded.
    Buffer(String),
    /// The file has no animation (or not the one asked for).
    NoAnimation(String),
    /// No joint matches a bone of the skeleton.
    NoMatchingJoints(String),
    /// A key or time is NaN or infinite, or times go backwards.
    BadKeys(String),
    /// Anything else that makes the input unusable.
    Invalid(String),
    /// The file breaks a rule of glTF that reading it relies on, or the glTF reader failed on
    /// it.
    Malformed {
        /// Where: the JSON path of the field (`animations[0].channels[1].target.path`), a
        /// header byte, or the reading step when the field is not known.
        field: String,
        /// What is wrong with it.
        message: String,
    },
}

impl fmt::Display for ImportError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ImportError::Gltf(s) => write!(f, "not a readable glTF file: {s}"),
            ImportError::GameFile(found) => {
                write!(f, "this is {}, not a glTF file", found.description())
            }
            ImportError::Buffer(s) => write!(f, "cannot load buffer: {s}"),
            ImportError::NoAnimation(s)
            | ImportError::NoMatchingJoints(s)
            | ImportError::BadKeys(s)
            | ImportError::Invalid(s) => f.write_str(s),
            ImportError::Malformed { field, message } => {
                write!(f, "malformed glTF file: {field}: {message}")
            }
        }
    }
}

impl std::error::Error for ImportError {}

/// What to import and how.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// Frames per second to resample at; `None` takes the file's `key_interval` extras (our
    /// exporter writes them), else 30.
    pub fps: Option<f64>,
    /// Renames: glTF joint name (case-insensitive) → CINF bone name or id.
    pub map: HashMap<String, String>,
    /// The file's up axis; `None` reads our exporter's `up_axis` extras, else Y (glTF's and
    /// Blender's convention).
    pub up_axis: Option<UpAxis>,
    /// Which of the file's animations to read.
    pub pick: Pick,
}

/// Which animations of a glTF file [`import`] reads.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum Pick {
    /// The file's only animation (an error naming them when it has several).
    #[default]
    Only,
    /// The first animation of this name.
    Named(String),
    /// Every animation.
    All,
}

impl Pick {
    /// From a front end's "animation NAME" and "all" choices (a name wins).
    pub fn from_choice(name: Option<&str>, all: bool) -> Self {
        match name {
            Some(n) => Pick::Named(n.to_string()),
            None if all => Pick::All,
            None => Pick::Only,
        }
    }
}

/// One imported animation.
#[derive(Debug, Clone)]
pub struct ImportedAnimation {
    /// The glTF animation's name (or `animation_N`).
    pub name: String,
    /// The decoded form, ready for the encoder.
    pub animation: Animation,
    /// glTF joints that match no CINF bone.
    pub unmapped_joints: Vec<String>,
    /// CINF bones no joint drives (they keep the rest pose).
    pub unmapped_bones: Vec<(u32, String)>,
    /// How the file was read.
    pub notes: Vec<String>,
}

/// Loads an external buffer's bytes. It is given the file's path relative to the glTF's
/// folder, already percent-decoded and checked (no scheme, not absolute, no `..`); `data:` URIs
/// never reach it. [`folder_loader`] reads the files beside a `.gltf`.
pub type UriLoader<'a> = dyn Fn(&str) -> Result<Vec<u8>, String> + 'a;

/// A [`UriLoader`] that reads buffers from the folder of the `.gltf` file at `gltf_path`,
/// refusing any file that resolves (through links) outside that folder.
pub fn folder_loader(gltf_path: &Path) -> impl Fn(&str) -> Result<Vec<u8>, String> {
    let base = match gltf_path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    move |rel: &str| {
        let path = base.join(rel);
        let inside = match (std::fs::canonicalize(&base), std::fs::canonicalize(&path)) {
            (Ok(b), Ok(p)) => p.starts_with(b),
            (_, Err(e)) | (Err(e), _) => return Err(format!("{}: {e}", path.display())),
        };
        if !inside {
            return Err(format!(
                "{}: leads outside the glTF's folder (a link?)",
                path.display()
            ));
        }
        std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// The animations of a glTF document, by name, for `--animation`.
pub fn animation_names(bytes: &[u8]) -> Result<Vec<String>, ImportError> {
    let doc = crate::read::parse(bytes)?;
    Ok(doc.animations().map(|a| anim_name(&a)).collect())
}

fn anim_name(a: &gltf::Animation<'_>) -> String {
    a.name()
        .map(str::to_string)
        .unwrap_or_else(|| format!("animation_{}", a.index()))
}

fn load_buffers(doc: &gltf::Gltf, load: &UriLoader<'_>) -> Result<Vec<Vec<u8>>, ImportError> {
    let mut out = Vec::new();
    for b in doc.buffers() {
        let data = match b.source() {
            gltf::buffer::Source::Bin => doc
                .blob
                .clone()
                .ok_or_else(|| ImportError::Buffer("the GLB has no BIN chunk".into()))?,
            gltf::buffer::Source::Uri(uri) => {
                match resolve_uri(uri).map_err(ImportError::Buffer)? {
                    BufferUri::Data(bytes) => bytes,
                    BufferUri::File(rel) => load(&rel).map_err(ImportError::Buffer)?,
                }
            }
        };
        if data.len() < b.length() {
            return Err(ImportError::Buffer(format!(
                "buffer {} holds {} bytes, the file says {}",
                b.index(),
                data.len(),
                b.length()
            )));
        }
        out.push(data);
    }
    Ok(out)
}

/// Imports the animations [`ImportOptions::pick`] names.
pub fn import(
    bytes: &[u8],
    load: &UriLoader<'_>,
    cinf: &Cinf,
    opts: &ImportOptions,
) -> Result<Vec<ImportedAnimation>, ImportError> {
    let doc = crate::read::parse(bytes)?;
    let anims: Vec<gltf::Animation<'_>> = doc.animations().collect();
    let picked = pick(&anims, &opts.pick)?;
    let buffers = load_buffers(&doc, load)?;
    let axis = opts.up_axis.unwrap_or_else(|| file_up_axis(&doc));
    let rig = Rig::new(&doc, cinf, opts, axis)?;
    picked
        .into_iter()
        .map(|anim| import_one(anim, &buffers, &rig, opts.fps))
        .collect()
}

/// The animations `pick` names, or why there are none.
fn pick<'a, 'd>(
    anims: &'a [gltf::Animation<'d>],
    pick: &Pick,
) -> Result<Vec<&'a gltf::Animation<'d>>, ImportError> {
    let names = || anims.iter().map(anim_name).collect::<Vec<_>>().join(", ");
    match pick {
        _ if anims.is_empty() => Err(ImportError::NoAnimation("the file has no animation".into())),
        // Names need not be unique in glTF: the first one of that name is the one asked for.
        Pick::Named(n) => match anims.iter().find(|a| anim_name(a) == *n) {
            Some(a) => Ok(vec![a]),
            None => Err(ImportError::NoAnimation(format!(
                "no animation named \"{n}\"; the file has: {}",
                names()
            ))),
        },
        Pick::All => Ok(anims.iter().collect()),
        Pick::Only if anims.len() == 1 => Ok(anims.iter().collect()),
        Pick::Only => Err(ImportError::NoAnimation(format!(
            "the file has {} animations ({}); pick one with --animation NAME or use --all",
            anims.len(),
            names()
        ))),
    }
}

/// Our exporter's `up_axis` extras (on the scene, else the root), else Y.
fn file_up_axis(doc: &gltf::Gltf) -> UpAxis {
    let extras = doc
        .scenes()
        .next()
        .and_then(|s| s.extras().as_ref().map(|e| e.get().to_string()))
        .or_else(|| doc.as_json().extras.as_ref().map(|e| e.get().to_string()))
        .and_then(|e| serde_json::from_str::<serde_json::Value>(&e).ok())
        .unwrap_or(serde_json::Value::Null);
    match extras["up_axis"].as_str() {
        Some("Z") => UpAxis::Z,
        _ => UpAxis::Y,
    }
}

/// Seconds per frame: the caller's frame rate, else our exporter's exact `key_interval`
/// extras, else 30 fps.
fn key_interval(fps: Option<f64>, extras: &serde_json::Value) -> Result<f32, ImportError> {
    let from_extras = extras["key_interval"]
        .as_f64()
        // As the f32 it becomes: a tiny double would round to 0.
        .map(|i| i as f32)
        .filter(|i| i.is_finite() && *i > 0.0);
    match (fps, from_extras) {
        (Some(fps), _) => {
            if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
                return Err(ImportError::Invalid(format!(
                    "{fps} frames per second: the rate must be above 0 and at most 1000"
                )));
            }
            Ok((1.0 / fps) as f32)
        }
        (None, Some(i)) => Ok(i),
        (None, None) => Ok(1.0 / 30.0),
    }
}

/// One glTF animation resampled at every frame onto the CINF's bones.
fn import_one(
    anim: &gltf::Animation<'_>,
    buffers: &[Vec<u8>],
    rig: &Rig<'_>,
    fps: Option<f64>,
) -> Result<ImportedAnimation, ImportError> {
    let cinf = rig.cinf;
    let tracks = contained("reading the animation samplers", || {
        read_tracks(anim, buffers, cinf.game)
    })?;
    let mut notes = tracks.notes.clone();
    let (first, end) = tracks.span();
    // MP1 bones do not scale, so there scaling the joints below is kept through world
    // positions (the general path); MP2 bones scale, as our exporter writes them.
    let mp2 = cinf.game == retro_anim::Game::Mp2;
    let direct = rig.direct_rest && (mp2 || tracks.scale.is_empty());
    let extras = anim
        .extras()
        .as_ref()
        .and_then(|e| serde_json::from_str::<serde_json::Value>(e.get()).ok())
        .unwrap_or(serde_json::Value::Null);
    let interval = key_interval(fps, &extras)?;
    let fps = 1.0 / f64::from(interval);
    let last = (f64::from(end) / f64::from(interval)).round();
    if last > 65534.0 {
        return Err(ImportError::Invalid(format!(
            "{end} s at {fps} fps is more frames than an ANIM holds"
        )));
    }
    if first.is_finite() && first > interval / 2.0 {
        // Blender's actions start at frame 1 unless told otherwise.
        notes.push(format!(
            "the first key is at {first} s: the frames before it hold its pose"
        ));
    }
    let last = last.max(1.0) as u32;
    let frames: Vec<u32> = (0..=last).collect();
    let times: Vec<f32> = frames.iter().map(|&f| f as f32 * interval).collect();

    let mut keys = if direct {
        notes.push("joints follow the engine's rest convention: keys read directly".into());
        rig.direct_keys(&tracks, &times, mp2)
    } else {
        rig.check_model_space_work(times.len()).map_err(|limit| {
            ImportError::Invalid(format!("animation \"{}\": {limit}", anim_name(anim)))
        })?;
        notes.push(
            "joints have their own rest pose: transforms taken relative to it in model space"
                .into(),
        );
        rig.model_space_keys(&tracks, &times, mp2)
    };
    let animated: Vec<u32> = rig
        .order
        .iter()
        .copied()
        .filter(|&id| keys.animates(id))
        .collect();
    let channels: Vec<Channel> = animated
        .into_iter()
        .map(|id| Channel {
            bone_id: id,
            rotations: continuous(
                keys.rotations
                    .remove(&id)
                    .unwrap_or_else(|| vec![[1.0, 0.0, 0.0, 0.0]; frames.len()]),
            ),
            translations: keys.translations.remove(&id),
            scales: keys.scales.remove(&id),
            ..Channel::default()
        })
        .collect();
    if channels.is_empty() {
        return Err(ImportError::NoMatchingJoints(format!(
            "animation \"{}\" animates none of the matched joints",
            anim_name(anim)
        )));
    }
    Ok(ImportedAnimation {
        name: anim_name(anim),
        animation: Animation {
            format_version: 2,
            duration: last as f32 * interval,
            interval,
            root_bone_id: cinf.game.root_bone(),
            evnt_id: extras["evnt_id"]
                .as_u64()
                .and_then(|v| u32::try_from(v).ok())
                .unwrap_or(0),
            looping: Some(extras["looping"].as_bool().unwrap_or(false)),
            frames,
            channels,
            game: cinf.game,
        },
        unmapped_joints: rig.unmapped_joints.clone(),
        unmapped_bones: rig.unmapped_bones.clone(),
        notes,
    })
}
