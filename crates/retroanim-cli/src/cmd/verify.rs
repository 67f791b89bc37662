//! `retroanim verify`: byte-exact rewrite and the engine's rules, one line per finding.

use crate::cli::InputFlags;
use crate::exit::status;
use crate::io::{emit, load_cinf};
use anyhow::Result;
use retro_anim::detect::{detect, Hints};
use retro_anim::file::{AnyFile, VerifyOptions};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `retroanim verify`.
#[derive(clap::Args, Debug)]
pub struct VerifyArgs {
    /// Files to check (a PAK: the archive, then every resource in it).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Also print warnings (rules the engine tolerates).
    #[arg(long, short)]
    warnings: bool,
    /// Check animations against this skeleton: every animated bone must exist.
    #[arg(long)]
    skeleton: Option<PathBuf>,
    #[command(flatten)]
    input: InputFlags,
}

/// Runs `retroanim verify`: `FILE: severity [rule] at 0xOFFSET: message` per finding (warnings
/// with `-w`), `FILE: ok` for a file without errors.
pub fn run(args: &VerifyArgs) -> Result<ExitCode> {
    let game = args.input.game.game();
    let skeleton = args
        .skeleton
        .as_ref()
        .map(|p| load_cinf(p, game))
        .transpose()?;
    let opts = VerifyOptions {
        skeleton: skeleton.as_ref(),
    };
    let mut failed = 0;
    let mut out = String::new();
    for path in &args.files {
        let p = path.display();
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) => {
                failed += 1;
                let _ = writeln!(out, "{p}: error [read] {e}");
                continue;
            }
        };
        let hints = Hints {
            format: args.input.format(),
            game,
            extension: path.extension().and_then(|e| e.to_str()),
        };
        let found = detect(&bytes, &hints);
        let findings = match AnyFile::parse(&bytes, found.format, found.game) {
            Ok(file) => file.verify(&bytes, &opts),
            Err(e) => {
                failed += 1;
                let _ = writeln!(out, "{p}: error [parse] {e}");
                continue;
            }
        };
        let errors = findings.iter().filter(|f| f.is_error()).count();
        for f in findings.iter().filter(|f| f.is_error() || args.warnings) {
            let _ = writeln!(out, "{p}: {f}");
        }
        if errors == 0 {
            let _ = writeln!(out, "{p}: ok");
        } else {
            failed += 1;
        }
    }
    emit(&out)?;
    Ok(status(failed))
}
