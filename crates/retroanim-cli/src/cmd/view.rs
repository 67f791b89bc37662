//! `retroanim view`: a local web viewer over the archives or loose files given
//! ([`retroanim_view::serve`]).

use anyhow::Result;
use retroanim_view::{serve, Inputs, NamedFile, ViewerOptions};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `retroanim view`.
#[derive(clap::Args, Debug)]
pub struct ViewArgs {
    /// Game archives (.pak), or animations (ANIM) played on --skeleton.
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
}

fn is_pak(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.to_string_lossy().eq_ignore_ascii_case("pak"))
}

/// Runs `retroanim view` until Ctrl-C.
pub fn run(args: &ViewArgs) -> Result<ExitCode> {
    let read = |p: &PathBuf| NamedFile::read(p);
    let opt = |p: &Option<PathBuf>| p.as_ref().map(read).transpose();
    let (paks, anims): (Vec<&PathBuf>, Vec<&PathBuf>) = args.files.iter().partition(|p| is_pak(p));
    let inputs = Inputs {
        paks: paks.into_iter().map(read).collect::<Result<_, _>>()?,
        anims: anims.into_iter().map(read).collect::<Result<_, _>>()?,
        skeleton: opt(&args.skeleton)?,
        model: opt(&args.model)?,
        skin: opt(&args.skin)?,
    };
    let options = ViewerOptions {
        port: args.port,
        open_browser: !args.no_open,
        max_upload: args.max_upload_mib.saturating_mul(1 << 20),
        ..ViewerOptions::default()
    };
    serve(&options, inputs, &mut std::io::stdout())?;
    Ok(ExitCode::SUCCESS)
}
