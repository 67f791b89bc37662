#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! CINF skeletons of both games (`tests-data/vectors*/*.cinf`): byte-exact rewrites, the
//! canonical JSON, the named helpers, validation (MP2's linear rules too), truncations, absurd
//! counts and fuzzed inputs.

use proptest::prelude::*;
use retro_anim::cinf::{Bone, BoneName, Cinf};
use retro_anim::Error;
use test_support::{vector_bytes, vector_files};

/// MP1 skeletons (`tests-data/vectors`).
mod mp1 {
    use super::*;

    const MP1: &str = "vectors";

    #[test]
    fn every_cinf_vector_rewrites_byte_exact() {
        let names = vector_files(MP1, ".cinf");
        assert!(names.len() >= 7, "{names:?}");
        for name in names {
            let input = vector_bytes(MP1, &name);
            let cinf = Cinf::parse(&input, retro_anim::Game::Mp1)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(cinf.write(), input, "{name}");
            // The computed layout ends where the padding starts.
            assert_eq!(
                cinf.layout().trailing,
                input.len() - cinf.trailing.len(),
                "{name}"
            );
            assert!(cinf.trailing.iter().all(|&b| b == 0xFF), "{name}");
        }
    }

    #[test]
    fn cinf_json_matches_vectors_exactly() {
        for case in ["cinf_named", "cinf_synthetic"] {
            let cinf = Cinf::parse(
                &vector_bytes(MP1, &format!("{case}.cinf")),
                retro_anim::Game::Mp1,
            )
            .expect(case);
            let want =
                String::from_utf8(vector_bytes(MP1, &format!("{case}.cinf.json"))).expect("utf-8");
            let got = cinf.to_json();
            if got.trim() != want.trim() {
                let line = got
                    .lines()
                    .zip(want.lines())
                    .position(|(a, b)| a != b)
                    .unwrap_or(0);
                panic!(
                    "{case} differs at line {line}:\n got: {}\nwant: {}",
                    got.lines().nth(line).unwrap_or(""),
                    want.lines().nth(line).unwrap_or("")
                );
            }
            let a: serde_json::Value = serde_json::from_str(&got).expect("json");
            let b: serde_json::Value = serde_json::from_str(&want).expect("json");
            assert_eq!(a, b, "{case}");
            let findings = cinf.validate();
            assert!(findings.is_empty(), "{case}: {findings:?}");
        }
    }

    #[test]
    fn cinf_named_helpers() {
        let cinf = Cinf::parse(&vector_bytes(MP1, "cinf_named.cinf"), retro_anim::Game::Mp1)
            .expect("parse");
        assert_eq!(cinf.name_of(3).as_deref(), Some("Character"));
        assert_eq!(cinf.name_of(99), None); // the unnamed bone
        assert_eq!(cinf.parent_of(3), None);
        assert_eq!(cinf.parent_of(99), Some(12));
        assert_eq!(cinf.rest_offset(3), [0.0, 0.0, 0.0]);
        assert_eq!(cinf.rest_offset(4), [0.0, 0.0, 0.9]);
        let b7 = cinf.bone(7).expect("bone 7").origin;
        let b5 = cinf.bone(5).expect("bone 5").origin;
        assert_eq!(
            cinf.rest_offset(7),
            [b7[0] - b5[0], b7[1] - b5[1], b7[2] - b5[2]]
        );
        let offs = cinf.bone_offsets();
        assert_eq!(offs[0], 4);
        assert_eq!(offs.len(), 8);
    }

