//! Parse + full version 2 decode of a large synthetic file (80 bones × 600 keys), MP1 and its
//! Echoes (MP2) form with scale channels. The encoder has its own benchmark
//! (`benches/encode.rs`).

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use retro_anim::encode::{encode_v2, EncodeOptions};
use retro_anim::{Anim, Animation, DecodeMode, Game};

#[path = "common/synth.rs"]
mod synth;

fn decode(c: &mut Criterion) {
    let bytes = synth::synthetic_v2(80, 600).write();
    let anim = Anim::parse(&bytes, retro_anim::Game::Mp1).expect("synthetic file parses");
    let decoded = anim.decode(DecodeMode::Engine).expect("decodes");
    let mut g = c.benchmark_group("v2_80x600");
    g.throughput(Throughput::Elements(components(&decoded)));
    g.bench_function("parse", |b| {
        b.iter(|| Anim::parse(black_box(&bytes), retro_anim::Game::Mp1))
    });
    for (name, mode) in [
        ("parse_decode_engine", DecodeMode::Engine),
        ("parse_decode_precise", DecodeMode::Precise),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                Anim::parse(black_box(&bytes), retro_anim::Game::Mp1).and_then(|a| a.decode(mode))
            })
        });
    }
    g.bench_function("dump_json", |b| {
        b.iter(|| black_box(&decoded).to_json(true))
    });
    g.finish();
}

/// Key components: 4 per rotation key, 3 per translation or scale key.
fn components(a: &Animation) -> u64 {
    a.channels
        .iter()
        .map(|ch| {
            ch.rotations.len() as u64 * 4
                + ch.translations.as_ref().map_or(0, |t| t.len() as u64 * 3)
                + ch.scales.as_ref().map_or(0, |t| t.len() as u64 * 3)
        })
        .sum()
}

/// The MP1 file's motion as an Echoes file: channel i = bone i, a slow breathing scale on every
/// third bone, encoded by the crate's MP2 encoder with every frame kept.
fn echoes_file() -> Vec<u8> {
    let mp1 = Anim::parse(&synth::synthetic_v2(80, 600).write(), Game::Mp1)
        .and_then(|a| a.decode(DecodeMode::Engine))
        .expect("synthetic file decodes");
    let mut a = mp1.clone();
    a.game = Game::Mp2;
    a.root_bone_id = Game::Mp2.root_bone();
    for (i, ch) in a.channels.iter_mut().enumerate() {
        ch.bone_id = i as u32;
        ch.rotation_ints = None;
        ch.translation_ints = None;
        if i % 3 == 1 {
            ch.scales = Some(
                (0..ch.rotations.len())
                    .map(|k| {
                        let s = 1.0 + 0.1 * (k as f32 * 0.05 + i as f32).sin();
                        [s, s * 0.95, s * 1.05]
                    })
                    .collect(),
            );
        }
    }
    let opts = EncodeOptions {
        keep_all_frames: true,
        ..EncodeOptions::default()
    };
    encode_v2(&a, &opts, None).expect("encodes").bytes
}

fn decode_mp2(c: &mut Criterion) {
    let bytes = echoes_file();
    let anim = Anim::parse(&bytes, Game::Mp2).expect("MP2 file parses");
    let decoded = anim.decode(DecodeMode::Engine).expect("decodes");
    let mut g = c.benchmark_group("mp2_v2_80x600");
    g.throughput(Throughput::Elements(components(&decoded)));
    g.bench_function("parse", |b| {
        b.iter(|| Anim::parse(black_box(&bytes), Game::Mp2))
    });
    for (name, mode) in [
        ("parse_decode_engine", DecodeMode::Engine),
        ("parse_decode_precise", DecodeMode::Precise),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| Anim::parse(black_box(&bytes), Game::Mp2).and_then(|a| a.decode(mode)))
        });
    }
    g.finish();
}

criterion_group!(benches, decode, decode_mp2);
criterion_main!(benches);
