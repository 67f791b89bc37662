//! The readable one-file summaries `retroanim info` prints.

use crate::ancs::Ancs;
use crate::anim::Anim;
use crate::check::Severity;
use crate::cinf::Cinf;
use crate::cmdl::Cmdl;
use crate::cskr::Cskr;
use crate::evnt::Evnt;
use crate::pak::Pak;
use crate::DecodeMode;
use core::fmt::Write as _;

pub(super) fn cinf(name: &str, len: usize, c: &Cinf) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: CINF skeleton, {} bytes, {} bones, {} in the build order, {} names",
        name,
        len,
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
    let errors = findings
        .iter()
        .filter(|f| f.severity == Severity::Error)
        .count();
    let warnings = findings.len() - errors;
    let plural = |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    if errors > 0 {
        let _ = writeln!(s, "  {} (run `retroanim verify`)", plural(errors, "error"));
    }
    if warnings > 0 {
        let _ = writeln!(
            s,
            "  {} (run `retroanim verify -w`)",
            plural(warnings, "warning")
        );
    }
    if !c.trailing.is_empty() {
        let _ = writeln!(s, "  {} trailing bytes (PAK padding)", c.trailing.len());
    }
    s
}

pub(super) fn evnt(name: &str, len: usize, e: &Evnt) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: EVNT version {}, {} bytes: {} bool, {} int32, {} particle, {} sound events",
        name,
        e.version,
        len,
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

fn evnt_id(id: u32) -> String {
    if id == 0 {
        "none".into()
    } else {
        format!("0x{id:08X}")
    }
}

pub(super) fn anim(name: &str, len: usize, anim: &Anim) -> (String, bool) {
    let mut s = String::new();
    let mut complete = true;
    let decoded = anim.decode(DecodeMode::Engine);
    let mp2 = anim.game() == crate::Game::Mp2;
    let _ = writeln!(
        s,
        "{}: {}ANIM version {}, {} bytes",
        name,
        if mp2 { "MP2 " } else { "" },
        anim.version(),
        len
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
            let tracks = if mp2 {
                format!(
                    "{} rotated, {} translated, {} scaled",
                    a.rotated_channel_count(),
                    a.translated_channel_count(),
                    a.scaled_channel_count()
                )
            } else {
                format!("{} translated", a.translated_channel_count())
            };
            let _ = writeln!(
                s,
                "  {} channels ({tracks}), bone map of {} entries, 32-bit floats ({} bits per key)",
                a.translation_map.len(),
                a.bone_map.len(),
                a.bits_per_frame()
            );
            if mp2 {
                let _ = writeln!(
                    s,
                    "  root bone {} (events live in the ANCS)",
                    a.root_bone_id
                );
            } else {
                let _ = writeln!(
                    s,
                    "  EVNT {}, root bone {}",
                    evnt_id(a.evnt_id),
                    a.root_bone_id
                );
            }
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
            if mp2 {
                let _ = writeln!(
                    s,
                    "  scaleMult {}, scratch size {} (engine needs {}), root bone {} (events live in the ANCS)",
                    a.scale_multiplier,
                    a.scratch_size,
                    a.scratch_need(),
                    a.root_bone_id
                );
            } else {
                let _ = writeln!(
                    s,
                    "  scratch size {} (engine needs {}), EVNT {}, root bone {}",
                    a.scratch_size,
                    a.scratch_need(),
                    evnt_id(a.evnt_id),
                    a.root_bone_id
                );
            }
        }
    }
    match decoded {
        Ok(d) => {
            let bones: Vec<String> = d
                .channels
                .iter()
                .map(|c| {
                    let mut b = c.bone_id.to_string();
                    if mp2 && c.rotation_ints.is_none() && d.format_version == 2 {
                        b.push_str("-R");
                    }
                    if c.translations.is_some() {
                        b.push_str("+T");
                    }
                    if c.scales.is_some() {
                        b.push_str("+S");
                    }
                    b
                })
                .collect();
            let legend = if mp2 {
                "+T = translated, +S = scaled, -R = no rotation"
            } else {
                "+T = translated"
            };
            let _ = writeln!(s, "  bones ({legend}): {}", bones.join(" "));
            if d.format_version == 2 {
                let _ = writeln!(s, "  keyed frames: {}", ranges(&d.frames));
            }
        }
        Err(e) => {
            let _ = writeln!(s, "  cannot decode: {e}");
            complete = false;
        }
    }
    if !anim.trailing().is_empty() {
        let _ = writeln!(
            s,
            "  {} trailing bytes (PAK padding)",
            anim.trailing().len()
        );
    }
    (s, complete)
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

pub(super) fn cmdl(p: &str, len: usize, m: &Cmdl) -> String {
    let mut s = String::new();
    let c = m.counts();
    let _ = writeln!(
        s,
        "{p}: CMDL version {}, {} bytes, {} surfaces, {} material sets",
        m.version,
        len,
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
    s
}

pub(super) fn cskr(p: &str, len: usize, k: &Cskr) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{p}: CSKR, {} bytes, {} skin rules covering {} vertices",
        len,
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
    s
}

pub(super) fn ancs(p: &str, len: usize, a: &Ancs) -> String {
    let mut s = String::new();
    let index = a.character_index();
    let _ = writeln!(
        s,
        "{p}: ANCS version {}, {} bytes, {} characters, {} meta-animations",
        a.version,
        len,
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
            let ids: Vec<String> = an.anim_ids().iter().map(|i| format!("0x{i:08X}")).collect();
            let _ = writeln!(
                s,
                "    {:<20} {:<11} ANIM {}",
                String::from_utf8_lossy(&an.name),
                an.kind.map_or("?", |k| k.name()),
                ids.join(" ")
            );
        }
    }
    s
}

pub(super) fn pak(p: &str, len: usize, k: &Pak) -> String {
    let mut s = String::new();
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    for e in k.resources() {
        *counts.entry(e.kind.as_str().into_owned()).or_default() += 1;
    }
    let parts: Vec<String> = counts.iter().map(|(t, n)| format!("{n} {t}")).collect();
    let _ = writeln!(
        s,
        "{p}: PAK, {} bytes, {} resources ({}), {} named",
        len,
        k.resources().len(),
        parts.join(", "),
        k.names().len()
    );
    s
}
