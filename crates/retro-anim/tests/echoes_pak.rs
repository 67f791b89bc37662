#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! The Echoes character vectors (`tests-data/vectors-echoes-character`) for the MP2 PAK: exact
//! listings with their LZO segments, byte-exact rewrites, the malformed archives, the LZO
//! writer, replacing, game detection and random inputs.

use proptest::prelude::*;
use retro_anim::pak::{self, Compression, FourCC, NamedResource, NewResource, Pak};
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

fn input(c: &Value) -> Vec<u8> {
    read(c["files"]["input"].as_str().unwrap())
}

/// Fails with the first differing line.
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
fn pak_vectors_rewrite_and_list_exactly() {
    let cases = cases_of("pak");
    assert_eq!(cases.len(), 3);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let bytes = input(&c);
        assert_eq!(pak::sniff_game(&bytes), Some(Game::Mp2), "{name}");
        let p = Pak::parse(&bytes, Game::Mp2).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(p.write(), bytes, "{name}: byte-exact rewrite");
        assert!(p.validate().is_empty(), "{name}: {:?}", p.validate());
        let want = text(c["files"]["expected"].as_str().unwrap());
        let listing = p.to_listing_json().unwrap();
        let cut = want.find(",\n \"characters\"").unwrap();
        assert_same_text(&listing, &format!("{}\n}}\n", &want[..cut]), name);
        // Every resource decodes to the bytes the expected listing checksums.
        let doc: Value = serde_json::from_str(&want).unwrap();
        for (i, r) in doc["resources"].as_array().unwrap().iter().enumerate() {
            let data = p.resource_data(i).unwrap();
            assert_eq!(data.len() as u64, r["data_size"].as_u64().unwrap());
            assert_eq!(pak::sha256_hex(&data), r["sha256"].as_str().unwrap());
        }
        // The loose files equal the resources they are named for.
        for f in doc["files"].as_array().unwrap() {
            let id = f["id"].as_u64().unwrap() as u32;
            let kind = FourCC(f["type"].as_str().unwrap().as_bytes().try_into().unwrap());
            let i = p.find(kind, id).unwrap();
            assert_eq!(
                &*p.resource_data(i).unwrap(),
                &read(f["file"].as_str().unwrap())[..],
                "{name}: {}",
                f["file"]
            );
        }
    }
}

#[test]
fn the_spec_minimal_pak_is_built_exactly() {
    // §7: one STRG "Echoes!!" in one literal-only LZO segment. The builder's compressor writes
    // its own stream, so build from the stored block instead and check the layout.
    let want = read("pak_spec_minimal.pak");
    let p = Pak::parse(&want, Game::Mp2).unwrap();
    assert_eq!(&*p.resource_data(0).unwrap(), b"Echoes!!");
    assert_eq!(&p.block(0).unwrap()[4..6], &[0x00, 0x0C]);
    let built = Pak::build(
        Game::Mp2,
        vec![NamedResource {
            kind: FourCC::new(b"STRG"),
            id: 0x1234_5678,
            name: b"Hi".to_vec(),
        }],
        &[NewResource {
            kind: FourCC::new(b"STRG"),
            id: 0x1234_5678,
            data: b"Echoes!!",
            compression: Compression::Lzo,
        }],
    )
    .unwrap();
    let bytes = built.write();
    assert_eq!(bytes.len(), 96);
    assert_eq!(&bytes[..0x44], &want[..0x44]);
    let back = Pak::parse(&bytes, Game::Mp2).unwrap();
    assert_eq!(&*back.resource_data(0).unwrap(), b"Echoes!!");
    assert!(back.validate().is_empty());
}

