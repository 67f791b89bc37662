#![no_main]
//! Any bytes as the canonical JSON that `retroanim encode` reads (`Animation::from_json`), then
//! encoded for its game as version 2 at the default budget and at a loose one (translations and
//! scales measured per component), and as version 0.
//! Nothing may panic; whatever the encoder writes must parse back as that game, rewrite byte
//! for byte and pass `verify` without errors.
//!
//! Clips whose last key lies past frame 4,096 are read but not encoded: the encoder's work is
//! proportional to the frames the clip asks for (that is the job), and the fuzzer's time is
//! better spent on shapes than on lengths (the benches cover those).
use libfuzzer_sys::fuzz_target;
use retro_anim::encode::{encode_v0, encode_v2, EncodeOptions, Encoded, VectorNorm};
use retro_anim::verify::{verify, Severity};
use retro_anim::{Anim, Animation};

fn check(a: &Animation, e: &Encoded) {
    let anim = Anim::parse(&e.bytes, a.game).expect("the encoder's output parses");
    assert_eq!(anim.write(), e.bytes, "rewrite");
    let errors: Vec<_> = verify(&anim, &e.bytes)
        .into_iter()
        .filter(|f| f.severity == Severity::Error)
        .collect();
    assert!(errors.is_empty(), "{errors:#?}");
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = core::str::from_utf8(data) else {
        return;
    };
    let Ok(a) = Animation::from_json(text) else {
        return;
    };
    let _ = a.to_json(true);
    if a.frames.last().is_some_and(|&f| f > 4096) {
        return;
    }
    let loose = EncodeOptions {
        max_rotation_error_deg: 2.0,
        max_translation_error: 0.05,
        max_scale_error: 0.05,
        // The other measure: per component.
        vector_norm: VectorNorm::Component,
        ..EncodeOptions::default()
    };
    for opts in [EncodeOptions::default(), loose] {
        if let Ok(e) = encode_v2(&a, &opts, None) {
            check(&a, &e);
        }
    }
    if let Ok(e) = encode_v0(&a, None) {
        check(&a, &e);
    }
});
