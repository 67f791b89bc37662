//! Characters of archives (`characters` module): the vectors' characters and their clips, one
//! GLB per character from a PAK or from loose files, and the exact failure lines `extract`
//! prints for missing or broken resources.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::ancs::Ancs;
use retro_anim::pak::{FourCC, Pak};
use retro_anim_gltf::characters::{
    export_character_glb, extract_characters, kind, list_characters, Character, CharacterError,
    CharacterExportOptions, Clip, LooseFiles, MeshKind, ResourceSet,
};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

fn chars(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests-data/vectors-character")
        .join(name)
}

fn read(name: &str) -> Vec<u8> {
    std::fs::read(chars(name)).unwrap()
}

fn vector_set() -> ResourceSet {
    let pak = Pak::parse(&read("characters.pak"), retro_anim::Game::Mp1).unwrap();
    ResourceSet::from_paks(vec![("characters.pak".into(), pak)])
}

fn json(name: &str) -> serde_json::Value {
    serde_json::from_slice(&read(name)).unwrap()
}

fn animation_names(glb: &[u8]) -> Vec<String> {
    gltf::Gltf::from_slice(glb)
        .unwrap()
        .animations()
        .map(|a| a.name().unwrap().to_string())
        .collect()
}

fn root_extras(glb: &[u8]) -> serde_json::Value {
    let g = gltf::Gltf::from_slice(glb).unwrap();
    serde_json::to_value(g.document.into_json()).unwrap()["extras"].clone()
}

#[test]
fn the_vector_pak_lists_its_characters_with_named_clips() {
    let set = vector_set();
    let list = list_characters(&set);
    assert!(list.failures.is_empty());
    let want = json("characters.pak.json");
    let names: Vec<&str> = list.characters.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["Humanoid", "Drone"]);
    for (c, w) in list
        .characters
        .iter()
        .zip(want["characters"].as_array().unwrap())
    {
        assert_eq!(c.name, w["name"]);
        assert_eq!(c.skeleton, w["skeleton"]);
        assert_eq!(c.model, w["model"]);
        assert_eq!(c.skin, w["skin"]);
        assert_eq!(c.file_name, format!("{}.glb", c.name));
        assert_eq!(c.archive.as_deref(), Some("characters.pak"));
        assert_eq!(
            c.animations.len(),
            w["animations"].as_array().unwrap().len()
        );
    }
    // Plays first (in ANCS order), then what only a blend or random set uses.
    let clips = |i: usize| -> Vec<(String, u32)> {
        list.characters[i]
            .clips
            .iter()
            .map(|k| (k.name.clone(), k.anim))
            .collect()
    };
    assert_eq!(
        clips(0),
        [("Walk".into(), 0xA1E0_0001), ("Wave".into(), 0xA1E0_0002)]
    );
    assert_eq!(
        clips(1),
        [
            ("Hover".into(), 0xA1E0_0003),
            ("Twitch".into(), 0xA1E0_0004)
        ]
    );

    // Each export: the model mesh, every clip, and the vectors' versions and durations.
    let anims = want["anims"].as_array().unwrap();
    for c in &list.characters {
        let e = export_character_glb(&set, c, &CharacterExportOptions::default());
        assert_eq!(e.mesh, MeshKind::Model);
        assert!(e.failures.is_empty(), "{:?}", e.failures);
        let glb = e.glb.unwrap();
        let names: Vec<String> = c.clips.iter().map(|k| k.name.clone()).collect();
        assert_eq!(animation_names(&glb), names);
        assert_eq!(root_extras(&glb)["mesh"], "character");
        for a in &e.animations {
            let w = anims.iter().find(|w| w["id"] == a.id).unwrap();
            assert_eq!(a.version, w["format_version"]);
            assert_eq!(f64::from(a.duration), w["duration"].as_f64().unwrap());
            assert!(!a.frames.is_empty());
        }
    }
}

#[test]
fn one_clip_in_place_on_request() {
    let set = vector_set();
    let list = list_characters(&set);
    let drone = &list.characters[1];
    let opts = CharacterExportOptions {
        only: Some(vec![0xA1E0_0004]),
        in_place: true,
        ..CharacterExportOptions::default()
    };
    let e = export_character_glb(&set, drone, &opts);
    assert_eq!(animation_names(e.glb.as_ref().unwrap()), ["Twitch"]);
    assert_eq!(e.animations.len(), 1);
    assert_eq!(e.animations[0].id, 0xA1E0_0004);
}

