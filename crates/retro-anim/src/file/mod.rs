//! Any supported file, parsed: one entry point for front ends (CLI, Python, viewer) that print a
//! summary, the JSON form or the findings of whatever file they are handed.
//!
//! ```
//! use retro_anim::file::{AnyFile, VerifyOptions};
//! use retro_anim::detect::{detect, Hints};
//! let bytes = include_bytes!("../../../../samples/v2_spec_example.anim");
//! let found = detect(bytes, &Hints::default());
//! let file = AnyFile::parse(bytes, found.format, found.game)?;
//! assert!(file.verify(bytes, &VerifyOptions::default()).iter().all(|f| !f.is_error()));
//! print!("{}", file.summary("v2_spec_example.anim", bytes.len()).text);
//! # Ok::<(), retro_anim::Error>(())
//! ```

mod summary;
mod verify;

pub use verify::VerifyOptions;

use crate::ancs::Ancs;
use crate::anim::Anim;
use crate::cinf::Cinf;
use crate::cmdl::Cmdl;
use crate::cskr::Cskr;
use crate::detect::{looks_like, Format};
use crate::error::{Error, Result};
use crate::evnt::Evnt;
use crate::game::Game;
use crate::pak::Pak;

/// A parsed file of any supported format.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyFile {
    /// Animation.
    Anim(Anim),
    /// Skeleton.
    Cinf(Cinf),
    /// Events.
    Evnt(Evnt),
    /// Model.
    Cmdl(Cmdl),
    /// Skin.
    Cskr(Cskr),
    /// Character set.
    Ancs(Ancs),
    /// Archive.
    Pak(Pak),
}

/// A readable summary, and whether everything in the file could be read (an ANIM whose keys
/// cannot be decoded still gets a summary of its header, marked incomplete).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Summary {
    /// The text, one or more lines, each ending in a newline.
    pub text: String,
    /// Whether the whole file was readable.
    pub complete: bool,
}

impl AnyFile {
    /// Parses `bytes` as `format` of `game`. When they do not read as that format but do read
    /// as another, the error says so ([`Error::WrongFormat`]).
    pub fn parse(bytes: &[u8], format: Format, game: Game) -> Result<AnyFile> {
        let parsed = match format {
            Format::Anim => Anim::parse(bytes, game).map(AnyFile::Anim),
            Format::Cinf => Cinf::parse(bytes, game).map(AnyFile::Cinf),
            Format::Evnt => Evnt::parse(bytes).map(AnyFile::Evnt),
            Format::Cmdl => Cmdl::parse(bytes, game).map(AnyFile::Cmdl),
            Format::Cskr => Cskr::parse(bytes, game).map(AnyFile::Cskr),
            Format::Ancs => Ancs::parse(bytes, game).map(AnyFile::Ancs),
            Format::Pak => Pak::parse(bytes, game).map(AnyFile::Pak),
        };
        parsed.map_err(|e| wrong_format(bytes, format, e))
    }

    /// The format.
    pub fn format(&self) -> Format {
        match self {
            AnyFile::Anim(_) => Format::Anim,
            AnyFile::Cinf(_) => Format::Cinf,
            AnyFile::Evnt(_) => Format::Evnt,
            AnyFile::Cmdl(_) => Format::Cmdl,
            AnyFile::Cskr(_) => Format::Cskr,
            AnyFile::Ancs(_) => Format::Ancs,
            AnyFile::Pak(_) => Format::Pak,
        }
    }

    /// Writes the file back (byte-exact for an unmodified parse).
    pub fn write(&self) -> Vec<u8> {
        match self {
            AnyFile::Anim(a) => a.write(),
            AnyFile::Cinf(c) => c.write(),
            AnyFile::Evnt(e) => e.write(),
            AnyFile::Cmdl(m) => m.write(),
            AnyFile::Cskr(k) => k.write(),
            AnyFile::Ancs(a) => a.write(),
            AnyFile::Pak(p) => p.write(),
        }
    }

    /// The canonical JSON form (the vectors' schemas; an ANIM decoded in `mode`, with the
    /// engine's integers in `engine` mode; a PAK's listing).
    ///
    /// Needs the `json` feature (on by default).
    #[cfg(feature = "json")]
    pub fn to_json(&self, mode: crate::DecodeMode) -> Result<String> {
        Ok(self.json_form(mode)?.into_string())
    }

