#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! The Echoes character vectors for the MP2 ANCS: exact JSON, byte-exact rewrites, the event
//! sets and their EVNT form, the character index, truncations, absurd counts and random inputs.

use proptest::prelude::*;
use retro_anim::ancs::{Ancs, EffectLocator};
use retro_anim::pak::{FourCC, Pak};
use retro_anim::{Error, Game};
use serde_json::Value;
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

fn cases_of(kind: &str) -> Vec<Value> {
    let m: Value = serde_json::from_str(&text("manifest.json")).unwrap();
    m["cases"]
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
fn ancs_vectors_rewrite_and_match_json_exactly() {
    let cases = cases_of("ancs");
    assert_eq!(cases.len(), 2);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let bytes = read(c["files"]["input"].as_str().unwrap());
        assert_eq!(
            retro_anim::ancs::sniff_game(&bytes),
            Some(Game::Mp2),
            "{name}"
        );
        let a = Ancs::parse(&bytes, Game::Mp2).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(a.write(), bytes, "{name}: byte-exact rewrite");
        let want = text(c["files"]["expected"].as_str().unwrap());
        assert_same_text(&a.to_json(), &want, name);
    }
}

#[test]
fn mp1_files_are_not_mp2_files() {
    let mp1 = std::fs::read(dir().join("../vectors-character/characters.ancs")).unwrap();
    assert_eq!(retro_anim::ancs::sniff_game(&mp1), Some(Game::Mp1));
    assert!(Ancs::parse(&read("characters.ancs"), Game::Mp1).is_err());
}

#[test]
fn event_sets_pair_with_meta_animations_and_convert_to_evnt() {
    let a = Ancs::parse(&read("characters.ancs"), Game::Mp2).unwrap();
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
    let mp1 = std::fs::read(dir().join("../vectors-character/characters.ancs")).unwrap();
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
    let p = Pak::parse(&read("characters.pak"), Game::Mp2).unwrap();
    let i = p.find_name("ancs_echoescast").unwrap();
    let data = p.resource_data(p.find(i.kind, i.id).unwrap()).unwrap();
    assert_eq!(&*data, &read("characters.ancs")[..]);
    let ancs = Ancs::parse(&data, Game::Mp2).unwrap();
    let want: Value = serde_json::from_str(&text("characters.pak.json")).unwrap();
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

fn with_u32(bytes: &[u8], at: usize, v: u32) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[at..at + 4].copy_from_slice(&v.to_be_bytes());
    b
}

#[test]
fn counts_of_all_ones_fail_at_their_offset() {
    let ancs = read("ancs_spec_minimal.ancs");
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
    for c in cases_of("ancs") {
        let bytes = read(c["files"]["input"].as_str().unwrap());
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
    let a = Ancs::parse(&read("characters.ancs"), Game::Mp2).unwrap();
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
                c.indexed_bounds = (t > 9).then(|| c.indexed_bounds.clone().unwrap_or_default());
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
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_ancs_rewrite_exactly_and_never_panic(
        which in any::<bool>(),
        flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        cut in any::<prop::sample::Index>(),
    ) {
        let mut bytes = read(if which { "characters.ancs" } else { "ancs_spec_minimal.ancs" });
        for (i, v) in flips {
            let at = i.index(bytes.len());
            bytes[at] = v;
        }
        exercise(&bytes);
        exercise(&bytes[..cut.index(bytes.len() + 1)]);
    }
}
