//! `retroanim encode` and `retroanim recompress`.

use crate::cli::{ForceFlag, GameFlag, NormArg, VersionArg};
use crate::io::{check_not_input, emit, load_cinf, load_decoded, read, write_atomic};
use anyhow::{bail, Context, Result};
use retro_anim::cinf::Cinf;
use retro_anim::detect::Format;
use retro_anim::encode::{encode_v0, encode_v2, EncodeOptions, Encoded};
use retro_anim::{Animation, DecodeMode};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The error budgets and encoder choices shared by `encode`, `recompress` and `import-gltf`.
#[derive(clap::Args, Debug, Clone)]
pub struct BudgetFlags {
    /// Format version to write.
    #[arg(long, value_enum, default_value = "2")]
    pub version: VersionArg,
    /// Largest rotation error at any original frame, in degrees.
    #[arg(long, default_value_t = 0.05)]
    pub max_rotation_error: f64,
    /// Largest translation error at any original frame, in model units.
    #[arg(long, default_value_t = 0.0005)]
    pub max_translation_error: f64,
    /// Largest scale error at any original frame (Metroid Prime 2 scale channels; the distance
    /// between the three scale factors).
    #[arg(long, default_value_t = 0.0005)]
    pub max_scale_error: f64,
    /// Largest model-space joint position error, in model units (needs a skeleton): the
    /// per-channel budgets are tightened until every joint stays within it.
    #[arg(long, requires = "skeleton")]
    pub max_position_error: Option<f64>,
    /// How translation and scale errors are measured.
    #[arg(long, value_enum, default_value = "euclidean")]
    pub vector_norm: NormArg,
    /// Keep every frame (no frame dropping through the bitmap).
    #[arg(long)]
    pub keep_all_frames: bool,
    /// Print the error report as JSON.
    #[arg(long)]
    pub json: bool,
}

impl BudgetFlags {
    /// The encoder's options.
    pub fn options(&self, baseline: bool) -> EncodeOptions {
        EncodeOptions {
            max_rotation_error_deg: self.max_rotation_error,
            max_translation_error: self.max_translation_error,
            max_scale_error: self.max_scale_error,
            keep_all_frames: self.keep_all_frames,
            baseline,
            max_position_error: self.max_position_error,
            vector_norm: self.vector_norm.0,
        }
    }

    /// Encodes with these flags' version and budgets.
    pub fn encode(
        &self,
        anim: &Animation,
        skeleton: Option<&Cinf>,
        baseline: bool,
    ) -> retro_anim::Result<Encoded> {
        match self.version {
            VersionArg::V0 => encode_v0(anim, skeleton),
            VersionArg::V2 => encode_v2(anim, &self.options(baseline), skeleton),
        }
    }

    /// The report of an encode written to `out`, as text or JSON.
    pub fn report(&self, encoded: &Encoded, out: &Path) -> String {
        let out = out.display().to_string();
        if self.json {
            encoded.report.to_json(&out)
        } else {
            encoded.report.to_text(&out, self.version.number())
        }
    }
}

/// Options shared by `encode` and `recompress`.
#[derive(clap::Args, Debug, Clone)]
pub struct EncodeFlags {
    /// Output ANIM file.
    #[arg(short, long)]
    pub output: PathBuf,
    #[command(flatten)]
    pub budget: BudgetFlags,
    /// Skeleton for the model-space error report (and --max-position-error).
    #[arg(long)]
    pub skeleton: Option<PathBuf>,
    /// Encode as metaforce's encoder does (spec §14.1), for comparison.
    #[arg(long)]
    pub baseline: bool,
    #[command(flatten)]
    pub force: ForceFlag,
    #[command(flatten)]
    pub game: GameFlag,
}

/// Arguments of `retroanim encode`.
#[derive(clap::Args, Debug)]
pub struct EncodeArgs {
    /// Input: the canonical JSON that `retroanim dump` prints, or a glTF animation (.glb/.gltf,
    /// with --skeleton; `import-gltf` offers more control).
    pub input: PathBuf,
    #[command(flatten)]
    pub flags: EncodeFlags,
}

