#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! Memory: an MP2 archive whose LZO blocks claim more output than their segments can give fails
//! without allocating for the claim. A counting allocator (stats_alloc) adds up what is
//! requested; it is global to the test binary, so this file holds one test and nothing else
//! allocates meanwhile (the other PAK tests are in `pak.rs`).

use retro_anim::pak::Pak;
use retro_anim::Game;
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};
use std::alloc::System;

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

#[test]
fn claims_beyond_the_segments_fail_without_allocating_for_them() {
    let original = test_support::vector_bytes("vectors-echoes-character", "characters.pak");
    let p = Pak::parse(&original, Game::Mp2).unwrap();
    let compressed: Vec<usize> = (0..p.resources().len())
        .filter(|&i| p.resources()[i].is_compressed())
        .collect();
    assert!(!compressed.is_empty());
    for &i in &compressed {
        let e = p.resources()[i];
        // A prefix far beyond what the block's segments could give (the largest is 4 GiB − 1),
        // and one that still fits the block's room for segments but not its real segments.
        for claim in [u32::MAX, 0x7FFF_FFFF, 0x4000 * ((e.size - 4) / 7)] {
            let mut bytes = original.clone();
            let at = e.offset as usize;
            bytes[at..at + 4].copy_from_slice(&claim.to_be_bytes());
            let bad = Pak::parse(&bytes, Game::Mp2).unwrap();
            let region = Region::new(GLOBAL);
            let r = bad.resource_data(i);
            let allocated = region.change().bytes_allocated;
            assert!(r.is_err(), "resource {i}, claim {claim}");
            // All that was allocated is about what the real segments decode to (one piece
            // here) and the error text, never the claim.
            assert!(
                allocated < 4 * 0x4000,
                "resource {i}, claim {claim}: allocated {allocated} bytes"
            );
        }
    }
}
