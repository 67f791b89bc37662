#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! `AnimStats::add_file` over the vectors: loose ANIMs of both games, archives (by content or
//! by name), a broken ANIM inside an archive, and files that are neither.

use retro_anim::detect::{Format, Hints};
use retro_anim::pak::{Compression, FourCC, NewResource, Pak};
use retro_anim::stats::AnimStats;
use retro_anim::{Anim, Game};
use serde_json::Value;
use std::sync::atomic::{AtomicUsize, Ordering};
use test_support::{vector_bytes, vector_files};

fn json(st: &AnimStats) -> Value {
    serde_json::from_str(&st.to_json()).unwrap()
}

/// Adds `bytes` with no hints, returning the outcome and how often progress was called.
fn add(st: &mut AnimStats, bytes: &[u8]) -> (retro_anim::stats::FileOutcome, usize) {
    let calls = AtomicUsize::new(0);
    let out = st.add_file(bytes, &Hints::default(), &|| {
        calls.fetch_add(1, Ordering::Relaxed);
    });
    (out, calls.into_inner())
}

#[test]
fn loose_anims_of_both_games_count_by_version_and_bad_ones_as_unreadable() {
    for (set, game) in [("vectors", Game::Mp1), ("vectors-echoes", Game::Mp2)] {
        let mut st = AnimStats::default();
        let (mut good, mut bad, mut v2) = (0u64, 0u64, 0u64);
        for name in vector_files(set, ".anim") {
            let bytes = vector_bytes(set, &name);
            let (out, calls) = add(&mut st, &bytes);
            assert_eq!((out.format, calls), (Format::Anim, 1), "{set}/{name}");
            match Anim::parse(&bytes, game) {
                Ok(a) => {
                    assert_eq!(out.result, Ok(vec![]), "{set}/{name}");
                    good += 1;
                    v2 += u64::from(a.version() == 2);
                }
                // Its game cannot be told from broken bytes, so only the failure is compared.
                Err(_) => {
                    let e = out.result.unwrap_err();
                    assert!(e.to_string().contains("at byte 0x"), "{set}/{name}: {e}");
                    bad += 1;
                }
            }
        }
        assert!(good > 3 && bad > 0, "{set}: {good} good, {bad} bad");
        let s = json(&st);
        assert_eq!(s["anims"].as_u64(), Some(good), "{set}");
        assert_eq!(s["unreadable"].as_u64(), Some(bad), "{set}");
        assert_eq!(s["by_version"]["2"].as_u64().unwrap_or(0), v2, "{set}");
    }
}

#[test]
fn an_archive_counts_every_anim_in_it() {
    for set in ["vectors-character", "vectors-echoes-character"] {
        let bytes = vector_bytes(set, "characters.pak");
        let game = retro_anim::pak::sniff_game(&bytes).unwrap();
        let pak = Pak::parse(&bytes, game).unwrap();
        let anims = pak
            .resources()
            .iter()
            .filter(|r| r.kind == FourCC::new(b"ANIM"))
            .count();
        let mut st = AnimStats::default();
        let (out, calls) = add(&mut st, &bytes);
        assert_eq!(out.format, Format::Pak, "{set}");
        assert_eq!(out.result, Ok(vec![]), "{set}");
        assert_eq!(calls, anims, "{set}");
        assert!(anims > 0);
        assert_eq!(json(&st)["anims"].as_u64(), Some(anims as u64), "{set}");
    }
}

#[test]
fn a_broken_anim_in_an_archive_is_named_by_id_and_the_rest_counted() {
    let good = vector_bytes("vectors", "v2_spec_example.anim");
    let bad = vector_bytes("vectors", "bad_v0_truncated.anim");
    let res = |id, data| NewResource {
        kind: FourCC::new(b"ANIM"),
        id,
        data,
        compression: Compression::Zlib,
    };
    let pak = Pak::build(Game::Mp1, vec![], &[res(7, &good), res(9, &bad)]).unwrap();
    let mut st = AnimStats::default();
    let (out, calls) = add(&mut st, &pak.write());
    assert_eq!((out.format, calls), (Format::Pak, 2));
    let failures = out.result.unwrap();
    assert_eq!(failures.len(), 1);
    assert_eq!(failures[0].id, 9);
    assert_eq!(Err(failures[0].error.clone()), Anim::parse(&bad, Game::Mp1));
    let s = json(&st);
    assert_eq!(
        (s["anims"].as_u64(), s["unreadable"].as_u64()),
        (Some(1), Some(1))
    );
}

#[test]
fn an_archive_that_does_not_parse_fails_whole_and_counts_nothing() {
    for (set, name) in [
        ("vectors-character", "bad_pak_truncated.pak"),
        ("vectors-character", "bad_pak_huge_count.pak"),
    ] {
        let bytes = vector_bytes(set, name);
        let mut st = AnimStats::default();
        // Named as a PAK, so it is read as one whatever its content.
        let hints = Hints {
            extension: Some("pak"),
            ..Hints::default()
        };
        let out = st.add_file(&bytes, &hints, &|| {});
        assert_eq!(out.format, Format::Pak, "{name}");
        let e = out.result.unwrap_err();
        assert!(e.to_string().contains("at byte 0x"), "{name}: {e}");
        assert_eq!(json(&st)["anims"].as_u64(), Some(0), "{name}");
    }
}

#[test]
fn a_broken_resource_that_is_no_anim_does_not_concern_the_count() {
    // Its table reads; the broken block is a STRG.
    let bytes = vector_bytes("vectors-echoes-character", "bad_pak_lzo_truncated.pak");
    let mut st = AnimStats::default();
    let (out, calls) = add(&mut st, &bytes);
    assert_eq!(
        (out.format, out.result, calls),
        (Format::Pak, Ok(vec![]), 0)
    );
    let s = json(&st);
    assert_eq!(
        (s["anims"].as_u64(), s["unreadable"].as_u64()),
        (Some(0), Some(0))
    );
}

#[test]
fn a_file_that_is_neither_is_an_unreadable_anim_naming_what_it_is() {
    let cinf = vector_bytes("vectors", "cinf_named.cinf");
    let mut st = AnimStats::default();
    let (out, _) = add(&mut st, &cinf);
    assert_eq!(out.format, Format::Anim);
    let e = out.result.unwrap_err();
    assert!(e.to_string().contains("CINF"), "{e}");
    assert_eq!(json(&st)["unreadable"].as_u64(), Some(1));
}
