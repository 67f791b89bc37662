#![no_main]
//! Any bytes: MP2 ANCS parse must not panic, a successful parse must rewrite exactly, and its
//! JSON, index and event sets must not panic.
use libfuzzer_sys::fuzz_target;
use retro_anim::ancs::Ancs;
use retro_anim::Game;

fuzz_target!(|data: &[u8]| {
    if let Ok(x) = Ancs::parse(data, Game::Mp2) {
        assert_eq!(x.write(), data);
        let _ = x.to_json();
        let _ = x.extract_index_json();
        for i in 0..x.animation_set.animations.len() as u32 {
            let _ = x.events_for_meta(i);
        }
    }
});
