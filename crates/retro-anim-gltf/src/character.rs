//! A character's own mesh for the glTF export: CMDL geometry (containers spec §5) skinned by
//! its CSKR (§4) the way the engine skins it (ANIM spec §7), as glTF vertex data.
//!
//! How the engine's skinning maps onto glTF's `Σ w · J_b · IBM_b · v`:
//! * The bind pose is translation-only and the joints have identity rest rotations, so with
//!   `IBM_b = translate(−origin_b)` a joint gives `W_b·(v − origin_b) + P_b`: the engine's
//!   `R_b·(v − origin_b) + P_b`. The engine takes **origin 0 for bone 3**
//!   ([`retro_anim::cskr::skin_origin`]), so bone 3's inverse bind matrix is the identity in the
//!   character's skin (not the negated rest position the bone-mesh skin uses). In engine mode
//!   bone 3 keeps its rest offset, so a vertex bound to it shows at `v + origin_3`, exactly as
//!   the engine (and `retroanim pose` + [`retro_anim::cskr::Cskr::skin_positions`]) puts it.
//! * Weights come from the rule whose range holds the vertex's **position** index (spec §5.8):
//!   the first [`ENGINE_WEIGHTS`] as stored, zero weights dropped, repeated bones merged, then
//!   normalised to sum 1 (glTF requires it; the engine does not normalise, so a rule whose
//!   weights do not sum to 1 is reported in the warnings). Unused `JOINTS_0` slots are joint 0
//!   with weight 0. Joint indices are positions in the skin's joint list, not bone ids.
//! * A used weight naming a bone the skeleton lacks, a negative or non-finite weight, a vertex
//!   past the last rule or bound to a rule without weights is an error naming the rule and its
//!   CSKR offset: the file would not show what the game shows.
//! * One GL vertex per distinct index tuple of a surface (position, normal, colour, UVs), as
//!   [`Cmdl::mesh`] gives them, in its order; one primitive per surface that has triangles.
//!   Triangles are reversed ([`retro_anim::cmdl::MeshSurface::reversed_triangles`]): GX fronts
//!   are clockwise, glTF's counter-clockwise (spec §5.7; the test vectors' stored normals agree
//!   with the reversed winding).
//! * MP2 (containers spec §6.1): a corner's rule is the one its surface's matrix bank puts in
//!   the slot its PNMTXIDX names (the engine skins on the GPU that way); corners where the
//!   CSKR's vertex map or rule order say otherwise are counted in the warnings. A one-weight
//!   rule is that bone's transform whatever the stored weight (weight 1); a rule without
//!   weights leaves its vertices at their bind positions, which is MP2's unposed root bone 0.
//! * Normals are renormalised (glTF wants unit length; s16 normals are only near unit). glTF
//!   skins a normal with its vertex's joints, the engine with the rule of the normal index; the
//!   two differ only where the arrays are not grouped alike, which is reported.

use crate::skeleton::{joints, Joint};
use crate::ExportError;
use retro_anim::cinf::Cinf;
use retro_anim::cmdl::{Attribute, Cmdl, UvSource};
use retro_anim::cskr::{Cskr, ENGINE_WEIGHTS, WEIGHT_SUM_TOLERANCE};
use retro_anim::json::fmt_f32;
use retro_anim::verify::Severity;
use retro_anim::Game;
use retro_anim::Vec3;
use std::collections::HashMap;

/// A character's own model, exported in place of the bone-shaped mesh.
#[derive(Debug, Clone, Copy)]
pub struct CharacterModel<'a> {
    /// The geometry.
    pub cmdl: &'a Cmdl,
    /// Its skin rules.
    pub cskr: &'a Cskr,
    /// The mesh (and mesh node) name.
    pub name: &'a str,
    /// The CMDL file name, recorded in the mesh extras.
    pub model_source: Option<&'a str>,
    /// The CSKR file name, recorded in the mesh extras.
    pub skin_source: Option<&'a str>,
}

