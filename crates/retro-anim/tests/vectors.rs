//! The shared ANIM test vectors of both games (`tests-data/vectors`, `tests-data/vectors-echoes`):
//! exact decodes, byte-exact rewrites, errors.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::{verify, Anim, DecodeMode, Game};
use serde_json::Value;

/// The vector sets and the game each holds.
const SETS: [(&str, Game); 2] = [("vectors", Game::Mp1), ("vectors-echoes", Game::Mp2)];

fn manifest_of(set: &str) -> Vec<Value> {
    test_support::manifest_cases(set)
}

fn anim_cases(set: &str) -> Vec<Value> {
    manifest_of(set)
        .into_iter()
        .filter(|c| !matches!(c["kind"].as_str(), Some("malformed") | Some("cinf")))
        .collect()
}

fn read_in(set: &str, name: &str) -> Vec<u8> {
    test_support::vector_bytes(set, name)
}

fn read(name: &str) -> Vec<u8> {
    read_in("vectors", name)
}

#[test]
fn every_well_formed_anim_rewrites_byte_exact() {
    for (set, game) in SETS {
        let cases = anim_cases(set);
        assert!(cases.len() >= 8, "{set}");
        for c in cases {
            let input = read_in(set, c["files"]["input"].as_str().unwrap());
            let anim =
                Anim::parse(&input, game).unwrap_or_else(|e| panic!("{set}/{}: {e}", c["name"]));
            assert_eq!(anim.game(), game);
            assert_eq!(anim.write(), input, "{set}/{}", c["name"]);
        }
    }
}

fn check_decode(mode: DecodeMode, key: &str, with_ints: bool) {
    for (set, game) in SETS {
        check_decode_set(set, game, mode, key, with_ints);
    }
}

fn check_decode_set(set: &str, game: Game, mode: DecodeMode, key: &str, with_ints: bool) {
    for c in anim_cases(set) {
        let name = c["name"].as_str().unwrap();
        let input = read_in(set, c["files"]["input"].as_str().unwrap());
        let expected = String::from_utf8(read_in(set, c["files"][key].as_str().unwrap())).unwrap();
        let decoded = Anim::parse(&input, game)
            .unwrap()
            .decode(mode)
            .unwrap_or_else(|e| panic!("{set}/{name}: {e}"));
        let got = decoded.to_json(with_ints);
        // Text equality implies every f32 bit pattern, id and flag matches; on a mismatch, show
        // the first differing line.
        if got.trim_end() != expected.trim_end() {
            let line = got
                .lines()
                .zip(expected.lines())
                .position(|(a, b)| a != b)
                .unwrap_or(0);
            panic!(
                "{name} ({key}) differs at line {line}:\n got: {}\nwant: {}",
                got.lines().nth(line).unwrap_or(""),
                expected.lines().nth(line).unwrap_or("")
            );
        }
        // And the values parse back to the same f32s (the JSON is not just similar text).
        let a: Value = serde_json::from_str(&got).unwrap();
        let b: Value = serde_json::from_str(&expected).unwrap();
        assert_eq!(a, b, "{name}");
    }
}

#[test]
fn engine_decode_matches_vectors_exactly() {
    check_decode(DecodeMode::Engine, "engine", true);
}

#[test]
fn precise_decode_matches_vectors_exactly() {
    check_decode(DecodeMode::Precise, "precise", false);
}

#[test]
fn malformed_inputs_give_errors() {
    for (set, game) in SETS {
        let bad: Vec<_> = manifest_of(set)
            .into_iter()
            .filter(|c| c["kind"] == "malformed")
            .collect();
        assert_eq!(bad.len(), 5, "{set}");
        for c in bad {
            let input = read_in(set, c["files"]["input"].as_str().unwrap());
            let result = Anim::parse(&input, game).and_then(|a| a.decode(DecodeMode::Engine));
            let err = result.expect_err(c["name"].as_str().unwrap());
            // Every error names a byte offset.
            assert!(
                err.to_string().contains("0x") || err.to_string().contains("bit"),
                "{err}"
            );
        }
    }
}

#[test]
fn mp2_spec_example_passes_verify() {
    let input = read_in("vectors-echoes", "v2_spec_example.anim");
    let anim = Anim::parse(&input, Game::Mp2).unwrap();
    let errors: Vec<_> = verify::verify(&anim, &input)
        .into_iter()
        .filter(|f| f.severity == verify::Severity::Error)
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
}

#[test]
fn spec_example_passes_verify() {
    let input = read("v2_spec_example.anim");
    let anim = Anim::parse(&input, retro_anim::Game::Mp1).unwrap();
    let findings = verify::verify(&anim, &input);
    let errors: Vec<_> = findings
        .iter()
        .filter(|f| f.severity == verify::Severity::Error)
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
}

#[test]
fn v2_rewrites_keep_every_field() {
    // Set an unused bit of the bitstream and add padding: both survive the rewrite.
    let mut input = read("v2_spec_example.anim");
    // 2 keys × 29 bits use bits 0..25 of word 1; its first (big-endian) byte holds bits 24..31.
    let word1 = input.len() - 4;
    input[word1] |= 0x80; // bit 31, unused
    input.extend_from_slice(&[0xFF; 13]);
    let anim = Anim::parse(&input, retro_anim::Game::Mp1).unwrap();
    assert_eq!(anim.write(), input);
    assert_eq!(anim.trailing().len(), 13);
    // The decode ignores the unused bit, and verify notices it.
    let original = Anim::parse(&read("v2_spec_example.anim"), retro_anim::Game::Mp1).unwrap();
    assert_eq!(
        anim.decode(DecodeMode::Engine).unwrap(),
        original.decode(DecodeMode::Engine).unwrap()
    );
    let findings = verify::verify(&anim, &input);
    assert!(
        findings.iter().any(|f| f.rule == "padding-bits"),
        "{findings:?}"
    );
}
