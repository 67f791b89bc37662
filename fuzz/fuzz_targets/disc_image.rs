#![no_main]
//! Any bytes as a disc image (the first byte picks a container magic to put in front, so that
//! every nod reader and our FST reader are reached): opening must not panic or allocate for a
//! size the bytes do not hold, and listing, looking up and reading files (a bounded prefix
//! each) must not either.
use libfuzzer_sys::fuzz_target;
use retro_anim_disc::{looks_like_disc, paks, Disc};

const MAGICS: [&[u8]; 7] = [
    b"",
    b"RVZ\x01",
    b"WIA\x01",
    b"CISO",
    b"WBFS",
    &[0x01, 0xC0, 0x0B, 0xB1], // GCZ
    &[0xAE, 0x0F, 0x38, 0xA2], // TGC
];

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let mut bytes = Vec::with_capacity(rest.len() + 4);
    match mode % 9 {
        m @ 0..=6 => bytes.extend_from_slice(MAGICS[m as usize]),
        _ => {}
    }
    bytes.extend_from_slice(rest);
    if mode % 9 == 8 && bytes.len() >= 0x20 {
        // A GameCube disc header magic, to reach the boot block and FST reader.
        bytes[0x1C..0x20].copy_from_slice(&[0xC2, 0x33, 0x9F, 0x3D]);
    }
    let _ = looks_like_disc(&bytes);
    let Ok(disc) = Disc::from_bytes(bytes) else {
        return;
    };
    let _ = (
        disc.game_id(),
        disc.title(),
        disc.format(),
        disc.header_game(),
    );
    let _ = paks::disc_listing(&disc, "fuzz");
    let _ = paks::disc_json(&disc);
    for f in disc.files().iter().take(16) {
        let _ = disc.find(&f.path);
        let _ = disc.find(f.name());
        if let Ok(b) = disc.read_prefix(f, 1 << 16) {
            let _ = disc.pak_game(&b, None);
        }
    }
    let _ = disc.find("Metroid1.pak");
});
