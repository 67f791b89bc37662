//! MP1 ANCS animated character sets (CONTAINERS.md §3): the character set (models, skins,
//! skeletons, animation names, PAS states, particles, bounds, effects, overlays, index lists) and
//! the animation set (meta-animation trees, transitions, additive and half transitions, the
//! ANIM/EVNT table).
//!
//! Every part is parsed structurally and kept as read (table counts, unused strings, raw bool
//! bytes, f32 bit patterns, list order, trailing padding), so an unmodified parse writes back
//! byte for byte (§3.12).
//!
//! ```
//! use retro_anim::ancs::Ancs;
//! let bytes = include_bytes!("../../../tests-data/vectors-character/ancs_spec_minimal.ancs");
//! let ancs = Ancs::parse(bytes, retro_anim::Game::Mp1)?;
//! assert_eq!(ancs.write(), bytes.to_vec()); // byte-exact
//! let index = ancs.character_index();
//! assert_eq!(index[0].animations[0].anim_ids(), vec![0x4444_4444]);
//! assert_eq!(index[0].animations[0].anims[0].evnt, Some(0x5555_5555));
//! # Ok::<(), retro_anim::Error>(())
//! ```

use crate::anim::CharAnimTime;
use crate::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};
use crate::json::Json;
use crate::pak::FourCC;
use crate::Game;
use std::borrow::Cow;

/// Deepest accepted nesting of meta-animation / meta-transition trees. The format has no limit,
/// but retail trees are a few levels deep and recursion on hostile input must stay bounded.
pub const MAX_TREE_DEPTH: usize = 64;

/// Smallest character: index, T, empty name, three ids, empty name list, PAS header, three
/// empty particle lists, the unknown u32.
const CHARACTER_MIN_SIZE: usize = 4 + 2 + 1 + 12 + 4 + 12 + 12 + 4;
/// Smallest MetaAnim: a Random or Sequence with no children.
const META_MIN_SIZE: usize = 8;
/// Smallest MetaTrans: a Snap.
const TRANS_MIN_SIZE: usize = 4;

/// A parsed MP1 ANCS file.
#[derive(Debug, Clone, PartialEq)]
pub struct Ancs {
    /// The game whose layout the file uses (MP1 §3, MP2 §6.3).
    pub game: Game,
    /// 0x00: file version (1; read, not checked by the engine).
    pub version: u16,
    /// The characters.
    pub character_set: CharacterSet,
    /// The shared animation set.
    pub animation_set: AnimationSet,
    /// Bytes after the animation set (normally 0xFF PAK padding), kept verbatim.
    pub trailing: Vec<u8>,
}

/// The character set (§3.2).
#[derive(Debug, Clone, PartialEq)]
pub struct CharacterSet {
    /// Character-set version (1).
    pub version: u16,
    /// The characters in file order.
    pub characters: Vec<Character>,
}

/// One `CharacterInfo` with its map key (§3.3). Optional parts are `Some` exactly when the
/// table count `T` says they are stored; [`Ancs::write`] writes the parts that are present.
#[derive(Debug, Clone, PartialEq)]
pub struct Character {
    /// The map key the engine sorts characters by (0, 1, 2, … in retail).
    pub index: u32,
    /// `T`, the table count that decides which optional parts follow.
    pub table_count: u16,
    /// Debugging name (raw bytes, no NUL).
    pub name: Vec<u8>,
    /// Model id.
    pub cmdl: u32,
    /// Skin-rules id.
    pub cskr: u32,
    /// Skeleton id.
    pub cinf: u32,
    /// Animation names (§3.4).
    pub animation_names: Vec<AnimName>,
    /// The PAS state machine (§3.5).
    pub pas: PasDatabase,
    /// Particle preload lists (§3.6).
    pub particles: ParticleResData,
    /// Field 9: a u32 of unknown use.
    pub unknown: u32,
    /// Per-animation bounds (T > 1).
    pub bounds: Option<Vec<AnimBounds>>,
    /// Effects (T > 2).
    pub effects: Option<Vec<Effect>>,
    /// Frozen-overlay model and skin ids (T > 3).
    pub overlay: Option<(u32, u32)>,
    /// Character-local animation id → meta-animation index (T > 4).
    pub animation_index_list: Option<Vec<u32>>,
}

impl Character {
    /// The name as text; bytes that are not UTF-8 become U+FFFD.
    pub fn name_str(&self) -> Cow<'_, str> {
        String::from_utf8_lossy(&self.name)
    }
}

/// One animation name (§3.4).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AnimName {
    /// Character-local animation id.
    pub local_id: u32,
    /// The unused first string (usually empty), kept for byte-exact output.
    pub unused: Vec<u8>,
    /// The name the engine looks animations up by.
    pub name: Vec<u8>,
}

/// The PAS database (§3.5).
#[derive(Debug, Clone, PartialEq)]
pub struct PasDatabase {
    /// The magic (`PAS4`; read and ignored by the engine).
    pub magic: FourCC,
    /// Default state (0xFFFFFFFF in files without states).
    pub default_state: u32,
    /// The states in file order.
    pub states: Vec<PasState>,
}

/// One PAS animation state.
#[derive(Debug, Clone, PartialEq)]
pub struct PasState {
    /// `pas::EAnimationState`.
    pub state_id: u32,
    /// Parameter descriptions.
    pub parms: Vec<ParmInfo>,
    /// Animation records: one value per parameter each.
    pub anims: Vec<PasAnim>,
}

/// A PAS parameter description.
#[derive(Debug, Clone, PartialEq)]
pub struct ParmInfo {
    /// 0 Int32, 1 UInt32, 2 Float, 3 Bool, 4 Enum.
    pub parm_type: u32,
    /// 0 ExactMatch, 1 PercentError, 2 AngularPercent, 3 NoWeight.
    pub weight_function: u32,
    /// Weight.
    pub weight: f32,
    /// Smallest value.
    pub min: PasValue,
    /// Largest value.
    pub max: PasValue,
}

/// One animation record of a PAS state.
#[derive(Debug, Clone, PartialEq)]
pub struct PasAnim {
    /// Character-local animation id.
    pub anim_id: u32,
    /// Value *j* has the type of parameter *j*.
    pub values: Vec<PasValue>,
}

/// A PAS value, typed by its parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PasValue {
    /// Type 0.
    Int(i32),
    /// Type 1.
    UInt(u32),
    /// Type 2.
    Float(f32),
    /// Type 3: one raw byte.
    Bool(u8),
    /// Type 4.
    Enum(i32),
}

impl PasValue {
    fn read(r: &mut ByteReader<'_>, parm_type: u32, field: &'static str) -> Result<Self> {
        Ok(match parm_type {
            0 => PasValue::Int(r.i32(field)?),
            1 => PasValue::UInt(r.u32(field)?),
            2 => PasValue::Float(r.f32(field)?),
            3 => PasValue::Bool(r.u8(field)?),
            _ => PasValue::Enum(r.i32(field)?),
        })
    }

    fn write(&self, w: &mut ByteWriter) {
        match *self {
            PasValue::Int(v) | PasValue::Enum(v) => w.i32(v),
            PasValue::UInt(v) => w.u32(v),
            PasValue::Float(v) => w.f32(v),
            PasValue::Bool(v) => w.u8(v),
        }
    }

