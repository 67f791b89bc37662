use super::*;

const MINIMAL: &[u8] =
    include_bytes!("../../../../tests-data/vectors-character/pak_spec_minimal.pak");

#[test]
fn sha256_known_values() {
    assert_eq!(
        sha256_hex(b""),
        "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
    );
    assert_eq!(
        sha256_hex(b"abc"),
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    );
    assert_eq!(
        sha256_hex(b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
    );
    // One million 'a' crosses many blocks.
    assert_eq!(
        sha256_hex(&vec![b'a'; 1_000_000]),
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0"
    );
}

#[test]
fn minimal_example_parses_and_rewrites() {
    let pak = Pak::parse(MINIMAL, crate::Game::Mp1).unwrap();
    assert_eq!(pak.write(), MINIMAL);
    assert_eq!(pak.names().len(), 1);
    assert_eq!(pak.find_name("tEsT").map(|n| n.id), Some(0x1234_5678));
    assert_eq!(pak.resources()[0].kind, FourCC::new(b"TXTR"));
    assert_eq!(pak.header_gap(), 12);
    assert_eq!(pak.entry_offset(0), 0x20);
    assert!(pak.validate().is_empty());
}

#[cfg(feature = "json")]
#[test]
fn extract_listing_puts_each_file_on_one_line() {
    let pak = Pak::parse(MINIMAL, crate::Game::Mp1).unwrap();
    let report = pak.extract(&ExtractOptions::default(), &|_, _| Ok(()), &|| {});
    let listing = pak.to_listing_json().unwrap();
    let body = listing.strip_suffix("\n}\n").unwrap();
    assert_eq!(
        pak.extract_listing_json(&report).unwrap(),
        format!(
            "{body},\n \"files\": [{{\"id\": 305419896, \"type\": \"TXTR\", \"file\": \"12345678.TXTR\"}}]\n}}\n"
        )
    );
    // Extra members follow `resources`, laid out like the rest of the document.
    #[derive(serde::Serialize)]
    struct Extra {
        characters: Vec<u32>,
        files: Vec<File>,
    }
    #[derive(serde::Serialize)]
    struct File {
        id: u32,
    }
    assert_eq!(
        pak.to_listing_json_with(&Extra {
            characters: vec![],
            files: vec![File { id: 7 }],
        })
        .unwrap(),
        format!("{body},\n \"characters\": [],\n \"files\": [\n  {{\n   \"id\": 7\n  }}\n ]\n}}\n")
    );
}

#[test]
fn build_reproduces_the_spec_example() {
    let names = vec![NamedResource {
        kind: FourCC::new(b"TXTR"),
        id: 0x1234_5678,
        name: b"Test".to_vec(),
    }];
    let res = [NewResource {
        kind: FourCC::new(b"TXTR"),
        id: 0x1234_5678,
        data: b"ABCD",
        compression: Compression::Stored,
    }];
    assert_eq!(
        Pak::build(crate::Game::Mp1, names, &res).unwrap().write(),
        MINIMAL
    );
}

#[test]
fn zlib_round_trip_and_wrong_prefixes() {
    let data: Vec<u8> = (0..5000u32).map(|i| (i % 7) as u8).collect();
    let block = compress_block(&data).unwrap();
    assert_eq!(&block[4..6], &[0x78, 0xDA]);
    assert_eq!(inflate_block(&block, 0).unwrap(), data);
    // Padding after the stream is ignored.
    let mut padded = block.clone();
    padded.extend_from_slice(&[0xFF; 20]);
    assert_eq!(inflate_block(&padded, 0).unwrap(), data);
    // A prefix too small or too large is an error, not a truncation or garbage.
    for wrong in [4999u32, 5001, 0] {
        let mut b = block.clone();
        b[..4].copy_from_slice(&wrong.to_be_bytes());
        assert!(inflate_block(&b, 0).is_err(), "{wrong}");
    }
    // An absurd prefix fails before allocating.
    let mut b = block.clone();
    b[..4].copy_from_slice(&u32::MAX.to_be_bytes());
    assert!(matches!(
        inflate_block(&b, 0x40),
        Err(Error::BadValue {
            field: "decompressed size",
            offset: 0x40,
            ..
        })
    ));
    // A damaged Adler-32 is caught.
    let mut b = block.clone();
    let n = b.len();
    b[n - 1] ^= 1;
    assert!(inflate_block(&b, 0).is_err());
    // A truncated stream and a too-short block.
    assert!(inflate_block(&block[..block.len() - 8], 0).is_err());
    assert!(inflate_block(&block[..3], 0).is_err());
}

#[test]
fn raw_deflate_and_gzip_are_refused() {
    let data = vec![42u8; 300];
    let mut raw = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::best());
    raw.write_all(&data).unwrap();
    let mut b = 300u32.to_be_bytes().to_vec();
    b.extend(raw.finish().unwrap());
    assert!(inflate_block(&b, 0).is_err());
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    gz.write_all(&data).unwrap();
    let mut b = 300u32.to_be_bytes().to_vec();
    b.extend(gz.finish().unwrap());
    assert!(inflate_block(&b, 0).is_err());
}

