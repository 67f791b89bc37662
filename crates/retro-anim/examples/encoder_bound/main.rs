//! A lower bound on the size of any version 2 file that holds a motion clip within a rotation
//! error, next to metaforce's bytes and ours (issue #12's size target):
//! `cargo run --release -p retro-anim --example encoder_bound [-- [<folder of clips>] [--stretch]]`.
//!
//! The bound covers every file that stores the clip's frames as its keys, at the clip's frame
//! rate, with rotation integers in the decoder's principal range (|v| ≤ rotDiv, `v = rotDiv`
//! meaning 1.0). Whether frames could be dropped at all is checked separately (below). Within
//! that, it gives every component more freedom than the format does, so no real file is smaller:
//!
//! - Each key's integers are tested as the engine decodes them: every triple (x, y, z) whose
//!   components each lie within the chord `2·sin(θ/4)` of the clip's (or of its negation,
//!   chosen per key), plus FastSinR's largest error, is decoded with FastSinR and w from the
//!   three (its sign bit free), and kept if the rotation is within θ. Each component's tube at
//!   that key is the span of the kept triples' values, so the three components may each take
//!   any value some within-θ triple uses, not only values they could take together. Keys whose
//!   |w| is within the chord are left free, because a decode with w = 0 may point anywhere
//!   after normalising. A first pass with the per-component boxes alone skips the rotDivs that
//!   cannot win.
//! - With `--stretch`, rotations are measured as the encoder measures them
//!   (`rotation_error_deg`): a decode longer than 1 (w clamped to 0 near 180°) counts its
//!   length, since the engine scales everything below the bone by it. Then no key is free, and
//!   each component's box is 2·tan(θ/4)/(1 − tan(θ/4)) wide on either side, which holds every
//!   decode within θ by that measure, however long. That is a bound for files within the budget
//!   as the encoder counts it, not as the README does.
//! - The per-component widths are the least that any integer path through those tubes needs
//!   (exact, by interval propagation, with the 16-bit wrap), for every rotDiv from 1 to 32767,
//!   and the file takes the best rotDiv. The scan skips a rotDiv once it cannot beat our own
//!   encoder's bits per key: a file that exists.
//! - Translations: each component's tube at a key holds the integers that some multiplier of
//!   an interval puts within the translation budget of the clip (per component, which every
//!   Euclidean budget also meets), and the least path widths over those tubes bound every
//!   multiplier of the interval at once. A branch and bound over the multipliers of either sign
//!   (halving every interval whose bound could still beat the best exact multiplier found) gives
//!   the least translation bits of any file. A channel whose translation stays inside a box of
//!   twice the budget costs nothing (it could rest on its skeleton's offset), except bone 3's.
//! - Every channel costs 8 descriptor bytes and 9 per key block it stores, one w-sign bit per
//!   key with a rotation, and nothing for a channel that stays within θ of the identity and
//!   needs no translation.
//!
//! Frame dropping: a frame can only be left out if it lies inside a gap (a, b) such that the
//! clip's translations at every frame inside are within twice the translation budget (the
//! README's per-component measure) of the line between a and b, since each stored end may be
//! off by one budget, and the clip's rotations there within a little over 2θ of the engine's
//! blend of the ends. The count of frames that pass that test is printed: 0 means every file
//! must store every frame, and the bound covers every file at the clip's frame rate; otherwise
//! no bound is given.

#[path = "../../benches/common/motion.rs"]
mod motion;

mod frames;
mod paths;
mod rotation;
mod translation;

use frames::droppable_frames;
use paths::{least_width, Span};
use rayon::prelude::*;
use retro_anim::anim::v2::KeyBlock;
use retro_anim::encode::encode_v2;
use retro_anim::{Anim, Animation};
use rotation::{fast_sin_error, key_tubes, tubes, unit_rotations, Rule};
use std::sync::atomic::{AtomicU64, Ordering};
use translation::{translation_bound, translation_tracks};