#[test]
fn loose_files_make_a_character_named_by_their_files() {
    let mut set = ResourceSet::new();
    let cinf = set.add_file(kind::CINF, "humanoid.cinf".into(), read("humanoid.cinf"));
    let cmdl = set.add_file(kind::CMDL, "humanoid.cmdl".into(), read("humanoid.cmdl"));
    let cskr = set.add_file(kind::CSKR, "humanoid.cskr".into(), read("humanoid.cskr"));
    let walk = set.add_file(kind::ANIM, "walk.anim".into(), read("humanoid_walk.anim"));
    assert_ne!(cinf, walk);
    assert!(set.contains(kind::ANIM, walk));
    assert_eq!(set.source_name(kind::ANIM, walk), "walk.anim");
    let files = LooseFiles {
        skeleton: Some((cinf, "humanoid".into())),
        model: Some(cmdl),
        skin: Some(cskr),
        anims: vec![(walk, "walk".into())],
    };
    assert_eq!(files.name(), "humanoid");
    let c = Character::from_loose(&files, "humanoid.glb".into());
    assert_eq!(
        c,
        Character {
            name: "humanoid".into(),
            file_name: "humanoid.glb".into(),
            skeleton: cinf,
            model: cmdl,
            skin: cskr,
            animations: Vec::new(),
            clips: vec![Clip {
                name: "walk".into(),
                anim: walk,
                evnt: None,
                event_set: None,
            }],
            archive: None,
            animated_scale: true,
        }
    );
    let e = export_character_glb(&set, &c, &CharacterExportOptions::default());
    assert_eq!(e.mesh, MeshKind::Model);
    let glb = e.glb.unwrap();
    assert_eq!(animation_names(&glb), ["walk"]);
    assert_eq!(root_extras(&glb)["skeleton_source"], "humanoid.cinf");
}

#[test]
fn files_of_another_game_than_the_skeleton_are_named() {
    let echoes =
        |name: &str| std::fs::read(chars("../vectors-echoes-character").join(name)).unwrap();
    let mut set = ResourceSet::new();
    let cinf = set.add_file(kind::CINF, "humanoid.cinf".into(), read("humanoid.cinf"));
    let cmdl = set.add_file(kind::CMDL, "warden.cmdl".into(), echoes("warden.cmdl"));
    let cskr = set.add_file(kind::CSKR, "humanoid.cskr".into(), read("humanoid.cskr"));
    let walk = set.add_file(kind::ANIM, "walk.anim".into(), read("humanoid_walk.anim"));
    let turn = set.add_file(kind::ANIM, "turn.anim".into(), echoes("warden_turn.anim"));
    let mut files = LooseFiles {
        skeleton: Some((cinf, "humanoid".into())),
        model: Some(cmdl),
        skin: Some(cskr),
        anims: vec![(walk, "walk".into()), (turn, "turn".into())],
    };
    let e = export_character_glb(
        &set,
        &Character::from_loose(&files, "h.glb".into()),
        &CharacterExportOptions::default(),
    );
    assert!(e.glb.is_ok());
    let mixed: Vec<_> = e
        .warnings
        .iter()
        .filter(|w| w.contains("neither game"))
        .collect();
    assert_eq!(
        mixed,
        [
            "turn: turn.anim is a Metroid Prime 2: Echoes file, the skeleton \
             (humanoid.cinf) a Metroid Prime one: neither game plays them together",
            "humanoid: warden.cmdl is a Metroid Prime 2: Echoes file, the skeleton \
             (humanoid.cinf) a Metroid Prime one: neither game plays them together",
        ]
    );
    // One game throughout: no such note.
    files.model = None;
    files.anims.pop();
    let e = export_character_glb(
        &set,
        &Character::from_loose(&files, "h.glb".into()),
        &CharacterExportOptions::default(),
    );
    assert!(e.glb.is_ok());
    assert!(
        e.warnings.iter().all(|w| !w.contains("neither game")),
        "{:?}",
        e.warnings
    );
}

/// The humanoid's skeleton and one clip as loose files, the clip naming events `evnt`.
fn loose_with_events(evnt: Option<(u32, Option<Vec<u8>>)>) -> (ResourceSet, Character) {
    let mut set = ResourceSet::new();
    let cinf = set.add_file(kind::CINF, "h.cinf".into(), read("humanoid.cinf"));
    let walk = set.add_file(kind::ANIM, "w.anim".into(), read("humanoid_walk.anim"));
    let ev = evnt.map(|(id, bytes)| match bytes {
        Some(b) => set.add_file(kind::EVNT, "e.evnt".into(), b),
        None => id,
    });
    let c = Character {
        name: "H".into(),
        file_name: "H.glb".into(),
        skeleton: cinf,
        model: 0,
        skin: 0,
        animations: Vec::new(),
        clips: vec![Clip {
            name: "walk".into(),
            anim: walk,
            evnt: ev,
            event_set: None,
        }],
        archive: None,
        animated_scale: true,
    };
    (set, c)
}

