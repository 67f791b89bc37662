//! `retroanim stats`: statistics over every ANIM in archives, disc images (every PAK on them)
//! or loose files.

use crate::cli::GameFlag;
use crate::exit::status;
use crate::io::{chain, emit, is_disc, label, open_disc, progress, read};
use anyhow::Result;
use retro_anim::detect::{detect, detect_game, Format, Hints};
use retro_anim::pak::Pak;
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
                    let pb = progress(0, args.quiet, "reading");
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
        // An archive (by name or content), else a loose file counted as an ANIM.
        let found = detect(
            &bytes,
            &Hints {
                format: None,
                game: args.game.game(),
                extension: path.extension().and_then(|e| e.to_str()),
            },
        );
        let format = match found.format {
            Format::Pak => Format::Pak,
            _ => Format::Anim,
        };
        let counted = if format == Format::Pak {
            Pak::parse(&bytes, found.game).map(|pak| {
                let pb = progress(pak.resources().len() as u64, args.quiet, "reading");
                for f in st.add_pak(&pak, &|| pb.inc(1)) {
                    failed += 1;
                    eprintln!(
                        "retroanim: {}: ANIM 0x{:08X}: {}",
                        path.display(),
                        f.id,
                        f.error
                    );
                }
                pb.finish_and_clear();
            })
        } else {
            let game = args
                .game
                .game()
                .unwrap_or_else(|| detect_game(&bytes, Format::Anim));
            st.add(&bytes, game)
        };
        if let Err(e) = counted {
            failed += 1;
            let e = anyhow::Error::new(e).context(label(path, format));
            eprintln!("retroanim: {}", chain(e.as_ref()));
        }
    }
    emit(&if args.json {
        st.to_json()
    } else {
        st.to_text()
    })?;
    Ok(status(failed))
}
