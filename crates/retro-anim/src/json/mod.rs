//! JSON: the canonical forms of the test vectors (`tests-data/*/README.md`).
//!
//! Models are plain structs with serde derives (borrowed views of the parsed files); the one
//! renderer, [`to_string`], prints any of them in the vectors' layout and float spelling, byte
//! for byte, with [`Inline`], [`Lines`] and [`Object`] for what a derive alone cannot say. The
//! float spelling is part of the contract: every f32 prints as Python's `repr` of its exact
//! value, so text produced here reads back exactly.
//!
//! This module, every `to_json`/`from_json` and the serde derives on the crate's types are the
//! `json` feature (on by default; it brings serde, serde_json, ryu and itoa).

mod float;
mod key;
mod probe;
mod render;

pub use crate::text::string;
pub use float::{fmt_f32, fmt_f64};
pub(crate) use render::Rows;
pub use render::{fragment, to_string, to_value, to_writer, Inline, Lines, Object, RenderError};