#[test]
fn empty_resource_compresses() {
    let block = compress_block(&[]).unwrap();
    assert_eq!(inflate_block(&block, 0).unwrap(), Vec::<u8>::new());
}

#[test]
fn builder_rules() {
    let mk = |kind: &[u8; 4], compression| NewResource {
        kind: FourCC::new(kind),
        id: 1,
        data: &[1, 2, 3],
        compression,
    };
    assert!(Pak::build(
        crate::Game::Mp1,
        vec![],
        &[mk(b"txtr", Compression::Stored)]
    )
    .is_err());
    assert!(Pak::build(
        crate::Game::Mp1,
        vec![],
        &[mk(b"XXXX", Compression::Stored)]
    )
    .is_err());
    assert!(Pak::build(crate::Game::Mp1, vec![], &[mk(b"MREA", Compression::Zlib)]).is_err());
    // Auto keeps a tiny ANIM stored: compressing it would not save a block.
    let pak = Pak::build(crate::Game::Mp1, vec![], &[mk(b"ANIM", Compression::Auto)]).unwrap();
    assert_eq!(pak.resources()[0].compressed_flag, 0);
    let big = vec![0u8; 4096];
    let pak = Pak::build(
        crate::Game::Mp1,
        vec![],
        &[
            NewResource {
                kind: FourCC::new(b"ANIM"),
                id: 2,
                data: &big,
                compression: Compression::Auto,
            },
            NewResource {
                kind: FourCC::new(b"STRG"),
                id: 3,
                data: &big,
                compression: Compression::Auto,
            },
        ],
    )
    .unwrap();
    assert_eq!(pak.resources()[0].compressed_flag, 1);
    assert_eq!(pak.resources()[1].compressed_flag, 0);
    assert_eq!(&*pak.resource_data(0).unwrap(), &big[..]);
    let bytes = pak.write();
    assert_eq!(bytes.len() % 32, 0);
    assert_eq!(Pak::parse(&bytes, crate::Game::Mp1).unwrap(), pak);
    // Too big for the engine's 17-bit size field.
    let huge = vec![0u8; MAX_BLOCK_SIZE as usize + 1];
    assert!(Pak::build(
        crate::Game::Mp1,
        vec![],
        &[NewResource {
            kind: FourCC::new(b"STRG"),
            id: 4,
            data: &huge,
            compression: Compression::Stored,
        }]
    )
    .is_err());
}

#[test]
fn validator_flags_engine_limits() {
    let mut bytes = MINIMAL.to_vec();
    bytes[0x24..0x28].copy_from_slice(b"txtr");
    bytes[0x2C..0x30].copy_from_slice(&0x1Fu32.to_be_bytes());
    let pak = Pak::parse(&bytes, crate::Game::Mp1).unwrap();
    let rules: Vec<_> = pak.validate().iter().map(|f| f.rule).collect();
    assert_eq!(
        rules,
        ["name-without-resource", "fourcc-case", "size-alignment"]
    );
    bytes[0x24..0x28].copy_from_slice(b"QQQQ");
    let pak = Pak::parse(&bytes, crate::Game::Mp1).unwrap();
    assert!(pak.validate().iter().any(|f| f.rule == "fourcc-unknown"));
}

#[test]
fn bad_headers_and_blocks_fail() {
    let mut bytes = MINIMAL.to_vec();
    bytes[0] = 0x80;
    assert!(matches!(
        Pak::parse(&bytes, crate::Game::Mp1),
        Err(Error::UnknownVersion { .. })
    ));
    // Offset pointing past the end.
    let mut bytes = MINIMAL.to_vec();
    bytes[0x30..0x34].copy_from_slice(&0x60u32.to_be_bytes());
    assert!(matches!(
        Pak::parse(&bytes, crate::Game::Mp1),
        Err(Error::BadValue {
            field: "resource offset",
            offset: 0x30,
            ..
        })
    ));
    // Offset pointing into the tables.
    let mut bytes = MINIMAL.to_vec();
    bytes[0x30..0x34].copy_from_slice(&0u32.to_be_bytes());
    assert!(Pak::parse(&bytes, crate::Game::Mp1).is_err());
    // Name length beyond the file.
    let mut bytes = MINIMAL.to_vec();
    bytes[0x14..0x18].copy_from_slice(&u32::MAX.to_be_bytes());
    assert!(Pak::parse(&bytes, crate::Game::Mp1).is_err());
}

#[test]
fn every_truncation_fails() {
    for n in 0..MINIMAL.len() {
        assert!(
            Pak::parse(&MINIMAL[..n], crate::Game::Mp1).is_err(),
            "length {n}"
        );
    }
}
