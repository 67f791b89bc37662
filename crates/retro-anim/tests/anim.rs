#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! ANIM of both games (`tests-data/vectors`, `tests-data/vectors-echoes`): exact decodes in
//! both modes, byte-exact rewrites, malformed inputs, verify; the bit layer the version 2
//! bitstream is read with; random, mutated and truncated inputs that must not panic.

use proptest::prelude::*;
use retro_anim::bits::{sign_extend, BitReader, BitWriter};
use retro_anim::cinf::Cinf;
use retro_anim::{encode, pose, sample, verify, Anim, DecodeMode, Game};
use serde_json::Value;
use test_support::{flip_bits, manifest_cases, vector_bytes};

/// The vector sets and the game each holds.
const SETS: [(&str, Game); 2] = [("vectors", Game::Mp1), ("vectors-echoes", Game::Mp2)];

fn anim_cases(set: &str) -> Vec<Value> {
    manifest_cases(set)
        .into_iter()
        .filter(|c| !matches!(c["kind"].as_str(), Some("malformed") | Some("cinf")))
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Vectors of both games

#[test]
fn every_well_formed_anim_rewrites_byte_exact() {
    for (set, game) in SETS {
        let cases = anim_cases(set);
        assert!(cases.len() >= 8, "{set}");
        for c in cases {
            let input = vector_bytes(set, c["files"]["input"].as_str().unwrap());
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
        let input = vector_bytes(set, c["files"]["input"].as_str().unwrap());
        let expected =
            String::from_utf8(vector_bytes(set, c["files"][key].as_str().unwrap())).unwrap();
        let decoded = Anim::parse(&input, game)
            .unwrap()
            .decode(mode)
            .unwrap_or_else(|e| panic!("{set}/{name}: {e}"));
        let got = decoded.to_json(with_ints);
        let mut streamed = Vec::new();
        decoded.write_json(&mut streamed, with_ints).unwrap();
        assert_eq!(
            streamed,
            got.as_bytes(),
            "{set}/{name}: write_json ≠ to_json"
        );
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

/// A large document is written in pieces as it is rendered: the pieces must join to the
/// whole text, and a writer's error must come back.
#[test]
fn a_large_decode_streams_to_the_same_text() {
    let (set, game) = SETS[0];
    let c = anim_cases(set)
        .into_iter()
        .max_by_key(|c| vector_bytes(set, c["files"]["input"].as_str().unwrap()).len())
        .unwrap();
    let input = vector_bytes(set, c["files"]["input"].as_str().unwrap());
    let mut big = Anim::parse(&input, game)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let one = big.channels.clone();
    while big.to_json(true).len() < 200_000 {
        big.channels.extend(one.iter().cloned());
    }
    let text = big.to_json(true);
    let mut pieces = Pieces::default();
    big.write_json(&mut pieces, true).unwrap();
    assert!(pieces.writes > 3, "{} writes", pieces.writes);
    assert_eq!(pieces.bytes, text.as_bytes());

    struct Full;
    impl std::io::Write for Full {
        fn write(&mut self, _: &[u8]) -> std::io::Result<usize> {
            Err(std::io::Error::new(std::io::ErrorKind::StorageFull, "full"))
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let e = big.write_json(Full, true).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::StorageFull);
}

/// A writer that records how many writes it was given.
#[derive(Default)]
struct Pieces {
    bytes: Vec<u8>,
    writes: usize,
}

impl std::io::Write for Pieces {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writes += 1;
        self.bytes.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

#[test]
fn malformed_inputs_give_errors() {
    for (set, game) in SETS {
        let bad: Vec<_> = manifest_cases(set)
            .into_iter()
            .filter(|c| c["kind"] == "malformed")
            .collect();
        assert_eq!(bad.len(), 5, "{set}");
        for c in bad {
            let input = vector_bytes(set, c["files"]["input"].as_str().unwrap());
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

// ---------------------------------------------------------------------------------------------
// The bit layer the version 2 bitstream is read with

#[test]
fn widths_zero_and_thirty_two() {
    let mut w = BitWriter::new();
    w.write_bits(0, 123);
    w.write_bits(32, 0x8000_0001);
    w.write_bits(0, 5);
    w.write_signed(32, i32::MIN);
    let words = w.finish();
    assert_eq!(words, vec![0x8000_0001, 0x8000_0000]);
    let mut r = BitReader::new(&words);
    assert_eq!(r.read_bits(0), Some(0));
    assert_eq!(r.read_signed(32), Some(-0x7FFF_FFFF));
    assert_eq!(r.read_signed(0), Some(0));
    assert_eq!(r.read_signed(32), Some(i32::MIN));
    assert_eq!(r.read_bits(1), None);
    assert_eq!(r.read_bits(0), Some(0));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(512), ..ProptestConfig::default() })]

    #[test]
    fn bits_round_trip(fields in prop::collection::vec((0u32..=32, any::<u32>()), 0..200)) {
        let mut w = BitWriter::new();
        for &(n, v) in &fields {
            w.write_bits(n, v);
        }
        let total: u64 = fields.iter().map(|&(n, _)| u64::from(n)).sum();
        prop_assert_eq!(w.bit_len(), total);
        let words = w.finish();
        prop_assert_eq!(words.len() as u64, total.div_ceil(32));
        let mut r = BitReader::new(&words);
        for &(n, v) in &fields {
            let mask = if n == 32 { u32::MAX } else { (1u32 << n) - 1 };
            prop_assert_eq!(r.read_bits(n), Some(v & mask));
        }
        prop_assert!(r.bits_left() < 32);
    }

    #[test]
    fn signed_bits_round_trip(fields in prop::collection::vec((1u32..=32, any::<i32>()), 0..100)) {
        let mut w = BitWriter::new();
        let fields: Vec<(u32, i32)> = fields.into_iter().map(|(n, v)| (n, sign_extend(v as u32, n))).collect();
        for &(n, v) in &fields {
            w.write_signed(n, v);
        }
        let words = w.finish();
        let mut r = BitReader::new(&words);
        for &(n, v) in &fields {
            prop_assert_eq!(r.read_signed(n), Some(v));
        }
    }
}

/// MP1 only: the spec example, an edited rewrite, and random, damaged and truncated inputs.
mod mp1 {
    use super::*;

    #[test]
    fn spec_example_passes_verify() {
        let input = vector_bytes("vectors", "v2_spec_example.anim");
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
        let mut input = vector_bytes("vectors", "v2_spec_example.anim");
        // 2 keys × 29 bits use bits 0..25 of word 1; its first (big-endian) byte holds bits
        // 24..31.
        let word1 = input.len() - 4;
        input[word1] |= 0x80; // bit 31, unused
        input.extend_from_slice(&[0xFF; 13]);
        let anim = Anim::parse(&input, retro_anim::Game::Mp1).unwrap();
        assert_eq!(anim.write(), input);
        assert_eq!(anim.trailing().len(), 13);
        // The decode ignores the unused bit, and verify notices it.
        let original = Anim::parse(
            &vector_bytes("vectors", "v2_spec_example.anim"),
            retro_anim::Game::Mp1,
        )
        .unwrap();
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

    // Random and damaged inputs

    /// Every ANIM vector of both games, with its game.
    fn vectors() -> Vec<(Vec<u8>, Game)> {
        let mut out = Vec::new();
        for (set, game) in SETS {
            let mut files = test_support::vector_files_bytes(set, ".anim");
            files.sort();
            out.extend(files.into_iter().map(|b| (b, game)));
        }
        assert!(out.len() >= 17 + 13, "{}", out.len());
        out
    }

    /// Damages a vector: `flips` = (byte, bit) pairs.
    fn mutate(which: usize, flips: &[(usize, u8)]) -> (Vec<u8>, Game) {
        let all = vectors();
        let (mut bytes, game) = all[which % all.len()].clone();
        flip_bits(&mut bytes, flips);
        (bytes, game)
    }

    /// Everything a user can do with bytes: parse (as either game), write, decode both ways,
    /// verify, sample.
    fn exercise(bytes: &[u8]) {
        exercise_as(bytes, Game::Mp1);
        exercise_as(bytes, Game::Mp2);
    }

    fn exercise_as(bytes: &[u8], game: Game) {
        if let Ok(a) = Anim::parse(bytes, game) {
            assert_eq!(a.write(), bytes, "parse then write must be exact");
            let _ = a.decode(DecodeMode::Precise);
            let _ = verify::verify(&a, bytes);
            if let Ok(d) = a.decode(DecodeMode::Engine) {
                // Sampling any decoded file at odd times must not panic either.
                for t in [
                    -1.0,
                    0.0,
                    0.013,
                    d.duration,
                    d.duration * 2.0,
                    f32::NAN,
                    1e30,
                ] {
                    let _ = sample::sample(&d, t, sample::Interpolation::Engine);
                    let _ = sample::sample(&d, t, sample::Interpolation::Smooth);
                }
            }
        }
    }

    #[test]
    fn every_truncation_of_every_vector_is_an_error_or_exact() {
        for (v, _) in vectors() {
            for n in 0..v.len() {
                exercise(&v[..n]);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(512), ..ProptestConfig::default() })]

        #[test]
        fn random_bytes_never_panic(mut bytes in prop::collection::vec(any::<u8>(), 0..400), version in prop::sample::select(vec![0u32, 2, 1])) {
            if bytes.len() >= 4 {
                bytes[..4].copy_from_slice(&version.to_be_bytes());
            }
            exercise(&bytes);
        }

        #[test]
        fn mutated_vectors_never_panic(which in 0usize..64, flips in prop::collection::vec((any::<usize>(), 0u8..8), 1..6), cut in any::<usize>()) {
            let (bytes, _) = mutate(which, &flips);
            exercise(&bytes);
            let cut = cut % (bytes.len() + 1);
            exercise(&bytes[..cut]);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(64), ..ProptestConfig::default() })]

        /// Mutated files that still decode can be posed on a skeleton and re-encoded without a
        /// panic (the encoder may refuse them, with an error).
        #[test]
        fn mutated_vectors_pose_and_encode(which in 0usize..64, flips in prop::collection::vec((any::<usize>(), 0u8..8), 1..4)) {
            let (bytes, game) = mutate(which, &flips);
            let cinf = match game {
                Game::Mp1 => Cinf::parse(&vector_bytes("vectors", "cinf_named.cinf"), game),
                Game::Mp2 => Cinf::parse(&vector_bytes("vectors-echoes", "v2_scale.cinf"), game),
            }
            .unwrap();
            if let Ok(d) = Anim::parse(&bytes, game).and_then(|a| a.decode(DecodeMode::Engine)) {
                for mode in [pose::PoseMode::Engine, pose::PoseMode::Baked] {
                    let _ = pose::pose(&d, &cinf, d.duration * 0.5, mode, sample::Interpolation::Engine);
                }
                let _ = pose::root_motion(&d, 0.0, d.duration, sample::Interpolation::Engine);
                let _ = encode::encode_v2(&d, &encode::EncodeOptions::default(), Some(&cinf));
                let _ = encode::encode_v0(&d, None);
            }
        }
    }
}

/// MP2 only.
mod mp2 {
    use super::*;

    #[test]
    fn mp2_spec_example_passes_verify() {
        let input = vector_bytes("vectors-echoes", "v2_spec_example.anim");
        let anim = Anim::parse(&input, Game::Mp2).unwrap();
        let errors: Vec<_> = verify::verify(&anim, &input)
            .into_iter()
            .filter(|f| f.severity == verify::Severity::Error)
            .collect();
        assert!(errors.is_empty(), "{errors:?}");
    }
}
