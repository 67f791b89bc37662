//! CINF skeletons (spec §8, §8.1): `CCharLayoutInfo`, the bone tree with model-space rest
//! positions, the engine's build order and the bone names. MP2 bones also store two
//! quaternions, which the engine loads but never poses with (kept for byte-exact rewrites).
//!
//! ```
//! use retro_anim::{cinf::Cinf, Game};
//! let bytes = include_bytes!("../../../tests-data/vectors/cinf_named.cinf");
//! let cinf = Cinf::parse(bytes, Game::Mp1)?;
//! assert_eq!(cinf.write(), bytes.to_vec()); // byte-exact, padding included
//! assert_eq!(cinf.name_of(4).as_deref(), Some("Pelvis"));
//! assert!(cinf.validate().is_empty());
//! # Ok::<(), retro_anim::Error>(())
//! ```

use crate::bytes::{ByteReader, ByteWriter};
use crate::check::Finding;
use crate::error::Result;
use crate::game::Game;
use crate::math::Quat;
use std::borrow::Cow;
use std::collections::HashMap;

#[cfg(feature = "json")]
mod json_form;

/// Bone ids must stay below this, and the bone count at or below it, in both games: every
/// engine lookup table has this many entries (spec §0.2, [`Game::bone_id_limit`]).
pub const MAX_BONES: u32 = 100;

/// Bytes of an MP1 bone without its linked ids: id, parent id, origin, linked count (MP2 adds
/// two quaternions before the count).
const BONE_FIXED_SIZE: usize = 24;
/// The two quaternions of an MP2 bone.
const MP2_ROTATIONS_SIZE: usize = 32;
/// Smallest name entry: an empty string's NUL and the bone id.
const NAME_MIN_SIZE: usize = 5;

/// One bone (`CCharLayoutNode`) as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct Bone {
    /// +0x00: segment id (the engine keeps the low byte; must be < 100).
    pub id: u32,
    /// +0x04: parent id; the game's sentinel ([`Game::root_parent`]: 2, MP2 97) for the root.
    pub parent_id: u32,
    /// +0x08: model-space rest position.
    pub origin: [f32; 3],
    /// MP2 only, +0x14: `mRotation` and `mLocalRotation` (w, x, y, z each), never used for
    /// posing by the engine.
    pub rotations: Option<[Quat; 2]>,
    /// Count, then ids: connected bones as stored (the parent when it is a bone, then the
    /// children).
    pub linked_ids: Vec<u32>,
}

impl Bone {
    /// Bytes this bone takes in the file.
    pub fn size(&self) -> usize {
        BONE_FIXED_SIZE
            + self.rotations.map_or(0, |_| MP2_ROTATIONS_SIZE)
            + 4 * self.linked_ids.len()
    }

    /// Offset of the linked count from the bone's start.
    fn linked_count_offset(&self) -> usize {
        BONE_FIXED_SIZE - 4 + self.rotations.map_or(0, |_| MP2_ROTATIONS_SIZE)
    }
}

/// One entry of the name table: a NUL-terminated string, then a bone id.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BoneName {
    /// The name bytes without the NUL (raw, so round trips are exact).
    pub name: Vec<u8>,
    /// The bone the name belongs to.
    pub bone_id: u32,
}

impl BoneName {
    /// The name as text; bytes that are not UTF-8 become U+FFFD.
    pub fn name_str(&self) -> Cow<'_, str> {
        String::from_utf8_lossy(&self.name)
    }

    /// Bytes this entry takes in the file.
    pub fn size(&self) -> usize {
        self.name.len() + 1 + 4
    }
}

/// A parsed CINF file: the raw layout, which writes back byte for byte.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Cinf {
    /// The game whose layout the file uses.
    pub game: Game,
    /// Bones in file order (lookups go by id, not by position).
    pub bones: Vec<Bone>,
    /// The segment list: the bones the engine samples and poses, in order.
    pub build_order: Vec<u32>,
    /// The name table.
    pub names: Vec<BoneName>,
    /// Bytes after the name table (normally 0xFF PAK padding), kept verbatim.
    pub trailing: Vec<u8>,
}