    fn json(&self) -> Json {
        match *self {
            PasValue::Int(v) | PasValue::Enum(v) => Json::int(v),
            PasValue::UInt(v) => Json::int(v),
            PasValue::Float(v) => Json::f32(v),
            PasValue::Bool(v) => Json::int(v),
        }
    }
}

/// Bytes of a value of parameter type `t` (known types only).
fn value_size(t: u32) -> usize {
    if t == 3 {
        1
    } else {
        4
    }
}

/// Particle preload lists (§3.6, engine layout).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ParticleResData {
    /// Preloaded as PART.
    pub part: Vec<u32>,
    /// Preloaded as SWHC.
    pub swhc: Vec<u32>,
    /// Preloaded as ELSC by the MP1 engine.
    pub list3: Vec<u32>,
    /// Present when T > 5; not preloaded.
    pub list4: Option<Vec<u32>>,
}

/// One bounds entry (T > 1).
#[derive(Debug, Clone, PartialEq)]
pub struct AnimBounds {
    /// Animation name (the list must be sorted by it for the engine's binary search).
    pub name: Vec<u8>,
    /// Minimum corner.
    pub min: [f32; 3],
    /// Maximum corner.
    pub max: [f32; 3],
}

/// One effect (T > 2).
#[derive(Debug, Clone, PartialEq)]
pub struct Effect {
    /// Effect name.
    pub name: Vec<u8>,
    /// Its components.
    pub components: Vec<EffectComponent>,
}

/// One effect component.
#[derive(Debug, Clone, PartialEq)]
pub struct EffectComponent {
    /// Component name.
    pub name: Vec<u8>,
    /// Particle type (PART, SWHC, ELSC, …).
    pub kind: FourCC,
    /// Particle id.
    pub id: u32,
    /// Bone (segment) name.
    pub locator: Vec<u8>,
    /// Scale.
    pub scale: f32,
    /// 0 Initial, 1 ContinuousEmitter, 2 ContinuousSystem.
    pub parented_mode: u32,
    /// Flags.
    pub flags: u32,
}

/// The animation set (§3.8). Optional parts are `Some` exactly when `U` says they are stored.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimationSet {
    /// `U`, the table count.
    pub table_count: u16,
    /// The meta-animations; a position here is a meta-animation index.
    pub animations: Vec<NamedMetaAnim>,
    /// Transitions between primitive indices.
    pub transitions: Vec<Transition>,
    /// The default transition.
    pub default_transition: MetaTrans,
    /// Additive animations (U > 1).
    pub additive: Option<AdditiveAnims>,
    /// Half transitions (U > 2).
    pub half_transitions: Option<Vec<HalfTransition>>,
    /// The ANIM/EVNT table (U > 3).
    pub animation_resources: Option<Vec<AnimResource>>,
}

/// A named meta-animation.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedMetaAnim {
    /// Its name.
    pub name: Vec<u8>,
    /// Its tree.
    pub meta: MetaAnim,
}

/// A Play node (`CPrimitive` and start time).
#[derive(Debug, Clone, PartialEq)]
pub struct Primitive {
    /// ANIM id.
    pub anim: u32,
    /// The primitive's animation database index.
    pub index: u32,
    /// The name the ANIM is known by.
    pub name: Vec<u8>,
    /// Start time.
    pub start_time: CharAnimTime,
}

/// A Blend or PhaseBlend node.
#[derive(Debug, Clone, PartialEq)]
pub struct Blend {
    /// First tree.
    pub a: MetaAnim,
    /// Second tree.
    pub b: MetaAnim,
    /// Blend weight.
    pub blend: f32,
    /// The raw bool8 that follows.
    pub flag: u8,
}

/// One child of a Random node.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomChild {
    /// The tree.
    pub anim: MetaAnim,
    /// Cumulative percentage threshold.
    pub threshold: u32,
}

/// A meta-animation tree (§3.9).
#[derive(Debug, Clone, PartialEq)]
pub enum MetaAnim {
    /// Kind 0.
    Play(Primitive),
    /// Kind 1.
    Blend(Box<Blend>),
    /// Kind 2.
    PhaseBlend(Box<Blend>),
    /// Kind 3.
    Random(Vec<RandomChild>),
    /// Kind 4.
    Sequence(Vec<MetaAnim>),
}

/// The kind of a meta-animation node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MetaKind {
    /// Kind 0.
    Play,
    /// Kind 1.
    Blend,
    /// Kind 2.
    PhaseBlend,
    /// Kind 3.
    Random,
    /// Kind 4.
    Sequence,
}

impl MetaKind {
    /// The name the JSON forms use.
    pub fn name(self) -> &'static str {
        match self {
            MetaKind::Play => "Play",
            MetaKind::Blend => "Blend",
            MetaKind::PhaseBlend => "PhaseBlend",
            MetaKind::Random => "Random",
            MetaKind::Sequence => "Sequence",
        }
    }
}

impl MetaAnim {
    /// The node's kind.
    pub fn kind(&self) -> MetaKind {
        match self {
            MetaAnim::Play(_) => MetaKind::Play,
            MetaAnim::Blend(_) => MetaKind::Blend,
            MetaAnim::PhaseBlend(_) => MetaKind::PhaseBlend,
            MetaAnim::Random(_) => MetaKind::Random,
            MetaAnim::Sequence(_) => MetaKind::Sequence,
        }
    }

    /// The Play nodes, depth first (Blend: a then b; Random and Sequence: in order).
    pub fn primitives(&self) -> Vec<&Primitive> {
        let mut out = Vec::new();
        self.collect(&mut out);
        out
    }

