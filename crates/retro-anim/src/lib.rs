//! Read, write, verify and decode the animations of Retro Studios' Metroid Prime (GameCube).
//!
//! The crate works on byte slices and never does I/O. Parsing never panics: every malformed
//! input gives an [`Error`] naming the field and its byte (or bit) offset, and no count is
//! allocated for before it is checked against the bytes that remain.
//!
//! ```
//! use retro_anim::{pose::{PoseOptions, Rig}, Anim, Cinf, DecodeMode, Game};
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
pub mod bits;
pub mod bytes;
pub mod check;
pub mod cinf;
pub mod cmdl;
mod compat;
pub mod cskr;
pub mod detect;
pub mod encode;
mod encode_report;
pub mod error;
pub mod evnt;
pub mod file;
pub mod game;
pub mod json;
pub mod math;
pub mod pak;
pub mod pose;
pub mod stats;

pub use anim::verify;
pub use anim::{Anim, CharAnimTime, DecodeMode};
pub use animation::{Animation, Channel};
pub use check::{Finding, Severity};
pub use cinf::Cinf;
pub use error::{Error, Result};
pub use game::Game;
pub use pose::sample;
