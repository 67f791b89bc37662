//! CSKR skin rules (MP1, containers spec §4; ANIM spec §7 and §12): which bones move each vertex
//! of a model, with the two trailer counts the engine reads after the rules, and the skinning
//! rule that turns posed bones into vertex positions.
//!
//! ```
//! use retro_anim::cskr::Cskr;
//! let bytes = include_bytes!("../../../tests-data/vectors-character/humanoid.cskr");
//! let cskr = Cskr::parse(bytes, retro_anim::Game::Mp1)?;
//! assert_eq!(cskr.write(), bytes.to_vec()); // byte-exact, trailer and padding included
//! assert_eq!(cskr.vertex_total(), 29);
//! // Position 5 falls in rule 1 (positions 4..8): two bones share it.
//! let w = cskr.weights_for(5);
//! assert_eq!((w[0].bone_id, w[1].bone_id), (4, 5));
//! # Ok::<(), retro_anim::Error>(())
//! ```

use crate::bytes::{ByteReader, ByteWriter};
use crate::check::{Finding, Severity};
use crate::cinf::{Cinf, MAX_BONES};
use crate::cmdl::{Attribute, Cmdl, VertexIndices};
use crate::error::{Error, Result};
use crate::math::{quat_rotate, Quat, Vec3, IDENTITY};
use crate::pose::{BonePose, ROOT_MOTION_BONE};
use crate::Game;
use std::collections::HashMap;

#[cfg(feature = "json")]
mod json_form;

/// The engine skins with this many weights of each rule and reads the rest without using them
/// (ASM `StreamInSkinWeighting`).
pub const ENGINE_WEIGHTS: usize = 3;

/// How far the sum of a rule's used weights may stray from 1 before [`Cskr::validate`] warns.
pub const WEIGHT_SUM_TOLERANCE: f32 = 1e-3;

/// Smallest rule: its weight count and its vertex count, no weights.
const RULE_MIN_SIZE: usize = 8;
/// One weight: bone id and weight.
const WEIGHT_SIZE: usize = 8;
/// The trailer word that announces the count form (`FFFFFFFF, count`).
const COUNT_FORM_MARKER: i32 = -1;

/// One weight of a rule as stored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weight {
    /// CINF bone (segment) id, as stored; the engine uses its low 8 bits.
    pub bone_id: u32,
    /// The weight, used as stored (the engine does not normalise).
    pub weight: f32,
}

/// One skin rule: a run of consecutive vertices bound to the same weighted bones.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SkinRule {
    /// Every stored weight, in file order (the engine uses the first [`ENGINE_WEIGHTS`]).
    pub weights: Vec<Weight>,
    /// How many consecutive positions (and normals) this rule covers.
    pub vertex_count: u32,
}

impl SkinRule {
    /// The weights the engine uses: the first [`ENGINE_WEIGHTS`].
    pub fn engine_weights(&self) -> &[Weight] {
        let n = self.weights.len().min(ENGINE_WEIGHTS);
        self.weights.get(..n).unwrap_or(&[])
    }

    /// Bytes this rule takes in the file.
    pub fn size(&self) -> usize {
        RULE_MIN_SIZE + WEIGHT_SIZE * self.weights.len()
    }
}

/// One of the two trailer counts (vertices, then normals), in either stored form.
#[derive(Debug, Clone, PartialEq)]
pub enum TrailerCount {
    /// Stored as `FFFFFFFF` followed by the u32 count.
    Count(u32),
    /// Stored as the count itself followed by that many `x, y, z` f32 triples, which the
    /// engine reads and discards.
    Legacy(Vec<Vec3>),
}

impl TrailerCount {
    /// The count this trailer announces.
    pub fn count(&self) -> u64 {
        match self {
            TrailerCount::Count(n) => u64::from(*n),
            TrailerCount::Legacy(v) => v.len() as u64,
        }
    }

    /// Bytes this trailer takes in the file.
    pub fn size(&self) -> usize {
        match self {
            TrailerCount::Count(_) => 8,
            TrailerCount::Legacy(v) => 4 + 12 * v.len(),
        }
    }

