//! The subcommands. Each works file by file and keeps going after a bad file.

use crate::filetype::FileType;
use anyhow::{Context, Result};
use retro_anim::anim::Anim;
use retro_anim::cinf::Cinf;
use retro_anim::evnt::Evnt;
use retro_anim::pose::PoseMode;
use retro_anim::sample::Interpolation;
use retro_anim::DecodeMode;
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

pub(crate) fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))
}

pub(crate) fn parse_anim(path: &Path, bytes: &[u8]) -> Result<Anim> {
    Anim::parse(bytes, retro_anim::Game::Mp1).with_context(|| format!("{}", path.display()))
}

pub(crate) fn parse_cinf(path: &Path, bytes: &[u8]) -> Result<Cinf> {
    Cinf::parse(bytes, retro_anim::Game::Mp1).with_context(|| format!("{} (CINF)", path.display()))
}

fn parse_evnt(path: &Path, bytes: &[u8]) -> Result<Evnt> {
    Evnt::parse(bytes).with_context(|| format!("{} (EVNT)", path.display()))
}

fn cinf_summary(path: &Path, bytes: &[u8], c: &Cinf) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: CINF skeleton, {} bytes, {} bones, {} in the build order, {} names",
        path.display(),
        bytes.len(),
        c.bones.len(),
        c.build_order.len(),
        c.names.len()
    );
    for b in &c.bones {
        let name = c.name_of(b.id).unwrap_or_default();
        let _ = writeln!(
            s,
            "  bone {:>2} {:<16} parent {:>2}  origin ({}, {}, {})",
            b.id, name, b.parent_id, b.origin[0], b.origin[1], b.origin[2]
        );
    }
    let findings = c.validate();
    if !findings.is_empty() {
        let _ = writeln!(s, "  {} problems (run `retroanim verify`)", findings.len());
    }
    if !c.trailing.is_empty() {
        let _ = writeln!(s, "  {} trailing bytes (PAK padding)", c.trailing.len());
    }
    s
}

fn evnt_summary(path: &Path, bytes: &[u8], e: &Evnt) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: EVNT version {}, {} bytes: {} bool, {} int32, {} particle, {} sound events",
        path.display(),
        e.version,
        bytes.len(),
        e.bool_pois.len(),
        e.int32_pois.len(),
        e.particle_pois.len(),
        e.sound_pois.len()
    );
    let mut all: Vec<(f32, &str, String)> = Vec::new();
    all.extend(
        e.bool_pois
            .iter()
            .map(|p| (p.base.time.seconds, "bool", p.base.name_str())),
    );
    all.extend(
        e.int32_pois
            .iter()
            .map(|p| (p.base.time.seconds, "int32", p.base.name_str())),
    );
    all.extend(
        e.particle_pois
            .iter()
            .map(|p| (p.base.time.seconds, "particle", p.base.name_str())),
    );
    all.extend(
        e.sound_pois
            .iter()
            .map(|p| (p.base.time.seconds, "sound", p.base.name_str())),
    );
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    for (t, kind, name) in all {
        let _ = writeln!(s, "  {t:>8.4} s  {kind:<8} {name}");
    }
    s
}

/// Writes to stdout, treating a closed pipe (`| head`) as success.
pub(crate) fn emit(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("writing to stdout"),
    }
}

