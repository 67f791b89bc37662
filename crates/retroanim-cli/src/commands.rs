//! The subcommands. Each works file by file and keeps going after a bad file.

use anyhow::{Context, Result};
use retro_anim::anim::Anim;
use retro_anim::verify::Severity;
use retro_anim::{json, DecodeMode};
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))
}

fn parse_anim(path: &Path, bytes: &[u8]) -> Result<Anim> {
    Anim::parse(bytes).with_context(|| format!("{}", path.display()))
}

fn parse_anim_bare(bytes: &[u8]) -> Result<Anim> {
    Ok(Anim::parse(bytes)?)
}

/// Writes to stdout, treating a closed pipe (`| head`) as success.
fn emit(text: &str) -> Result<()> {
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
pub fn info(files: &[std::path::PathBuf]) -> Result<ExitCode> {
    let mut failed = 0;
    for path in files {
        match read(path).and_then(|b| Ok(anim_summary(path, &b, &parse_anim(path, &b)?))) {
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
                a.translation_map.len() * 128 + a.translated_channel_count() * 96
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

/// `retroanim dump`.
pub fn dump(path: &Path, mode: DecodeMode) -> Result<ExitCode> {
    let bytes = read(path)?;
    let anim = parse_anim(path, &bytes)?;
    let decoded = anim
        .decode(mode)
        .with_context(|| format!("{}", path.display()))?;
    emit(&json::animation(&decoded, mode == DecodeMode::Engine))?;
    Ok(ExitCode::SUCCESS)
}

/// `retroanim verify`.
pub fn verify(files: &[std::path::PathBuf], warnings: bool) -> Result<ExitCode> {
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
        let anim = match parse_anim_bare(&bytes) {
            Ok(a) => (a, bytes),
            Err(e) => {
                failed += 1;
                let _ = writeln!(out, "{}: error [parse] {e:#}", path.display());
                continue;
            }
        };
        let findings = retro_anim::verify::verify(&anim.0, &anim.1);
        let errors = findings
            .iter()
            .filter(|f| f.severity == Severity::Error)
            .count();
        for f in &findings {
            if f.severity == Severity::Error || warnings {
                let _ = writeln!(
                    out,
                    "{}: {} [{}] at 0x{:X}: {}",
                    path.display(),
                    if f.severity == Severity::Error {
                        "error"
                    } else {
                        "warning"
                    },
                    f.rule,
                    f.offset,
                    f.message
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
