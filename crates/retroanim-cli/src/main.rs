//! `retroanim`: read, dump and verify Metroid Prime animation files.

use clap::{Parser, Subcommand, ValueEnum};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

mod commands;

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
    /// One readable summary per file.
    Info {
        /// Files to summarise.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
    /// The decoded file as canonical JSON on stdout.
    Dump {
        /// The file.
        file: PathBuf,
        /// Decode mode for version 2 rotations.
        #[arg(long, value_enum, default_value = "engine")]
        decode: DecodeArg,
    },
    /// Rewrite each file in memory, compare byte for byte and check the engine's rules.
    Verify {
        /// Files to check.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Also print warnings (rules the engine tolerates).
        #[arg(long, short)]
        warnings: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Info { files } => commands::info(&files),
        Command::Dump { file, decode } => commands::dump(&file, decode.into()),
        Command::Verify { files, warnings } => commands::verify(&files, warnings),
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