    fn collect<'a>(&'a self, out: &mut Vec<&'a Primitive>) {
        match self {
            MetaAnim::Play(p) => out.push(p),
            MetaAnim::Blend(b) | MetaAnim::PhaseBlend(b) => {
                b.a.collect(out);
                b.b.collect(out);
            }
            MetaAnim::Random(c) => c.iter().for_each(|c| c.anim.collect(out)),
            MetaAnim::Sequence(c) => c.iter().for_each(|c| c.collect(out)),
        }
    }

    /// The ANIM ids of the Play nodes, each once, in first-occurrence order.
    pub fn anim_ids(&self) -> Vec<u32> {
        let mut ids = Vec::new();
        for p in self.primitives() {
            if !ids.contains(&p.anim) {
                ids.push(p.anim);
            }
        }
        ids
    }

    fn read(r: &mut ByteReader<'_>, depth: usize) -> Result<Self> {
        let off = r.offset();
        if depth > MAX_TREE_DEPTH {
            return Err(Error::BadValue {
                field: "meta-animation kind",
                offset: off,
                reason: format!("tree nested deeper than {MAX_TREE_DEPTH} levels"),
            });
        }
        let kind = r.u32("meta-animation kind")?;
        Ok(match kind {
            0 => MetaAnim::Play(Primitive {
                anim: r.u32("primitive ANIM id")?,
                index: r.u32("primitive index")?,
                name: r.cstring("primitive name")?,
                start_time: CharAnimTime::read(r, "start time", "start time type")?,
            }),
            1 | 2 => {
                let a = MetaAnim::read(r, depth + 1)?;
                let b = MetaAnim::read(r, depth + 1)?;
                let blend = Box::new(Blend {
                    a,
                    b,
                    blend: r.f32("blend weight")?,
                    flag: r.u8("blend flag")?,
                });
                if kind == 1 {
                    MetaAnim::Blend(blend)
                } else {
                    MetaAnim::PhaseBlend(blend)
                }
            }
            3 => {
                let n = r.count("random child count", META_MIN_SIZE + 4)?;
                let mut children = Vec::with_capacity(n);
                for _ in 0..n {
                    let anim = MetaAnim::read(r, depth + 1)?;
                    let threshold = r.u32("random threshold")?;
                    children.push(RandomChild { anim, threshold });
                }
                MetaAnim::Random(children)
            }
            4 => {
                let n = r.count("sequence child count", META_MIN_SIZE)?;
                let mut children = Vec::with_capacity(n);
                for _ in 0..n {
                    children.push(MetaAnim::read(r, depth + 1)?);
                }
                MetaAnim::Sequence(children)
            }
            other => {
                return Err(Error::BadValue {
                    field: "meta-animation kind",
                    offset: off,
                    reason: format!("unknown meta-animation kind {other} (only 0-4 exist)"),
                })
            }
        })
    }

    fn write(&self, w: &mut ByteWriter) {
        match self {
            MetaAnim::Play(p) => {
                w.u32(0);
                w.u32(p.anim);
                w.u32(p.index);
                w.cstring(&p.name);
                p.start_time.write(w);
            }
            MetaAnim::Blend(b) | MetaAnim::PhaseBlend(b) => {
                w.u32(if matches!(self, MetaAnim::Blend(_)) {
                    1
                } else {
                    2
                });
                b.a.write(w);
                b.b.write(w);
                w.f32(b.blend);
                w.u8(b.flag);
            }
            MetaAnim::Random(c) => {
                w.u32(3);
                w.u32(c.len() as u32);
                for c in c {
                    c.anim.write(w);
                    w.u32(c.threshold);
                }
            }
            MetaAnim::Sequence(c) => {
                w.u32(4);
                w.u32(c.len() as u32);
                for c in c {
                    c.write(w);
                }
            }
        }
    }

    fn json(&self) -> Json {
        let kind = ("kind", Json::str(self.kind().name()));
        match self {
            MetaAnim::Play(p) => Json::obj(vec![
                kind,
                ("anim", Json::int(p.anim)),
                ("primitive_index", Json::int(p.index)),
                ("primitive_name", Json::str(&lossy(&p.name))),
                ("start_time", time_json(&p.start_time)),
            ]),
            MetaAnim::Blend(b) | MetaAnim::PhaseBlend(b) => Json::obj(vec![
                kind,
                ("a", b.a.json()),
                ("b", b.b.json()),
                ("blend", Json::f32(b.blend)),
                ("flag", Json::int(b.flag)),
            ]),
            MetaAnim::Random(c) => Json::obj(vec![
                kind,
                (
                    "children",
                    Json::Arr(
                        c.iter()
                            .map(|c| {
                                Json::obj(vec![
                                    ("anim", c.anim.json()),
                                    ("threshold", Json::int(c.threshold)),
                                ])
                            })
                            .collect(),
                    ),
                ),
            ]),
            MetaAnim::Sequence(c) => Json::obj(vec![
                kind,
                (
                    "children",
                    Json::Arr(c.iter().map(MetaAnim::json).collect()),
                ),
            ]),
        }
    }
}

/// The body of a Trans or PhaseTrans node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransParams {
    /// Blend duration.
    pub duration: CharAnimTime,
    /// A raw bool8 of unknown meaning.
    pub unknown: u8,
    /// The raw "run A" bool8.
    pub run_a: u8,
    /// Flags.
    pub flags: u32,
}

/// A meta-transition (§3.9).
#[derive(Debug, Clone, PartialEq)]
pub enum MetaTrans {
    /// Kind 0: a tree played in between.
    MetaAnim(MetaAnim),
    /// Kind 1.
    Trans(TransParams),
    /// Kind 2.
    PhaseTrans(TransParams),
    /// Kind 3: no body.
    Snap,
}

impl MetaTrans {
    fn read(r: &mut ByteReader<'_>) -> Result<Self> {
        let off = r.offset();
        let kind = r.u32("meta-transition kind")?;
        let params = |r: &mut ByteReader<'_>| -> Result<TransParams> {
            Ok(TransParams {
                duration: CharAnimTime::read(r, "transition duration", "transition duration type")?,
                unknown: r.u8("transition unknown flag")?,
                run_a: r.u8("transition run-A flag")?,
                flags: r.u32("transition flags")?,
            })
        };
        Ok(match kind {
            0 => MetaTrans::MetaAnim(MetaAnim::read(r, 1)?),
            1 => MetaTrans::Trans(params(r)?),
            2 => MetaTrans::PhaseTrans(params(r)?),
            3 => MetaTrans::Snap,
            other => {
                return Err(Error::BadValue {
                    field: "meta-transition kind",
                    offset: off,
                    reason: format!("unknown meta-transition kind {other} (only 0-3 exist)"),
                })
            }
        })
    }

    fn write(&self, w: &mut ByteWriter) {
        match self {
            MetaTrans::MetaAnim(m) => {
                w.u32(0);
                m.write(w);
            }
            MetaTrans::Trans(p) | MetaTrans::PhaseTrans(p) => {
                w.u32(if matches!(self, MetaTrans::Trans(_)) {
                    1
                } else {
                    2
                });
                p.duration.write(w);
                w.u8(p.unknown);
                w.u8(p.run_a);
                w.u32(p.flags);
            }
            MetaTrans::Snap => w.u32(3),
        }
    }

    fn json(&self) -> Json {
        match self {
            MetaTrans::MetaAnim(m) => {
                Json::obj(vec![("kind", Json::str("MetaAnim")), ("anim", m.json())])
            }
            MetaTrans::Trans(p) | MetaTrans::PhaseTrans(p) => Json::obj(vec![
                (
                    "kind",
                    Json::str(if matches!(self, MetaTrans::Trans(_)) {
                        "Trans"
                    } else {
                        "PhaseTrans"
                    }),
                ),
                ("duration", time_json(&p.duration)),
                ("unknown", Json::int(p.unknown)),
                ("run_a", Json::int(p.run_a)),
                ("flags", Json::int(p.flags)),
            ]),
            MetaTrans::Snap => Json::obj(vec![("kind", Json::str("Snap"))]),
        }
    }
}

/// A transition between two primitive indices.
#[derive(Debug, Clone, PartialEq)]
pub struct Transition {
    /// First u32, read and kept but unused.
    pub unknown: u32,
    /// From this primitive index.
    pub anim_a: u32,
    /// To this primitive index.
    pub anim_b: u32,
    /// The transition.
    pub trans: MetaTrans,
}

/// The additive-animation table (U > 1).
#[derive(Debug, Clone, PartialEq)]
pub struct AdditiveAnims {
    /// Entries (must be sorted by `anim_index` for the engine's `lower_bound`).
    pub entries: Vec<AdditiveAnim>,
    /// Default fade-in.
    pub default_fade_in: f32,
    /// Default fade-out.
    pub default_fade_out: f32,
}

/// One additive animation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdditiveAnim {
    /// Meta-animation index.
    pub anim_index: u32,
    /// Fade-in seconds.
    pub fade_in: f32,
    /// Fade-out seconds.
    pub fade_out: f32,
}

/// A half transition (U > 2).
#[derive(Debug, Clone, PartialEq)]
pub struct HalfTransition {
    /// Primitive index of the destination.
    pub anim_index: u32,
    /// The transition.
    pub trans: MetaTrans,
}