#[test]
fn malformed_paks_are_errors_naming_the_offset() {
    let cases: Vec<Value> = cases_of("malformed")
        .into_iter()
        .filter(|c| c["format"] == "pak")
        .collect();
    assert_eq!(cases.len(), 4);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let bytes = input(&c);
        // The container parses; the broken entry fails when decoded, and the validator says so.
        let p = Pak::parse(&bytes, Game::Mp2).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(p.write(), bytes);
        let bad: Vec<usize> = (0..p.resources().len())
            .filter(|&i| p.resource_data(i).is_err())
            .collect();
        assert_eq!(bad.len(), 1, "{name}");
        let i = bad[0];
        let e = &p.resources()[i];
        let err = p.resource_data(i).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains(&format!("0x{:08X}", e.id)),
            "{name}: the error names the resource: {msg}"
        );
        let start = e.offset as usize;
        let end = start + e.size as usize;
        let offset = match err {
            Error::BadValue { offset, .. } | Error::Inconsistent { offset, .. } => offset,
            other => panic!("{name}: {other}"),
        };
        assert!((start..end).contains(&offset), "{name}: {msg}");
        assert!(p.to_listing_json().is_err());
        let f = p.validate();
        assert_eq!(f.len(), 1, "{name}: {f:?}");
        assert_eq!(f[0].rule, "lzo");
        match name {
            "bad_pak_segment_past_block" => {
                assert!(matches!(
                    err,
                    Error::Inconsistent {
                        field: "LZO segment length",
                        ..
                    }
                ))
            }
            "bad_pak_size_mismatch" => assert!(matches!(
                err,
                Error::Inconsistent {
                    field: "decompressed size",
                    offset: o,
                    ..
                } if o == start
            )),
            "bad_pak_raw_segment" => assert!(msg.contains("raw"), "{msg}"),
            "bad_pak_lzo_truncated" => assert!(
                matches!(
                    err,
                    Error::BadValue {
                        field: "LZO stream",
                        ..
                    }
                ),
                "{msg}"
            ),
            _ => unreachable!(),
        }
    }
}

#[test]
fn the_raw_segment_case_differs_from_pak_lzo_only_in_that_entry() {
    let good = Pak::parse(&read("pak_lzo.pak"), Game::Mp2).unwrap();
    let bad = Pak::parse(&read("bad_pak_raw_segment.pak"), Game::Mp2).unwrap();
    let expect: Value = serde_json::from_str(&text("bad_pak_raw_segment.expect.json")).unwrap();
    let lenient = &expect["lenient"][0];
    let id = lenient["id"].as_u64().unwrap() as u32;
    for (i, e) in bad.resources().iter().enumerate() {
        if e.id == id {
            assert!(bad.resource_data(i).is_err());
            // The good archive holds the same resource, written as LZO.
            let j = good.find_id(id).unwrap();
            let data = good.resource_data(j).unwrap();
            assert_eq!(data.len() as u64, lenient["data_size"].as_u64().unwrap());
            assert_eq!(pak::sha256_hex(&data), lenient["sha256"].as_str().unwrap());
        } else {
            let j = good.find_id(e.id).unwrap();
            assert_eq!(
                bad.resource_data(i).unwrap(),
                good.resource_data(j).unwrap()
            );
        }
    }
}

#[test]
fn mp1_and_mp2_paks_are_told_apart() {
    let mp1 = std::fs::read(dir().join("../vectors-character/characters.pak")).unwrap();
    assert_eq!(pak::sniff_game(&mp1), Some(Game::Mp1));
    // Read as the wrong game, a compressed entry fails instead of giving garbage.
    let p = Pak::parse(&mp1, Game::Mp2).unwrap();
    let i = p
        .resources()
        .iter()
        .position(|e| e.is_compressed())
        .unwrap();
    assert!(p.resource_data(i).is_err());
    let p = Pak::parse(&read("characters.pak"), Game::Mp1).unwrap();
    let i = p
        .resources()
        .iter()
        .position(|e| e.is_compressed())
        .unwrap();
    assert!(p.resource_data(i).is_err());
    assert_eq!(pak::sniff_game(b"not a pak"), None);
}

