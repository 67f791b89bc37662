//! The canonical JSON form of an [`Ancs`] (`NAME.ancs.json` of the test vectors) and the
//! `extract` index: the `json` feature. Borrowed views of every part of the file.

use super::*;
use crate::json;
use serde::Serialize;

impl Ancs {
    /// The canonical JSON form (`NAME.ancs.json` of the test vectors), byte for byte: the
    /// resolved `characters` summary, then the full parse under `ancs`.
    ///
    /// Needs the `json` feature (on by default).
    pub fn to_json(&self) -> String {
        let index = self.character_index();
        json::to_string(&AncsDocJson {
            characters: index.iter().map(IndexJson::new).collect(),
            ancs: AncsJson {
                version: self.version,
                character_set: CharacterSetJson {
                    version: self.character_set.version,
                    characters: self
                        .character_set
                        .characters
                        .iter()
                        .map(|c| c.json(self.game))
                        .collect(),
                },
                animation_set: self.animation_set.json(self.game),
                trailing_ff: self.trailing.len(),
            },
        })
    }
}

/// The JSON form of an [`Ancs`]: the resolved index, then the full parse.
#[derive(Serialize)]
struct AncsDocJson<'a> {
    characters: Vec<IndexJson<'a>>,
    ancs: AncsJson<'a>,
}

#[derive(Serialize)]
struct AncsJson<'a> {
    version: u16,
    character_set: CharacterSetJson<'a>,
    animation_set: AnimationSetJson<'a>,
    trailing_ff: usize,
}

#[derive(Serialize)]
struct CharacterSetJson<'a> {
    version: u16,
    characters: Vec<CharacterJson<'a>>,
}

/// A time as the JSON forms print it: `[seconds, type]`.
fn time_json(t: &CharAnimTime) -> (f32, u32) {
    (t.seconds, t.kind)
}

impl AnimationSet {
    pub(crate) fn json(&self, game: Game) -> AnimationSetJson<'_> {
        AnimationSetJson {
            table_count: self.table_count,
            animations: self
                .animations
                .iter()
                .map(|a| NamedMetaAnimJson {
                    name: lossy(&a.name),
                    meta: MetaAnimJson(&a.meta),
                })
                .collect(),
            transitions: self
                .transitions
                .iter()
                .map(|t| TransitionJson {
                    unknown: t.unknown,
                    anim_a: t.anim_a,
                    anim_b: t.anim_b,
                    trans: MetaTransJson(&t.trans),
                })
                .collect(),
            default_transition: MetaTransJson(&self.default_transition),
            additive: self.additive.as_ref(),
            half_transitions: self.half_transitions.as_ref().map(|h| {
                h.iter()
                    .map(|h| HalfTransitionJson {
                        anim_index: h.anim_index,
                        trans: MetaTransJson(&h.trans),
                    })
                    .collect()
            }),
            animation_resources: (game == Game::Mp1).then_some(self.animation_resources.as_deref()),
            event_sets: (game == Game::Mp2).then(|| {
                self.event_sets
                    .as_ref()
                    .map(|v| v.iter().map(EventSet::json).collect())
            }),
        }
    }
}

/// The JSON form of an [`AnimationSet`]: MP1 ends with the ANIM/EVNT table, MP2 with the
/// event sets.
#[derive(Serialize)]
pub(crate) struct AnimationSetJson<'a> {
    table_count: u16,
    animations: Vec<NamedMetaAnimJson<'a>>,
    transitions: Vec<TransitionJson<'a>>,
    default_transition: MetaTransJson<'a>,
    additive: Option<&'a AdditiveAnims>,
    half_transitions: Option<Vec<HalfTransitionJson<'a>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    animation_resources: Option<Option<&'a [AnimResource]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    event_sets: Option<Option<Vec<EventSetJson<'a>>>>,
}

#[derive(Serialize)]
struct NamedMetaAnimJson<'a> {
    name: Cow<'a, str>,
    meta: MetaAnimJson<'a>,
}