/// One entry of the ANIM/EVNT table (U > 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AnimResource {
    /// ANIM id.
    pub anim: u32,
    /// EVNT id (0 = none in the ANIM file's convention).
    pub evnt: u32,
}

/// One character of [`Ancs::character_index`]: what an extractor reports.
#[derive(Debug, Clone, PartialEq)]
pub struct CharacterIndex {
    /// The character's map key.
    pub index: u32,
    /// Its name.
    pub name: Vec<u8>,
    /// Model id.
    pub cmdl: u32,
    /// Skin-rules id.
    pub cskr: u32,
    /// Skeleton id.
    pub cinf: u32,
    /// Overlay model and skin ids (None when T ≤ 3).
    pub overlay: Option<(u32, u32)>,
    /// Every AnimName in file order, resolved.
    pub animations: Vec<IndexedAnimation>,
}

/// One AnimName resolved through the index list and the meta-animation tree (§3.10).
#[derive(Debug, Clone, PartialEq)]
pub struct IndexedAnimation {
    /// Character-local id.
    pub local_id: u32,
    /// The AnimName's name.
    pub name: Vec<u8>,
    /// `animation_index_list[local_id]`; None when the list is absent or too short.
    pub meta_index: Option<u32>,
    /// The meta-animation's name; None when `meta_index` does not resolve.
    pub meta_name: Option<Vec<u8>>,
    /// The tree's root kind; None when `meta_index` does not resolve.
    pub kind: Option<MetaKind>,
    /// The tree's Play nodes, depth first.
    pub primitives: Vec<Primitive>,
    /// The distinct ANIM ids in first-occurrence order, each with the EVNT id the
    /// animation-resource table gives it (None when the table lacks the ANIM or is absent).
    pub anims: Vec<AnimRef>,
}

impl IndexedAnimation {
    /// The distinct ANIM ids, in first-occurrence order.
    pub fn anim_ids(&self) -> Vec<u32> {
        self.anims.iter().map(|a| a.anim).collect()
    }
}

/// An ANIM id and its EVNT id from the animation-resource table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AnimRef {
    /// ANIM id.
    pub anim: u32,
    /// EVNT id from the table (the first entry for this ANIM); None when not listed.
    pub evnt: Option<u32>,
}

fn lossy(b: &[u8]) -> Cow<'_, str> {
    String::from_utf8_lossy(b)
}

fn time_json(t: &CharAnimTime) -> Json {
    Json::Arr(vec![Json::f32(t.seconds), Json::int(t.kind)])
}

fn read_u32s(r: &mut ByteReader<'_>, count: &'static str, elem: &'static str) -> Result<Vec<u32>> {
    let n = r.count(count, 4)?;
    let mut v = Vec::with_capacity(n);
    for _ in 0..n {
        v.push(r.u32(elem)?);
    }
    Ok(v)
}

fn write_u32s(w: &mut ByteWriter, v: &[u32]) {
    w.u32(v.len() as u32);
    for &x in v {
        w.u32(x);
    }
}

fn read_vec3(
    r: &mut ByteReader<'_>,
    x: &'static str,
    y: &'static str,
    z: &'static str,
) -> Result<[f32; 3]> {
    Ok([r.f32(x)?, r.f32(y)?, r.f32(z)?])
}

fn write_vec3(w: &mut ByteWriter, v: &[f32; 3]) {
    for &c in v {
        w.f32(c);
    }
}

impl PasDatabase {
    fn read(r: &mut ByteReader<'_>) -> Result<Self> {
        let magic = FourCC(r.take(4, "PAS magic")?.try_into().unwrap_or_default());
        let n = r.count("PAS state count", 12)?;
        let default_state = r.u32("PAS default state")?;
        let mut states = Vec::with_capacity(n);
        for _ in 0..n {
            let state_id = r.u32("PAS state id")?;
            let parm_count = r.count("PAS parameter count", 14)?;
            let anim_off = r.offset();
            let anim_count = r.u32("PAS animation count")?;
            let mut parms = Vec::with_capacity(parm_count);
            for _ in 0..parm_count {
                let type_off = r.offset();
                let parm_type = r.u32("PAS parameter type")?;
                if parm_type > 4 {
                    return Err(Error::BadValue {
                        field: "PAS parameter type",
                        offset: type_off,
                        reason: format!("unknown type {parm_type} (only 0-4 exist)"),
                    });
                }
                parms.push(ParmInfo {
                    parm_type,
                    weight_function: r.u32("PAS weight function")?,
                    weight: r.f32("PAS weight")?,
                    min: PasValue::read(r, parm_type, "PAS parameter min")?,
                    max: PasValue::read(r, parm_type, "PAS parameter max")?,
                });
            }
            let record: usize = 4 + parms.iter().map(|p| value_size(p.parm_type)).sum::<usize>();
            r.check_count(
                "PAS animation count",
                anim_off,
                u64::from(anim_count),
                record,
            )?;
            let mut anims = Vec::with_capacity(anim_count as usize);
            for _ in 0..anim_count {
                let anim_id = r.u32("PAS animation id")?;
                let mut values = Vec::with_capacity(parms.len());
                for p in &parms {
                    values.push(PasValue::read(r, p.parm_type, "PAS animation value")?);
                }
                anims.push(PasAnim { anim_id, values });
            }
            states.push(PasState {
                state_id,
                parms,
                anims,
            });
        }
        Ok(PasDatabase {
            magic,
            default_state,
            states,
        })
    }

    fn write(&self, w: &mut ByteWriter) {
        w.bytes(&self.magic.0);
        w.u32(self.states.len() as u32);
        w.u32(self.default_state);
        for s in &self.states {
            w.u32(s.state_id);
            w.u32(s.parms.len() as u32);
            w.u32(s.anims.len() as u32);
            for p in &s.parms {
                w.u32(p.parm_type);
                w.u32(p.weight_function);
                w.f32(p.weight);
                p.min.write(w);
                p.max.write(w);
            }
            for a in &s.anims {
                w.u32(a.anim_id);
                for v in &a.values {
                    v.write(w);
                }
            }
        }
    }

    fn json(&self) -> Json {
        let states = self
            .states
            .iter()
            .map(|s| {
                let parms = s
                    .parms
                    .iter()
                    .map(|p| {
                        Json::obj(vec![
                            ("type", Json::int(p.parm_type)),
                            ("weight_function", Json::int(p.weight_function)),
                            ("weight", Json::f32(p.weight)),
                            ("min", p.min.json()),
                            ("max", p.max.json()),
                        ])
                    })
                    .collect();
                let anims = s
                    .anims
                    .iter()
                    .map(|a| {
                        Json::obj(vec![
                            ("anim_id", Json::int(a.anim_id)),
                            (
                                "values",
                                Json::Arr(a.values.iter().map(PasValue::json).collect()),
                            ),
                        ])
                    })
                    .collect();
                Json::obj(vec![
                    ("state_id", Json::int(s.state_id)),
                    ("parms", Json::Arr(parms)),
                    ("anims", Json::Arr(anims)),
                ])
            })
            .collect();
        Json::obj(vec![
            ("default_state", Json::int(self.default_state)),
            ("states", Json::Arr(states)),
        ])
    }
}

