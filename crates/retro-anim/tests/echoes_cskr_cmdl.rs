#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! The Echoes character vectors for the MP2 CSKR and CMDL (version 4): exact JSON, byte-exact
//! rewrites, the skin binding of every triangle corner through the matrix banks, skinned
//! positions against the vectors' poses, the malformed files, truncations and random inputs.

use proptest::prelude::*;
use retro_anim::cinf::{Bone, Cinf};
use retro_anim::cmdl::{self, Attribute, Cmdl};
use retro_anim::cskr::{self, Cskr, Footer};
use retro_anim::{Error, Game};
use serde_json::Value;
use std::collections::HashMap;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/vectors-echoes-character")
}

fn read(name: &str) -> Vec<u8> {
    std::fs::read(dir().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn text(name: &str) -> String {
    String::from_utf8(read(name)).unwrap()
}

fn json(name: &str) -> Value {
    serde_json::from_str(&text(name)).unwrap()
}

fn cases_of(kind: &str) -> Vec<Value> {
    json("manifest.json")["cases"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["kind"].as_str() == Some(kind))
        .cloned()
        .collect()
}

fn assert_same_text(got: &str, want: &str, what: &str) {
    if got != want {
        let line = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .unwrap_or_else(|| got.lines().count().min(want.lines().count()));
        panic!(
            "{what} differs at line {}:\n got: {:?}\nwant: {:?}",
            line + 1,
            got.lines().nth(line).unwrap_or("<end>"),
            want.lines().nth(line).unwrap_or("<end>")
        );
    }
}

#[test]
fn cskr_vectors_rewrite_and_match_json_exactly() {
    let cases = cases_of("cskr");
    assert_eq!(cases.len(), 3);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let bytes = read(c["files"]["input"].as_str().unwrap());
        assert_eq!(cskr::sniff_game(&bytes), Some(Game::Mp2), "{name}");
        let s = Cskr::parse(&bytes, Game::Mp2).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(s.write(), bytes, "{name}: byte-exact rewrite");
        assert_eq!(s.game(), Game::Mp2);
        assert_same_text(
            &s.to_json(),
            &text(c["files"]["expected"].as_str().unwrap()),
            name,
        );
        assert!(s.check_consistency().is_empty(), "{name}");
    }
}

#[test]
fn cmdl_vectors_rewrite_and_match_json_exactly() {
    let cases = cases_of("cmdl");
    assert_eq!(cases.len(), 4);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let bytes = read(c["files"]["input"].as_str().unwrap());
        assert_eq!(cmdl::sniff_game(&bytes), Some(Game::Mp2), "{name}");
        let m = Cmdl::parse(&bytes, Game::Mp2).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.write(), bytes, "{name}: byte-exact rewrite");
        assert_same_text(
            &m.to_json(),
            &text(c["files"]["expected"].as_str().unwrap()),
            name,
        );
        assert!(m.validate().is_empty(), "{name}: {:?}", m.validate());
        // The mesh keeps every triangle and gives each vertex its matrix slot.
        let mesh = m.mesh().unwrap();
        for (s, ms) in m.surfaces.iter().zip(&mesh.surfaces) {
            assert_eq!(ms.triangles.len(), s.triangles().len());
            assert_eq!(ms.matrix_bank, s.matrix_bank());
        }
    }
}

#[test]
fn the_version_word_tells_the_game() {
    let mp1 = std::fs::read(dir().join("../vectors-character/cmdl_spec_minimal.cmdl")).unwrap();
    assert_eq!(cmdl::sniff_game(&mp1), Some(Game::Mp1));
    assert!(matches!(
        Cmdl::parse(&mp1, Game::Mp2),
        Err(Error::UnknownVersion { offset: 4, .. })
    ));
    assert!(Cmdl::parse(&read("warden.cmdl"), Game::Mp1).is_err());
    let mp1 = std::fs::read(dir().join("../vectors-character/humanoid.cskr")).unwrap();
    assert_eq!(cskr::sniff_game(&mp1), Some(Game::Mp1));
}

