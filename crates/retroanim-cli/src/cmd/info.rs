//! `retroanim info`: one readable summary per file; for a disc image, the disc's line and
//! one line per PAK on it.

use crate::cli::InputFlags;
use crate::exit::status;
use crate::io::{chain, emit, is_disc, load, open_disc};
use anyhow::Result;
use retro_anim::DecodeMode;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `retroanim info`.
#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// Files to summarise.
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Print each file's JSON form (as `dump` does) instead of the summary.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    input: InputFlags,
}

/// Runs `retroanim info`. A file that cannot be read, or whose keys cannot be decoded (its
/// summary says what could be read), counts as failed.
pub fn run(args: &InfoArgs) -> Result<ExitCode> {
    let mut failed = 0;
    for path in &args.files {
        if is_disc(path) {
            failed += disc(path, args)?;
            continue;
        }
        let text = load(path, args.input.format(), args.input.game.game()).and_then(|l| {
            if args.json {
                Ok((l.file.to_json(DecodeMode::Engine)?, true))
            } else {
                let s = l.file.summary(&path.display().to_string(), l.bytes.len());
                Ok((s.text, s.complete))
            }
        });
        match text {
            Ok((text, complete)) => {
                emit(&text)?;
                failed += usize::from(!complete);
            }
            Err(e) => {
                failed += 1;
                eprintln!("retroanim: {}", chain(e.as_ref()));
            }
        }
    }
    Ok(status(failed))
}

/// `info` of a disc image: the disc's JSON (`--json`) or its summary and its PAKs'; returns the
/// number of failures.
fn disc(path: &std::path::Path, args: &InfoArgs) -> Result<usize> {
    let d = match open_disc(path) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("retroanim: {}", chain(e.as_ref()));
            return Ok(1);
        }
    };
    let image = path.display().to_string();
    if args.json {
        emit(&retro_anim_disc::paks::disc_json(&d))?;
        return Ok(0);
    }
    let info = retro_anim_disc::paks::disc_info(&d, &image, args.input.game.game());
    emit(&info.text)?;
    for e in &info.errors {
        eprintln!("retroanim: {e}");
    }
    Ok(info.errors.len())
}