/// File offsets of the variable-position parts of a CINF, computed from its layout.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CinfLayout {
    /// Start of each bone (its id field), in file order.
    pub bones: Vec<usize>,
    /// The segment list's count word (the ids follow it).
    pub build_order_count: usize,
    /// The name table's count word.
    pub name_count: usize,
    /// Start of each name entry (its string).
    pub names: Vec<usize>,
    /// First trailing byte (the end of the structured data).
    pub trailing: usize,
}

fn read_quat(r: &mut ByteReader<'_>, field: &'static str) -> Result<Quat> {
    Ok([r.f32(field)?, r.f32(field)?, r.f32(field)?, r.f32(field)?])
}

impl Cinf {
    /// Parses a whole CINF file. Bytes after the name table are kept as [`Cinf::trailing`].
    pub fn parse(data: &[u8], game: Game) -> Result<Self> {
        let mut r = ByteReader::new(data);
        let bones = r.list("bone count", BONE_FIXED_SIZE, |r| {
            let id = r.u32("bone id")?;
            let parent_id = r.u32("bone parent id")?;
            let origin = [
                r.f32("bone origin x")?,
                r.f32("bone origin y")?,
                r.f32("bone origin z")?,
            ];
            let rotations = match game {
                Game::Mp1 => None,
                Game::Mp2 => Some([read_quat(r, "bone rotation")?, {
                    read_quat(r, "bone local rotation")?
                }]),
            };
            let linked_ids = r.u32_list("bone linked count", "bone linked id")?;
            Ok(Bone {
                id,
                parent_id,
                origin,
                rotations,
                linked_ids,
            })
        })?;
        let build_order = r.u32_list("segment list count", "segment list id")?;
        let names = r.list("name count", NAME_MIN_SIZE, |r| {
            let name = r.cstring("bone name")?;
            let bone_id = r.u32("bone name id")?;
            Ok(BoneName { name, bone_id })
        })?;
        let trailing = r.rest().to_vec();
        Ok(Cinf {
            game,
            bones,
            build_order,
            names,
            trailing,
        })
    }

    /// Writes the file back, reproducing the parsed bytes exactly.
    pub fn write(&self) -> Vec<u8> {
        let mut w = ByteWriter::new();
        w.u32(self.bones.len() as u32);
        for b in &self.bones {
            w.u32(b.id);
            w.u32(b.parent_id);
            for &c in &b.origin {
                w.f32(c);
            }
            for q in b.rotations.iter().flatten() {
                for &c in q {
                    w.f32(c);
                }
            }
            w.u32(b.linked_ids.len() as u32);
            for &l in &b.linked_ids {
                w.u32(l);
            }
        }
        w.u32(self.build_order.len() as u32);
        for &id in &self.build_order {
            w.u32(id);
        }
        w.u32(self.names.len() as u32);
        for n in &self.names {
            w.cstring(&n.name);
            w.u32(n.bone_id);
        }
        w.bytes(&self.trailing);
        w.into_vec()
    }

    /// File offsets of every bone, the two later count words, each name entry and the padding.
    pub fn layout(&self) -> CinfLayout {
        let mut pos = 4;
        let mut bones = Vec::with_capacity(self.bones.len());
        for b in &self.bones {
            bones.push(pos);
            pos += b.size();
        }
        let build_order_count = pos;
        pos += 4 + 4 * self.build_order.len();
        let name_count = pos;
        pos += 4;
        let mut names = Vec::with_capacity(self.names.len());
        for n in &self.names {
            names.push(pos);
            pos += n.size();
        }
        CinfLayout {
            bones,
            build_order_count,
            name_count,
            names,
            trailing: pos,
        }
    }

    /// File offset of each bone (its id field), in file order.
    pub fn bone_offsets(&self) -> Vec<usize> {
        self.layout().bones
    }

