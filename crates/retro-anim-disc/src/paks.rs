//! Every PAK of a disc: read one at a time (memory holds one archive), parsed with its game,
//! handed to a callback ([`for_each_pak`]); and the character extraction of a whole disc
//! ([`extract_disc`]), one folder per PAK.
//!
//! Output layout of [`extract_disc`] (what a modder extracting a whole game gets): for each
//! PAK that holds characters, a folder named after the PAK's path without `.pak`
//! (`Metroid1/`, as the disc's own layout), holding exactly what `retroanim extract PAK -o
//! FOLDER` writes for that PAK alone: one GLB per character and `index.json`. At the top,
//! `index.json` lists the disc and every PAK (its game, folder, character and animation
//! counts, problems). Characters shared by several world PAKs are written into each of them,
//! as the game stores them.

use crate::{Disc, DiscError, DiscFile};
use retro_anim::check::Finding;
use retro_anim::file::{AnyFile, VerifyOptions};
use retro_anim::pak::Pak;
use retro_anim::stats::AnimStats;
use retro_anim::Game;
use retro_anim_gltf::characters::{
    error_chain, extract_characters, list_characters, BoxError, CharacterExportOptions,
    ExtractReport, ResourceSet,
};
use retro_anim_gltf::characters_preview::{gif_file_name, preview_characters};
use retro_anim_gltf::preview::PreviewOptions;
use serde_json::json;
use std::fmt;

/// `IMAGE:PATH`, how messages name a PAK of a disc (`game.iso:Metroid1.pak`).
pub fn label(image: &str, file: &DiscFile) -> String {
    format!("{image}:{}", file.path)
}

/// Why one PAK of a disc could not be used.
#[derive(Debug)]
pub enum PakError {
    /// Its bytes could not be read from the disc.
    Disc(DiscError),
    /// They do not parse as a PAK of the game.
    Parse {
        /// The game it was read as.
        game: Game,
        /// The reader's error.
        source: retro_anim::Error,
    },
}

impl fmt::Display for PakError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PakError::Disc(_) => f.write_str("cannot read it from the disc"),
            PakError::Parse { game, .. } => write!(f, "not a {} PAK", game.title()),
        }
    }
}

impl std::error::Error for PakError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            PakError::Disc(e) => Some(e),
            PakError::Parse { source, .. } => Some(source),
        }
    }
}

/// One PAK of a disc, read and parsed.
#[derive(Debug)]
pub struct DiscPak<'a> {
    /// The disc file.
    pub file: &'a DiscFile,
    /// `IMAGE:PATH`.
    pub label: String,
    /// The game it was read as ([`Disc::pak_game`]).
    pub game: Game,
    /// Its bytes.
    pub bytes: Vec<u8>,
    /// The parsed archive.
    pub pak: Pak,
}

/// Reads and parses one PAK of the disc; `forced` overrides the game.
pub fn load_pak<'a>(
    disc: &'a Disc,
    image: &str,
    file: &'a DiscFile,
    forced: Option<Game>,
) -> Result<DiscPak<'a>, PakError> {
    let bytes = disc.read(file).map_err(PakError::Disc)?;
    let game = disc.pak_game(&bytes, forced);
    let pak = Pak::parse(&bytes, game).map_err(|source| PakError::Parse { game, source })?;
    Ok(DiscPak {
        file,
        label: label(image, file),
        game,
        bytes,
        pak,
    })
}

/// PAKs of the disc, read but not parsed: `(IMAGE:PATH, bytes)` (for a front end that parses
/// them itself, such as the viewer). With `only` empty, every PAK in file-system order; else
/// the files named there ([`Disc::find`]), in that order. The first that cannot be found or
/// read is the error.
pub fn read_paks(
    disc: &Disc,
    image: &str,
    only: &[String],
) -> Result<Vec<(String, Vec<u8>)>, DiscError> {
    let files = if only.is_empty() {
        disc.paks()
    } else {
        only.iter()
            .map(|n| disc.find(n))
            .collect::<Result<Vec<_>, _>>()?
    };
    files
        .into_iter()
        .map(|f| Ok((label(image, f), disc.read(f)?)))
        .collect()
}

