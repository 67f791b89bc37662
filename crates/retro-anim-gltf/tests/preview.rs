//! Stick-figure previews: the GIF has one frame per frame slot timed by the key interval, the
//! contact sheet has the requested grid, and the pictures show the motion.
#![cfg(feature = "preview")]
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::cinf::Cinf;
use retro_anim::{Anim, DecodeMode};
use retro_anim_gltf::every_frame_times;
use retro_anim_gltf::preview::{render_gif, render_sheet, PreviewOptions, View};
use retro_anim_gltf::ExportError;
use std::path::Path;

fn load(anim: &str, cinf: &str) -> (retro_anim::Animation, Cinf) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/vectors-character");
    let a = Anim::parse(
        &std::fs::read(dir.join(anim)).unwrap(),
        retro_anim::Game::Mp1,
    )
    .unwrap()
    .decode(DecodeMode::Engine)
    .unwrap();
    let c = Cinf::parse(
        &std::fs::read(dir.join(cinf)).unwrap(),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    (a, c)
}

/// Every frame of a GIF as RGBA, with its delay.
fn frames(gif_bytes: &[u8]) -> (u16, u16, Vec<(u16, Vec<u8>)>) {
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut d = opts.read_info(gif_bytes).unwrap();
    let (w, h) = (d.width(), d.height());
    let mut out = Vec::new();
    while let Some(f) = d.read_next_frame().unwrap() {
        assert_eq!((f.width, f.height), (w, h), "full frames");
        out.push((f.delay, f.buffer.to_vec()));
    }
    (w, h, out)
}

#[test]
fn gif_has_every_frame_slot_and_the_clip_length() {
    let (anim, cinf) = load("humanoid_walk.anim", "humanoid.cinf");
    let opts = PreviewOptions {
        width: 96,
        height: 80,
        ..PreviewOptions::default()
    };
    let bytes = render_gif(&anim, &cinf, &opts).unwrap();
    let (w, h, fr) = frames(&bytes);
    assert_eq!((w, h), (96, 80));
    let times = every_frame_times(&anim);
    assert_eq!(fr.len(), times.len());
    let total: u32 = fr.iter().map(|f| u32::from(f.0)).sum();
    let want = (times.len() as f64 * f64::from(anim.interval) * 100.0).round() as u32;
    assert!(total.abs_diff(want) <= 1, "{total} cs vs {want} cs");
    // The walk moves: not every frame is the same picture.
    assert!(fr.windows(2).any(|p| p[0].1 != p[1].1));
    // Something is drawn on the background.
    let px = &fr[0].1;
    let bg = &px[0..4];
    let drawn = px.chunks_exact(4).filter(|p| *p != bg).count();
    assert!(drawn > 100, "{drawn} pixels drawn");
}

#[test]
fn contact_sheet_is_a_grid_of_cells_and_views_differ() {
    let (anim, cinf) = load("humanoid_wave.anim", "humanoid.cinf");
    let mut pictures = Vec::new();
    for view in [View::Front, View::Side, View::Top] {
        let opts = PreviewOptions {
            view,
            width: 60,
            height: 50,
            ..PreviewOptions::default()
        };
        let png = render_sheet(&anim, &cinf, &opts, 5).unwrap();
        let pm = tiny_skia::Pixmap::decode_png(&png).unwrap();
        // 5 cells: 3 columns, 2 rows.
        assert_eq!((pm.width(), pm.height()), (180, 100));
        pictures.push(pm.data().to_vec());
    }
    assert_ne!(pictures[0], pictures[1]);
    assert_ne!(pictures[0], pictures[2]);
}

#[test]
fn bad_sizes_are_errors() {
    let (anim, cinf) = load("drone_twitch.anim", "drone.cinf");
    for (w, h) in [(0, 10), (10, 0), (5000, 10)] {
        let opts = PreviewOptions {
            width: w,
            height: h,
            ..PreviewOptions::default()
        };
        assert!(matches!(
            render_gif(&anim, &cinf, &opts),
            Err(ExportError::BadSize { .. })
        ));
        assert!(render_sheet(&anim, &cinf, &opts, 4).is_err());
    }
    // A sheet too big in total is refused before allocating.
    let opts = PreviewOptions {
        width: 4096,
        height: 4096,
        ..PreviewOptions::default()
    };
    assert!(render_sheet(&anim, &cinf, &opts, 100).is_err());
}

#[test]
fn an_empty_skeleton_or_clip_still_draws() {
    let (anim, _) = load("drone_twitch.anim", "drone.cinf");
    let opts = PreviewOptions {
        width: 32,
        height: 32,
        ..PreviewOptions::default()
    };
    let (_, _, fr) = frames(&render_gif(&anim, &Cinf::default(), &opts).unwrap());
    assert!(!fr.is_empty());
    let mut empty = anim.clone();
    empty.frames.clear();
    empty.channels.clear();
    let (_, _, fr) = frames(&render_gif(&empty, &Cinf::default(), &opts).unwrap());
    assert_eq!(fr.len(), 1);
}

/// An Echoes clip on its MP2 skeleton: every frame slot drawn, and the motion shows.
#[test]
fn echoes_clips_preview_on_their_skeleton() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests-data/vectors-echoes");
    let game = retro_anim::Game::Mp2;
    let anim = Anim::parse(&std::fs::read(dir.join("v2_scale.anim")).unwrap(), game)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let cinf = Cinf::parse(&std::fs::read(dir.join("v2_scale.cinf")).unwrap(), game).unwrap();
    let opts = PreviewOptions {
        width: 64,
        height: 64,
        ..PreviewOptions::default()
    };
    let (w, h, fr) = frames(&render_gif(&anim, &cinf, &opts).unwrap());
    assert_eq!((w, h), (64, 64));
    assert_eq!(fr.len(), every_frame_times(&anim).len());
    assert!(fr.windows(2).any(|p| p[0].1 != p[1].1));
    let px = &fr[0].1;
    let drawn = px.chunks_exact(4).filter(|p| *p != &px[0..4]).count();
    assert!(drawn > 30, "{drawn} pixels drawn");
}