    fn read(r: &mut ByteReader<'_>, which: &'static str, data: &'static str) -> Result<Self> {
        let offset = r.offset();
        let v = r.i32(which)?;
        if v == COUNT_FORM_MARKER {
            return Ok(TrailerCount::Count(r.u32(which)?));
        }
        // The engine reads 3·v floats for v ≥ 0; any other negative value has no meaning.
        if v < 0 {
            return Err(Error::BadValue {
                field: which,
                offset,
                reason: format!("{v} is neither -1 (count form) nor a legacy entry count"),
            });
        }
        r.check_count(which, offset, v as u64, 12)?;
        let mut out = Vec::with_capacity(v as usize);
        for _ in 0..v {
            out.push([r.f32(data)?, r.f32(data)?, r.f32(data)?]);
        }
        Ok(TrailerCount::Legacy(out))
    }

    fn write(&self, w: &mut ByteWriter) {
        match self {
            TrailerCount::Count(n) => {
                w.i32(COUNT_FORM_MARKER);
                w.u32(*n);
            }
            TrailerCount::Legacy(v) => {
                w.u32(v.len() as u32);
                for p in v {
                    for &c in p {
                        w.f32(c);
                    }
                }
            }
        }
    }
}

/// What follows the rules: MP1's two trailer counts or MP2's matrix banks and vertex map.
#[derive(Debug, Clone, PartialEq)]
pub enum Footer {
    /// MP1 (§4): the model's vertex count, then its normal count.
    Mp1 {
        /// The first trailer: the model's vertex (position) count.
        vertices: TrailerCount,
        /// The second trailer: the model's normal count.
        normals: TrailerCount,
    },
    /// MP2 (§6.1): the matrix-bank table and the vertex map.
    Mp2(MatrixBanks),
}

/// Rules per matrix bank: GX has ten position/normal matrix slots (§6.1).
pub const BANK_SIZE: usize = 10;

/// The MP2 skinning tables after the rules (§6.1).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct MatrixBanks {
    /// Bank `b` is entries `10b .. 10b + 9` (the last bank may be shorter); an entry is a rule
    /// index, or −1 for a slot the engine does not load.
    pub table: Vec<i16>,
    /// The stored vertex-map count (the model's position count; ≤ 0 stores no map).
    pub map_count: i32,
    /// The rule of each position (CPU-side queries in the engine).
    pub vertex_map: Vec<u8>,
}

impl MatrixBanks {
    /// Number of banks: `ceil(table length / 10)`.
    pub fn bank_count(&self) -> usize {
        self.table.len().div_ceil(BANK_SIZE)
    }

    /// The table entries of bank `bank` (empty past the last bank).
    pub fn bank(&self, bank: usize) -> &[i16] {
        let start = bank.saturating_mul(BANK_SIZE).min(self.table.len());
        let end = start.saturating_add(BANK_SIZE).min(self.table.len());
        self.table.get(start..end).unwrap_or(&[])
    }

    /// The rule a vertex with matrix index `pnmtxidx` (a GX slot, `3k`) of a surface using
    /// `bank` is skinned by: `table[10·bank + pnmtxidx / 3]`; None for a slot that is not a
    /// multiple of 3, past the bank, or −1.
    pub fn rule_for_slot(&self, bank: i16, pnmtxidx: u8) -> Option<usize> {
        if pnmtxidx % 3 != 0 || bank < 0 {
            return None;
        }
        let slot = usize::from(pnmtxidx / 3);
        if slot >= BANK_SIZE {
            return None;
        }
        let e = *self.bank(bank as usize).get(slot)?;
        usize::try_from(e).ok()
    }

    fn size(&self) -> usize {
        4 + 2 * self.table.len() + 4 + self.vertex_map.len()
    }
}

/// A parsed CSKR file (MP1 or MP2, by its [`Footer`]); writes back byte for byte.
#[derive(Debug, Clone, PartialEq)]
pub struct Cskr {
    /// The rules in file order: rule 0 covers the first `vertex_count` positions, and so on.
    pub rules: Vec<SkinRule>,
    /// The game-specific part after the rules.
    pub footer: Footer,
    /// Bytes after the footer (normally 0xFF PAK padding), kept verbatim.
    pub trailing: Vec<u8>,
}

