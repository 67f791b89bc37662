//! `retroanim convert`: a skeleton, its skin and its animations carried to the other game.

use crate::cli::{ForceFlag, GameFlag};
use crate::exit::status;
use crate::io::{
    chain, check_not_input, emit, file_name, load_anim, load_cinf, load_cskr, write_atomic,
};
use anyhow::{bail, Context, Result};
use retro_anim::convert::{convert_character, convert_cskr, ConvertOptions};
use retro_anim::Game;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The game to convert to.
#[derive(Debug, Clone, Copy, clap::ValueEnum, PartialEq, Eq)]
pub enum TargetGame {
    /// Metroid Prime.
    Mp1,
    /// Metroid Prime 2: Echoes.
    Mp2,
}

/// Arguments of `retroanim convert`.
#[derive(clap::Args, Debug)]
pub struct ConvertArgs {
    /// The animations to convert (ANIM files of the skeleton's game).
    pub anims: Vec<PathBuf>,
    /// The skeleton the animations play on; it sets the bone numbering and is converted too.
    #[arg(long)]
    pub skeleton: PathBuf,
    /// The character's skin rules (CSKR), converted too (the model, CMDL, is not).
    #[arg(long)]
    pub skin: Option<PathBuf>,
    /// The game to convert to.
    #[arg(long, value_enum)]
    pub to: TargetGame,
    /// Output directory: the skeleton and every animation under their own file names.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Leave out Echoes scale (Metroid Prime has none) instead of refusing a scaled file.
    #[arg(long)]
    pub drop_scale: bool,
    /// EVNT id for Metroid Prime animations (hex like 0x1234ABCD, or decimal); default none.
    #[arg(long, value_parser = crate::cli::resource_id)]
    pub evnt: Option<u32>,
    #[command(flatten)]
    pub force: ForceFlag,
    #[command(flatten)]
    pub game: GameFlag,
}

/// Runs `retroanim convert`: every animation that converts is written (one line each), one
/// that cannot is named on stderr and the exit status is 1.
pub fn run(args: &ConvertArgs) -> Result<ExitCode> {
    let to = match args.to {
        TargetGame::Mp1 => Game::Mp1,
        TargetGame::Mp2 => Game::Mp2,
    };
    let cinf = load_cinf(&args.skeleton, args.game.game())?;
    // The animations are of the skeleton's game.
    let anims = args
        .anims
        .iter()
        .map(|p| load_anim(p, Some(cinf.game)))
        .collect::<Result<Vec<_>>>()?;
    let opts = ConvertOptions {
        drop_scale: args.drop_scale,
        evnt_id: args.evnt.unwrap_or(0),
    };
    let converted = convert_character(&cinf, &anims, to, &opts)
        .with_context(|| format!("{}", args.skeleton.display()))?;
    let skin = args
        .skin
        .as_ref()
        .map(|p| {
            let s = load_cskr(p, Some(cinf.game))?;
            convert_cskr(&s, &converted.bone_map).with_context(|| format!("{}", p.display()))
        })
        .transpose()?;
    let mut inputs: Vec<&Path> = vec![&args.skeleton];
    inputs.extend(args.skin.as_deref());
    inputs.extend(args.anims.iter().map(PathBuf::as_path));
    let out_of = |p: &Path| args.output.join(file_name(p));
    let cinf_out = out_of(&args.skeleton);
    let skin_out = args.skin.as_deref().map(out_of);
    let anim_outs: Vec<PathBuf> = args.anims.iter().map(|p| out_of(p)).collect();
    let outputs: Vec<&PathBuf> = std::iter::once(&cinf_out)
        .chain(&skin_out)
        .chain(&anim_outs)
        .collect();
    for (i, out) in outputs.iter().enumerate() {
        check_not_input(out, &inputs, args.force.force)?;
        if outputs[..i].contains(out) {
            bail!("{}: two inputs have this file name", out.display());
        }
    }
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create", args.output.display()))?;
    let pairs: Vec<String> = converted
        .bone_map
        .pairs
        .iter()
        .map(|(s, t)| format!("{s}→{t}"))
        .collect();
    let mut text = format!(
        "{}: {} → {}, bones {}\n",
        cinf_out.display(),
        cinf.game.title(),
        to.title(),
        pairs.join(" ")
    );
    write_atomic(&cinf_out, &converted.cinf.value.write())?;
    push_notes(&mut text, &converted.cinf.notes);
    if let (Some(s), Some(out)) = (&skin, &skin_out) {
        write_atomic(out, &s.value.write())?;
        text.push_str(&format!("{}: skin rules\n", out.display()));
        push_notes(&mut text, &s.notes);
    }
    let mut failed = 0;
    for ((path, out), result) in args.anims.iter().zip(&anim_outs).zip(&converted.anims) {
        match result {
            Ok(c) => {
                write_atomic(out, &c.value.write())?;
                text.push_str(&format!("{}: from {}\n", out.display(), path.display()));
                push_notes(&mut text, &c.notes);
            }
            Err(e) => {
                failed += 1;
                eprintln!("retroanim: {}: {}", path.display(), chain(e));
            }
        }
    }
    emit(&text)?;
    Ok(status(failed))
}

/// One indented line per note, under the file it is about.
fn push_notes(text: &mut String, notes: &[String]) {
    for n in notes {
        text.push_str(&format!("  note: {n}\n"));
    }
}