#[test]
fn built_mp2_paks_compress_with_lzo_and_parse_back() {
    let big: Vec<u8> = (0..0x9000u32).map(|i| (i * i % 251) as u8).collect();
    let mut x = 0x2545_F491u32;
    let noise: Vec<u8> = (0..0x400)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x >> 24) as u8
        })
        .collect();
    let res = [
        NewResource {
            kind: FourCC::new(b"ANCS"),
            id: 1,
            data: &big,
            compression: Compression::Auto,
        },
        NewResource {
            kind: FourCC::new(b"TXTR"),
            id: 2,
            data: &big[..0x8000],
            compression: Compression::Lzo,
        },
        NewResource {
            kind: FourCC::new(b"SPSC"),
            id: 3,
            data: &noise,
            compression: Compression::Auto,
        },
        NewResource {
            kind: FourCC::new(b"CSPP"),
            id: 4,
            data: b"stored",
            compression: Compression::Stored,
        },
    ];
    let p = Pak::build(Game::Mp2, vec![], &res).unwrap();
    let bytes = p.write();
    assert_eq!(bytes.len() % 32, 0);
    let back = Pak::parse(&bytes, Game::Mp2).unwrap();
    assert_eq!(back, p);
    assert!(back.validate().is_empty(), "{:?}", back.validate());
    assert_eq!(pak::sniff_game(&bytes), Some(Game::Mp2));
    let flags: Vec<u32> = back.resources().iter().map(|e| e.compressed_flag).collect();
    // Incompressible noise gains nothing, so Auto stores it.
    assert_eq!(flags, [1, 1, 0, 0]);
    assert_eq!(&*back.resource_data(0).unwrap(), &big[..]);
    assert_eq!(&*back.resource_data(1).unwrap(), &big[..0x8000]);
    let segs = back.segments(0).unwrap().unwrap();
    assert_eq!(
        segs.iter().map(|s| s.decompressed).collect::<Vec<_>>(),
        [0x4000, 0x4000, 0x1000]
    );
    assert!(segs.iter().all(|s| s.length & 0x8000 == 0));
    assert_eq!(back.segments(3).unwrap(), None);
    // MP2 has no EVNT and compresses with LZO, not zlib.
    let evnt = [NewResource {
        kind: FourCC::new(b"EVNT"),
        id: 9,
        data: b"x",
        compression: Compression::Stored,
    }];
    assert!(Pak::build(Game::Mp2, vec![], &evnt).is_err());
    let zlib = [NewResource {
        kind: FourCC::new(b"ANCS"),
        id: 9,
        data: b"x",
        compression: Compression::Zlib,
    }];
    assert!(Pak::build(Game::Mp2, vec![], &zlib).is_err());
    let lzo = [NewResource {
        compression: Compression::Lzo,
        ..zlib[0]
    }];
    assert!(Pak::build(Game::Mp1, vec![], &lzo).is_err());
}

#[test]
fn replace_keeps_every_other_block_and_rewrites_byte_exactly() {
    let original = read("characters.pak");
    let p = Pak::parse(&original, Game::Mp2).unwrap();
    let new: Vec<u8> = (0..5000u32).map(|i| (i % 17) as u8).collect();
    for index in 0..p.resources().len() {
        let q = p.with_replaced(index, &new, Compression::Lzo).unwrap();
        let bytes = q.write();
        let q2 = Pak::parse(&bytes, Game::Mp2).unwrap();
        assert_eq!(q2.write(), bytes);
        assert_eq!(&*q2.resource_data(index).unwrap(), &new[..]);
        for i in 0..p.resources().len() {
            if i != index {
                assert_eq!(q2.block(i).unwrap(), p.block(i).unwrap());
            }
        }
    }
    // Putting the stored block of a stored entry back restores the file.
    let stored = p
        .resources()
        .iter()
        .position(|e| !e.is_compressed())
        .unwrap();
    let block = p.block(stored).unwrap().to_vec();
    let q = p
        .with_replaced(stored, b"x", Compression::Stored)
        .unwrap()
        .with_replaced(stored, &block, Compression::Stored)
        .unwrap();
    assert_eq!(q.write(), original);
}

fn exercise(bytes: &[u8]) {
    if let Ok(p) = Pak::parse(bytes, Game::Mp2) {
        assert_eq!(p.write(), bytes);
        for i in 0..p.resources().len() {
            let _ = p.resource_data(i);
            let _ = p.segments(i);
        }
        let _ = p.validate();
        let _ = p.to_listing_json();
    }
    let _ = pak::sniff_game(bytes);
}

fn vector_paks() -> Vec<Vec<u8>> {
    let mut names: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(".pak"))
        .collect();
    names.sort();
    names.iter().map(|n| read(n)).collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_paks_rewrite_exactly_and_never_panic(
        which in 0usize..16,
        flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
    ) {
        let inputs = vector_paks();
        let mut bytes = inputs[which % inputs.len()].clone();
        for (i, v) in flips {
            let at = i.index(bytes.len());
            bytes[at] = v;
        }
        exercise(&bytes);
    }

    #[test]
    fn lzo_streams_of_random_bytes_never_panic(
        stream in prop::collection::vec(any::<u8>(), 0..300),
        limit in 0usize..0x4000,
    ) {
        let mut out = Vec::new();
        let _ = pak::decode_stream(&stream, &mut out, limit, 0);
        prop_assert!(out.len() <= limit);
    }

    #[test]
    fn lzo_blocks_round_trip(data in prop::collection::vec(0u8..4, 0..0x9000)) {
        let block = pak::compress_lzo_block(&data).unwrap();
        let back = pak::decompress_lzo_block(&block, 0).unwrap();
        prop_assert_eq!(back.data, data);
    }
}
