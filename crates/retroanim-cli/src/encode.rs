//! `retroanim encode` and `retroanim recompress`.

use crate::commands::{emit, parse_anim, parse_cinf, read};
use crate::output::{check_not_input, write_atomic};
use anyhow::{bail, Context, Result};
use retro_anim::encode::{encode_v0, encode_v2, EncodeOptions, EncodeReport};
use retro_anim::json;
use retro_anim::{Animation, Channel, DecodeMode};
use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Options shared by `encode` and `recompress`.
#[derive(clap::Args, Debug, Clone)]
pub struct EncodeFlags {
    /// Output ANIM file.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Format version to write.
    #[arg(long, default_value = "2", value_parser = ["0", "2"])]
    pub version: String,
    /// Largest rotation error at any original frame, in degrees.
    #[arg(long, default_value_t = 0.05)]
    pub max_rotation_error: f64,
    /// Largest translation error at any original frame, in model units.
    #[arg(long, default_value_t = 0.0005)]
    pub max_translation_error: f64,
    /// Skeleton for the model-space error report (and --max-position-error).
    #[arg(long)]
    pub skeleton: Option<PathBuf>,
    /// Largest model-space joint position error, in model units (needs --skeleton): the
    /// per-channel budgets are tightened until every joint stays within it.
    #[arg(long, requires = "skeleton")]
    pub max_position_error: Option<f64>,
    /// Keep every frame (no frame dropping through the bitmap).
    #[arg(long)]
    pub keep_all_frames: bool,
    /// Encode as metaforce's encoder does (spec §14.1), for comparison.
    #[arg(long)]
    pub baseline: bool,
    /// Print the error report as JSON.
    #[arg(long)]
    pub json: bool,
    /// Allow the output to replace an input file.
    #[arg(long)]
    pub force: bool,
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

fn num(v: &Value, what: &str) -> Result<f32> {
    v.as_f64()
        .map(|x| x as f32)
        .with_context(|| format!("{what} is not a number"))
}

fn floats<const N: usize>(v: &Value, what: &str) -> Result<[f32; N]> {
    let a = v
        .as_array()
        .filter(|a| a.len() == N)
        .with_context(|| format!("{what} is not an array of {N} numbers"))?;
    let mut out = [0.0f32; N];
    for (o, x) in out.iter_mut().zip(a) {
        *o = num(x, what)?;
    }
    Ok(out)
}

/// Reads the canonical decoded form (the vectors' `NAME.engine.json` schema).
pub fn animation_from_json(text: &str) -> Result<Animation> {
    let v: Value = serde_json::from_str(text).context("not valid JSON")?;
    let u32_of = |key: &str, default: u32| -> Result<u32> {
        match &v[key] {
            Value::Null => Ok(default),
            x => x
                .as_u64()
                .and_then(|n| u32::try_from(n).ok())
                .with_context(|| format!("\"{key}\" is not an unsigned 32-bit integer")),
        }
    };
    let frames = v["frames"]
        .as_array()
        .context("\"frames\" is missing or not an array")?
        .iter()
        .map(|f| {
            f.as_u64()
                .and_then(|n| u32::try_from(n).ok())
                .context("a frame index is not an unsigned integer")
        })
        .collect::<Result<Vec<u32>>>()?;
    let mut channels = Vec::new();
    for (i, b) in v["bones"]
        .as_array()
        .context("\"bones\" is missing or not an array")?
        .iter()
        .enumerate()
    {
        let id = b["id"]
            .as_u64()
            .and_then(|n| u32::try_from(n).ok())
            .with_context(|| format!("bones[{i}].id is not an unsigned integer"))?;
        let rotations = b["rotation"]
            .as_array()
            .with_context(|| format!("bones[{i}].rotation is not an array"))?
            .iter()
            .map(|q| floats::<4>(q, &format!("bones[{i}].rotation key")))
            .collect::<Result<Vec<_>>>()?;
        let translations = match &b["translation"] {
            Value::Null => None,
            t => Some(
                t.as_array()
                    .with_context(|| format!("bones[{i}].translation is not an array"))?
                    .iter()
                    .map(|x| floats::<3>(x, &format!("bones[{i}].translation key")))
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        channels.push(Channel {
            bone_id: id,
            rotations,
            translations,
            rotation_ints: None,
            translation_ints: None,
            scales: None,
            scale_ints: None,
        });
    }
    Ok(Animation {
        format_version: u32_of("format_version", 2)?,
        duration: num(&v["duration"], "\"duration\"")?,
        interval: num(&v["interval"], "\"interval\"")?,
        root_bone_id: u32_of("root_bone_id", 3)?,
        evnt_id: u32_of("evnt", 0)?,
        looping: v["looping"].as_bool(),
        frames,
        channels,
        game: retro_anim::Game::Mp1,
    })
}

/// Encodes with the flags' version and budgets.
pub fn encode_with(
    anim: &Animation,
    flags: &EncodeFlags,
    skeleton: Option<&retro_anim::cinf::Cinf>,
) -> Result<retro_anim::encode::Encoded, retro_anim::Error> {
    let opts = EncodeOptions {
        max_rotation_error_deg: flags.max_rotation_error,
        max_translation_error: flags.max_translation_error,
        keep_all_frames: flags.keep_all_frames,
        baseline: flags.baseline,
        max_position_error: flags.max_position_error,
    };
    if flags.version == "0" {
        encode_v0(anim, skeleton)
    } else {
        encode_v2(anim, &opts, skeleton)
    }
}

/// Encodes and writes; prints the report.
pub fn encode_and_write(anim: &Animation, flags: &EncodeFlags, input: &Path) -> Result<ExitCode> {
    check_not_input(&flags.output, &[input], flags.force)?;
    let skeleton = match &flags.skeleton {
        Some(p) => Some(parse_cinf(p, &read(p)?)?),
        None => None,
    };
    let encoded = encode_with(anim, flags, skeleton.as_ref())
        .with_context(|| format!("{}: cannot encode", input.display()))?;
    write_atomic(&flags.output, &encoded.bytes)?;
    let text = if flags.json {
        report_json(&encoded.report, &flags.output)
    } else {
        report_text(&encoded.report, &flags.output, &flags.version)
    };
    emit(&text)?;
    Ok(ExitCode::SUCCESS)
}

pub fn report_text(r: &EncodeReport, out: &Path, version: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: ANIM version {version}, {} bytes, {} of {} frames kept, {} bits per key",
        out.display(),
        r.bytes,
        r.frames_kept,
        r.frames_total,
        r.bits_per_key
    );
    if let (Some(d), Some(m)) = (r.rotation_divisor, r.translation_multiplier) {
        let _ = writeln!(s, "  rotDiv {d}, transMult {m}");
    }
    let _ = writeln!(
        s,
        "  rotation error: max {:.5}°, mean {:.5}°",
        r.max_rotation_error_deg, r.mean_rotation_error_deg
    );
    let _ = writeln!(
        s,
        "  translation error: max {:.7}, mean {:.7}",
        r.max_translation_error, r.mean_translation_error
    );
    if let Some(m) = r.max_model_position_error {
        let _ = writeln!(s, "  model-space joint position error: max {m:.7}");
    }
    for n in &r.notes {
        let _ = writeln!(s, "  note: {n}");
    }
    s
}

pub fn report_json(r: &EncodeReport, out: &Path) -> String {
    let opt_f = |v: Option<f64>| v.map_or("null".to_string(), json::fmt_f64);
    let notes: Vec<String> = r.notes.iter().map(|n| json::string(n)).collect();
    format!(
        "{{\n \"output\": {},\n \"bytes\": {},\n \"frames_kept\": {},\n \"frames_total\": {},\n \"bits_per_key\": {},\n \"rotation_divisor\": {},\n \"translation_multiplier\": {},\n \"max_rotation_error_deg\": {},\n \"mean_rotation_error_deg\": {},\n \"max_translation_error\": {},\n \"mean_translation_error\": {},\n \"max_model_position_error\": {},\n \"notes\": [{}]\n}}\n",
        json::string(&out.display().to_string()),
        r.bytes,
        r.frames_kept,
        r.frames_total,
        r.bits_per_key,
        r.rotation_divisor.map_or("null".into(), |d| d.to_string()),
        r.translation_multiplier.map_or("null".into(), json::fmt_f32),
        json::fmt_f64(r.max_rotation_error_deg),
        json::fmt_f64(r.mean_rotation_error_deg),
        json::fmt_f64(r.max_translation_error),
        json::fmt_f64(r.mean_translation_error),
        opt_f(r.max_model_position_error),
        notes.join(", ")
    )
}

/// A glTF animation as the encoder's input: the file's only animation, on the `--skeleton`.
fn animation_from_gltf(args: &EncodeArgs, bytes: &[u8]) -> Result<Animation> {
    let Some(skeleton) = &args.flags.skeleton else {
        bail!(
            "{}: a glTF input needs --skeleton (the CINF its joints are matched to)",
            args.input.display()
        );
    };
    let cinf = parse_cinf(skeleton, &read(skeleton)?)?;
    let load = crate::import::buffer_loader(&args.input);
    let mut found = retro_anim_gltf::import::import(
        bytes,
        &load,
        &cinf,
        None,
        false,
        &retro_anim_gltf::import::ImportOptions::default(),
    )
    .with_context(|| format!("{}", args.input.display()))?;
    match found.pop() {
        Some(im) => Ok(im.animation),
        None => bail!("{}: no animation", args.input.display()),
    }
}

/// `retroanim encode`.
pub fn encode(args: &EncodeArgs) -> Result<ExitCode> {
    let bytes = read(&args.input)?;
    let is_gltf = args
        .input
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("glb") || e.eq_ignore_ascii_case("gltf"));
    if is_gltf || bytes.starts_with(b"glTF") {
        let anim = animation_from_gltf(args, &bytes)?;
        return encode_and_write(&anim, &args.flags, &args.input);
    }
    let text = String::from_utf8(bytes)
        .with_context(|| format!("{}: not UTF-8 text", args.input.display()))?;
    let anim = animation_from_json(&text).with_context(|| format!("{}", args.input.display()))?;
    if anim.channels.is_empty() {
        bail!("{}: no bones to encode", args.input.display());
    }
    encode_and_write(&anim, &args.flags, &args.input)
}

/// `retroanim recompress`.
pub fn recompress(args: &RecompressArgs) -> Result<ExitCode> {
    let bytes = read(&args.input)?;
    let anim = parse_anim(&args.input, &bytes)?
        .decode(DecodeMode::Engine)
        .with_context(|| format!("{}", args.input.display()))?;
    encode_and_write(&anim, &args.flags, &args.input)
}
