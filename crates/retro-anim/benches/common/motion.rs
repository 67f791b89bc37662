//! Reads the motion clips of `tests-data/motion/` (the canonical JSON that `retroanim dump`
//! prints), for the encoder's test, benchmark and bench command.

use retro_anim::encode::{EncodeOptions, Encoded, VectorNorm};
use retro_anim::{Animation, Channel};
use serde_json::Value;
use std::path::PathBuf;

/// The folder of the motion clips.
#[allow(dead_code)]
pub fn motion_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/motion")
}

/// The clip names listed in the folder's manifest.
#[allow(dead_code)]
pub fn clip_names() -> Vec<String> {
    let text = std::fs::read_to_string(motion_dir().join("manifest.json")).expect("manifest");
    let v: Value = serde_json::from_str(&text).expect("manifest is JSON");
    v["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .map(|c| c["name"].as_str().expect("name").to_string())
        .collect()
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
