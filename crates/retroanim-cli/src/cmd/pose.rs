//! `retroanim pose`: local and model-space transforms at given times, as JSON (with a model
//! and its skin, the skinned positions too).

use crate::cli::{GameFlag, InterpArg, ModeArg};
use crate::io::{emit, file_name, load_cinf, load_cmdl, load_cskr, load_decoded};
use anyhow::Result;
use retro_anim::pose::{pose_document, PoseOptions, PoseRequest, Rig};
use retro_anim::DecodeMode;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `retroanim pose`.
#[derive(clap::Args, Debug)]
pub struct PoseArgs {
    /// The animation.
    anim: PathBuf,
    /// The skeleton to pose on (without it, only local channel values are printed).
    #[arg(long)]
    skeleton: Option<PathBuf>,
    /// The character's model (CMDL): each sample also lists its positions skinned as the
    /// engine skins them (`vertices`, in the model's position order).
    #[arg(long, requires_all = ["skin", "skeleton"])]
    model: Option<PathBuf>,
    /// The model's skin rules (CSKR).
    #[arg(long, requires = "model")]
    skin: Option<PathBuf>,
    /// A time in seconds (repeatable).
    #[arg(long, allow_negative_numbers = true)]
    time: Vec<f32>,
    /// Also sample every frame slot (0, interval, 2·interval, ...).
    #[arg(long)]
    every_frame: bool,
    /// `engine`: the root bone (MP1 3, MP2 0) is root motion and not posed; `baked`: applied.
    #[arg(long, value_enum, default_value = "engine")]
    mode: ModeArg,
    /// `engine`: the console's slerp (no shortest path); `smooth`: take the short arc.
    #[arg(long, value_enum, default_value = "engine")]
    interpolation: InterpArg,
    #[command(flatten)]
    game: GameFlag,
}

/// Runs `retroanim pose`.
pub fn run(args: &PoseArgs) -> Result<ExitCode> {
    let anim = load_decoded(&args.anim, args.game.game(), DecodeMode::Engine)?;
    // The skeleton is of the animation's game.
    let cinf = args
        .skeleton
        .as_ref()
        .map(|p| load_cinf(p, Some(anim.game)))
        .transpose()?;
    let rig = cinf.as_ref().map(Rig::new);
    let request = PoseRequest {
        times: args.time.clone(),
        every_frame: args.every_frame,
        options: PoseOptions {
            mode: args.mode.into(),
            interpolation: args.interpolation.into(),
        },
        skeleton_name: args.skeleton.as_deref().map(file_name),
    };
    if request.times.is_empty() && !request.every_frame {
        anyhow::bail!("give at least one --time or --every-frame");
    }
    let doc = pose_document(&anim, rig.as_ref(), &request)?;
    for n in &doc.notes {
        crate::io::warn(format_args!("{}: {n}", args.anim.display()));
    }
    let skinned = match (&args.model, &args.skin, &cinf) {
        (Some(m), Some(k), Some(cinf)) => {
            let cmdl = load_cmdl(m, Some(anim.game))?;
            let cskr = load_cskr(k, Some(anim.game))?;
            doc.skinned_positions(&cskr, &cmdl.positions, cinf)
        }
        _ => None,
    };
    match skinned {
        Some(v) => emit(&doc.to_json_with_vertices(&v))?,
        None => emit(&doc.to_json())?,
    }
    Ok(ExitCode::SUCCESS)
}