/// One CMDL surface as the data of one glTF primitive, in Retro model axes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SkinnedPrimitive {
    /// CMDL surface index.
    pub surface: usize,
    /// Material index into material set 0.
    pub material_index: u32,
    /// Per vertex: the CMDL position index (the skin rule's key).
    pub position_indices: Vec<u32>,
    /// Per vertex: the bind-pose position.
    pub positions: Vec<Vec3>,
    /// Per vertex: the unit normal; `None` when the surface has no usable normals.
    pub normals: Option<Vec<Vec3>>,
    /// Texture coordinate sets (`TEXn`, source array, one `[s, t]` per vertex), in
    /// `TEXCOORD_n` order.
    pub uvs: Vec<(u8, UvSource, Vec<[f32; 2]>)>,
    /// Per vertex: four indices into the skin's joint list.
    pub joints: Vec<[u16; 4]>,
    /// Per vertex: the four weights, summing to 1, unused slots 0.
    pub weights: Vec<[f32; 4]>,
    /// Triangles as vertex indices, counter-clockwise fronts.
    pub triangles: Vec<[u32; 3]>,
}

/// A character's skinned mesh: the primitives and what the conversion changed.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SkinnedMesh {
    /// One per CMDL surface with triangles, in surface order.
    pub primitives: Vec<SkinnedPrimitive>,
    /// Where the file differs from what the engine would show, or data was left out.
    pub warnings: Vec<String>,
    /// Surfaces without triangles (left out).
    pub empty_surfaces: usize,
}

/// The glTF influences of one rule: joint indices and normalised weights.
type Influence = ([u16; 4], [f32; 4]);

/// Builds the skinned mesh of `cmdl` and `cskr` on `cinf`'s joints (the joint order of the
/// export, [`crate::skeleton::joints`]). See the module documentation for the rules.
pub fn skinned_mesh(cinf: &Cinf, cmdl: &Cmdl, cskr: &Cskr) -> Result<SkinnedMesh, ExportError> {
    build(&joints(cinf)?, cinf, cmdl, cskr)
}

/// Normalises the used weights of every rule; `None` for a rule without a non-zero weight.
fn rule_influences(
    joints: &[Joint],
    cskr: &Cskr,
    warnings: &mut Vec<String>,
) -> Result<Vec<Option<Influence>>, ExportError> {
    let index: HashMap<u32, u16> = joints
        .iter()
        .enumerate()
        .filter_map(|(i, j)| Some((j.id, u16::try_from(i).ok()?)))
        .collect();
    let layout = cskr.layout();
    let mut unnormalised: Vec<(usize, f64)> = Vec::new();
    let mut extra_weights: Vec<usize> = Vec::new();
    let mut out = Vec::with_capacity(cskr.rules.len());
    let mp2 = cskr.game() == Game::Mp2;
    for (i, (rule, &off)) in cskr.rules.iter().zip(&layout.rules).enumerate() {
        if rule.weights.len() > ENGINE_WEIGHTS {
            extra_weights.push(i);
        }
        // MP2: no weight is the identity (the unposed root, bone 0); one weight is that bone's
        // transform, the stored weight unused (DEC2 `BuildFinalPosMatrix`).
        let single = match (mp2, rule.engine_weights()) {
            (true, []) => Some((Game::Mp2.root_bone(), off)),
            (true, [w]) => Some((w.bone_id, off + 4)),
            _ => None,
        };
        if let Some((bone_id, at)) = single {
            let Some(&joint) = index.get(&bone_id) else {
                return Err(ExportError::SkinBoneMissing {
                    rule: i,
                    weight: 0,
                    bone_id,
                    offset: at,
                });
            };
            out.push(Some(([joint, 0, 0, 0], [1.0, 0.0, 0.0, 0.0])));
            continue;
        }
        let mut inf: Vec<(u16, f64)> = Vec::with_capacity(ENGINE_WEIGHTS);
        for (j, w) in rule.engine_weights().iter().enumerate() {
            let at = off + 4 + 8 * j;
            if !w.weight.is_finite() || w.weight < 0.0 {
                return Err(ExportError::SkinWeight {
                    rule: i,
                    weight: j,
                    value: w.weight,
                    offset: at + 4,
                });
            }
            let Some(&joint) = index.get(&w.bone_id) else {
                return Err(ExportError::SkinBoneMissing {
                    rule: i,
                    weight: j,
                    bone_id: w.bone_id,
                    offset: at,
                });
            };
            // A zero weight moves nothing; glTF forbids a used joint slot with weight 0.
            if w.weight == 0.0 {
                continue;
            }
            // The same bone twice is one influence with the summed weight (glTF forbids
            // duplicate joints in a vertex; the blend is the same).
            match inf.iter_mut().find(|e| e.0 == joint) {
                Some(e) => e.1 += f64::from(w.weight),
                None => inf.push((joint, f64::from(w.weight))),
            }
        }
        let sum: f64 = inf.iter().map(|e| e.1).sum();
        if inf.is_empty() || !(sum > 0.0 && sum.is_finite()) {
            out.push(None);
            continue;
        }
        if (sum - 1.0).abs() > f64::from(WEIGHT_SUM_TOLERANCE) {
            unnormalised.push((i, sum));
        }
        let mut joints4 = [0u16; 4];
        let mut weights4 = [0f32; 4];
        for (k, &(j, w)) in inf.iter().enumerate() {
            joints4[k] = j;
            weights4[k] = (w / sum) as f32;
        }
        // Put the rounding residue on the largest weight so the f32 sum is 1 to the last bit
        // the validator can see.
        let largest = (0..inf.len())
            .max_by(|&a, &b| weights4[a].total_cmp(&weights4[b]))
            .unwrap_or(0);
        let others: f64 = (0..inf.len())
            .filter(|&k| k != largest)
            .map(|k| f64::from(weights4[k]))
            .sum();
        weights4[largest] = (1.0 - others) as f32;
        // A weight too small to survive rounding is an unused slot (joint 0, weight 0): glTF
        // forbids a used joint with weight 0.
        for k in 0..4 {
            if weights4[k] == 0.0 {
                joints4[k] = 0;
            }
        }
        out.push(Some((joints4, weights4)));
    }
    if let Some(&(first, sum)) = unnormalised.first() {
        warnings.push(format!(
            "{} skin rule(s) have weights that do not sum to 1 (first: rule {first}, sum {}); glTF needs normalised weights, so they are normalised (the engine uses them as stored and scales those vertices)",
            unnormalised.len(),
            fmt_f32(sum as f32)
        ));
    }
    if let Some(&first) = extra_weights.first() {
        warnings.push(format!(
            "{} skin rule(s) have more than {ENGINE_WEIGHTS} weights (first: rule {first}); only the first {ENGINE_WEIGHTS} are used, as in the engine",
            extra_weights.len()
        ));
    }
    Ok(out)
}

