#![no_main]
//! Any bytes given to `retroanim stats` (as a loose file, or named `.pak`): counting must not
//! panic, every ANIM read is counted once (as read or unreadable), and the table and JSON
//! render.
use libfuzzer_sys::fuzz_target;
use retro_anim::detect::{Format, Hints};
use retro_anim::stats::AnimStats;
use std::sync::atomic::{AtomicUsize, Ordering};

fuzz_target!(|data: &[u8]| {
    for extension in [None, Some("pak")] {
        let hints = Hints {
            extension,
            ..Hints::default()
        };
        let mut st = AnimStats::default();
        let calls = AtomicUsize::new(0);
        let out = st.add_file(data, &hints, &|| {
            calls.fetch_add(1, Ordering::Relaxed);
        });
        let (read, unreadable) = st.counts();
        let seen = (read + unreadable) as usize;
        match (out.format, &out.result) {
            (Format::Anim, _) => assert_eq!((seen, calls.into_inner()), (1, 1)),
            (Format::Pak, Ok(failures)) => {
                assert_eq!(seen, calls.into_inner());
                assert_eq!(failures.len(), unreadable as usize);
            }
            (Format::Pak, Err(_)) => assert_eq!(seen, 0),
            (other, _) => panic!("counted as {other:?}"),
        }
        let _ = st.to_text();
        let _ = st.to_json();
    }
});
