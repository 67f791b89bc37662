//! `retroanim stats`: statistics over every ANIM in archives, disc images (every PAK on them)
//! or loose files.

use crate::cli::GameFlag;
use crate::exit::status;
use crate::io::{chain, emit, is_disc, label, open_disc, progress, read};
use anyhow::Result;
use retro_anim::detect::Hints;
use retro_anim::stats::AnimStats;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `retroanim stats`.
#[derive(clap::Args, Debug)]
pub struct StatsArgs {
    /// Archives (or loose ANIM files).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    #[command(flatten)]
    pub game: GameFlag,
}

/// Runs `retroanim stats`.
pub fn run(args: &StatsArgs) -> Result<ExitCode> {
    let mut st = AnimStats::default();
    let mut failed = 0;
    for path in &args.files {
        if is_disc(path) {
            match open_disc(path) {
                Ok(d) => {
                    let pb = progress(0, args.quiet, "ANIMs read");
                    let image = path.display().to_string();
                    let problems = retro_anim_disc::paks::disc_stats(
                        &d,
                        &image,
                        args.game.game(),
                        &mut st,
                        &|| pb.inc(1),
                    );
                    pb.finish_and_clear();
                    failed += problems.len();
                    for m in &problems {
                        eprintln!("retroanim: {m}");
                    }
                }
                Err(e) => {
                    failed += 1;
                    eprintln!("retroanim: {}", chain(e.as_ref()));
                }
            }
            continue;
        }
        let bytes = match read(path) {
            Ok(b) => b,
            Err(e) => {
                failed += 1;
                eprintln!("retroanim: {}", chain(e.as_ref()));
                continue;
            }
        };
        let pb = progress(0, args.quiet, "ANIMs read");
        let hints = Hints {
            format: None,
            game: args.game.game(),
            extension: path.extension().and_then(|e| e.to_str()),
        };
        let outcome = st.add_file(&bytes, &hints, &|| pb.inc(1));
        pb.finish_and_clear();
        match outcome.result {
            Ok(failures) => {
                failed += failures.len();
                for f in failures {
                    let e = anyhow::Error::new(f.error)
                        .context(format!("ANIM 0x{:08X}", f.id))
                        .context(path.display().to_string());
                    eprintln!("retroanim: {}", chain(e.as_ref()));
                }
            }
            Err(e) => {
                failed += 1;
                let e = anyhow::Error::new(e).context(label(path, outcome.format));
                eprintln!("retroanim: {}", chain(e.as_ref()));
            }
        }
    }
    emit(&if args.json {
        st.to_json()
    } else {
        st.to_text()
    })?;
    Ok(status(failed))
}
