//! Parse + full version 2 decode of a large synthetic file (80 bones × 600 keys). The encoder
//! has its own benchmark (`benches/encode.rs`).

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use retro_anim::{Anim, DecodeMode};

#[path = "common/synth.rs"]
mod synth;

fn decode(c: &mut Criterion) {
    let bytes = synth::synthetic_v2(80, 600).write();
    let anim = Anim::parse(&bytes, retro_anim::Game::Mp1).expect("synthetic file parses");
    let decoded = anim.decode(DecodeMode::Engine).expect("decodes");
    // Key components: 4 per rotation key, 3 per translation key.
    let components: u64 = decoded
        .channels
        .iter()
        .map(|ch| {
            ch.rotations.len() as u64 * 4
                + ch.translations.as_ref().map_or(0, |t| t.len() as u64 * 3)
        })
        .sum();
    let mut g = c.benchmark_group("v2_80x600");
    g.throughput(Throughput::Elements(components));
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

criterion_group!(benches, decode);
criterion_main!(benches);
