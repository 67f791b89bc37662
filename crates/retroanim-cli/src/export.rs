//! `retroanim export-gltf` and `retroanim preview`.

use anyhow::{bail, Context, Result};
use retro_anim::anim::Anim;
use retro_anim::animation::Animation;
use retro_anim::cinf::Cinf;
use retro_anim::cmdl::Cmdl;
use retro_anim::cskr::Cskr;
use retro_anim::evnt::Evnt;
use retro_anim::pose::PoseMode;
use retro_anim::sample::Interpolation;
use retro_anim::DecodeMode;
use retro_anim_gltf::gltf_json as json;
use retro_anim_gltf::preview::{render_gif, render_sheet, PreviewOptions, View};
use retro_anim_gltf::{
    export_character, AnimationSource, CharacterModel, EventSource, ExportOptions, Sampling, UpAxis,
};
use std::io::Write;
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
    decode: crate::DecodeArg,
    /// Leave out the bone-shaped mesh (joints and skin only).
    #[arg(long, conflicts_with = "model")]
    no_mesh: bool,
    /// The character's model (CMDL): exported as a skinned mesh in place of the bone mesh.
    #[arg(long, requires = "skin")]
    model: Option<PathBuf>,
    /// The model's skin rules (CSKR).
    #[arg(long, requires = "model")]
    skin: Option<PathBuf>,
}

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
    mode: crate::ModeArg,
    /// Decode mode for version 2 rotations.
    #[arg(long, value_enum, default_value = "engine")]
    decode: crate::DecodeArg,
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

fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))
}

fn load_anim(path: &Path, mode: DecodeMode) -> Result<Animation> {
    let bytes = read(path)?;
    Anim::parse(&bytes, retro_anim::Game::Mp1)
        .and_then(|a| a.decode(mode))
        .with_context(|| format!("{}", path.display()))
}

fn load_cinf(path: &Path) -> Result<Cinf> {
    crate::commands::parse_cinf(path, &read(path)?)
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

fn pose_mode(m: crate::ModeArg) -> PoseMode {
    match m {
        crate::ModeArg::Engine => PoseMode::Engine,
        crate::ModeArg::Baked => PoseMode::Baked,
    }
}

fn decode_label(d: crate::DecodeArg) -> DecodeMode {
    d.into()
}

/// The lower-case extension of `p`.
fn extension(p: &Path) -> String {
    p.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// Refuses to write over any input: same path, or (through links) the same file.
fn check_not_input(out: &Path, inputs: &[&Path]) -> Result<()> {
    let Ok(out_meta) = std::fs::metadata(out) else {
        return Ok(()); // does not exist yet
    };
    let out_canon = std::fs::canonicalize(out).ok();
    for &i in inputs {
        let same_path = out_canon.is_some() && std::fs::canonicalize(i).ok() == out_canon;
        #[cfg(unix)]
        let same_file = {
            use std::os::unix::fs::MetadataExt;
            std::fs::metadata(i)
                .map(|m| m.dev() == out_meta.dev() && m.ino() == out_meta.ino())
                .unwrap_or(false)
        };
        #[cfg(not(unix))]
        let same_file = {
            let _ = &out_meta;
            false
        };
        if same_path || same_file {
            bail!(
                "{}: refusing to overwrite an input file (choose another output)",
                out.display()
            );
        }
    }
    Ok(())
}

/// Writes `bytes` to a temporary file in `path`'s directory, then renames it over `path`, so a
/// failed or interrupted run never leaves a half-written output.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let tmp = dir.join(format!(".{}.tmp-{}", file_name(path), std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("{}: cannot write", path.display()));
    }
    Ok(())
}

/// `retroanim export-gltf`.
pub fn export_gltf(args: &ExportArgs) -> Result<ExitCode> {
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
    check_not_input(&args.output, &inputs)?;
    if ext == "gltf" {
        check_not_input(&bin_path, &inputs)?;
    }
    let decode = decode_label(args.decode);
    let cinf = load_cinf(&args.skeleton)?;
    let anims: Vec<Animation> = args
        .anims
        .iter()
        .map(|p| load_anim(p, decode))
        .collect::<Result<_>>()?;
    let evnts: Vec<Evnt> = args
        .events
        .iter()
        .map(|p| Evnt::parse(&read(p)?).with_context(|| format!("{} (EVNT)", p.display())))
        .collect::<Result<_>>()?;
    let event_names: Vec<String> = args.events.iter().map(|p| file_name(p)).collect();
    let character = match (&args.model, &args.skin) {
        (Some(m), Some(k)) => {
            let cmdl = Cmdl::parse(&read(m)?, retro_anim::Game::Mp1)
                .with_context(|| format!("{} (CMDL)", m.display()))?;
            let cskr = Cskr::parse(&read(k)?, retro_anim::Game::Mp1)
                .with_context(|| format!("{} (CSKR)", k.display()))?;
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
        eprintln!("retroanim: warning: {w}");
    }
    if ext == "glb" {
        write_atomic(&args.output, &doc.to_glb()?)?;
    } else {
        let (text, bin) = doc.to_gltf(&file_name(&bin_path))?;
        write_atomic(&bin_path, &bin)?;
        write_atomic(&args.output, text.as_bytes())?;
    }
    let keys: usize = doc
        .root
        .animations
        .iter()
        .filter_map(|a| a.samplers.first())
        .filter_map(|s| doc.root.accessors.get(s.input.value()))
        .map(|a| a.count.0 as usize)
        .sum();
    let mesh = if model.is_some() {
        let (mut vertices, mut triangles) = (0u64, 0u64);
        for p in doc.root.meshes.iter().flat_map(|m| &m.primitives) {
            let count = |i: Option<&json::Index<json::Accessor>>| {
                i.and_then(|i| doc.root.accessors.get(i.value()))
                    .map_or(0, |a| a.count.0)
            };
            vertices += count(p.attributes.get(&json::validation::Checked::Valid(
                json::mesh::Semantic::Positions,
            )));
            triangles += count(p.indices.as_ref()) / 3;
        }
        format!(", skinned mesh of {vertices} vertices and {triangles} triangles")
    } else {
        String::new()
    };
    println!(
        "{}: {} joints, {} animation(s), {} key times{}{}",
        args.output.display(),
        doc.root.skins.first().map_or(0, |s| s.joints.len()),
        doc.root.animations.len(),
        keys,
        mesh,
        if args.keep_z_up { ", Z up" } else { "" }
    );
    Ok(ExitCode::SUCCESS)
}

/// `retroanim preview`.
pub fn preview(args: &PreviewArgs) -> Result<ExitCode> {
    let ext = extension(&args.output);
    if ext != "gif" && ext != "png" {
        bail!(
            "{}: the output must end in .gif (animation) or .png (contact sheet)",
            args.output.display()
        );
    }
    check_not_input(&args.output, &[&args.anim, &args.skeleton])?;
    let anim = load_anim(&args.anim, decode_label(args.decode))?;
    let cinf = load_cinf(&args.skeleton)?;
    let opts = PreviewOptions {
        view: match args.view {
            ViewArg::Front => View::Front,
            ViewArg::Side => View::Side,
            ViewArg::Top => View::Top,
        },
        width: args.size.0,
        height: args.size.1,
        pose_mode: pose_mode(args.mode),
        interpolation: Interpolation::Engine,
    };
    let bytes = if ext == "gif" {
        render_gif(&anim, &cinf, &opts)?
    } else {
        render_sheet(&anim, &cinf, &opts, args.frames as usize)?
    };
    write_atomic(&args.output, &bytes)?;
    println!("{}: {} bytes", args.output.display(), bytes.len());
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
