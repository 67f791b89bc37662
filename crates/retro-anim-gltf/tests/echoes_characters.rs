//! Echoes characters through the character pipeline: the MP2 PAK's resources read as MP2, the
//! ANCS's embedded event sets on the right clips and in the GLB extras, and the Warden's
//! skinned mesh, skinned by glTF's own rule from the file, at the vectors' positions.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::cmdl::Cmdl;
use retro_anim::pak::Pak;
use retro_anim::pose::PoseMode;
use retro_anim::Game;
use retro_anim_gltf::characters::{
    export_character_glb, list_characters, CharacterExportOptions, MeshKind, ResourceSet,
};
use serde_json::Value;
use test_support::gltf_skin::skin_glb;
use test_support::{out_dir, validator, vector_bytes};

const SET: &str = "vectors-echoes-character";
/// The README's tolerance for skinned positions.
const TOLERANCE: f64 = 1e-5;

fn echoes_set() -> ResourceSet {
    let pak = Pak::parse(&vector_bytes(SET, "characters.pak"), Game::Mp2).unwrap();
    ResourceSet::from_paks(vec![("characters.pak".into(), pak)])
}

fn json(name: &str) -> Value {
    serde_json::from_slice(&vector_bytes(SET, name)).unwrap()
}

/// (name, time in seconds) of every node of the vectors' event set `i`, sorted.
fn expected_events(i: usize) -> Vec<(String, f64)> {
    let ancs = json("characters.ancs.json");
    let set = &ancs["ancs"]["animation_set"]["event_sets"][i];
    let mut v: Vec<(String, f64)> = ["bool_nodes", "int32_nodes", "particle_nodes", "sound_nodes"]
        .iter()
        .flat_map(|k| set[*k].as_array().cloned().unwrap_or_default())
        .map(|n| {
            (
                n["name"].as_str().unwrap().to_string(),
                n["time"][0].as_f64().unwrap(),
            )
        })
        .collect();
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v
}

fn animation_extras(glb: &[u8]) -> Vec<(String, Value)> {
    let g = gltf::Gltf::from_slice(glb).unwrap();
    g.animations()
        .map(|a| {
            (
                a.name().unwrap().to_string(),
                serde_json::from_str(a.extras().as_ref().unwrap().get()).unwrap(),
            )
        })
        .collect()
}

#[test]
fn mp2_characters_list_with_their_ancs_event_sets() {
    let set = echoes_set();
    assert_eq!(
        set.game_of(retro_anim_gltf::characters::kind::ANCS, 0xA0C5_0002),
        Some(Game::Mp2)
    );
    let list = list_characters(&set);
    assert!(list.failures.is_empty(), "{:?}", list.failures);
    let names: Vec<&str> = list.characters.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["Warden", "Mote"]);
    // Each clip carries the event set of the meta-animation its name comes from.
    let clips: Vec<(&str, u32, Option<u32>)> = list
        .characters
        .iter()
        .flat_map(|c| &c.clips)
        .map(|k| {
            (
                k.name.as_str(),
                k.anim,
                k.event_set.as_ref().map(|e| e.meta_index),
            )
        })
        .collect();
    assert_eq!(
        clips,
        [
            ("Walk", 0xA1E2_0001, Some(0)),
            ("Turn", 0xA1E2_0002, Some(1)),
            ("Float", 0xA1E2_0003, Some(2)),
            ("Idle_1", 0xA1E2_0001, Some(4)),
        ]
    );
}

#[test]
fn mp2_event_sets_reach_the_glb_extras() {
    let set = echoes_set();
    let list = list_characters(&set);
    let meta = [("Walk", 0), ("Turn", 1), ("Float", 2), ("Idle_1", 4)];
    let mut seen = 0;
    for c in &list.characters {
        let e = export_character_glb(&set, c, &CharacterExportOptions::default());
        assert!(e.failures.is_empty(), "{:?}", e.failures);
        assert_eq!(e.mesh, MeshKind::Model, "{}", c.name);
        for (name, extras) in animation_extras(e.glb.as_ref().unwrap()) {
            let i = meta.iter().find(|(n, _)| *n == name).unwrap().1;
            assert_eq!(
                extras["events_source"],
                format!("A0C50002.ANCS#event_set_{i}")
            );
            let mut got: Vec<(String, f64)> = extras["events"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| {
                    (
                        v["name"].as_str().unwrap().to_string(),
                        v["time"]["seconds"].as_f64().unwrap(),
                    )
                })
                .collect();
            got.sort_by(|a, b| a.partial_cmp(b).unwrap());
            assert_eq!(got, expected_events(i), "{name}");
            // MP2 roots motion on bone 0.
            assert_eq!(extras["root_motion_bone"], 0);
            seen += 1;
        }
    }
    assert_eq!(seen, 4);
}