/// File offsets of the variable-position parts of a CSKR.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CskrLayout {
    /// Start of each rule (its weight count word).
    pub rules: Vec<usize>,
    /// The vertex trailer's first word (MP2: the matrix-bank table count).
    pub vertices: usize,
    /// The normal trailer's first word (MP2: the vertex-map count).
    pub normals: usize,
    /// First trailing byte.
    pub trailing: usize,
}

impl Cskr {
    /// Parses a whole CSKR file: the rules and both trailer counts. Bytes after the trailer are
    /// kept as [`Cskr::trailing`].
    pub fn parse(data: &[u8], game: Game) -> Result<Self> {
        let mut r = ByteReader::new(data);
        let rules = r.list("CSKR rule count", RULE_MIN_SIZE, |r| {
            let weights = r.list("CSKR rule weight count", WEIGHT_SIZE, |r| {
                Ok(Weight {
                    bone_id: r.u32("CSKR weight bone id")?,
                    weight: r.f32("CSKR weight")?,
                })
            })?;
            let vertex_count = r.u32("CSKR rule vertex count")?;
            Ok(SkinRule {
                weights,
                vertex_count,
            })
        })?;
        let footer = match game {
            Game::Mp1 => Footer::Mp1 {
                vertices: TrailerCount::read(
                    &mut r,
                    "CSKR vertex trailer",
                    "CSKR legacy vertex data",
                )?,
                normals: TrailerCount::read(
                    &mut r,
                    "CSKR normal trailer",
                    "CSKR legacy normal data",
                )?,
            },
            Game::Mp2 => Footer::Mp2(read_banks(&mut r, rules.len())?),
        };
        let trailing = r.rest().to_vec();
        Ok(Cskr {
            rules,
            footer,
            trailing,
        })
    }

    /// The game this file's layout belongs to.
    pub fn game(&self) -> Game {
        match self.footer {
            Footer::Mp1 { .. } => Game::Mp1,
            Footer::Mp2(_) => Game::Mp2,
        }
    }

    /// The MP2 matrix banks (None for an MP1 file).
    pub fn banks(&self) -> Option<&MatrixBanks> {
        match &self.footer {
            Footer::Mp2(b) => Some(b),
            Footer::Mp1 { .. } => None,
        }
    }

    /// Writes the file back, reproducing the parsed bytes exactly.
    pub fn write(&self) -> Vec<u8> {
        let mut w = ByteWriter::new();
        w.u32(self.rules.len() as u32);
        for rule in &self.rules {
            w.u32(rule.weights.len() as u32);
            for wt in &rule.weights {
                w.u32(wt.bone_id);
                w.f32(wt.weight);
            }
            w.u32(rule.vertex_count);
        }
        match &self.footer {
            Footer::Mp1 { vertices, normals } => {
                vertices.write(&mut w);
                normals.write(&mut w);
            }
            Footer::Mp2(b) => {
                w.u32(b.table.len() as u32);
                for &e in &b.table {
                    w.i16(e);
                }
                w.i32(b.map_count);
                w.bytes(&b.vertex_map);
            }
        }
        w.bytes(&self.trailing);
        w.into_vec()
    }

    /// File offsets of every rule, both trailers and the trailing bytes.
    pub fn layout(&self) -> CskrLayout {
        let mut pos = 4;
        let mut rules = Vec::with_capacity(self.rules.len());
        for r in &self.rules {
            rules.push(pos);
            pos += r.size();
        }
        let vertices = pos;
        let (normals, trailing) = match &self.footer {
            Footer::Mp1 {
                vertices: v,
                normals: n,
            } => (vertices + v.size(), vertices + v.size() + n.size()),
            Footer::Mp2(b) => (vertices + 4 + 2 * b.table.len(), vertices + b.size()),
        };
        CskrLayout {
            rules,
            vertices,
            normals,
            trailing,
        }
    }

    /// Sum of the rules' vertex counts: the positions (and normals) the rules cover.
    pub fn vertex_total(&self) -> u64 {
        self.rules.iter().map(|r| u64::from(r.vertex_count)).sum()
    }