/// The bound in bytes, with the rotDiv that gives it and its rotation bits per key, for a file
/// whose translations need at least `trans_bits` per key on the channels `translated`.
fn bound(
    a: &Animation,
    rule: Rule,
    e_sin: f64,
    cutoff: u64,
    (trans_bits, translated): (u64, &[usize]),
) -> (u64, i64, u64) {
    let theta = rule.theta;
    let channels: Vec<Vec<[f64; 4]>> = (0..a.channels.len())
        .map(|c| unit_rotations(a, c))
        .collect();
    // A channel that never leaves the identity by more than θ could be left out.
    let moving: Vec<usize> = (0..channels.len())
        .filter(|&c| {
            a.channels[c].bone_id == 3
                || channels[c]
                    .iter()
                    .any(|q| 2.0 * q[0].abs().min(1.0).acos() > theta)
        })
        .collect();
    // Every rotDiv, in parallel. A rotDiv stops as soon as it cannot beat the best so far,
    // which starts at `cutoff` (a file that exists): first with per-component tubes, then,
    // if it still can, with each key's exact tubes (never wider, so never fewer bits).
    let best = AtomicU64::new(cutoff.saturating_sub(trans_bits));
    let bits_at = |rot_div: i64, exact: bool| -> Option<u64> {
        let mut bits = 0u64;
        for &c in &moving {
            bits += 1;
            let per_key: Vec<[Vec<Span>; 3]> = if exact {
                channels[c]
                    .iter()
                    .map(|&q| key_tubes(q, rule, e_sin, rot_div))
                    .collect::<Option<_>>()?
            } else {
                Vec::new()
            };
            for comp in 1..4 {
                let t = if exact {
                    per_key.iter().map(|k| k[comp - 1].clone()).collect()
                } else {
                    tubes(&channels[c], comp, rule, e_sin, rot_div)
                };
                bits += u64::from(least_width(&t)?);
            }
            if bits >= best.load(Ordering::Relaxed) {
                return None;
            }
        }
        Some(bits)
    };
    let found = (1..=32767i64)
        .into_par_iter()
        .filter_map(|rot_div| {
            bits_at(rot_div, false)?;
            let bits = bits_at(rot_div, true)?;
            best.fetch_min(bits, Ordering::Relaxed);
            Some((bits, rot_div))
        })
        .min();
    // Nothing below the cutoff: the bound is the cutoff itself.
    let (rot_bits, rot_div) = found.unwrap_or((cutoff.saturating_sub(trans_bits), 0));
    let keys = a.frames.len() as u64 - 1;
    let bitmap_words = (u64::from(*a.frames.last().expect("frames")) + 1).div_ceil(32);
    // A descriptor is 8 bytes and 9 per key block; a channel with neither block can go.
    let descriptors: u64 = (0..a.channels.len())
        .map(|c| {
            let blocks = u64::from(moving.contains(&c)) + u64::from(translated.contains(&c));
            if blocks == 0 {
                0
            } else {
                8 + 9 * blocks
            }
        })
        .sum();
    let bits = rot_bits + trans_bits;
    let bytes = 0x34 + 4 * bitmap_words + 8 + descriptors + 4 * (bits * keys).div_ceil(32);
    (bytes, rot_div, rot_bits)
}

/// Our file's rotation bits (w sign and widths) and translation bits per key.
fn our_bits(anim: &Anim) -> (u64, u64) {
    let Anim::V2(v2) = anim else {
        return (0, 0);
    };
    let widths = |b: &Option<KeyBlock>| {
        b.as_ref()
            .map_or(0, |b| b.components.iter().map(|c| u64::from(c.bits)).sum())
    };
    v2.channels.iter().fold((0, 0), |(r, t), c| {
        (
            r + widths(&c.rotation) + u64::from(c.rotation.is_some()),
            t + widths(&c.translation),
        )
    })
}

fn main() {
    motion::use_dir_from_args();
    let stretch = std::env::args().any(|a| a == "--stretch");
    let e_sin = fast_sin_error();
    println!("FastSinR's largest error on the principal range: {e_sin:.3e}");
    println!(
        "Rotations measured {}.",
        if stretch {
            "as the encoder measures them (a decode longer than 1 counts its length)"
        } else {
            "as the motion README does (the decode normalised)"
        }
    );
    println!();
    println!("| clip | rotation error | droppable frames | lower bound | metaforce rules | ours | bound / metaforce | ours / metaforce | ours / bound |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for name in motion::clip_names() {
        let a = motion::clip(&name);
        let base = motion::baseline(&a);
        let same = motion::budget_at_baseline(&name, &a, &base);
        let theta = same.max_rotation_error_deg;
        let ours = encode_v2(&a, &same, None).expect("encodes");
        let (our_rot, our_trans) = our_bits(&ours.anim);
        let dropped = droppable_frames(&a, theta, same.max_translation_error);
        let mf = base.report.bytes as f64;
        let ours_bytes = ours.report.bytes as f64;
        // With frames that might be left out, the every-frame bound says nothing.
        let (bound_cell, ratio_cells) = if dropped == 0 {
            let (tracks, translated) = translation_tracks(&a, same.max_translation_error);
            let (trans_bits, mult) = translation_bound(&tracks);
            let (bytes, rot_div, rot_bits) = bound(
                &a,
                Rule::new(theta, stretch),
                e_sin,
                ours.report.bits_per_key,
                (trans_bits, &translated),
            );
            let at = if rot_div == 0 {
                "no rotDiv beats our file".to_string()
            } else {
                format!("rotDiv {rot_div}")
            };
            (
                format!(
                    "{bytes} B ({at}, transMult {mult:.4e}; {rot_bits} + {trans_bits} bits/key)"
                ),
                format!(
                    "{:.3} | {:.3} | {:.3}",
                    bytes as f64 / mf,
                    ours_bytes / mf,
                    ours_bytes / bytes as f64
                ),
            )
        } else {
            ("—".to_string(), format!("— | {:.3} | —", ours_bytes / mf))
        };
        println!(
            "| {name} | {theta:.4}° | {dropped} of {} | {bound_cell} | {} B | {} B ({our_rot} + {our_trans} bits/key) | {ratio_cells} |",
            a.frames.len(),
            base.report.bytes,
            ours.report.bytes,
        );
    }
}

#[cfg(test)]
mod tests;
