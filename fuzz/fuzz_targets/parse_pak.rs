#![no_main]
//! Any bytes: PAK parse must not panic, and a successful parse must rewrite exactly.
use libfuzzer_sys::fuzz_target;
use retro_anim::pak::Pak;

fuzz_target!(|data: &[u8]| {
    if let Ok(x) = Pak::parse(data, retro_anim::Game::Mp1) {
        assert_eq!(x.write(), data);
        let _ = x.to_listing_json();
    }
});
