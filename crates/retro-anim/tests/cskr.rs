#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! CSKR skin rules of both games (`tests-data/vectors-character`, `vectors-echoes-character`):
//! canonical JSON, byte-exact rewrites, malformed, truncated and absurd inputs, rules written
//! by hand, the MP2 matrix banks and corner binding, skinning against the vectors' poses, and
//! fuzzed inputs.

use proptest::prelude::*;
use retro_anim::cinf::{Bone, Cinf};
use retro_anim::cmdl::{Attribute, Cmdl};
use retro_anim::cskr::{self, bone_transforms, Cskr, Footer, TrailerCount};
use retro_anim::pose::{pose, pose_document, PoseMode, PoseRequest, Rig};
use retro_anim::sample::Interpolation;
use retro_anim::{Anim, DecodeMode, Error, Game};
use serde_json::Value;
use std::collections::HashMap;
use test_support::{
    assert_same_text, f32s, flip_bits, manifest_cases_of, set_bytes, vector_bytes,
    vector_files_bytes, vector_json, vector_text,
};

/// MP1 (§4): two trailer counts after the rules.
mod mp1 {
    use super::*;

    const MP1: &str = "vectors-character";

    // ---------------------------------------------------------------------------------------------
    // Vectors

    #[test]
    fn cskr_vectors_json_and_rewrite() {
        let cs = manifest_cases_of(MP1, "cskr");
        assert_eq!(cs.len(), 3);
        for c in cs {
            let input = vector_bytes(MP1, c["files"]["input"].as_str().unwrap());
            let want = vector_text(MP1, c["files"]["expected"].as_str().unwrap());
            let name = c["name"].as_str().unwrap();
            let cskr = Cskr::parse(&input, retro_anim::Game::Mp1)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(cskr.write(), input, "{name}");
            assert_same_text(&cskr.to_json(), &want, name);
            assert_eq!(
                cskr.vertex_total(),
                c["info"]["vertex_total"].as_u64().unwrap()
            );
            assert_eq!(cskr.layout().trailing, input.len() - cskr.trailing.len());
        }
    }

    #[test]
    fn character_skins_match_their_models() {
        for ch in ["humanoid", "drone"] {
            let cmdl = Cmdl::parse(
                &vector_bytes(MP1, &format!("{ch}.cmdl")),
                retro_anim::Game::Mp1,
            )
            .unwrap();
            let cskr = Cskr::parse(
                &vector_bytes(MP1, &format!("{ch}.cskr")),
                retro_anim::Game::Mp1,
            )
            .unwrap();
            let cinf = Cinf::parse(
                &vector_bytes(MP1, &format!("{ch}.cinf")),
                retro_anim::Game::Mp1,
            )
            .unwrap();
            let counts = cmdl.counts();
            let findings = cskr.validate(Some(&cinf), Some(counts.positions), Some(counts.normals));
            assert!(findings.is_empty(), "{ch}: {findings:?}");
            // Every mesh vertex finds its rule through its position index.
            for s in cmdl.mesh().unwrap().surfaces {
                for v in &s.vertices {
                    let w = cskr.weights_for(v.position_index as usize);
                    assert!(!w.is_empty() && w.len() <= 3, "{ch}");
                }
            }
        }
        // cskr_small: the 0.9 sum and the fourth weight are reported as warnings only.
        let small =
            Cskr::parse(&vector_bytes(MP1, "cskr_small.cskr"), retro_anim::Game::Mp1).unwrap();
        let rules: Vec<_> = small
            .validate(None, Some(6), Some(6))
            .iter()
            .map(|f| f.rule)
            .collect();
        // Rule 1's first three weights sum to 0.875 (its fourth is ignored), rule 2's to 0.9.
        assert_eq!(rules, vec!["weights-ignored", "weight-sum", "weight-sum"]);
    }

