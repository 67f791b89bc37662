//! Disc images built by the test writer (ISO, and RVZ and CISO through nod's writer): the file
//! list and bytes equal what went in and what nod's own reader sees, the game comes from the
//! header or the PAKs, and damaged images are errors naming the field and offset.

use retro_anim::Game;
use retro_anim_disc::{game_from_id, looks_like_disc, Disc, DiscError};
use std::io::Read;
use test_support::disc::{convert, gamecube_iso, Image};
use test_support::vector_bytes;

fn mp1_pak() -> Vec<u8> {
    vector_bytes("vectors-character", "characters.pak")
}

fn mp2_pak() -> Vec<u8> {
    vector_bytes("vectors-echoes-character", "characters.pak")
}

/// Two games' PAKs, a PAK in a folder and a file that is no PAK, under an unknown game id.
fn mixed_iso() -> Vec<u8> {
    let (a, b, lzo) = (
        mp1_pak(),
        mp2_pak(),
        vector_bytes("vectors-echoes-character", "pak_lzo.pak"),
    );
    gamecube_iso(
        "RTST01",
        "retro-anim test disc",
        &[
            ("Prime1.pak", &a),
            ("opening.bnr", b"not a pak"),
            ("Echoes.pak", &b),
            ("Worlds/Lzo.PAK", &lzo),
        ],
    )
}

#[test]
fn the_iso_lists_and_reads_every_file() {
    let disc = Disc::from_bytes(mixed_iso()).unwrap();
    assert_eq!(disc.format(), "ISO");
    assert_eq!(disc.game_id(), "RTST01");
    assert_eq!(disc.title(), "retro-anim test disc");
    assert_eq!(disc.header_game(), None);
    let paths: Vec<&str> = disc.files().iter().map(|f| f.path.as_str()).collect();
    assert_eq!(
        paths,
        ["Prime1.pak", "opening.bnr", "Echoes.pak", "Worlds/Lzo.PAK"]
    );
    let paks: Vec<&str> = disc.paks().iter().map(|f| f.path.as_str()).collect();
    assert_eq!(paks, ["Prime1.pak", "Echoes.pak", "Worlds/Lzo.PAK"]);
    assert_eq!(
        disc.read(disc.find("Prime1.pak").unwrap()).unwrap(),
        mp1_pak()
    );
    assert_eq!(
        disc.read(disc.find("/echoes.pak").unwrap()).unwrap(),
        mp2_pak()
    );
    // By file name alone when only one file has it, by full path always.
    assert_eq!(disc.find("lzo.pak").unwrap().path, "Worlds/Lzo.PAK");
    assert_eq!(disc.find("Worlds/Lzo.PAK").unwrap().path, "Worlds/Lzo.PAK");
    assert_eq!(
        disc.read_prefix(disc.find("opening.bnr").unwrap(), 3)
            .unwrap(),
        b"not"
    );
    let e = disc.find("Metroid1.pak").unwrap_err().to_string();
    assert_eq!(
        e,
        "no file \"Metroid1.pak\" on the disc (its PAKs: Prime1.pak, Echoes.pak, Worlds/Lzo.PAK)"
    );
}

#[test]
fn nod_reads_the_test_writers_iso_as_a_valid_disc() {
    // The writer's image is checked with nod's own reader: headers, apploader, DOL, FST and the
    // bytes of every file.
    use nod::common::PartitionKind;
    use nod::read::{DiscOptions, DiscReader, PartitionOptions};
    let iso = mixed_iso();
    let reader =
        DiscReader::new_from_cloneable_read(std::io::Cursor::new(iso), &DiscOptions::default())
            .unwrap();
    assert!(reader.header().is_gamecube());
    assert_eq!(reader.header().game_id_str(), "RTST01");
    let mut part = reader
        .open_partition_kind(PartitionKind::Data, &PartitionOptions::default())
        .unwrap();
    let meta = part.meta().unwrap();
    let fst = meta.fst().unwrap();
    let mut seen = Vec::new();
    for (_, node, path) in fst.iter() {
        if node.is_file() {
            let mut bytes = Vec::new();
            part.open_file(node)
                .unwrap()
                .read_to_end(&mut bytes)
                .unwrap();
            seen.push((path, bytes));
        }
    }
    let ours = Disc::from_bytes(mixed_iso()).unwrap();
    assert_eq!(seen.len(), ours.files().len());
    for ((path, bytes), f) in seen.iter().zip(ours.files()) {
        assert_eq!(path.trim_start_matches('/'), f.path);
        assert_eq!(bytes, &ours.read(f).unwrap());
    }
}

#[test]
fn rvz_and_ciso_read_the_same_as_the_iso() {
    let iso = mixed_iso();
    let want = Disc::from_bytes(iso.clone()).unwrap();
    for (image, name) in [(Image::Rvz, "RVZ"), (Image::Ciso, "CISO")] {
        let bytes = convert(&iso, image);
        assert!(looks_like_disc(&bytes));
        if image == Image::Rvz {
            // zstd-compressed (CISO stores whole 2 MiB blocks, larger than this small disc).
            assert!(bytes.len() < iso.len() / 2, "RVZ is {} bytes", bytes.len());
        }
        let disc = Disc::from_bytes(bytes).unwrap();
        assert_eq!(disc.format(), name);
        assert_eq!(disc.files(), want.files());
        for f in disc.files() {
            assert_eq!(
                disc.read(f).unwrap(),
                want.read(f).unwrap(),
                "{name} {}",
                f.path
            );
        }
    }
}