    /// For each rule, the half-open range `[first, end)` of position (and normal) indices it
    /// covers.
    pub fn rule_ranges(&self) -> Vec<(u64, u64)> {
        let mut first = 0u64;
        self.rules
            .iter()
            .map(|r| {
                let end = first + u64::from(r.vertex_count);
                let range = (first, end);
                first = end;
                range
            })
            .collect()
    }

    /// The index of the rule whose range holds position (or normal) `index`, if any.
    pub fn rule_for(&self, index: usize) -> Option<usize> {
        let p = index as u64;
        let mut first = 0u64;
        for (i, r) in self.rules.iter().enumerate() {
            let end = first + u64::from(r.vertex_count);
            if p < end {
                return Some(i);
            }
            first = end;
        }
        None
    }

    /// The weights the engine applies to position (or normal) `index`: the first
    /// [`ENGINE_WEIGHTS`] of its rule, or nothing when no rule covers it.
    pub fn weights_for(&self, index: usize) -> &[Weight] {
        self.rule_for(index)
            .and_then(|i| self.rules.get(i))
            .map_or(&[], SkinRule::engine_weights)
    }

    /// Per-vertex weights for a model with `vertex_count` positions: element `p` is what
    /// [`Cskr::weights_for`] gives for `p` (up to three `(bone id, weight)` pairs, as stored;
    /// empty for positions past the last rule).
    pub fn vertex_weights(&self, vertex_count: usize) -> Vec<&[Weight]> {
        let mut out = Vec::with_capacity(vertex_count);
        // Walk the rules once instead of searching per vertex.
        for rule in &self.rules {
            let w = rule.engine_weights();
            for _ in 0..rule.vertex_count {
                if out.len() == vertex_count {
                    return out;
                }
                out.push(w);
            }
        }
        out.resize(vertex_count, &[]);
        out
    }

