//! `retroanim extract`: every character of every ANCS in the given archives, as one GLB each
//! (skeleton, mesh, all its named animations, events in extras), plus `index.json`.
//!
//! The mesh is the character's own CMDL skinned by its CSKR (the ids in its ANCS entry). A
//! character whose model or skin is in none of the archives (or has id 0 / FFFFFFFF) gets the
//! bone-shaped mesh instead; one whose model or skin is broken, or does not fit its skeleton,
//! gets the bone mesh too and the problem is listed in the failures. Each character's entry in
//! `index.json` says which in `"mesh"`: `"model"`, `"bones"`, or `"none"` when no GLB was
//! written.

use crate::commands::emit;
use crate::output::write_atomic;
use crate::pak::{open_pak, progress};
use anyhow::{Context, Result};
use rayon::prelude::*;
use retro_anim::ancs::{Ancs, CharacterIndex};
use retro_anim::cinf::Cinf;
use retro_anim::cmdl::Cmdl;
use retro_anim::cskr::Cskr;
use retro_anim::evnt::Evnt;
use retro_anim::json;
use retro_anim::pak::{FourCC, Pak};
use retro_anim::{Anim, Animation, DecodeMode};
use retro_anim_gltf::{
    export, export_character, skinned_mesh, AnimationSource, CharacterModel, EventSource,
    ExportOptions,
};
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `retroanim extract`.
#[derive(clap::Args, Debug)]
pub struct ExtractArgs {
    /// Game archives (.pak); resources are looked up across all of them.
    #[arg(required = true)]
    pub paks: Vec<PathBuf>,
    /// Output directory (created if missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Every resource of every archive, by (type, id); the first archive holding one wins.
struct Library {
    paks: Vec<(PathBuf, Pak)>,
    index: HashMap<(FourCC, u32), (usize, usize)>,
}

impl Library {
    /// Whether any archive holds this resource.
    fn has(&self, kind: &[u8; 4], id: u32) -> bool {
        self.index.contains_key(&(FourCC(*kind), id))
    }

