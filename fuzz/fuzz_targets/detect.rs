#![no_main]
//! Any bytes: telling the format and game of a file (with and without hints, for every format)
//! must not panic, and the format it names must be one the bytes read as, or the ANIM default.
use libfuzzer_sys::fuzz_target;
use retro_anim::detect::{detect, detect_format, detect_game, Format, Hints};
use retro_anim::file::AnyFile;

fuzz_target!(|data: &[u8]| {
    let found = detect(data, &Hints::default());
    let by_content = detect_format(data);
    if let Some(f) = by_content {
        assert_eq!(found.format, f);
    } else {
        assert_eq!(found.format, Format::Anim);
    }
    for format in Format::ALL {
        let game = detect_game(data, format);
        let hinted = detect(
            data,
            &Hints {
                format: Some(format),
                ..Hints::default()
            },
        );
        assert_eq!(hinted.format, format);
        assert_eq!(hinted.game, game);
        let _ = AnyFile::parse(data, format, game);
    }
    let _ = detect(
        data,
        &Hints {
            extension: Some("pak"),
            ..Hints::default()
        },
    );
});
