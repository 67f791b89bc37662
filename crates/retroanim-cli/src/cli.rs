//! The command line: clap definitions, the flag groups several commands share, and `run`.

use crate::cmd;
use clap::{Args, Parser, Subcommand, ValueEnum};
use retro_anim::detect::Format;
use retro_anim::encode::VectorNorm;
use retro_anim::pose::PoseMode;
use retro_anim::sample::Interpolation;
use retro_anim::{DecodeMode, Game};
use std::io::Write;
use std::process::ExitCode;

/// Command-line interface.
#[derive(Parser, Debug)]
#[command(
    name = "retroanim",
    version,
    about = "Metroid Prime 1 and 2 animation toolkit: ANIM, CINF, EVNT, CMDL, CSKR, ANCS, PAK",
    after_help = "Exit status: 0 when everything worked, 1 when a file could not be read, \
                  parsed, checked or written (the others are still done), 2 for a wrong \
                  command line."
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// One readable summary per file (ANIM, CINF, EVNT, CMDL, CSKR, ANCS, PAK).
    Info(cmd::info::InfoArgs),
    /// The decoded file as canonical JSON on stdout.
    Dump(cmd::dump::DumpArgs),
    /// Rewrite each file in memory, compare byte for byte and check the engine's rules.
    Verify(cmd::verify::VerifyArgs),
    /// Sample an animation at given times, as local and (with a skeleton) model-space transforms.
    Pose(cmd::pose::PoseArgs),
    /// Encode the canonical JSON of `retroanim dump` into a game-safe ANIM.
    Encode(cmd::encode::EncodeArgs),
    /// Re-encode an existing ANIM under an error budget.
    Recompress(cmd::encode::RecompressArgs),
    /// Carry a skeleton, its skin and its animations to the other game (Metroid Prime ↔ Echoes).
    Convert(cmd::convert::ConvertArgs),
    /// Game archives: list, extract and replace resources.
    #[command(subcommand)]
    Pak(cmd::pak::PakCommand),
    /// Every character of every ANCS in the archives as a GLB with all its animations.
    Extract(cmd::extract::ExtractArgs),
    /// Statistics over every ANIM in archives (versions, widths, bitmap density, scratch rule).
    Stats(cmd::stats::StatsArgs),
    /// Export animations on their skeleton as glTF 2.0 (.glb or .gltf) for Blender and viewers.
    ExportGltf(cmd::export_gltf::ExportArgs),
    /// Draw the posed skeleton as a stick figure: an animated GIF or a PNG contact sheet.
    Preview(cmd::preview::PreviewArgs),
    /// Turn a glTF animation (from Blender or any tool) into a game-ready ANIM for a skeleton.
    ImportGltf(cmd::import_gltf::ImportArgs),
    /// Open archives or animations in a local web viewer (127.0.0.1 only).
    View(cmd::view::ViewArgs),
}

/// A resource id argument: `0xA1E00001`, `A1E00001` (8 hex digits) or decimal; anything else is
/// a usage error.
pub fn resource_id(s: &str) -> Result<u32, String> {
    retro_anim::pak::parse_id(s).ok_or_else(|| {
        format!("{s:?} is not a resource id (hex like 0xA1E00001 or A1E00001, or decimal, at most 0xFFFFFFFF)")
    })
}

/// Parses the command line (exiting with 2 on a usage error) and runs the command.
pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // `--help` and `--version` print to stdout and succeed; usage errors go to stderr.
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() {
                crate::exit::USAGE
            } else {
                crate::exit::OK
            });
        }
    };
    let result = match &cli.command {
        Command::Info(a) => cmd::info::run(a),
        Command::Dump(a) => cmd::dump::run(a),
        Command::Verify(a) => cmd::verify::run(a),
        Command::Pose(a) => cmd::pose::run(a),
        Command::Encode(a) => cmd::encode::encode(a),
        Command::Recompress(a) => cmd::encode::recompress(a),
        Command::Convert(a) => cmd::convert::run(a),
        Command::Pak(c) => cmd::pak::run(c),
        Command::Extract(a) => cmd::extract::run(a),
        Command::Stats(a) => cmd::stats::run(a),
        Command::ExportGltf(a) => cmd::export_gltf::run(a),
        Command::Preview(a) => cmd::preview::run(a),
        Command::ImportGltf(a) => cmd::import_gltf::run(a),
        Command::View(a) => cmd::view::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            let _ = std::io::stdout().flush();
            eprintln!("retroanim: {}", crate::io::chain(e.as_ref()));
            ExitCode::from(crate::exit::FAILED)
        }
    }
}

