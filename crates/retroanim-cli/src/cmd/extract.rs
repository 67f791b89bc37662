//! `retroanim extract`: every character of every ANCS in the given archives, as one GLB each
//! (skeleton, mesh, all its named animations, events in extras), plus `index.json`.
//!
//! The work is [`retro_anim_gltf::characters`]; this reads the archives, writes the files and
//! prints. Each character's entry in `index.json` says which mesh it got in `"mesh"`:
//! `"model"`, `"bones"`, or `"none"` when no GLB was written.

use crate::cli::GameFlag;
use crate::io::{emit, load_pak, progress, write_atomic};
use anyhow::{Context, Result};
use retro_anim::pose::PoseMode;
use retro_anim::sample::Interpolation;
use retro_anim_gltf::characters::{
    extract_characters, list_characters, CharacterExportOptions, Failure, ResourceSet,
};
use retro_anim_gltf::characters_preview::{gif_file_name, preview_characters};
use retro_anim_gltf::preview::{PreviewOptions, View};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `retroanim extract`.
#[derive(clap::Args, Debug)]
pub struct ExtractArgs {
    /// Game archives (.pak); resources are looked up across all of them.
    #[arg(required = true)]
    pub paks: Vec<PathBuf>,
    /// Output directory (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Also draw each character's first animation as a stick-figure GIF (NAME.gif).
    #[arg(long)]
    pub preview: bool,
    #[command(flatten)]
    pub game: GameFlag,
}

/// Runs `retroanim extract`.
pub fn run(args: &ExtractArgs) -> Result<ExitCode> {
    let (paks, unreadable): (Vec<_>, Vec<_>) = args
        .paks
        .iter()
        .map(|p| load_pak(p, args.game.game()).map(|k| (p.display().to_string(), k)))
        .partition(Result::is_ok);
    let set = ResourceSet::from_paks(paks.into_iter().filter_map(Result::ok).collect());
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create", args.output.display()))?;
    let characters = list_characters(&set);
    let (previews, preview_failures) = if args.preview {
        let opts = PreviewOptions {
            view: View::Front,
            width: 240,
            height: 240,
            pose_mode: PoseMode::Engine,
            interpolation: Interpolation::Engine,
        };
        preview_characters(&set, &characters, &opts, &|c, gif| {
            Ok(write_atomic(&args.output.join(gif_file_name(c)), gif)?)
        })
    } else {
        (Vec::new(), Vec::new())
    };
    let pb = progress(characters.characters.len() as u64, args.quiet, "characters");
    let mut report = extract_characters(
        &set,
        characters,
        &CharacterExportOptions::default(),
        &|| pb.inc(1),
        &|c, glb| Ok(write_atomic(&args.output.join(&c.file_name), glb)?),
    );
    pb.finish_and_clear();
    report.failures.extend(preview_failures);
    report.failures.splice(
        0..0,
        unreadable
            .into_iter()
            .filter_map(Result::err)
            .map(|e| Failure::other(e.into())),
    );
    write_atomic(
        &args.output.join("index.json"),
        report.index_json().as_bytes(),
    )?;
    report.write_messages(&mut std::io::stderr().lock(), "retroanim")?;
    emit(&format!(
        "extracted {} characters and {} animations to {}{}\n",
        report.characters.len(),
        report.anims().len(),
        args.output.display(),
        if report.failures.is_empty() {
            String::new()
        } else {
            format!("; {} problems", report.failures.len())
        }
    ))?;
    if !previews.is_empty() {
        let files: Vec<String> = previews
            .iter()
            .map(|f| args.output.join(f).display().to_string())
            .collect();
        emit(&format!("previews: {}\n", files.join(", ")))?;
    }
    Ok(if report.failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