/// Calls `each` with every PAK of the disc in file-system order (the label and the PAK, or
/// why it could not be had), reading one at a time.
pub fn for_each_pak<'a>(
    disc: &'a Disc,
    image: &str,
    forced: Option<Game>,
    mut each: impl FnMut(&'a DiscFile, Result<DiscPak<'a>, PakError>),
) {
    for file in disc.paks() {
        each(file, load_pak(disc, image, file, forced));
    }
}

/// The disc's one-line summary: `IMAGE: GameCube disc (FORMAT), N bytes, id ID "TITLE", GAME,
/// F files, P PAKs`.
pub fn disc_summary(disc: &Disc, image: &str) -> String {
    format!(
        "{image}: GameCube disc ({}), {} bytes, id {} {:?}, {}, {} files, {} PAKs\n",
        disc.format(),
        disc.size(),
        disc.game_id(),
        disc.title(),
        disc.header_game()
            .map_or("game unknown from the header".to_string(), |g| g
                .title()
                .to_string()),
        disc.files().len(),
        disc.paks().len()
    )
}

/// The disc's summary, then every file: offset, size and path, PAKs marked with `*`.
pub fn disc_listing(disc: &Disc, image: &str) -> String {
    use std::fmt::Write as _;
    let mut s = disc_summary(disc, image);
    let _ = writeln!(s, "  pak       offset        bytes  path");
    for f in disc.files() {
        let _ = writeln!(
            s,
            "  {:>3}  0x{:08X} {:>12}  {}",
            if f.is_pak() { "*" } else { "" },
            f.offset,
            f.size,
            f.path
        );
    }
    s
}

/// The disc as JSON: header fields and every file (path, offset, size; PAKs marked).
pub fn disc_json(disc: &Disc) -> String {
    let files: Vec<_> = disc
        .files()
        .iter()
        .map(|f| json!({"path": f.path, "offset": f.offset, "size": f.size, "pak": f.is_pak()}))
        .collect();
    let v = json!({
        "format": disc.format(),
        "game_id": disc.game_id(),
        "title": disc.title(),
        "game": disc.header_game().map(Game::name),
        "size": disc.size(),
        "files": files,
    });
    let mut s = serde_json::to_string_pretty(&v).unwrap_or_default();
    s.push('\n');
    s
}

/// What `info` says about a disc: its summary line, then one summary per PAK
/// (`IMAGE:PATH: PAK, ...`); the PAKs that could not be read are in `errors`.
#[derive(Debug, Default)]
pub struct DiscInfo {
    /// The text for stdout.
    pub text: String,
    /// One message per PAK that could not be read (`IMAGE:PATH: why`).
    pub errors: Vec<String>,
}

/// The `info` of a disc (see [`DiscInfo`]).
pub fn disc_info(disc: &Disc, image: &str, forced: Option<Game>) -> DiscInfo {
    let mut out = DiscInfo {
        text: disc_summary(disc, image),
        ..DiscInfo::default()
    };
    for_each_pak(disc, image, forced, |file, p| match p {
        Ok(p) => {
            let len = p.bytes.len();
            out.text
                .push_str(&AnyFile::Pak(p.pak).summary(&p.label, len).text);
        }
        Err(e) => out
            .errors
            .push(format!("{}: {}", label(image, file), error_chain(&e))),
    });
    out
}

/// The findings of `verify` for every PAK of the disc (the archive, then every resource in
/// it, as for a PAK file), each with its label; a PAK that could not be read gives its error.
pub fn disc_verify(
    disc: &Disc,
    image: &str,
    forced: Option<Game>,
    options: &VerifyOptions<'_>,
) -> Vec<(String, Result<Vec<Finding>, String>)> {
    let mut out = Vec::new();
    for_each_pak(disc, image, forced, |file, p| {
        out.push(match p {
            Ok(p) => {
                let findings = AnyFile::Pak(p.pak).verify(&p.bytes, options);
                (p.label, Ok(findings))
            }
            Err(e) => (label(image, file), Err(error_chain(&e))),
        })
    });
    out
}

