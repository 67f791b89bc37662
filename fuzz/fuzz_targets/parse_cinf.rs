#![no_main]
//! Any bytes: CINF parse must not panic, and a successful parse must rewrite exactly.
use libfuzzer_sys::fuzz_target;
use retro_anim::cinf::Cinf;

fuzz_target!(|data: &[u8]| {
    if let Ok(c) = Cinf::parse(data) {
        assert_eq!(c.write(), data);
        let _ = c.validate();
        let _ = c.to_json();
    }
});