impl Character {
    fn read(r: &mut ByteReader<'_>) -> Result<Self> {
        let index = r.u32("character index")?;
        let t = r.u16("character table count")?;
        let name = r.cstring("character name")?;
        let cmdl = r.u32("character CMDL id")?;
        let cskr = r.u32("character CSKR id")?;
        let cinf = r.u32("character CINF id")?;
        let n = r.count("animation name count", 6)?;
        let mut animation_names = Vec::with_capacity(n);
        for _ in 0..n {
            animation_names.push(AnimName {
                local_id: r.u32("animation name id")?,
                unused: r.cstring("animation name unused string")?,
                name: r.cstring("animation name")?,
            });
        }
        let pas = PasDatabase::read(r)?;
        let particles = ParticleResData {
            part: read_u32s(r, "PART list count", "PART id")?,
            swhc: read_u32s(r, "SWHC list count", "SWHC id")?,
            list3: read_u32s(r, "particle list 3 count", "particle list 3 id")?,
            list4: if t > 5 {
                Some(read_u32s(
                    r,
                    "particle list 4 count",
                    "particle list 4 value",
                )?)
            } else {
                None
            },
        };
        let unknown = r.u32("character unknown u32")?;
        let bounds = if t > 1 {
            let n = r.count("bounds count", 25)?;
            let mut v = Vec::with_capacity(n);
            for _ in 0..n {
                v.push(AnimBounds {
                    name: r.cstring("bounds animation name")?,
                    min: read_vec3(r, "bounds min x", "bounds min y", "bounds min z")?,
                    max: read_vec3(r, "bounds max x", "bounds max y", "bounds max z")?,
                });
            }
            Some(v)
        } else {
            None
        };
        let effects = if t > 2 {
            let n = r.count("effect count", 5)?;
            let mut v = Vec::with_capacity(n);
            for _ in 0..n {
                let name = r.cstring("effect name")?;
                let m = r.count("effect component count", 22)?;
                let mut components = Vec::with_capacity(m);
                for _ in 0..m {
                    components.push(EffectComponent {
                        name: r.cstring("effect component name")?,
                        kind: FourCC(
                            r.take(4, "effect component type")?
                                .try_into()
                                .unwrap_or_default(),
                        ),
                        id: r.u32("effect component id")?,
                        locator: r.cstring("effect component locator")?,
                        scale: r.f32("effect component scale")?,
                        parented_mode: r.u32("effect component parented mode")?,
                        flags: r.u32("effect component flags")?,
                    });
                }
                v.push(Effect { name, components });
            }
            Some(v)
        } else {
            None
        };
        let overlay = if t > 3 {
            Some((r.u32("overlay CMDL id")?, r.u32("overlay CSKR id")?))
        } else {
            None
        };
        let animation_index_list = if t > 4 {
            Some(read_u32s(r, "animation index count", "animation index")?)
        } else {
            None
        };
        Ok(Character {
            index,
            table_count: t,
            name,
            cmdl,
            cskr,
            cinf,
            animation_names,
            pas,
            particles,
            unknown,
            bounds,
            effects,
            overlay,
            animation_index_list,
        })
    }

    fn write(&self, w: &mut ByteWriter) {
        w.u32(self.index);
        w.u16(self.table_count);
        w.cstring(&self.name);
        w.u32(self.cmdl);
        w.u32(self.cskr);
        w.u32(self.cinf);
        w.u32(self.animation_names.len() as u32);
        for a in &self.animation_names {
            w.u32(a.local_id);
            w.cstring(&a.unused);
            w.cstring(&a.name);
        }
        self.pas.write(w);
        write_u32s(w, &self.particles.part);
        write_u32s(w, &self.particles.swhc);
        write_u32s(w, &self.particles.list3);
        if let Some(l) = &self.particles.list4 {
            write_u32s(w, l);
        }
        w.u32(self.unknown);
        if let Some(b) = &self.bounds {
            w.u32(b.len() as u32);
            for b in b {
                w.cstring(&b.name);
                write_vec3(w, &b.min);
                write_vec3(w, &b.max);
            }
        }
        if let Some(e) = &self.effects {
            w.u32(e.len() as u32);
            for e in e {
                w.cstring(&e.name);
                w.u32(e.components.len() as u32);
                for c in &e.components {
                    w.cstring(&c.name);
                    w.bytes(&c.kind.0);
                    w.u32(c.id);
                    w.cstring(&c.locator);
                    w.f32(c.scale);
                    w.u32(c.parented_mode);
                    w.u32(c.flags);
                }
            }
        }
        if let Some((m, s)) = self.overlay {
            w.u32(m);
            w.u32(s);
        }
        if let Some(l) = &self.animation_index_list {
            write_u32s(w, l);
        }
    }

    fn json(&self) -> Json {
        let names = self
            .animation_names
            .iter()
            .map(|a| {
                Json::obj(vec![
                    ("local_id", Json::int(a.local_id)),
                    ("unused", Json::str(&lossy(&a.unused))),
                    ("name", Json::str(&lossy(&a.name))),
                ])
            })
            .collect();
        let p = &self.particles;
        let particles = Json::obj(vec![
            ("part", Json::ints(&p.part)),
            ("swhc", Json::ints(&p.swhc)),
            ("list3", Json::ints(&p.list3)),
            (
                "list4",
                p.list4.as_deref().map_or_else(Json::null, Json::ints),
            ),
        ]);
        let bounds = self.bounds.as_ref().map_or_else(Json::null, |b| {
            Json::Arr(
                b.iter()
                    .map(|b| {
                        Json::obj(vec![
                            ("name", Json::str(&lossy(&b.name))),
                            ("min", Json::f32s(&b.min)),
                            ("max", Json::f32s(&b.max)),
                        ])
                    })
                    .collect(),
            )
        });
        let effects = self.effects.as_ref().map_or_else(Json::null, |e| {
            Json::Arr(
                e.iter()
                    .map(|e| {
                        let comps = e
                            .components
                            .iter()
                            .map(|c| {
                                Json::obj(vec![
                                    ("name", Json::str(&lossy(&c.name))),
                                    ("type", Json::str(&c.kind.as_str())),
                                    ("id", Json::int(c.id)),
                                    ("locator", Json::str(&lossy(&c.locator))),
                                    ("scale", Json::f32(c.scale)),
                                    ("parented_mode", Json::int(c.parented_mode)),
                                    ("flags", Json::int(c.flags)),
                                ])
                            })
                            .collect();
                        Json::obj(vec![
                            ("name", Json::str(&lossy(&e.name))),
                            ("components", Json::Arr(comps)),
                        ])
                    })
                    .collect(),
            )
        });
        let (om, os) = overlay_json(self.overlay);
        Json::obj(vec![
            ("index", Json::int(self.index)),
            ("table_count", Json::int(self.table_count)),
            ("name", Json::str(&self.name_str())),
            ("cmdl", Json::int(self.cmdl)),
            ("cskr", Json::int(self.cskr)),
            ("cinf", Json::int(self.cinf)),
            ("animation_names", Json::Arr(names)),
            ("pas", self.pas.json()),
            ("particles", particles),
            ("unknown", Json::int(self.unknown)),
            ("bounds", bounds),
            ("effects", effects),
            ("overlay_cmdl", om),
            ("overlay_cskr", os),
            (
                "animation_index_list",
                self.animation_index_list
                    .as_deref()
                    .map_or_else(Json::null, Json::ints),
            ),
        ])
    }
}