/// Adds every ANIM of every PAK of the disc to `stats`; returns one message per ANIM (or
/// PAK) that could not be read.
pub fn disc_stats(
    disc: &Disc,
    image: &str,
    forced: Option<Game>,
    stats: &mut AnimStats,
    progress: &(dyn Fn() + Sync),
) -> Vec<String> {
    let mut failures = Vec::new();
    for_each_pak(disc, image, forced, |file, p| match p {
        Ok(p) => {
            for f in stats.add_pak(&p.pak, progress) {
                failures.push(format!("{}: ANIM 0x{:08X}: {}", p.label, f.id, f.error));
            }
        }
        Err(e) => failures.push(format!("{}: {}", label(image, file), error_chain(&e))),
    });
    failures
}

/// What happens during [`extract_disc`], for a progress display.
#[derive(Debug, Clone, Copy)]
pub enum Progress<'a> {
    /// A PAK was read: its position among the PAKs, their count, its path and its character
    /// count.
    Pak {
        /// 0-based position.
        index: usize,
        /// How many PAKs the disc has.
        total: usize,
        /// Its path on the disc.
        path: &'a str,
        /// Its characters.
        characters: usize,
    },
    /// One character of the current PAK is done.
    Character,
}

/// Where [`extract_disc`] hands each output file: a path relative to the output folder (`/`
/// between folders) and the bytes.
pub type FileSink<'a> = dyn Fn(&str, &[u8]) -> Result<(), BoxError> + Sync + 'a;

/// How [`extract_disc`] works.
#[derive(Debug, Clone, Default)]
pub struct DiscExtractOptions {
    /// The game to read every PAK with (default: [`Disc::pak_game`]'s choice per PAK).
    pub game: Option<Game>,
    /// How each character is exported.
    pub characters: CharacterExportOptions,
    /// Also draw each character's first animation as a stick-figure GIF beside its GLB.
    pub preview: Option<PreviewOptions>,
}

/// One PAK's part of a [`DiscExtractReport`].
#[derive(Debug)]
pub struct PakExtract {
    /// Its path on the disc.
    pub path: String,
    /// The game it was read as (None when it could not be read).
    pub game: Option<Game>,
    /// Its output folder (None when it has no characters).
    pub folder: Option<String>,
    /// The characters' report (None when the PAK could not be read).
    pub report: Option<ExtractReport>,
    /// Why the PAK could not be read, or its index written.
    pub error: Option<String>,
    /// The previews written (paths relative to the output folder).
    pub previews: Vec<String>,
}

/// What [`extract_disc`] did.
#[derive(Debug)]
pub struct DiscExtractReport {
    /// The image's name, as given.
    pub image: String,
    /// Format, id, title and header game of the disc.
    pub format: String,
    /// The header's game id.
    pub game_id: String,
    /// The header's title.
    pub title: String,
    /// The game the header names.
    pub header_game: Option<Game>,
    /// Every PAK, in file-system order.
    pub paks: Vec<PakExtract>,
}