/// The unit vector along `n`, if it has a direction.
fn unit(n: Vec3) -> Option<Vec3> {
    let l = n.iter().map(|&c| f64::from(c).powi(2)).sum::<f64>().sqrt();
    if !(l > 1e-12 && l.is_finite()) {
        return None;
    }
    let u = n.map(|c| (f64::from(c) / l) as f32);
    Some(u)
}

pub(crate) fn build(
    joints: &[Joint],
    cinf: &Cinf,
    cmdl: &Cmdl,
    cskr: &Cskr,
) -> Result<SkinnedMesh, ExportError> {
    if joints.len() > usize::from(u16::MAX) + 1 {
        return Err(ExportError::TooManyJoints {
            count: joints.len(),
        });
    }
    let mesh = cmdl.mesh().map_err(|e| ExportError::Model(e.to_string()))?;
    let mut warnings = Vec::new();
    let counts = cmdl.counts();
    for f in cskr.validate(Some(cinf), Some(counts.positions), Some(counts.normals)) {
        // The errors that would change the file are raised below; these only tell the user
        // the skin and model disagree on their sizes.
        if f.severity == Severity::Error && matches!(f.rule, "trailer-count" | "model-count") {
            warnings.push(format!("CSKR at 0x{:X}: {}", f.offset, f.message));
        }
    }
    let influences = rule_influences(joints, cskr, &mut warnings)?;
    let ranges = cskr.rule_ranges();
    let covered = cskr.vertex_total();
    let rule_of = |p: u64| -> Option<usize> {
        let i = ranges.partition_point(|&(_, end)| end <= p);
        ranges.get(i).filter(|&&(first, _)| first <= p).map(|_| i)
    };
    let rule_offsets = cskr.layout().rules;
    let mut out = SkinnedMesh::default();
    let mut normal_rule_mismatch = 0usize;
    let mut bank_rule_mismatch = 0usize;
    let mp2 = cskr.game() == Game::Mp2;
    for (j, s) in mesh.surfaces.iter().enumerate() {
        if s.triangles.is_empty() || s.vertices.is_empty() {
            out.empty_surfaces += 1;
            continue;
        }
        let n = s.vertices.len();
        let mut p = SkinnedPrimitive {
            surface: j,
            material_index: s.material_index,
            position_indices: Vec::with_capacity(n),
            positions: Vec::with_capacity(n),
            normals: None,
            uvs: s
                .uv_sources
                .iter()
                .map(|&(t, src)| (t, src, Vec::with_capacity(n)))
                .collect(),
            joints: Vec::with_capacity(n),
            weights: Vec::with_capacity(n),
            triangles: s.reversed_triangles(),
        };
        let mut normals: Option<Vec<Vec3>> = Some(Vec::with_capacity(n));
        for v in &s.vertices {
            let pi = v.position_index;
            if v.position.iter().any(|c| !c.is_finite()) {
                return Err(ExportError::NonFiniteVertex {
                    surface: j,
                    position: pi,
                });
            }
            let by_order = rule_of(u64::from(pi));
            let rule = if mp2 {
                let by_bank = cskr.corner_rule(s.matrix_bank, &v.indices);
                if by_bank != by_order || by_bank != cskr.vertex_rule(pi as usize) {
                    bank_rule_mismatch += 1;
                }
                by_bank
            } else {
                by_order
            };
            let rule = rule.ok_or(ExportError::SkinUncovered {
                surface: j,
                position: pi,
                covered,
            })?;
            let (ji, wi) = influences.get(rule).copied().flatten().ok_or_else(|| {
                ExportError::SkinRuleEmpty {
                    rule,
                    offset: rule_offsets.get(rule).copied().unwrap_or(0),
                    position: pi,
                }
            })?;
            if let Some(ni) = v.indices.get(Attribute::Nrm) {
                if rule_of(u64::from(ni)) != Some(rule) {
                    normal_rule_mismatch += 1;
                }
            }
            normals = match (normals, v.normal.and_then(unit)) {
                (Some(mut list), Some(u)) => {
                    list.push(u);
                    Some(list)
                }
                _ => None,
            };
            for (set, uv) in p.uvs.iter_mut().zip(&v.uvs) {
                set.2.push(*uv);
            }
            p.position_indices.push(pi);
            p.positions.push(v.position);
            p.joints.push(ji);
            p.weights.push(wi);
        }
        if normals.is_none() && s.vertices.iter().any(|v| v.normal.is_some()) {
            warnings.push(format!(
                "surface {j}: a normal is zero or not finite; the surface is exported without normals"
            ));
        }
        p.normals = normals;
        let before = p.uvs.len();
        p.uvs
            .retain(|(_, _, uv)| uv.len() == n && uv.iter().flatten().all(|c| c.is_finite()));
        if p.uvs.len() != before {
            warnings.push(format!(
                "surface {j}: {} texture coordinate set(s) hold non-finite values and are left out",
                before - p.uvs.len()
            ));
        }
        out.primitives.push(p);
    }
    if bank_rule_mismatch > 0 {
        warnings.push(format!(
            "{bank_rule_mismatch} vertices have a matrix-bank slot (PNMTXIDX) whose rule differs from the CSKR's vertex map or rule order; the bank's rule is used, as the engine draws"
        ));
    }
    if normal_rule_mismatch > 0 {
        warnings.push(format!(
            "{normal_rule_mismatch} vertices take their normal from another skin rule than their position; glTF skins the normal with the position's weights"
        ));
    }
    if out.primitives.is_empty() {
        return Err(ExportError::EmptyModel);
    }
    out.warnings = warnings;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use retro_anim::cskr::{Footer, SkinRule, TrailerCount, Weight};

    fn vectors(name: &str) -> Vec<u8> {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests-data/vectors-character")
            .join(name);
        std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
    }

    fn humanoid() -> (Cinf, Cmdl, Cskr) {
        (
            Cinf::parse(&vectors("humanoid.cinf"), retro_anim::Game::Mp1).unwrap(),
            Cmdl::parse(&vectors("humanoid.cmdl"), retro_anim::Game::Mp1).unwrap(),
            Cskr::parse(&vectors("humanoid.cskr"), retro_anim::Game::Mp1).unwrap(),
        )
    }

    fn w(bone_id: u32, weight: f32) -> Weight {
        Weight { bone_id, weight }
    }

    #[test]
    fn weights_follow_the_position_index_and_name_joints_not_bones() {
        let (cinf, cmdl, cskr) = humanoid();
        let js = joints(&cinf).unwrap();
        let m = skinned_mesh(&cinf, &cmdl, &cskr).unwrap();
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        assert_eq!(m.primitives.len(), 2);
        for p in &m.primitives {
            for (k, &pi) in p.position_indices.iter().enumerate() {
                let want = cskr.weights_for(pi as usize);
                for (slot, wt) in want.iter().enumerate() {
                    assert_eq!(js[usize::from(p.joints[k][slot])].id, wt.bone_id);
                    assert_eq!(p.weights[k][slot], wt.weight);
                }
                for slot in want.len()..4 {
                    assert_eq!((p.joints[k][slot], p.weights[k][slot]), (0, 0.0));
                }
                assert_eq!(p.positions[k], cmdl.positions[pi as usize]);
            }
        }
    }

    #[test]
    fn reversed_winding_agrees_with_the_stored_normals() {
        let (cinf, cmdl, cskr) = humanoid();
        let m = skinned_mesh(&cinf, &cmdl, &cskr).unwrap();
        // Surface 0 (a strip and triangles) is built with consistent outward normals.
        let p = &m.primitives[0];
        let normals = p.normals.as_ref().unwrap();
        for t in &p.triangles {
            let [a, b, c] = t.map(|i| p.positions[i as usize]);
            let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let face = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            let n: f32 = t
                .iter()
                .map(|&i| {
                    let v = normals[i as usize];
                    v[0] * face[0] + v[1] * face[1] + v[2] * face[2]
                })
                .sum();
            assert!(n > 0.0, "triangle {t:?} faces away from its normals");
        }
    }

    #[test]
    fn weights_are_normalised_merged_and_bad_ones_named() {
        let (cinf, cmdl, mut cskr) = humanoid();
        // Rule 1: bone 4 twice, a zero weight, a fourth weight, sum 0.9.
        cskr.rules[1].weights = vec![w(4, 0.3), w(5, 0.0), w(4, 0.6), w(7, 0.5)];
        let m = skinned_mesh(&cinf, &cmdl, &cskr).unwrap();
        assert_eq!(m.warnings.len(), 2, "{:?}", m.warnings);
        assert!(
            m.warnings[0].contains("rule 1, sum 0.9"),
            "{:?}",
            m.warnings
        );
        let js = joints(&cinf).unwrap();
        let pelvis = js.iter().position(|j| j.id == 4).unwrap() as u16;
        let p = &m.primitives[0];
        let k = p.position_indices.iter().position(|&i| i == 5).unwrap();
        assert_eq!(p.joints[k], [pelvis, 0, 0, 0]);
        assert_eq!(p.weights[k], [1.0, 0.0, 0.0, 0.0]);

        let mut bad = cskr.clone();
        bad.rules[2].weights[0].bone_id = 42;
        let e = skinned_mesh(&cinf, &cmdl, &bad).unwrap_err();
        // Rules 0 and 1 take 4 + 12 and 4 + 36 bytes after the count word.
        assert_eq!(
            e,
            ExportError::SkinBoneMissing {
                rule: 2,
                weight: 0,
                bone_id: 42,
                offset: 4 + 16 + 40 + 4
            }
        );
        assert!(e.to_string().contains("bone 42"), "{e}");

        let mut bad = cskr.clone();
        bad.rules[0].weights[0].weight = f32::NAN;
        assert!(matches!(
            skinned_mesh(&cinf, &cmdl, &bad),
            Err(ExportError::SkinWeight {
                rule: 0,
                offset: 12,
                ..
            })
        ));

        let mut bad = cskr.clone();
        bad.rules[0].weights = vec![w(4, 0.0)];
        assert!(matches!(
            skinned_mesh(&cinf, &cmdl, &bad),
            Err(ExportError::SkinRuleEmpty {
                rule: 0,
                offset: 4,
                ..
            })
        ));

        let short = Cskr {
            rules: vec![SkinRule {
                weights: vec![w(4, 1.0)],
                vertex_count: 3,
            }],
            footer: Footer::Mp1 {
                vertices: TrailerCount::Count(3),
                normals: TrailerCount::Count(3),
            },
            trailing: vec![],
        };
        let e = skinned_mesh(&cinf, &cmdl, &short).unwrap_err();
        assert!(
            matches!(e, ExportError::SkinUncovered { covered: 3, .. }),
            "{e:?}"
        );
    }

    proptest::proptest! {
        /// Any skin on the humanoid: an error or a mesh whose weights are finite, sum to 1,
        /// and name real joints without repeats; never a panic.
        #[test]
        fn any_skin_gives_an_error_or_valid_weights(
            rules in proptest::collection::vec(
                (
                    proptest::collection::vec(
                        (
                            proptest::prop_oneof![
                                8 => proptest::sample::select(vec![3u32, 4, 5, 7, 10, 11, 12, 99]),
                                1 => 0u32..300,
                            ],
                            proptest::prop_oneof![
                                8 => 0.0f32..1.0,
                                1 => proptest::prelude::Just(0.0f32),
                                1 => proptest::prelude::Just(1e-45f32),
                                1 => proptest::prelude::Just(3e38f32),
                                1 => proptest::prelude::Just(-0.5f32),
                                1 => proptest::prelude::Just(f32::NAN),
                            ],
                        ),
                        0..5,
                    ),
                    0u32..8,
                ),
                0..8,
            )
        ) {
            let (cinf, cmdl, _) = humanoid();
            let cskr = Cskr {
                rules: rules
                    .into_iter()
                    .map(|(ws, vertex_count)| SkinRule {
                        weights: ws.into_iter().map(|(b, x)| w(b, x)).collect(),
                        vertex_count,
                    })
                    // A last rule covers whatever the random ones leave.
                    .chain(std::iter::once(SkinRule {
                        weights: vec![w(4, 1.0)],
                        vertex_count: 29,
                    }))
                    .collect(),
                footer: Footer::Mp1 {
                    vertices: TrailerCount::Count(0),
                    normals: TrailerCount::Count(0),
                },
                trailing: vec![],
            };
            let js = joints(&cinf).unwrap();
            if let Ok(m) = skinned_mesh(&cinf, &cmdl, &cskr) {
                for p in &m.primitives {
                    for (j4, w4) in p.joints.iter().zip(&p.weights) {
                        let sum: f64 = w4.iter().map(|&x| f64::from(x)).sum();
                        proptest::prop_assert!((sum - 1.0).abs() < 1e-6, "{w4:?}");
                        for k in 0..4 {
                            proptest::prop_assert!(w4[k].is_finite() && w4[k] >= 0.0);
                            proptest::prop_assert!(usize::from(j4[k]) < js.len());
                            if w4[k] > 0.0 {
                                proptest::prop_assert!(
                                    (0..4).all(|o| o == k || w4[o] == 0.0 || j4[o] != j4[k])
                                );
                            } else {
                                proptest::prop_assert_eq!(j4[k], 0);
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn residue_goes_to_the_largest_weight() {
        let (cinf, cmdl, mut cskr) = humanoid();
        cskr.rules[1].weights = vec![w(4, 0.1), w(5, 0.7), w(7, 0.2)];
        let m = skinned_mesh(&cinf, &cmdl, &cskr).unwrap();
        let p = &m.primitives[0];
        let k = p.position_indices.iter().position(|&i| i == 5).unwrap();
        let sum: f64 = p.weights[k].iter().map(|&x| f64::from(x)).sum();
        assert!((sum - 1.0).abs() < 1e-7, "{:?}", p.weights[k]);
    }

    #[test]
    fn mp2_corners_take_the_rule_of_their_bank_slot() {
        let echoes = |n: &str| {
            std::fs::read(
                std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("../../tests-data/vectors-echoes-character")
                    .join(n),
            )
            .unwrap()
        };
        let cinf = Cinf::parse(&echoes("warden.cinf"), Game::Mp2).unwrap();
        let cmdl = Cmdl::parse(&echoes("warden.cmdl"), Game::Mp2).unwrap();
        let cskr = Cskr::parse(&echoes("warden.cskr"), Game::Mp2).unwrap();
        let joints = joints(&cinf).unwrap();
        let m = skinned_mesh(&cinf, &cmdl, &cskr).unwrap();
        assert!(m.warnings.is_empty(), "{:?}", m.warnings);
        let mesh = cmdl.mesh().unwrap();
        for p in &m.primitives {
            let s = &mesh.surfaces[p.surface];
            for (k, v) in s.vertices.iter().enumerate() {
                let rule = cskr.corner_rule(s.matrix_bank, &v.indices).unwrap();
                let ws = cskr.rules[rule].engine_weights();
                let sum: f32 = ws.iter().map(|w| w.weight).sum();
                for (slot, w) in ws.iter().enumerate() {
                    assert_eq!(joints[usize::from(p.joints[k][slot])].id, w.bone_id);
                    let want = if ws.len() == 1 { 1.0 } else { w.weight / sum };
                    assert!((p.weights[k][slot] - want).abs() < 1e-6);
                }
            }
        }
        // A one-weight rule is the bone's transform whatever its stored weight.
        let mut half = cskr.clone();
        for r in &mut half.rules {
            if r.weights.len() == 1 {
                r.weights[0].weight = 0.5;
            }
        }
        assert_eq!(skinned_mesh(&cinf, &cmdl, &half).unwrap(), m);
    }
}
