//! An Echoes character extracted by `retroanim extract`, imported by Blender headless (the
//! modder's client): the depsgraph-evaluated mesh at keyed times equals the engine's MP2
//! skinning of the same pose (1e-4), and in the engine's own mode (bone 0 not posed) the
//! vectors' `warden_walk.skin.json`.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::cinf::Cinf;
use retro_anim::cmdl::Cmdl;
use retro_anim::cskr::{bone_transforms, Cskr};
use retro_anim::pose::{pose, PoseMode};
use retro_anim::sample::Interpolation;
use retro_anim::{Anim, DecodeMode, Game};
use serde_json::Value;
use test_support::gltf_skin::{client_vertex_positions, closest, xyz};
use test_support::{repo, vector, vector_bytes};

mod common;

use common::{ok, out_dir};

const SET: &str = "vectors-echoes-character";
/// Blender's f32 armature deformation after its own bind-pose reconstruction.
const BLENDER_TOLERANCE: f64 = 1e-4;

/// How the file was exported: baked root motion, or the engine's pose (root not posed), as its
/// animation extras say.
fn mode_of(extras: &Value) -> PoseMode {
    let baked = extras["pose_mode"] == "baked" || extras["in_place"] == Value::Bool(false);
    if baked {
        PoseMode::Baked
    } else {
        PoseMode::Engine
    }
}

#[test]
fn blender_skins_an_extracted_echoes_character_like_the_engine() {
    let dir = out_dir("extract");
    ok(&[
        "extract",
        vector(SET, "characters.pak").to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "-q",
    ]);
    let glb = dir.join("Warden.glb");
    let g = gltf::Gltf::open(&glb).unwrap();
    let modes: Vec<(String, PoseMode)> = g
        .animations()
        .map(|a| {
            let extras: Value = serde_json::from_str(a.extras().as_ref().unwrap().get()).unwrap();
            (a.name().unwrap().to_string(), mode_of(&extras))
        })
        .collect();
    let names: Vec<&str> = modes.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["Walk", "Turn"]);

    let Some(blender) = test_support::clients::blender("Blender Echoes skinning check") else {
        return;
    };
    let vector_json: Value =
        serde_json::from_slice(&vector_bytes(SET, "warden_walk.skin.json")).unwrap();
    let times: Vec<f32> = vector_json["times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap() as f32)
        .collect();
    let mut args: Vec<std::ffi::OsString> = vec![
        "--heuristic".into(),
        "TEMPERANCE,BLENDER".into(),
        glb.clone().into(),
    ];
    args.extend(times.iter().map(|t| t.to_string().into()));
    let stdout = test_support::clients::run_blender(
        &blender,
        &repo().join("tests/blender/check_skinned.py"),
        &args,
    );
    let results = test_support::clients::result_lines(&stdout, "RETROANIM_SKIN ");
    assert_eq!(
        results.len(),
        2 * 2,
        "2 animations × 2 bone heuristics: {stdout}"
    );

    let cinf = Cinf::parse(&vector_bytes(SET, "warden.cinf"), Game::Mp2).unwrap();
    let cmdl = Cmdl::parse(&vector_bytes(SET, "warden.cmdl"), Game::Mp2).unwrap();
    let cskr = Cskr::parse(&vector_bytes(SET, "warden.cskr"), Game::Mp2).unwrap();
    let mut worst = 0.0f64;
    let mut compared = 0usize;
    let mut vector_compared = 0usize;
    // Only the file's first animation: when Blender switches actions, a bone the next action
    // does not key (the Turn's untranslated channels) keeps the pose the previous one left,
    // which is Blender's action switching, not the file; glTF resets it, as the Rust
    // skinning of every clip checks (retro-anim-gltf tests/echoes_characters.rs).
    for r in results.iter().filter(|r| r["animation"] == names[0]) {
        let name = r["animation"].as_str().unwrap();
        let mode = modes.iter().find(|(n, _)| n == name).unwrap().1;
        let file = match name {
            "Walk" => "warden_walk.anim",
            _ => "warden_turn.anim",
        };
        let anim = Anim::parse(&vector_bytes(SET, file), Game::Mp2)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        let label = format!("{name} {}", r["heuristic"]);
        let candidates = client_vertex_positions(r["rest"].as_array().unwrap(), &cmdl, &label);
        let posed = r["posed"].as_array().unwrap();
        assert_eq!(posed.len(), times.len());
        for (ti, &t) in times.iter().enumerate() {
            let bones = bone_transforms(&pose(&anim, &cinf, t, mode, Interpolation::Engine));
            let engine = cskr.skin_positions(&cmdl.positions, &cinf, &bones);
            let want_vector =
                (name == "Walk" && mode == PoseMode::Engine).then(|| &vector_json["vertices"][ti]);
            for (k, cand) in candidates.iter().enumerate() {
                let got = xyz(&posed[ti][k]);
                let e = closest(got, cand, |p| engine[p].map(f64::from));
                assert!(
                    e < BLENDER_TOLERANCE,
                    "{label} t={t} vertex {k} (positions {cand:?}): Blender {got:?} vs engine {:?}",
                    engine[cand[0] as usize]
                );
                worst = worst.max(e);
                compared += 1;
                if let Some(v) = want_vector {
                    let e = closest(got, cand, |p| xyz(&v[p]));
                    assert!(
                        e < BLENDER_TOLERANCE,
                        "{label} t={t} vertex {k}: vs skin.json"
                    );
                    vector_compared += 1;
                }
            }
        }
    }
    assert!(compared >= 2 * 4 * 28, "{compared} vertices compared");
    eprintln!(
        "Blender {}: {compared} skinned Warden vertices within {BLENDER_TOLERANCE} of the engine ({vector_compared} also against skin.json); largest difference {worst:.3e}",
        results[0]["blender"]
    );
}