    /// The bone with this id (the first one, if the file repeats an id).
    pub fn bone(&self, id: u32) -> Option<&Bone> {
        self.bones.iter().find(|b| b.id == id)
    }

    /// The first name the name table gives this bone, as text (lossy for non-UTF-8 bytes).
    pub fn name_of(&self, id: u32) -> Option<String> {
        self.names
            .iter()
            .find(|n| n.bone_id == id)
            .map(|n| n.name_str().into_owned())
    }

    /// The parent of bone `id` when that parent is itself a bone of the skeleton; `None` for the
    /// root (parent = the game's sentinel), a dangling parent, or an unknown `id`.
    pub fn parent_of(&self, id: u32) -> Option<u32> {
        let b = self.bone(id)?;
        if b.parent_id == self.game.root_parent() {
            return None;
        }
        self.bone(b.parent_id).map(|p| p.id)
    }

    /// The rest local offset of bone `id` (spec §7): `origin − parent origin`, or `origin` when
    /// the parent is not a bone of the skeleton. Zero for an id the skeleton lacks.
    pub fn rest_offset(&self, id: u32) -> [f32; 3] {
        let Some(b) = self.bone(id) else {
            return [0.0; 3];
        };
        match self.parent_of(id).and_then(|p| self.bone(p)) {
            Some(p) => [
                b.origin[0] - p.origin[0],
                b.origin[1] - p.origin[1],
                b.origin[2] - p.origin[2],
            ],
            None => b.origin,
        }
    }

