//! `retroanim`: read, dump and verify Metroid Prime animation files.

use clap::{Parser, Subcommand, ValueEnum};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

mod commands;
mod encode;
mod export;
mod extract;
mod filetype;
mod formats;
mod import;
mod output;
mod pak;
mod view;

use filetype::FileType;

/// Command-line interface.
#[derive(Parser, Debug)]
#[command(
    name = "retroanim",
    version,
    about = "Metroid Prime animation toolkit: ANIM, CINF, EVNT"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// How to turn version 2 integers into floats.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum DecodeArg {
    /// What the GameCube shows (FastSinR, the engine's float order). The default.
    Engine,
    /// Exact sine, as metaforce and PrimeWorldEditor show.
    Precise,
}

impl From<DecodeArg> for retro_anim::DecodeMode {
    fn from(d: DecodeArg) -> Self {
        match d {
            DecodeArg::Engine => retro_anim::DecodeMode::Engine,
            DecodeArg::Precise => retro_anim::DecodeMode::Precise,
        }
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// One readable summary per file (ANIM, CINF, EVNT, CMDL, CSKR, ANCS, PAK).
    Info {
        /// Files to summarise.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Print each file's JSON form (as `dump` does) instead of the summary.
        #[arg(long)]
        json: bool,
        /// The format, when neither the extension nor the content tells.
        #[arg(long = "type", value_enum)]
        file_type: Option<FileType>,
    },
    /// The decoded file as canonical JSON on stdout.
    Dump {
        /// The file.
        file: PathBuf,
        /// Decode mode for version 2 rotations.
        #[arg(long, value_enum, default_value = "engine")]
        decode: DecodeArg,
        /// The format, when neither the extension nor the content tells.
        #[arg(long = "type", value_enum)]
        file_type: Option<FileType>,
    },
    /// Rewrite each file in memory, compare byte for byte and check the engine's rules.
    Verify {
        /// Files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Also print warnings (rules the engine tolerates).
        #[arg(long, short)]
        warnings: bool,
        /// Check animations against this skeleton: every animated bone must exist.
        #[arg(long)]
        skeleton: Option<PathBuf>,
        /// The format, when neither the extension nor the content tells.
        #[arg(long = "type", value_enum)]
        file_type: Option<FileType>,
    },
    /// Sample an animation at given times, as local and (with a skeleton) model-space transforms.
    Pose(PoseArgs),
    /// Encode the canonical JSON of `retroanim dump` into a game-safe ANIM.
    Encode(encode::EncodeArgs),
    /// Re-encode an existing ANIM under an error budget.
    Recompress(encode::RecompressArgs),
    /// Game archives: list, extract and replace resources.
    #[command(subcommand)]
    Pak(pak::PakCommand),
    /// Every character of every ANCS in the archives as a GLB with all its animations.
    Extract(extract::ExtractArgs),
    /// Statistics over every ANIM in archives (versions, widths, bitmap density, scratch rule).
    Stats(pak::StatsArgs),
    /// Export animations on their skeleton as glTF 2.0 (.glb or .gltf) for Blender and viewers.
    ExportGltf(export::ExportArgs),
    /// Draw the posed skeleton as a stick figure: an animated GIF or a PNG contact sheet.
    Preview(export::PreviewArgs),
    /// Turn a glTF animation (from Blender or any tool) into a game-ready ANIM for a skeleton.
    ImportGltf(import::ImportArgs),
    /// A local web viewer: every character and animation, playing, in the browser.
    View(view::ViewArgs),
}

/// Arguments of `retroanim pose`.
#[derive(clap::Args, Debug)]
pub struct PoseArgs {
    /// The animation.
    anim: PathBuf,
    /// The skeleton to pose on (without it, only local channel values are printed).
    #[arg(long)]
    skeleton: Option<PathBuf>,
    /// A time in seconds (repeatable).
    #[arg(long, allow_negative_numbers = true)]
    time: Vec<f32>,
    /// Also sample every frame slot (0, interval, 2·interval, ...).
    #[arg(long)]
    every_frame: bool,
    /// `engine`: bone 3 is root motion and not posed; `baked`: bone 3 is applied.
    #[arg(long, value_enum, default_value = "engine")]
    mode: ModeArg,
    /// `engine`: the console's slerp (no shortest path); `smooth`: take the short arc.
    #[arg(long, value_enum, default_value = "engine")]
    interpolation: InterpArg,
}

/// Pose mode argument.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum ModeArg {
    /// Bone 3 not posed.
    Engine,
    /// Bone 3 applied.
    Baked,
}

/// Interpolation argument.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum InterpArg {
    /// The console's slerp.
    Engine,
    /// Shortest arc.
    Smooth,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info {
            files,
            file_type,
            json,
        } => commands::info(&files, file_type, json),
        Command::Dump {
            file,
            decode,
            file_type,
        } => commands::dump(&file, decode.into(), file_type),
        Command::Verify {
            files,
            warnings,
            skeleton,
            file_type,
        } => commands::verify(&files, warnings, skeleton.as_deref(), file_type),
        Command::Pose(args) => commands::pose(&args),
        Command::Encode(args) => encode::encode(&args),
        Command::Recompress(args) => encode::recompress(&args),
        Command::Pak(cmd) => pak::run(&cmd),
        Command::Stats(args) => pak::stats(&args),
        Command::Extract(args) => extract::run(&args),
        Command::ExportGltf(args) => export::export_gltf(&args),
        Command::Preview(args) => export::preview(&args),
        Command::ImportGltf(args) => import::run(&args),
        Command::View(args) => view::run(&args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            let _ = std::io::stdout().flush();
            eprintln!("retroanim: {e:#}");
            ExitCode::from(1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn cli_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
