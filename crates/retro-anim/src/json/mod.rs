//! JSON: the canonical forms of the test vectors (`tests-data/*/README.md`).
//!
//! Models are plain structs with serde derives; [`to_string`] renders any of them in the vectors'
//! layout and float spelling, byte for byte. The float spelling is part of the contract: every
//! f32 prints as Python's `repr` of its exact value, so text produced here reads back exactly.

mod float;
mod render;
mod tree;

pub use float::{fmt_f32, fmt_f64, push_f32, push_f64, push_string, string};
pub use render::{push, to_string, to_writer, Inline, RenderError};
pub(crate) use tree::Json;
pub use tree::{
    f32_array, f32_rows, int_array, push_f32_array, push_f32_rows, push_int_array, push_int_rows,
};
