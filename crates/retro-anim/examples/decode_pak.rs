//! Times decoding every ANIM of an archive in Rust (parse, inflate, parse, decode, in parallel):
//! the Rust side of the Python package's benchmark (`crates/retroanim-py/bench/decode_archive.py`).
//! `cargo run --release -p retro-anim --example decode_pak -- ARCHIVE.pak [RUNS]` prints the
//! median, best and worst seconds over RUNS runs (default 9) as JSON.

use retro_anim::batch::decode_anims;
use retro_anim::detect::{detect_game, Format};
use retro_anim::pak::Pak;
use retro_anim::DecodeMode;
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().ok_or("usage: decode_pak ARCHIVE.pak [RUNS]")?;
    let runs: usize = args.next().map_or(Ok(9), |s| s.parse())?;
    let bytes = std::fs::read(&path)?;
    let game = detect_game(&bytes, Format::Pak);
    let mut times = Vec::with_capacity(runs);
    let mut anims = 0;
    let mut keys = 0;
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        let pak = Pak::parse(&bytes, game)?;
        let decoded = decode_anims(&pak, DecodeMode::Engine);
        times.push(start.elapsed().as_secs_f64());
        anims = decoded.len();
        keys = 0;
        for (r, a) in &decoded {
            let a = a
                .as_ref()
                .map_err(|e| format!("ANIM 0x{:08X}: {e}", r.id))?;
            keys += a.channels.len() * a.key_count();
        }
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{{\"anims\": {anims}, \"channel_keys\": {keys}, \"runs\": {}, \"median_s\": {:.6}, \"best_s\": {:.6}, \"worst_s\": {:.6}, \"threads\": {}}}",
        times.len(),
        times[times.len() / 2],
        times[0],
        times[times.len() - 1],
        rayon::current_num_threads()
    );
    Ok(())
}
