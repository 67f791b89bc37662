//! `retroanim recompress --game mp2` and `retroanim encode` of Metroid Prime 2 animations, run
//! the way a user does on the Echoes vectors: the outputs are MP2 files (version 2 and 0) that
//! `retroanim verify --game mp2` accepts, within the budgets the JSON report states.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::{Anim, DecodeMode, Game};
use std::path::{Path, PathBuf};
use test_support::{manifest_cases, vector};

mod common;

use common::{error_line, ok, ok_json, out_dir};

const SET: &str = "vectors-echoes";

/// The well-formed ANIM inputs of the MP2 vectors.
fn inputs() -> Vec<(String, PathBuf)> {
    manifest_cases(SET)
        .iter()
        .filter(|c| !matches!(c["kind"].as_str(), Some("malformed") | Some("cinf")))
        .map(|c| {
            (
                c["name"].as_str().unwrap().to_string(),
                vector(SET, c["files"]["input"].as_str().unwrap()),
            )
        })
        .collect()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn recompress_game_mp2_writes_mp2_files_within_budget() {
    let dir = out_dir("recompress");
    let inputs = inputs();
    assert!(inputs.len() >= 8);
    for (name, input) in &inputs {
        for version in ["2", "0"] {
            let out = dir.join(format!("{name}.v{version}.anim"));
            let r = ok_json(&[
                "recompress",
                path(input),
                "-o",
                path(&out),
                "--game",
                "mp2",
                "--version",
                version,
                "--json",
            ]);
            assert!(
                r["max_rotation_error_deg"].as_f64().unwrap() <= 0.05,
                "{name}: {r}"
            );
            assert!(
                r["max_translation_error"].as_f64().unwrap() <= 0.0005,
                "{name}: {r}"
            );
            if let Some(s) = r["max_scale_error"].as_f64() {
                assert!(s <= 0.0005, "{name}: {r}");
            }
            // An MP2 file: the MP2 reader takes it (the game detected from the content, too),
            // and `verify` finds no errors.
            let bytes = std::fs::read(&out).unwrap();
            let anim = Anim::parse(&bytes, Game::Mp2).unwrap();
            assert_eq!(anim.game(), Game::Mp2);
            assert_eq!(anim.version().to_string(), version);
            assert_eq!(anim.write(), bytes, "{name}: rewrite");
            ok(&["verify", path(&out), "--game", "mp2"]);
            if version == "2" {
                ok(&["verify", path(&out)]);
            }
            // Scale survives: every scaled bone of the input is scaled in the output.
            let want = Anim::parse(&std::fs::read(input).unwrap(), Game::Mp2)
                .unwrap()
                .decode(DecodeMode::Engine)
                .unwrap();
            let got = anim.decode(DecodeMode::Engine).unwrap();
            for c in want.channels.iter().filter(|c| {
                c.scales
                    .as_ref()
                    .is_some_and(|s| s.iter().any(|v| *v != [1.0; 3]))
            }) {
                let g = got.channel(c.bone_id).unwrap();
                assert!(g.scales.is_some(), "{name} v{version}: bone {}", c.bone_id);
            }
        }
    }
}

#[test]
fn encode_of_an_mp2_dump_writes_mp2_and_the_scale_budget_is_a_flag() {
    let dir = out_dir("encode");
    let input = vector(SET, "v2_scale.anim");
    let json = dir.join("scale.json");
    let text = ok(&["dump", path(&input), "--game", "mp2"]);
    std::fs::write(&json, text).unwrap();
    let out = dir.join("scale.anim");
    let report = ok(&[
        "encode",
        path(&json),
        "-o",
        path(&out),
        "--max-scale-error",
        "0.01",
    ]);
    assert!(
        report.contains("scaleMult") && report.contains("scale error"),
        "{report}"
    );
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(Anim::parse(&bytes, Game::Mp2).unwrap().game(), Game::Mp2);
    ok(&["verify", path(&out), "--game", "mp2"]);
    // A scale budget far below what 16 bits can hold for this clip is refused, naming the
    // floor, and nothing is written.
    let never = dir.join("never.anim");
    let err = error_line(&[
        "encode",
        path(&json),
        "-o",
        path(&never),
        "--max-scale-error",
        "1e-9",
        "--keep-all-frames",
    ]);
    assert!(err.contains("floor") && err.contains("scale"), "{err}");
    assert!(!never.exists());
    // `--game mp1` on the same JSON writes Metroid Prime's layout instead (no scale).
    let mp1 = dir.join("mp1.anim");
    ok(&["encode", path(&json), "-o", path(&mp1), "--game", "mp1"]);
    let a = Anim::parse(&std::fs::read(&mp1).unwrap(), Game::Mp1).unwrap();
    assert_eq!(a.game(), Game::Mp1);
    ok(&["verify", path(&mp1), "--game", "mp1"]);
}

/// Angle of the rotation between two quaternions (normalised first), in degrees, from the chord
/// between them: `acos` of the dot product loses all precision near 1.
fn angle_deg(a: [f32; 4], b: [f32; 4]) -> f64 {
    let unit = |q: [f32; 4]| {
        let q = q.map(f64::from);
        let n = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        q.map(|c| c / n)
    };
    let (a, mut b) = (unit(a), unit(b));
    if (0..4).map(|i| a[i] * b[i]).sum::<f64>() < 0.0 {
        b = b.map(|c| -c);
    }
    let chord = (0..4).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt();
    4.0 * (chord / 2.0).asin().to_degrees()
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f64 {
    (0..3)
        .map(|i| (f64::from(a[i]) - f64::from(b[i])).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// An Echoes clip with scale channels out to glTF and back with default flags: the skeleton's
/// game makes the result an MP2 ANIM, which verifies, and which the engine samples within the
/// default budgets of the original at every original key, rotations, translations and scales.
#[test]
fn import_gltf_on_an_mp2_skeleton_round_trips_an_echoes_clip_with_scale() {
    let dir = out_dir("import-gltf");
    let (anim, cinf) = (vector(SET, "v2_scale.anim"), vector(SET, "v2_scale.cinf"));
    let glb = dir.join("scale.glb");
    let back = dir.join("scale.anim");
    ok(&[
        "export-gltf",
        path(&anim),
        "--skeleton",
        path(&cinf),
        "-o",
        path(&glb),
    ]);
    ok(&[
        "import-gltf",
        path(&glb),
        "--skeleton",
        path(&cinf),
        "-o",
        path(&back),
    ]);
    let bytes = std::fs::read(&back).unwrap();
    assert_eq!(
        retro_anim::detect::detect_game(&bytes, retro_anim::detect::Format::Anim),
        Game::Mp2
    );
    ok(&["verify", path(&back)]);
    let want = Anim::parse(&std::fs::read(&anim).unwrap(), Game::Mp2)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let got = Anim::parse(&bytes, Game::Mp2)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    use retro_anim::sample::{key_times, sample, Interpolation};
    let (mut rot, mut tr, mut sc, mut scaled) = (0.0f64, 0.0f64, 0.0f64, 0);
    for t in key_times(&want) {
        let w = sample(&want, t, Interpolation::Engine);
        let g = sample(&got, t, Interpolation::Engine);
        for ws in &w {
            let gs = g.iter().find(|s| s.bone_id == ws.bone_id).unwrap();
            rot = rot.max(angle_deg(ws.rotation, gs.rotation));
            if let (Some(a), Some(b)) = (ws.translation, gs.translation) {
                tr = tr.max(dist(a, b));
            }
            if let Some(a) = ws.scale {
                let b = gs.scale.unwrap_or([1.0; 3]);
                sc = sc.max(dist(a, b));
                scaled += 1;
            }
        }
    }
    assert!(scaled > 0);
    // The budgets, up to the float32 rounding of the measurement.
    assert!(rot <= 0.05 + 1e-4, "rotation {rot}°");
    assert!(tr <= 0.0005 + 1e-6, "translation {tr}");
    assert!(sc <= 0.0005 + 1e-6, "scale {sc}");
}
