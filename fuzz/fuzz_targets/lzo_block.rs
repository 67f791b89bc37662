#![no_main]
//! Any bytes as a compressed MP2 block: the LZO reader must not panic, must give exactly the
//! prefix's size when it succeeds, and a single stream never outgrows its piece.
use libfuzzer_sys::fuzz_target;
use retro_anim::pak;

fuzz_target!(|data: &[u8]| {
    if let Ok(b) = pak::decompress_lzo_block(data, 0) {
        let size = u32::from_be_bytes([data[0], data[1], data[2], data[3]]) as usize;
        assert_eq!(b.data.len(), size);
    }
    let mut out = Vec::new();
    let limit = data.first().map_or(0, |&b| usize::from(b) * 64);
    let _ = pak::decode_stream(data.get(1..).unwrap_or(&[]), &mut out, limit, 0);
    assert!(out.len() <= limit);
});