    fn get(&self, kind: &[u8; 4], id: u32) -> Result<Vec<u8>, String> {
        let (p, r) = self.index.get(&(FourCC(*kind), id)).ok_or_else(|| {
            format!(
                "{} 0x{id:08X} is in none of the archives",
                String::from_utf8_lossy(kind)
            )
        })?;
        self.paks[*p]
            .1
            .resource_data(*r)
            .map(|d| d.into_owned())
            .map_err(|e| format!("{} 0x{id:08X}: {e}", String::from_utf8_lossy(kind)))
    }
}

fn safe_name(s: &str) -> String {
    let t: String = s
        .chars()
        .map(|c| {
            if c.is_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if t.is_empty() {
        "character".into()
    } else {
        t
    }
}

/// The character's CMDL and CSKR: `Ok(None)` when it has none in the archives (the bone mesh
/// stands in), `Err` when one is there but cannot be read.
fn load_model(lib: &Library, c: &CharacterIndex) -> Result<Option<(Cmdl, Cskr)>, String> {
    let absent = |id: u32| id == 0 || id == u32::MAX;
    if absent(c.cmdl) || absent(c.cskr) || !lib.has(b"CMDL", c.cmdl) || !lib.has(b"CSKR", c.cskr) {
        return Ok(None);
    }
    let cmdl = lib.get(b"CMDL", c.cmdl).and_then(|b| {
        Cmdl::parse(&b, retro_anim::Game::Mp1).map_err(|e| format!("CMDL 0x{:08X}: {e}", c.cmdl))
    })?;
    let cskr = lib.get(b"CSKR", c.cskr).and_then(|b| {
        Cskr::parse(&b, retro_anim::Game::Mp1).map_err(|e| format!("CSKR 0x{:08X}: {e}", c.cskr))
    })?;
    Ok(Some((cmdl, cskr)))
}

/// One decoded ANIM of a character: id, glTF name, keys, and its events with their file name.
type Decoded = (u32, String, Animation, Option<(Evnt, String)>);

/// What one character produced.
struct CharacterResult {
    json: String,
    failures: Vec<String>,
    /// What the export changed or left out (not failures).
    warnings: Vec<String>,
    anims: Vec<(u32, u32, f32)>,
}

fn extract_character(lib: &Library, c: &CharacterIndex, file: &str, out: &Path) -> CharacterResult {
    let name = String::from_utf8_lossy(&c.name).into_owned();
    let mut failures = Vec::new();
    let mut warnings: Vec<String> = Vec::new();
    let mut anims_meta = Vec::new();
    // Every distinct ANIM, named after the first animation that plays it alone (a Play), else
    // after a blend or random set that uses it, with its position in the set.
    let mut order: Vec<(u32, Option<u32>, String)> = Vec::new();
    for single in [true, false] {
        for a in &c.animations {
            if (a.anims.len() == 1) != single {
                continue;
            }
            let an = String::from_utf8_lossy(&a.name).into_owned();
            for (i, r) in a.anims.iter().enumerate() {
                if !order.iter().any(|(id, _, _)| *id == r.anim) {
                    let label = if single {
                        an.clone()
                    } else {
                        format!("{an}_{i}")
                    };
                    order.push((r.anim, r.evnt, label));
                }
            }
        }
    }
    let mut decoded: Vec<Decoded> = Vec::new();
    for (id, evnt, label) in &order {
        let anim = lib
            .get(b"ANIM", *id)
            .and_then(|b| {
                Anim::parse(&b, retro_anim::Game::Mp1).map_err(|e| format!("ANIM 0x{id:08X}: {e}"))
            })
            .and_then(|a| {
                let v = a.version();
                a.decode(DecodeMode::Engine)
                    .map(|d| (v, d))
                    .map_err(|e| format!("ANIM 0x{id:08X}: {e}"))
            });
        match anim {
            Ok((v, d)) => {
                anims_meta.push((*id, v, d.duration));
                let ev_id = evnt
                    .filter(|&e| e != 0)
                    .or(Some(d.evnt_id).filter(|&e| e != 0));
                let events = ev_id.and_then(|e| {
                    match lib
                        .get(b"EVNT", e)
                        .and_then(|b| Evnt::parse(&b).map_err(|x| x.to_string()))
                    {
                        Ok(ev) => Some((ev, format!("{e:08X}.EVNT"))),
                        Err(err) => {
                            failures.push(format!("{name}: EVNT 0x{e:08X}: {err}"));
                            None
                        }
                    }
                });
                decoded.push((*id, label.clone(), d, events));
            }
            Err(e) => failures.push(format!("{name}: {e}")),
        }
    }
    let mut mesh = "bones";
    let glb = lib
        .get(b"CINF", c.cinf)
        .and_then(|b| {
            Cinf::parse(&b, retro_anim::Game::Mp1)
                .map_err(|e| format!("CINF 0x{:08X}: {e}", c.cinf))
        })
        .and_then(|cinf| {
            let sources: Vec<AnimationSource<'_>> = decoded
                .iter()
                .map(|(id, label, d, ev)| AnimationSource {
                    name: label.clone(),
                    source: format!("{id:08X}.ANIM"),
                    animation: d,
                    decode_mode: DecodeMode::Engine,
                    events: ev.as_ref().map(|(e, s)| EventSource { evnt: e, source: s }),
                })
                .collect();
            let opts = ExportOptions {
                skeleton_source: Some(format!("{:08X}.CINF", c.cinf)),
                ..ExportOptions::default()
            };
            // The model is checked on its own first, so that a bad model falls back to the
            // bone mesh while a bad animation still fails the character.
            let model = load_model(lib, c).and_then(|m| match m {
                Some((cmdl, cskr)) => match skinned_mesh(&cinf, &cmdl, &cskr) {
                    Ok(_) => Ok(Some((cmdl, cskr))),
                    Err(e) => Err(format!(
                        "CMDL 0x{:08X} + CSKR 0x{:08X} on CINF 0x{:08X}: {e}",
                        c.cmdl, c.cskr, c.cinf
                    )),
                },
                None => Ok(None),
            });
            let model = match model {
                Ok(m) => m,
                Err(e) => {
                    failures.push(format!("{name}: {e}; exported with the bone mesh"));
                    None
                }
            };
            let model_source = format!("{:08X}.CMDL", c.cmdl);
            let skin_source = format!("{:08X}.CSKR", c.cskr);
            let character = model.as_ref().map(|(cmdl, cskr)| CharacterModel {
                cmdl,
                cskr,
                name: &name,
                model_source: Some(&model_source),
                skin_source: Some(&skin_source),
            });
            let doc = match &character {
                Some(m) => {
                    mesh = "model";
                    export_character(&cinf, Some(m), &sources, &opts)
                }
                None => export(&cinf, &sources, &opts),
            };
            doc.and_then(|doc| {
                warnings.extend(doc.warnings.iter().map(|w| format!("{name}: {w}")));
                doc.to_glb()
            })
            .map_err(|e| format!("glTF export: {e}"))
        })
        .and_then(|bytes| write_atomic(&out.join(file), &bytes).map_err(|e| format!("{e:#}")));
    let glb_json = match glb {
        Ok(()) => json::string(file),
        Err(e) => {
            failures.push(format!("{name}: {e}"));
            mesh = "none";
            "null".into()
        }
    };
    let anims: Vec<String> = c
        .animations
        .iter()
        .map(|a| {
            format!(
                "{{\"name\": {}, \"anim_ids\": {}, \"kind\": {}}}",
                json::string(&String::from_utf8_lossy(&a.name)),
                json::int_array(&a.anim_ids()),
                a.kind.map_or("null".into(), |k| json::string(k.name()))
            )
        })
        .collect();
    CharacterResult {
        json: format!(
            "{{\"name\": {}, \"skeleton\": {}, \"model\": {}, \"skin\": {}, \"glb\": {glb_json}, \"mesh\": {}, \"animations\": [{}]}}",
            json::string(&name),
            c.cinf,
            c.cmdl,
            c.cskr,
            json::string(mesh),
            anims.join(", ")
        ),
        failures,
        warnings,
        anims: anims_meta,
    }
}

/// Runs `retroanim extract`.
pub fn run(args: &ExtractArgs) -> Result<ExitCode> {
    let mut failures: Vec<String> = Vec::new();
    let mut paks = Vec::new();
    for p in &args.paks {
        match open_pak(p) {
            Ok(k) => paks.push((p.clone(), k)),
            Err(e) => failures.push(format!("{e:#}")),
        }
    }
    let mut index = HashMap::new();
    for (pi, (_, pak)) in paks.iter().enumerate() {
        for (ri, e) in pak.resources().iter().enumerate() {
            index.entry((e.kind, e.id)).or_insert((pi, ri));
        }
    }
    let lib = Library { paks, index };
    std::fs::create_dir_all(&args.output)
        .with_context(|| format!("{}: cannot create", args.output.display()))?;
    // Every character of every ANCS, each with a unique GLB name.
    let mut jobs: Vec<(CharacterIndex, String)> = Vec::new();
    let mut used: HashMap<String, u32> = HashMap::new();
    for (path, pak) in &lib.paks {
        for (ri, e) in pak.resources().iter().enumerate() {
            if &e.kind.0 != b"ANCS" {
                continue;
            }
            let ancs = pak
                .resource_data(ri)
                .map_err(|x| x.to_string())
                .and_then(|b| Ancs::parse(&b, retro_anim::Game::Mp1).map_err(|x| x.to_string()));
            match ancs {
                Ok(a) => {
                    for c in a.character_index() {
                        let base = safe_name(&String::from_utf8_lossy(&c.name));
                        let n = used.entry(base.clone()).or_insert(0);
                        *n += 1;
                        let file = if *n == 1 {
                            format!("{base}.glb")
                        } else {
                            format!("{base}_{n}.glb")
                        };
                        jobs.push((c, file));
                    }
                }
                Err(x) => failures.push(format!("{}: ANCS 0x{:08X}: {x}", path.display(), e.id)),
            }
        }
    }
    let pb = progress(jobs.len() as u64, args.quiet, "characters");
    let results: Vec<CharacterResult> = jobs
        .par_iter()
        .map(|(c, file)| {
            let r = extract_character(&lib, c, file, &args.output);
            pb.inc(1);
            r
        })
        .collect();
    pb.finish_and_clear();
    let mut anims: BTreeMap<u32, (u32, f32)> = BTreeMap::new();
    let mut characters = Vec::new();
    let mut warnings = Vec::new();
    for r in results {
        characters.push(r.json);
        failures.extend(r.failures);
        warnings.extend(r.warnings);
        for (id, v, d) in r.anims {
            anims.insert(id, (v, d));
        }
    }
    let anim_json: Vec<String> = anims
        .iter()
        .map(|(id, (v, d))| {
            format!(
                "{{\"id\": {id}, \"format_version\": {v}, \"duration\": {}}}",
                json::fmt_f32(*d)
            )
        })
        .collect();
    let failure_json: Vec<String> = failures.iter().map(|f| json::string(f)).collect();
    let warning_json: Vec<String> = warnings.iter().map(|w| json::string(w)).collect();
    let index_text = format!(
        "{{\n \"characters\": [\n  {}\n ],\n \"anims\": [\n  {}\n ],\n \"failures\": [{}],\n \"warnings\": [{}]\n}}\n",
        characters.join(",\n  "),
        anim_json.join(",\n  "),
        failure_json.join(", "),
        warning_json.join(", ")
    );
    write_atomic(&args.output.join("index.json"), index_text.as_bytes())?;
    for w in &warnings {
        eprintln!("retroanim: warning: {w}");
    }
    for f in &failures {
        eprintln!("retroanim: {f}");
    }
    emit(&format!(
        "extracted {} characters and {} animations to {}{}\n",
        characters.len(),
        anims.len(),
        args.output.display(),
        if failures.is_empty() {
            String::new()
        } else {
            format!("; {} problems", failures.len())
        }
    ))?;
    Ok(if failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