    #[test]
    fn cinf_validate_finds_broken_references() {
        let mut cinf = Cinf::parse(&vector_bytes(MP1, "cinf_named.cinf"), retro_anim::Game::Mp1)
            .expect("parse");
        cinf.bones[1].parent_id = 50;
        cinf.build_order[0] = 51;
        let findings = cinf.validate();
        let rules: Vec<_> = findings.iter().map(|f| (f.rule, f.offset)).collect();
        let layout = cinf.layout();
        assert_eq!(
            rules,
            vec![
                ("parent-missing", layout.bones[1] + 4),
                ("build-order-missing", layout.build_order_count + 4),
            ]
        );
        // The offsets point at the stored values.
        let bytes = cinf.write();
        let at =
            |o: usize| u32::from_be_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
        assert_eq!(at(findings[0].offset), 50);
        assert_eq!(at(findings[1].offset), 51);
    }

    fn built_cinf() -> Cinf {
        Cinf {
            game: retro_anim::Game::Mp1,
            bones: vec![
                Bone {
                    rotations: None,
                    id: 3,
                    parent_id: 2,
                    origin: [0.0, 0.0, 0.0],
                    linked_ids: vec![4],
                },
                Bone {
                    rotations: None,
                    id: 4,
                    parent_id: 3,
                    origin: [0.1, -0.0, 1.5],
                    linked_ids: vec![3],
                },
            ],
            build_order: vec![3, 4],
            names: vec![
                BoneName {
                    name: b"root".to_vec(),
                    bone_id: 3,
                },
                BoneName {
                    name: Vec::new(),
                    bone_id: 4,
                },
            ],
            trailing: Vec::new(),
        }
    }

    #[test]
    fn every_truncation_gives_an_error() {
        let cinf = built_cinf().write();
        for n in 0..cinf.len() {
            assert!(
                Cinf::parse(&cinf[..n], retro_anim::Game::Mp1).is_err(),
                "CINF length {n}"
            );
        }
        // The vectors fail at every length that cuts into the structured data.
        for name in vector_files(MP1, ".cinf") {
            let input = vector_bytes(MP1, &name);
            let end = Cinf::parse(&input, retro_anim::Game::Mp1)
                .expect("parse")
                .layout()
                .trailing;
            for n in 0..end {
                assert!(
                    Cinf::parse(&input[..n], retro_anim::Game::Mp1).is_err(),
                    "{name} length {n}"
                );
            }
        }
    }

    /// Offsets of every count word in a built CINF: bones, each linked list, segment list, names.
    fn cinf_count_offsets(c: &Cinf) -> Vec<usize> {
        let l = c.layout();
        let mut v = vec![0];
        v.extend(l.bones.iter().map(|o| o + 20));
        v.push(l.build_order_count);
        v.push(l.name_count);
        v
    }

    #[test]
    fn absurd_counts_fail_before_allocating() {
        let c = built_cinf();
        let bytes = c.write();
        for off in cinf_count_offsets(&c) {
            let mut bad = bytes.clone();
            bad[off..off + 4].copy_from_slice(&[0xFF; 4]);
            // CountTooLarge is raised before the element vector exists, so nothing was allocated
            // for the count (a 0xFFFFFFFF-element allocation would abort the test instead).
            let r = Cinf::parse(&bad, retro_anim::Game::Mp1);
            assert!(
                matches!(r, Err(Error::CountTooLarge { offset, count: 0xFFFF_FFFF, .. }) if offset == off),
                "CINF count at {off}: {r:?}"
            );
        }
    }

    #[test]
    fn errors_name_an_offset() {
        // One all-zero bone, then the file ends where the segment list count should be.
        let mut bytes = vec![0, 0, 0, 1];
        bytes.extend_from_slice(&[0; 24]);
        let err = Cinf::parse(&bytes, retro_anim::Game::Mp1).expect_err("short");
        assert!(
            matches!(
                err,
                Error::UnexpectedEof {
                    field: "segment list count",
                    offset: 0x1C,
                    ..
                }
            ),
            "{err:?}"
        );
        assert!(err.to_string().contains("0x1C"), "{err}");
    }