    /// Checks the rules the engine relies on: bone count ≤ 100, ids < 100 and unique and not the
    /// sentinel, parents resolve (or are the sentinel) without cycles, and every id in the build
    /// order, the name table and the linked lists is a bone. Findings come in file order.
    pub fn validate(&self) -> Vec<Finding> {
        let sentinel = self.game.root_parent();
        let limit = self.game.bone_id_limit();
        let layout = self.layout();
        let mut out = Vec::new();
        let mut push = |rule: &'static str, offset: usize, message: String| {
            out.push(Finding::error(rule, offset, message));
        };
        if self.bones.len() > limit as usize {
            push(
                "bone-count",
                0,
                format!(
                    "{} bones, but the engine's tables hold {limit}",
                    self.bones.len()
                ),
            );
        }
        // First index of each id: lookups go by id, and a repeated id is a finding of its own.
        let mut index: HashMap<u32, usize> = HashMap::with_capacity(self.bones.len());
        for (i, (b, &off)) in self.bones.iter().zip(&layout.bones).enumerate() {
            if b.id >= limit {
                push(
                    "bone-id-range",
                    off,
                    format!("bone id {} is not below {limit}", b.id),
                );
            }
            if b.id == sentinel {
                push(
                    "bone-id-sentinel",
                    off,
                    format!("bone id {sentinel} is the sentinel parent, not a bone"),
                );
            }
            if let Some(&first) = index.get(&b.id) {
                push(
                    "duplicate-bone-id",
                    off,
                    format!("bone id {} already used by bone #{first}", b.id),
                );
            } else {
                index.insert(b.id, i);
            }
        }
        let resolves = |id: u32| id != sentinel && index.contains_key(&id);
        let parent_idx: Vec<Option<usize>> = self
            .bones
            .iter()
            .map(|b| {
                if b.parent_id == sentinel {
                    None
                } else {
                    index.get(&b.parent_id).copied()
                }
            })
            .collect();
        // MP2 poses bone 0 as the root whatever its parent, as long as that is not a bone (the
        // linear path, spec §8.1 and §9.3): another "no parent" than the sentinel is a warning.
        let mp2_root = |b: &Bone| self.game == Game::Mp2 && b.id == 0 && !resolves(b.parent_id);
        let mut warnings = Vec::new();
        for (b, &off) in self.bones.iter().zip(&layout.bones) {
            if b.parent_id != sentinel && mp2_root(b) {
                let message = format!(
                    "root bone 0's parent is {:#X}, not MP2's sentinel {sentinel}; the MP2 pose path treats it alike (no parent)",
                    b.parent_id
                );
                warnings.push(Finding::warning("root-parent", off + 4, message));
            } else if b.parent_id != sentinel && !resolves(b.parent_id) {
                push(
                    "parent-missing",
                    off + 4,
                    format!(
                        "bone {}'s parent {} is neither a bone nor the sentinel {sentinel}",
                        b.id, b.parent_id
                    ),
                );
            }
        }
        for i in bones_in_cycles(&parent_idx) {
            let b = &self.bones[i];
            push(
                "parent-cycle",
                layout.bones[i] + 4,
                format!(
                    "bone {}'s parent chain loops without reaching the sentinel {sentinel}",
                    b.id
                ),
            );
        }
        for (b, &off) in self.bones.iter().zip(&layout.bones) {
            for (j, &l) in b.linked_ids.iter().enumerate() {
                // A root lists its parent, the sentinel, among its links (spec §8.1).
                let root_link = l == sentinel && b.parent_id == sentinel;
                if !resolves(l) && !root_link {
                    push(
                        "linked-id-missing",
                        off + b.linked_count_offset() + 4 + 4 * j,
                        format!("bone {} links to {l}, which is not a bone", b.id),
                    );
                }
            }
        }
        for (j, &id) in self.build_order.iter().enumerate() {
            if !resolves(id) {
                push(
                    "build-order-missing",
                    layout.build_order_count + 4 + 4 * j,
                    format!("segment list entry {j} is {id}, which is not a bone"),
                );
            }
        }
        for (n, &off) in self.names.iter().zip(&layout.names) {
            if !resolves(n.bone_id) {
                push(
                    "name-bone-missing",
                    off + n.name.len() + 1,
                    format!(
                        "name {} belongs to {}, which is not a bone",
                        crate::text::string(&n.name_str()),
                        n.bone_id
                    ),
                );
            }
        }
        if self.game == Game::Mp2 {
            // The MP2 pose path reads bones by index 0..N-1 in order (spec §8.1).
            for id in 0..self.build_order.len() as u32 {
                if !index.contains_key(&id) {
                    push(
                        "linear-id-missing",
                        layout.build_order_count,
                        format!(
                            "the segment list has {} entries but there is no bone {id}; MP2 poses bones 0..N-1 by index",
                            self.build_order.len()
                        ),
                    );
                }
            }
            for (b, &off) in self.bones.iter().zip(&layout.bones) {
                if b.parent_id != sentinel && b.parent_id >= b.id && !mp2_root(b) {
                    push(
                        "parent-order",
                        off + 4,
                        format!(
                            "bone {}'s parent {} is not a smaller id; MP2 builds the pose in id order",
                            b.id, b.parent_id
                        ),
                    );
                }
            }
        }
        out.extend(warnings);
        out.sort_by_key(|f| f.offset);
        out
    }
}

