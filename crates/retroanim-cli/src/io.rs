//! The CLI's file handling, in one place: reading inputs, writing outputs safely (a temporary
//! name beside the target, then a rename; never over an input unless `--force`), printing to
//! stdout through a closed pipe, progress bars, loading a file as its format and game, and
//! GameCube disc images (a PAK named inside one).

use anyhow::{bail, Context, Result};
use retro_anim::detect::{detect, Format, Hints};
use retro_anim::file::{parse_as_game, AnyFile};
use retro_anim::Game;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Reads a whole input file.
pub fn read(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).with_context(|| format!("{}: cannot read", path.display()))
}

/// The file name of `p` (its last component), for messages and glTF extras.
pub fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// The lower-case extension of `p`.
pub fn extension(p: &Path) -> String {
    p.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// Whether two paths name the same file: the same canonical path, or (through hard links) the
/// same inode.
fn same_file(a: &Path, b: &Path) -> bool {
    if let (Ok(x), Ok(y)) = (a.canonicalize(), b.canonicalize()) {
        if x == y {
            return true;
        }
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

/// Refuses to write `out` over any of `inputs` unless `force`.
pub fn check_not_input(out: &Path, inputs: &[&Path], force: bool) -> Result<()> {
    if force {
        return Ok(());
    }
    if let Some(i) = inputs.iter().find(|i| same_file(out, i)) {
        bail!(
            "{}: refusing to overwrite an input file ({}; pass --force to allow)",
            out.display(),
            i.display()
        );
    }
    Ok(())
}

/// Writes `bytes` to `out` atomically: a temporary file beside it, flushed, then renamed, so a
/// failed or interrupted run never leaves a half-written output.
pub fn write_atomic(out: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let tmp = dir.join(format!(".{}.tmp-{}", file_name(out), std::process::id()));
    let result = (|| -> Result<()> {
        // Errors name the output the user asked for; the temporary file comes second.
        let mut f = std::fs::File::create(&tmp).with_context(|| {
            format!(
                "{}: cannot create (as {} first)",
                out.display(),
                tmp.display()
            )
        })?;
        f.write_all(bytes)
            .and_then(|_| f.sync_all())
            .with_context(|| {
                format!(
                    "{}: cannot write (as {} first)",
                    out.display(),
                    tmp.display()
                )
            })?;
        std::fs::rename(&tmp, out).with_context(|| {
            format!(
                "{}: cannot replace it with {}",
                out.display(),
                tmp.display()
            )
        })
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Prints a warning (something left out or changed; the command still succeeds) on stderr.
pub fn warn(what: impl core::fmt::Display) {
    eprintln!("retroanim: warning: {what}");
}

/// Writes to stdout, treating a closed pipe (`| head`) as success.
pub fn emit(text: &str) -> Result<()> {
    emit_with(|out| out.write_all(text.as_bytes()))
}

/// Lets `write` write to stdout, treating a closed pipe (`| head`) as success.
pub fn emit_with(write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match write(&mut out).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("writing to stdout"),
    }
}

/// A progress bar on a terminal, hidden otherwise or when quiet.
pub fn progress(len: u64, quiet: bool, what: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    // Without a known total (a disc, or an archive before its table is read) a bar would
    // read "5/0": count instead.
    let template = if len == 0 {
        "{spinner} {msg}: {pos} ({elapsed})"
    } else {
        "{msg} [{bar:40}] {pos}/{len} ({elapsed})"
    };
    if let Ok(style) = indicatif::ProgressStyle::with_template(template) {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_message(what.to_string());
    pb
}

/// A file read and parsed as its format and game (given, else detected).
pub struct Loaded {
    /// The bytes.
    pub bytes: Vec<u8>,
    /// The parsed file.
    pub file: AnyFile,
}

/// How errors name a file: its path, with the format unless it is an ANIM (the common case).
pub fn label(path: &Path, format: Format) -> String {
    match format {
        Format::Anim => path.display().to_string(),
        f => format!("{} ({f})", path.display()),
    }
}

/// Reads and parses `path`; errors name the file (and the format when it was guessed).
pub fn load(path: &Path, format: Option<Format>, game: Option<Game>) -> Result<Loaded> {
    let bytes = read(path)?;
    let ext = path.extension().and_then(|e| e.to_str());
    let found = detect(
        &bytes,
        &Hints {
            format,
            game,
            extension: ext,
        },
    );
    let file = AnyFile::parse(&bytes, found.format, found.game)
        .with_context(|| label(path, found.format))?;
    Ok(Loaded { bytes, file })
}

/// Reads `path` as the format a command needs, parsed by `parse` for the game (given, else
/// detected); "this is a CINF skeleton, not an ANIM animation" when it is something else.
fn load_as<T>(
    path: &Path,
    format: Format,
    game: Option<Game>,
    parse: impl Fn(&[u8], Game) -> retro_anim::Result<T>,
) -> Result<T> {
    let bytes = read(path)?;
    let game = game.unwrap_or_else(|| retro_anim::detect::detect_game(&bytes, format));
    parse_as_game(&bytes, format, game, parse).with_context(|| label(path, format))
}

/// Reads a skeleton.
pub fn load_cinf(path: &Path, game: Option<Game>) -> Result<retro_anim::Cinf> {
    load_as(path, Format::Cinf, game, retro_anim::Cinf::parse)
}

/// Reads an animation.
pub fn load_anim(path: &Path, game: Option<Game>) -> Result<retro_anim::Anim> {
    load_as(path, Format::Anim, game, retro_anim::Anim::parse)
}

/// Reads and decodes an animation.
pub fn load_decoded(
    path: &Path,
    game: Option<Game>,
    mode: retro_anim::DecodeMode,
) -> Result<retro_anim::Animation> {
    load_anim(path, game)?
        .decode(mode)
        .with_context(|| format!("{}", path.display()))
}

/// Reads an archive.
pub fn load_pak(path: &Path, game: Option<Game>) -> Result<retro_anim::pak::Pak> {
    load_as(path, Format::Pak, game, retro_anim::pak::Pak::parse)
}

/// Reads a model.
pub fn load_cmdl(path: &Path, game: Option<Game>) -> Result<retro_anim::cmdl::Cmdl> {
    load_as(path, Format::Cmdl, game, retro_anim::cmdl::Cmdl::parse)
}

/// Reads a skin.
pub fn load_cskr(path: &Path, game: Option<Game>) -> Result<retro_anim::cskr::Cskr> {
    load_as(path, Format::Cskr, game, retro_anim::cskr::Cskr::parse)
}

/// Reads an event file.
pub fn load_evnt(path: &Path) -> Result<retro_anim::evnt::Evnt> {
    load_as(path, Format::Evnt, Some(Game::Mp1), |b, _| {
        retro_anim::evnt::Evnt::parse(b)
    })
}

/// An error and its causes on one line, each cause once, as every front end prints them.
pub use retro_anim::error::chain;

/// Whether `path` is a GameCube disc image (by its content: a container magic or a disc
/// header), not a game file.
pub fn is_disc(path: &Path) -> bool {
    retro_anim_disc::is_disc_image(path)
}

/// Opens a disc image; errors name the file.
pub fn open_disc(path: &Path) -> Result<retro_anim_disc::Disc> {
    retro_anim_disc::Disc::open(path).with_context(|| path.display().to_string())
}

/// An archive given on the command line: a PAK file, or `DISC PAK` (the PAK's name or path
/// inside a disc image). Returns how messages name it (`DISC:PATH` for one from a disc) and
/// the archive.
pub fn load_pak_in(
    path: &Path,
    member: Option<&str>,
    game: Option<Game>,
) -> Result<(String, retro_anim::pak::Pak)> {
    let Some(name) = member else {
        if is_disc(path) {
            bail!(
                "{}: this is a disc image; name the PAK inside it (e.g. `{} Metroid1.pak`)",
                path.display(),
                path.display()
            );
        }
        return Ok((path.display().to_string(), load_pak(path, game)?));
    };
    let disc = open_disc(path)?;
    let image = path.display().to_string();
    let file = disc.find(name).with_context(|| image.clone())?;
    let p = retro_anim_disc::paks::load_pak(&disc, &image, file, game)
        .with_context(|| retro_anim_disc::paks::label(&image, file))?;
    Ok((p.label, p.pak))
}