fn overlay_json(o: Option<(u32, u32)>) -> (Json, Json) {
    match o {
        Some((m, s)) => (Json::int(m), Json::int(s)),
        None => (Json::null(), Json::null()),
    }
}

impl AnimationSet {
    fn read(r: &mut ByteReader<'_>) -> Result<Self> {
        let u = r.u16("animation set table count")?;
        let n = r.count("meta-animation count", 1 + META_MIN_SIZE)?;
        let mut animations = Vec::with_capacity(n);
        for _ in 0..n {
            let name = r.cstring("meta-animation name")?;
            let meta = MetaAnim::read(r, 0)?;
            animations.push(NamedMetaAnim { name, meta });
        }
        let n = r.count("transition count", 12 + TRANS_MIN_SIZE)?;
        let mut transitions = Vec::with_capacity(n);
        for _ in 0..n {
            transitions.push(Transition {
                unknown: r.u32("transition unknown u32")?,
                anim_a: r.u32("transition anim A")?,
                anim_b: r.u32("transition anim B")?,
                trans: MetaTrans::read(r)?,
            });
        }
        let default_transition = MetaTrans::read(r)?;
        let additive = if u > 1 {
            let n = r.count("additive animation count", 12)?;
            let mut entries = Vec::with_capacity(n);
            for _ in 0..n {
                entries.push(AdditiveAnim {
                    anim_index: r.u32("additive animation index")?,
                    fade_in: r.f32("additive fade-in")?,
                    fade_out: r.f32("additive fade-out")?,
                });
            }
            Some(AdditiveAnims {
                entries,
                default_fade_in: r.f32("default additive fade-in")?,
                default_fade_out: r.f32("default additive fade-out")?,
            })
        } else {
            None
        };
        let half_transitions = if u > 2 {
            let n = r.count("half transition count", 4 + TRANS_MIN_SIZE)?;
            let mut v = Vec::with_capacity(n);
            for _ in 0..n {
                v.push(HalfTransition {
                    anim_index: r.u32("half transition index")?,
                    trans: MetaTrans::read(r)?,
                });
            }
            Some(v)
        } else {
            None
        };
        let animation_resources = if u > 3 {
            let n = r.count("animation resource count", 8)?;
            let mut v = Vec::with_capacity(n);
            for _ in 0..n {
                v.push(AnimResource {
                    anim: r.u32("animation resource ANIM id")?,
                    evnt: r.u32("animation resource EVNT id")?,
                });
            }
            Some(v)
        } else {
            None
        };
        Ok(AnimationSet {
            table_count: u,
            animations,
            transitions,
            default_transition,
            additive,
            half_transitions,
            animation_resources,
        })
    }

    fn write(&self, w: &mut ByteWriter) {
        w.u16(self.table_count);
        w.u32(self.animations.len() as u32);
        for a in &self.animations {
            w.cstring(&a.name);
            a.meta.write(w);
        }
        w.u32(self.transitions.len() as u32);
        for t in &self.transitions {
            w.u32(t.unknown);
            w.u32(t.anim_a);
            w.u32(t.anim_b);
            t.trans.write(w);
        }
        self.default_transition.write(w);
        if let Some(a) = &self.additive {
            w.u32(a.entries.len() as u32);
            for e in &a.entries {
                w.u32(e.anim_index);
                w.f32(e.fade_in);
                w.f32(e.fade_out);
            }
            w.f32(a.default_fade_in);
            w.f32(a.default_fade_out);
        }
        if let Some(h) = &self.half_transitions {
            w.u32(h.len() as u32);
            for h in h {
                w.u32(h.anim_index);
                h.trans.write(w);
            }
        }
        if let Some(res) = &self.animation_resources {
            w.u32(res.len() as u32);
            for e in res {
                w.u32(e.anim);
                w.u32(e.evnt);
            }
        }
    }

    /// The EVNT id the animation-resource table gives `anim` (first match, as the engine's
    /// linear search); None when the table is absent or does not list it.
    pub fn evnt_for_anim(&self, anim: u32) -> Option<u32> {
        self.animation_resources
            .as_ref()?
            .iter()
            .find(|e| e.anim == anim)
            .map(|e| e.evnt)
    }

    fn json(&self) -> Json {
        let animations = self
            .animations
            .iter()
            .map(|a| {
                Json::obj(vec![
                    ("name", Json::str(&lossy(&a.name))),
                    ("meta", a.meta.json()),
                ])
            })
            .collect();
        let transitions = self
            .transitions
            .iter()
            .map(|t| {
                Json::obj(vec![
                    ("unknown", Json::int(t.unknown)),
                    ("anim_a", Json::int(t.anim_a)),
                    ("anim_b", Json::int(t.anim_b)),
                    ("trans", t.trans.json()),
                ])
            })
            .collect();
        let additive = self.additive.as_ref().map_or_else(Json::null, |a| {
            let entries = a
                .entries
                .iter()
                .map(|e| {
                    Json::obj(vec![
                        ("anim_index", Json::int(e.anim_index)),
                        ("fade_in", Json::f32(e.fade_in)),
                        ("fade_out", Json::f32(e.fade_out)),
                    ])
                })
                .collect();
            Json::obj(vec![
                ("entries", Json::Arr(entries)),
                ("default_fade_in", Json::f32(a.default_fade_in)),
                ("default_fade_out", Json::f32(a.default_fade_out)),
            ])
        });
        let half = self.half_transitions.as_ref().map_or_else(Json::null, |h| {
            Json::Arr(
                h.iter()
                    .map(|h| {
                        Json::obj(vec![
                            ("anim_index", Json::int(h.anim_index)),
                            ("trans", h.trans.json()),
                        ])
                    })
                    .collect(),
            )
        });
        let res = self
            .animation_resources
            .as_ref()
            .map_or_else(Json::null, |r| {
                Json::Arr(
                    r.iter()
                        .map(|e| {
                            Json::obj(vec![
                                ("anim", Json::int(e.anim)),
                                ("evnt", Json::int(e.evnt)),
                            ])
                        })
                        .collect(),
                )
            });
        Json::obj(vec![
            ("table_count", Json::int(self.table_count)),
            ("animations", Json::Arr(animations)),
            ("transitions", Json::Arr(transitions)),
            ("default_transition", self.default_transition.json()),
            ("additive", additive),
            ("half_transitions", half),
            ("animation_resources", res),
        ])
    }
}

impl Ancs {
    /// Parses a whole ANCS file. Bytes after the animation set are kept as
    /// [`Ancs::trailing`].
    pub fn parse(data: &[u8], game: Game) -> Result<Self> {
        let mut r = ByteReader::new(data);
        let version = r.u16("ANCS version")?;
        let set_version = r.u16("character set version")?;
        let n = r.count("character count", CHARACTER_MIN_SIZE)?;
        let mut characters = Vec::with_capacity(n);
        for _ in 0..n {
            characters.push(Character::read(&mut r)?);
        }
        let animation_set = AnimationSet::read(&mut r)?;
        Ok(Ancs {
            game,
            version,
            character_set: CharacterSet {
                version: set_version,
                characters,
            },
            animation_set,
            trailing: r.rest().to_vec(),
        })
    }

    /// Writes the file back; for an unmodified parse, the input byte for byte.
    pub fn write(&self) -> Vec<u8> {
        let mut w = ByteWriter::new();
        w.u16(self.version);
        w.u16(self.character_set.version);
        w.u32(self.character_set.characters.len() as u32);
        for c in &self.character_set.characters {
            c.write(&mut w);
        }
        self.animation_set.write(&mut w);
        w.bytes(&self.trailing);
        w.into_vec()
    }

