#![no_main]
//! Any bytes: CMDL parse must not panic, and a successful parse must rewrite exactly.
use libfuzzer_sys::fuzz_target;
use retro_anim::cmdl::Cmdl;

fuzz_target!(|data: &[u8]| {
    if let Ok(x) = Cmdl::parse(data, retro_anim::Game::Mp1) {
        assert_eq!(x.write(), data);
        let _ = x.to_json();
        let _ = x.mesh();
    }
});
