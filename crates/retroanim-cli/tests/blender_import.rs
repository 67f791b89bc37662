//! The modder's client: Debian's Blender imports our GLB (and .gltf) files with its own glTF add-on (an
//! explicit bone heuristic each time), steps to every keyed time and reports each bone's
//! world-space head; those must equal `retroanim pose`'s model-space joint positions within
//! 1e-4 model units. Blender's importer undoes the exporter's Y-up swizzle, so its world
//! coordinates are Retro's Z-up model coordinates. One case is an Echoes (MP2) clip with scale
//! channels, compared with the pose's animated-scale positions (`model_translation_scaled`).
//!
//! One Blender run checks every file and heuristic (Blender's start-up dominates). If Blender
//! cannot run, the test says so (and fails in CI, see `test_support::clients`).
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use test_support::{repo, validator};

use retro_anim::sample::key_times;
use retro_anim::{Anim, DecodeMode};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

mod common;

use common::{ok, ok_json, out_dir};

const TOLERANCE: f64 = 1e-4;
const HEURISTICS: &str = "TEMPERANCE,BLENDER,FORTUNE";

struct Case {
    anim: PathBuf,
    cinf: PathBuf,
    mode: &'static str,
    glb: PathBuf,
    /// Keyed times as the shortest text that reads back as the same f32 (what the glTF holds).
    times: Vec<String>,
}

