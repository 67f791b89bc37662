#![no_main]
//! Any bytes, read as an ANIM of either game: parse must not panic, a successful parse must
//! rewrite exactly, and decoding, verifying, sampling and the JSON form must not panic (the
//! streamed JSON must equal the text).
use libfuzzer_sys::fuzz_target;
use retro_anim::{sample, verify, Anim, DecodeMode, Game};

fuzz_target!(|data: &[u8]| {
    for game in Game::ALL {
        if let Ok(a) = Anim::parse(data, game) {
            assert_eq!(a.write(), data);
            assert_eq!(a.game(), game);
            let _ = verify::verify(&a, data);
            for mode in [DecodeMode::Engine, DecodeMode::Precise] {
                if let Ok(d) = a.decode(mode) {
                    // The streamed form (`dump`) is the same text.
                    let text = d.to_json(true);
                    let mut streamed = Vec::new();
                    assert!(d.write_json(&mut streamed, true).is_ok());
                    assert_eq!(streamed, text.as_bytes());
                    let _ = sample::sample(&d, d.duration * 0.5, sample::Interpolation::Engine);
                }
            }
        }
    }
});
