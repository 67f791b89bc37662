#![no_main]
//! Any bytes: MP2 CMDL parse must not panic, a successful parse must rewrite exactly, and its
//! JSON, mesh and checks must not panic.
use libfuzzer_sys::fuzz_target;
use retro_anim::cmdl::Cmdl;
use retro_anim::Game;

fuzz_target!(|data: &[u8]| {
    if let Ok(x) = Cmdl::parse(data, Game::Mp2) {
        assert_eq!(x.write(), data);
        let _ = x.to_json();
        let _ = x.mesh();
        let _ = x.validate();
    }
});