    /// Checks the skin against its skeleton and model: weights positive with used weights
    /// summing to about 1 (warnings: the engine uses them as stored), at most
    /// [`ENGINE_WEIGHTS`] weights per rule (warning), bone ids below 100 and present in `cinf`,
    /// both trailer counts equal to the rules' total, and, when given, the model's position and
    /// normal counts equal to that total. Findings come in file order.
    pub fn validate(
        &self,
        cinf: Option<&Cinf>,
        vertex_count: Option<usize>,
        normal_count: Option<usize>,
    ) -> Vec<Finding> {
        let layout = self.layout();
        let mut out = Vec::new();
        let mut push = |severity: Severity, rule: &'static str, offset: usize, message: String| {
            out.push(Finding {
                severity,
                rule,
                offset,
                message,
            });
        };
        for (i, (r, &off)) in self.rules.iter().zip(&layout.rules).enumerate() {
            if r.weights.is_empty() && r.vertex_count > 0 {
                push(
                    Severity::Error,
                    "rule-no-weights",
                    off,
                    format!(
                        "rule {i} binds {} vertices to no bone: they collapse to the origin",
                        r.vertex_count
                    ),
                );
            }
            if r.weights.len() > ENGINE_WEIGHTS {
                push(
                    Severity::Warning,
                    "weights-ignored",
                    off,
                    format!(
                        "rule {i} has {} weights; the engine uses the first {ENGINE_WEIGHTS}",
                        r.weights.len()
                    ),
                );
            }
            for (j, wt) in r.weights.iter().enumerate() {
                let at = off + 4 + WEIGHT_SIZE * j;
                let used = j < ENGINE_WEIGHTS;
                let used_sev = if used {
                    Severity::Error
                } else {
                    Severity::Warning
                };
                if wt.bone_id >= MAX_BONES {
                    push(
                        used_sev,
                        "bone-id-range",
                        at,
                        format!(
                            "rule {i} weight {j} names bone {}, not below {MAX_BONES}",
                            wt.bone_id
                        ),
                    );
                } else if let Some(c) = cinf {
                    if c.bone(wt.bone_id).is_none() {
                        push(
                            used_sev,
                            "bone-missing",
                            at,
                            format!(
                                "rule {i} weight {j} names bone {}, which the skeleton lacks",
                                wt.bone_id
                            ),
                        );
                    }
                }
                if !wt.weight.is_finite() || wt.weight < 0.0 {
                    push(
                        used_sev,
                        "weight-positive",
                        at + 4,
                        format!(
                            "rule {i} weight {j} is {}",
                            crate::text::f32_text(wt.weight)
                        ),
                    );
                } else if wt.weight == 0.0 {
                    push(
                        Severity::Warning,
                        "weight-positive",
                        at + 4,
                        format!("rule {i} weight {j} is zero"),
                    );
                }
            }
            let used = r.engine_weights();
            if !used.is_empty() {
                let sum: f32 = used.iter().map(|w| w.weight).sum();
                if sum.is_nan() || (sum - 1.0).abs() > WEIGHT_SUM_TOLERANCE {
                    push(
                        Severity::Warning,
                        "weight-sum",
                        off,
                        format!(
                            "rule {i}'s used weights sum to {}, not 1 (the engine does not normalise)",
                            crate::text::f32_text(sum)
                        ),
                    );
                }
            }
        }
        let total = self.vertex_total();
        let trailers = match &self.footer {
            Footer::Mp1 { vertices, normals } => vec![
                (vertices.count(), layout.vertices, "vertex"),
                (normals.count(), layout.normals, "normal"),
            ],
            Footer::Mp2(_) => Vec::new(),
        };
        for (count, off, what) in trailers {
            if count != total {
                push(
                    Severity::Error,
                    "trailer-count",
                    off,
                    format!("the {what} trailer says {count}, but the rules cover {total}"),
                );
            }
        }
        for (n, what) in [(vertex_count, "positions"), (normal_count, "normals")] {
            if let Some(n) = n {
                if n as u64 != total {
                    push(
                        Severity::Error,
                        "model-count",
                        0,
                        format!("the rules cover {total} vertices, but the model has {n} {what}"),
                    );
                }
            }
        }
        if let Some(i) = self.trailing.iter().position(|&b| b != 0xFF) {
            push(
                Severity::Warning,
                "trailing-data",
                layout.trailing + i,
                format!(
                    "{} bytes follow the trailer and not all are 0xFF padding",
                    self.trailing.len()
                ),
            );
        }
        out.sort_by_key(|f| f.offset);
        out
    }

    /// Skinned positions (ANIM spec §7): position `p` with bind position `v` becomes
    /// `Σ w·(R_b·(v − origin_b) + P_b)` over the engine weights `(b, w)` of its rule, where
    /// `R_b, P_b` are bone `b`'s model-space rotation and translation from `bones` and
    /// `origin_b` its CINF rest position (MP1: 0 for bone 3, as the engine treats it).
    ///
    /// MP1 uses every weight as stored and the rule order; MP2 (§6.1) takes the rule from the
    /// vertex map, gives a one-weight rule that bone's transform without using the stored
    /// weight, and leaves a vertex of a no-weight rule at its bind position.
    ///
    /// A bone missing from `bones` stays at rest (`R = identity`, `P = origin`); a bone missing
    /// from `cinf` has origin 0. Positions no rule covers are returned unchanged. The math is
    /// f32, one rounding per operation.
    pub fn skin_positions(
        &self,
        positions: &[Vec3],
        cinf: &Cinf,
        bones: &HashMap<u32, (Quat, Vec3)>,
    ) -> Vec<Vec3> {
        self.skin(positions, cinf, |id| {
            bones.get(&id).map(|&(r, t)| (r, t, [1.0; 3]))
        })
    }

    /// [`Cskr::skin_positions`] with MP2's animated scale (spec §9.3): each bone's matrix is
    /// `R_b · diag(s_b)`, so `v` becomes `Σ w·(R_b·(s_b ⊙ (v − origin_b)) + P_b)`. `bones` maps
    /// a bone id to (model rotation, model position, own scale), as [`bone_transforms_scaled`]
    /// makes it; with every scale 1 this is exactly [`Cskr::skin_positions`].
    pub fn skin_positions_scaled(
        &self,
        positions: &[Vec3],
        cinf: &Cinf,
        bones: &HashMap<u32, (Quat, Vec3, Vec3)>,
    ) -> Vec<Vec3> {
        self.skin(positions, cinf, |id| bones.get(&id).copied())
    }

    fn skin(
        &self,
        positions: &[Vec3],
        cinf: &Cinf,
        bone: impl Fn(u32) -> Option<(Quat, Vec3, Vec3)>,
    ) -> Vec<Vec3> {
        let game = self.game();
        positions
            .iter()
            .enumerate()
            .map(|(p, &v)| {
                let Some(rule) = self.vertex_rule(p).and_then(|i| self.rules.get(i)) else {
                    return v;
                };
                let w = rule.engine_weights();
                if game == Game::Mp2 && w.is_empty() {
                    return v;
                }
                let single = game == Game::Mp2 && w.len() == 1;
                let mut acc = [0.0f32; 3];
                for wt in w {
                    let origin = skin_origin_for(game, cinf, wt.bone_id);
                    let (r, t, sc) = bone(wt.bone_id).unwrap_or((IDENTITY, origin, [1.0; 3]));
                    let local = [
                        (v[0] - origin[0]) * sc[0],
                        (v[1] - origin[1]) * sc[1],
                        (v[2] - origin[2]) * sc[2],
                    ];
                    let moved = quat_rotate(r, local);
                    let weight = if single { 1.0 } else { wt.weight };
                    for ((a, m), t) in acc.iter_mut().zip(moved).zip(t) {
                        *a += weight * (m + t);
                    }
                }
                acc
            })
            .collect()
    }

    /// The rule that skins position `p`: MP1 by rule order ([`Cskr::rule_for`]), MP2 by the
    /// vertex map (the engine's CPU-side rule; [`Cskr::check_consistency`] checks it against
    /// the rule order and the model's matrix banks).
    pub fn vertex_rule(&self, p: usize) -> Option<usize> {
        match &self.footer {
            Footer::Mp1 { .. } => self.rule_for(p),
            Footer::Mp2(b) => b.vertex_map.get(p).map(|&r| usize::from(r)),
        }
    }

    /// The rule that skins one display-list vertex of a surface whose matrix bank is `bank`:
    /// in MP2 (§6.1) `table[10·bank + PNMTXIDX / 3]` when the vertex has a PNMTXIDX, else the
    /// vertex map's entry for its position; in MP1 the rule whose range holds its position.
    pub fn corner_rule(&self, bank: Option<i16>, v: &VertexIndices) -> Option<usize> {
        match (&self.footer, bank, v.get(Attribute::PnMtxIdx)) {
            (Footer::Mp2(b), Some(bank), Some(m)) => b.rule_for_slot(bank, u8::try_from(m).ok()?),
            _ => self.vertex_rule(usize::from(v.get(Attribute::Pos)?)),
        }
    }

    /// For each surface of `cmdl`, the rule of every corner of its triangles (degenerate ones
    /// left out, in [`crate::cmdl::Surface::triangles`] order): what the engine's GPU path
    /// loads for that corner (see [`Cskr::corner_rule`]).
    pub fn corner_rules(&self, cmdl: &Cmdl) -> Vec<Vec<[Option<usize>; 3]>> {
        cmdl.surfaces
            .iter()
            .map(|s| {
                s.triangles()
                    .iter()
                    .map(|t| t.map(|v| self.corner_rule(s.matrix_bank(), &v)))
                    .collect()
            })
            .collect()
    }

    /// MP2: the corners (surface, triangle, corner) whose bank-and-slot rule differs from the
    /// vertex map's or the rule order's rule for their position (empty when all three views
    /// agree, as a writer must keep them, §6.1; always empty for MP1).
    pub fn binding_mismatches(&self, cmdl: &Cmdl) -> Vec<(usize, usize, usize)> {
        let mut out = Vec::new();
        if self.game() != Game::Mp2 {
            return out;
        }
        for (si, s) in cmdl.surfaces.iter().enumerate() {
            for (ti, t) in s.triangles().iter().enumerate() {
                for (ci, v) in t.iter().enumerate() {
                    let p = v.get(Attribute::Pos).map(usize::from);
                    let gpu = self.corner_rule(s.matrix_bank(), v);
                    let map = p.and_then(|p| self.vertex_rule(p));
                    let order = p.and_then(|p| self.rule_for(p));
                    if gpu.is_none() || gpu != map || gpu != order {
                        out.push((si, ti, ci));
                    }
                }
            }
        }
        out
    }

    /// MP2: the positions whose vertex-map rule differs from the rule order's (empty for MP1
    /// and for consistent files).
    pub fn check_consistency(&self) -> Vec<usize> {
        let Footer::Mp2(b) = &self.footer else {
            return Vec::new();
        };
        (0..b.vertex_map.len())
            .filter(|&p| self.vertex_rule(p) != self.rule_for(p))
            .collect()
    }
}