    #[test]
    fn malformed_vectors_error_with_section_and_offset() {
        let mut seen = 0;
        for c in manifest_cases_of(MP1, "malformed") {
            let format = c["format"].as_str().unwrap();
            if format != "cskr" {
                continue;
            }
            seen += 1;
            let name = c["name"].as_str().unwrap();
            let input = vector_bytes(MP1, c["files"]["input"].as_str().unwrap());
            let expect: Value = vector_json(MP1, c["files"]["expect"].as_str().unwrap());
            assert_eq!(expect["outcome"], "error");
            let err = Cskr::parse(&input, retro_anim::Game::Mp1)
                .map(|_| ())
                .unwrap_err();
            let msg = err.to_string();
            assert!(msg.contains("0x"), "{name}: {msg}");
            let must: &[&str] = match name {
                "bad_cskr_huge_rules" => &["CSKR rule count", "0x0"],
                "bad_cskr_truncated" => &["CSKR rule count"],
                other => panic!("unexpected malformed case {other}"),
            };
            for m in must {
                assert!(msg.contains(m), "{name}: {msg:?} lacks {m:?}");
            }
        }
        assert_eq!(seen, 2);
    }

    #[test]
    fn every_truncation_errors_without_panicking() {
        for name in ["cskr_small.cskr", "humanoid.cskr", "drone.cskr"] {
            let input = vector_bytes(MP1, name);
            let cskr = Cskr::parse(&input, retro_anim::Game::Mp1).unwrap();
            let end = cskr.layout().trailing;
            for cut in 0..input.len() {
                match Cskr::parse(&input[..cut], retro_anim::Game::Mp1) {
                    Ok(c) => {
                        assert!(cut >= end, "{name} cut {cut} parsed");
                        assert_eq!(c.write(), &input[..cut]);
                    }
                    Err(e) => assert!(cut < end, "{name} cut {cut}: {e}"),
                }
            }
        }
    }

    #[test]
    fn absurd_counts_fail_before_allocating() {
        // CSKR: a huge weight count and a huge legacy trailer.
        let mut b = Vec::new();
        b.extend(1u32.to_be_bytes());
        b.extend(0xFFFF_FFF0u32.to_be_bytes());
        b.extend([0; 12]);
        assert!(matches!(
            Cskr::parse(&b, retro_anim::Game::Mp1),
            Err(Error::CountTooLarge { offset: 4, .. })
        ));
        let mut b = Vec::new();
        b.extend(0u32.to_be_bytes());
        b.extend(0x7FFF_FFFFu32.to_be_bytes());
        assert!(matches!(
            Cskr::parse(&b, retro_anim::Game::Mp1),
            Err(Error::CountTooLarge { offset: 4, .. })
        ));
    }