#[test]
fn the_game_comes_from_the_header_else_from_each_pak() {
    assert_eq!(game_from_id(b"GM8E01"), Some(Game::Mp1));
    assert_eq!(game_from_id(b"GM8P01"), Some(Game::Mp1));
    assert_eq!(game_from_id(b"G2ME01"), Some(Game::Mp2));
    assert_eq!(game_from_id(b"G2MJ01"), Some(Game::Mp2));
    assert_eq!(game_from_id(b"GZLE01"), None);
    assert_eq!(game_from_id(b"G2"), None);
    let mixed = Disc::from_bytes(mixed_iso()).unwrap();
    let (a, b) = (mp1_pak(), mp2_pak());
    assert_eq!(mixed.pak_game(&a, None), Game::Mp1);
    assert_eq!(mixed.pak_game(&b, None), Game::Mp2);
    assert_eq!(mixed.pak_game(&a, Some(Game::Mp2)), Game::Mp2);
    let echoes = Disc::from_bytes(gamecube_iso("G2ME01", "Echoes", &[("x.pak", &b)])).unwrap();
    assert_eq!(echoes.header_game(), Some(Game::Mp2));
    // The header wins over the content.
    assert_eq!(echoes.pak_game(&a, None), Game::Mp2);
}

fn open_err(bytes: Vec<u8>) -> String {
    match Disc::from_bytes(bytes) {
        Ok(d) => panic!("opened {d:?}"),
        Err(e) => retro_anim_gltf::characters::error_chain(&e),
    }
}

#[test]
fn damaged_images_are_errors_with_the_offset() {
    let iso = mixed_iso();
    // FST size beyond the disc.
    let mut bad = iso.clone();
    bad[0x428..0x42C].copy_from_slice(&0x00F0_0000u32.to_be_bytes());
    assert!(
        open_err(bad).starts_with("FST offset at disc byte 0x424: the table"),
        "FST past the disc"
    );
    // FST size beyond what the console can load.
    let mut bad = iso.clone();
    bad[0x428..0x42C].copy_from_slice(&0x4000_0000u32.to_be_bytes());
    assert!(open_err(bad).starts_with("FST size at disc byte 0x428"));
    // A root entry count far beyond the table.
    let mut bad = iso.clone();
    let fst = u32::from_be_bytes(bad[0x424..0x428].try_into().unwrap()) as usize;
    bad[fst + 8..fst + 12].copy_from_slice(&0x7FFF_FFFFu32.to_be_bytes());
    let e = open_err(bad);
    assert_eq!(
        e,
        format!(
            "FST entry count at disc byte 0x{:X}: 2147483647 entries of 12 bytes do not fit the table's {} bytes",
            fst + 8,
            u32::from_be_bytes(iso[0x428..0x42C].try_into().unwrap())
        )
    );
    // Not a disc at all, a Wii disc, no magic.
    assert!(open_err(mp1_pak()).starts_with("<memory>: cannot open as a disc image"));
    let mut wii = iso.clone();
    wii[0x18..0x1C].copy_from_slice(&[0x5D, 0x1C, 0x9E, 0xA3]);
    wii[0x1C..0x20].fill(0);
    assert!(matches!(
        Disc::from_bytes(wii),
        Err(DiscError::Wii) | Err(DiscError::Open { .. })
    ));
    // Cut short: the FST is past the end of what is left.
    let cut = iso[..0x2500].to_vec();
    assert!(open_err(cut).contains("FST offset at disc byte 0x424"));
}

#[test]
fn fuzz_findings_are_clean_errors() {
    // A GCZ header whose block count and block size ask nod for gigabytes (fuzz target
    // disc_image).
    let bytes = std::fs::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fuzz-regressions/gcz_huge_block_count.bin"),
    )
    .unwrap();
    let e = open_err(bytes);
    assert!(
        e.starts_with("GCZ block size at disc byte 0x18: 1158807469 is not a multiple of 32 KiB"),
        "{e}"
    );
    // A GCZ block size of 0, which nod divides by.
    let bytes = std::fs::read(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fuzz-regressions/gcz_zero_block_size.bin"),
    )
    .unwrap();
    let e = open_err(bytes);
    assert!(
        e.starts_with("GCZ block size at disc byte 0x18: 0 is not a multiple of 32 KiB"),
        "{e}"
    );
}

#[test]
fn an_rvz_group_declaring_a_huge_zstd_output_is_refused() {
    // nod allocates what a group's zstd frame declares before it decompresses: every frame of
    // the image whose size field is wide enough is made to declare 2^31 bytes, one at a time.
    let rvz = convert(&mixed_iso(), Image::Rvz);
    let frames: Vec<usize> = rvz
        .windows(4)
        .enumerate()
        .filter(|(_, w)| *w == [0x28, 0xB5, 0x2F, 0xFD])
        .map(|(i, _)| i)
        .collect();
    let mut refused = 0;
    for &at in &frames {
        let d = rvz[at + 4];
        let single = d & 0x20 != 0;
        let field_at = at + 5 + usize::from(!single) + [0, 1, 2, 4][usize::from(d & 3)];
        if d >> 6 != 2 {
            continue; // only 4-byte size fields (chunk-sized groups)
        }
        let mut bad = rvz.clone();
        bad[field_at..field_at + 4].copy_from_slice(&0x8000_0000u32.to_le_bytes());
        let outcome = Disc::from_bytes(bad).and_then(|disc| {
            for f in disc.files() {
                disc.read(f)?;
            }
            Ok(())
        });
        if let Err(e) = outcome {
            let chain = retro_anim_gltf::characters::error_chain(&e);
            if chain.contains("declares 2147483648 bytes, more than a chunk holds") {
                refused += 1;
            }
        }
    }
    assert!(refused >= 1, "{} frames, none refused", frames.len());
}
