//! `retroanim preview`: the posed skeleton as an animated GIF or a PNG contact sheet.

use crate::cli::{DecodeArg, ForceFlag, GameFlag, ModeArg};
use crate::io::{check_not_input, extension, load_cinf, load_decoded, write_atomic};
use anyhow::{bail, Result};
use retro_anim::sample::Interpolation;
use retro_anim_gltf::preview::{render_gif, render_sheet, PreviewOptions, View};
use std::path::PathBuf;
use std::process::ExitCode;

/// Camera of `retroanim preview`.
#[derive(Debug, Clone, Copy, clap::ValueEnum, PartialEq, Eq)]
pub enum ViewArg {
    /// From the front (+Y), Z up.
    Front,
    /// From the character's right (+X).
    Side,
    /// From above.
    Top,
}

/// Arguments of `retroanim preview`.
#[derive(clap::Args, Debug)]
pub struct PreviewArgs {
    /// The animation.
    anim: PathBuf,
    /// The skeleton (CINF) to pose it on.
    #[arg(long)]
    skeleton: PathBuf,
    /// Output: `.gif` (animated, every frame) or `.png` (contact sheet of --frames frames).
    #[arg(short, long)]
    output: PathBuf,
    /// Camera direction.
    #[arg(long, value_enum, default_value = "front")]
    view: ViewArg,
    /// Size of one frame (or sheet cell) in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "320x320", value_parser = parse_size)]
    size: (u32, u32),
    /// Frames in a PNG contact sheet, evenly spaced over the clip.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=100))]
    frames: u32,
    /// `engine`: bone 3 not posed; `baked`: bone 3 applied.
    #[arg(long, value_enum, default_value = "engine")]
    mode: ModeArg,
    /// Decode mode for version 2 rotations.
    #[arg(long, value_enum, default_value = "engine")]
    decode: DecodeArg,
    #[command(flatten)]
    force: ForceFlag,
    #[command(flatten)]
    game: GameFlag,
}

fn parse_size(s: &str) -> std::result::Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}` is not WIDTHxHEIGHT"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("bad width in `{s}`"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("bad height in `{s}`"))?;
    let max = retro_anim_gltf::MAX_IMAGE_SIDE;
    if w == 0 || h == 0 || w > max || h > max {
        return Err(format!("each side must be 1 to {max} pixels"));
    }
    Ok((w, h))
}

/// `retroanim preview`.
pub fn run(args: &PreviewArgs) -> Result<ExitCode> {
    let ext = extension(&args.output);
    if ext != "gif" && ext != "png" {
        bail!(
            "{}: the output must end in .gif (animation) or .png (contact sheet)",
            args.output.display()
        );
    }
    check_not_input(
        &args.output,
        &[&args.anim, &args.skeleton],
        args.force.force,
    )?;
    let anim = load_decoded(&args.anim, args.game.game(), args.decode.into())?;
    let cinf = load_cinf(&args.skeleton, Some(anim.game))?;
    for n in retro_anim::pose::Rig::new(&cinf).unknown_bone_notes(&anim) {
        crate::io::warn(format_args!("{}: {n}", args.anim.display()));
    }
    let opts = PreviewOptions {
        view: match args.view {
            ViewArg::Front => View::Front,
            ViewArg::Side => View::Side,
            ViewArg::Top => View::Top,
        },
        width: args.size.0,
        height: args.size.1,
        pose_mode: args.mode.into(),
        interpolation: Interpolation::Engine,
    };
    let bytes = if ext == "gif" {
        render_gif(&anim, &cinf, &opts)?
    } else {
        render_sheet(&anim, &cinf, &opts, args.frames as usize)?
    };
    write_atomic(&args.output, &bytes)?;
    crate::io::emit(&format!(
        "{}: {} bytes\n",
        args.output.display(),
        bytes.len()
    ))?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_reject_nonsense() {
        assert_eq!(parse_size("320x200"), Ok((320, 200)));
        assert_eq!(parse_size("64X64"), Ok((64, 64)));
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("10").is_err());
        assert!(parse_size("99999x10").is_err());
    }
}
