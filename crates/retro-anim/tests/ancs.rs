#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! ANCS character sets of both games (`tests-data/vectors-character`,
//! `vectors-echoes-character`): exact JSON, byte-exact rewrites, the character index and the
//! ANIMs it names in the PAK, MP2's event sets and their EVNT form, every table count,
//! malformed, truncated and absurd inputs, and random ones.

use proptest::prelude::*;
use retro_anim::ancs::{Ancs, EffectLocator};
use retro_anim::pak::{FourCC, Pak};
use retro_anim::{Error, Game};
use serde_json::Value;
use test_support::{
    assert_malformed_cases_fail, assert_same_text, case_input, flip_bits, manifest_cases_of,
    set_bytes, vector_bytes, vector_files_bytes, vector_json, vector_text, with_u32,
};

/// MP1 (§3).
mod mp1 {
    use super::*;

    const MP1: &str = "vectors-character";

    #[test]
    fn ancs_vectors_rewrite_and_match_json_exactly() {
        let cases = manifest_cases_of(MP1, "ancs");
        assert_eq!(cases.len(), 2);
        for c in cases {
            let name = c["name"].as_str().unwrap();
            let bytes = case_input(MP1, &c);
            let a = Ancs::parse(&bytes, retro_anim::Game::Mp1)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(a.write(), bytes, "{name}: byte-exact rewrite");
            let want = vector_text(MP1, c["files"]["expected"].as_str().unwrap());
            assert_same_text(&a.to_json(), &want, name);
        }
    }

    #[test]
    fn the_ancs_in_the_pak_is_the_loose_one_and_its_index_names_every_anim() {
        let p = Pak::parse(&vector_bytes(MP1, "characters.pak"), retro_anim::Game::Mp1).unwrap();
        let i = p.find_name("ancs_testcharacters").unwrap();
        let idx = p.find(i.kind, i.id).unwrap();
        let data = p.resource_data(idx).unwrap();
        assert_eq!(&*data, &vector_bytes(MP1, "characters.ancs")[..]);
        let ancs = Ancs::parse(&data, retro_anim::Game::Mp1).unwrap();
        let index = ancs.character_index();
        for c in &index {
            for a in &c.animations {
                assert!(!a.anims.is_empty());
                for r in &a.anims {
                    assert!(p.find(FourCC::new(b"ANIM"), r.anim).is_some());
                    assert_eq!(r.evnt, Some(0));
                }
            }
        }
        assert!(ancs
            .extract_index_json()
            .starts_with("{\n \"characters\": [\n  {\n   \"name\": \"Humanoid\""));
    }

    #[test]
    fn malformed_files_are_errors() {
        assert_malformed_cases_fail(MP1, "ancs", 2, |b| Ancs::parse(b, retro_anim::Game::Mp1));
    }

    #[test]
    fn bad_ancs_errors_name_the_right_place() {
        let e = Ancs::parse(
            &vector_bytes(MP1, "bad_ancs_meta_kind.ancs"),
            retro_anim::Game::Mp1,
        )
        .unwrap_err();
        assert!(
            matches!(
                e,
                Error::BadValue {
                    field: "meta-animation kind",
                    offset: 0x1E3,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn every_truncation_errors_or_parses_a_prefix() {
        for c in manifest_cases_of(MP1, "ancs") {
            let bytes = case_input(MP1, &c);
            let body = bytes.len()
                - Ancs::parse(&bytes, retro_anim::Game::Mp1)
                    .unwrap()
                    .trailing
                    .len();
            for n in 0..bytes.len() {
                match Ancs::parse(&bytes[..n], retro_anim::Game::Mp1) {
                    Ok(a) => {
                        assert!(n >= body, "{} len {n} parsed", c["name"]);
                        assert_eq!(a.write(), &bytes[..n]);
                    }
                    Err(_) => assert!(n < body, "{} len {n} failed", c["name"]),
                }
            }
        }
    }

    #[test]
    fn counts_of_all_ones_fail_without_allocating() {
        let ancs = vector_bytes(MP1, "ancs_spec_minimal.ancs");
        // Character count, AnimName count, PAS state count, PART list, bounds, effects, index list,
        // meta-animation count, transitions, additive, half transitions, resources.
        for at in [
            4, 0x20, 0x32, 0x3A, 0x4A, 0x6B, 0x77, 0x81, 0xA3, 0xAB, 0xB7, 0xBB,
        ] {
            let e = Ancs::parse(&with_u32(&ancs, at, u32::MAX), retro_anim::Game::Mp1).unwrap_err();
            assert!(
                matches!(e, Error::CountTooLarge { offset, count: 0xFFFF_FFFF, .. } if offset == at),
                "offset 0x{at:X}: {e}"
            );
        }
    }

    // Random and damaged inputs

    fn exercise_ancs(bytes: &[u8]) {
        if let Ok(a) = Ancs::parse(bytes, retro_anim::Game::Mp1) {
            assert_eq!(a.write(), bytes);
            let _ = a.to_json();
            let _ = a.extract_index_json();
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(256), ..ProptestConfig::default() })]

        #[test]
        fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
            exercise_ancs(&bytes);
        }

        #[test]
        fn bit_flipped_ancs_never_panic(
            which in 0usize..8,
            flips in prop::collection::vec((any::<usize>(), 0u8..8), 1..6),
            cut in any::<prop::sample::Index>(),
        ) {
            let inputs = vector_files_bytes(MP1, ".ancs");
            let mut bytes = inputs[which % inputs.len()].clone();
            flip_bits(&mut bytes, &flips);
            exercise_ancs(&bytes);
            exercise_ancs(&bytes[..cut.index(bytes.len() + 1)]);
        }
    }
}

/// MP2 (§6.3): event sets in place of the ANIM/EVNT table.
mod mp2 {
    use super::*;

