//! The animation set (§3.8, §6.3): meta-animations, transitions, additive and half
//! transitions, and the ANIM/EVNT table (MP1) or the event sets (MP2).

use super::*;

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
    /// MP1: the ANIM/EVNT table (U > 3).
    pub animation_resources: Option<Vec<AnimResource>>,
    /// MP2: the event sets, one per meta-animation (U > 3, in place of the ANIM/EVNT table).
    pub event_sets: Option<Vec<EventSet>>,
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

/// The additive-animation table (U > 1); with the `json` feature it serializes as its JSON form.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
pub struct AdditiveAnims {
    /// Entries (must be sorted by `anim_index` for the engine's `lower_bound`).
    pub entries: Vec<AdditiveAnim>,
    /// Default fade-in.
    pub default_fade_in: f32,
    /// Default fade-out.
    pub default_fade_out: f32,
}

/// One additive animation (with the `json` feature it serializes as its JSON form).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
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

/// One entry of the ANIM/EVNT table (U > 3); with the `json` feature it serializes as its JSON
/// form.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
pub struct AnimResource {
    /// ANIM id.
    pub anim: u32,
    /// EVNT id (0 = none in the ANIM file's convention).
    pub evnt: u32,
}

impl AnimationSet {
    pub(crate) fn read(r: &mut ByteReader<'_>, game: Game) -> Result<Self> {
        let u = r.u16("animation set table count")?;
        let animations = r.list("meta-animation count", 1 + META_MIN_SIZE, |r| {
            let name = r.cstring("meta-animation name")?;
            let meta = MetaAnim::read(r, 0)?;
            Ok(NamedMetaAnim { name, meta })
        })?;
        let transitions = r.list("transition count", 12 + TRANS_MIN_SIZE, |r| {
            Ok(Transition {
                unknown: r.u32("transition unknown u32")?,
                anim_a: r.u32("transition anim A")?,
                anim_b: r.u32("transition anim B")?,
                trans: MetaTrans::read(r)?,
            })
        })?;
        let default_transition = MetaTrans::read(r)?;
        let additive = if u > 1 {
            let entries = r.list("additive animation count", 12, |r| {
                Ok(AdditiveAnim {
                    anim_index: r.u32("additive animation index")?,
                    fade_in: r.f32("additive fade-in")?,
                    fade_out: r.f32("additive fade-out")?,
                })
            })?;
            Some(AdditiveAnims {
                entries,
                default_fade_in: r.f32("default additive fade-in")?,
                default_fade_out: r.f32("default additive fade-out")?,
            })
        } else {
            None
        };
        let half_transitions = if u > 2 {
            Some(r.list("half transition count", 4 + TRANS_MIN_SIZE, |r| {
                Ok(HalfTransition {
                    anim_index: r.u32("half transition index")?,
                    trans: MetaTrans::read(r)?,
                })
            })?)
        } else {
            None
        };
        let event_sets = if game == Game::Mp2 && u > 3 {
            Some(r.list("event set count", EVENT_SET_MIN_SIZE, EventSet::read)?)
        } else {
            None
        };
        let animation_resources = if game == Game::Mp1 && u > 3 {
            Some(r.list("animation resource count", 8, |r| {
                Ok(AnimResource {
                    anim: r.u32("animation resource ANIM id")?,
                    evnt: r.u32("animation resource EVNT id")?,
                })
            })?)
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
            event_sets,
        })
    }

    pub(crate) fn write(&self, w: &mut ByteWriter) {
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
        if let Some(sets) = &self.event_sets {
            w.u32(sets.len() as u32);
            for e in sets {
                e.write(w);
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
}
