//! Reads the motion clips of `tests-data/motion/` (the canonical JSON that `retroanim dump`
//! prints), for the encoder's test, benchmark and bench commands. The bench commands take
//! another folder of clips as their argument ([`use_dir_from_args`]: its `manifest.json`, or
//! else every `.json` file in it), so that they measure any clip set the same way.

use retro_anim::encode::{EncodeOptions, Encoded, VectorNorm};
use retro_anim::{Animation, Channel};
use serde_json::Value;
use std::path::PathBuf;
use std::sync::OnceLock;

static DIR: OnceLock<PathBuf> = OnceLock::new();

/// Reads the clips from the folder given as the program's first argument that is not a flag,
/// if any (for the bench commands: `cargo run --release -p retro-anim --example encoder_table
/// -- <folder>`).
#[allow(dead_code)]
pub fn use_dir_from_args() {
    let folder = std::env::args_os()
        .skip(1)
        .find(|a| !a.to_string_lossy().starts_with("--"));
    if let Some(d) = folder {
        let _ = DIR.set(PathBuf::from(d));
    }
}

/// The folder of the motion clips: the repository's, unless a bench command was given another.
#[allow(dead_code)]
pub fn motion_dir() -> PathBuf {
    DIR.get().cloned().unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/motion")
    })
}

/// The clip names of `dir`: those its `manifest.json` lists, or else its `.json` files' stems.
#[allow(dead_code)]
pub fn clip_names_in(dir: &std::path::Path) -> Vec<String> {
    if let Ok(text) = std::fs::read_to_string(dir.join("manifest.json")) {
        let v: Value = serde_json::from_str(&text).expect("manifest is JSON");
        return v["cases"]
            .as_array()
            .expect("cases")
            .iter()
            .map(|c| c["name"].as_str().expect("name").to_string())
            .collect();
    }
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "json").then(|| p.file_stem()?.to_str().map(String::from))?
        })
        .collect();
    names.sort();
    names
}

/// The clip names of [`motion_dir`].
#[allow(dead_code)]
pub fn clip_names() -> Vec<String> {
    clip_names_in(&motion_dir())
}

/// The README's figure for the baseline's largest rotation error on `clip` (its table's
/// fourth column, e.g. `0.107°`).
#[allow(dead_code)]
pub fn readme_rotation_error_deg(clip: &str) -> Option<f64> {
    let text = std::fs::read_to_string(motion_dir().join("README.md")).ok()?;
    let row = format!("| `{clip}.json` |");
    let line = text.lines().find(|l| l.starts_with(&row))?;
    line.split('|')
        .nth(4)?
        .trim()
        .trim_end_matches('°')
        .parse()
        .ok()
}

/// `a` encoded by metaforce's rules (`--baseline`, spec §14.1).
#[allow(dead_code)]
pub fn baseline(a: &Animation) -> Encoded {
    let opts = EncodeOptions {
        baseline: true,
        ..Default::default()
    };
    retro_anim::encode::encode_v2(a, &opts, None).expect("the baseline encodes")
}

/// The budget "at the baseline's error" for clip `name`, whose baseline encode is `base`: its
/// rotation error (the smaller of our measure and the README's figure, so that a file within
/// it is within the baseline's error by either account) and its translation error, capped at
/// the default budget (the baseline's translations wrap on hardware). Translations are
/// measured as the README measures them: the largest per-component difference.
#[allow(dead_code)]
pub fn budget_at_baseline(name: &str, a: &Animation, base: &Encoded) -> EncodeOptions {
    let default = EncodeOptions::default();
    let base_translation = retro_anim::encode::measure(a, &base.anim, None, VectorNorm::Component)
        .expect("the baseline measures")
        .max_translation_error;
    EncodeOptions {
        max_rotation_error_deg: base
            .report
            .max_rotation_error_deg
            .min(readme_rotation_error_deg(name).unwrap_or(f64::INFINITY)),
        max_translation_error: base_translation.min(default.max_translation_error),
        vector_norm: VectorNorm::Component,
        ..default
    }
}

fn floats<const N: usize>(v: &Value) -> [f32; N] {
    let a = v.as_array().expect("array of numbers");
    core::array::from_fn(|i| a[i].as_f64().expect("number") as f32)
}

/// Reads one clip by name.
#[allow(dead_code)]
pub fn clip(name: &str) -> Animation {
    let text =
        std::fs::read_to_string(motion_dir().join(format!("{name}.json"))).expect("clip file");
    let v: Value = serde_json::from_str(&text).expect("clip is JSON");
    let channels = v["bones"]
        .as_array()
        .expect("bones")
        .iter()
        .map(|b| Channel {
            scale_ints: None,
            scales: None,
            bone_id: b["id"].as_u64().expect("id") as u32,
            rotations: b["rotation"]
                .as_array()
                .expect("rotation")
                .iter()
                .map(floats::<4>)
                .collect(),
            translations: b["translation"]
                .as_array()
                .map(|t| t.iter().map(floats::<3>).collect()),
            rotation_ints: None,
            translation_ints: None,
        })
        .collect();
    Animation {
        game: retro_anim::Game::Mp1,
        format_version: v["format_version"].as_u64().unwrap_or(2) as u32,
        duration: v["duration"].as_f64().expect("duration") as f32,
        interval: v["interval"].as_f64().expect("interval") as f32,
        root_bone_id: v["root_bone_id"].as_u64().unwrap_or(3) as u32,
        evnt_id: v["evnt"].as_u64().unwrap_or(0) as u32,
        looping: v["looping"].as_bool(),
        frames: v["frames"]
            .as_array()
            .expect("frames")
            .iter()
            .map(|f| f.as_u64().expect("frame") as u32)
            .collect(),
        channels,
    }
}