#[derive(Serialize)]
struct TransitionJson<'a> {
    unknown: u32,
    anim_a: u32,
    anim_b: u32,
    trans: MetaTransJson<'a>,
}

#[derive(Serialize)]
struct HalfTransitionJson<'a> {
    anim_index: u32,
    trans: MetaTransJson<'a>,
}

impl Character {
    pub(crate) fn json(&self, game: Game) -> CharacterJson<'_> {
        let mp2 = game == Game::Mp2;
        let p = &self.particles;
        CharacterJson {
            index: self.index,
            table_count: self.table_count,
            name: self.name_str(),
            cmdl: self.cmdl,
            cskr: self.cskr,
            cinf: self.cinf,
            animation_names: self
                .animation_names
                .iter()
                .map(|a| AnimNameJson {
                    local_id: a.local_id,
                    unused: (!mp2).then(|| lossy(&a.unused)),
                    name: lossy(&a.name),
                })
                .collect(),
            pas: self.pas.json(),
            particles: ParticlesJson {
                part: &p.part,
                swhc: &p.swhc,
                list3: &p.list3,
                list4: p.list4.as_deref(),
                spsc: mp2.then_some(p.spsc.as_deref()),
                srsc: mp2.then_some(p.srsc.as_deref()),
            },
            unknown: (!mp2).then_some(self.unknown),
            default_animation: mp2.then_some(self.unknown),
            bounds: self.bounds.as_ref().map(|b| {
                b.iter()
                    .map(|b| AnimBoundsJson {
                        name: lossy(&b.name),
                        min: b.min,
                        max: b.max,
                    })
                    .collect()
            }),
            effects: self.effects.as_ref().map(|e| {
                e.iter()
                    .map(|e| EffectJson {
                        name: lossy(&e.name),
                        components: e
                            .components
                            .iter()
                            .map(|c| EffectComponentJson {
                                name: lossy(&c.name),
                                kind: c.kind.as_str(),
                                id: c.id,
                                locator: match &c.locator {
                                    EffectLocator::Name(n) => Some(lossy(n)),
                                    EffectLocator::Bone(_) => None,
                                },
                                bone_id: match c.locator {
                                    EffectLocator::Name(_) => None,
                                    EffectLocator::Bone(b) => Some(b),
                                },
                                scale: c.scale,
                                parented_mode: c.parented_mode,
                                flags: c.flags,
                            })
                            .collect(),
                    })
                    .collect()
            }),
            overlay_cmdl: self.overlay.map(|(m, _)| m),
            overlay_cskr: self.overlay.map(|(_, s)| s),
            animation_index_list: self.animation_index_list.as_deref(),
            spatial_primitives: mp2.then_some(self.spatial_primitives),
            animated_scale: mp2.then_some(self.animated_scale),
            indexed_bounds: mp2.then_some(self.indexed_bounds.as_deref()),
        }
    }
}

/// The JSON form of a [`Character`]: MP1 has `unused` names and `unknown`, MP2 the CSPP,
/// scale flag, indexed bounds and `default_animation` in `unknown`'s place.
#[derive(Serialize)]
pub(crate) struct CharacterJson<'a> {
    index: u32,
    table_count: u16,
    name: Cow<'a, str>,
    cmdl: u32,
    cskr: u32,
    cinf: u32,
    animation_names: Vec<AnimNameJson<'a>>,
    pas: PasJson<'a>,
    particles: ParticlesJson<'a>,
    #[serde(skip_serializing_if = "Option::is_none")]
    unknown: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    default_animation: Option<u32>,
    bounds: Option<Vec<AnimBoundsJson<'a>>>,
    effects: Option<Vec<EffectJson<'a>>>,
    overlay_cmdl: Option<u32>,
    overlay_cskr: Option<u32>,
    animation_index_list: Option<&'a [u32]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    spatial_primitives: Option<Option<u32>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    animated_scale: Option<Option<u8>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    indexed_bounds: Option<Option<&'a [IndexedBounds]>>,
}

