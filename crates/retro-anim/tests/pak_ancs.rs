#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! The character test vectors (`tests-data/vectors-character`) for PAK and ANCS: exact JSON,
//! byte-exact rewrites, malformed files, truncations, absurd counts, the writer, and random
//! inputs.

use proptest::prelude::*;
use retro_anim::ancs::{Ancs, ExtractedCharacter};
use retro_anim::pak::{self, Compression, FourCC, NamedResource, NewResource, Pak};
use retro_anim::{Anim, Error};
use serde::Serialize;
use serde_json::Value;
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/vectors-character")
}

fn read(name: &str) -> Vec<u8> {
    std::fs::read(dir().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn text(name: &str) -> String {
    String::from_utf8(read(name)).unwrap()
}

fn cases() -> Vec<Value> {
    let m: Value = serde_json::from_str(&text("manifest.json")).unwrap();
    m["cases"].as_array().unwrap().clone()
}

fn cases_of(kind: &str) -> Vec<Value> {
    cases()
        .into_iter()
        .filter(|c| c["kind"].as_str() == Some(kind))
        .collect()
}

fn input(c: &Value) -> Vec<u8> {
    read(c["files"]["input"].as_str().unwrap())
}

/// Fails with the first differing line, which is far easier to read than two whole documents.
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

/// The loose vector file whose bytes equal `data`, among files with extension `ext`.
fn loose_file(data: &[u8], ext: &str) -> Option<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(&format!(".{ext}")) && !n.starts_with("bad_"))
        .collect();
    names.sort();
    names.into_iter().find(|n| read(n) == data)
}

/// What `NAME.pak.json` adds to the listing: the extract index and the vector set's file mapping.
#[derive(Serialize)]
struct VectorMembers {
    characters: Vec<ExtractedCharacter>,
    anims: Vec<AnimFile>,
    files: Vec<LooseFile>,
}

#[derive(Serialize)]
struct AnimFile {
    id: u32,
    format_version: u32,
    duration: f32,
    file: String,
}

#[derive(Serialize)]
struct LooseFile {
    id: u32,
    #[serde(rename = "type")]
    kind: String,
    file: String,
}

/// The whole `NAME.pak.json`: the PAK listing plus what the extract index and the vector set's
/// file mapping add.
fn full_pak_json(p: &Pak) -> String {
    let mut members = VectorMembers {
        characters: Vec::new(),
        anims: Vec::new(),
        files: Vec::new(),
    };
    for (i, e) in p.resources().iter().enumerate() {
        let data = p.resource_data(i).unwrap();
        let kind = e.kind.as_str().to_string();
        if e.kind == FourCC::new(b"ANCS") {
            members.characters = Ancs::parse(&data, retro_anim::Game::Mp1)
                .unwrap()
                .extract_characters();
        }
        let file = loose_file(&data, &kind.to_ascii_lowercase());
        if e.kind == FourCC::new(b"ANIM") {
            let a = Anim::parse(&data, retro_anim::Game::Mp1).unwrap();
            let duration = match &a {
                Anim::V0(v) => v.duration.seconds,
                Anim::V2(v) => v.duration,
            };
            members.anims.push(AnimFile {
                id: e.id,
                format_version: a.version(),
                duration,
                file: file.clone().unwrap(),
            });
        }
        if let Some(file) = file {
            members.files.push(LooseFile {
                id: e.id,
                kind,
                file,
            });
        }
    }
    p.to_listing_json_with(&members).unwrap()
}

#[test]
fn pak_vectors_rewrite_and_list_exactly() {
    let cases = cases_of("pak");
    assert_eq!(cases.len(), 2);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let bytes = input(&c);
        let p = Pak::parse(&bytes, retro_anim::Game::Mp1).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(p.write(), bytes, "{name}: byte-exact rewrite");
        assert!(p.validate().is_empty(), "{name}: {:?}", p.validate());
        let want = text(c["files"]["expected"].as_str().unwrap());
        assert_same_text(&full_pak_json(&p), &want, name);
        // The listing alone is the same document without the last three members.
        let listing = p.to_listing_json().unwrap();
        let cut = want.find(",\n \"characters\"").unwrap();
        assert_eq!(listing, format!("{}\n}}\n", &want[..cut]), "{name}");
    }
}

