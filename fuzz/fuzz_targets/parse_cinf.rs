#![no_main]
//! Any bytes, read as a CINF of either game: parse must not panic, and a successful parse must
//! rewrite exactly, validate and print its JSON form.
use libfuzzer_sys::fuzz_target;
use retro_anim::{Cinf, Game};

fuzz_target!(|data: &[u8]| {
    for game in Game::ALL {
        if let Ok(c) = Cinf::parse(data, game) {
            assert_eq!(c.write(), data);
            let _ = c.validate();
            let _ = c.to_json();
            let _ = retro_anim::pose::Rig::new(&c);
        }
    }
});
