//! The fuzzing input that kept `import-gltf --all` busy for over a minute in the encoder: three
//! unnormalised keys of 180° rotations about different axes, the last 312 s after the first,
//! resampled to 9,360 frames. Import and encode must finish, with a file within the default
//! budget. The encoder's work is bounded per key (its floor scan included), so this takes
//! seconds.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::cinf::Cinf;
use retro_anim::encode::{encode_v2, floor, EncodeOptions, VectorNorm};
use retro_anim::verify::{verify, Severity};
use retro_anim::Anim;
use retro_anim_gltf::import::{import, ImportOptions, Pick};
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn half_turn_keys_far_apart_encode_or_fail_cleanly() {
    let bytes =
        std::fs::read(root().join("tests-data/regressions/gltf_slow_encode_180_keys.glb")).unwrap();
    let cinf = Cinf::parse(
        &std::fs::read(root().join("samples/v2_mf_smooth.cinf")).unwrap(),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    let no_files = |uri: &str| Err(format!("no external buffers here ({uri})"));
    let imported = import(
        &bytes,
        &no_files,
        &cinf,
        &ImportOptions {
            pick: Pick::All,
            ..ImportOptions::default()
        },
    )
    .unwrap();
    assert!(!imported.is_empty());
    for im in &imported {
        let a = &im.animation;
        assert!(a.frames.len() > 9000, "{} frames", a.frames.len());
        // The default budget, as a user's first `import-gltf` uses it: it encodes (the keys
        // are all at exactly 180°, where the engine's w clamped to 0 reaches them).
        let opts = EncodeOptions::default();
        let e = match encode_v2(a, &opts, Some(&cinf)) {
            Ok(e) => e,
            Err(err) => panic!("{err} (floor {})", floor(a, VectorNorm::Euclidean).unwrap()),
        };
        assert!(e.report.max_rotation_error_deg <= opts.max_rotation_error_deg);
        assert!(e.report.max_translation_error <= opts.max_translation_error);
        let anim = Anim::parse(&e.bytes, retro_anim::Game::Mp1).unwrap();
        assert_eq!(anim.write(), e.bytes);
        let errors: Vec<_> = verify(&anim, &e.bytes)
            .into_iter()
            .filter(|f| f.severity == Severity::Error)
            .collect();
        assert!(errors.is_empty(), "{errors:#?}");
    }
}