    const MP2: &str = "vectors-echoes-character";

    #[test]
    fn ancs_vectors_rewrite_and_match_json_exactly() {
        let cases = manifest_cases_of(MP2, "ancs");
        assert_eq!(cases.len(), 2);
        for c in cases {
            let name = c["name"].as_str().unwrap();
            let bytes = vector_bytes(MP2, c["files"]["input"].as_str().unwrap());
            assert_eq!(
                retro_anim::ancs::sniff_game(&bytes),
                Some(Game::Mp2),
                "{name}"
            );
            let a = Ancs::parse(&bytes, Game::Mp2).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(a.write(), bytes, "{name}: byte-exact rewrite");
            let want = vector_text(MP2, c["files"]["expected"].as_str().unwrap());
            assert_same_text(&a.to_json(), &want, name);
        }
    }

    #[test]
    fn mp1_files_are_not_mp2_files() {
        let mp1 = vector_bytes("vectors-character", "characters.ancs");
        assert_eq!(retro_anim::ancs::sniff_game(&mp1), Some(Game::Mp1));
        assert!(Ancs::parse(&vector_bytes(MP2, "characters.ancs"), Game::Mp1).is_err());
    }

    #[test]
    fn event_sets_pair_with_meta_animations_and_convert_to_evnt() {
        let a = Ancs::parse(&vector_bytes(MP2, "characters.ancs"), Game::Mp2).unwrap();
        let sets = a.animation_set.event_sets.as_ref().unwrap();
        assert_eq!(sets.len(), a.animation_set.animations.len());
        let nodes: usize = sets.iter().map(|s| s.node_count()).sum();
        assert_eq!(nodes, 2 + 3 + 3 + 3);
        let walk = a.events_for_meta(0).unwrap();
        let set = a.event_set(0).unwrap();
        assert_eq!(walk.version, set.version);
        assert_eq!(walk.bool_pois.len(), set.bool_nodes.len());
        assert_eq!(walk.bool_pois[0].base.name, b"Walk_loop");
        assert_eq!(walk.particle_pois[0].fourcc, *b"ELSC");
        assert_eq!(
            walk.particle_pois[0].locator,
            set.particle_nodes[0].bone_id.to_string().into_bytes()
        );
        assert_eq!(walk.sound_pois[0].sound_id, 256);
        assert!(a.events_for_meta(99).is_none());
        // MP1 keeps its events in EVNT files.
        let mp1 = vector_bytes("vectors-character", "characters.ancs");
        assert!(Ancs::parse(&mp1, Game::Mp1)
            .unwrap()
            .events_for_meta(0)
            .is_none());
        // MP2 effect components name bones by id.
        let c = &a.character_set.characters[0];
        let comp = &c.effects.as_ref().unwrap()[0].components[0];
        assert_eq!(comp.locator, EffectLocator::Bone(3));
    }

    #[test]
    fn the_index_names_every_anim_in_the_pak() {
        let p = Pak::parse(&vector_bytes(MP2, "characters.pak"), Game::Mp2).unwrap();
        let i = p.find_name("ancs_echoescast").unwrap();
        let data = p.resource_data(p.find(i.kind, i.id).unwrap()).unwrap();
        assert_eq!(&*data, &vector_bytes(MP2, "characters.ancs")[..]);
        let ancs = Ancs::parse(&data, Game::Mp2).unwrap();
        let want: Value = vector_json(MP2, "characters.pak.json");
        let got: Value = serde_json::from_str(&ancs.extract_index_json()).unwrap();
        assert_eq!(got["characters"], want["characters"]);
        for c in ancs.character_index() {
            for an in &c.animations {
                for r in &an.anims {
                    assert!(p.find(FourCC::new(b"ANIM"), r.anim).is_some());
                    assert_eq!(r.evnt, None);
                }
            }
        }
    }