#[test]
fn ancs_vectors_rewrite_and_match_json_exactly() {
    let cases = cases_of("ancs");
    assert_eq!(cases.len(), 2);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let bytes = input(&c);
        let a =
            Ancs::parse(&bytes, retro_anim::Game::Mp1).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(a.write(), bytes, "{name}: byte-exact rewrite");
        let want = text(c["files"]["expected"].as_str().unwrap());
        assert_same_text(&a.to_json(), &want, name);
    }
}

#[test]
fn the_ancs_in_the_pak_is_the_loose_one_and_its_index_names_every_anim() {
    let p = Pak::parse(&read("characters.pak"), retro_anim::Game::Mp1).unwrap();
    let i = p.find_name("ancs_testcharacters").unwrap();
    let idx = p.find(i.kind, i.id).unwrap();
    let data = p.resource_data(idx).unwrap();
    assert_eq!(&*data, &read("characters.ancs")[..]);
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
    let cases: Vec<Value> = cases_of("malformed")
        .into_iter()
        .filter(|c| matches!(c["format"].as_str(), Some("pak" | "ancs")))
        .collect();
    assert_eq!(cases.len(), 4);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let expect: Value =
            serde_json::from_str(&text(c["files"]["expect"].as_str().unwrap())).unwrap();
        assert_eq!(expect["outcome"], "error");
        let bytes = input(&c);
        let err = match c["format"].as_str() {
            Some("pak") => Pak::parse(&bytes, retro_anim::Game::Mp1).err(),
            _ => Ancs::parse(&bytes, retro_anim::Game::Mp1).err(),
        };
        let err = err.unwrap_or_else(|| panic!("{name} parsed"));
        if c["severity"] == "absurd-count" {
            assert!(matches!(err, Error::CountTooLarge { .. }), "{name}: {err}");
        }
    }
}

