//! Export → import → encode round trips with default options, as a user runs `export-gltf` then
//! `import-gltf`: every channel of every shared vector comes back, the root-motion bone
//! included, within the encoder's default budget (version 2) or exactly (version 0).
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::animation::Animation;
use retro_anim::cinf::Cinf;
use retro_anim::encode::{encode_v0, encode_v2, rotation_error_deg, EncodeOptions};
use retro_anim::pak::Pak;
use retro_anim::sample::{sample, Interpolation};
use retro_anim::{Anim, DecodeMode, Game};
use retro_anim_gltf::characters::{
    export_character_glb, kind, list_characters, load_clips, CharacterExportOptions, MeshKind,
    ResourceSet,
};
use retro_anim_gltf::import::{folder_loader, import, ImportOptions, Pick};
use retro_anim_gltf::{export, AnimationSource, ExportOptions};

/// Every shared vector that comes with its skeleton.
const CASES: &[(&str, &str, &str)] = test_support::MP1_SKELETON_CASES;

fn no_files(uri: &str) -> Result<Vec<u8>, String> {
    Err(format!("{uri}: no files in this test"))
}

/// Default import of every animation of `glb`, then the encoder `import-gltf` runs, for the
/// version of the matching original.
fn import_and_encode(glb: &[u8], cinf: &Cinf, originals: &[&Animation]) -> Vec<Animation> {
    let imported = import(
        glb,
        &no_files,
        cinf,
        &ImportOptions {
            pick: Pick::All,
            ..ImportOptions::default()
        },
    )
    .unwrap();
    assert_eq!(imported.len(), originals.len());
    imported
        .iter()
        .zip(originals)
        .map(|(im, anim)| {
            assert!(im.unmapped_bones.is_empty(), "{:?}", im.unmapped_bones);
            let encoded = if anim.format_version == 0 {
                encode_v0(&im.animation, Some(cinf)).unwrap()
            } else {
                encode_v2(&im.animation, &EncodeOptions::default(), Some(cinf)).unwrap()
            };
            encoded.anim.decode(DecodeMode::Engine).unwrap()
        })
        .collect()
}

/// `back` holds every channel of `anim`: version 0 the same frames and keys bit for bit (q and
/// −q are the same rotation; the export keeps keys in one hemisphere), version 2 within the
/// encoder's default budget at every keyed frame, as the engine samples the file.
fn assert_reproduces(label: &str, anim: &Animation, back: &Animation) {
    let budget = EncodeOptions::default();
    if anim.format_version == 0 {
        assert_eq!(back.frames, anim.frames, "{label}");
        for ch in &anim.channels {
            let got = back
                .channel(ch.bone_id)
                .unwrap_or_else(|| panic!("{label}: bone {} lost", ch.bone_id));
            assert_eq!(got.rotations.len(), ch.rotations.len(), "{label}");
            for (k, (q, want)) in got.rotations.iter().zip(&ch.rotations).enumerate() {
                let neg = want.map(|x| -x);
                assert!(
                    q == want || *q == neg,
                    "{label} bone {} key {k}: {q:?} vs {want:?}",
                    ch.bone_id
                );
            }
            assert_eq!(
                got.translations, ch.translations,
                "{label} bone {}",
                ch.bone_id
            );
        }
        return;
    }
    for (k, &f) in anim.frames.iter().enumerate() {
        let got = sample(back, f as f32 * anim.interval, Interpolation::Engine);
        for ch in &anim.channels {
            let s = got
                .iter()
                .find(|s| s.bone_id == ch.bone_id)
                .unwrap_or_else(|| panic!("{label}: bone {} lost", ch.bone_id));
            let e = rotation_error_deg(s.rotation, ch.rotations[k]);
            assert!(
                e <= budget.max_rotation_error_deg,
                "{label} bone {} frame {f}: {e}°",
                ch.bone_id
            );
            if let Some(tr) = &ch.translations {
                let have = s
                    .translation
                    .unwrap_or_else(|| panic!("{label} bone {}: translation lost", ch.bone_id));
                let d = (0..3)
                    .map(|i| (f64::from(have[i]) - f64::from(tr[k][i])).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    d <= budget.max_translation_error,
                    "{label} bone {} frame {f}: translation off by {d}",
                    ch.bone_id
                );
            }
        }
    }
}