#[derive(Serialize)]
struct AnimNameJson<'a> {
    local_id: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    unused: Option<Cow<'a, str>>,
    name: Cow<'a, str>,
}

#[derive(Serialize)]
struct ParticlesJson<'a> {
    part: &'a [u32],
    swhc: &'a [u32],
    list3: &'a [u32],
    list4: Option<&'a [u32]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    spsc: Option<Option<&'a [u32]>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    srsc: Option<Option<&'a [u32]>>,
}

#[derive(Serialize)]
struct AnimBoundsJson<'a> {
    name: Cow<'a, str>,
    min: [f32; 3],
    max: [f32; 3],
}

#[derive(Serialize)]
struct EffectJson<'a> {
    name: Cow<'a, str>,
    components: Vec<EffectComponentJson<'a>>,
}

#[derive(Serialize)]
struct EffectComponentJson<'a> {
    name: Cow<'a, str>,
    #[serde(rename = "type")]
    kind: Cow<'a, str>,
    id: u32,
    /// MP1: the bone name.
    #[serde(skip_serializing_if = "Option::is_none")]
    locator: Option<Cow<'a, str>>,
    /// MP2: the bone id.
    #[serde(skip_serializing_if = "Option::is_none")]
    bone_id: Option<u32>,
    scale: f32,
    parented_mode: u32,
    flags: u32,
}

impl PasDatabase {
    pub(crate) fn json(&self) -> PasJson<'_> {
        PasJson {
            default_state: self.default_state,
            states: self
                .states
                .iter()
                .map(|s| PasStateJson {
                    state_id: s.state_id,
                    parms: s
                        .parms
                        .iter()
                        .map(|p| ParmJson {
                            parm_type: p.parm_type,
                            weight_function: p.weight_function,
                            weight: p.weight,
                            min: p.min,
                            max: p.max,
                        })
                        .collect(),
                    anims: &s.anims,
                })
                .collect(),
        }
    }
}

/// The JSON form of a [`PasDatabase`] (the magic is left out).
#[derive(Serialize)]
pub(crate) struct PasJson<'a> {
    default_state: u32,
    states: Vec<PasStateJson<'a>>,
}

#[derive(Serialize)]
struct PasStateJson<'a> {
    state_id: u32,
    parms: Vec<ParmJson>,
    anims: &'a [PasAnim],
}

#[derive(Serialize)]
struct ParmJson {
    #[serde(rename = "type")]
    parm_type: u32,
    weight_function: u32,
    weight: f32,
    min: PasValue,
    max: PasValue,
}

impl EventNode {
    fn json(&self) -> NodeJson<'_> {
        NodeJson {
            version: self.version,
            name: lossy(&self.name),
            name_hash: self.name_hash,
            poi_type: self.poi_type,
            time: time_json(&self.time),
            index: self.index,
            unique: self.unique,
            weight: self.weight,
            character_index: self.character_index,
            flags: self.flags,
        }
    }
}

impl EventSet {
    pub(crate) fn json(&self) -> EventSetJson<'_> {
        EventSetJson {
            version: self.version,
            bool_nodes: self
                .bool_nodes
                .iter()
                .map(|n| BoolNodeJson {
                    base: n.base.json(),
                    value: n.value,
                })
                .collect(),
            int32_nodes: self
                .int32_nodes
                .iter()
                .map(|n| Int32NodeJson {
                    base: n.base.json(),
                    value: n.value,
                    locator: lossy(&n.locator),
                })
                .collect(),
            particle_nodes: self
                .particle_nodes
                .iter()
                .map(|n| ParticleNodeJson {
                    base: n.base.json(),
                    duration: n.duration,
                    particle_type: n.kind.as_str(),
                    particle_id: n.id,
                    bone_id: n.bone_id,
                    scale: n.scale,
                    parent_mode: n.parent_mode,
                })
                .collect(),
            sound_nodes: self.sound_nodes.as_ref().map(|v| {
                v.iter()
                    .map(|n| SoundNodeJson {
                        base: n.base.json(),
                        sound_id: n.sound_id,
                        falloff: n.falloff,
                        max_distance: n.max_distance,
                        tail: n.tail.as_ref(),
                    })
                    .collect()
            }),
        }
    }
}

