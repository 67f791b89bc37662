//! Carrying a character's skeleton and animations between Metroid Prime and Echoes (spec §0.2,
//! §8.1, §9): bone ids renumbered for the target game, CINF sentinels and rest quaternions,
//! ANIM descriptors, channel order and headers rewritten, and every stored key carried over
//! exactly (a version 2 file keeps its integers, divisor and multiplier, so the target game
//! decodes the same values; a version 0 file keeps its floats).
//!
//! ```
//! use retro_anim::{convert, Anim, Cinf, Game};
//! let cinf = Cinf::parse(include_bytes!("../../../../samples/v2_spec_example.cinf"), Game::Mp1)?;
//! let anim = Anim::parse(include_bytes!("../../../../samples/v2_spec_example.anim"), Game::Mp1)?;
//! let echoes = convert::convert_character(&cinf, &[anim], Game::Mp2, &Default::default())?;
//! assert_eq!(echoes.cinf.value.game, Game::Mp2);
//! assert_eq!(echoes.bone_map.target_of(3), Some(0)); // MP1's root bone 3 is Echoes' bone 0
//! let walk = echoes.anims[0].as_ref().unwrap();
//! assert_eq!(walk.value.game(), Game::Mp2);
//! # Ok::<(), retro_anim::Error>(())
//! ```

mod anim;
mod skeleton;
mod skin;

pub use anim::convert_anim;
pub use skeleton::{convert_cinf, BoneMap};
pub use skin::convert_cskr;

use crate::anim::Anim;
use crate::cinf::Cinf;
use crate::error::Result;
use crate::game::Game;

/// How a conversion treats what the target game cannot hold.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ConvertOptions {
    /// Converting to Metroid Prime, which has no scale: leave out Echoes scale keys that are
    /// not 1 instead of refusing the file (scale keys that are all 1 always go, losslessly).
    pub drop_scale: bool,
    /// The EVNT id written into Metroid Prime files (0, the default, is none). Echoes files
    /// hold no EVNT id (their events live in the ANCS), so one converted to Echoes loses it.
    pub evnt_id: u32,
}

/// A converted file and what the conversion changed beyond ids and layout.
#[derive(Debug, Clone, PartialEq)]
pub struct Converted<T> {
    /// The file in the target game's layout.
    pub value: T,
    /// One line per change a user should know of (channels left out, scale dropped, …).
    pub notes: Vec<String>,
}

/// A skeleton and its animations converted together.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvertedCharacter {
    /// The source ids and their target ids.
    pub bone_map: BoneMap,
    /// The skeleton in the target game's layout.
    pub cinf: Converted<Cinf>,
    /// The animations, in the order given: each converted, or why it could not be.
    pub anims: Vec<Result<Converted<Anim>>>,
}

/// Converts a skeleton and the animations played on it to `to`: the bone map comes from the
/// skeleton ([`BoneMap::for_skeleton`]) and every file is rewritten through it. A skeleton that
/// cannot be converted fails the whole call; an animation that cannot (another game's file,
/// scale without [`ConvertOptions::drop_scale`]) fails only its own entry.
pub fn convert_character(
    cinf: &Cinf,
    anims: &[Anim],
    to: Game,
    opts: &ConvertOptions,
) -> Result<ConvertedCharacter> {
    let bone_map = BoneMap::for_skeleton(cinf, to)?;
    let converted_cinf = convert_cinf(cinf, &bone_map)?;
    let anims = anims
        .iter()
        .map(|a| convert_anim(a, &bone_map, opts))
        .collect();
    Ok(ConvertedCharacter {
        bone_map,
        cinf: converted_cinf,
        anims,
    })
}
