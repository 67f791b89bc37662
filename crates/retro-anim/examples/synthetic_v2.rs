//! Writes the benchmark's synthetic version 2 file, for timing `retroanim dump` on it:
//! `cargo run --release -p retro-anim --example synthetic_v2 -- big.anim [BONES KEYS]`.

#[path = "../benches/common/synth.rs"]
mod synth;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args
        .next()
        .ok_or("usage: synthetic_v2 OUT.anim [BONES KEYS]")?;
    let bones: u32 = args.next().map_or(Ok(80), |s| s.parse())?;
    let keys: u16 = args.next().map_or(Ok(600), |s| s.parse())?;
    std::fs::write(&out, synth::synthetic_v2(bones, keys).write())?;
    Ok(())
}
