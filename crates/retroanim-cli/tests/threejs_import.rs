//! A second, independent consumer: three.js (GLTFLoader + AnimationMixer, in Node) loads our
//! GLB files and plays them. At the stored keys every joint must sit where `retroanim pose`
//! puts it; between keys three.js slerps the short way, which is `retroanim pose
//! --interpolation smooth` (the exporter enforces hemisphere continuity), so those must agree
//! too. Without Node or three.js the test says it did not run (and fails in CI, see
//! `test_support::clients`).
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::sample::key_times;
use retro_anim::{Anim, DecodeMode};
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;
use test_support::repo;

mod common;

use common::{ok, ok_json, out_dir};

/// At keys: f32 data through two evaluations.
const AT_KEYS: f64 = 1e-4;
/// Between keys: three.js's exact slerp against the engine's FastSinR/FastArcCosR slerp (and
/// its nlerp for keys closer than dot 0.95); measured below 1e-6 on these clips.
const BETWEEN_KEYS: f64 = 1e-4;

fn three(glb: &Path, times: &[String]) -> Option<serde_json::Value> {
    let what = "three.js check";
    let dir = test_support::clients::npm_package("tests/threejs", "three", what)?;
    let node = test_support::clients::node(what)?;
    let script = dir.join("pose.mjs");
    let out = Command::new(&node)
        .arg(&script)
        .arg(glb)
        .args(times)
        .output()
        .unwrap_or_else(|e| panic!("cannot run `{node}`: {e}"));
    assert!(
        out.status.success(),
        "\n\n*** three.js did not run (exit {:?}): {}\nRun .ci/install-deps.sh (npm ci in \
         tests/threejs). ***\n\n",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("THREEJS_RESULT "))
        .unwrap_or_else(|| panic!("no result from three.js: {stdout}"));
    Some(serde_json::from_str(line).unwrap())
}

#[test]
fn threejs_plays_our_glb_like_retroanim_pose() {
    let dir = out_dir("glb");
    let r = repo();
    let specs: [(&str, &str, &str, &[&str]); 4] = [
        (
            "tests-data/vectors/v2_mf_smooth.anim",
            "tests-data/vectors/v2_mf_smooth.cinf",
            "engine",
            &[],
        ),
        (
            "tests-data/vectors/v2_mf_gaps.anim",
            "tests-data/vectors/v2_mf_gaps.cinf",
            "engine",
            &[],
        ),
        (
            "tests-data/vectors/v2_mf_gaps.anim",
            "tests-data/vectors/v2_mf_gaps.cinf",
            "baked",
            &["--bake"],
        ),
        (
            "tests-data/vectors-character/humanoid_walk.anim",
            "tests-data/vectors-character/humanoid.cinf",
            "baked",
            &[],
        ),
    ];
    let (mut worst_keys, mut worst_between, mut compared) = (0.0f64, 0.0f64, 0usize);
    for (i, (a, c, mode, extra)) in specs.iter().enumerate() {
        let anim = r.join(a);
        let cinf = r.join(c);
        let glb = dir.join(format!("case{i}.glb"));
        let mut args = vec![
            "export-gltf",
            anim.to_str().unwrap(),
            "--skeleton",
            cinf.to_str().unwrap(),
            "-o",
            glb.to_str().unwrap(),
        ];
        if *mode == "engine" {
            args.push("--in-place");
        }
        args.extend(extra.iter());
        ok(&args);
        let decoded = Anim::parse(&std::fs::read(&anim).unwrap(), retro_anim::Game::Mp1)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        let keys = key_times(&decoded);
        let mids: Vec<f32> = keys.windows(2).map(|w| (w[0] + w[1]) / 2.0).collect();
        let doc = gltf::Gltf::from_slice(&std::fs::read(&glb).unwrap()).unwrap();
        let name_of: HashMap<u64, String> = doc
            .nodes()
            .filter_map(|n| {
                let ex: serde_json::Value =
                    serde_json::from_str(n.extras().as_ref()?.get()).ok()?;
                Some((ex["bone_id"].as_u64()?, n.name()?.to_string()))
            })
            .collect();
        for (times, interp, tol) in [(&keys, "engine", AT_KEYS), (&mids, "smooth", BETWEEN_KEYS)] {
            let times: Vec<String> = times.iter().map(|t| t.to_string()).collect();
            let Some(seen) = three(&glb, &times) else {
                return;
            };
            let mut pargs = vec![
                "pose",
                anim.to_str().unwrap(),
                "--skeleton",
                cinf.to_str().unwrap(),
                "--mode",
                mode,
                "--interpolation",
                interp,
            ];
            for t in &times {
                pargs.push("--time");
                pargs.push(t);
            }
            let posed = ok_json(&pargs);
            for (k, sample) in posed["samples"].as_array().unwrap().iter().enumerate() {
                for b in sample["bones"].as_array().unwrap() {
                    let name = &name_of[&b["id"].as_u64().unwrap()];
                    let p = &seen["bones"][name.as_str()][k];
                    // glTF (x, y, z) is Retro (x, −z, y).
                    let model = [
                        p[0].as_f64().unwrap(),
                        -p[2].as_f64().unwrap(),
                        p[1].as_f64().unwrap(),
                    ];
                    for (j, m) in model.iter().enumerate() {
                        let e = (m - b["model_translation"][j].as_f64().unwrap()).abs();
                        assert!(
                            e < tol,
                            "{} t={} bone {name}: three.js {model:?} vs pose {}",
                            glb.display(),
                            times[k],
                            b["model_translation"]
                        );
                        if interp == "engine" {
                            worst_keys = worst_keys.max(e);
                        } else {
                            worst_between = worst_between.max(e);
                        }
                        compared += 1;
                    }
                }
            }
        }
    }
    assert!(compared > 1000, "{compared}");
    eprintln!(
        "three.js: {compared} coordinates; largest difference {worst_keys:.3e} at keys, \
         {worst_between:.3e} between keys"
    );
}