    /// Rules with 1, 2, 3 and 4 weights and both trailer forms, written byte by byte.
    #[test]
    fn synthetic_cskr_binds_vertices_by_order() {
        let mut b: Vec<u8> = Vec::new();
        let mut u = |v: u32| b.extend(v.to_be_bytes());
        u(4); // rules
        u(1);
        u(3);
        u(1.0f32.to_bits());
        u(2); // rule 0: bone 3, positions 0..2
        u(2);
        u(4);
        u(0.5f32.to_bits());
        u(5);
        u(0.5f32.to_bits());
        u(1); // rule 1: positions 2..3
        u(3);
        u(4);
        u(0.5f32.to_bits());
        u(5);
        u(0.25f32.to_bits());
        u(6);
        u(0.25f32.to_bits());
        u(3); // rule 2: positions 3..6
        u(4);
        for (bone, w) in [(7u32, 0.4f32), (8, 0.3), (9, 0.2), (10, 0.1)] {
            u(bone);
            u(w.to_bits());
        }
        u(1); // rule 3: position 6, fourth weight stored but unused
        u(0xFFFF_FFFF);
        u(7); // vertex trailer, count form
        u(7); // normal trailer, legacy form: 7 triples
        for i in 0..21 {
            u((i as f32).to_bits());
        }
        b.extend([0xFF; 8]);
        let c = Cskr::parse(&b, retro_anim::Game::Mp1).unwrap();
        assert_eq!(c.write(), b);
        let Footer::Mp1 { vertices, normals } = &c.footer else {
            panic!("MP1 footer expected")
        };
        assert_eq!(*vertices, TrailerCount::Count(7));
        let TrailerCount::Legacy(l) = normals else {
            panic!("legacy form expected")
        };
        assert_eq!(l[6], [18.0, 19.0, 20.0]);
        assert_eq!(c.trailing.len(), 8);
        let rules: Vec<Option<usize>> = (0..8).map(|p| c.rule_for(p)).collect();
        assert_eq!(
            rules,
            vec![
                Some(0),
                Some(0),
                Some(1),
                Some(2),
                Some(2),
                Some(2),
                Some(3),
                None
            ]
        );
        let counts: Vec<usize> = c.vertex_weights(8).iter().map(|w| w.len()).collect();
        assert_eq!(counts, vec![1, 1, 2, 3, 3, 3, 3, 0]);
        assert_eq!(c.weights_for(6)[2].bone_id, 9);
        assert_eq!(c.rules[3].weights.len(), 4);
        // Normals use the same ranges: normal 2 is rule 1's.
        assert_eq!(c.weights_for(2)[1].bone_id, 5);
        let f = c.validate(None, Some(7), Some(7));
        let rules: Vec<_> = f.iter().map(|f| f.rule).collect();
        // Rule 3's used weights sum to 0.9.
        assert_eq!(rules, vec!["weights-ignored", "weight-sum"], "{f:?}");
        let f = c.validate(None, Some(8), Some(6));
        assert_eq!(f.iter().filter(|f| f.rule == "model-count").count(), 2);
    }

    // Skinning

    fn close(label: &str, got: &[[f32; 3]], want: &Value) {
        let want = want.as_array().unwrap();
        assert_eq!(got.len(), want.len(), "{label}");
        for (p, (g, w)) in got.iter().zip(want).enumerate() {
            let w = f32s(w);
            for k in 0..3 {
                assert!(
                    (g[k] - w[k]).abs() <= 1e-5,
                    "{label} vertex {p}: got {g:?}, want {w:?}"
                );
            }
        }
    }

    #[test]
    fn skinning_matches_skin_vectors() {
        let cs = manifest_cases_of(MP1, "skin-pose");
        assert_eq!(cs.len(), 2);
        for c in cs {
            let name = c["name"].as_str().unwrap();
            let f = &c["files"];
            let expected: Value = vector_json(MP1, f["expected"].as_str().unwrap());
            let cmdl = Cmdl::parse(
                &vector_bytes(MP1, f["cmdl"].as_str().unwrap()),
                retro_anim::Game::Mp1,
            )
            .unwrap();
            let cskr = Cskr::parse(
                &vector_bytes(MP1, f["cskr"].as_str().unwrap()),
                retro_anim::Game::Mp1,
            )
            .unwrap();
            let cinf = Cinf::parse(
                &vector_bytes(MP1, f["cinf"].as_str().unwrap()),
                retro_anim::Game::Mp1,
            )
            .unwrap();
            let n = expected["vertex_count"].as_u64().unwrap() as usize;
            assert_eq!(n, cmdl.counts().positions);
            let positions = &cmdl.positions[..n];
            let anim = Anim::parse(
                &vector_bytes(MP1, f["anim"].as_str().unwrap()),
                retro_anim::Game::Mp1,
            )
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
            let times = f32s(&expected["times"]);
            for (i, &t) in times.iter().enumerate() {
                let label = format!("{name} t={t}");
                // From the bone transforms the vector lists.
                let mut bones = HashMap::new();
                for b in expected["model_space"][i].as_array().unwrap() {
                    let q = f32s(&b["model_rotation"]);
                    let p = f32s(&b["model_translation"]);
                    bones.insert(
                        b["id"].as_u64().unwrap() as u32,
                        ([q[0], q[1], q[2], q[3]], [p[0], p[1], p[2]]),
                    );
                }
                let got = cskr.skin_positions(positions, &cinf, &bones);
                close(&label, &got, &expected["vertices"][i]);
                // The whole chain: ANIM → pose → skin.
                let posed = pose(&anim, &cinf, t, PoseMode::Engine, Interpolation::Engine);
                let got = cskr.skin_positions(positions, &cinf, &bone_transforms(&posed));
                close(&format!("{label} (posed)"), &got, &expected["vertices"][i]);
            }
            // A pose document at all the vector's times skins the same way.
            let request = PoseRequest {
                times: times.clone(),
                ..PoseRequest::default()
            };
            let doc = pose_document(&anim, Some(&Rig::new(&cinf)), &request).unwrap();
            let all = doc.skinned_positions(&cskr, positions, &cinf).unwrap();
            assert_eq!(all.len(), times.len());
            for (i, got) in all.iter().enumerate() {
                close(
                    &format!("{name} document {i}"),
                    got,
                    &expected["vertices"][i],
                );
            }
            let unposed = pose_document(&anim, None, &request).unwrap();
            assert!(unposed.skinned_positions(&cskr, positions, &cinf).is_none());
        }
    }