/// The MP2 matrix-bank table and vertex map (§6.1), each entry checked against `rule_count`.
fn read_banks(r: &mut ByteReader<'_>, rule_count: usize) -> Result<MatrixBanks> {
    let table = r.list("CSKR matrix-bank table count", 2, |r| {
        let at = r.offset();
        let e = r.i16("CSKR matrix-bank table entry")?;
        if e < -1 || (e >= 0 && e as usize >= rule_count) {
            return Err(Error::BadValue {
                field: "CSKR matrix-bank table entry",
                offset: at,
                reason: format!("entry {e} is neither -1 nor a rule index below {rule_count}"),
            });
        }
        Ok(e)
    })?;
    let count_at = r.offset();
    let map_count = r.i32("CSKR vertex-map count")?;
    let n = usize::try_from(map_count.max(0)).unwrap_or(0);
    r.check_count("CSKR vertex-map count", count_at, n as u64, 1)?;
    let map = r.take(n, "CSKR vertex map")?;
    if let Some(k) = map.iter().position(|&m| usize::from(m) >= rule_count) {
        return Err(Error::BadValue {
            field: "CSKR vertex map",
            offset: count_at + 4 + k,
            reason: format!(
                "vertex {k} names rule {}, but there are {rule_count} rules",
                map[k]
            ),
        });
    }
    Ok(MatrixBanks {
        table,
        map_count,
        vertex_map: map.to_vec(),
    })
}

