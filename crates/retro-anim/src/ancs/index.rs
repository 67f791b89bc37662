//! The character index an extractor reports (§3.10): AnimNames resolved through the index
//! list and the meta-animation trees.

use super::*;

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
    /// MP2's animated-scale flag (None in MP1 and when T ≤ 7): whether the engine applies the
    /// ANIMs' scale channels to this character (spec §9.3).
    pub animated_scale: Option<bool>,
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

impl Ancs {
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
                animated_scale: c.animated_scale.map(|b| b != 0),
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

    /// What `extract` reports of each character (the `characters` of `NAME.pak.json`): name,
    /// skeleton, model, skin, and per AnimName its name, ANIM ids and root kind. With the `json`
    /// feature it serializes as that JSON, which `Pak::to_listing_json_with` can append to a PAK
    /// listing.
    pub fn extract_characters(&self) -> Vec<ExtractedCharacter> {
        self.character_index()
            .iter()
            .map(|c| ExtractedCharacter {
                name: lossy(&c.name).into_owned(),
                skeleton: c.cinf,
                model: c.cmdl,
                skin: c.cskr,
                animations: c
                    .animations
                    .iter()
                    .map(|a| ExtractedAnimation {
                        name: lossy(&a.name).into_owned(),
                        anim_ids: a.anim_ids(),
                        kind: a.kind,
                    })
                    .collect(),
            })
            .collect()
    }
}

/// One character as `extract` reports it ([`Ancs::extract_characters`]).
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
pub struct ExtractedCharacter {
    /// The character's name (bytes that are not UTF-8 become U+FFFD).
    pub name: String,
    /// Skeleton (CINF) id.
    pub skeleton: u32,
    /// Model (CMDL) id.
    pub model: u32,
    /// Skin-rules (CSKR) id.
    pub skin: u32,
    /// Every AnimName in file order.
    pub animations: Vec<ExtractedAnimation>,
}

/// One AnimName of an [`ExtractedCharacter`].
#[derive(Debug, Clone, PartialEq, Eq)]
#[cfg_attr(feature = "json", derive(serde::Serialize))]
pub struct ExtractedAnimation {
    /// The AnimName's name.
    pub name: String,
    /// The distinct ANIM ids of its tree, in first-occurrence order.
    pub anim_ids: Vec<u32>,
    /// The tree's root kind; None when the AnimName does not resolve.
    pub kind: Option<MetaKind>,
}

impl Ancs {
    /// The events of meta-animation `meta_index` as an [`Evnt`](crate::evnt::Evnt): in MP2 its
    /// event set (§6.3, paired with the meta-animations by index), converted by
    /// [`EventSet::to_evnt`] so that they are shown and exported like MP1's EVNT files. None
    /// for MP1 (whose events are EVNT resources named by the animation-resource table) and
    /// for an index without an event set.
    pub fn events_for_meta(&self, meta_index: u32) -> Option<crate::evnt::Evnt> {
        self.event_set(meta_index).map(EventSet::to_evnt)
    }

    /// The MP2 event set of meta-animation `meta_index`, as stored.
    pub fn event_set(&self, meta_index: u32) -> Option<&EventSet> {
        self.animation_set
            .event_sets
            .as_ref()?
            .get(usize::try_from(meta_index).ok()?)
    }
}
