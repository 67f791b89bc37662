//! The version 2 encoder at the default budget: a 60-bone × 400-frame character clip, and a
//! 20-bone rig at 300, 1,200 and 9,000 frames (the time grows about linearly with keys).

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use retro_anim::encode::{encode_v2, EncodeOptions};

#[path = "common/character.rs"]
mod character;

fn encode(c: &mut Criterion) {
    let mut g = c.benchmark_group("encode_v2_default_budget");
    g.sample_size(10);
    for (bones, frames) in [(60u32, 400u32), (20, 300), (20, 1200), (20, 9000)] {
        let clip = character::character(bones, frames);
        g.throughput(Throughput::Elements(u64::from(bones * frames)));
        g.bench_function(format!("{bones}x{frames}"), |b| {
            b.iter(|| encode_v2(black_box(&clip), &EncodeOptions::default(), None))
        });
    }
    g.finish();
}

criterion_group!(benches, encode);
criterion_main!(benches);