/// Exports every character of every PAK of the disc (each PAK on its own, as the game loads
/// them; characters of one PAK in parallel), handing each GLB and each `index.json` to `sink`
/// (see the module documentation for the layout). A PAK that cannot be read, a broken
/// resource or a failed write is reported and the rest is still extracted.
pub fn extract_disc(
    disc: &Disc,
    image: &str,
    options: &DiscExtractOptions,
    progress: &(dyn Fn(Progress<'_>) + Sync),
    sink: &FileSink<'_>,
) -> DiscExtractReport {
    let files = disc.paks();
    let total = files.len();
    let mut paks = Vec::with_capacity(total);
    for (index, file) in files.into_iter().enumerate() {
        let loaded = load_pak(disc, image, file, options.game);
        let mut entry = PakExtract {
            path: file.path.clone(),
            game: None,
            folder: None,
            report: None,
            error: None,
            previews: Vec::new(),
        };
        let p = match loaded {
            Ok(p) => p,
            Err(e) => {
                entry.error = Some(error_chain(&e));
                progress(Progress::Pak {
                    index,
                    total,
                    path: &file.path,
                    characters: 0,
                });
                paks.push(entry);
                continue;
            }
        };
        entry.game = Some(p.game);
        let set = ResourceSet::from_paks(vec![(p.label, p.pak)]);
        let characters = list_characters(&set);
        progress(Progress::Pak {
            index,
            total,
            path: &file.path,
            characters: characters.characters.len(),
        });
        if characters.characters.is_empty() && characters.failures.is_empty() {
            paks.push(entry);
            continue;
        }
        let folder = file.stem().to_string();
        let mut preview_failures = Vec::new();
        if let Some(opts) = &options.preview {
            let (written, failures) = preview_characters(&set, &characters, opts, &|c, gif| {
                sink(&format!("{folder}/{}", gif_file_name(c)), gif)
            });
            entry.previews = written
                .into_iter()
                .map(|f| format!("{folder}/{f}"))
                .collect();
            preview_failures = failures;
        }
        let mut report = extract_characters(
            &set,
            characters,
            &options.characters,
            &|| progress(Progress::Character),
            &|c, glb| sink(&format!("{folder}/{}", c.file_name), glb),
        );
        report.failures.extend(preview_failures);
        if let Err(e) = sink(
            &format!("{folder}/index.json"),
            report.index_json().as_bytes(),
        ) {
            entry.error = Some(format!("{folder}/index.json: {}", error_chain(e.as_ref())));
        }
        entry.folder = Some(folder);
        entry.report = Some(report);
        paks.push(entry);
    }
    let report = DiscExtractReport {
        image: image.to_string(),
        format: disc.format(),
        game_id: disc.game_id(),
        title: disc.title().to_string(),
        header_game: disc.header_game(),
        paks,
    };
    if let Err(e) = sink("index.json", report.index_json().as_bytes()) {
        // The top index is the last file: its failure is reported through the PAK list.
        let mut report = report;
        report.paks.push(PakExtract {
            path: "index.json".into(),
            game: None,
            folder: None,
            report: None,
            error: Some(error_chain(e.as_ref())),
            previews: Vec::new(),
        });
        return report;
    }
    report
}

impl DiscExtractReport {
    /// The top `index.json`: the disc, and per PAK its game, folder, counts and problems.
    pub fn index_json(&self) -> String {
        let paks: Vec<_> = self
            .paks
            .iter()
            .map(|p| {
                let r = p.report.as_ref();
                json!({
                    "path": p.path,
                    "game": p.game.map(Game::name),
                    "folder": p.folder,
                    "characters": r.map_or(0, |r| r.characters.len()),
                    "written": r.map_or(0, |r| r.characters.iter().filter(|c| c.written).count()),
                    "anims": r.map_or(0, |r| r.anims().len()),
                    "failures": r.map_or(0, |r| r.failures.len()),
                    "error": p.error,
                })
            })
            .collect();
        let v = json!({
            "disc": {
                "image": self.image,
                "format": self.format,
                "game_id": self.game_id,
                "title": self.title,
                "game": self.header_game.map(Game::name),
            },
            "paks": paks,
        });
        let mut s = serde_json::to_string_pretty(&v).unwrap_or_default();
        s.push('\n');
        s
    }

    /// Every character of every PAK.
    pub fn characters(&self) -> usize {
        self.paks
            .iter()
            .filter_map(|p| p.report.as_ref())
            .map(|r| r.characters.len())
            .sum()
    }

    /// The distinct ANIMs exported, counted per PAK.
    pub fn anims(&self) -> usize {
        self.paks
            .iter()
            .filter_map(|p| p.report.as_ref())
            .map(|r| r.anims().len())
            .sum()
    }

    /// Every problem: PAKs that could not be read, then each PAK's failures.
    pub fn problems(&self) -> usize {
        self.paks
            .iter()
            .map(|p| {
                usize::from(p.error.is_some()) + p.report.as_ref().map_or(0, |r| r.failures.len())
            })
            .sum()
    }

    /// Every warning and problem, one a line, each `IMAGE:PAK: ...` (as
    /// [`ExtractReport::write_messages`] for each PAK).
    pub fn write_messages(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        for p in &self.paks {
            let prefix = format!("{}:{}", self.image, p.path);
            if let Some(e) = &p.error {
                writeln!(w, "{prefix}: {e}")?;
            }
            if let Some(r) = &p.report {
                r.write_messages(w, &prefix)?;
            }
        }
        Ok(())
    }
}
