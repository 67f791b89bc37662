//! `retroanim dump`: the canonical JSON form of a file.

use crate::cli::{DecodeArg, InputFlags};
use crate::io::{emit_with, load};
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `retroanim dump`.
#[derive(clap::Args, Debug)]
pub struct DumpArgs {
    /// The file.
    file: PathBuf,
    /// Decode mode for version 2 rotations.
    #[arg(long, value_enum, default_value = "engine")]
    decode: DecodeArg,
    #[command(flatten)]
    input: InputFlags,
}

/// Runs `retroanim dump`.
pub fn run(args: &DumpArgs) -> Result<ExitCode> {
    let loaded = load(&args.file, args.input.format(), args.input.game.game())?;
    let form = loaded
        .file
        .json_form(args.decode.into())
        .with_context(|| format!("{}", args.file.display()))?;
    emit_with(|out| form.write_to(out))?;
    Ok(ExitCode::SUCCESS)
}