/// `--game`: which game's layouts to read files with.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq, Default)]
pub enum GameArg {
    /// Tell from the content (MP1 when the bytes fit both).
    #[default]
    Auto,
    /// Metroid Prime.
    Mp1,
    /// Metroid Prime 2: Echoes.
    Mp2,
}

impl GameArg {
    /// The game, or `None` for auto.
    pub fn game(self) -> Option<Game> {
        match self {
            GameArg::Auto => None,
            GameArg::Mp1 => Some(Game::Mp1),
            GameArg::Mp2 => Some(Game::Mp2),
        }
    }
}

/// The game flag, shared by every command that reads files.
#[derive(Args, Debug, Clone, Copy, Default)]
pub struct GameFlag {
    /// The game the files are from.
    #[arg(long, value_enum, default_value = "auto")]
    pub game: GameArg,
}

impl GameFlag {
    /// The game, or `None` for auto.
    pub fn game(self) -> Option<Game> {
        self.game.game()
    }
}

/// `--type`: the format, when neither the extension nor the content tells; its values are the
/// formats' extensions.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TypeArg(pub Format);

const TYPE_ARGS: [TypeArg; Format::ALL.len()] = {
    let mut all = [TypeArg(Format::Anim); Format::ALL.len()];
    let mut i = 0;
    while i < all.len() {
        all[i] = TypeArg(Format::ALL[i]);
        i += 1;
    }
    all
};

impl ValueEnum for TypeArg {
    fn value_variants<'a>() -> &'a [Self] {
        &TYPE_ARGS
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.extension()).help(self.0.description()))
    }
}

impl From<TypeArg> for Format {
    fn from(t: TypeArg) -> Format {
        t.0
    }
}

/// How the format and game of each input are known: flags, else the file.
#[derive(Args, Debug, Clone, Copy)]
pub struct InputFlags {
    /// The format, when neither the extension nor the content tells.
    #[arg(long = "type", value_enum, ignore_case = true)]
    pub file_type: Option<TypeArg>,
    #[command(flatten)]
    pub game: GameFlag,
}

impl InputFlags {
    /// The forced format, if any.
    pub fn format(&self) -> Option<Format> {
        self.file_type.map(Format::from)
    }
}

/// How to turn version 2 integers into floats.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum DecodeArg {
    /// What the GameCube shows (FastSinR, the engine's float order). The default.
    Engine,
    /// Exact sine, as metaforce and PrimeWorldEditor show.
    Precise,
}

impl From<DecodeArg> for DecodeMode {
    fn from(d: DecodeArg) -> Self {
        match d {
            DecodeArg::Engine => DecodeMode::Engine,
            DecodeArg::Precise => DecodeMode::Precise,
        }
    }
}

/// What happens to the root-motion bone (MP1 bone 3, MP2 bone 0).
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum ModeArg {
    /// As the engine poses: the root bone is not posed (its channel is root motion).
    Engine,
    /// The root bone's channel applied.
    Baked,
}

impl From<ModeArg> for PoseMode {
    fn from(m: ModeArg) -> Self {
        match m {
            ModeArg::Engine => PoseMode::Engine,
            ModeArg::Baked => PoseMode::Baked,
        }
    }
}

/// Rotation blend between keys.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum InterpArg {
    /// The console's slerp (no shortest path).
    Engine,
    /// Shortest arc.
    Smooth,
}

impl From<InterpArg> for Interpolation {
    fn from(i: InterpArg) -> Self {
        match i {
            InterpArg::Engine => Interpolation::Engine,
            InterpArg::Smooth => Interpolation::Smooth,
        }
    }
}

/// `--version` of the encoders: the ANIM format version to write.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum VersionArg {
    /// Version 0: plain floats.
    #[value(name = "0")]
    V0,
    /// Version 2: the compressed bitstream.
    #[value(name = "2")]
    V2,
}

impl VersionArg {
    /// The version number.
    pub fn number(self) -> u32 {
        match self {
            VersionArg::V0 => 0,
            VersionArg::V2 => 2,
        }
    }
}

/// `--vector-norm` of the encoders: how translation and scale errors are measured; its values
/// are the norms' names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NormArg(pub VectorNorm);

const NORM_ARGS: [NormArg; VectorNorm::ALL.len()] =
    [NormArg(VectorNorm::ALL[0]), NormArg(VectorNorm::ALL[1])];

impl ValueEnum for NormArg {
    fn value_variants<'a>() -> &'a [Self] {
        &NORM_ARGS
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.0.name()).help(self.0.description()))
    }
}

/// `--force`: allow an output to replace an input.
#[derive(Args, Debug, Clone, Copy, Default)]
pub struct ForceFlag {
    /// Allow the output to replace an input file.
    #[arg(long)]
    pub force: bool,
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
