//! `retroanim import-gltf`: a glTF animation (from Blender or any tool) → a game-ready ANIM.

use super::encode::BudgetFlags;
use crate::cli::{ForceFlag, GameFlag};
use crate::io::{check_not_input, emit, load_cinf, read, write_atomic};
use anyhow::{Context, Result};
use retro_anim_gltf::import::{import, ImportOptions, Pick};
use retro_anim_gltf::names::{unique_file_stems, RenameMap};
use retro_anim_gltf::UpAxis;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `retroanim import-gltf`.
#[derive(clap::Args, Debug)]
pub struct ImportArgs {
    /// The glTF file (.glb, or .gltf with its buffers beside it).
    pub input: PathBuf,
    /// The skeleton the animation is for (joints are matched to its bones by name).
    #[arg(long)]
    pub skeleton: PathBuf,
    /// Output ANIM (with --all: a directory, one NAME.ANIM per animation).
    #[arg(short, long)]
    pub output: PathBuf,
    /// The animation to import, when the file has several.
    #[arg(long, conflicts_with = "all")]
    pub animation: Option<String>,
    /// Import every animation.
    #[arg(long)]
    pub all: bool,
    /// Frames per second to resample at (default: the file's key interval if it records one,
    /// else 30).
    #[arg(long)]
    pub fps: Option<f64>,
    #[command(flatten)]
    pub budget: BudgetFlags,
    /// Mark the animation as looping.
    #[arg(long = "loop")]
    pub looping: bool,
    /// EVNT id to reference (hex like 0x1234ABCD, or decimal); default none (0).
    #[arg(long, value_parser = crate::cli::resource_id)]
    pub evnt: Option<u32>,
    /// Joint renames: a JSON object {"glTF joint name": "CINF bone name or id", ...}.
    #[arg(long)]
    pub map: Option<PathBuf>,
    /// The file is Z-up (exported with `export-gltf --keep-z-up`).
    #[arg(long)]
    pub keep_z_up: bool,
    #[command(flatten)]
    pub force: ForceFlag,
    #[command(flatten)]
    pub game: GameFlag,
}

/// Loads a .gltf file's external buffers from its folder (the library decodes and checks the
/// URIs: relative files inside that folder only).
pub fn buffer_loader(input: &Path) -> impl Fn(&str) -> Result<Vec<u8>, String> {
    retro_anim_gltf::import::folder_loader(input)
}

/// Runs `retroanim import-gltf`.
pub fn run(args: &ImportArgs) -> Result<ExitCode> {
    let bytes = read(&args.input)?;
    let cinf = load_cinf(&args.skeleton, args.game.game())?;
    let load = buffer_loader(&args.input);
    let map = match &args.map {
        Some(p) => {
            let text = String::from_utf8(read(p)?).context("the map file is not UTF-8")?;
            RenameMap::from_json(&text).with_context(|| format!("{}", p.display()))?
        }
        None => RenameMap::default(),
    };
    let opts = ImportOptions {
        fps: args.fps,
        map: map.0,
        up_axis: args.keep_z_up.then_some(UpAxis::Z),
        pick: Pick::from_choice(args.animation.as_deref(), args.all),
    };
    let mut imported =
        import(&bytes, &load, &cinf, &opts).with_context(|| format!("{}", args.input.display()))?;
    // Encode everything first, so that a failure writes nothing.
    let stems = unique_file_stems(imported.iter().map(|im| im.name.as_str()));
    let mut inputs: Vec<&Path> = vec![&args.input, &args.skeleton];
    if let Some(m) = &args.map {
        inputs.push(m);
    }
    let mut outputs = Vec::new();
    for (im, stem) in imported.iter_mut().zip(&stems) {
        if args.looping {
            im.animation.looping = Some(true);
        }
        if let Some(e) = args.evnt {
            im.animation.evnt_id = e;
        }
        let mut encoded = args
            .budget
            .encode(&im.animation, Some(&cinf), false)
            .with_context(|| format!("{}: animation \"{}\"", args.input.display(), im.name))?;
        encoded.report.notes.extend(im.notes.iter().cloned());
        let out = if args.all {
            args.output.join(format!("{stem}.ANIM"))
        } else {
            args.output.clone()
        };
        check_not_input(&out, &inputs, args.force.force)?;
        outputs.push((out, encoded));
    }
    if args.all {
        std::fs::create_dir_all(&args.output)
            .with_context(|| format!("{}: cannot create", args.output.display()))?;
    }
    let mut text = String::new();
    for (im, (out, encoded)) in imported.iter().zip(&outputs) {
        write_atomic(out, &encoded.bytes)?;
        for w in im.warnings() {
            crate::io::warn(w);
        }
        text.push_str(&args.budget.report(encoded, out));
    }
    emit(&text)?;
    Ok(ExitCode::SUCCESS)
}