    /// Every character with its AnimNames resolved (§3.10): `meta_index =
    /// animation_index_list[local_id]`, then the meta-animation's Play nodes and the EVNT ids
    /// the animation-resource table gives their ANIMs.
    pub fn character_index(&self) -> Vec<CharacterIndex> {
        let set = &self.animation_set;
        self.character_set
            .characters
            .iter()
            .map(|c| CharacterIndex {
                index: c.index,
                name: c.name.clone(),
                cmdl: c.cmdl,
                cskr: c.cskr,
                cinf: c.cinf,
                overlay: c.overlay,
                animations: c
                    .animation_names
                    .iter()
                    .map(|a| {
                        let meta_index = c
                            .animation_index_list
                            .as_ref()
                            .and_then(|l| l.get(a.local_id as usize))
                            .copied();
                        let meta = meta_index.and_then(|m| set.animations.get(m as usize));
                        let primitives: Vec<Primitive> = meta
                            .map(|m| m.meta.primitives().into_iter().cloned().collect())
                            .unwrap_or_default();
                        let anims = meta
                            .map(|m| m.meta.anim_ids())
                            .unwrap_or_default()
                            .into_iter()
                            .map(|anim| AnimRef {
                                anim,
                                evnt: set.evnt_for_anim(anim),
                            })
                            .collect();
                        IndexedAnimation {
                            local_id: a.local_id,
                            name: a.name.clone(),
                            meta_index,
                            meta_name: meta.map(|m| m.name.clone()),
                            kind: meta.map(|m| m.meta.kind()),
                            primitives,
                            anims,
                        }
                    })
                    .collect(),
            })
            .collect()
    }

    /// The canonical JSON form (`NAME.ancs.json` of the test vectors), byte for byte: the
    /// resolved `characters` summary, then the full parse under `ancs`.
    pub fn to_json(&self) -> String {
        let characters = self
            .character_index()
            .iter()
            .map(|c| {
                let (om, os) = overlay_json(c.overlay);
                let animations = c
                    .animations
                    .iter()
                    .map(|a| {
                        let primitives = a
                            .primitives
                            .iter()
                            .map(|p| {
                                Json::obj(vec![
                                    ("anim", Json::int(p.anim)),
                                    ("index", Json::int(p.index)),
                                    ("name", Json::str(&lossy(&p.name))),
                                ])
                            })
                            .collect();
                        Json::obj(vec![
                            ("local_id", Json::int(a.local_id)),
                            ("name", Json::str(&lossy(&a.name))),
                            (
                                "meta_index",
                                a.meta_index.map_or_else(Json::null, Json::int),
                            ),
                            (
                                "meta_name",
                                a.meta_name
                                    .as_ref()
                                    .map_or_else(Json::null, |n| Json::str(&lossy(n))),
                            ),
                            ("kind", kind_json(a.kind)),
                            ("anim_ids", Json::ints(&a.anim_ids())),
                            ("primitives", Json::Arr(primitives)),
                        ])
                    })
                    .collect();
                Json::obj(vec![
                    ("index", Json::int(c.index)),
                    ("name", Json::str(&lossy(&c.name))),
                    ("cmdl", Json::int(c.cmdl)),
                    ("cskr", Json::int(c.cskr)),
                    ("cinf", Json::int(c.cinf)),
                    ("overlay_cmdl", om),
                    ("overlay_cskr", os),
                    ("animations", Json::Arr(animations)),
                ])
            })
            .collect();
        let set = Json::obj(vec![
            ("version", Json::int(self.character_set.version)),
            (
                "characters",
                Json::Arr(
                    self.character_set
                        .characters
                        .iter()
                        .map(Character::json)
                        .collect(),
                ),
            ),
        ]);
        let ancs = Json::obj(vec![
            ("version", Json::int(self.version)),
            ("character_set", set),
            ("animation_set", self.animation_set.json()),
            ("trailing_ff", Json::int(self.trailing.len())),
        ]);
        let mut s =
            Json::obj(vec![("characters", Json::Arr(characters)), ("ancs", ancs)]).render(0);
        s.push('\n');
        s
    }

    fn extract_characters(&self) -> Json {
        Json::Arr(
            self.character_index()
                .iter()
                .map(|c| {
                    let animations = c
                        .animations
                        .iter()
                        .map(|a| {
                            Json::obj(vec![
                                ("name", Json::str(&lossy(&a.name))),
                                ("anim_ids", Json::ints(&a.anim_ids())),
                                ("kind", kind_json(a.kind)),
                            ])
                        })
                        .collect();
                    Json::obj(vec![
                        ("name", Json::str(&lossy(&c.name))),
                        ("skeleton", Json::int(c.cinf)),
                        ("model", Json::int(c.cmdl)),
                        ("skin", Json::int(c.cskr)),
                        ("animations", Json::Arr(animations)),
                    ])
                })
                .collect(),
        )
    }

    /// The `characters` value of `NAME.pak.json` (what `extract` reports: name, skeleton,
    /// model, skin, and per AnimName its name, ANIM ids and root kind), rendered for depth 1 so
    /// that it can follow `"characters": ` in a top-level object (see
    /// [`crate::pak::Pak::to_listing_json_with`]).
    pub fn extract_characters_json(&self) -> String {
        self.extract_characters().render(1)
    }

    /// A standalone document `{"characters": [...]}` holding [`Ancs::extract_characters_json`].
    pub fn extract_index_json(&self) -> String {
        let mut s = Json::obj(vec![("characters", self.extract_characters())]).render(0);
        s.push('\n');
        s
    }
}