/// The JSON form of an [`EventSet`].
#[derive(Serialize)]
pub(crate) struct EventSetJson<'a> {
    version: u32,
    bool_nodes: Vec<BoolNodeJson<'a>>,
    int32_nodes: Vec<Int32NodeJson<'a>>,
    particle_nodes: Vec<ParticleNodeJson<'a>>,
    sound_nodes: Option<Vec<SoundNodeJson<'a>>>,
}

/// The members every node starts with (`name_hash` only from node version 3).
#[derive(Serialize)]
struct NodeJson<'a> {
    version: u16,
    name: Cow<'a, str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    name_hash: Option<u32>,
    #[serde(rename = "type")]
    poi_type: u16,
    time: (f32, u32),
    index: i32,
    unique: u8,
    weight: f32,
    character_index: i32,
    flags: u32,
}

#[derive(Serialize)]
struct BoolNodeJson<'a> {
    #[serde(flatten)]
    base: NodeJson<'a>,
    value: u8,
}

#[derive(Serialize)]
struct Int32NodeJson<'a> {
    #[serde(flatten)]
    base: NodeJson<'a>,
    value: i32,
    locator: Cow<'a, str>,
}

#[derive(Serialize)]
struct ParticleNodeJson<'a> {
    #[serde(flatten)]
    base: NodeJson<'a>,
    duration: u32,
    particle_type: Cow<'a, str>,
    particle_id: u32,
    bone_id: u32,
    scale: f32,
    parent_mode: u32,
}

#[derive(Serialize)]
struct SoundNodeJson<'a> {
    #[serde(flatten)]
    base: NodeJson<'a>,
    sound_id: i32,
    falloff: f32,
    max_distance: f32,
    #[serde(flatten)]
    tail: Option<&'a SoundTail>,
}

impl Ancs {
    /// A standalone document `{"characters": [...]}` holding [`Ancs::extract_characters`].
    ///
    /// Needs the `json` feature (on by default).
    pub fn extract_index_json(&self) -> String {
        #[derive(Serialize)]
        struct Doc {
            characters: Vec<ExtractedCharacter>,
        }
        json::to_string(&Doc {
            characters: self.extract_characters(),
        })
    }
}

/// One character of [`Ancs::to_json`]'s `characters` summary.
#[derive(Serialize)]
pub(crate) struct IndexJson<'a> {
    index: u32,
    name: Cow<'a, str>,
    cmdl: u32,
    cskr: u32,
    cinf: u32,
    overlay_cmdl: Option<u32>,
    overlay_cskr: Option<u32>,
    animations: Vec<IndexedAnimationJson<'a>>,
}

#[derive(Serialize)]
struct IndexedAnimationJson<'a> {
    local_id: u32,
    name: Cow<'a, str>,
    meta_index: Option<u32>,
    meta_name: Option<Cow<'a, str>>,
    kind: Option<MetaKind>,
    anim_ids: Vec<u32>,
    primitives: Vec<IndexedPrimitiveJson<'a>>,
}

#[derive(Serialize)]
struct IndexedPrimitiveJson<'a> {
    anim: u32,
    index: u32,
    name: Cow<'a, str>,
}

