#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! PAK archives of both games (`tests-data/vectors-character`, `vectors-echoes-character`):
//! exact listings (MP2's LZO segments too), byte-exact rewrites, the malformed archives,
//! the writer (zlib and LZO), replacing, game detection, truncated and absurd inputs, and
//! random ones. The allocation bound of MP2's blocks is `pak_alloc.rs`.

use proptest::prelude::*;
use retro_anim::ancs::{Ancs, ExtractedCharacter};
use retro_anim::pak::{self, Compression, FourCC, NamedResource, NewResource, Pak};
use retro_anim::{Anim, Error, Game};
use serde::Serialize;
use serde_json::Value;
use test_support::{
    assert_malformed_cases_fail, assert_same_text, case_input, flip_bits, malformed_cases_of,
    manifest_cases_of, set_bytes, vector_bytes, vector_files, vector_files_bytes, vector_json,
    vector_text, with_u32,
};

/// MP1 (§1): zlib blocks.
mod mp1 {
    use super::*;

    const MP1: &str = "vectors-character";

    /// The loose vector file whose bytes equal `data`, among files with extension `ext`.
    fn loose_file(data: &[u8], ext: &str) -> Option<String> {
        vector_files(MP1, &format!(".{ext}"))
            .into_iter()
            .filter(|n| !n.starts_with("bad_"))
            .find(|n| vector_bytes(MP1, n) == data)
    }

    /// What `NAME.pak.json` adds to the listing: the extract index and the vector set's file
    /// mapping.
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

    /// The whole `NAME.pak.json`: the PAK listing plus what the extract index and the vector
    /// set's file mapping add.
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
        let cases = manifest_cases_of(MP1, "pak");
        assert_eq!(cases.len(), 2);
        for c in cases {
            let name = c["name"].as_str().unwrap();
            let bytes = case_input(MP1, &c);
            let p =
                Pak::parse(&bytes, retro_anim::Game::Mp1).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(p.write(), bytes, "{name}: byte-exact rewrite");
            assert!(p.validate().is_empty(), "{name}: {:?}", p.validate());
            let want = vector_text(MP1, c["files"]["expected"].as_str().unwrap());
            assert_same_text(&full_pak_json(&p), &want, name);
            // The listing alone is the same document without the last three members.
            let listing = p.to_listing_json().unwrap();
            let cut = want.find(",\n \"characters\"").unwrap();
            assert_eq!(listing, format!("{}\n}}\n", &want[..cut]), "{name}");
        }
    }

    #[test]
    fn malformed_files_are_errors() {
        assert_malformed_cases_fail(MP1, "pak", 2, |b| Pak::parse(b, retro_anim::Game::Mp1));
    }

    #[test]
    fn bad_pak_errors_name_the_right_place() {
        let e = Pak::parse(
            &vector_bytes(MP1, "bad_pak_huge_count.pak"),
            retro_anim::Game::Mp1,
        )
        .unwrap_err();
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
        let e = Pak::parse(
            &vector_bytes(MP1, "bad_pak_truncated.pak"),
            retro_anim::Game::Mp1,
        )
        .unwrap_err();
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
        for c in manifest_cases_of(MP1, "pak") {
            let bytes = case_input(MP1, &c);
            for n in 0..bytes.len() {
                assert!(
                    Pak::parse(&bytes[..n], retro_anim::Game::Mp1).is_err(),
                    "{} len {n}",
                    c["name"]
                );
            }
        }
    }

    #[test]
    fn counts_of_all_ones_fail_without_allocating() {
        let pak = vector_bytes(MP1, "characters.pak");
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
        let original = vector_bytes(MP1, "characters.pak");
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

    // Random and damaged inputs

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

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(256), ..ProptestConfig::default() })]

        #[test]
        fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
            exercise_pak(&bytes);
            // With a valid PAK header, the tables get read further.
            let mut b = vec![0, 3, 0, 5, 0, 0, 0, 0];
            b.extend_from_slice(&bytes);
            exercise_pak(&b);
        }

        #[test]
        fn bit_flipped_paks_never_panic(
            which in 0usize..8,
            flips in prop::collection::vec((any::<usize>(), 0u8..8), 1..6),
        ) {
            let inputs = vector_files_bytes(MP1, ".pak");
            let mut bytes = inputs[which % inputs.len()].clone();
            flip_bits(&mut bytes, &flips);
            exercise_pak(&bytes);
        }
    }
}

/// MP2 (§2): segmented LZO blocks.
mod mp2 {
    use super::*;

    const MP2: &str = "vectors-echoes-character";

    #[test]
    fn pak_vectors_rewrite_and_list_exactly() {
        let cases = manifest_cases_of(MP2, "pak");
        assert_eq!(cases.len(), 3);
        for c in cases {
            let name = c["name"].as_str().unwrap();
            let bytes = case_input(MP2, &c);
            assert_eq!(pak::sniff_game(&bytes), Some(Game::Mp2), "{name}");
            let p = Pak::parse(&bytes, Game::Mp2).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(p.write(), bytes, "{name}: byte-exact rewrite");
            assert!(p.validate().is_empty(), "{name}: {:?}", p.validate());
            let want = vector_text(MP2, c["files"]["expected"].as_str().unwrap());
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
                    &vector_bytes(MP2, f["file"].as_str().unwrap())[..],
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
        let want = vector_bytes(MP2, "pak_spec_minimal.pak");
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
        let cases: Vec<Value> = malformed_cases_of(MP2, "pak");
        assert_eq!(cases.len(), 4);
        for c in cases {
            let name = c["name"].as_str().unwrap();
            let bytes = case_input(MP2, &c);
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
        let good = Pak::parse(&vector_bytes(MP2, "pak_lzo.pak"), Game::Mp2).unwrap();
        let bad = Pak::parse(&vector_bytes(MP2, "bad_pak_raw_segment.pak"), Game::Mp2).unwrap();
        let expect: Value = vector_json(MP2, "bad_pak_raw_segment.expect.json");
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
        let mp1 = vector_bytes("vectors-character", "characters.pak");
        assert_eq!(pak::sniff_game(&mp1), Some(Game::Mp1));
        // Read as the wrong game, a compressed entry fails instead of giving garbage.
        let p = Pak::parse(&mp1, Game::Mp2).unwrap();
        let i = p
            .resources()
            .iter()
            .position(|e| e.is_compressed())
            .unwrap();
        assert!(p.resource_data(i).is_err());
        let p = Pak::parse(&vector_bytes(MP2, "characters.pak"), Game::Mp1).unwrap();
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
        let original = vector_bytes(MP2, "characters.pak");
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

    proptest! {
        #![proptest_config(ProptestConfig { cases: test_support::proptest_cases(256), ..ProptestConfig::default() })]

        #[test]
        fn mutated_paks_rewrite_exactly_and_never_panic(
            which in 0usize..16,
            flips in prop::collection::vec((any::<usize>(), any::<u8>()), 1..6),
        ) {
            let inputs = vector_files_bytes(MP2, ".pak");
            let mut bytes = inputs[which % inputs.len()].clone();
            set_bytes(&mut bytes, &flips);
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
}