#[test]
fn blender_imports_our_glb_and_poses_every_bone_like_retroanim_pose() {
    let dir = out_dir("glb");
    let r = repo();
    // A smooth v2 clip (engine mode), a v2 clip with bitmap gaps, a walk with bone 3 root
    // motion exported as its own channel (baked mode), the gaps clip baked at every frame
    // into a .gltf with its buffer beside it, and an Echoes clip with scale channels (below).
    const VEC: &str = "tests-data/vectors";
    const CHR: &str = "tests-data/vectors-character";
    let mp2 = uniform_scale_mp2(&dir);
    let specs = [
        (
            r.join(VEC).join("v2_mf_smooth.anim"),
            r.join(VEC).join("v2_mf_smooth.cinf"),
            "engine",
            "glb",
            false,
        ),
        (
            r.join(VEC).join("v2_mf_gaps.anim"),
            r.join(VEC).join("v2_mf_gaps.cinf"),
            "engine",
            "glb",
            false,
        ),
        (
            r.join(CHR).join("humanoid_walk.anim"),
            r.join(CHR).join("humanoid.cinf"),
            "baked",
            "glb",
            false,
        ),
        (
            r.join(VEC).join("v2_mf_gaps.anim"),
            r.join(VEC).join("v2_mf_gaps.cinf"),
            "baked",
            "gltf",
            true,
        ),
        (
            mp2,
            r.join("tests-data/vectors-echoes/v2_scale.cinf"),
            "baked",
            "glb",
            false,
        ),
    ];
    let mut cases = Vec::new();
    for (i, (anim, cinf, mode, ext, bake)) in specs.into_iter().enumerate() {
        let glb = dir.join(format!("case{i}.{ext}"));
        let mut args = vec![
            "export-gltf",
            anim.to_str().unwrap(),
            "--skeleton",
            cinf.to_str().unwrap(),
            "-o",
            glb.to_str().unwrap(),
        ];
        if mode == "engine" {
            args.push("--in-place");
        }
        if bake {
            args.push("--bake");
        }
        ok(&args);
        let bytes = std::fs::read(&anim).unwrap();
        let game = retro_anim::detect::detect_game(&bytes, retro_anim::detect::Format::Anim);
        let decoded = Anim::parse(&bytes, game)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        // The sampler inputs: the stored keys, or every frame slot when baked.
        let keyed = if bake {
            retro_anim_gltf::every_frame_times(&decoded)
        } else {
            key_times(&decoded)
        };
        let times = keyed.iter().map(|t| t.to_string()).collect();
        cases.push(Case {
            anim,
            cinf,
            mode,
            glb,
            times,
        });
    }
    validator::assert_valid(
        &cases.iter().map(|c| c.glb.clone()).collect::<Vec<_>>(),
        &[],
    );

    let Some(blender) = test_support::clients::blender("Blender import check") else {
        return;
    };
    let script = r.join("tests/blender/check_import.py");
    let mut args: Vec<std::ffi::OsString> = vec!["--heuristic".into(), HEURISTICS.into()];
    for c in &cases {
        args.push(c.glb.clone().into());
        args.extend(c.times.iter().map(Into::into));
    }
    let stdout = test_support::clients::run_blender(&blender, &script, &args);
    let results = test_support::clients::result_lines(&stdout, "RETROANIM_RESULT ");
    let heuristics: Vec<&str> = HEURISTICS.split(',').collect();
    assert_eq!(results.len(), cases.len() * heuristics.len(), "{stdout}");

    let mut worst = 0.0f64;
    let mut compared = 0usize;
    let mut scaled_bones = 0usize;
    for c in &cases {
        // Bone names in the file, by bone id.
        let doc = gltf::Gltf::open(&c.glb).unwrap();
        let name_of: HashMap<u64, String> = doc
            .nodes()
            .filter_map(|n| {
                let ex: serde_json::Value =
                    serde_json::from_str(n.extras().as_ref()?.get()).ok()?;
                Some((ex["bone_id"].as_u64()?, n.name()?.to_string()))
            })
            .collect();
        let mut args = vec![
            "pose",
            c.anim.to_str().unwrap(),
            "--skeleton",
            c.cinf.to_str().unwrap(),
            "--mode",
            c.mode,
        ];
        for t in &c.times {
            args.push("--time");
            args.push(t);
        }
        let posed = ok_json(&args);
        for h in &heuristics {
            let res = results
                .iter()
                .find(|r| r["file"] == c.glb.to_str().unwrap() && r["heuristic"] == *h)
                .unwrap_or_else(|| panic!("no result for {} {h}", c.glb.display()));
            assert_eq!(res["fps"], 30, "scene fps from the extras");
            let bones = res["bones"].as_object().unwrap();
            assert_eq!(bones.len(), name_of.len(), "one Blender bone per joint");
            for (k, sample) in posed["samples"].as_array().unwrap().iter().enumerate() {
                for b in sample["bones"].as_array().unwrap() {
                    let name = &name_of[&b["id"].as_u64().unwrap()];
                    let got = &bones[name.as_str()][k];
                    // With MP2 scale channels the file carries the engine's animated scale:
                    // the joints sit where its scaled pose puts them.
                    let want = match &b["model_translation_scaled"] {
                        serde_json::Value::Null => &b["model_translation"],
                        scaled => {
                            scaled_bones += 1;
                            scaled
                        }
                    };
                    for i in 0..3 {
                        let e = (got[i].as_f64().unwrap() - want[i].as_f64().unwrap()).abs();
                        assert!(
                            e < TOLERANCE,
                            "{} {h} t={} bone {name}: Blender {got} vs pose {want}",
                            c.glb.display(),
                            c.times[k],
                        );
                        worst = worst.max(e);
                        compared += 1;
                    }
                }
            }
        }
    }
    assert!(compared > 1000, "{compared} coordinates compared");
    assert!(
        scaled_bones > 0,
        "the Echoes case is posed with animated scale"
    );
    eprintln!(
        "Blender {} (glTF add-on {}): {compared} coordinates within {TOLERANCE}; largest difference {worst:.3e}",
        results[0]["blender"], results[0]["gltf_addon"]
    );
}

/// `v2_scale` of the Echoes vectors with each scale key made uniform (x for all three axes),
/// re-encoded as an MP2 ANIM by `retroanim encode`: glTF's inherited scale is the engine's
/// animated-scale rule exactly when scales are uniform, and bone 1's scale moves its children.
fn uniform_scale_mp2(dir: &Path) -> PathBuf {
    let src = repo().join("tests-data/vectors-echoes/v2_scale.anim");
    let mut doc = ok_json(&["dump", src.to_str().unwrap()]);
    assert_eq!(doc["game"], "mp2");
    let mut scaled = 0;
    for bone in doc["bones"].as_array_mut().unwrap() {
        if let Some(keys) = bone["scale"].as_array_mut() {
            for k in keys.iter_mut() {
                let x = k[0].clone();
                *k = serde_json::json!([x, x, x]);
            }
            scaled += 1;
        }
    }
    assert!(scaled >= 3, "{scaled} scaled bones");
    let json = dir.join("uniform_scale_mp2.json");
    std::fs::write(&json, serde_json::to_string(&doc).unwrap()).unwrap();
    let anim = dir.join("uniform_scale_mp2.anim");
    ok(&[
        "encode",
        json.to_str().unwrap(),
        "-o",
        anim.to_str().unwrap(),
    ]);
    anim
}
