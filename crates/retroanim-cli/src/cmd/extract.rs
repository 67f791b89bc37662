//! `retroanim extract`: every character of every ANCS in the given archives, as one GLB each
//! (skeleton, mesh, all its named animations, events in extras), plus `index.json`.
//!
//! The work is [`retro_anim_gltf::characters`]; this reads the archives, writes the files and
//! prints. Each character's entry in `index.json` says which mesh it got in `"mesh"`:
//! `"model"`, `"bones"`, or `"none"` when no GLB was written.
//!
//! PAKs of either game (each read with its own game; resources are looked up across all of
//! them), or one GameCube disc image: then every PAK on the disc is extracted on its own into
//! `OUTPUT/<PAK path without .pak>/` (what `extract` of that PAK alone writes), with a top
//! `OUTPUT/index.json` listing the disc and its PAKs ([`retro_anim_disc::paks::extract_disc`]).

use crate::cli::GameFlag;
use crate::exit::status;
use crate::io::{emit, is_disc, load_pak, open_disc, progress, write_atomic};
use anyhow::{bail, Context, Result};
use retro_anim::pose::PoseMode;
use retro_anim::sample::Interpolation;
use retro_anim_disc::paks::{DiscExtractOptions, Progress};
use retro_anim_gltf::characters::{
    extract_characters, list_characters, CharacterExportOptions, Failure, ResourceSet,
};
use retro_anim_gltf::characters_preview::{gif_file_name, preview_characters};
use retro_anim_gltf::preview::{PreviewOptions, View};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `retroanim extract`.
#[derive(clap::Args, Debug)]
pub struct ExtractArgs {
    /// Game archives (.pak; resources are looked up across all of them), or one GameCube disc
    /// image (ISO/GCM, RVZ, WBFS, CISO, ...): every PAK on it, one folder each.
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
    /// Leave out the root-motion bone's channel (bone 3): characters play in place instead of
    /// moving as in the game.
    #[arg(long)]
    pub in_place: bool,
}

/// Runs `retroanim extract`.
pub fn run(args: &ExtractArgs) -> Result<ExitCode> {
    if let Some(d) = args.paks.iter().find(|p| is_disc(p)) {
        if args.paks.len() > 1 {
            bail!(
                "{}: a disc image is extracted on its own; give it alone (or only PAKs)",
                d.display()
            );
        }
        return disc(d, args);
    }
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
        preview_characters(&set, &characters, &preview_options(), &|c, gif| {
            Ok(write_atomic(&args.output.join(gif_file_name(c)), gif)?)
        })
    } else {
        (Vec::new(), Vec::new())
    };
    let pb = progress(characters.characters.len() as u64, args.quiet, "characters");
    let mut report = extract_characters(
        &set,
        characters,
        &CharacterExportOptions {
            in_place: args.in_place,
            ..CharacterExportOptions::default()
        },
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
            let n = report.failures.len();
            format!("; {n} problem{}", if n == 1 { "" } else { "s" })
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

/// How `--preview` draws: front view, 240 × 240, as the engine poses.
fn preview_options() -> PreviewOptions {
    PreviewOptions {
        view: View::Front,
        width: 240,
        height: 240,
        pose_mode: PoseMode::Engine,
        interpolation: Interpolation::Engine,
    }
}

/// `extract` of a disc image: every PAK into its folder, the top index, the messages.
fn disc(path: &Path, args: &ExtractArgs) -> Result<ExitCode> {
    let d = open_disc(path)?;
    let image = path.display().to_string();
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create", args.output.display()))?;
    let pb = progress(0, args.quiet, "characters");
    let options = DiscExtractOptions {
        game: args.game.game(),
        preview: args.preview.then(preview_options),
        ..DiscExtractOptions::default()
    };
    let report = retro_anim_disc::paks::extract_disc(
        &d,
        &image,
        &options,
        &|p| match p {
            Progress::Pak {
                index,
                total,
                path,
                characters,
            } => {
                pb.set_message(format!("{path} ({}/{total})", index + 1));
                pb.set_length(characters as u64);
                pb.set_position(0);
            }
            Progress::Character => pb.inc(1),
        },
        &|rel, bytes| {
            let out = args.output.join(rel);
            if let Some(dir) = out.parent() {
                std::fs::create_dir_all(dir)?;
            }
            Ok(write_atomic(&out, bytes)?)
        },
    );
    pb.finish_and_clear();
    report.write_messages(&mut std::io::stderr().lock())?;
    let problems = report.problems();
    emit(&format!(
        "{image}: extracted {} characters and {} animations from {} PAKs to {}{}\n",
        report.characters(),
        report.anims(),
        report.paks.len(),
        args.output.display(),
        if problems == 0 {
            String::new()
        } else {
            format!("; {problems} problems")
        }
    ))?;
    let previews: Vec<String> = report
        .paks
        .iter()
        .flat_map(|p| &p.previews)
        .map(|f| args.output.join(f).display().to_string())
        .collect();
    if !previews.is_empty() {
        emit(&format!("previews: {}\n", previews.join(", ")))?;
    }
    Ok(status(problems))
}