    /// [`AnyFile::to_json`]'s document, ready to be written: a decoded ANIM (often megabytes
    /// of numbers) is rendered as it is written ([`JsonForm::write_to`]), the others are text.
    ///
    /// Needs the `json` feature (on by default).
    #[cfg(feature = "json")]
    pub fn json_form(&self, mode: crate::DecodeMode) -> Result<JsonForm> {
        Ok(match self {
            AnyFile::Anim(a) => JsonForm::Animation {
                animation: a.decode(mode)?,
                with_ints: mode == crate::DecodeMode::Engine,
            },
            AnyFile::Cinf(c) => JsonForm::Text(c.to_json()),
            AnyFile::Evnt(e) => JsonForm::Text(e.to_json()),
            AnyFile::Cmdl(m) => JsonForm::Text(m.to_json()),
            AnyFile::Cskr(k) => JsonForm::Text(k.to_json()),
            AnyFile::Ancs(a) => JsonForm::Text(a.to_json()),
            AnyFile::Pak(p) => JsonForm::Text(p.to_listing_json()?),
        })
    }

    /// The readable summary `retroanim info` prints, headed by `name` (the file's name), for a
    /// file of `len` bytes.
    pub fn summary(&self, name: &str, len: usize) -> Summary {
        let (text, complete) = match self {
            AnyFile::Anim(a) => summary::anim(name, len, a),
            AnyFile::Cinf(c) => (summary::cinf(name, len, c), true),
            AnyFile::Evnt(e) => (summary::evnt(name, len, e), true),
            AnyFile::Cmdl(m) => (summary::cmdl(name, len, m), true),
            AnyFile::Cskr(k) => (summary::cskr(name, len, k), true),
            AnyFile::Ancs(a) => (summary::ancs(name, len, a), true),
            AnyFile::Pak(p) => (summary::pak(name, len, p), true),
        };
        Summary { text, complete }
    }
}

/// Adds "this is a CINF skeleton" to a parse error when the bytes read as another format.
fn wrong_format(bytes: &[u8], expected: Format, source: Error) -> Error {
    match looks_like(bytes, expected) {
        Some(found) => Error::WrongFormat {
            expected,
            found,
            source: Box::new(source),
        },
        None => source,
    }
}

/// Parses `bytes` as the format a caller needs (a skeleton given with `--skeleton`, an ANIM to
/// pose), with the "this is a … , not a …" error when the user handed over something else.
pub fn parse_as<T>(
    bytes: &[u8],
    expected: Format,
    parse: impl FnOnce(&[u8]) -> Result<T>,
) -> Result<T> {
    parse(bytes).map_err(|e| wrong_format(bytes, expected, e))
}

/// [`parse_as`] for one game (a skeleton read for an animation of that game): when the bytes
/// fail as `game` but read as the other game's layout, the error says so
/// ([`Error::WrongGame`]).
pub fn parse_as_game<T>(
    bytes: &[u8],
    expected: Format,
    game: Game,
    parse: impl Fn(&[u8], Game) -> Result<T>,
) -> Result<T> {
    parse(bytes, game).map_err(|e| {
        let other = Game::ALL.into_iter().find(|&g| g != game);
        match other.filter(|&g| parse(bytes, g).is_ok()) {
            Some(found) => Error::WrongGame {
                format: expected,
                expected: game,
                found,
                source: Box::new(e),
            },
            None => wrong_format(bytes, expected, e),
        }
    })
}

/// A file's canonical JSON form ([`AnyFile::json_form`]).
#[cfg(feature = "json")]
#[derive(Debug, Clone)]
pub enum JsonForm {
    /// A decoded animation and whether its engine integers are listed.
    Animation {
        /// The decoded animation.
        animation: crate::Animation,
        /// List the version 2 accumulators too (the `engine` documents).
        with_ints: bool,
    },
    /// The document's text.
    Text(String),
}

#[cfg(feature = "json")]
impl JsonForm {
    /// Writes the document to `w`, rendering it as it goes.
    pub fn write_to<W: std::io::Write>(&self, mut w: W) -> std::io::Result<()> {
        match self {
            JsonForm::Animation {
                animation,
                with_ints,
            } => animation.write_json(w, *with_ints),
            JsonForm::Text(t) => w.write_all(t.as_bytes()),
        }
    }

    /// The document's text.
    pub fn into_string(self) -> String {
        match self {
            JsonForm::Animation {
                animation,
                with_ints,
            } => animation.to_json(with_ints),
            JsonForm::Text(t) => t,
        }
    }
}
