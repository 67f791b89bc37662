#![no_main]
//! Any bytes: MP2 CSKR parse must not panic and a successful parse must rewrite exactly.
use libfuzzer_sys::fuzz_target;
use retro_anim::cskr::Cskr;
use retro_anim::Game;

fuzz_target!(|data: &[u8]| {
    if let Ok(x) = Cskr::parse(data, Game::Mp2) {
        assert_eq!(x.write(), data);
        let _ = x.to_json();
        let _ = x.check_consistency();
    }
});
