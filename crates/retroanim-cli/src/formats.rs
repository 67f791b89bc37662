//! `info`, `dump` and `verify` for the character and archive formats: CMDL, CSKR, ANCS, PAK.

use crate::filetype::FileType;
use anyhow::{Context, Result};
use retro_anim::ancs::Ancs;
use retro_anim::cinf::Cinf;
use retro_anim::cmdl::Cmdl;
use retro_anim::cskr::Cskr;
use retro_anim::evnt::Evnt;
use retro_anim::pak::Pak;
use retro_anim::verify::Severity;
use retro_anim::{Anim, DecodeMode};
use std::fmt::Write as _;
use std::path::Path;

/// A verify finding: (is error, rule, byte offset, message).
pub type Line = (bool, &'static str, usize, String);

fn roundtrip(written: Vec<u8>, bytes: &[u8]) -> Option<Line> {
    (written != bytes).then(|| {
        (
            true,
            "roundtrip",
            0,
            "rewriting the file differs from the input".to_string(),
        )
    })
}

/// One readable summary.
pub fn summary(path: &Path, bytes: &[u8], kind: FileType) -> Result<String> {
    let mut s = String::new();
    let p = path.display();
    match kind {
        FileType::Cmdl => {
            let m =
                Cmdl::parse(bytes, retro_anim::Game::Mp1).with_context(|| format!("{p} (CMDL)"))?;
            let c = m.counts();
            let _ = writeln!(
                s,
                "{p}: CMDL version {}, {} bytes, {} surfaces, {} material sets",
                m.version,
                bytes.len(),
                m.surfaces.len(),
                m.material_sets.len()
            );
            let _ = writeln!(
                s,
                "  {} positions, {} normals ({}), {} colours, {} UVs{}",
                c.positions,
                c.normals,
                if m.flags & 2 != 0 { "s16" } else { "f32" },
                c.colors,
                c.float_uvs,
                c.short_uvs
                    .map_or(String::new(), |n| format!(", {n} short UVs"))
            );
            let _ = writeln!(
                s,
                "  bounds ({}, {}, {}) .. ({}, {}, {})",
                m.bounds_min[0],
                m.bounds_min[1],
                m.bounds_min[2],
                m.bounds_max[0],
                m.bounds_max[1],
                m.bounds_max[2]
            );
            let mesh = m.mesh();
            for (i, surf) in m.surfaces.iter().enumerate() {
                let layout = m
                    .surface_layout(i)
                    .map(|l| {
                        l.attributes
                            .iter()
                            .map(|(a, _)| a.name())
                            .collect::<Vec<_>>()
                            .join(" ")
                    })
                    .unwrap_or_else(|e| format!("? ({e})"));
                let tris = mesh
                    .as_ref()
                    .ok()
                    .and_then(|me| me.surfaces.get(i))
                    .map_or(0, |ms| ms.triangles.len());
                let _ = writeln!(
                    s,
                    "  surface {i}: material {}, {tris} triangles, attributes {layout}",
                    surf.material_index
                );
            }
        }
        FileType::Cskr => {
            let k =
                Cskr::parse(bytes, retro_anim::Game::Mp1).with_context(|| format!("{p} (CSKR)"))?;
            let _ = writeln!(
                s,
                "{p}: CSKR, {} bytes, {} skin rules covering {} vertices",
                bytes.len(),
                k.rules.len(),
                k.vertex_total()
            );
            for (i, r) in k.rules.iter().enumerate() {
                let w: Vec<String> = r
                    .weights
                    .iter()
                    .map(|w| format!("bone {} × {}", w.bone_id, w.weight))
                    .collect();
                let _ = writeln!(
                    s,
                    "  rule {i}: {} vertices, {}",
                    r.vertex_count,
                    w.join(", ")
                );
            }
        }
        FileType::Ancs => {
            let a =
                Ancs::parse(bytes, retro_anim::Game::Mp1).with_context(|| format!("{p} (ANCS)"))?;
            let index = a.character_index();
            let _ = writeln!(
                s,
                "{p}: ANCS version {}, {} bytes, {} characters, {} meta-animations",
                a.version,
                bytes.len(),
                index.len(),
                a.animation_set.animations.len()
            );
            for c in &index {
                let _ = writeln!(
                    s,
                    "  character {} \"{}\": CMDL 0x{:08X}, CSKR 0x{:08X}, CINF 0x{:08X}",
                    c.index,
                    String::from_utf8_lossy(&c.name),
                    c.cmdl,
                    c.cskr,
                    c.cinf
                );
                for an in &c.animations {
                    let ids: Vec<String> =
                        an.anim_ids().iter().map(|i| format!("0x{i:08X}")).collect();
                    let _ = writeln!(
                        s,
                        "    {:<20} {:<11} ANIM {}",
                        String::from_utf8_lossy(&an.name),
                        an.kind.map_or("?", |k| k.name()),
                        ids.join(" ")
                    );
                }
            }
        }
        FileType::Pak => {
            let k =
                Pak::parse(bytes, retro_anim::Game::Mp1).with_context(|| format!("{p} (PAK)"))?;
            let mut counts = std::collections::BTreeMap::<String, usize>::new();
            for e in k.resources() {
                *counts.entry(e.kind.as_str().into_owned()).or_default() += 1;
            }
            let parts: Vec<String> = counts.iter().map(|(t, n)| format!("{n} {t}")).collect();
            let _ = writeln!(
                s,
                "{p}: PAK, {} bytes, {} resources ({}), {} named",
                bytes.len(),
                k.resources().len(),
                parts.join(", "),
                k.names().len()
            );
        }
        _ => {}
    }
    Ok(s)
}

/// The JSON form.
pub fn dump(path: &Path, bytes: &[u8], kind: FileType) -> Result<String> {
    let p = path.display();
    Ok(match kind {
        FileType::Cmdl => Cmdl::parse(bytes, retro_anim::Game::Mp1)
            .with_context(|| format!("{p} (CMDL)"))?
            .to_json(),
        FileType::Cskr => Cskr::parse(bytes, retro_anim::Game::Mp1)
            .with_context(|| format!("{p} (CSKR)"))?
            .to_json(),
        FileType::Ancs => Ancs::parse(bytes, retro_anim::Game::Mp1)
            .with_context(|| format!("{p} (ANCS)"))?
            .to_json(),
        FileType::Pak => Pak::parse(bytes, retro_anim::Game::Mp1)
            .with_context(|| format!("{p} (PAK)"))?
            .to_listing_json()?,
        _ => String::new(),
    })
}

/// Byte-exact rewrite plus the format's own checks. A PAK is checked as an archive and then
/// resource by resource (in parallel), each finding naming the resource.
pub fn verify(
    bytes: &[u8],
    kind: FileType,
    skeleton: Option<&Cinf>,
) -> Result<Vec<Line>, retro_anim::Error> {
    let mut v: Vec<Line> = Vec::new();
    match kind {
        FileType::Anim => {
            let a = Anim::parse(bytes, retro_anim::Game::Mp1)?;
            v.extend(
                retro_anim::verify::verify(&a, bytes)
                    .into_iter()
                    .map(|f| (f.severity == Severity::Error, f.rule, f.offset, f.message)),
            );
            if let Some(c) = skeleton {
                v.extend(anim_against_skeleton(&a, c));
            }
        }
        FileType::Cinf => {
            let c = Cinf::parse(bytes, retro_anim::Game::Mp1)?;
            v.extend(
                c.validate()
                    .into_iter()
                    .map(|f| (true, f.rule, f.offset, f.message)),
            );
            v.extend(roundtrip(c.write(), bytes));
        }
        FileType::Evnt => {
            let e = Evnt::parse(bytes)?;
            v.extend(roundtrip(e.write(), bytes));
        }
        FileType::Cmdl => {
            let m = Cmdl::parse(bytes, retro_anim::Game::Mp1)?;
            v.extend(roundtrip(m.write(), bytes));
            v.extend(
                m.validate()
                    .into_iter()
                    .map(|f| (f.severity == Severity::Error, f.rule, f.offset, f.message)),
            );
        }
        FileType::Cskr => {
            let k = Cskr::parse(bytes, retro_anim::Game::Mp1)?;
            v.extend(roundtrip(k.write(), bytes));
            v.extend(
                k.validate(skeleton, None, None)
                    .into_iter()
                    .map(|f| (f.severity == Severity::Error, f.rule, f.offset, f.message)),
            );
        }
        FileType::Ancs => {
            let a = Ancs::parse(bytes, retro_anim::Game::Mp1)?;
            v.extend(roundtrip(a.write(), bytes));
        }
        FileType::Pak => {
            let k = Pak::parse(bytes, retro_anim::Game::Mp1)?;
            v.extend(roundtrip(k.write(), bytes));
            v.extend(
                k.validate()
                    .into_iter()
                    .map(|f| (true, f.rule, f.offset, f.message)),
            );
            v.extend(verify_resources(&k));
        }
    }
    Ok(v)
}

/// The format of a PAK resource type this tool checks, if any.
fn resource_type(kind: &[u8; 4]) -> Option<FileType> {
    match kind {
        b"ANIM" => Some(FileType::Anim),
        b"CINF" => Some(FileType::Cinf),
        b"EVNT" => Some(FileType::Evnt),
        b"CMDL" => Some(FileType::Cmdl),
        b"CSKR" => Some(FileType::Cskr),
        b"ANCS" => Some(FileType::Ancs),
        _ => None,
    }
}

/// Every resource of a known type, inflated and verified; findings point at the resource's
/// table entry and name the resource and the inner offset.
fn verify_resources(pak: &Pak) -> Vec<Line> {
    use rayon::prelude::*;
    let found: Vec<Vec<Line>> = (0..pak.resources().len())
        .into_par_iter()
        .map(|i| {
            let e = pak.resources()[i];
            let Some(kind) = resource_type(&e.kind.0) else {
                return Vec::new();
            };
            let at = pak.entry_offset(i);
            let name = format!("{} 0x{:08X}", e.kind.as_str(), e.id);
            let data = match pak.resource_data(i) {
                Ok(d) => d,
                Err(err) => return vec![(true, "resource-data", at, format!("{name}: {err}"))],
            };
            match verify(&data, kind, None) {
                Ok(lines) => lines
                    .into_iter()
                    .map(|(err, rule, off, msg)| {
                        (
                            err,
                            rule,
                            at,
                            format!("{name} at its byte 0x{off:X}: {msg}"),
                        )
                    })
                    .collect(),
                Err(err) => vec![(true, "resource-parse", at, format!("{name}: {err}"))],
            }
        })
        .collect();
    found.into_iter().flatten().collect()
}

/// An ANIM checked against the skeleton it will play on.
fn anim_against_skeleton(a: &Anim, c: &Cinf) -> Vec<(bool, &'static str, usize, String)> {
    let mut v = Vec::new();
    let Ok(d) = a.decode(DecodeMode::Engine) else {
        return v;
    };
    let offsets: Vec<usize> = match a {
        Anim::V2(x) => x.offsets().descriptors,
        Anim::V0(_) => d
            .channels
            .iter()
            .map(|ch| retro_anim::anim::v0::BONE_MAP_OFFSET + ch.bone_id as usize)
            .collect(),
    };
    for (ch, at) in d.channels.iter().zip(offsets) {
        if c.bone(ch.bone_id).is_none() {
            v.push((
                true,
                "skeleton-bone",
                at,
                format!(
                    "bone {} is animated but the skeleton has no such bone",
                    ch.bone_id
                ),
            ));
        }
    }
    if c.bone(retro_anim::pose::ROOT_MOTION_BONE).is_none() {
        v.push((
            true,
            "skeleton-root",
            0,
            "the skeleton has no bone 3 (the root the engine moves)".into(),
        ));
    }
    v
}
