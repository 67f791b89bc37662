//! `retroanim pak list|extract|replace` and `retroanim stats`.

use crate::commands::{emit, read};
use crate::output::{check_not_input, write_atomic};
use anyhow::{bail, Context, Result};
use rayon::prelude::*;
use retro_anim::anim::Anim;
use retro_anim::json;
use retro_anim::pak::{compressed_by_default, Compression, FourCC, Pak};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `retroanim pak ...`.
#[derive(clap::Subcommand, Debug)]
pub enum PakCommand {
    /// List every resource: type, id, compression, sizes, names.
    List {
        /// The archive.
        pak: PathBuf,
        /// Print the listing as JSON (header, names, resources with SHA-256 of their data).
        #[arg(long)]
        json: bool,
    },
    /// Write every resource (inflated) to DIR as ID.TYPE, with a listing.json.
    Extract {
        /// The archive.
        pak: PathBuf,
        /// Output directory (created if missing).
        #[arg(short, long)]
        output: PathBuf,
        /// Only these types, comma-separated (e.g. ANIM,CINF).
        #[arg(long = "type", value_delimiter = ',')]
        types: Vec<String>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Replace one resource's data and write a new archive.
    Replace {
        /// The archive.
        pak: PathBuf,
        /// Resource id (hex like 0xA1E00001 or A1E00001, or decimal).
        id: String,
        /// The new resource file.
        file: PathBuf,
        /// The new archive.
        #[arg(short, long)]
        output: PathBuf,
        /// How to store it: auto (zlib for the types the game compresses, else stored), zlib or
        /// stored. A stored resource reads back padded to 32 bytes with 0xFF.
        #[arg(long, default_value = "auto", value_parser = ["auto", "zlib", "stored"])]
        compression: String,
        /// Allow the output to replace an input file.
        #[arg(long)]
        force: bool,
    },
}

/// Parses `0xA1E00001`, `A1E00001` (8 hex digits) or a decimal id.
pub fn parse_id(s: &str) -> Result<u32> {
    let t = s.trim();
    let hex = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X"));
    let v = match hex {
        Some(h) => u32::from_str_radix(h, 16).ok(),
        None if t.len() == 8 && t.chars().all(|c| c.is_ascii_hexdigit()) => {
            u32::from_str_radix(t, 16).ok()
        }
        None => t.parse::<u32>().ok(),
    };
    v.with_context(|| format!("\"{s}\" is not a resource id"))
}

pub(crate) fn open_pak(path: &Path) -> Result<Pak> {
    let bytes = read(path)?;
    Pak::parse(&bytes, retro_anim::Game::Mp1).with_context(|| format!("{} (PAK)", path.display()))
}

/// The file name a resource is extracted to.
pub fn resource_file_name(kind: FourCC, id: u32) -> String {
    format!("{id:08X}.{}", kind.as_str())
}

/// A progress bar on a terminal, hidden otherwise or when quiet.
pub fn progress(len: u64, quiet: bool, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({elapsed})")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    pb
}

/// Runs a `pak` subcommand.
pub fn run(cmd: &PakCommand) -> Result<ExitCode> {
    match cmd {
        PakCommand::List { pak, json } => list(pak, *json),
        PakCommand::Extract {
            pak,
            output,
            types,
            quiet,
        } => extract(pak, output, types, *quiet),
        PakCommand::Replace {
            pak,
            id,
            file,
            output,
            compression,
            force,
        } => replace(pak, id, file, output, compression, *force),
    }
}

fn list(path: &Path, as_json: bool) -> Result<ExitCode> {
    let pak = open_pak(path)?;
    if as_json {
        emit(&pak.to_listing_json()?)?;
        return Ok(ExitCode::SUCCESS);
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: PAK, {} resources, {} named",
        path.display(),
        pak.resources().len(),
        pak.names().len()
    );
    let _ = writeln!(
        s,
        "{:>5}  {:<4}  {:<10}  {:<6}  {:>10}  {:>10}  {:>10}  name",
        "index", "type", "id", "stored", "offset", "bytes", "size"
    );
    for (i, e) in pak.resources().iter().enumerate() {
        let size = match pak.resource_data(i) {
            Ok(d) => d.len().to_string(),
            Err(_) => "broken".into(),
        };
        let name = pak
            .names()
            .iter()
            .find(|n| n.id == e.id && n.kind == e.kind)
            .map(|n| n.name_str().into_owned())
            .unwrap_or_default();
        let _ = writeln!(
            s,
            "{i:>5}  {:<4}  0x{:08X}  {:<6}  {:>10}  {:>10}  {:>10}  {name}",
            e.kind.as_str(),
            e.id,
            if e.is_compressed() { "zlib" } else { "raw" },
            e.offset,
            e.size,
            size,
        );
    }
    emit(&s)?;
    Ok(ExitCode::SUCCESS)
}

fn extract(path: &Path, out: &Path, types: &[String], quiet: bool) -> Result<ExitCode> {
    let pak = open_pak(path)?;
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    let wanted: Vec<String> = types
        .iter()
        .map(|t| t.trim().to_ascii_uppercase())
        .collect();
    let picked: Vec<usize> = pak
        .resources()
        .iter()
        .enumerate()
        .filter(|(_, e)| wanted.is_empty() || wanted.iter().any(|w| w.as_bytes() == e.kind.0))
        .map(|(i, _)| i)
        .collect();
    let pb = progress(picked.len() as u64, quiet, "extracting");
    // The same (type, id) can appear twice in a PAK; the first one wins the file name.
    let mut seen = std::collections::HashSet::new();
    let unique: Vec<usize> = picked
        .into_iter()
        .filter(|&i| seen.insert((pak.resources()[i].kind, pak.resources()[i].id)))
        .collect();
    let results: Vec<(usize, Result<String>)> = unique
        .par_iter()
        .map(|&i| {
            let e = pak.resources()[i];
            let r = (|| {
                let data = pak.resource_data(i)?;
                let name = resource_file_name(e.kind, e.id);
                write_atomic(&out.join(&name), &data)?;
                Ok(name)
            })();
            pb.inc(1);
            (i, r)
        })
        .collect();
    pb.finish_and_clear();
    let mut failed = 0;
    let mut files = Vec::new();
    for (i, r) in results {
        let e = pak.resources()[i];
        match r {
            Ok(name) => files.push(format!(
                "{{\"id\": {}, \"type\": {}, \"file\": {}}}",
                e.id,
                json::string(&e.kind.as_str()),
                json::string(&name)
            )),
            Err(err) => {
                failed += 1;
                eprintln!(
                    "retroanim: {}: resource {} 0x{:08X}: {err:#}",
                    path.display(),
                    e.kind.as_str(),
                    e.id
                );
            }
        }
    }
    let listing = pak.to_listing_json_with(&[("files", &format!("[{}]", files.join(", ")))])?;
    write_atomic(&out.join("listing.json"), listing.as_bytes())?;
    emit(&format!(
        "{}: extracted {} resources to {}{}\n",
        path.display(),
        files.len(),
        out.display(),
        if failed > 0 {
            format!(", {failed} failed")
        } else {
            String::new()
        }
    ))?;
    Ok(if failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

fn replace(
    path: &Path,
    id: &str,
    file: &Path,
    out: &Path,
    compression: &str,
    force: bool,
) -> Result<ExitCode> {
    check_not_input(out, &[path, file], force)?;
    let pak = open_pak(path)?;
    let id = parse_id(id)?;
    let matches: Vec<usize> = pak
        .resources()
        .iter()
        .enumerate()
        .filter(|(_, e)| e.id == id)
        .map(|(i, _)| i)
        .collect();
    let Some(&index) = matches.first() else {
        bail!("{}: no resource with id 0x{id:08X}", path.display());
    };
    let data = read(file)?;
    let kind = pak.resources()[index].kind;
    // Catch the most common mistake before it reaches the game: a file of the wrong type.
    if &kind.0 == b"ANIM" {
        Anim::parse(&data, retro_anim::Game::Mp1)
            .with_context(|| format!("{} is not a valid ANIM", file.display()))?;
    }
    // "auto" follows the game's per-type rule, and compresses even when that saves no block:
    // a stored resource has no exact length (it comes back padded to 32 bytes), a zlib one does.
    let comp = match compression {
        "zlib" => Compression::Zlib,
        "stored" => Compression::Stored,
        _ if compressed_by_default(kind, data.len()) => Compression::Zlib,
        _ => Compression::Stored,
    };
    let mut new = pak.with_replaced(index, &data, comp)?;
    // Every copy of the id gets the new data.
    for &i in &matches[1..] {
        new = new.with_replaced(i, &data, comp)?;
    }
    write_atomic(out, &new.write())?;
    emit(&format!(
        "{}: replaced {} 0x{id:08X} ({} bytes) -> {}\n",
        path.display(),
        kind.as_str(),
        data.len(),
        out.display()
    ))?;
    Ok(ExitCode::SUCCESS)
}

/// `retroanim stats`.
#[derive(clap::Args, Debug)]
pub struct StatsArgs {
    /// Archives (or loose ANIM files).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Default)]
struct Stats {
    anims: u64,
    by_version: BTreeMap<u32, u64>,
    broken: u64,
    channels: Vec<u64>,
    keys: Vec<u64>,
    intervals: BTreeMap<String, u64>,
    widths: BTreeMap<u8, u64>,
    density: Vec<f64>,
    bytes: Vec<u64>,
    scratch_rule: BTreeMap<String, u64>,
    rot_div: BTreeMap<u32, u64>,
}

fn summary(v: &[u64]) -> String {
    if v.is_empty() {
        return "{\"min\": null, \"max\": null, \"mean\": null}".into();
    }
    let min = v.iter().min().copied().unwrap_or(0);
    let max = v.iter().max().copied().unwrap_or(0);
    let mean = v.iter().sum::<u64>() as f64 / v.len() as f64;
    format!(
        "{{\"min\": {min}, \"max\": {max}, \"mean\": {}}}",
        json::fmt_f64(mean)
    )
}

fn map_json<K: std::fmt::Display>(m: &BTreeMap<K, u64>) -> String {
    let parts: Vec<String> = m
        .iter()
        .map(|(k, v)| format!("{}: {v}", json::string(&k.to_string())))
        .collect();
    format!("{{{}}}", parts.join(", "))
}

impl Stats {
    fn add(&mut self, bytes: &[u8]) {
        let Ok(a) = Anim::parse(bytes, retro_anim::Game::Mp1) else {
            self.broken += 1;
            return;
        };
        self.anims += 1;
        *self.by_version.entry(a.version()).or_default() += 1;
        self.bytes.push(bytes.len() as u64);
        match &a {
            Anim::V0(v) => {
                self.channels.push(v.translation_map.len() as u64);
                self.keys.push(u64::from(v.key_count));
                *self
                    .intervals
                    .entry(format!("{}", v.interval.seconds))
                    .or_default() += 1;
            }
            Anim::V2(v) => {
                self.channels.push(v.channels.len() as u64);
                self.keys.push(u64::from(v.key_count()) + 1);
                *self.intervals.entry(format!("{}", v.interval)).or_default() += 1;
                *self.rot_div.entry(v.rotation_divisor).or_default() += 1;
                for c in &v.channels {
                    for b in c.rotation.iter().chain(c.translation.iter()) {
                        for comp in &b.components {
                            *self.widths.entry(comp.bits).or_default() += 1;
                        }
                    }
                }
                if v.bitmap_bit_count > 0 {
                    self.density
                        .push(v.keyed_frames().len() as f64 / f64::from(v.bitmap_bit_count));
                }
                let need = v.scratch_need();
                let s = u64::from(v.scratch_size);
                // Spec §17 question 1: which rule did the writer follow?
                let rule = match s.checked_sub(need) {
                    Some(0) => "Need".to_string(),
                    Some(4) => "Need+4 (metaforce)".to_string(),
                    Some(12) => "Need+12 (RDS)".to_string(),
                    Some(d) => format!("Need+{d}"),
                    None => format!("below Need by {}", need - s),
                };
                *self.scratch_rule.entry(rule).or_default() += 1;
            }
        }
    }

    fn to_json(&self) -> String {
        let mean_density = if self.density.is_empty() {
            "null".to_string()
        } else {
            json::fmt_f64(self.density.iter().sum::<f64>() / self.density.len() as f64)
        };
        format!(
            "{{\n \"anims\": {},\n \"unreadable\": {},\n \"by_version\": {},\n \"channels\": {},\n \"keyed_frames\": {},\n \"intervals\": {},\n \"bit_widths\": {},\n \"rotation_divisors\": {},\n \"mean_bitmap_density\": {},\n \"bytes\": {},\n \"scratch_rules\": {}\n}}\n",
            self.anims,
            self.broken,
            map_json(&self.by_version),
            summary(&self.channels),
            summary(&self.keys),
            map_json(&self.intervals),
            map_json(&self.widths),
            map_json(&self.rot_div),
            mean_density,
            summary(&self.bytes),
            map_json(&self.scratch_rule)
        )
    }

    fn to_text(&self) -> String {
        let mut s = String::new();
        let row = |s: &mut String, k: &str, v: String| {
            let _ = writeln!(s, "  {k:<20} {v}");
        };
        let _ = writeln!(s, "{} ANIM files ({} unreadable)", self.anims, self.broken);
        row(&mut s, "by version", fmt_map(&self.by_version));
        row(&mut s, "channels", range(&self.channels));
        row(&mut s, "keyed frames", range(&self.keys));
        row(&mut s, "key intervals", fmt_map(&self.intervals));
        row(&mut s, "bit widths", fmt_map(&self.widths));
        row(&mut s, "rotation divisors", fmt_map(&self.rot_div));
        if !self.density.is_empty() {
            let m = self.density.iter().sum::<f64>() / self.density.len() as f64;
            row(
                &mut s,
                "bitmap density",
                format!("mean {:.1}% of frames keyed", m * 100.0),
            );
        }
        row(&mut s, "bytes", range(&self.bytes));
        row(&mut s, "scratch size rule", fmt_map(&self.scratch_rule));
        s
    }
}

fn fmt_map<K: std::fmt::Display>(m: &BTreeMap<K, u64>) -> String {
    m.iter()
        .map(|(k, v)| format!("{k}: {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn range(v: &[u64]) -> String {
    if v.is_empty() {
        return "-".into();
    }
    let min = v.iter().min().copied().unwrap_or(0);
    let max = v.iter().max().copied().unwrap_or(0);
    let mean = v.iter().sum::<u64>() as f64 / v.len() as f64;
    format!("min {min}, max {max}, mean {mean:.1}")
}

/// Runs `retroanim stats`.
pub fn stats(args: &StatsArgs) -> Result<ExitCode> {
    let mut st = Stats::default();
    let mut failed = 0;
    for path in &args.files {
        let bytes = match read(path) {
            Ok(b) => b,
            Err(e) => {
                failed += 1;
                eprintln!("retroanim: {e:#}");
                continue;
            }
        };
        match Pak::parse(&bytes, retro_anim::Game::Mp1) {
            Ok(pak) => {
                let anims: Vec<usize> = pak
                    .resources()
                    .iter()
                    .enumerate()
                    .filter(|(_, e)| &e.kind.0 == b"ANIM")
                    .map(|(i, _)| i)
                    .collect();
                let pb = progress(anims.len() as u64, args.quiet, "reading");
                let datas: Vec<_> = anims
                    .par_iter()
                    .map(|&i| {
                        let d = pak.resource_data(i).map(|c| c.into_owned());
                        pb.inc(1);
                        (i, d)
                    })
                    .collect();
                pb.finish_and_clear();
                for (i, d) in datas {
                    match d {
                        Ok(d) => st.add(&d),
                        Err(e) => {
                            st.broken += 1;
                            eprintln!(
                                "retroanim: {}: ANIM 0x{:08X}: {e}",
                                path.display(),
                                pak.resources()[i].id
                            );
                        }
                    }
                }
            }
            // A loose file: count it if it is an ANIM.
            Err(_) => st.add(&bytes),
        }
    }
    emit(&if args.json {
        st.to_json()
    } else {
        st.to_text()
    })?;
    Ok(if failed > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
