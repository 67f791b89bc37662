#![no_main]
//! (width, value) pairs through the bit writer and back.
use libfuzzer_sys::fuzz_target;
use retro_anim::bits::{BitReader, BitWriter};

fuzz_target!(|fields: Vec<(u8, u32)>| {
    let mut w = BitWriter::new();
    for &(n, v) in &fields {
        w.write_bits(u32::from(n % 33), v);
    }
    let words = w.finish();
    let mut r = BitReader::new(&words);
    for &(n, v) in &fields {
        let n = u32::from(n % 33);
        let mask = if n == 32 { u32::MAX } else { (1u32 << n) - 1 };
        assert_eq!(r.read_bits(n), Some(v & mask));
    }
});