#[test]
fn default_export_then_import_keeps_every_channel_and_root_motion() {
    let mut root_motion_checked = 0;
    for &(set, a, c) in CASES {
        let anim = Anim::parse(&test_support::vector_bytes(set, a), Game::Mp1)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        let cinf = Cinf::parse(&test_support::vector_bytes(set, c), Game::Mp1).unwrap();
        if anim.channel(anim.game.root_bone()).is_some() {
            root_motion_checked += 1;
        }
        let src = AnimationSource {
            name: "clip".into(),
            source: a.into(),
            animation: &anim,
            decode_mode: DecodeMode::Engine,
            events: None,
        };
        let glb = export(&cinf, &[src], &ExportOptions::default())
            .unwrap()
            .to_glb()
            .unwrap();
        let back = import_and_encode(&glb, &cinf, &[&anim]);
        assert_reproduces(a, &anim, &back[0]);
    }
    // Most of the vectors move bone 3.
    assert!(root_motion_checked >= 4, "{root_motion_checked}");
}

#[test]
fn extracted_characters_import_back_with_every_channel() {
    let pak = Pak::parse(
        &test_support::vector_bytes("vectors-character", "characters.pak"),
        Game::Mp1,
    )
    .unwrap();
    let set = ResourceSet::from_paks(vec![("characters.pak".into(), pak)]);
    let list = list_characters(&set);
    assert_eq!(list.characters.len(), 2);
    let mut clips_checked = 0;
    for c in &list.characters {
        let e = export_character_glb(&set, c, &CharacterExportOptions::default());
        assert_eq!(e.mesh, MeshKind::Model, "{}", c.name);
        let glb = e.glb.unwrap();
        let cinf = Cinf::parse(&set.get(kind::CINF, c.skeleton).unwrap(), Game::Mp1).unwrap();
        let (clips, failures) = load_clips(&set, c, DecodeMode::Engine, None);
        assert!(failures.is_empty());
        let originals: Vec<&Animation> = clips.iter().map(|k| &k.animation).collect();
        let back = import_and_encode(&glb, &cinf, &originals);
        for (k, b) in clips.iter().zip(&back) {
            assert_reproduces(&format!("{} {}", c.name, k.clip.name), &k.animation, b);
            clips_checked += 1;
        }
    }
    assert_eq!(clips_checked, 4);
}

#[test]
fn a_gltf_named_with_hash_spaces_and_non_ascii_imports_back() {
    let anim = Anim::parse(
        &test_support::vector_bytes("vectors", "v0_bone_order.anim"),
        Game::Mp1,
    )
    .unwrap()
    .decode(DecodeMode::Engine)
    .unwrap();
    let cinf = Cinf::parse(
        &test_support::vector_bytes("vectors", "v0_bone_order.cinf"),
        Game::Mp1,
    )
    .unwrap();
    let src = AnimationSource {
        name: "walk".into(),
        source: "walk.anim".into(),
        animation: &anim,
        decode_mode: DecodeMode::Engine,
        events: None,
    };
    let doc = export(&cinf, &[src], &ExportOptions::default()).unwrap();
    let dir = test_support::out_dir("roundtrip-names");
    let gltf_path = dir.join("walk #1 ü.gltf");
    let (text, bin) = doc.to_gltf("walk #1 ü.bin").unwrap();
    std::fs::write(&gltf_path, &text).unwrap();
    std::fs::write(dir.join("walk #1 ü.bin"), &bin).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["buffers"][0]["uri"], "walk%20%231%20%C3%BC.bin");
    let load = folder_loader(&gltf_path);
    let im = import(text.as_bytes(), &load, &cinf, &ImportOptions::default()).unwrap();
    let back = encode_v0(&im[0].animation, Some(&cinf))
        .unwrap()
        .anim
        .decode(DecodeMode::Engine)
        .unwrap();
    assert_reproduces("walk #1 ü.gltf", &anim, &back);

    // The same file whose URI leaves the folder, directly or through a link, loads nothing.
    let outside = dir.join("outside");
    std::fs::create_dir_all(&outside).unwrap();
    std::fs::write(outside.join("x.bin"), &bin).unwrap();
    let inner = dir.join("inner");
    std::fs::create_dir_all(&inner).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(outside.join("x.bin"), inner.join("link.bin")).unwrap();
    for (uri, why) in [
        ("../outside/x.bin", "leaves the glTF's folder"),
        ("%2E%2E/outside/x.bin", "leaves the glTF's folder"),
        ("link.bin", "outside the glTF's folder"),
    ] {
        let mut j = json.clone();
        j["buffers"][0]["uri"] = uri.into();
        let e = import(
            j.to_string().as_bytes(),
            &folder_loader(&inner.join("a.gltf")),
            &cinf,
            &ImportOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains(why), "{uri}: {e}");
    }
    // A data: URI needs no loader.
    use base64::Engine as _;
    let mut j = json.clone();
    j["buffers"][0]["uri"] = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&bin)
    )
    .into();
    let im = import(
        j.to_string().as_bytes(),
        &no_files,
        &cinf,
        &ImportOptions::default(),
    )
    .unwrap();
    assert_eq!(im[0].animation.channels.len(), anim.channels.len());
}