#[test]
fn every_corner_is_bound_to_the_rule_of_its_bank_slot() {
    let want = json("warden.binding.json");
    let m = Cmdl::parse(&read("warden.cmdl"), Game::Mp2).unwrap();
    let s = Cskr::parse(&read("warden.cskr"), Game::Mp2).unwrap();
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

/// The bones of an MP2 CINF (§8.1: id, parent, origin, two quaternions, linked ids), enough to
/// skin with until the MP2 CINF reader lands in the core crate.
fn mp2_cinf_bones(b: &[u8]) -> Cinf {
    let u = |at: usize| u32::from_be_bytes(b[at..at + 4].try_into().unwrap());
    let f = |at: usize| f32::from_bits(u(at));
    let n = u(0) as usize;
    let mut at = 4;
    let mut bones = Vec::new();
    for _ in 0..n {
        let id = u(at);
        let parent_id = u(at + 4);
        let origin = [f(at + 8), f(at + 12), f(at + 16)];
        let linked = u(at + 52) as usize;
        bones.push(Bone {
            rotations: None,
            id,
            parent_id,
            origin,
            linked_ids: (0..linked).map(|k| u(at + 56 + 4 * k)).collect(),
        });
        at += 56 + 4 * linked;
    }
    Cinf {
        bones,
        ..Cinf::default()
    }
}

#[test]
fn skinned_positions_match_the_posed_vectors() {
    let want = json("warden_walk.skin.json");
    let m = Cmdl::parse(&read("warden.cmdl"), Game::Mp2).unwrap();
    let s = Cskr::parse(&read("warden.cskr"), Game::Mp2).unwrap();
    let cinf = mp2_cinf_bones(&read("warden.cinf"));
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
    let mut s = Cskr::parse(&read("cskr_small.cskr"), Game::Mp2).unwrap();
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
    let e = Cskr::parse(&read("bad_cskr_huge_table.cskr"), Game::Mp2).unwrap_err();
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
    let e = Cmdl::parse(&read("bad_cmdl_index_range.cmdl"), Game::Mp2).unwrap_err();
    let Error::BadValue { field, offset, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!(*field, "display list index");
    // The POS index after surface 0's first PNMTXIDX byte.
    let good = Cmdl::parse(&read("warden.cmdl"), Game::Mp2).unwrap();
    let bad = read("bad_cmdl_index_range.cmdl");
    let orig = read("warden.cmdl");
    let first_diff = bad.iter().zip(&orig).position(|(a, b)| a != b).unwrap();
    assert_eq!(*offset, first_diff, "{e}");
    assert!(e.to_string().contains("300"), "{e}");
    assert!(good.positions.len() < 300);
    // Table entries and map entries must name rules.
    let mut b = read("cskr_small.cskr");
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
    for c in cases_of("cskr").into_iter().chain(cases_of("cmdl")) {
        let file = c["files"]["input"].as_str().unwrap();
        let bytes = read(file);
        for n in 0..bytes.len() {
            let r = if c["kind"] == "cskr" {
                Cskr::parse(&bytes[..n], Game::Mp2).map(|s| s.write())
            } else {
                Cmdl::parse(&bytes[..n], Game::Mp2).map(|m| m.write())
            };
            if let Ok(w) = r {
                assert_eq!(w, &bytes[..n], "{file} len {n}");
            }
        }
    }
    // The CSKR body ends where its padding starts: shorter fails.
    let bytes = read("warden.cskr");
    let s = Cskr::parse(&bytes, Game::Mp2).unwrap();
    let body = bytes.len() - s.trailing.len();
    for n in 0..body {
        assert!(Cskr::parse(&bytes[..n], Game::Mp2).is_err(), "len {n}");
    }
    assert!(matches!(s.footer, Footer::Mp2(_)));
}

fn inputs(ext: &str) -> Vec<Vec<u8>> {
    let mut names: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(ext))
        .collect();
    names.sort();
    names.iter().map(|n| read(n)).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_files_rewrite_exactly_and_never_panic(
        which in 0usize..16,
        flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
    ) {
        for ext in [".cskr", ".cmdl"] {
            let all = inputs(ext);
            let mut bytes = all[which % all.len()].clone();
            for (i, v) in &flips {
                let at = i.index(bytes.len());
                bytes[at] = *v;
            }
            if let Ok(s) = Cskr::parse(&bytes, Game::Mp2) {
                prop_assert_eq!(s.write(), bytes.clone());
                let _ = s.to_json();
                let _ = s.check_consistency();
            }
            if let Ok(m) = Cmdl::parse(&bytes, Game::Mp2) {
                prop_assert_eq!(m.write(), bytes.clone());
                let _ = m.to_json();
                let _ = m.mesh();
                let _ = m.validate();
            }
            let _ = cskr::sniff_game(&bytes);
            let _ = cmdl::sniff_game(&bytes);
        }
    }
}
