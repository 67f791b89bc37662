//! `retroanim extract` over archives: the character/animation index of the vectors, valid
//! GLBs with the right animation names, and a broken resource that does not stop the rest.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use test_support::validator;

use test_support::character_pak::character_pak;

use retro_anim::pak::{Compression, Pak};
use serde_json::Value;
use std::path::Path;

mod common;

use common::{chars, failing_report, ok, ok_with_stderr, out_dir, run};

fn json_file(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn glb_animation_names(p: &Path) -> Vec<String> {
    let g = gltf::Gltf::from_slice(&std::fs::read(p).unwrap()).unwrap();
    g.animations()
        .map(|a| a.name().unwrap_or("").to_string())
        .collect()
}

#[test]
fn extract_reproduces_the_vector_index_with_valid_glbs() {
    let dir = out_dir("vector");
    ok(&[
        "extract",
        chars("characters.pak").to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    let got = json_file(&dir.join("index.json"));
    let want = json_file(&chars("characters.pak.json"));
    let gc = got["characters"].as_array().unwrap();
    let wc = want["characters"].as_array().unwrap();
    assert_eq!(gc.len(), wc.len());
    for (g, w) in gc.iter().zip(wc) {
        for key in ["name", "skeleton", "model", "skin", "animations"] {
            assert_eq!(g[key], w[key], "{key}");
        }
    }
    let ga = got["anims"].as_array().unwrap();
    let wa = want["anims"].as_array().unwrap();
    assert_eq!(ga.len(), wa.len());
    for (g, w) in ga.iter().zip(wa) {
        for key in ["id", "format_version", "duration"] {
            assert_eq!(g[key], w[key], "{key}");
        }
    }
    assert_eq!(got["failures"], serde_json::json!([]));
    // One GLB per character, its animations named after the character's animations.
    let humanoid = dir.join("Humanoid.glb");
    let drone = dir.join("Drone.glb");
    assert_eq!(glb_animation_names(&humanoid), vec!["Walk", "Wave"]);
    assert_eq!(glb_animation_names(&drone), vec!["Hover", "Twitch"]);
    validator::assert_valid(&[humanoid, drone], &[]);
}

/// The characters' PAK (without the drone's model, so it gets the bone mesh), stored and
/// compressed entries mixed; with `corrupt`, the drone's hover animation is cut short.
fn synthetic_pak(corrupt: bool) -> Vec<u8> {
    character_pak(
        |id, mut d| match id {
            0xC0D1_0002 | 0xC5E1_0002 => None,
            // A bitstream that ends early: the ANIM fails to parse.
            0xA1E0_0003 if corrupt => {
                d.truncate(d.len() - 40);
                Some(d)
            }
            _ => Some(d),
        },
        |id| {
            if id % 2 == 0 {
                Compression::Zlib
            } else {
                Compression::Stored
            }
        },
    )
}

#[test]
fn a_broken_resource_is_reported_and_the_rest_extracted() {
    let dir = out_dir("broken");
    let pak = dir.join("synthetic.pak");
    std::fs::write(&pak, synthetic_pak(true)).unwrap();
    let out_path = dir.join("out");
    let out = run(&[
        "extract",
        pak.to_str().unwrap(),
        "-o",
        out_path.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "a failure must show in the exit status"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("A1E00003"), "{err}");
    let index = json_file(&out_path.join("index.json"));
    let failures = index["failures"].as_array().unwrap();
    assert_eq!(failures.len(), 1, "{failures:?}");
    assert!(
        failures[0].as_str().unwrap().contains("Drone")
            && failures[0].as_str().unwrap().contains("A1E00003")
    );
    // Both characters still come out; the drone with only the animation that survived.
    assert_eq!(
        glb_animation_names(&out_path.join("Humanoid.glb")),
        vec!["Walk", "Wave"]
    );
    assert_eq!(
        glb_animation_names(&out_path.join("Drone.glb")),
        vec!["Twitch"]
    );
    validator::assert_valid(
        &[out_path.join("Humanoid.glb"), out_path.join("Drone.glb")],
        &[],
    );

    // `verify` on the archive names the broken resource and keeps checking the others.
    let text = failing_report(&["verify", pak.to_str().unwrap()]);
    assert!(
        text.contains("error [resource-parse]") && text.contains("ANIM 0xA1E00003"),
        "{text}"
    );
    assert!(
        text.contains("ANIM 0xA1E00001"),
        "the other resources are still checked: {text}"
    );

    // `stats` counts it as unreadable, names it on stderr and fails; the others are counted.
    let out = run(&["stats", "--json", "-q", pak.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("ANIM 0xA1E00003"), "{err}");
    let st: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (st["anims"].as_u64(), st["unreadable"].as_u64()),
        (Some(3), Some(1))
    );

    // The same archive intact extracts cleanly, and rewrites byte for byte.
    let good = dir.join("good.pak");
    let bytes = synthetic_pak(false);
    assert_eq!(
        Pak::parse(&bytes, retro_anim::Game::Mp1).unwrap().write(),
        bytes
    );
    std::fs::write(&good, &bytes).unwrap();
    let out2 = dir.join("out2");
    ok(&[
        "extract",
        good.to_str().unwrap(),
        "-o",
        out2.to_str().unwrap(),
    ]);
    assert_eq!(
        glb_animation_names(&out2.join("Drone.glb")),
        vec!["Hover", "Twitch"]
    );
}

#[test]
fn export_warnings_reach_the_index_and_stderr() {
    // A skin rule whose weights sum to 0.9: exported normalised, with a warning (the engine
    // uses weights as stored), and the extract still succeeds.
    let mut skin = retro_anim::cskr::Cskr::parse(
        &std::fs::read(chars("humanoid.cskr")).unwrap(),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    skin.rules[0].weights[0].weight *= 0.9;
    let skin_bytes = skin.write();
    let bytes = character_pak(
        |id, d| match id {
            0xC5E1_0001 => Some(skin_bytes.clone()),
            0xC0D1_0002 | 0xC5E1_0002 => None,
            _ => Some(d),
        },
        |_| Compression::Zlib,
    );
    let dir = out_dir("warnings");
    let pak = dir.join("w.pak");
    std::fs::write(&pak, bytes).unwrap();
    let out = dir.join("out");
    let (_, stderr) = ok_with_stderr(&[
        "extract",
        pak.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let index = json_file(&out.join("index.json"));
    let warnings = index["warnings"].as_array().unwrap();
    assert!(!warnings.is_empty());
    assert!(
        warnings
            .iter()
            .all(|w| w.as_str().unwrap().starts_with("Humanoid: ")),
        "{warnings:?}"
    );
    assert!(stderr.contains("warning: Humanoid"), "{stderr}");
    assert_eq!(index["failures"], serde_json::json!([]));
    validator::assert_valid(&[out.join("Humanoid.glb")], &[]);
}
