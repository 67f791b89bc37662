//! Inputs the fuzz targets found, kept so the fixes stay fixed.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::cmdl::Cmdl;
use std::path::PathBuf;

fn input(name: &str) -> Vec<u8> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fuzz-regressions")
        .join(name);
    std::fs::read(p).unwrap()
}

/// A material whose vertex layout has no indexed attribute makes every vertex 0 bytes long,
/// so a 3-byte primitive header could claim 65535 vertices (a 40 MB triangle list from a
/// 1.7 KB file, found by `parse_cmdl` under `-malloc_limit_mb=32`). It is now an error.
#[test]
fn zero_byte_vertices_are_refused() {
    let err = Cmdl::parse(
        &input("cmdl_zero_byte_vertices.cmdl"),
        retro_anim::Game::Mp1,
    )
    .unwrap_err();
    assert!(err.to_string().contains("no indexed attribute"), "{err}");
    assert!(err.to_string().contains("byte 0x"), "{err}");
}
