//! Which game a file belongs to. Metroid Prime 1 and 2 share the formats with differences
//! (spec ANIM-FORMAT.md §9.5, CONTAINERS.md §6), so every parser takes the game as a parameter
//! and keeps it in the parsed struct; only front ends guess it from content (`detect`).

use core::fmt;
use core::str::FromStr;

/// A game whose files this crate reads. With the `json` feature it is serde's `"mp1"` /
/// `"mp2"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
#[cfg_attr(feature = "json", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "json", serde(rename_all = "lowercase"))]
pub enum Game {
    /// Metroid Prime (GameCube, 2002).
    #[default]
    Mp1,
    /// Metroid Prime 2: Echoes (GameCube, 2004).
    Mp2,
}

impl Game {
    /// Both games, in release order.
    pub const ALL: [Game; 2] = [Game::Mp1, Game::Mp2];

    /// The bone whose channel is root motion and is not posed: MP1 hard-codes bone 3
    /// (spec §4.9), MP2 uses segment 0 (§9.3).
    pub const fn root_bone(self) -> u32 {
        match self {
            Game::Mp1 => 3,
            Game::Mp2 => 0,
        }
    }

    /// Bone ids must be below this (the engine's seg-id tables have 100 entries, both games).
    pub const fn bone_id_limit(self) -> u32 {
        100
    }

    /// The parent id a skeleton's root bone stores (`CSegId::Character()`: 2 in MP1, 97 in MP2).
    pub const fn root_parent(self) -> u32 {
        match self {
            Game::Mp1 => 2,
            Game::Mp2 => 97,
        }
    }

    /// The short name used on the command line and in JSON (`mp1`, `mp2`).
    pub const fn name(self) -> &'static str {
        match self {
            Game::Mp1 => "mp1",
            Game::Mp2 => "mp2",
        }
    }

    /// The game's title, for messages.
    pub const fn title(self) -> &'static str {
        match self {
            Game::Mp1 => "Metroid Prime",
            Game::Mp2 => "Metroid Prime 2: Echoes",
        }
    }

    /// The one game for which `fits` holds: None when both or neither do (how a format
    /// without a game marker is sniffed).
    pub fn the_only_fit(fits: impl Fn(Game) -> bool) -> Option<Game> {
        let mut fitting = Game::ALL.into_iter().filter(|&g| fits(g));
        match (fitting.next(), fitting.next()) {
            (Some(g), None) => Some(g),
            _ => None,
        }
    }
}

impl fmt::Display for Game {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The text was not `mp1` or `mp2`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownGame(pub String);

impl fmt::Display for UnknownGame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown game {:?} (expected mp1 or mp2)", self.0)
    }
}

impl std::error::Error for UnknownGame {}

impl FromStr for Game {
    type Err = UnknownGame;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "mp1" | "prime1" | "1" => Ok(Game::Mp1),
            "mp2" | "prime2" | "echoes" | "2" => Ok(Game::Mp2),
            _ => Err(UnknownGame(s.to_string())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for g in Game::ALL {
            assert_eq!(g.name().parse::<Game>(), Ok(g));
        }
        assert!("mp3".parse::<Game>().is_err());
        assert_eq!(Game::Mp1.root_bone(), 3);
        assert_eq!(Game::Mp2.root_bone(), 0);
    }

    #[test]
    fn only_a_single_fitting_game_is_named() {
        assert_eq!(Game::the_only_fit(|g| g == Game::Mp1), Some(Game::Mp1));
        assert_eq!(Game::the_only_fit(|g| g == Game::Mp2), Some(Game::Mp2));
        assert_eq!(Game::the_only_fit(|_| true), None);
        assert_eq!(Game::the_only_fit(|_| false), None);
    }
}