impl<'a> IndexJson<'a> {
    pub(crate) fn new(c: &'a CharacterIndex) -> Self {
        IndexJson {
            index: c.index,
            name: lossy(&c.name),
            cmdl: c.cmdl,
            cskr: c.cskr,
            cinf: c.cinf,
            overlay_cmdl: c.overlay.map(|(m, _)| m),
            overlay_cskr: c.overlay.map(|(_, s)| s),
            animations: c
                .animations
                .iter()
                .map(|a| IndexedAnimationJson {
                    local_id: a.local_id,
                    name: lossy(&a.name),
                    meta_index: a.meta_index,
                    meta_name: a.meta_name.as_deref().map(lossy),
                    kind: a.kind,
                    anim_ids: a.anim_ids(),
                    primitives: a
                        .primitives
                        .iter()
                        .map(|p| IndexedPrimitiveJson {
                            anim: p.anim,
                            index: p.index,
                            name: lossy(&p.name),
                        })
                        .collect(),
                })
                .collect(),
        }
    }
}

/// The JSON form of a meta-animation tree: `kind`, then the node's members.
pub(crate) struct MetaAnimJson<'a>(pub(crate) &'a MetaAnim);

#[derive(Serialize)]
struct PlayJson<'a> {
    kind: MetaKind,
    anim: u32,
    primitive_index: u32,
    primitive_name: Cow<'a, str>,
    start_time: (f32, u32),
}

#[derive(Serialize)]
struct BlendJson<'a> {
    kind: MetaKind,
    a: MetaAnimJson<'a>,
    b: MetaAnimJson<'a>,
    blend: f32,
    flag: u8,
}

#[derive(Serialize)]
struct ChildrenJson<T> {
    kind: MetaKind,
    children: Vec<T>,
}

#[derive(Serialize)]
struct RandomChildJson<'a> {
    anim: MetaAnimJson<'a>,
    threshold: u32,
}

impl Serialize for MetaAnimJson<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> core::result::Result<S::Ok, S::Error> {
        let kind = self.0.kind();
        match self.0 {
            MetaAnim::Play(p) => PlayJson {
                kind,
                anim: p.anim,
                primitive_index: p.index,
                primitive_name: lossy(&p.name),
                start_time: time_json(&p.start_time),
            }
            .serialize(s),
            MetaAnim::Blend(b) | MetaAnim::PhaseBlend(b) => BlendJson {
                kind,
                a: MetaAnimJson(&b.a),
                b: MetaAnimJson(&b.b),
                blend: b.blend,
                flag: b.flag,
            }
            .serialize(s),
            MetaAnim::Random(c) => ChildrenJson {
                kind,
                children: c
                    .iter()
                    .map(|c| RandomChildJson {
                        anim: MetaAnimJson(&c.anim),
                        threshold: c.threshold,
                    })
                    .collect(),
            }
            .serialize(s),
            MetaAnim::Sequence(c) => ChildrenJson {
                kind,
                children: c.iter().map(MetaAnimJson).collect(),
            }
            .serialize(s),
        }
    }
}

/// The JSON form of a meta-transition: `kind`, then the node's members.
pub(crate) struct MetaTransJson<'a>(pub(crate) &'a MetaTrans);

#[derive(Serialize)]
struct TreeJson<'a> {
    kind: &'static str,
    anim: MetaAnimJson<'a>,
}

#[derive(Serialize)]
struct ParamsJson {
    kind: &'static str,
    duration: (f32, u32),
    unknown: u8,
    run_a: u8,
    flags: u32,
}

#[derive(Serialize)]
struct SnapJson {
    kind: &'static str,
}

impl Serialize for MetaTransJson<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> core::result::Result<S::Ok, S::Error> {
        match self.0 {
            MetaTrans::MetaAnim(m) => TreeJson {
                kind: "MetaAnim",
                anim: MetaAnimJson(m),
            }
            .serialize(s),
            MetaTrans::Trans(p) | MetaTrans::PhaseTrans(p) => ParamsJson {
                kind: if matches!(self.0, MetaTrans::Trans(_)) {
                    "Trans"
                } else {
                    "PhaseTrans"
                },
                duration: time_json(&p.duration),
                unknown: p.unknown,
                run_a: p.run_a,
                flags: p.flags,
            }
            .serialize(s),
            MetaTrans::Snap => SnapJson { kind: "Snap" }.serialize(s),
        }
    }
}
