#![no_main]
//! Any bytes: EVNT parse must not panic, and a successful parse must rewrite exactly.
use libfuzzer_sys::fuzz_target;
use retro_anim::evnt::Evnt;

fuzz_target!(|data: &[u8]| {
    if let Ok(e) = Evnt::parse(data) {
        assert_eq!(e.write(), data);
        let _ = e.to_json();
    }
});
