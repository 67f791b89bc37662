//! What a byte slice is: its format and its game. This is the one place that guesses; parsers
//! take both as parameters, and only front ends call this.

use crate::ancs::Ancs;
use crate::anim::Anim;
use crate::cinf::Cinf;
use crate::cmdl::Cmdl;
use crate::cskr::Cskr;
use crate::evnt::Evnt;
use crate::game::Game;
use crate::pak::Pak;
use crate::DecodeMode;
use core::fmt;
use core::str::FromStr;

/// The formats this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Format {
    /// Animation.
    Anim,
    /// Skeleton.
    Cinf,
    /// Events (MP1).
    Evnt,
    /// Model geometry.
    Cmdl,
    /// Skin rules.
    Cskr,
    /// Character set.
    Ancs,
    /// Archive.
    Pak,
}

impl Format {
    /// Every format.
    pub const ALL: [Format; 7] = [
        Format::Anim,
        Format::Cinf,
        Format::Evnt,
        Format::Cmdl,
        Format::Cskr,
        Format::Ancs,
        Format::Pak,
    ];

    /// The upper-case type name, as PAKs spell it (`ANIM`).
    pub const fn name(self) -> &'static str {
        match self {
            Format::Anim => "ANIM",
            Format::Cinf => "CINF",
            Format::Evnt => "EVNT",
            Format::Cmdl => "CMDL",
            Format::Cskr => "CSKR",
            Format::Ancs => "ANCS",
            Format::Pak => "PAK",
        }
    }

    /// The file extension, lower case without the dot (`anim`).
    pub const fn extension(self) -> &'static str {
        match self {
            Format::Anim => "anim",
            Format::Cinf => "cinf",
            Format::Evnt => "evnt",
            Format::Cmdl => "cmdl",
            Format::Cskr => "cskr",
            Format::Ancs => "ancs",
            Format::Pak => "pak",
        }
    }

    /// What a file of this format is, in words ("a CINF skeleton").
    pub const fn description(self) -> &'static str {
        match self {
            Format::Anim => "an ANIM animation",
            Format::Cinf => "a CINF skeleton",
            Format::Evnt => "an EVNT event file",
            Format::Cmdl => "a CMDL model",
            Format::Cskr => "a CSKR skin",
            Format::Ancs => "an ANCS character set",
            Format::Pak => "a PAK archive",
        }
    }

    /// The format a file extension names (case-insensitive, without the dot).
    pub fn from_extension(ext: &str) -> Option<Format> {
        ext.parse().ok()
    }

    /// The format of a PAK resource type.
    pub fn from_fourcc(kind: &[u8; 4]) -> Option<Format> {
        match kind {
            b"ANIM" => Some(Format::Anim),
            b"CINF" => Some(Format::Cinf),
            b"EVNT" => Some(Format::Evnt),
            b"CMDL" => Some(Format::Cmdl),
            b"CSKR" => Some(Format::Cskr),
            b"ANCS" => Some(Format::Ancs),
            _ => None,
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Format {
    type Err = ();

    fn from_str(s: &str) -> Result<Self, ()> {
        Format::ALL
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(s))
            .ok_or(())
    }
}

/// Whether `bytes` read cleanly as `format` of `game`: parsed, decodable where that applies,
/// and for skeletons valid (a CINF has no magic number, so a clean parse alone says little).
fn fits(bytes: &[u8], format: Format, game: Game) -> bool {
    match format {
        Format::Anim => {
            Anim::parse(bytes, game).is_ok_and(|a| a.decode(DecodeMode::Engine).is_ok())
        }
        Format::Cinf => Cinf::parse(bytes, game).is_ok_and(|c| c.validate().is_empty()),
        Format::Evnt => game == Game::Mp1 && Evnt::parse(bytes).is_ok(),
        Format::Cmdl => Cmdl::parse(bytes, game).is_ok(),
        Format::Cskr => Cskr::parse(bytes, game).is_ok(),
        Format::Ancs => Ancs::parse(bytes, game).is_ok(),
        Format::Pak => Pak::parse(bytes, game).is_ok(),
    }
}

/// The game of a file whose format is known: the game the bytes tell (a format's own sign, such
/// as a CMDL version or LZO blocks in a PAK, else the only game whose layout reads the file
/// cleanly), or MP1 when both or neither do (parsing as MP1 then gives the error).
pub fn detect_game(bytes: &[u8], format: Format) -> Game {
    let sniffed = match format {
        Format::Cmdl => crate::cmdl::sniff_game(bytes),
        Format::Pak => crate::pak::sniff_game(bytes),
        Format::Cskr => crate::cskr::sniff_game(bytes),
        Format::Ancs => crate::ancs::sniff_game(bytes),
        Format::Evnt => Some(Game::Mp1),
        Format::Anim | Format::Cinf => None,
    };
    if let Some(g) = sniffed {
        return g;
    }
    match (
        fits(bytes, format, Game::Mp1),
        fits(bytes, format, Game::Mp2),
    ) {
        (false, true) => Game::Mp2,
        // Neither reads cleanly (a skeleton that breaks a rule): the one whose layout parses,
        // so that the rule is reported instead of a misread layout.
        (false, false) if parses(bytes, format, Game::Mp2) && !parses(bytes, format, Game::Mp1) => {
            Game::Mp2
        }
        _ => Game::Mp1,
    }
}

/// Whether `bytes` parse as `format` of `game`, rules aside (only skeletons differ from
/// [`fits`]: a CINF that parses but breaks a rule).
fn parses(bytes: &[u8], format: Format, game: Game) -> bool {
    match format {
        Format::Cinf => Cinf::parse(bytes, game).is_ok(),
        _ => fits(bytes, format, game),
    }
}

/// The format of a file from its content alone: the first format (those with magic numbers
/// first) that reads the whole file cleanly in either game.
pub fn detect_format(bytes: &[u8]) -> Option<Format> {
    const ORDER: [Format; 7] = [
        Format::Pak,
        Format::Cmdl,
        Format::Anim,
        Format::Cinf,
        Format::Evnt,
        Format::Ancs,
        Format::Cskr,
    ];
    ORDER
        .into_iter()
        .find(|&f| Game::ALL.into_iter().any(|g| fits(bytes, f, g)))
}

/// What the caller already knows about a file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Hints<'a> {
    /// The format, if the user said (`--type`).
    pub format: Option<Format>,
    /// The game, if the user said (`--game`).
    pub game: Option<Game>,
    /// The file name's extension, without the dot.
    pub extension: Option<&'a str>,
}

/// A file's format and game.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Detected {
    /// The format.
    pub format: Format,
    /// The game.
    pub game: Game,
}

/// The format (the hint, else the extension, else the content; ANIM when nothing fits, so that
/// parsing reports the most common case's error) and the game (the hint, else the content).
pub fn detect(bytes: &[u8], hints: &Hints<'_>) -> Detected {
    let format = hints
        .format
        .or_else(|| hints.extension.and_then(Format::from_extension))
        .or_else(|| detect_format(bytes))
        .unwrap_or(Format::Anim);
    let game = hints.game.unwrap_or_else(|| detect_game(bytes, format));
    Detected { format, game }
}

/// What `bytes` look like when they do not read as `expected`: another format they read
/// cleanly as, if any (for "this is a CINF skeleton, not an ANIM animation").
pub fn looks_like(bytes: &[u8], expected: Format) -> Option<Format> {
    detect_format(bytes).filter(|&f| f != expected)
}
