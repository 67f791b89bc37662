//! Properties over random inputs: the bit layer round-trips, and no input makes the parser,
//! decoder or verifier panic.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use proptest::prelude::*;
use retro_anim::bits::{sign_extend, BitReader, BitWriter};
use retro_anim::cinf::Cinf;
use retro_anim::{encode, pose, sample, verify, Anim, DecodeMode};
use std::path::PathBuf;

fn vectors() -> Vec<Vec<u8>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/vectors");
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "anim") {
            out.push(std::fs::read(p).unwrap());
        }
    }
    out.sort();
    assert!(out.len() >= 17);
    out
}

/// Everything a user can do with bytes: parse, write, decode both ways, verify.
fn exercise(bytes: &[u8]) {
    if let Ok(a) = Anim::parse(bytes, retro_anim::Game::Mp1) {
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

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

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

    #[test]
    fn random_bytes_never_panic(mut bytes in prop::collection::vec(any::<u8>(), 0..400), version in prop::sample::select(vec![0u32, 2, 1])) {
        if bytes.len() >= 4 {
            bytes[..4].copy_from_slice(&version.to_be_bytes());
        }
        exercise(&bytes);
    }

    #[test]
    fn mutated_vectors_never_panic(which in 0usize..64, flips in prop::collection::vec((any::<usize>(), 0u8..8), 1..6), cut in any::<usize>()) {
        let all = vectors();
        let mut bytes = all[which % all.len()].clone();
        for (at, bit) in flips {
            if !bytes.is_empty() {
                let i = at % bytes.len();
                bytes[i] ^= 1 << bit;
            }
        }
        exercise(&bytes);
        let cut = cut % (bytes.len() + 1);
        exercise(&bytes[..cut]);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Mutated files that still decode can be posed on a skeleton and re-encoded without a
    /// panic (the encoder may refuse them, with an error).
    #[test]
    fn mutated_vectors_pose_and_encode(which in 0usize..64, flips in prop::collection::vec((any::<usize>(), 0u8..8), 1..4)) {
        let all = vectors();
        let mut bytes = all[which % all.len()].clone();
        for (at, bit) in flips {
            if !bytes.is_empty() {
                let i = at % bytes.len();
                bytes[i] ^= 1 << bit;
            }
        }
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/vectors");
        let cinf = Cinf::parse(&std::fs::read(dir.join("cinf_named.cinf")).unwrap(), retro_anim::Game::Mp1).unwrap();
        if let Ok(d) = Anim::parse(&bytes, retro_anim::Game::Mp1).and_then(|a| a.decode(DecodeMode::Engine)) {
            for mode in [pose::PoseMode::Engine, pose::PoseMode::Baked] {
                let _ = pose::pose(&d, &cinf, d.duration * 0.5, mode, sample::Interpolation::Engine);
            }
            let _ = pose::root_motion(&d, 0.0, d.duration, sample::Interpolation::Engine);
            let _ = encode::encode_v2(&d, &encode::EncodeOptions::default(), Some(&cinf));
            let _ = encode::encode_v0(&d, None);
        }
    }
}

#[test]
fn every_truncation_of_every_vector_is_an_error_or_exact() {
    for v in vectors() {
        for n in 0..v.len() {
            exercise(&v[..n]);
        }
    }
}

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