#[test]
fn the_warden_glb_skins_to_the_vector_positions() {
    let set = echoes_set();
    let list = list_characters(&set);
    let warden = &list.characters[0];
    let opts = CharacterExportOptions {
        only: Some(vec![0xA1E2_0001]),
        // The vector poses as the engine: bone 0 (root motion) not posed.
        in_place: true,
        ..CharacterExportOptions::default()
    };
    let e = export_character_glb(&set, warden, &opts);
    assert!(e.warnings.is_empty(), "{:?}", e.warnings);
    let dir = out_dir("echoes-warden-glb");
    let path = dir.join("Warden.glb");
    std::fs::write(&path, e.glb.unwrap()).unwrap();
    validator::assert_valid(std::slice::from_ref(&path), &[]);

    let vector = json("warden_walk.skin.json");
    let times: Vec<f32> = vector["times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap() as f32)
        .collect();
    let skinned = skin_glb(&path, "Walk", &times);
    let cmdl = Cmdl::parse(&vector_bytes(SET, "warden.cmdl"), Game::Mp2).unwrap();
    let surfaces = test_support::gltf_skin::drawn_surfaces(&cmdl);
    assert_eq!(skinned.len(), surfaces.len(), "one primitive per surface");
    let mut covered = std::collections::BTreeSet::new();
    let mut worst = 0.0f64;
    for (prim, surface) in skinned.iter().zip(&surfaces) {
        assert_eq!(prim.len(), surface.vertices.len());
        for (v, sv) in prim.iter().zip(&surface.vertices) {
            // File axes are Y up: (x, y, z) here is Retro's (x, -z, y).
            let [x, y, z] = v.bind;
            assert_eq!([x, -z, y], sv.position, "vertex order follows Cmdl::mesh");
            let p = sv.position_index as usize;
            covered.insert(p);
            for (ti, posed) in v.posed.iter().enumerate() {
                let want = &vector["vertices"][ti][p];
                let got = [posed[0], -posed[2], posed[1]];
                for c in 0..3 {
                    let d = (got[c] - want[c].as_f64().unwrap()).abs();
                    worst = worst.max(d);
                    assert!(
                        d <= TOLERANCE,
                        "time {}: position {p}: {got:?} vs {want}",
                        times[ti]
                    );
                }
            }
        }
    }
    // Every position a triangle uses was compared (the vector lists all of them).
    let used: std::collections::BTreeSet<usize> = surfaces
        .iter()
        .flat_map(|s| {
            s.triangles
                .iter()
                .flatten()
                .map(|&i| s.vertices[i as usize].position_index as usize)
        })
        .collect();
    assert_eq!(covered, used);
    assert!(used.len() as u64 <= vector["vertex_count"].as_u64().unwrap());
    eprintln!("Warden walk: worst skinned difference {worst:e}");
}

#[test]
fn every_echoes_clip_skins_like_the_engine_in_both_modes() {
    use retro_anim::cinf::Cinf;
    use retro_anim::cskr::{bone_transforms, Cskr};
    use retro_anim::pose::pose;
    use retro_anim::sample::{key_times, Interpolation};
    use retro_anim::{Anim, DecodeMode};
    let set = echoes_set();
    let list = list_characters(&set);
    let dir = out_dir("echoes-clips-glb");
    let mut checked = 0;
    for mode in [PoseMode::Engine, PoseMode::Baked] {
        for c in &list.characters {
            let lower = c.name.to_ascii_lowercase();
            let cinf =
                Cinf::parse(&vector_bytes(SET, &format!("{lower}.cinf")), Game::Mp2).unwrap();
            let cmdl =
                Cmdl::parse(&vector_bytes(SET, &format!("{lower}.cmdl")), Game::Mp2).unwrap();
            let cskr =
                Cskr::parse(&vector_bytes(SET, &format!("{lower}.cskr")), Game::Mp2).unwrap();
            let opts = CharacterExportOptions {
                in_place: mode == PoseMode::Engine,
                ..CharacterExportOptions::default()
            };
            let e = export_character_glb(&set, c, &opts);
            let path = dir.join(format!("{}_{mode:?}.glb", c.name));
            std::fs::write(&path, e.glb.unwrap()).unwrap();
            let surfaces = test_support::gltf_skin::drawn_surfaces(&cmdl);
            for clip in &c.clips {
                let bytes = set
                    .get(retro_anim_gltf::characters::kind::ANIM, clip.anim)
                    .unwrap();
                let anim = Anim::parse(&bytes, Game::Mp2)
                    .unwrap()
                    .decode(DecodeMode::Engine)
                    .unwrap();
                let times = key_times(&anim);
                let skinned = skin_glb(&path, &clip.name, &times);
                for (ti, &t) in times.iter().enumerate() {
                    let engine = cskr.skin_positions(
                        &cmdl.positions,
                        &cinf,
                        &bone_transforms(&pose(&anim, &cinf, t, mode, Interpolation::Engine)),
                    );
                    for (prim, surface) in skinned.iter().zip(&surfaces) {
                        for (v, sv) in prim.iter().zip(&surface.vertices) {
                            let p = &v.posed[ti];
                            let got = [p[0], -p[2], p[1]];
                            let want = engine[sv.position_index as usize];
                            for k in 0..3 {
                                let d = (got[k] - f64::from(want[k])).abs();
                                assert!(
                                    d <= TOLERANCE,
                                    "{} {} {mode:?} t={t}: {got:?} vs {want:?}",
                                    c.name,
                                    clip.name
                                );
                            }
                        }
                    }
                }
                checked += 1;
            }
        }
    }
    // Warden: Walk, Turn; Mote: Float, Idle_1; in two modes.
    assert_eq!(checked, 8);
}