fn kind_json(k: Option<MetaKind>) -> Json {
    k.map_or_else(Json::null, |k| Json::str(k.name()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &[u8] =
        include_bytes!("../../../tests-data/vectors-character/ancs_spec_minimal.ancs");

    fn play(anim: u32, index: u32, name: &[u8]) -> MetaAnim {
        MetaAnim::Play(Primitive {
            anim,
            index,
            name: name.to_vec(),
            start_time: CharAnimTime::from_seconds(0.0),
        })
    }

    fn character(t: u16) -> Character {
        Character {
            index: 0,
            table_count: t,
            name: b"C".to_vec(),
            cmdl: 1,
            cskr: 2,
            cinf: 3,
            animation_names: vec![AnimName {
                local_id: 0,
                unused: b"x".to_vec(),
                name: b"A".to_vec(),
            }],
            pas: PasDatabase {
                magic: FourCC::new(b"PAS4"),
                default_state: 0,
                states: vec![PasState {
                    state_id: 0,
                    parms: (0..5)
                        .map(|t| ParmInfo {
                            parm_type: t,
                            weight_function: 3,
                            weight: 1.0,
                            min: PasValue::read(&mut ByteReader::new(&[0; 4]), t, "v").unwrap(),
                            max: PasValue::read(&mut ByteReader::new(&[1; 4]), t, "v").unwrap(),
                        })
                        .collect(),
                    anims: vec![PasAnim {
                        anim_id: 0,
                        values: vec![
                            PasValue::Int(-1),
                            PasValue::UInt(2),
                            PasValue::Float(0.5),
                            PasValue::Bool(7),
                            PasValue::Enum(3),
                        ],
                    }],
                }],
            },
            particles: ParticleResData {
                part: vec![9],
                swhc: vec![],
                list3: vec![8],
                list4: (t > 5).then(|| vec![5, 5, 1]),
            },
            unknown: 0xDEAD,
            bounds: (t > 1).then(Vec::new),
            effects: (t > 2).then(Vec::new),
            overlay: (t > 3).then_some((0, 0)),
            animation_index_list: (t > 4).then(|| vec![0]),
        }
    }

    fn set(u: u16) -> AnimationSet {
        let deep = MetaAnim::Sequence(vec![
            MetaAnim::Random(vec![
                RandomChild {
                    anim: MetaAnim::PhaseBlend(Box::new(Blend {
                        a: play(10, 0, b"A"),
                        b: play(11, 1, b"B"),
                        blend: 0.25,
                        flag: 2,
                    })),
                    threshold: 50,
                },
                RandomChild {
                    anim: play(10, 0, b"A"),
                    threshold: 100,
                },
            ]),
            play(12, 2, b"C"),
        ]);
        AnimationSet {
            table_count: u,
            animations: vec![NamedMetaAnim {
                name: b"A".to_vec(),
                meta: deep,
            }],
            transitions: vec![Transition {
                unknown: 0,
                anim_a: 0,
                anim_b: 1,
                trans: MetaTrans::PhaseTrans(TransParams {
                    duration: CharAnimTime::from_seconds(0.5),
                    unknown: 3,
                    run_a: 0,
                    flags: 7,
                }),
            }],
            default_transition: MetaTrans::MetaAnim(play(10, 0, b"A")),
            additive: (u > 1).then(|| AdditiveAnims {
                entries: vec![],
                default_fade_in: 0.25,
                default_fade_out: 0.5,
            }),
            half_transitions: (u > 2).then(|| {
                vec![HalfTransition {
                    anim_index: 0,
                    trans: MetaTrans::Snap,
                }]
            }),
            animation_resources: (u > 3).then(|| vec![AnimResource { anim: 10, evnt: 20 }]),
        }
    }

    #[test]
    fn minimal_example_round_trips() {
        let a = Ancs::parse(MINIMAL, crate::Game::Mp1).unwrap();
        assert_eq!(a.write(), MINIMAL);
        let c = &a.character_set.characters[0];
        assert_eq!(c.name_str(), "Dummy");
        assert_eq!(c.animation_index_list.as_deref(), Some(&[0][..]));
        assert_eq!(
            a.animation_set.evnt_for_anim(0x4444_4444),
            Some(0x5555_5555)
        );
    }

    #[test]
    fn every_table_count_consumes_exactly_its_bytes() {
        for t in 0..=6 {
            for u in 0..=4 {
                let ancs = Ancs {
                    game: crate::Game::Mp1,
                    version: 1,
                    character_set: CharacterSet {
                        version: 1,
                        characters: vec![character(t)],
                    },
                    animation_set: set(u),
                    trailing: vec![0xFF; 3],
                };
                let bytes = ancs.write();
                let back = Ancs::parse(&bytes, crate::Game::Mp1).unwrap();
                assert_eq!(back, ancs, "T={t} U={u}");
                assert_eq!(back.write(), bytes);
                for n in 0..bytes.len() - 3 {
                    assert!(
                        Ancs::parse(&bytes[..n], crate::Game::Mp1).is_err(),
                        "T={t} U={u} len {n}"
                    );
                }
            }
        }
    }

    #[test]
    fn index_resolves_trees() {
        let ancs = Ancs {
            game: crate::Game::Mp1,
            version: 1,
            character_set: CharacterSet {
                version: 1,
                characters: vec![character(6)],
            },
            animation_set: set(4),
            trailing: vec![],
        };
        let idx = ancs.character_index();
        let a = &idx[0].animations[0];
        assert_eq!(a.meta_index, Some(0));
        assert_eq!(a.kind, Some(MetaKind::Sequence));
        assert_eq!(
            a.primitives.iter().map(|p| p.anim).collect::<Vec<_>>(),
            [10, 11, 10, 12]
        );
        assert_eq!(a.anim_ids(), [10, 11, 12]);
        assert_eq!(a.anims[0].evnt, Some(20));
        assert_eq!(a.anims[1].evnt, None);
        // Without an index list nothing resolves, and the JSON says so with nulls.
        let mut no_list = ancs.clone();
        no_list.character_set.characters[0] = character(4);
        let a = &no_list.character_index()[0].animations[0];
        assert_eq!((a.meta_index, a.kind), (None, None));
        assert!(no_list.to_json().contains("\"meta_index\": null"));
    }

    #[test]
    fn unknown_kinds_are_fatal() {
        let mut bytes = MINIMAL.to_vec();
        // The Play kind word of the only meta-animation sits at 0x8A.
        bytes[0x8A..0x8E].copy_from_slice(&5u32.to_be_bytes());
        assert!(matches!(
            Ancs::parse(&bytes, crate::Game::Mp1),
            Err(Error::BadValue {
                field: "meta-animation kind",
                offset: 0x8A,
                ..
            })
        ));
        // The default transition's kind word (Snap) at 0xA7.
        let mut bytes = MINIMAL.to_vec();
        bytes[0xA7..0xAB].copy_from_slice(&4u32.to_be_bytes());
        assert!(matches!(
            Ancs::parse(&bytes, crate::Game::Mp1),
            Err(Error::BadValue {
                field: "meta-transition kind",
                offset: 0xA7,
                ..
            })
        ));
    }

    #[test]
    fn deep_trees_are_refused_without_recursing_forever() {
        // A chain of Sequence nodes with one child each, far deeper than the limit.
        let mut bytes = MINIMAL[..0x8A].to_vec();
        for _ in 0..10_000 {
            bytes.extend_from_slice(&4u32.to_be_bytes());
            bytes.extend_from_slice(&1u32.to_be_bytes());
        }
        bytes.extend_from_slice(&[0; 64]);
        assert!(matches!(
            Ancs::parse(&bytes, crate::Game::Mp1),
            Err(Error::BadValue {
                field: "meta-animation kind",
                ..
            })
        ));
    }

    #[test]
    fn huge_counts_fail_without_allocating() {
        let mut bytes = MINIMAL.to_vec();
        bytes[4..8].copy_from_slice(&u32::MAX.to_be_bytes());
        assert!(matches!(
            Ancs::parse(&bytes, crate::Game::Mp1),
            Err(Error::CountTooLarge {
                field: "character count",
                offset: 4,
                ..
            })
        ));
        let mut bytes = MINIMAL.to_vec();
        bytes[0x81..0x85].copy_from_slice(&u32::MAX.to_be_bytes());
        assert!(matches!(
            Ancs::parse(&bytes, crate::Game::Mp1),
            Err(Error::CountTooLarge {
                field: "meta-animation count",
                ..
            })
        ));
    }

    #[test]
    fn pas_parameter_types_are_checked() {
        let mut c = character(5);
        c.pas.states[0].parms[0].parm_type = 9;
        let ancs = Ancs {
            game: crate::Game::Mp1,
            version: 1,
            character_set: CharacterSet {
                version: 1,
                characters: vec![c],
            },
            animation_set: set(4),
            trailing: vec![],
        };
        assert!(matches!(
            Ancs::parse(&ancs.write(), crate::Game::Mp1),
            Err(Error::BadValue {
                field: "PAS parameter type",
                ..
            })
        ));
    }
}
