//! glTF → decoded animation on a CINF skeleton (the way back into the game).
//!
//! Joints are matched to CINF bones (our exporter's `bone_id` extras, a rename map, then names,
//! case-insensitively). Samplers (LINEAR, STEP, CUBICSPLINE) are evaluated on the key interval.
//! The engine's convention is identity rest rotations and translations as absolute offsets from
//! the parent joint (spec §7), so joint transforms are taken relative to the glTF rest pose in
//! model space: `R = W · W_rest⁻¹`, `P` = the joint's world position; engine locals follow from
//! the CINF hierarchy. Files whose joints already follow that convention (ours) are read
//! directly, which keeps keys bit-exact.
//!
//! What Blender's exporter adds is handled there too: joints with Blender's rest rotations
//! (its bone heuristics) and an armature node above them go through the model-space
//! conversion; its unit scale channels on every bone are ignored, while real scaling, which
//! MP1 bones cannot store, still moves the joints below it to where the glTF shows them; names
//! longer than Blender's 63 bytes come back cut short and are matched by that cut form. Keys
//! are kept in one hemisphere, since the engine's slerp does not take the short way.

use crate::axis::UpAxis;
use crate::buffer::{resolve_uri, BufferUri};
use crate::read::{check_accessor, contained};
use glam::{DMat3, DMat4, DQuat, DVec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::animation::util::ReadOutputs;
use gltf::animation::{Interpolation as GInterp, Property};
use retro_anim::cinf::Cinf;
use retro_anim::pose::bone_order;
use retro_anim::{Animation, Channel};
use retro_anim::{Quat, Vec3};
use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

/// Why an import failed.
#[derive(Debug, Clone, PartialEq)]
pub enum ImportError {
    /// The file is not glTF/GLB the reader accepts.
    Gltf(String),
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

/// A sampled property: key times and values (CUBICSPLINE: in-tangent, value, out-tangent per
/// key).
#[derive(Debug, Clone)]
struct Track<const N: usize> {
    times: Vec<f32>,
    values: Vec<[f32; N]>,
    interp: GInterp,
}

impl<const N: usize> Track<N> {
    fn check(&self, what: &str) -> Result<(), ImportError> {
        let per = if self.interp == GInterp::CubicSpline {
            3
        } else {
            1
        };
        if self.times.is_empty() || self.values.len() != per * self.times.len() {
            return Err(ImportError::BadKeys(format!(
                "{what}: {} times but {} values",
                self.times.len(),
                self.values.len()
            )));
        }
        if self.times.iter().any(|t| !t.is_finite())
            || self.values.iter().flatten().any(|v| !v.is_finite())
        {
            return Err(ImportError::BadKeys(format!(
                "{what}: NaN or infinite keys"
            )));
        }
        if self.times.windows(2).any(|w| w[1] < w[0]) {
            return Err(ImportError::BadKeys(format!("{what}: times go backwards")));
        }
        Ok(())
    }

    /// The key value (CUBICSPLINE: the middle of the triplet).
    fn value(&self, i: usize) -> [f32; N] {
        let i = if self.interp == GInterp::CubicSpline {
            3 * i + 1
        } else {
            i
        };
        self.values.get(i).copied().unwrap_or([0.0; N])
    }

    /// Segment and fraction at `t`; `None` when `t` hits a key exactly (or lies outside).
    fn locate(&self, t: f32) -> Result<usize, (usize, f64)> {
        let n = self.times.len();
        if t <= self.times[0] {
            return Ok(0);
        }
        if t >= self.times[n - 1] {
            return Ok(n - 1);
        }
        // First key time above t.
        let hi = self.times.partition_point(|&x| x <= t);
        let lo = hi - 1;
        if self.times[lo] == t {
            return Ok(lo);
        }
        let span = f64::from(self.times[hi]) - f64::from(self.times[lo]);
        let s = if span > 0.0 {
            (f64::from(t) - f64::from(self.times[lo])) / span
        } else {
            0.0
        };
        Err((lo, s))
    }

    fn sample_vec(&self, t: f32) -> [f32; N] {
        match self.locate(t) {
            Ok(i) => self.value(i),
            Err((lo, s)) => match self.interp {
                GInterp::Step => self.value(lo),
                GInterp::Linear => {
                    let (a, b) = (self.value(lo), self.value(lo + 1));
                    core::array::from_fn(|j| {
                        (f64::from(a[j]) + (f64::from(b[j]) - f64::from(a[j])) * s) as f32
                    })
                }
                GInterp::CubicSpline => self.hermite(lo, s),
            },
        }
    }

    fn hermite(&self, lo: usize, s: f64) -> [f32; N] {
        let td = f64::from(self.times[lo + 1]) - f64::from(self.times[lo]);
        let v0 = self.values[3 * lo + 1];
        let b0 = self.values[3 * lo + 2];
        let a1 = self.values[3 * (lo + 1)];
        let v1 = self.values[3 * (lo + 1) + 1];
        let (s2, s3) = (s * s, s * s * s);
        core::array::from_fn(|j| {
            ((2.0 * s3 - 3.0 * s2 + 1.0) * f64::from(v0[j])
                + (s3 - 2.0 * s2 + s) * td * f64::from(b0[j])
                + (-2.0 * s3 + 3.0 * s2) * f64::from(v1[j])
                + (s3 - s2) * td * f64::from(a1[j])) as f32
        })
    }
}

/// glTF rotation (x, y, z, w) at `t`: LINEAR is a shortest-path slerp, as the glTF spec says.
fn sample_rotation(track: &Track<4>, t: f32) -> [f32; 4] {
    let q = match (track.interp, track.locate(t)) {
        (_, Ok(i)) => return track.value(i),
        (GInterp::Linear, Err((lo, s))) => {
            let a = to_dquat(track.value(lo));
            let b = to_dquat(track.value(lo + 1));
            let b = if a.dot(b) < 0.0 { -b } else { b };
            let r = a.slerp(b, s);
            [r.x as f32, r.y as f32, r.z as f32, r.w as f32]
        }
        _ => track.sample_vec(t),
    };
    let n = q.iter().map(|v| f64::from(*v).powi(2)).sum::<f64>().sqrt();
    if n > 0.0 {
        q.map(|v| (f64::from(v) / n) as f32)
    } else {
        [0.0, 0.0, 0.0, 1.0]
    }
}

fn to_dquat(q: [f32; 4]) -> DQuat {
    let q = DQuat::from_xyzw(
        f64::from(q[0]),
        f64::from(q[1]),
        f64::from(q[2]),
        f64::from(q[3]),
    );
    let l = q.length();
    if l > 0.0 {
        q / l
    } else {
        DQuat::IDENTITY
    }
}

/// The swizzle's inverse for rotations: glTF (x, y, z, w) → Retro (w, x, y, z).
fn rotation_to_model(axis: UpAxis, q: [f32; 4]) -> Quat {
    let [x, y, z, w] = q;
    match axis {
        UpAxis::Y => [w, x, -z, y],
        UpAxis::Z => [w, x, y, z],
    }
}

/// glTF axes → Retro axes as a matrix (the inverse of the exporter's swizzle).
fn basis(axis: UpAxis) -> DMat3 {
    match axis {
        // (x, y, z)_gltf = (x, z, −y)_retro, so retro = (x, −z, y)_gltf.
        UpAxis::Y => DMat3::from_cols(
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
            DVec3::new(0.0, -1.0, 0.0),
        ),
        UpAxis::Z => DMat3::IDENTITY,
    }
}

/// The sampled properties of one animation, by node index, and notes on what was skipped.
struct Tracks {
    rot: HashMap<usize, Track<4>>,
    tra: HashMap<usize, Track<3>>,
    /// Only scale tracks with a key away from unit scale (Blender writes unit ones for every
    /// bone).
    scale: HashMap<usize, Track<3>>,
    notes: Vec<String>,
}

/// The general path evaluates every node at or above a joint at every frame; real rigs (a few
/// hundred nodes, at most 65535 frames) stay far below this, a crafted node chain need not.
const MAX_NODE_FRAMES: usize = 20_000_000;

/// Scale factors this close to 1 are float noise (Blender's rest scales are 0.99999994).
const UNIT_SCALE_TOLERANCE: f32 = 1e-5;

fn read_tracks(
    anim: &gltf::Animation<'_>,
    buffers: &[Vec<u8>],
    game: retro_anim::Game,
) -> Result<Tracks, ImportError> {
    let mut rot = HashMap::new();
    let mut tra = HashMap::new();
    let mut scale = HashMap::new();
    let mut notes = Vec::new();
    let name = anim_name(anim);
    for ch in anim.channels() {
        let node = ch.target().node();
        let what = format!(
            "animation \"{name}\", node \"{}\"",
            node.name().unwrap_or("?")
        );
        let property = ch.target().property();
        if property == Property::MorphTargetWeights {
            notes.push(format!("{what}: morph weights ignored"));
            continue;
        }
        // What the crate's readers take for granted.
        let sampler = ch.sampler();
        check_accessor(
            &sampler.input(),
            buffers,
            Dimensions::Scalar,
            &[DataType::F32],
        )?;
        let (dimensions, types) = match property {
            Property::Rotation => (
                Dimensions::Vec4,
                &[
                    DataType::F32,
                    DataType::I8,
                    DataType::U8,
                    DataType::I16,
                    DataType::U16,
                ][..],
            ),
            _ => (Dimensions::Vec3, &[DataType::F32][..]),
        };
        check_accessor(&sampler.output(), buffers, dimensions, types)?;
        let reader = ch.reader(|b| buffers.get(b.index()).map(|v| v.as_slice()));
        let times: Vec<f32> = reader
            .read_inputs()
            .ok_or_else(|| ImportError::BadKeys(format!("{name}: a sampler has no input")))?
            .collect();
        let interp = sampler.interpolation();
        match reader.read_outputs() {
            Some(ReadOutputs::Rotations(r)) => {
                let t = Track {
                    times,
                    values: r.into_f32().collect(),
                    interp,
                };
                t.check(&what)?;
                rot.insert(node.index(), t);
            }
            Some(ReadOutputs::Translations(v)) => {
                let t = Track {
                    times,
                    values: v.collect(),
                    interp,
                };
                t.check(&what)?;
                tra.insert(node.index(), t);
            }
            Some(ReadOutputs::Scales(v)) => {
                let t = Track {
                    times,
                    values: v.collect(),
                    interp,
                };
                t.check(&what)?;
                // Unit scale keys change nothing; only real scaling is worth a note.
                let scaled = t
                    .values
                    .iter()
                    .flatten()
                    .any(|c| (c - 1.0).abs() > UNIT_SCALE_TOLERANCE);
                if scaled {
                    if game == retro_anim::Game::Mp1 {
                        notes.push(format!(
                            "{what}: scale keys dropped (MP1 bones do not scale); the positions \
                             they give the joints below are kept"
                        ));
                    }
                    scale.insert(node.index(), t);
                }
            }
            Some(ReadOutputs::MorphTargetWeights(_)) => {
                notes.push(format!("{what}: morph weights ignored"));
            }
            None => {
                return Err(ImportError::BadKeys(format!(
                    "{what}: unreadable output accessor"
                )))
            }
        }
    }
    Ok(Tracks {
        rot,
        tra,
        scale,
        notes,
    })
}

/// Each key flipped into the hemisphere of the key before it: q and −q are the same
/// rotation, and glTF's LINEAR takes the short way between them, but the engine's slerp does
/// not (spec §4.7), so a sign change between frames would spin the bone the long way round.
fn continuous(mut keys: Vec<Quat>) -> Vec<Quat> {
    for i in 1..keys.len() {
        let (a, b) = (keys[i - 1], keys[i]);
        if (0..4).map(|k| a[k] * b[k]).sum::<f32>() < 0.0 {
            keys[i] = b.map(|c| -c);
        }
    }
    keys
}

/// Blender keeps at most this many bytes of a name (`MAX_NAME` − 1): longer joint names come
/// back from it cut short.
const BLENDER_NAME_BYTES: usize = 63;

/// `name` cut to Blender's name length, at a character boundary as Blender cuts UTF-8.
fn blender_truncated(name: &str) -> &str {
    let mut end = name.len().min(BLENDER_NAME_BYTES);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    &name[..end]
}

/// Matches glTF nodes to CINF bones.
fn map_joints(
    doc: &gltf::Gltf,
    cinf: &Cinf,
    opts: &ImportOptions,
) -> (HashMap<u32, usize>, Vec<String>) {
    // CINF names, then our exporter's joint names (which win where they differ).
    let names: Vec<(String, u32)> = cinf
        .names
        .iter()
        .map(|n| (n.name_str().into_owned(), n.bone_id))
        .chain(
            crate::skeleton::joint_names(cinf)
                .into_iter()
                .map(|(id, n)| (n, id)),
        )
        .collect();
    let by_name: HashMap<String, u32> = names
        .iter()
        .map(|(n, id)| (n.to_lowercase(), *id))
        .collect();
    // Names Blender would cut short, by their cut form; `None` where two bones share it.
    let mut truncated: HashMap<String, Option<u32>> = HashMap::new();
    for (n, _) in &names {
        if n.len() > BLENDER_NAME_BYTES {
            let id = by_name.get(&n.to_lowercase()).copied();
            truncated
                .entry(blender_truncated(n).to_lowercase())
                .and_modify(|e| {
                    if *e != id {
                        *e = None;
                    }
                })
                .or_insert(id);
        }
    }
    let renames: HashMap<String, String> = opts
        .map
        .iter()
        .map(|(k, v)| (k.to_lowercase(), v.clone()))
        .collect();
    let candidates: Vec<gltf::Node<'_>> = match doc.skins().next() {
        Some(skin) => skin.joints().collect(),
        None => doc.nodes().collect(),
    };
    let mut mapped: HashMap<u32, usize> = HashMap::new();
    let mut unmapped = Vec::new();
    for node in candidates {
        let name = node.name().unwrap_or("").to_string();
        let from_extras = node
            .extras()
            .as_ref()
            .and_then(|e| serde_json::from_str::<serde_json::Value>(e.get()).ok())
            .and_then(|v| v["bone_id"].as_u64())
            .and_then(|id| u32::try_from(id).ok())
            .filter(|id| cinf.bone(*id).is_some());
        let lower = name.to_lowercase();
        let from_map = renames.get(&lower).and_then(|target| {
            target
                .parse::<u32>()
                .ok()
                .filter(|id| cinf.bone(*id).is_some())
                .or_else(|| by_name.get(&target.to_lowercase()).copied())
        });
        let id = from_map
            .or(from_extras)
            .or_else(|| by_name.get(&lower).copied())
            .or_else(|| truncated.get(&lower).copied().flatten());
        match id {
            Some(id) if !mapped.contains_key(&id) => {
                mapped.insert(id, node.index());
            }
            _ => unmapped.push(if name.is_empty() {
                format!("node {}", node.index())
            } else {
                name
            }),
        }
    }
    (mapped, unmapped)
}

/// Each node's depth below its root, every node walked once. glTF validation does not rule out
/// parent loops: a walk stops where it meets itself, the loop's top counting as a root.
fn depths(parent: &[Option<usize>]) -> Vec<usize> {
    const UNSET: usize = usize::MAX;
    let mut depth = vec![UNSET; parent.len()];
    let mut on_walk = vec![false; parent.len()];
    for i in 0..parent.len() {
        let mut walk = Vec::new();
        let mut at = Some(i);
        let mut base = 0;
        while let Some(j) = at {
            if depth[j] != UNSET {
                base = depth[j] + 1;
                break;
            }
            if on_walk[j] {
                break;
            }
            on_walk[j] = true;
            walk.push(j);
            at = parent[j];
        }
        for (k, &j) in walk.iter().rev().enumerate() {
            depth[j] = base + k;
            on_walk[j] = false;
        }
    }
    depth
}

fn trs(node: &gltf::Node<'_>) -> (DVec3, DQuat, DVec3) {
    let (t, r, s) = node.transform().decomposed();
    (
        DVec3::new(f64::from(t[0]), f64::from(t[1]), f64::from(t[2])),
        to_dquat(r),
        DVec3::new(f64::from(s[0]), f64::from(s[1]), f64::from(s[2])),
    )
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
    if anims.is_empty() {
        return Err(ImportError::NoAnimation("the file has no animation".into()));
    }
    let picked: Vec<&gltf::Animation<'_>> = match &opts.pick {
        Pick::Named(n) => {
            // Names need not be unique in glTF: the first one of that name is the one asked for.
            let found: Vec<_> = anims
                .iter()
                .filter(|a| anim_name(a) == *n)
                .take(1)
                .collect();
            if found.is_empty() {
                let names: Vec<String> = anims.iter().map(anim_name).collect();
                return Err(ImportError::NoAnimation(format!(
                    "no animation named \"{n}\"; the file has: {}",
                    names.join(", ")
                )));
            }
            found
        }
        Pick::All => anims.iter().collect(),
        Pick::Only if anims.len() == 1 => anims.iter().collect(),
        Pick::Only => {
            let names: Vec<String> = anims.iter().map(anim_name).collect();
            return Err(ImportError::NoAnimation(format!(
                "the file has {} animations ({}); pick one with --animation NAME or use --all",
                anims.len(),
                names.join(", ")
            )));
        }
    };
    let buffers = load_buffers(&doc, load)?;
    let root_extras = doc
        .scenes()
        .next()
        .and_then(|s| s.extras().as_ref().map(|e| e.get().to_string()))
        .or_else(|| doc.as_json().extras.as_ref().map(|e| e.get().to_string()))
        .and_then(|e| serde_json::from_str::<serde_json::Value>(&e).ok())
        .unwrap_or(serde_json::Value::Null);
    let axis = opts
        .up_axis
        .unwrap_or(match root_extras["up_axis"].as_str() {
            Some("Z") => UpAxis::Z,
            _ => UpAxis::Y,
        });
    let (mapped, unmapped_joints) = map_joints(&doc, cinf, opts);
    if mapped.is_empty() {
        return Err(ImportError::NoMatchingJoints(format!(
            "none of the file's joints ({}) matches a bone of the skeleton; use --map to rename",
            unmapped_joints.join(", ")
        )));
    }
    let order = bone_order(cinf);
    let unmapped_bones: Vec<(u32, String)> = order
        .iter()
        .filter(|id| !mapped.contains_key(id))
        .map(|&id| (id, cinf.name_of(id).unwrap_or_else(|| format!("bone_{id}"))))
        .collect();

    // The node forest: parents and a parents-first order.
    let nodes: Vec<gltf::Node<'_>> = doc.nodes().collect();
    let mut parent: Vec<Option<usize>> = vec![None; nodes.len()];
    for n in &nodes {
        for c in n.children() {
            if let Some(p) = parent.get_mut(c.index()) {
                *p = Some(n.index());
            }
        }
    }
    // Only the matched joints and the nodes above them move them, parents first.
    let depth = depths(&parent);
    let mut relevant = vec![false; nodes.len()];
    for &n in mapped.values() {
        let mut at = Some(n);
        while let Some(j) = at.filter(|&j| !relevant[j]) {
            relevant[j] = true;
            at = parent[j];
        }
    }
    let mut topo: Vec<usize> = (0..nodes.len()).filter(|&i| relevant[i]).collect();
    topo.sort_by_key(|&i| depth[i]);
    let rest: Vec<(DVec3, DQuat, DVec3)> = nodes.iter().map(trs).collect();

    // Direct path: joints already follow the engine's convention (identity rest rotations,
    // unit scale, the CINF hierarchy, nothing above the roots), as our exporter writes them.
    let direct_rest = order.iter().all(|id| mapped.contains_key(id))
        && order.iter().all(|&id| {
            let n = mapped[&id];
            let (_, r, s) = rest[n];
            let parent_ok = match cinf.parent_of(id) {
                Some(p) => parent[n] == mapped.get(&p).copied(),
                // Bounded: a parent loop would never reach a root.
                None => std::iter::successors(parent[n], |&u| parent[u])
                    .take(nodes.len())
                    .all(|u| {
                        let (t, r, s) = rest[u];
                        t == DVec3::ZERO && r == DQuat::IDENTITY && s == DVec3::ONE
                    }),
            };
            r == DQuat::IDENTITY && s == DVec3::ONE && parent_ok
        });

    let c = basis(axis);
    let c_inv = c.transpose();
    let mut out = Vec::new();
    for anim in picked {
        let Tracks {
            rot: rot_tracks,
            tra: tra_tracks,
            scale: scale_tracks,
            mut notes,
        } = contained("reading the animation samplers", || {
            read_tracks(anim, &buffers, cinf.game)
        })?;
        let end = rot_tracks
            .values()
            .flat_map(|t| t.times.last().copied())
            .chain(tra_tracks.values().flat_map(|t| t.times.last().copied()))
            .chain(scale_tracks.values().flat_map(|t| t.times.last().copied()))
            .fold(0.0f32, f32::max);
        // MP1 bones do not scale, so there scaling the joints below is kept through world
        // positions (the general path); MP2 bones scale, as our exporter writes them.
        let mp2 = cinf.game == retro_anim::Game::Mp2;
        let direct = direct_rest && (mp2 || scale_tracks.is_empty());
        // Our exporter records the exact key interval; otherwise the frame rate decides.
        let from_extras = anim
            .extras()
            .as_ref()
            .and_then(|e| serde_json::from_str::<serde_json::Value>(e.get()).ok())
            .and_then(|v| v["key_interval"].as_f64())
            // As the f32 it becomes: a tiny double would round to 0.
            .map(|i| i as f32)
            .filter(|i| i.is_finite() && *i > 0.0);
        let interval = match (opts.fps, from_extras) {
            (Some(fps), _) => {
                if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
                    return Err(ImportError::Invalid(format!("{fps} frames per second")));
                }
                (1.0 / fps) as f32
            }
            (None, Some(i)) => i,
            (None, None) => 1.0 / 30.0,
        };
        let fps = 1.0 / f64::from(interval);
        let last = (f64::from(end) / f64::from(interval)).round();
        if last > 65534.0 {
            return Err(ImportError::Invalid(format!(
                "{end} s at {fps} fps is more frames than an ANIM holds"
            )));
        }
        let first = rot_tracks
            .values()
            .flat_map(|t| t.times.first().copied())
            .chain(tra_tracks.values().flat_map(|t| t.times.first().copied()))
            .chain(scale_tracks.values().flat_map(|t| t.times.first().copied()))
            .fold(f32::INFINITY, f32::min);
        if first.is_finite() && first > interval / 2.0 {
            // Blender's actions start at frame 1 unless told otherwise.
            notes.push(format!(
                "the first key is at {first} s: the frames before it hold its pose"
            ));
        }
        let last = last.max(1.0) as u32;
        let frames: Vec<u32> = (0..=last).collect();
        let times: Vec<f32> = frames.iter().map(|&f| f as f32 * interval).collect();
        let extras = anim
            .extras()
            .as_ref()
            .and_then(|e| serde_json::from_str::<serde_json::Value>(e.get()).ok())
            .unwrap_or(serde_json::Value::Null);

        let mut rotations: HashMap<u32, Vec<Quat>> = HashMap::new();
        let mut translations: HashMap<u32, Vec<Vec3>> = HashMap::new();
        let mut scales: HashMap<u32, Vec<Vec3>> = HashMap::new();
        if direct && mp2 {
            // glTF children inherit their parent's scale; the engine's do not: a joint's engine
            // scale is its file scale times its parent's engine scale (the export's inverse).
            for &id in &order {
                let own: Option<Vec<Vec3>> =
                    mapped.get(&id).and_then(|n| scale_tracks.get(n)).map(|t| {
                        times
                            .iter()
                            .map(|&x| axis.scale_to_model(t.sample_vec(x)))
                            .collect()
                    });
                let parent = cinf.parent_of(id).and_then(|p| scales.get(&p));
                let engine = match (own, parent) {
                    (Some(o), Some(p)) => Some(
                        o.iter()
                            .zip(p)
                            .map(|(a, b)| [a[0] * b[0], a[1] * b[1], a[2] * b[2]])
                            .collect(),
                    ),
                    (Some(o), None) => Some(o),
                    (None, Some(p)) => Some(p.clone()),
                    (None, None) => None,
                };
                if let Some(e) = engine {
                    scales.insert(id, e);
                }
            }
            // A scale that stays 1 is no scale channel.
            scales.retain(|_, v| {
                v.iter()
                    .flatten()
                    .any(|c| (c - 1.0).abs() > UNIT_SCALE_TOLERANCE)
            });
        }
        if direct {
            notes.push("joints follow the engine's rest convention: keys read directly".into());
            for &id in &order {
                let n = mapped[&id];
                if let Some(t) = rot_tracks.get(&n) {
                    rotations.insert(
                        id,
                        times
                            .iter()
                            .map(|&x| rotation_to_model(axis, sample_rotation(t, x)))
                            .collect(),
                    );
                }
                if let Some(t) = tra_tracks.get(&n) {
                    translations.insert(
                        id,
                        times
                            .iter()
                            .map(|&x| axis.position_to_model(t.sample_vec(x)))
                            .collect(),
                    );
                }
            }
        } else {
            if topo.len().saturating_mul(times.len()) > MAX_NODE_FRAMES {
                return Err(ImportError::Invalid(format!(
                    "animation \"{}\": {} nodes over the joints at {} frames is more than an \
                     import evaluates ({MAX_NODE_FRAMES} node-frames)",
                    anim_name(anim),
                    topo.len(),
                    times.len()
                )));
            }
            notes.push(
                "joints have their own rest pose: transforms taken relative to it in model space"
                    .into(),
            );
            // World matrices (for positions) and the product of the local rotations down the
            // tree (the fallback rotation where a zero scale leaves the matrix none).
            let world = |time: Option<f32>| -> (Vec<DMat4>, Vec<DQuat>) {
                let mut w = vec![DMat4::IDENTITY; nodes.len()];
                let mut wr = vec![DQuat::IDENTITY; nodes.len()];
                for &i in &topo {
                    let (mut t, mut r, mut s) = rest[i];
                    if let Some(x) = time {
                        if let Some(sc) = scale_tracks.get(&i) {
                            let v = sc.sample_vec(x);
                            s = DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]));
                        }
                        if let Some(tr) = tra_tracks.get(&i) {
                            let v = tr.sample_vec(x);
                            t = DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]));
                        }
                        if let Some(rt) = rot_tracks.get(&i) {
                            r = to_dquat(sample_rotation(rt, x));
                        }
                    }
                    let local = DMat4::from_scale_rotation_translation(s, r, t);
                    (w[i], wr[i]) = match parent[i] {
                        Some(p) => (w[p] * local, wr[p] * r),
                        None => (local, r),
                    };
                }
                (w, wr)
            };
            let (rest_world, rest_chain) = world(None);
            let rot_of = |m: &DMat4, chain: DQuat| {
                let (sc, r, _) = m.to_scale_rotation_translation();
                if sc.abs().min_element() > 1e-9 && r.is_finite() {
                    r
                } else {
                    chain
                }
            };
            let mut model: HashMap<u32, (Vec<DQuat>, Vec<DVec3>)> = HashMap::new();
            for &x in &times {
                let (w, chain) = world(Some(x));
                for (&id, &n) in &mapped {
                    let r =
                        rot_of(&w[n], chain[n]) * rot_of(&rest_world[n], rest_chain[n]).inverse();
                    let p = w[n].w_axis.truncate();
                    // Into Retro axes: R_r = C R_g Cᵀ, p_r = C p_g.
                    let rm = c * DMat3::from_quat(r) * c_inv;
                    let e = model.entry(id).or_default();
                    e.0.push(DQuat::from_mat3(&rm).normalize());
                    e.1.push(c * p);
                }
            }
            // Engine locals down the CINF tree; unmapped bones follow their parent.
            let mut engine: HashMap<u32, (Vec<DQuat>, Vec<DVec3>)> = HashMap::new();
            let k = times.len();
            for &id in &order {
                let par = cinf.parent_of(id).and_then(|p| engine.get(&p).cloned());
                let (pr, pp) = par.unwrap_or((vec![DQuat::IDENTITY; k], vec![DVec3::ZERO; k]));
                let rest_off = {
                    let o = cinf.rest_offset(id);
                    DVec3::new(f64::from(o[0]), f64::from(o[1]), f64::from(o[2]))
                };
                let (mr, mp) = match model.get(&id) {
                    Some(m) => m.clone(),
                    None => (
                        pr.clone(),
                        (0..k).map(|i| pp[i] + pr[i] * rest_off).collect(),
                    ),
                };
                if mapped.contains_key(&id) {
                    let mut q = Vec::with_capacity(k);
                    let mut off = Vec::with_capacity(k);
                    let mut moved = tra_tracks.contains_key(&mapped[&id]);
                    for i in 0..k {
                        let inv = pr[i].inverse();
                        let l = (inv * mr[i]).normalize();
                        q.push([l.w as f32, l.x as f32, l.y as f32, l.z as f32]);
                        let o = inv * (mp[i] - pp[i]);
                        moved |= (o - rest_off).length() > 1e-5;
                        off.push([o.x as f32, o.y as f32, o.z as f32]);
                    }
                    rotations.insert(id, q);
                    if moved {
                        translations.insert(id, off);
                    }
                }
                engine.insert(id, (mr, mp));
            }
        }
        let animated: Vec<u32> = order
            .iter()
            .copied()
            .filter(|id| {
                rotations.contains_key(id)
                    || translations.contains_key(id)
                    || scales.contains_key(id)
            })
            .collect();
        let channels: Vec<Channel> = animated
            .into_iter()
            .map(|id| Channel {
                bone_id: id,
                rotations: continuous(
                    rotations
                        .remove(&id)
                        .unwrap_or_else(|| vec![[1.0, 0.0, 0.0, 0.0]; frames.len()]),
                ),
                translations: translations.remove(&id),
                scales: scales.remove(&id),
                ..Channel::default()
            })
            .collect();
        if channels.is_empty() {
            return Err(ImportError::NoMatchingJoints(format!(
                "animation \"{}\" animates none of the matched joints",
                anim_name(anim)
            )));
        }
        out.push(ImportedAnimation {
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
            unmapped_joints: unmapped_joints.clone(),
            unmapped_bones: unmapped_bones.clone(),
            notes,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depths_walk_each_node_once_and_stop_on_loops() {
        // 0 ← 1 ← 2, 3 alone, 4 ⇄ 5.
        let parent = [None, Some(0), Some(1), None, Some(5), Some(4)];
        let d = depths(&parent);
        assert_eq!(d[..4], [0, 1, 2, 0]);
        assert_eq!(d[4].abs_diff(d[5]), 1);
        // A long chain is linear work.
        let chain: Vec<Option<usize>> = (0..200_000usize).map(|i| i.checked_sub(1)).collect();
        assert_eq!(depths(&chain)[199_999], 199_999);
    }
}
