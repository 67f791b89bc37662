//! The exit codes `retroanim` returns (documented in `--help` and the README).

use std::process::ExitCode;

/// Everything worked.
pub const OK: u8 = 0;
/// A file could not be read, parsed, checked or written (the other files were still done).
pub const FAILED: u8 = 1;
/// The command line was wrong (clap reports these itself, with this code).
pub const USAGE: u8 = 2;

/// `OK` when nothing failed, else `FAILED`.
pub fn status(failures: usize) -> ExitCode {
    ExitCode::from(if failures == 0 { OK } else { FAILED })
}