    #[test]
    fn counts_of_all_ones_fail_at_their_offset() {
        let ancs = vector_bytes(MP2, "ancs_spec_minimal.ancs");
        // Characters, AnimNames, PAS states, PART, SWHC, list 3, list 4, SPSC, SRSC, bounds,
        // effects, index list, indexed bounds, meta-animations, transitions, additive, half
        // transitions, event sets, bool, int32 and particle nodes (§7 layout).
        for at in [
            4, 0x20, 0x31, 0x39, 0x3D, 0x41, 0x45, 0x49, 0x4D, 0x55, 0x76, 0x82, 0x8F, 0x95, 0xB7,
            0xBF, 0xCB, 0xCF, 0xD7, 0xDB, 0xDF,
        ] {
            let e = Ancs::parse(&with_u32(&ancs, at, u32::MAX), Game::Mp2).unwrap_err();
            assert!(
                matches!(e, Error::CountTooLarge { offset, count: 0xFFFF_FFFF, .. } if offset == at),
                "offset 0x{at:X}: {e}"
            );
        }
    }

    #[test]
    fn every_truncation_errors_or_parses_a_prefix() {
        for c in manifest_cases_of(MP2, "ancs") {
            let bytes = vector_bytes(MP2, c["files"]["input"].as_str().unwrap());
            let body = bytes.len() - Ancs::parse(&bytes, Game::Mp2).unwrap().trailing.len();
            for n in 0..bytes.len() {
                match Ancs::parse(&bytes[..n], Game::Mp2) {
                    Ok(a) => {
                        assert!(n >= body, "{} len {n} parsed", c["name"]);
                        assert_eq!(a.write(), &bytes[..n]);
                    }
                    Err(_) => assert!(n < body, "{} len {n} failed", c["name"]),
                }
            }
        }
    }

    #[test]
    fn every_table_count_reads_what_it_writes() {
        // Each T from 1 to 10 and U from 1 to 4 changes which parts are stored; the parse of the
        // rewritten file must stop exactly at the end.
        let a = Ancs::parse(&vector_bytes(MP2, "characters.ancs"), Game::Mp2).unwrap();
        for t in 1..=10u16 {
            for u in 1..=4u16 {
                let mut b = a.clone();
                b.trailing.clear();
                for c in &mut b.character_set.characters {
                    c.table_count = t;
                    let p = &mut c.particles;
                    p.list4 = (t > 5).then(|| p.list4.clone().unwrap_or_default());
                    p.spsc = (t > 8).then(|| p.spsc.clone().unwrap_or_default());
                    p.srsc = (t > 8).then(|| p.srsc.clone().unwrap_or_default());
                    c.bounds = (t > 1).then(|| c.bounds.clone().unwrap_or_default());
                    c.effects = (t > 2).then(|| c.effects.clone().unwrap_or_default());
                    c.overlay = (t > 3).then_some(c.overlay.unwrap_or((0, 0)));
                    c.animation_index_list =
                        (t > 4).then(|| c.animation_index_list.clone().unwrap_or_default());
                    c.spatial_primitives = (t > 6).then_some(7);
                    c.animated_scale = (t > 7).then_some(1);
                    c.indexed_bounds =
                        (t > 9).then(|| c.indexed_bounds.clone().unwrap_or_default());
                }
                let s = &mut b.animation_set;
                let (additive, half, events) = (
                    s.additive.clone(),
                    s.half_transitions.clone(),
                    s.event_sets.clone(),
                );
                s.table_count = u;
                s.additive = if u > 1 { additive } else { None };
                s.half_transitions = if u > 2 { half } else { None };
                s.event_sets = if u > 3 { events } else { None };
                let bytes = b.write();
                let back =
                    Ancs::parse(&bytes, Game::Mp2).unwrap_or_else(|e| panic!("T={t} U={u}: {e}"));
                assert_eq!(back, b, "T={t} U={u}");
                assert!(back.trailing.is_empty());
            }
        }
    }

    fn exercise(bytes: &[u8]) {
        if let Ok(a) = Ancs::parse(bytes, Game::Mp2) {
            assert_eq!(a.write(), bytes);
            let _ = a.to_json();
            let _ = a.extract_index_json();
            for i in 0..8 {
                let _ = a.events_for_meta(i);
            }
        }
        let _ = retro_anim::ancs::sniff_game(bytes);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(256), ..ProptestConfig::default() })]

        #[test]
        fn mutated_ancs_rewrite_exactly_and_never_panic(
            which in any::<bool>(),
            flips in prop::collection::vec((any::<usize>(), any::<u8>()), 1..6),
            cut in any::<prop::sample::Index>(),
        ) {
            let mut bytes = vector_bytes(MP2, if which { "characters.ancs" } else { "ancs_spec_minimal.ancs" });
            set_bytes(&mut bytes, &flips);
            exercise(&bytes);
            exercise(&bytes[..cut.index(bytes.len() + 1)]);
        }
    }
}
