//! `retroanim import-gltf`: a glTF animation (from Blender or any tool) → a game-ready ANIM.

use crate::commands::{emit, parse_cinf, read};
use crate::encode::{encode_with, report_json, report_text, EncodeFlags};
use crate::output::{check_not_input, write_atomic};
use crate::pak::parse_id;
use anyhow::{bail, Context, Result};
use retro_anim_gltf::import::{import, ImportOptions};
use retro_anim_gltf::UpAxis;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `retroanim import-gltf`.
#[derive(clap::Args, Debug)]
pub struct ImportArgs {
    /// The glTF file (.glb, or .gltf with its buffers beside it).
    pub input: PathBuf,
    /// The skeleton the animation is for (joints are matched to its bones by name).
    #[arg(long)]
    pub skeleton: PathBuf,
    /// Output ANIM (with --all: a directory, one NAME.ANIM per animation).
    #[arg(short, long)]
    pub output: PathBuf,
    /// The animation to import, when the file has several.
    #[arg(long, conflicts_with = "all")]
    pub animation: Option<String>,
    /// Import every animation.
    #[arg(long)]
    pub all: bool,
    /// Frames per second to resample at (default: the file's key interval if it records one,
    /// else 30).
    #[arg(long)]
    pub fps: Option<f64>,
    /// Format version to write.
    #[arg(long, default_value = "2", value_parser = ["0", "2"])]
    pub version: String,
    /// Largest rotation error at any frame, in degrees.
    #[arg(long, default_value_t = 0.05)]
    pub max_rotation_error: f64,
    /// Largest translation error at any frame, in model units.
    #[arg(long, default_value_t = 0.0005)]
    pub max_translation_error: f64,
    /// Largest model-space joint position error, in model units: per-bone errors add up down
    /// a chain, so the per-channel budgets are tightened until every joint stays within it.
    #[arg(long)]
    pub max_position_error: Option<f64>,
    /// Mark the animation as looping.
    #[arg(long = "loop")]
    pub looping: bool,
    /// EVNT id to reference (hex like 0x1234ABCD, or decimal); default none (0).
    #[arg(long)]
    pub evnt: Option<String>,
    /// Joint renames: a JSON object {"glTF joint name": "CINF bone name or id", ...}.
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// The file is Z-up (exported with `export-gltf --keep-z-up`).
    #[arg(long)]
    pub keep_z_up: bool,
    /// Keep every frame (no frame dropping).
    #[arg(long)]
    pub keep_all_frames: bool,
    /// Print the error reports as JSON.
    #[arg(long)]
    pub json: bool,
    /// Allow the output to replace an input file.
    #[arg(long)]
    pub force: bool,
}

fn read_map(path: &Path) -> Result<HashMap<String, String>> {
    let text = String::from_utf8(read(path)?).context("the map file is not UTF-8")?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    let obj = v
        .as_object()
        .with_context(|| format!("{}: expected a JSON object of renames", path.display()))?;
    obj.iter()
        .map(|(k, v)| {
            let target = match v {
                serde_json::Value::String(s) => s.clone(),
                serde_json::Value::Number(n) => n.to_string(),
                _ => bail!("{}: \"{k}\" must map to a bone name or id", path.display()),
            };
            Ok((k.clone(), target))
        })
        .collect()
}

fn file_stem_for(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "animation".into()
    } else {
        s
    }
}

/// One file name per animation for `--all`: [`file_stem_for`] of each name, with `_2`, `_3`, ...
/// added where two would collide (glTF names need not be unique, "a b" and "a_b" give the
/// same stem, and file systems may ignore case), so no output overwrites another.
fn unique_stems<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut used = std::collections::HashSet::new();
    names
        .into_iter()
        .map(|n| {
            let base = file_stem_for(n);
            let mut stem = base.clone();
            let mut k = 2u32;
            while !used.insert(stem.to_lowercase()) {
                stem = format!("{base}_{k}");
                k += 1;
            }
            stem
        })
        .collect()
}