fn status(failed: usize) -> ExitCode {
    if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

/// `retroanim info`.
pub fn info(
    files: &[std::path::PathBuf],
    forced: Option<FileType>,
    as_json: bool,
) -> Result<ExitCode> {
    let mut failed = 0;
    for path in files {
        if as_json {
            match dump_text(path, DecodeMode::Engine, forced) {
                Ok(text) => emit(&text)?,
                Err(e) => {
                    failed += 1;
                    eprintln!("retroanim: {e:#}");
                }
            }
            continue;
        }
        let summary = read(path).and_then(|b| match FileType::detect(path, &b, forced) {
            FileType::Anim => Ok(anim_summary(path, &b, &parse_anim(path, &b)?)),
            FileType::Cinf => Ok(cinf_summary(path, &b, &parse_cinf(path, &b)?)),
            FileType::Evnt => Ok(evnt_summary(path, &b, &parse_evnt(path, &b)?)),
            other => crate::formats::summary(path, &b, other),
        });
        match summary {
            Ok(text) => emit(&text)?,
            Err(e) => {
                failed += 1;
                eprintln!("retroanim: {e:#}");
            }
        }
    }
    Ok(status(failed))
}

fn fps(interval: f32) -> String {
    if interval > 0.0 {
        format!("{:.3}", 1.0 / f64::from(interval))
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        "?".into()
    }
}

fn evnt(id: u32) -> String {
    if id == 0 {
        "none".into()
    } else {
        format!("0x{id:08X}")
    }
}

fn anim_summary(path: &Path, bytes: &[u8], anim: &Anim) -> String {
    let mut s = String::new();
    let decoded = anim.decode(DecodeMode::Engine);
    let _ = writeln!(
        s,
        "{}: ANIM version {}, {} bytes",
        path.display(),
        anim.version(),
        bytes.len()
    );
    match anim {
        Anim::V0(a) => {
            let k = a.key_count;
            let _ = writeln!(
                s,
                "  duration {} s, interval {} s ({} fps), {k} keys, one per frame",
                a.duration.seconds,
                a.interval.seconds,
                fps(a.interval.seconds)
            );
            let _ = writeln!(
                s,
                "  {} channels ({} translated), bone map of {} entries, 32-bit floats ({} bits per key)",
                a.translation_map.len(),
                a.translated_channel_count(),
                a.bone_map.len(),
                a.bits_per_frame()
            );
            let _ = writeln!(
                s,
                "  EVNT {}, root bone {}",
                evnt(a.evnt_id),
                a.root_bone_id
            );
        }
        Anim::V2(a) => {
            let frames = a.keyed_frames();
            let _ = writeln!(
                s,
                "  duration {} s, interval {} s ({} fps), {} frame slots, {} keyed frames, {}",
                a.duration,
                a.interval,
                fps(a.interval),
                a.bitmap_bit_count,
                frames.len(),
                if a.looping != 0 {
                    "looping"
                } else {
                    "not looping"
                }
            );
            let _ = writeln!(
                s,
                "  {} channels, {} bits per key, bitstream {} words, rotDiv {}, transMult {}",
                a.channels.len(),
                a.bits_per_key(),
                a.bitstream.len(),
                a.rotation_divisor,
                a.translation_multiplier
            );
            let _ = writeln!(
                s,
                "  scratch size {} (engine needs {}), EVNT {}, root bone {}",
                a.scratch_size,
                a.scratch_need(),
                evnt(a.evnt_id),
                a.root_bone_id
            );
        }
    }
    match decoded {
        Ok(d) => {
            let bones: Vec<String> = d
                .channels
                .iter()
                .map(|c| {
                    if c.translations.is_some() {
                        format!("{}+T", c.bone_id)
                    } else {
                        c.bone_id.to_string()
                    }
                })
                .collect();
            let _ = writeln!(s, "  bones (+T = translated): {}", bones.join(" "));
            if d.format_version == 2 {
                let _ = writeln!(s, "  keyed frames: {}", ranges(&d.frames));
            }
        }
        Err(e) => {
            let _ = writeln!(s, "  cannot decode: {e}");
        }
    }
    if !anim.trailing().is_empty() {
        let _ = writeln!(
            s,
            "  {} trailing bytes (PAK padding)",
            anim.trailing().len()
        );
    }
    s
}

/// "0-4 6 8-10" for a sorted list of frames.
fn ranges(v: &[u32]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        parts.push(if i == j {
            v[i].to_string()
        } else {
            format!("{}-{}", v[i], v[j])
        });
        i = j + 1;
    }
    parts.join(" ")
}

