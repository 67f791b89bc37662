//! `retroanim verify`: byte-exact rewrite and the engine's rules, one line per finding; a disc
//! image is checked PAK by PAK (each named `DISC:PATH`).

use crate::cli::InputFlags;
use crate::exit::status;
use crate::io::{chain, emit, is_disc, load_cinf, open_disc};
use anyhow::Result;
use retro_anim::check::Finding;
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
        if is_disc(path) {
            match open_disc(path) {
                Ok(d) => {
                    let image = p.to_string();
                    for (label, r) in retro_anim_disc::paks::disc_verify(&d, &image, game, &opts) {
                        failed += report(&mut out, &label, r, args.warnings);
                    }
                }
                Err(e) => {
                    failed += 1;
                    let _ = writeln!(out, "{p}: error [disc] {}", chain(e.as_ref()));
                }
            }
            continue;
        }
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
        let findings = AnyFile::parse(&bytes, found.format, found.game)
            .map(|file| file.verify(&bytes, &opts))
            .map_err(|e| e.to_string());
        failed += report(&mut out, &p.to_string(), findings, args.warnings);
    }
    emit(&out)?;
    Ok(status(failed))
}

/// Appends one file's lines (`LABEL: finding`, then `LABEL: ok` without errors, or `LABEL:
/// error [parse] ...`) to `out`; 1 when the file fails.
fn report(
    out: &mut String,
    label: &str,
    findings: Result<Vec<Finding>, String>,
    warnings: bool,
) -> usize {
    let findings = match findings {
        Ok(f) => f,
        Err(e) => {
            let _ = writeln!(out, "{label}: error [parse] {e}");
            return 1;
        }
    };
    let errors = findings.iter().filter(|f| f.is_error()).count();
    for f in findings.iter().filter(|f| f.is_error() || warnings) {
        let _ = writeln!(out, "{label}: {f}");
    }
    if errors == 0 {
        let _ = writeln!(out, "{label}: ok");
        0
    } else {
        1
    }
}