/// Loads a .gltf file's external buffers from its folder (the library decodes and checks the
/// URIs: relative files inside that folder only).
pub fn buffer_loader(input: &Path) -> impl Fn(&str) -> Result<Vec<u8>, String> {
    retro_anim_gltf::import::folder_loader(input)
}

/// Runs `retroanim import-gltf`.
pub fn run(args: &ImportArgs) -> Result<ExitCode> {
    let bytes = read(&args.input)?;
    let cinf = parse_cinf(&args.skeleton, &read(&args.skeleton)?)?;
    let load = buffer_loader(&args.input);
    let opts = ImportOptions {
        fps: args.fps,
        map: match &args.map {
            Some(p) => read_map(p)?,
            None => HashMap::new(),
        },
        up_axis: args.keep_z_up.then_some(UpAxis::Z),
    };
    let mut imported = import(
        &bytes,
        &load,
        &cinf,
        args.animation.as_deref(),
        args.all,
        &opts,
    )
    .with_context(|| format!("{}", args.input.display()))?;
    let evnt = args.evnt.as_deref().map(parse_id).transpose()?;
    let flags = EncodeFlags {
        output: args.output.clone(),
        version: args.version.clone(),
        max_rotation_error: args.max_rotation_error,
        max_translation_error: args.max_translation_error,
        skeleton: Some(args.skeleton.clone()),
        max_position_error: args.max_position_error,
        keep_all_frames: args.keep_all_frames,
        baseline: false,
        json: args.json,
        force: args.force,
    };
    // Encode everything first, so that a failure writes nothing.
    let stems = unique_stems(imported.iter().map(|im| im.name.as_str()));
    let mut inputs: Vec<&Path> = vec![&args.input, &args.skeleton];
    if let Some(m) = &args.map {
        inputs.push(m);
    }
    let mut outputs = Vec::new();
    for (im, stem) in imported.iter_mut().zip(&stems) {
        if args.looping {
            im.animation.looping = Some(true);
        }
        if let Some(e) = evnt {
            im.animation.evnt_id = e;
        }
        let encoded = encode_with(&im.animation, &flags, Some(&cinf))
            .with_context(|| format!("{}: animation \"{}\"", args.input.display(), im.name))?;
        let out = if args.all {
            args.output.join(format!("{stem}.ANIM"))
        } else {
            args.output.clone()
        };
        check_not_input(&out, &inputs, args.force)?;
        outputs.push((out, encoded));
    }
    if args.all {
        std::fs::create_dir_all(&args.output)
            .with_context(|| format!("{}: cannot create", args.output.display()))?;
    }
    let mut text = String::new();
    for (im, (out, encoded)) in imported.iter().zip(&outputs) {
        write_atomic(out, &encoded.bytes)?;
        if !im.unmapped_joints.is_empty() {
            eprintln!(
                "retroanim: warning: joints with no CINF bone (ignored): {}",
                im.unmapped_joints.join(", ")
            );
        }
        if !im.unmapped_bones.is_empty() {
            let names: Vec<String> = im
                .unmapped_bones
                .iter()
                .map(|(id, n)| format!("{n} ({id})"))
                .collect();
            eprintln!(
                "retroanim: warning: bones no joint drives (rest pose): {}",
                names.join(", ")
            );
        }
        let mut report = encoded.report.clone();
        report.notes.extend(im.notes.iter().cloned());
        text.push_str(&if args.json {
            report_json(&report, out)
        } else {
            report_text(&report, out, &args.version)
        });
    }
    emit(&text)?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_gives_every_animation_its_own_file() {
        // Duplicate glTF names, names that sanitise alike, and names that differ in case only
        // would have written over each other.
        let stems = unique_stems(["Walk", "Walk", "a b", "a_b", "RUN", "run", "", "Walk_2"]);
        assert_eq!(
            stems,
            [
                "Walk",
                "Walk_2",
                "a_b",
                "a_b_2",
                "RUN",
                "run_2",
                "animation",
                "Walk_2_2"
            ]
        );
    }
}