/// Indices of the bones that lie on a parent cycle, in ascending order. `parent[i]` is the index
/// of bone i's parent, or `None` where the chain ends. Linear time: each bone is walked once.
fn bones_in_cycles(parent: &[Option<usize>]) -> Vec<usize> {
    const NEW: u8 = 0;
    const ON_PATH: u8 = 1;
    const DONE: u8 = 2;
    let mut state = vec![NEW; parent.len()];
    let mut in_cycle = vec![false; parent.len()];
    let mut path = Vec::new();
    for start in 0..parent.len() {
        path.clear();
        let mut cur = Some(start);
        while let Some(i) = cur {
            match state.get(i).copied() {
                Some(NEW) => {
                    state[i] = ON_PATH;
                    path.push(i);
                    cur = parent[i];
                }
                Some(ON_PATH) => {
                    // Back on this walk's own path: everything from `i` on is the loop.
                    if let Some(p) = path.iter().position(|&j| j == i) {
                        for &j in &path[p..] {
                            in_cycle[j] = true;
                        }
                    }
                    break;
                }
                _ => break,
            }
        }
        for &j in &path {
            state[j] = DONE;
        }
    }
    (0..parent.len()).filter(|&i| in_cycle[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::Severity;
    use crate::error::Error;

    fn bone(id: u32, parent_id: u32, origin: [f32; 3], linked_ids: &[u32]) -> Bone {
        Bone {
            rotations: None,
            id,
            parent_id,
            origin,
            linked_ids: linked_ids.to_vec(),
        }
    }

    fn sample() -> Cinf {
        Cinf {
            game: crate::Game::Mp1,
            bones: vec![
                bone(3, 2, [0.0, 0.0, 0.0], &[4]),
                bone(4, 3, [0.0, 0.0, 1.0], &[3, 5]),
                bone(5, 4, [0.5, 0.0, 1.5], &[4]),
            ],
            build_order: vec![3, 4, 5],
            names: vec![
                BoneName {
                    name: b"root".to_vec(),
                    bone_id: 3,
                },
                BoneName {
                    name: Vec::new(),
                    bone_id: 5,
                },
            ],
            trailing: vec![0xFF; 3],
        }
    }

    /// An MP2 skeleton: ids 0..N-1, each parent a smaller id, bone 0's parent `root_parent`.
    fn mp2(root_parent: u32, parents: &[u32]) -> Cinf {
        let mut bones = vec![bone(0, root_parent, [0.0; 3], &[])];
        for (i, &p) in parents.iter().enumerate() {
            bones.push(bone(i as u32 + 1, p, [0.0, 0.0, 1.0], &[]));
        }
        let mut c = Cinf {
            game: crate::Game::Mp2,
            build_order: (0..bones.len() as u32).collect(),
            bones,
            names: Vec::new(),
            trailing: Vec::new(),
        };
        for b in &mut c.bones {
            b.rotations = Some(Default::default());
        }
        c
    }

    #[test]
    fn mp2_root_parent_other_than_the_sentinel_is_a_warning() {
        assert!(mp2(97, &[0, 1]).validate().is_empty());
        // 0xFFFFFFFF (what the Echoes character vectors hold) reads as id 255, not a bone: the
        // linear pose path poses bone 0 as the root either way.
        let f = mp2(0xFFFF_FFFF, &[0, 1]).validate();
        assert_eq!(f.len(), 1, "{f:?}");
        assert_eq!(
            (f[0].rule, f[0].severity, f[0].offset),
            ("root-parent", Severity::Warning, 8)
        );
        // Any other bone with a parent that is not a bone stays an error.
        let f = mp2(97, &[0, 0xFFFF_FFFF]).validate();
        let rules: Vec<_> = f.iter().map(|f| (f.rule, f.severity)).collect();
        assert!(
            rules.contains(&("parent-missing", Severity::Error)),
            "{f:?}"
        );
        assert!(rules.contains(&("parent-order", Severity::Error)), "{f:?}");
    }

    #[test]
    fn round_trip_and_layout() {
        let c = sample();
        let bytes = c.write();
        assert_eq!(Cinf::parse(&bytes, crate::Game::Mp1), Ok(c.clone()));
        let l = c.layout();
        assert_eq!(l.bones, vec![4, 4 + 28, 4 + 28 + 32]);
        assert_eq!(l.build_order_count, 4 + 28 + 32 + 28);
        assert_eq!(l.name_count, l.build_order_count + 16);
        assert_eq!(l.names, vec![l.name_count + 4, l.name_count + 4 + 9]);
        assert_eq!(l.trailing, bytes.len() - 3);
        // The layout agrees with the bytes: each bone offset holds that bone's id.
        for (b, &off) in c.bones.iter().zip(&l.bones) {
            assert_eq!(bytes[off..off + 4], b.id.to_be_bytes());
        }
    }

    #[test]
    fn helpers() {
        let c = sample();
        assert_eq!(c.bone(4).map(|b| b.parent_id), Some(3));
        assert!(c.bone(9).is_none());
        assert_eq!(c.name_of(3).as_deref(), Some("root"));
        assert_eq!(c.name_of(5).as_deref(), Some(""));
        assert_eq!(c.name_of(4), None);
        assert_eq!(c.parent_of(3), None);
        assert_eq!(c.parent_of(5), Some(4));
        assert_eq!(c.rest_offset(3), [0.0, 0.0, 0.0]);
        assert_eq!(c.rest_offset(5), [0.5, 0.0, 0.5]);
        assert_eq!(c.rest_offset(42), [0.0; 3]);
        assert!(c.validate().is_empty(), "{:?}", c.validate());
    }

    #[test]
    fn rest_offset_of_orphan_is_origin() {
        let mut c = sample();
        c.bones[2].parent_id = 77;
        assert_eq!(c.parent_of(5), None);
        assert_eq!(c.rest_offset(5), [0.5, 0.0, 1.5]);
    }

    #[test]
    fn a_root_may_link_its_sentinel_parent() {
        let mut c = sample();
        c.bones[0].linked_ids = vec![2, 4];
        assert!(c.validate().is_empty(), "{:?}", c.validate());
        c.bones[1].linked_ids = vec![2, 3, 5];
        let rules: Vec<&str> = c.validate().iter().map(|f| f.rule).collect();
        assert_eq!(rules, vec!["linked-id-missing"]);
    }

    #[test]
    fn validate_reports_each_rule_at_its_field() {
        let mut c = sample();
        c.bones.push(bone(120, 2, [0.0; 3], &[])); // id out of range
        c.bones.push(bone(4, 3, [0.0; 3], &[])); // duplicate
        c.bones.push(bone(7, 8, [0.0; 3], &[])); // 7 -> 8 -> 7
        c.bones.push(bone(8, 7, [0.0; 3], &[50])); // linked id missing
        c.bones.push(bone(9, 60, [0.0; 3], &[])); // parent missing
        c.build_order.push(61);
        c.names.push(BoneName {
            name: b"x".to_vec(),
            bone_id: 62,
        });
        let l = c.layout();
        let f = c.validate();
        let got: Vec<(&str, usize)> = f.iter().map(|f| (f.rule, f.offset)).collect();
        assert_eq!(
            got,
            vec![
                ("bone-id-range", l.bones[3]),
                ("duplicate-bone-id", l.bones[4]),
                ("parent-cycle", l.bones[5] + 4),
                ("parent-cycle", l.bones[6] + 4),
                ("linked-id-missing", l.bones[6] + 24),
                ("parent-missing", l.bones[7] + 4),
                ("build-order-missing", l.build_order_count + 4 + 12),
                ("name-bone-missing", l.names[2] + 2),
            ]
        );
        assert!(f[0].to_string().contains("0x"));
    }

    #[test]
    fn self_parent_is_a_cycle_and_sentinel_id_is_flagged() {
        let c = Cinf {
            bones: vec![bone(3, 3, [0.0; 3], &[]), bone(2, 2, [0.0; 3], &[])],
            ..Cinf::default()
        };
        let rules: Vec<&str> = c.validate().iter().map(|f| f.rule).collect();
        assert_eq!(rules, vec!["parent-cycle", "bone-id-sentinel"]);
    }

    #[test]
    fn huge_counts_fail_before_allocating() {
        let mut bytes = 0xFFFF_FFFFu32.to_be_bytes().to_vec();
        bytes.extend_from_slice(&[0; 64]);
        assert!(matches!(
            Cinf::parse(&bytes, crate::Game::Mp1),
            Err(Error::CountTooLarge {
                field: "bone count",
                offset: 0,
                ..
            })
        ));
    }

    #[test]
    fn every_truncation_fails() {
        let mut c = sample();
        c.trailing.clear();
        let bytes = c.write();
        for n in 0..bytes.len() {
            assert!(
                Cinf::parse(&bytes[..n], crate::Game::Mp1).is_err(),
                "length {n}"
            );
        }
    }
}