/// The origin MP1 skinning subtracts for bone `id`: its CINF rest position, 0 for bone 3 (the
/// engine treats the root as sitting at the model origin) or for a bone the skeleton lacks.
pub fn skin_origin(cinf: &Cinf, id: u32) -> Vec3 {
    skin_origin_for(Game::Mp1, cinf, id)
}

/// [`skin_origin`] for either game: MP1 zeroes bone 3's origin, MP2 uses every bone's CINF
/// origin (its root, bone 0, is not posed and sits at the origin anyway).
pub fn skin_origin_for(game: Game, cinf: &Cinf, id: u32) -> Vec3 {
    if game == Game::Mp1 && id == ROOT_MOTION_BONE {
        return [0.0; 3];
    }
    cinf.bone(id).map_or([0.0; 3], |b| b.origin)
}

/// The bone-transform map [`Cskr::skin_positions`] takes, from a posed skeleton
/// ([`crate::pose::pose`]): bone id → (model rotation, model translation).
pub fn bone_transforms(poses: &[BonePose]) -> HashMap<u32, (Quat, Vec3)> {
    poses
        .iter()
        .map(|p| (p.id, (p.model_rotation, p.model_translation)))
        .collect()
}

/// The bone map [`Cskr::skin_positions_scaled`] takes, from a posed skeleton: bone id →
/// (model rotation, model position with the parents' scales applied, the bone's own scale).
pub fn bone_transforms_scaled(poses: &[BonePose]) -> HashMap<u32, (Quat, Vec3, Vec3)> {
    poses
        .iter()
        .map(|p| {
            let own = (p.model_rotation, p.model_translation_scaled, p.model_scale);
            (p.id, own)
        })
        .collect()
}

/// Which game a CSKR belongs to, where the bytes tell: it parses completely (up to 0xFF
/// padding) as exactly one game's layout. None when both or neither do.
pub fn sniff_game(bytes: &[u8]) -> Option<Game> {
    Game::the_only_fit(|game| {
        Cskr::parse(bytes, game).is_ok_and(|c| c.trailing.iter().all(|&b| b == 0xFF))
    })
}

#[cfg(test)]
mod tests;
