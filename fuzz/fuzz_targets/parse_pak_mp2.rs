#![no_main]
//! Any bytes: MP2 PAK parse must not panic, a successful parse must rewrite exactly, and
//! decoding every LZO entry, listing and validating must not panic either.
use libfuzzer_sys::fuzz_target;
use retro_anim::pak::{self, Pak};
use retro_anim::Game;

fuzz_target!(|data: &[u8]| {
    let _ = pak::sniff_game(data);
    if let Ok(x) = Pak::parse(data, Game::Mp2) {
        assert_eq!(x.write(), data);
        for i in 0..x.resources().len() {
            let _ = x.resource_data(i);
        }
        let _ = x.validate();
        let _ = x.to_listing_json();
    }
});
