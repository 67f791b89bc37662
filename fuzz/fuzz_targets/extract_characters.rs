#![no_main]
//! The path of `retroanim extract` and of the viewer's uploads over hostile archives: one of the
//! character vector archives (MP1 or MP2, by the first byte) with one resource (by the second
//! byte: ANCS, CINF, CSKR, CMDL, ANIM or EVNT) replaced by the rest of the input. Listing the
//! characters, exporting every GLB and writing `index.json` must not panic, whatever that
//! resource holds; every GLB made must start with the GLB magic and parse as glTF.
use libfuzzer_sys::fuzz_target;
use retro_anim::pak::{Compression, Pak};
use retro_anim::Game;
use retro_anim_gltf::characters::extract_characters;
use retro_anim_gltf::{list_characters, CharacterExportOptions, ResourceSet};
use std::sync::OnceLock;

fn archives() -> &'static [Pak; 2] {
    static PAKS: OnceLock<[Pak; 2]> = OnceLock::new();
    PAKS.get_or_init(|| {
        let mp1 = include_bytes!("../../tests-data/vectors-character/characters.pak");
        let mp2 = include_bytes!("../../tests-data/vectors-echoes-character/characters.pak");
        [
            Pak::parse(mp1, Game::Mp1).expect("the MP1 vector archive parses"),
            Pak::parse(mp2, Game::Mp2).expect("the MP2 vector archive parses"),
        ]
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&[which, entry], rest)) = data.split_first_chunk::<2>() else {
        return;
    };
    let base = &archives()[usize::from(which & 1)];
    let index = usize::from(entry) % base.resources().len();
    let Ok(pak) = base.with_replaced(index, rest, Compression::Stored) else {
        return;
    };
    let set = ResourceSet::from_paks(vec![("fuzz.pak".into(), pak)]);
    let characters = list_characters(&set);
    let options = CharacterExportOptions {
        in_place: which & 2 != 0,
        ..CharacterExportOptions::default()
    };
    let sink = |_: &_, glb: &[u8]| {
        assert!(glb.starts_with(b"glTF"));
        assert!(gltf::Gltf::from_slice(glb).is_ok(), "not a glTF file");
        Ok(())
    };
    let report = extract_characters(&set, characters, &options, &|| {}, &sink);
    let _ = report.index_json();
    let _ = report.anims();
});
