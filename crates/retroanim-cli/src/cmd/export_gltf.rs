//! `retroanim export-gltf`: animations on their skeleton (and model) as glTF 2.0.

use crate::cli::{DecodeArg, ForceFlag, GameFlag};
use crate::io::{
    check_not_input, extension, file_name, load_cinf, load_cmdl, load_cskr, load_decoded,
    load_evnt, write_atomic,
};
use anyhow::{bail, Context, Result};
use retro_anim::animation::Animation;
use retro_anim::evnt::Evnt;
use retro_anim::DecodeMode;
use retro_anim_gltf::{
    export_character, AnimationSource, CharacterModel, EventSource, ExportOptions, Sampling, UpAxis,
};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `retroanim export-gltf`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// Animations to export, one glTF animation each.
    #[arg(required = true)]
    anims: Vec<PathBuf>,
    /// The skeleton (CINF) they play on.
    #[arg(long)]
    skeleton: PathBuf,
    /// Output file: `.glb` (one binary file) or `.gltf` (JSON plus a `.bin` beside it).
    #[arg(short, long)]
    output: PathBuf,
    /// Animation name (repeatable, in the order of the ANIMs; default: the file name).
    #[arg(long)]
    name: Vec<String>,
    /// EVNT file whose events go into the animation's extras (repeatable, in ANIM order).
    #[arg(long)]
    events: Vec<PathBuf>,
    /// Sample every frame slot with the engine's interpolation instead of the stored keys.
    #[arg(long)]
    bake: bool,
    /// Keep Retro's Z-up axes instead of converting to glTF's Y up.
    #[arg(long)]
    keep_z_up: bool,
    /// Leave out the root-motion bone's channel (bone 3): the character plays in place instead
    /// of moving as in the game.
    #[arg(long)]
    in_place: bool,
    /// Decode mode for version 2 rotations.
    #[arg(long, value_enum, default_value = "engine")]
    decode: DecodeArg,
    /// Leave out the bone-shaped mesh (joints and skin only).
    #[arg(long, conflicts_with = "model")]
    no_mesh: bool,
    /// The character's model (CMDL): exported as a skinned mesh in place of the bone mesh.
    #[arg(long, requires = "skin")]
    model: Option<PathBuf>,
    /// The model's skin rules (CSKR).
    #[arg(long, requires = "model")]
    skin: Option<PathBuf>,
    #[command(flatten)]
    force: ForceFlag,
    #[command(flatten)]
    game: GameFlag,
}

/// `retroanim export-gltf`.
pub fn run(args: &ExportArgs) -> Result<ExitCode> {
    let ext = extension(&args.output);
    if ext != "glb" && ext != "gltf" {
        bail!(
            "{}: the output must end in .glb or .gltf",
            args.output.display()
        );
    }
    if args.name.len() > args.anims.len() {
        bail!(
            "{} --name values for {} animations",
            args.name.len(),
            args.anims.len()
        );
    }
    if args.events.len() > args.anims.len() {
        bail!(
            "{} --events files for {} animations (they pair with the ANIMs in order)",
            args.events.len(),
            args.anims.len()
        );
    }
    let bin_path = args.output.with_extension("bin");
    let mut inputs: Vec<&Path> = args.anims.iter().map(PathBuf::as_path).collect();
    inputs.push(&args.skeleton);
    inputs.extend(args.events.iter().map(PathBuf::as_path));
    inputs.extend(args.model.iter().map(PathBuf::as_path));
    inputs.extend(args.skin.iter().map(PathBuf::as_path));
    check_not_input(&args.output, &inputs, args.force.force)?;
    if ext == "gltf" {
        check_not_input(&bin_path, &inputs, args.force.force)?;
    }
    let decode: DecodeMode = args.decode.into();
    let game = args.game.game();
    let anims: Vec<Animation> = args
        .anims
        .iter()
        .map(|p| load_decoded(p, game, decode))
        .collect::<Result<_>>()?;
    // The skeleton and model are of the animations' game.
    let game = game.or(anims.first().map(|a| a.game));
    let cinf = load_cinf(&args.skeleton, game)?;
    let evnts: Vec<Evnt> = args
        .events
        .iter()
        .map(|p| load_evnt(p))
        .collect::<Result<_>>()?;
    let event_names: Vec<String> = args.events.iter().map(|p| file_name(p)).collect();
    let character = match (&args.model, &args.skin) {
        (Some(m), Some(k)) => {
            let cmdl = load_cmdl(m, game)?;
            let cskr = load_cskr(k, game)?;
            Some((cmdl, cskr, file_name(m), file_name(k)))
        }
        _ => None,
    };
    let mesh_name = args
        .model
        .as_ref()
        .and_then(|m| m.file_stem())
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let model = character.as_ref().map(|(cmdl, cskr, m, k)| CharacterModel {
        cmdl,
        cskr,
        name: &mesh_name,
        model_source: Some(m),
        skin_source: Some(k),
    });
    let sources: Vec<AnimationSource<'_>> = args
        .anims
        .iter()
        .zip(&anims)
        .enumerate()
        .map(|(i, (path, anim))| AnimationSource {
            name: args.name.get(i).cloned().unwrap_or_else(|| {
                path.file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| format!("animation_{i}"))
            }),
            source: file_name(path),
            animation: anim,
            decode_mode: decode,
            events: evnts.get(i).map(|e| EventSource {
                evnt: e,
                source: &event_names[i],
            }),
        })
        .collect();
    let options = ExportOptions {
        up_axis: if args.keep_z_up { UpAxis::Z } else { UpAxis::Y },
        sampling: if args.bake {
            Sampling::EveryFrame
        } else {
            Sampling::Keys
        },
        in_place: args.in_place,
        keep_scale: true,
        bone_mesh: !args.no_mesh,
        skeleton_source: Some(file_name(&args.skeleton)),
    };
    let doc =
        export_character(&cinf, model.as_ref(), &sources, &options).with_context(|| {
            match (&args.model, &args.skin) {
                (Some(m), Some(k)) => format!(
                    "{} + {} on {}",
                    m.display(),
                    k.display(),
                    args.skeleton.display()
                ),
                _ => args.skeleton.display().to_string(),
            }
        })?;
    for w in &doc.warnings {
        crate::io::warn(w);
    }
    if ext == "glb" {
        write_atomic(&args.output, &doc.to_glb()?)?;
    } else {
        let (text, bin) = doc.to_gltf(&file_name(&bin_path))?;
        write_atomic(&bin_path, &bin)?;
        write_atomic(&args.output, text.as_bytes())?;
    }
    let counts = doc.counts();
    let mesh = if model.is_some() {
        format!(
            ", skinned mesh of {} vertices and {} triangles",
            counts.vertices, counts.triangles
        )
    } else {
        String::new()
    };
    let joints = match counts.scale_helpers {
        0 => format!("{} joints", counts.joints),
        n => format!("{} joints (+{n} holding Echoes scale)", counts.joints - n),
    };
    crate::io::emit(&format!(
        "{}: {joints}, {} animation(s), {} key times{}{}\n",
        args.output.display(),
        counts.animations,
        counts.key_times,
        mesh,
        if args.keep_z_up { ", Z up" } else { "" }
    ))?;
    Ok(ExitCode::SUCCESS)
}
