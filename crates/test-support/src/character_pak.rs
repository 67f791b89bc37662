//! The vectors' two characters (ANCS, CINF, CMDL, CSKR, ANIM) packed into a PAK with the
//! project's own writer, with a hook to edit or drop any resource.

use retro_anim::pak::{Compression, FourCC, NewResource, Pak};
use std::path::PathBuf;

fn chars(name: &str) -> PathBuf {
    crate::vector("vectors-character", name)
}

/// Every resource of `characters.pak` as (type, id, loose file).
pub const RESOURCES: [(&str, u32, &str); 11] = [
    ("ANCS", 0xA0C5_0001, "characters.ancs"),
    ("CINF", 0xC1F0_0001, "humanoid.cinf"),
    ("CINF", 0xC1F0_0002, "drone.cinf"),
    ("CMDL", 0xC0D1_0001, "humanoid.cmdl"),
    ("CMDL", 0xC0D1_0002, "drone.cmdl"),
    ("CSKR", 0xC5E1_0001, "humanoid.cskr"),
    ("CSKR", 0xC5E1_0002, "drone.cskr"),
    ("ANIM", 0xA1E0_0001, "humanoid_walk.anim"),
    ("ANIM", 0xA1E0_0002, "humanoid_wave.anim"),
    ("ANIM", 0xA1E0_0003, "drone_hover.anim"),
    ("ANIM", 0xA1E0_0004, "drone_twitch.anim"),
];

/// The PAK bytes. `edit(id, data)` returns the resource's new data, or `None` to leave it
/// out; `compression(id)` says how each is stored.
pub fn character_pak(
    edit: impl Fn(u32, Vec<u8>) -> Option<Vec<u8>>,
    compression: impl Fn(u32) -> Compression,
) -> Vec<u8> {
    let kept: Vec<(&str, u32, Vec<u8>)> = RESOURCES
        .iter()
        .filter_map(|(kind, id, file)| {
            let data = std::fs::read(chars(file)).expect("vector file");
            edit(*id, data).map(|d| (*kind, *id, d))
        })
        .collect();
    let res: Vec<NewResource<'_>> = kept
        .iter()
        .map(|(kind, id, data)| NewResource {
            kind: FourCC((*kind).as_bytes().try_into().expect("four bytes")),
            id: *id,
            data,
            compression: compression(*id),
        })
        .collect();
    Pak::build(retro_anim::Game::Mp1, Vec::new(), &res)
        .expect("PAK builds")
        .write()
}
