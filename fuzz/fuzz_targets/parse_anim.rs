#![no_main]
//! Any bytes: parse must not panic, and a successful parse must rewrite exactly.
use libfuzzer_sys::fuzz_target;
use retro_anim::{verify, Anim, DecodeMode};

fuzz_target!(|data: &[u8]| {
    if let Ok(a) = Anim::parse(data) {
        assert_eq!(a.write(), data);
        let _ = a.decode(DecodeMode::Engine);
        let _ = a.decode(DecodeMode::Precise);
        let _ = verify::verify(&a, data);
    }
});
