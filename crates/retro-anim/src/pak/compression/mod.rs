//! The compressed-block forms: zlib for MP1 (§1.7), segmented LZO1X for MP2 (§2.2).

use super::*;

pub mod lzo;
pub mod zlib;

pub use lzo::*;
pub use zlib::*;