#[test]
fn failures_read_as_extract_prints_them() {
    // Events in no archive: the clip is kept, the EVNT named twice as extract always did.
    let (set, c) = loose_with_events(Some((0x1234_5678, None)));
    let e = export_character_glb(&set, &c, &CharacterExportOptions::default());
    assert_eq!(e.mesh, MeshKind::Bones);
    assert!(e.glb.is_ok());
    assert_eq!(e.animations.len(), 1);
    assert_eq!(
        e.failures.iter().map(|f| f.to_string()).collect::<Vec<_>>(),
        ["H: EVNT 0x12345678: EVNT 0x12345678 is in none of the archives"]
    );
    // Events that do not parse: the reader's error after the EVNT's id, once.
    let (set, c) = loose_with_events(Some((0, Some(vec![0, 0, 0]))));
    let e = export_character_glb(&set, &c, &CharacterExportOptions::default());
    let f = e.failures[0].to_string();
    let id = c.clips[0].evnt.unwrap();
    let parse_error = retro_anim::evnt::Evnt::parse(&[0, 0, 0]).unwrap_err();
    assert_eq!(f, format!("H: EVNT 0x{id:08X}: {parse_error}"));
    assert!(matches!(
        e.failures[0].error,
        CharacterError::Parse { kind: k, .. } if k == kind::EVNT
    ));
    let src = std::error::Error::source(&e.failures[0].error).unwrap();
    assert_eq!(src.to_string(), parse_error.to_string());

    // No skeleton: no GLB, and why.
    let (set, mut c) = loose_with_events(None);
    c.skeleton = 0xC1F0_0009;
    let e = export_character_glb(&set, &c, &CharacterExportOptions::default());
    assert_eq!(e.mesh, MeshKind::None);
    assert_eq!(
        e.glb.unwrap_err().to_string(),
        "CINF 0xC1F00009 is in none of the archives"
    );

    // A broken ANCS names its archive.
    let mut bad = read("characters.ancs");
    bad.truncate(10);
    let parse_error = Ancs::parse(&bad, retro_anim::Game::Mp1).unwrap_err();
    let pak = Pak::build(
        retro_anim::Game::Mp1,
        Vec::new(),
        &[retro_anim::pak::NewResource {
            kind: FourCC(*b"ANCS"),
            id: 7,
            data: &bad,
            compression: retro_anim::pak::Compression::Stored,
        }],
    )
    .unwrap();
    let list = list_characters(&ResourceSet::from_paks(vec![("x.pak".into(), pak)]));
    assert!(list.characters.is_empty());
    assert_eq!(
        list.failures[0].to_string(),
        format!("x.pak: ANCS 0x00000007: {parse_error}")
    );
}

#[test]
fn extract_hands_each_glb_to_the_sink_and_reports_its_errors() {
    let set = vector_set();
    let list = list_characters(&set);
    let written = Mutex::new(Vec::new());
    let done = Mutex::new(0);
    let report = extract_characters(
        &set,
        list,
        &CharacterExportOptions::default(),
        &|| *done.lock().unwrap() += 1,
        &|c, glb| {
            if c.name == "Drone" {
                return Err("disk full".into());
            }
            written
                .lock()
                .unwrap()
                .push((c.file_name.clone(), glb.len()));
            Ok(())
        },
    );
    assert_eq!(*done.lock().unwrap(), 2);
    let written = written.into_inner().unwrap();
    assert_eq!(written.len(), 1);
    assert_eq!(written[0].0, "Humanoid.glb");
    let lines: Vec<String> = report.failures.iter().map(|f| f.to_string()).collect();
    assert_eq!(lines, ["Drone: disk full"]);
    assert_eq!(report.characters[0].mesh, MeshKind::Model);
    assert_eq!(report.characters[1].mesh, MeshKind::None);
    assert_eq!(report.anims().len(), 4);
    let index: serde_json::Value = serde_json::from_str(&report.index_json()).unwrap();
    assert_eq!(index["characters"][0]["glb"], "Humanoid.glb");
    assert_eq!(index["characters"][1]["glb"], serde_json::Value::Null);
    assert_eq!(index["characters"][1]["mesh"], "none");
    assert_eq!(index["failures"][0], "Drone: disk full");
    let mut out = Vec::new();
    report.write_messages(&mut out, "x").unwrap();
    assert_eq!(String::from_utf8(out).unwrap(), "x: Drone: disk full\n");
}
