#![no_main]
//! The viewer's loose files (`retroanim view ANIM... --skeleton CINF --model CMDL --skin CSKR`
//! and files dropped on its page): a skeleton, a model, a skin and two animations, each read as
//! the game its bytes tell, so the games may be mixed. The first byte picks, two bits per file,
//! the Metroid Prime vector, the Echoes one, the input (after that byte), or no file; the
//! input's first byte also picks in place or not, and animated scale on or off. Listing the
//! clips and exporting the GLB must not panic; a GLB made starts with the GLB magic and parses.
use libfuzzer_sys::fuzz_target;
use retro_anim::pak::FourCC;
use retro_anim::DecodeMode;
use retro_anim_gltf::characters::{
    export_character_glb, kind, load_clips, Character, CharacterExportOptions, LooseFiles,
    ResourceSet,
};

const MP1: [&[u8]; 5] = [
    include_bytes!("../../tests-data/vectors-character/humanoid.cinf"),
    include_bytes!("../../tests-data/vectors-character/humanoid.cmdl"),
    include_bytes!("../../tests-data/vectors-character/humanoid.cskr"),
    include_bytes!("../../tests-data/vectors-character/humanoid_walk.anim"),
    include_bytes!("../../tests-data/vectors-character/humanoid_wave.anim"),
];
const MP2: [&[u8]; 5] = [
    include_bytes!("../../tests-data/vectors-echoes-character/warden.cinf"),
    include_bytes!("../../tests-data/vectors-echoes-character/warden.cmdl"),
    include_bytes!("../../tests-data/vectors-echoes-character/warden.cskr"),
    include_bytes!("../../tests-data/vectors-echoes-character/warden_walk.anim"),
    include_bytes!("../../tests-data/vectors-echoes-character/warden_turn.anim"),
];
const KINDS: [FourCC; 5] = [kind::CINF, kind::CMDL, kind::CSKR, kind::ANIM, kind::ANIM];

fuzz_target!(|data: &[u8]| {
    let Some((&pick, input)) = data.split_first() else {
        return;
    };
    let mut set = ResourceSet::new();
    let mut ids = [None; 5];
    for (i, id) in ids.iter_mut().enumerate() {
        // Two bits per file; the second animation reuses the first one's bits.
        let bits = (pick >> (2 * i.min(3))) & 3;
        let bytes = match bits {
            0 => MP1[i],
            1 => MP2[i],
            2 => input,
            _ => continue,
        };
        *id = Some(set.add_file(KINDS[i], format!("file{i}"), bytes.to_vec()));
    }
    let files = LooseFiles {
        skeleton: ids[0].map(|id| (id, "skeleton".to_string())),
        model: ids[1],
        skin: ids[2],
        anims: ids[3..]
            .iter()
            .enumerate()
            .filter_map(|(n, id)| id.map(|id| (id, format!("clip{n}"))))
            .collect(),
    };
    let mut character = Character::from_loose(&files, "skeleton.glb".into());
    // As an ANCS that turns Echoes' animated scale off would have it.
    character.animated_scale = input.first().is_some_and(|b| b & 2 == 0);
    let _ = load_clips(&set, &character, DecodeMode::Engine, None);
    let options = CharacterExportOptions {
        in_place: input.first().is_some_and(|b| b & 1 != 0),
        ..CharacterExportOptions::default()
    };
    let export = export_character_glb(&set, &character, &options);
    if let Ok(glb) = &export.glb {
        assert!(glb.starts_with(b"glTF"));
        assert!(gltf::Gltf::from_slice(glb).is_ok(), "not a glTF file");
    }
});