/// The JSON form of any supported file.
fn dump_text(path: &Path, mode: DecodeMode, forced: Option<FileType>) -> Result<String> {
    let bytes = read(path)?;
    Ok(match FileType::detect(path, &bytes, forced) {
        FileType::Anim => {
            let decoded = parse_anim(path, &bytes)?
                .decode(mode)
                .with_context(|| format!("{}", path.display()))?;
            decoded.to_json(mode == DecodeMode::Engine)
        }
        FileType::Cinf => parse_cinf(path, &bytes)?.to_json(),
        FileType::Evnt => parse_evnt(path, &bytes)?.to_json(),
        other => crate::formats::dump(path, &bytes, other)?,
    })
}

/// `retroanim dump`.
pub fn dump(path: &Path, mode: DecodeMode, forced: Option<FileType>) -> Result<ExitCode> {
    emit(&dump_text(path, mode, forced)?)?;
    Ok(ExitCode::SUCCESS)
}

/// `retroanim verify`.
pub fn verify(
    files: &[std::path::PathBuf],
    warnings: bool,
    skeleton: Option<&Path>,
    forced: Option<FileType>,
) -> Result<ExitCode> {
    let skeleton = match skeleton {
        Some(p) => Some(parse_cinf(p, &read(p)?)?),
        None => None,
    };
    let mut failed = 0;
    let mut out = String::new();
    for path in files {
        let bytes = match std::fs::read(path) {
            Ok(b) => b,
            Err(e) => {
                failed += 1;
                let _ = writeln!(out, "{}: error [read] {e}", path.display());
                continue;
            }
        };
        let kind = FileType::detect(path, &bytes, forced);
        let parsed = crate::formats::verify(&bytes, kind, skeleton.as_ref());
        let findings = match parsed {
            Ok(f) => f,
            Err(e) => {
                failed += 1;
                let _ = writeln!(out, "{}: error [parse] {e}", path.display());
                continue;
            }
        };
        let mut errors = 0;
        // One line per finding: FILE: severity [rule] at 0xOFFSET: message
        for (error, rule, offset, message) in &findings {
            errors += usize::from(*error);
            if *error || warnings {
                let _ = writeln!(
                    out,
                    "{}: {} [{rule}] at 0x{offset:X}: {message}",
                    path.display(),
                    if *error { "error" } else { "warning" },
                );
            }
        }
        if errors == 0 {
            let _ = writeln!(out, "{}: ok", path.display());
        } else {
            failed += 1;
        }
    }
    emit(&out)?;
    Ok(status(failed))
}

/// `retroanim pose`.
pub fn pose(args: &crate::PoseArgs) -> Result<ExitCode> {
    let bytes = read(&args.anim)?;
    let anim = parse_anim(&args.anim, &bytes)?
        .decode(DecodeMode::Engine)
        .with_context(|| format!("{}", args.anim.display()))?;
    let cinf = match &args.skeleton {
        Some(p) => Some(parse_cinf(p, &read(p)?)?),
        None => None,
    };
    let interp = match args.interpolation {
        crate::InterpArg::Engine => Interpolation::Engine,
        crate::InterpArg::Smooth => Interpolation::Smooth,
    };
    let mode = match args.mode {
        crate::ModeArg::Engine => PoseMode::Engine,
        crate::ModeArg::Baked => PoseMode::Baked,
    };
    let rig = cinf.as_ref().map(retro_anim::pose::Rig::new);
    let request = retro_anim::pose::PoseRequest {
        times: args.time.clone(),
        every_frame: args.every_frame,
        options: retro_anim::pose::PoseOptions {
            mode,
            interpolation: interp,
        },
        skeleton_name: args
            .skeleton
            .as_ref()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned()),
    };
    let doc = retro_anim::pose::pose_document(&anim, rig.as_ref(), &request)
        .map_err(|_| anyhow::anyhow!("give at least one --time or --every-frame"))?;
    emit(&doc.to_json())?;
    Ok(ExitCode::SUCCESS)
}