#[test]
fn bad_ancs_errors_name_the_right_place() {
    let e = Ancs::parse(&read("bad_ancs_meta_kind.ancs"), retro_anim::Game::Mp1).unwrap_err();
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
    let e = Pak::parse(&read("bad_pak_huge_count.pak"), retro_anim::Game::Mp1).unwrap_err();
    assert!(
        matches!(
            e,
            Error::CountTooLarge {
                field: "resource count",
                offset: 0x2B,
                count: 0x0FFF_FFFF,
                ..
            }
        ),
        "{e}"
    );
    let e = Pak::parse(&read("bad_pak_truncated.pak"), retro_anim::Game::Mp1).unwrap_err();
    assert!(
        matches!(
            e,
            Error::BadValue {
                field: "resource offset",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn every_truncation_errors_or_parses_a_prefix() {
    for c in cases_of("pak") {
        let bytes = input(&c);
        for n in 0..bytes.len() {
            assert!(
                Pak::parse(&bytes[..n], retro_anim::Game::Mp1).is_err(),
                "{} len {n}",
                c["name"]
            );
        }
    }
    for c in cases_of("ancs") {
        let bytes = input(&c);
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

fn with_u32(bytes: &[u8], at: usize, v: u32) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[at..at + 4].copy_from_slice(&v.to_be_bytes());
    b
}

#[test]
fn counts_of_all_ones_fail_without_allocating() {
    let pak = read("characters.pak");
    for (at, field) in [(8, "name count"), (0x2B, "resource count")] {
        let e = Pak::parse(&with_u32(&pak, at, u32::MAX), retro_anim::Game::Mp1).unwrap_err();
        assert!(
            matches!(e, Error::CountTooLarge { field: f, offset, count: 0xFFFF_FFFF, .. } if f == field && offset == at),
            "{e}"
        );
    }
    // A name length of 0xFFFFFFFF.
    assert!(Pak::parse(&with_u32(&pak, 0x14, u32::MAX), retro_anim::Game::Mp1).is_err());
    // A compressed block claiming 4 GiB of data.
    let p = Pak::parse(&pak, retro_anim::Game::Mp1).unwrap();
    let off = p.resources()[0].offset as usize;
    let bad = Pak::parse(&with_u32(&pak, off, u32::MAX), retro_anim::Game::Mp1).unwrap();
    assert!(matches!(
        bad.resource_data(0),
        Err(Error::BadValue {
            field: "decompressed size",
            ..
        })
    ));
    let ancs = read("ancs_spec_minimal.ancs");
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

fn sample_resources(big: &[u8]) -> Vec<NewResource<'_>> {
    vec![
        NewResource {
            kind: FourCC::new(b"ANCS"),
            id: 1,
            data: big,
            compression: Compression::Zlib,
        },
        NewResource {
            kind: FourCC::new(b"CINF"),
            id: 2,
            data: b"stored bytes",
            compression: Compression::Stored,
        },
        NewResource {
            kind: FourCC::new(b"ANIM"),
            id: 3,
            data: &big[..100],
            compression: Compression::Zlib,
        },
        NewResource {
            kind: FourCC::new(b"CMDL"),
            id: 4,
            data: big,
            compression: Compression::Auto,
        },
        NewResource {
            kind: FourCC::new(b"STRG"),
            id: 2,
            data: &[],
            compression: Compression::Stored,
        },
    ]
}

#[test]
fn built_paks_follow_the_checklist_and_parse_back() {
    let big: Vec<u8> = (0..3000u32).map(|i| (i * i % 251) as u8).collect();
    let names = vec![NamedResource {
        kind: FourCC::new(b"ANCS"),
        id: 1,
        name: b"ANCS_Built".to_vec(),
    }];
    let res = sample_resources(&big);
    let p = Pak::build(retro_anim::Game::Mp1, names, &res).unwrap();
    let bytes = p.write();
    assert_eq!(&bytes[..8], &[0, 3, 0, 5, 0, 0, 0, 0]);
    assert_eq!(bytes.len() % 32, 0);
    let back = Pak::parse(&bytes, retro_anim::Game::Mp1).unwrap();
    assert_eq!(back, p);
    assert_eq!(back.write(), bytes);
    assert!(back.validate().is_empty(), "{:?}", back.validate());
    // Header gap zero-filled, blocks in order and contiguous.
    let first = back.resources()[0].offset as usize;
    assert!(bytes[back.table_end()..first].iter().all(|&b| b == 0));
    let mut pos = first;
    for (i, (e, r)) in back.resources().iter().zip(&res).enumerate() {
        assert_eq!(e.offset as usize, pos);
        assert_eq!(e.offset % 32, 0);
        assert_eq!(e.size % 32, 0);
        pos += e.size as usize;
        let data = back.resource_data(i).unwrap();
        if e.is_compressed() {
            assert_eq!(&*data, r.data);
            assert_eq!(&bytes[e.offset as usize + 4..][..2], &[0x78, 0xDA]);
        } else {
            assert_eq!(&data[..r.data.len()], r.data);
            assert!(data[r.data.len()..].iter().all(|&b| b == 0xFF));
        }
    }
    assert_eq!(pos, bytes.len());
    assert_eq!(
        back.resources()
            .iter()
            .map(|e| e.compressed_flag)
            .collect::<Vec<_>>(),
        [1, 0, 1, 1, 0]
    );
    assert_eq!(back.find_name("ancs_built").map(|n| n.id), Some(1));
}

#[test]
fn replace_then_get_returns_the_new_bytes() {
    let original = read("characters.pak");
    let p = Pak::parse(&original, retro_anim::Game::Mp1).unwrap();
    let before: Vec<Vec<u8>> = (0..p.resources().len())
        .map(|i| p.resource_data(i).unwrap().into_owned())
        .collect();
    let new_anim: Vec<u8> = (0..999u32).map(|i| (i % 13) as u8).collect();
    let exact64 = [0x5Au8; 64];
    let cases: [(usize, &[u8], Compression); 4] = [
        (8, &new_anim, Compression::Zlib),
        (1, &exact64, Compression::Stored),
        (0, b"tiny", Compression::Stored),
        (10, &new_anim, Compression::Auto),
    ];
    for (index, data, compression) in cases {
        let q = p.with_replaced(index, data, compression).unwrap();
        let bytes = q.write();
        let q2 = Pak::parse(&bytes, retro_anim::Game::Mp1).unwrap();
        assert_eq!(q2, q);
        assert!(q2.validate().is_empty(), "{:?}", q2.validate());
        let got = q2.resource_data(index).unwrap();
        match compression {
            Compression::Stored => {
                assert_eq!(&got[..data.len()], data);
                assert!(got[data.len()..].iter().all(|&b| b == 0xFF));
                assert_eq!(got.len(), data.len().div_ceil(32) * 32);
            }
            _ => assert_eq!(&*got, data),
        }
        for (i, b) in before.iter().enumerate() {
            if i != index {
                assert_eq!(&*q2.resource_data(i).unwrap(), &b[..], "resource {i}");
                // Untouched entries keep their stored block bytes and flags.
                assert_eq!(q2.block(i).unwrap(), p.block(i).unwrap());
                assert_eq!(
                    q2.resources()[i].compressed_flag,
                    p.resources()[i].compressed_flag
                );
            }
        }
        assert_eq!(q2.names(), p.names());
    }
    // Putting back the original stored block of a stored entry restores the original file.
    let stored = 1;
    let q = p
        .with_replaced(stored, b"x", Compression::Stored)
        .unwrap()
        .with_replaced(stored, &before[stored], Compression::Stored)
        .unwrap();
    assert_eq!(q.write(), original);
    // Out-of-range index and forbidden compression.
    assert!(p.with_replaced(99, b"x", Compression::Stored).is_err());
}

#[test]
fn forbidden_compression_is_refused() {
    let res = [NewResource {
        kind: FourCC::new(b"MREA"),
        id: 1,
        data: b"area",
        compression: Compression::Zlib,
    }];
    assert!(Pak::build(retro_anim::Game::Mp1, vec![], &res).is_err());
    assert!(pak::compressed_by_default(FourCC::new(b"PART"), 0x400));
    assert!(!pak::compressed_by_default(FourCC::new(b"PART"), 0x3FF));
}

/// Everything a user can do with parsed bytes, none of which may panic.
fn exercise_pak(bytes: &[u8]) {
    if let Ok(p) = Pak::parse(bytes, retro_anim::Game::Mp1) {
        assert_eq!(p.write(), bytes);
        for i in 0..p.resources().len() {
            if let Ok(d) = p.resource_data(i) {
                let _ = Ancs::parse(&d, retro_anim::Game::Mp1);
            }
        }
        let _ = p.validate();
        let _ = p.to_listing_json();
    }
}

fn exercise_ancs(bytes: &[u8]) {
    if let Ok(a) = Ancs::parse(bytes, retro_anim::Game::Mp1) {
        assert_eq!(a.write(), bytes);
        let _ = a.to_json();
        let _ = a.extract_index_json();
    }
}

fn vector_inputs(ext: &str) -> Vec<Vec<u8>> {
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
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
        exercise_pak(&bytes);
        exercise_ancs(&bytes);
        // With a valid PAK header, the tables get read further.
        let mut b = vec![0, 3, 0, 5, 0, 0, 0, 0];
        b.extend_from_slice(&bytes);
        exercise_pak(&b);
    }

    #[test]
    fn bit_flipped_paks_never_panic(
        which in 0usize..8,
        flips in prop::collection::vec((any::<prop::sample::Index>(), 0u8..8), 1..6),
    ) {
        let inputs = vector_inputs(".pak");
        let mut bytes = inputs[which % inputs.len()].clone();
        for (i, bit) in flips {
            let at = i.index(bytes.len());
            bytes[at] ^= 1 << bit;
        }
        exercise_pak(&bytes);
    }

    #[test]
    fn bit_flipped_ancs_never_panic(
        which in 0usize..8,
        flips in prop::collection::vec((any::<prop::sample::Index>(), 0u8..8), 1..6),
        cut in any::<prop::sample::Index>(),
    ) {
        let inputs = vector_inputs(".ancs");
        let mut bytes = inputs[which % inputs.len()].clone();
        for (i, bit) in flips {
            let at = i.index(bytes.len());
            bytes[at] ^= 1 << bit;
        }
        exercise_ancs(&bytes);
        exercise_ancs(&bytes[..cut.index(bytes.len() + 1)]);
    }
}
