//! Read, write, verify and decode the animations of Retro Studios' Metroid Prime and Metroid
//! Prime 2: Echoes (GameCube): ANIM (raw layout [`Anim`], decoded [`Animation`]), CINF skeletons,
//! EVNT events, CMDL models, CSKR skins, ANCS character sets and PAK archives, every parser taking
//! the [`Game`] and keeping it so that `write()` reproduces the input byte for byte.
//!
//! The crate works on byte slices and never does I/O. Parsing never panics: every malformed
//! input gives an [`Error`] naming the field and its byte (or bit) offset, and no count is
//! allocated for before it is checked against the bytes that remain.
//!
//! Features: `json` (on by default) gives the canonical JSON forms: the `json` module, every
//! `to_json` / `from_json`, and the serde derives on the crate's types; without it the crate
//! builds without serde, serde_json, ryu and itoa. `internals` opens the bit and byte cursors
//! and the engine's float routines (fuzzing, benchmarks).
//!
//! ```
//! use retro_anim::{Anim, Cinf, DecodeMode, Game, PoseOptions, Rig};
//! let bytes = include_bytes!("../../../samples/v2_spec_example.anim");
//! let anim = Anim::parse(bytes, Game::Mp1)?;
//! assert_eq!(anim.write(), bytes.to_vec()); // byte-exact
//! let decoded = anim.decode(DecodeMode::Engine)?; // as the GameCube decodes it
//! let cinf = Cinf::parse(include_bytes!("../../../samples/v2_spec_example.cinf"), Game::Mp1)?;
//! let rig = Rig::new(&cinf); // built once, poses many times
//! let bones = rig.pose(&decoded, 0.05, &PoseOptions::default());
//! println!("bone {} at {:?}", bones[2].id, bones[2].model_translation);
//! # Ok::<(), retro_anim::Error>(())
//! ```

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod ancs;
pub mod anim;
mod anim_header;
pub mod animation;
pub mod batch;
// The bit and byte cursors and the engine's float routines are internals; the `internals`
// feature opens them for the fuzz targets, benchmarks and property tests.
#[cfg(feature = "internals")]
pub mod bits;
#[cfg(not(feature = "internals"))]
#[allow(dead_code, unreachable_pub)]
mod bits;
#[cfg(feature = "internals")]
pub mod bytes;
#[cfg(not(feature = "internals"))]
#[allow(dead_code, unreachable_pub)]
mod bytes;
pub mod check;
pub mod cinf;
pub mod cmdl;
mod compat;
pub mod convert;
pub mod cskr;
pub mod detect;
/// Encoders: float curves → game-safe version 2 and version 0 files (spec §4, §6, §14). The
/// version 2 encoder lives in [`anim::v2::encode`], the version 0 one in [`anim::v0::encode`].
pub mod encode {
    pub use crate::anim::v0::encode::encode_v0;
    pub use crate::anim::v2::encode::{
        encode_v2, floor, measure, rotation_error_deg, EncodeOptions, EncodeReport, Encoded, Floor,
        VectorNorm,
    };
}
mod encode_report;
pub mod error;
pub mod evnt;
pub mod file;
pub mod game;
#[cfg(feature = "json")]
pub mod json;
#[cfg(feature = "internals")]
pub mod math;
#[cfg(not(feature = "internals"))]
#[allow(dead_code, unreachable_pub)]
mod math;
pub mod pak;
pub mod pose;
pub mod stats;
mod text;

pub use ancs::Ancs;
pub use anim::verify;
pub use anim::{Anim, CharAnimTime, DecodeMode};
pub use animation::{Animation, Channel};
pub use check::{Finding, Severity};
pub use cinf::Cinf;
pub use cmdl::Cmdl;
pub use cskr::Cskr;
pub use detect::{detect, Format};
pub use error::{Error, Result};
pub use evnt::Evnt;
pub use file::AnyFile;
#[cfg(feature = "json")]
pub use file::JsonForm;
pub use game::Game;
pub use math::{Quat, Vec3, IDENTITY};
pub use pak::Pak;
pub use pose::sample;
pub use pose::{PoseMode, PoseOptions, Rig};