    /// Every CINF vector of both games.
    fn vector_cinfs() -> Vec<Vec<u8>> {
        [MP1, "vectors-echoes"]
            .iter()
            .flat_map(|set| {
                vector_files(set, ".cinf")
                    .into_iter()
                    .map(move |n| vector_bytes(set, &n))
            })
            .collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(512))]

        #[test]
        fn parsers_never_panic_on_random_bytes(data in proptest::collection::vec(any::<u8>(), 0..512)) {
            // Whatever parses (as either game) must write back unchanged: the layout keeps
            // every byte.
            for game in [retro_anim::Game::Mp1, retro_anim::Game::Mp2] {
                if let Ok(c) = Cinf::parse(&data, game) {
                    prop_assert_eq!(c.write(), data.clone());
                }
            }
        }

        #[test]
        fn cinf_parse_survives_bit_flips(which in any::<prop::sample::Index>(), bits in proptest::collection::vec(any::<prop::sample::Index>(), 1..4)) {
            let files = vector_cinfs();
            let mut data = files[which.index(files.len())].clone();
            for b in &bits {
                let bit = b.index(data.len() * 8);
                data[bit / 8] ^= 1 << (bit % 8);
            }
            for game in [retro_anim::Game::Mp1, retro_anim::Game::Mp2] {
                if let Ok(c) = Cinf::parse(&data, game) {
                    prop_assert_eq!(c.write(), data.clone());
                    let _ = c.validate();
                    let _ = c.to_json();
                }
            }
        }
    }
}

/// MP2 skeletons (`tests-data/vectors-echoes`, spec §8.1).
mod mp2 {
    use super::*;

    const MP2: &str = "vectors-echoes";

    #[test]
    fn mp2_cinf_vectors_parse_rewrite_and_print_exactly() {
        let set = MP2;
        let mut checked = 0;
        for c in test_support::manifest_cases(set) {
            let Some(input) = c["files"]["input"]
                .as_str()
                .filter(|f| f.ends_with(".cinf"))
            else {
                continue;
            };
            let bytes = vector_bytes(set, input);
            let cinf = Cinf::parse(&bytes, retro_anim::Game::Mp2).expect(input);
            assert_eq!(cinf.write(), bytes, "{input}");
            assert!(cinf.bones.iter().all(|b| b.rotations.is_some()), "{input}");
            let want =
                String::from_utf8(vector_bytes(set, &format!("{input}.json"))).expect("utf-8");
            assert_eq!(cinf.to_json(), want, "{input}");
            assert!(cinf.validate().is_empty(), "{input}: {:?}", cinf.validate());
            // The same bytes read as MP1 are not the same skeleton.
            assert_ne!(
                Cinf::parse(&bytes, retro_anim::Game::Mp1)
                    .ok()
                    .map(|c| c.bones),
                Some(cinf.bones.clone())
            );
            checked += 1;
        }
        assert_eq!(checked, 2);
        // The pose skeletons of the MP2 ANIM cases rewrite byte for byte too.
        for name in [
            "v0_small",
            "v2_gaps",
            "v2_rotless",
            "v2_scale",
            "v2_spec_example",
        ] {
            let bytes = vector_bytes(set, &format!("{name}.cinf"));
            let cinf = Cinf::parse(&bytes, retro_anim::Game::Mp2).expect(name);
            assert_eq!(cinf.write(), bytes, "{name}");
        }
    }

    #[test]
    fn mp2_cinf_validate_checks_the_linear_rules() {
        let bytes = vector_bytes(MP2, "cinf_named.cinf");
        let mut cinf = Cinf::parse(&bytes, retro_anim::Game::Mp2).expect("parse");
        let child = cinf
            .bones
            .iter()
            .position(|b| b.parent_id == 0)
            .expect("a child of 0");
        let id = cinf.bones[child].id;
        cinf.bones[child].parent_id = id + 1;
        let rules: Vec<_> = cinf.validate().iter().map(|f| f.rule).collect();
        assert!(rules.contains(&"parent-order"), "{rules:?}");
    }
}