/// Arguments of `retroanim recompress`.
#[derive(clap::Args, Debug)]
pub struct RecompressArgs {
    /// Input ANIM file.
    pub input: PathBuf,
    #[command(flatten)]
    pub flags: EncodeFlags,
}

fn encode_and_write(anim: &Animation, flags: &EncodeFlags, input: &Path) -> Result<ExitCode> {
    check_not_input(&flags.output, &[input], flags.force.force)?;
    let skeleton = flags
        .skeleton
        .as_ref()
        .map(|p| load_cinf(p, Some(anim.game)))
        .transpose()?;
    let encoded = flags
        .budget
        .encode(anim, skeleton.as_ref(), flags.baseline)
        .with_context(|| format!("{}: cannot encode", input.display()))?;
    write_atomic(&flags.output, &encoded.bytes)?;
    emit(&flags.budget.report(&encoded, &flags.output))?;
    Ok(ExitCode::SUCCESS)
}

/// A glTF animation as the encoder's input: the file's only animation, on the `--skeleton`.
fn animation_from_gltf(args: &EncodeArgs, bytes: &[u8]) -> Result<Animation> {
    let Some(skeleton) = &args.flags.skeleton else {
        bail!(
            "{}: a glTF input needs --skeleton (the CINF its joints are matched to)",
            args.input.display()
        );
    };
    let cinf = load_cinf(skeleton, args.flags.game.game())?;
    let load = super::import_gltf::buffer_loader(&args.input);
    let mut found = retro_anim_gltf::import::import(
        bytes,
        &load,
        &cinf,
        &retro_anim_gltf::import::ImportOptions::default(),
    )
    .with_context(|| format!("{}", args.input.display()))?;
    match found.pop() {
        Some(im) => Ok(im.animation),
        None => bail!("{}: no animation", args.input.display()),
    }
}

/// Runs `retroanim encode`.
pub fn encode(args: &EncodeArgs) -> Result<ExitCode> {
    let bytes = read(&args.input)?;
    let is_gltf = matches!(crate::io::extension(&args.input).as_str(), "glb" | "gltf");
    if is_gltf || bytes.starts_with(b"glTF") {
        let anim = animation_from_gltf(args, &bytes)?;
        return encode_and_write(&anim, &args.flags, &args.input);
    }
    let parsed = std::str::from_utf8(&bytes)
        .with_context(|| format!("{}: not UTF-8 text", args.input.display()))
        .and_then(|text| {
            Animation::from_json(text).with_context(|| format!("{}", args.input.display()))
        });
    let mut anim = match parsed {
        Ok(anim) => anim,
        // A game file handed over by mistake: say what it is and what to run instead.
        Err(e) => match retro_anim::detect::detect_format(&bytes) {
            Some(Format::Anim) => bail!(
                "{}: this is an ANIM animation, not the JSON that `retroanim dump` prints; \
                 `retroanim recompress` re-encodes an ANIM",
                args.input.display()
            ),
            Some(f) => bail!(
                "{}: this is {}, not the JSON that `retroanim dump` prints or a glTF file",
                args.input.display(),
                f.description()
            ),
            None => return Err(e),
        },
    };
    // `--game` picks the layout to write; without it the JSON's own "game" does.
    if let Some(game) = args.flags.game.game() {
        if game != anim.game {
            crate::io::warn(format_args!(
                "{}: a {} animation written in the {} layout keeps its bone ids; \
                 `retroanim convert` renumbers them for the other game's skeleton",
                args.input.display(),
                anim.game.title(),
                game.title()
            ));
        }
        anim.game = game;
    }
    if anim.channels.is_empty() {
        bail!("{}: no bones to encode", args.input.display());
    }
    encode_and_write(&anim, &args.flags, &args.input)
}

/// Runs `retroanim recompress`.
pub fn recompress(args: &RecompressArgs) -> Result<ExitCode> {
    let anim = load_decoded(&args.input, args.flags.game.game(), DecodeMode::Engine)?;
    encode_and_write(&anim, &args.flags, &args.input)
}
