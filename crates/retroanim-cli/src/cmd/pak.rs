//! `retroanim pak list|extract|replace`. `list` and `extract` also read a PAK inside a
//! GameCube disc image: `retroanim pak list game.iso Metroid1.pak` (the PAK's file name, or its
//! path on the disc); `retroanim pak list game.iso` lists the disc's files.

use crate::cli::{ForceFlag, GameFlag};
use crate::exit::status;
use crate::io::{
    check_not_input, emit, is_disc, load_pak, load_pak_in, open_disc, progress, read, write_atomic,
};
use anyhow::{Context, Result};
use retro_anim::pak::{Compression, ExtractOptions, FourCC};
use std::path::PathBuf;
use std::process::ExitCode;

/// How `pak replace` stores the new data.
#[derive(Debug, Clone, Copy, clap::ValueEnum, PartialEq, Eq)]
pub enum CompressionArg {
    /// The game's compression (MP1 zlib, MP2 LZO) for the types the game compresses, else
    /// stored.
    Auto,
    /// zlib (MP1 archives).
    Zlib,
    /// Segmented LZO (MP2 archives).
    Lzo,
    /// Uncompressed; reads back padded to 32 bytes with 0xFF.
    Stored,
}

/// `retroanim pak ...`.
#[derive(clap::Subcommand, Debug)]
pub enum PakCommand {
    /// List every resource: type, id, compression, sizes, names (of a disc image without a
    /// PAK name: the disc's files).
    List {
        /// The archive, or a disc image (ISO/GCM, RVZ, WBFS, CISO, ...).
        pak: PathBuf,
        /// With a disc image: the PAK inside it (file name or path on the disc).
        member: Option<String>,
        /// Print the listing as JSON (header, names, resources with SHA-256 of their data).
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        game: GameFlag,
    },
    /// Write every resource (inflated) to DIR as ID.TYPE, with a listing.json.
    Extract {
        /// The archive, or a disc image (ISO/GCM, RVZ, WBFS, CISO, ...).
        pak: PathBuf,
        /// With a disc image: the PAK inside it (file name or path on the disc).
        member: Option<String>,
        /// Output directory (created if missing).
        #[arg(short, long)]
        output: PathBuf,
        /// Only these types, comma-separated (e.g. ANIM,CINF; any case).
        #[arg(long = "type", value_delimiter = ',', value_parser = resource_type)]
        types: Vec<FourCC>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
        #[command(flatten)]
        game: GameFlag,
    },
    /// Replace one resource's data and write a new archive.
    Replace {
        /// The archive.
        pak: PathBuf,
        /// Resource id (hex like 0xA1E00001 or A1E00001, or decimal).
        #[arg(value_parser = crate::cli::resource_id)]
        id: u32,
        /// The new resource file.
        file: PathBuf,
        /// The new archive.
        #[arg(short, long)]
        output: PathBuf,
        /// How to store it.
        #[arg(long, value_enum, default_value = "auto")]
        compression: CompressionArg,
        #[command(flatten)]
        force: ForceFlag,
        #[command(flatten)]
        game: GameFlag,
    },
}

/// Runs a `pak` subcommand.
pub fn run(cmd: &PakCommand) -> Result<ExitCode> {
    match cmd {
        PakCommand::List {
            pak,
            member,
            json,
            game,
        } => {
            if member.is_none() && is_disc(pak) {
                let disc = open_disc(pak)?;
                let image = pak.display().to_string();
                emit(&if *json {
                    retro_anim_disc::paks::disc_json(&disc)
                } else {
                    retro_anim_disc::paks::disc_listing(&disc, &image)
                })?;
                return Ok(ExitCode::SUCCESS);
            }
            let (label, archive) = load_pak_in(pak, member.as_deref(), game.game())?;
            emit(&if *json {
                archive.to_listing_json()?
            } else {
                archive.listing_text(&label)
            })?;
            Ok(ExitCode::SUCCESS)
        }
        PakCommand::Extract {
            pak,
            member,
            output,
            types,
            quiet,
            game,
        } => {
            let (label, archive) = load_pak_in(pak, member.as_deref(), game.game())?;
            std::fs::create_dir_all(output)
                .with_context(|| format!("{}: cannot create", output.display()))?;
            let opts = ExtractOptions {
                types: types.clone(),
            };
            let pb = progress(archive.resources().len() as u64, *quiet, "extracting");
            let report = archive.extract(
                &opts,
                &|name, data| Ok(write_atomic(&output.join(name), data)?),
                &|| pb.inc(1),
            );
            pb.finish_and_clear();
            for f in &report.failures {
                eprintln!(
                    "retroanim: {label}: resource {} 0x{:08X}: {}",
                    f.kind.as_str(),
                    f.id,
                    crate::io::chain(f.error.as_ref())
                );
            }
            let listing = archive.extract_listing_json(&report)?;
            write_atomic(&output.join("listing.json"), listing.as_bytes())?;
            let failed = report.failures.len();
            emit(&format!(
                "{label}: extracted {} resources to {}{}\n",
                report.files.len(),
                output.display(),
                if failed > 0 {
                    format!(", {failed} failed")
                } else {
                    String::new()
                }
            ))?;
            Ok(status(failed))
        }
        PakCommand::Replace {
            pak,
            id,
            file,
            output,
            compression,
            force,
            game,
        } => {
            check_not_input(output, &[pak, file], force.force)?;
            let archive = load_pak(pak, game.game())?;
            let id = *id;
            let data = read(file)?;
            let compression = match compression {
                CompressionArg::Auto => Compression::Auto,
                CompressionArg::Zlib => Compression::Zlib,
                CompressionArg::Lzo => Compression::Lzo,
                CompressionArg::Stored => Compression::Stored,
            };
            let (new, kind) = archive
                .replace_id(id, &data, compression)
                .with_context(|| format!("{}: replacing with {}", pak.display(), file.display()))?;
            write_atomic(output, &new.write())?;
            emit(&format!(
                "{}: replaced {} 0x{id:08X} ({} bytes) -> {}\n",
                pak.display(),
                kind.as_str(),
                data.len(),
                output.display()
            ))?;
            Ok(ExitCode::SUCCESS)
        }
    }
}

/// A `--type` value, upper-cased as the games spell their types.
fn resource_type(s: &str) -> Result<FourCC, String> {
    s.trim()
        .to_ascii_uppercase()
        .parse()
        .map_err(|e: retro_anim::Error| e.to_string())
}
