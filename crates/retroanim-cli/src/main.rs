//! `retroanim`: read, write, verify, convert and look at Metroid Prime 1 and 2 animations.
//!
//! A thin front end over the `retro-anim` and `retro-anim-gltf` libraries: each command (one
//! module in `cmd/`) loads its files, makes one library call and prints the result.

use std::process::ExitCode;

mod cli;
mod cmd;
mod exit;
mod io;

fn main() -> ExitCode {
    cli::run()
}
