//! `retroanim stats`: statistics over every ANIM in archives, disc images (every PAK on them)
//! or loose files.

use crate::cli::GameFlag;
use crate::exit::status;
use crate::io::{emit, is_disc, open_disc, progress, read};
use anyhow::Result;
use retro_anim::detect::{detect_game, Format};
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
                    for m in &problems {
                        eprintln!("retroanim: {m}");
                    }
                }
                Err(e) => {
                    failed += 1;
                    eprintln!("retroanim: {e:#}");
                }
            }
            continue;
        }
        let bytes = match read(path) {
            Ok(b) => b,
            Err(e) => {
                failed += 1;
                eprintln!("retroanim: {e:#}");
                continue;
            }
        };
        let pak_game = args
            .game
            .game()
            .unwrap_or_else(|| detect_game(&bytes, Format::Pak));
        match Pak::parse(&bytes, pak_game) {
            Ok(pak) => {
                let pb = progress(pak.resources().len() as u64, args.quiet, "reading");
                for f in st.add_pak(&pak, &|| pb.inc(1)) {
                    eprintln!(
                        "retroanim: {}: ANIM 0x{:08X}: {}",
                        path.display(),
                        f.id,
                        f.error
                    );
                }
                pb.finish_and_clear();
            }
            // A loose file: count it if it is an ANIM.
            Err(_) => {
                let game = args
                    .game
                    .game()
                    .unwrap_or_else(|| detect_game(&bytes, Format::Anim));
                st.add(&bytes, game);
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
