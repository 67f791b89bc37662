//! `retroanim view`: a local web viewer over the archives or loose files given
//! ([`retroanim_view::serve`]).

use crate::cli::GameFlag;
use crate::io::{is_disc, open_disc};
use anyhow::{Context, Result};
use retro_anim::detect::{detect, Format, Hints};
use retro_anim_disc::paks::read_paks;
use retroanim_view::{serve, Inputs, NamedFile, ViewerOptions};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `retroanim view`.
#[derive(clap::Args, Debug)]
pub struct ViewArgs {
    /// Game archives (.pak), GameCube disc images (every PAK on them), or animations (ANIM)
    /// played on --skeleton.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// The skeleton (CINF) the animations play on.
    #[arg(long)]
    pub skeleton: Option<PathBuf>,
    /// The character's model (CMDL), skinned by --skin; without it, a bone mesh.
    #[arg(long, requires = "skin")]
    pub model: Option<PathBuf>,
    /// The model's skin rules (CSKR).
    #[arg(long, requires = "model")]
    pub skin: Option<PathBuf>,
    /// Port on 127.0.0.1 (0: any free port).
    #[arg(long, default_value_t = 0)]
    pub port: u16,
    /// Do not open a browser; only print the address.
    #[arg(long)]
    pub no_open: bool,
    /// Largest file accepted by drag and drop, in MiB.
    #[arg(long, default_value_t = 1024)]
    pub max_upload_mib: u64,
    /// With a disc image: only this PAK of it (file name or path on the disc; repeatable).
    /// Without, every PAK on the disc is loaded.
    #[arg(long = "pak", value_name = "NAME")]
    pub paks: Vec<String>,
    #[command(flatten)]
    pub game: GameFlag,
}

/// Runs `retroanim view` until Ctrl-C.
pub fn run(args: &ViewArgs) -> Result<ExitCode> {
    if !args.paks.is_empty() && !args.files.iter().any(|p| is_disc(p)) {
        eprintln!("retroanim: --pak names a PAK inside a disc image; give the disc image too");
        return Ok(ExitCode::from(crate::exit::USAGE));
    }
    let read = |p: &PathBuf| NamedFile::read(p);
    let opt = |p: &Option<PathBuf>| p.as_ref().map(read).transpose();
    let mut inputs = Inputs {
        skeleton: opt(&args.skeleton)?,
        model: opt(&args.model)?,
        skin: opt(&args.skin)?,
        game: args.game.game(),
        ..Inputs::default()
    };
    for path in &args.files {
        if is_disc(path) {
            let image = path.display().to_string();
            let paks =
                read_paks(&open_disc(path)?, &image, &args.paks).with_context(|| image.clone())?;
            inputs.paks.extend(
                paks.into_iter()
                    .map(|(name, bytes)| NamedFile { name, bytes }),
            );
            continue;
        }
        let file = read(path)?;
        // An archive by its name or its content; anything else is an animation.
        let hints = Hints {
            extension: path.extension().and_then(|e| e.to_str()),
            ..Hints::default()
        };
        if detect(&file.bytes, &hints).format == Format::Pak {
            inputs.paks.push(file);
        } else {
            inputs.anims.push(file);
        }
    }
    let options = ViewerOptions {
        port: args.port,
        open_browser: !args.no_open,
        max_upload: args.max_upload_mib.saturating_mul(1 << 20),
        ..ViewerOptions::default()
    };
    serve(&options, inputs, &mut std::io::stdout())?;
    Ok(ExitCode::SUCCESS)
}
