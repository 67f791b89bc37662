//! Meta-animation trees (§3.9): Play, Blend, PhaseBlend, Random, Sequence.

use super::*;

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

/// The kind of a meta-animation node (with the `json` feature it serializes as its
/// [`MetaKind::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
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

    pub(crate) fn collect<'a>(&'a self, out: &mut Vec<&'a Primitive>) {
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

    pub(crate) fn read(r: &mut ByteReader<'_>, depth: usize) -> Result<Self> {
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
                let children = r.list("random child count", META_MIN_SIZE + 4, |r| {
                    let anim = MetaAnim::read(r, depth + 1)?;
                    let threshold = r.u32("random threshold")?;
                    Ok(RandomChild { anim, threshold })
                })?;
                MetaAnim::Random(children)
            }
            4 => {
                let children = r.list("sequence child count", META_MIN_SIZE, |r| {
                    MetaAnim::read(r, depth + 1)
                })?;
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

    pub(crate) fn write(&self, w: &mut ByteWriter) {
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
}