    // Fuzzing

    fn exercise_cskr(bytes: &[u8]) {
        if let Ok(c) = Cskr::parse(bytes, retro_anim::Game::Mp1) {
            assert_eq!(c.write(), bytes);
            let _ = c.to_json();
            let _ = c.validate(None, Some(10), Some(10));
            let _ = c.vertex_weights(64);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(512), ..ProptestConfig::default() })]

        #[test]
        fn random_cskr_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
            exercise_cskr(&bytes);
        }

        #[test]
        fn mutated_cskr_never_panics(which in 0usize..16, flips in prop::collection::vec((any::<usize>(), 0u8..8), 1..6), cut in any::<usize>()) {
            let all = vector_files_bytes(MP1, ".cskr");
            let mut bytes = all[which % all.len()].clone();
            flip_bits(&mut bytes, &flips);
            exercise_cskr(&bytes);
            let n = bytes.len();
            exercise_cskr(&bytes[..cut % (n + 1)]);
        }
    }
}

/// MP2 (§6.1): matrix banks and the vertex map after the rules.
mod mp2 {
    use super::*;

    const MP2: &str = "vectors-echoes-character";

    #[test]
    fn cskr_vectors_rewrite_and_match_json_exactly() {
        let cases = manifest_cases_of(MP2, "cskr");
        assert_eq!(cases.len(), 3);
        for c in cases {
            let name = c["name"].as_str().unwrap();
            let bytes = vector_bytes(MP2, c["files"]["input"].as_str().unwrap());
            assert_eq!(cskr::sniff_game(&bytes), Some(Game::Mp2), "{name}");
            let s = Cskr::parse(&bytes, Game::Mp2).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.write(), bytes, "{name}: byte-exact rewrite");
            assert_eq!(s.game(), Game::Mp2);
            assert_same_text(
                &s.to_json(),
                &vector_text(MP2, c["files"]["expected"].as_str().unwrap()),
                name,
            );
            assert!(s.check_consistency().is_empty(), "{name}");
        }
    }

    #[test]
    fn the_version_word_tells_the_game() {
        let mp1 = vector_bytes("vectors-character", "humanoid.cskr");
        assert_eq!(cskr::sniff_game(&mp1), Some(Game::Mp1));
    }

    #[test]
    fn every_corner_is_bound_to_the_rule_of_its_bank_slot() {
        let want = vector_json(MP2, "warden.binding.json");
        let m = Cmdl::parse(&vector_bytes(MP2, "warden.cmdl"), Game::Mp2).unwrap();
        let s = Cskr::parse(&vector_bytes(MP2, "warden.cskr"), Game::Mp2).unwrap();
        let banks = s.banks().unwrap();
        let rules = s.corner_rules(&m);
        for (i, ws) in want["surfaces"].as_array().unwrap().iter().enumerate() {
            let surface = &m.surfaces[i];
            assert_eq!(
                i64::from(surface.matrix_bank().unwrap()),
                ws["matrix_bank"].as_i64().unwrap()
            );
            let slots: Vec<i64> = ws["bank_slots"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_i64().unwrap())
                .collect();
            let bank = banks.bank(surface.matrix_bank().unwrap() as usize);
            assert_eq!(
                bank.iter().map(|&e| i64::from(e)).collect::<Vec<_>>(),
                slots
            );
            let got: Vec<[i64; 3]> = rules[i]
                .iter()
                .map(|t| t.map(|r| r.map_or(-1, |r| r as i64)))
                .collect();
            let expect: Vec<[i64; 3]> = ws["corner_rules"]
                .as_array()
                .unwrap()
                .iter()
                .map(|t| {
                    let t = t.as_array().unwrap();
                    [0, 1, 2].map(|k| t[k].as_i64().unwrap())
                })
                .collect();
            assert_eq!(got, expect, "surface {i}");
        }
        assert_eq!(want["vertex_map_agrees"], true);
        assert_eq!(want["rule_order_agrees"], true);
        assert!(s.binding_mismatches(&m).is_empty());
        // Moving one corner's PNMTXIDX to another slot is caught.
        let mut bad = m.clone();
        let v = &mut bad.surfaces[0].primitives[0].vertices[0];
        let slot = v.get(Attribute::PnMtxIdx).unwrap();
        v.set(Attribute::PnMtxIdx, Some((slot + 3) % 15));
        assert!(!s.binding_mismatches(&bad).is_empty());
    }

    #[test]
    fn skinned_positions_match_the_posed_vectors() {
        let want = vector_json(MP2, "warden_walk.skin.json");
        let m = Cmdl::parse(&vector_bytes(MP2, "warden.cmdl"), Game::Mp2).unwrap();
        let s = Cskr::parse(&vector_bytes(MP2, "warden.cskr"), Game::Mp2).unwrap();
        let cinf = Cinf::parse(&vector_bytes(MP2, "warden.cinf"), Game::Mp2).unwrap();
        let n = want["vertex_count"].as_u64().unwrap() as usize;
        assert_eq!(m.counts().positions, n);
        let f = |v: &Value| v.as_f64().unwrap() as f32;
        for (t, (verts, bones)) in want["vertices"]
            .as_array()
            .unwrap()
            .iter()
            .zip(want["model_space"].as_array().unwrap())
            .enumerate()
        {
            let mut map = HashMap::new();
            for b in bones.as_array().unwrap() {
                let r = b["model_rotation"].as_array().unwrap();
                let p = b["model_translation"].as_array().unwrap();
                map.insert(
                    b["id"].as_u64().unwrap() as u32,
                    (
                        [f(&r[0]), f(&r[1]), f(&r[2]), f(&r[3])],
                        [f(&p[0]), f(&p[1]), f(&p[2])],
                    ),
                );
            }
            let got = s.skin_positions(&m.positions[..n], &cinf, &map);
            for (p, (g, w)) in got.iter().zip(verts.as_array().unwrap()).enumerate() {
                let w = w.as_array().unwrap();
                for k in 0..3 {
                    let d = (g[k] - f(&w[k])).abs();
                    assert!(d < 1e-5, "time {t} position {p}: {g:?} vs {w:?}");
                }
            }
        }
    }

    #[test]
    fn single_and_no_weight_rules_follow_the_mp2_engine() {
        // cskr_small: rule 0 has one weight (1.0, unused), rule 2 sums to 0.9 (used as stored).
        let mut s = Cskr::parse(&vector_bytes(MP2, "cskr_small.cskr"), Game::Mp2).unwrap();
        let cinf = Cinf {
            bones: (0..5)
                .map(|id| Bone {
                    rotations: None,
                    id,
                    parent_id: 0,
                    origin: [0.0, 0.0, id as f32],
                    linked_ids: vec![],
                })
                .collect(),
            ..Cinf::default()
        };
        let mut bones = HashMap::new();
        for id in 0..5 {
            bones.insert(id, ([1.0, 0.0, 0.0, 0.0], [1.0, 0.0, id as f32]));
        }
        let v = [[0.0, 0.0, 0.0]; 6];
        let out = s.skin_positions(&v, &cinf, &bones);
        assert_eq!(out[0], [1.0, 0.0, 0.0]);
        // Rule 2: 0.7·(1,0,0) + 0.2·(1,0,0) = (0.9, 0, 0), not renormalised.
        assert!((out[3][0] - 0.9).abs() < 1e-6, "{:?}", out[3]);
        // The single weight is not used even when it is not 1.
        s.rules[0].weights[0].weight = 0.25;
        assert_eq!(s.skin_positions(&v, &cinf, &bones)[0], [1.0, 0.0, 0.0]);
        // A rule without weights leaves its vertices at their bind positions.
        s.rules[0].weights.clear();
        let bind = [[3.0, 4.0, 5.0]; 6];
        assert_eq!(s.skin_positions(&bind, &cinf, &bones)[0], [3.0, 4.0, 5.0]);
    }

    #[test]
    fn malformed_files_fail_with_the_offset() {
        let e = Cskr::parse(&vector_bytes(MP2, "bad_cskr_huge_table.cskr"), Game::Mp2).unwrap_err();
        assert!(
            matches!(
                e,
                Error::CountTooLarge {
                    field: "CSKR matrix-bank table count",
                    count: 0x7FFF_FFFF,
                    ..
                }
            ),
            "{e}"
        );
        // Table entries and map entries must name rules.
        let mut b = vector_bytes(MP2, "cskr_small.cskr");
        let s = Cskr::parse(&b, Game::Mp2).unwrap();
        let at = s.layout().vertices + 4;
        b[at..at + 2].copy_from_slice(&7i16.to_be_bytes());
        assert!(matches!(
            Cskr::parse(&b, Game::Mp2),
            Err(Error::BadValue { offset, .. }) if offset == at
        ));
    }

    #[test]
    fn every_truncation_fails_or_parses_a_prefix() {
        for c in manifest_cases_of(MP2, "cskr") {
            let file = c["files"]["input"].as_str().unwrap();
            let bytes = vector_bytes(MP2, file);
            for n in 0..bytes.len() {
                let r = Cskr::parse(&bytes[..n], Game::Mp2).map(|s| s.write());
                if let Ok(w) = r {
                    assert_eq!(w, &bytes[..n], "{file} len {n}");
                }
            }
        }
        // The CSKR body ends where its padding starts: shorter fails.
        let bytes = vector_bytes(MP2, "warden.cskr");
        let s = Cskr::parse(&bytes, Game::Mp2).unwrap();
        let body = bytes.len() - s.trailing.len();
        for n in 0..body {
            assert!(Cskr::parse(&bytes[..n], Game::Mp2).is_err(), "len {n}");
        }
        assert!(matches!(s.footer, Footer::Mp2(_)));
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(256), ..ProptestConfig::default() })]

        #[test]
        fn mutated_files_rewrite_exactly_and_never_panic(
            which in 0usize..16,
            flips in prop::collection::vec((any::<usize>(), any::<u8>()), 1..6),
        ) {
            for ext in [".cskr", ".cmdl"] {
                let all = vector_files_bytes(MP2, ext);
                let mut bytes = all[which % all.len()].clone();
                set_bytes(&mut bytes, &flips);
                if let Ok(s) = Cskr::parse(&bytes, Game::Mp2) {
                    prop_assert_eq!(s.write(), bytes.clone());
                    let _ = s.to_json();
                    let _ = s.check_consistency();
                }
                let _ = cskr::sniff_game(&bytes);
            }
        }
    }
}
