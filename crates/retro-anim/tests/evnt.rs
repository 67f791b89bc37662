#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! EVNT event files (MP1 only; MP2 keeps its events in the ANCS, see `ancs.rs`), built here:
//! byte-exact round trips, the JSON form, version 1 without sounds, truncations, absurd counts,
//! errors and fuzzed inputs.

use proptest::prelude::*;
use retro_anim::evnt::{BoolPoi, Evnt, Int32Poi, ParticlePoi, PoiBase, SoundPoi};
use retro_anim::{CharAnimTime, Error};

fn base(name: &[u8], poi_type: u16, seconds: f32, index: u32) -> PoiBase {
    PoiBase {
        unknown: 1,
        name: name.to_vec(),
        poi_type,
        time: CharAnimTime::from_seconds(seconds),
        index,
        unique: (index % 2) as u8,
        weight: 0.75,
        character_index: if index == 0 { -1 } else { index as i32 },
        flags: 0x8000_0000 | index,
    }
}

fn built_evnts() -> Vec<Evnt> {
    let full = |version: u32| Evnt {
        version,
        bool_pois: vec![
            BoolPoi {
                base: base(b"Loop", 0, 0.0, 0),
                value: 1,
            },
            BoolPoi {
                base: base(b"", 1, 1.25, 1),
                value: 0,
            },
        ],
        int32_pois: vec![Int32Poi {
            base: base(b"Fire", 6, 0.5, 2),
            value: 34,
            locator: b"R_hand_LCTR".to_vec(),
        }],
        particle_pois: vec![
            ParticlePoi {
                base: base(b"Dust", 5, 0.3, 3),
                duration: 12,
                fourcc: *b"PART",
                id: 0x1234_5678,
                locator: b"L_foot".to_vec(),
                scale: 1.5,
                parent_mode: 2,
            },
            ParticlePoi {
                base: base(b"", 5, 0.9, 4),
                duration: 0,
                fourcc: *b"ELSC",
                id: 0xFFFF_FFFF,
                locator: Vec::new(),
                scale: -0.0,
                parent_mode: 0,
            },
        ],
        sound_pois: if version >= 2 {
            vec![SoundPoi {
                base: base(b"Step", 8, 0.6, 5),
                sound_id: 0xFFFF,
                falloff: 0.25,
                max_distance: 80.0,
            }]
        } else {
            Vec::new()
        },
        trailing: Vec::new(),
    };
    let mut padded = full(2);
    padded.trailing = vec![0xFF; 11];
    vec![
        Evnt {
            version: 1,
            ..Evnt::default()
        },
        Evnt::default(),
        full(1),
        full(2),
        padded,
    ]
}

#[test]
fn built_evnts_round_trip() {
    for e in built_evnts() {
        let bytes = e.write();
        let back = Evnt::parse(&bytes).unwrap_or_else(|err| panic!("v{}: {err}", e.version));
        assert_eq!(back, e);
        assert_eq!(back.write(), bytes);
        let json: serde_json::Value = serde_json::from_str(&e.to_json()).expect("valid json");
        assert_eq!(json["version"], e.version);
        assert_eq!(json.get("sound_pois").is_some(), e.version >= 2);
    }
}

#[test]
fn version_1_with_sounds_writes_no_sound_section() {
    let mut e = built_evnts().swap_remove(2);
    assert_eq!(e.version, 1);
    let without = e.write();
    e.sound_pois.push(SoundPoi::default());
    assert_eq!(e.write(), without);
}

#[test]
fn every_truncation_gives_an_error() {
    for e in built_evnts().into_iter().filter(|e| e.trailing.is_empty()) {
        let bytes = e.write();
        for n in 0..bytes.len() {
            assert!(
                Evnt::parse(&bytes[..n]).is_err(),
                "EVNT v{} length {n}",
                e.version
            );
        }
    }
}

#[test]
fn absurd_counts_fail_before_allocating() {
    // EVNT: each section count in turn (the file with every kind has no empty section).
    let e = built_evnts().swap_remove(3);
    let bytes = e.write();
    let mut offsets = vec![4];
    let mut probe = e.clone();
    // Emptying the later sections one by one shows where each count word sits.
    probe.sound_pois.clear();
    probe.particle_pois.clear();
    probe.int32_pois.clear();
    let int_count = probe.write().len() - 12;
    probe = e.clone();
    probe.sound_pois.clear();
    probe.particle_pois.clear();
    let particle_count = probe.write().len() - 8;
    probe = e.clone();
    probe.sound_pois.clear();
    let sound_count = probe.write().len() - 4;
    offsets.extend([int_count, particle_count, sound_count]);
    for off in offsets {
        let mut bad = bytes.clone();
        let was = u32::from_be_bytes([bad[off], bad[off + 1], bad[off + 2], bad[off + 3]]);
        assert!(
            (1..=2).contains(&was),
            "offset {off} holds {was}, not a count"
        );
        bad[off..off + 4].copy_from_slice(&[0xFF; 4]);
        let r = Evnt::parse(&bad);
        assert!(
            matches!(r, Err(Error::CountTooLarge { offset, count: 0xFFFF_FFFF, .. }) if offset == off),
            "EVNT count at {off}: {r:?}"
        );
    }
}

#[test]
fn errors_name_an_offset() {
    let err = Evnt::parse(&[0, 0, 0, 3]).expect_err("version");
    assert_eq!(
        err,
        Error::UnknownVersion {
            format: "EVNT",
            offset: 0,
            found: 3
        }
    );
}

fn built_evnt_bytes() -> Vec<Vec<u8>> {
    built_evnts().iter().map(Evnt::write).collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn parsers_never_panic_on_random_bytes(data in proptest::collection::vec(any::<u8>(), 0..512)) {
        // Whatever parses must write back unchanged: the layout keeps every byte.
        if let Ok(e) = Evnt::parse(&data) {
            prop_assert_eq!(e.write(), data.clone());
        }
    }

    #[test]
    fn evnt_parse_survives_bit_flips(which in any::<prop::sample::Index>(), bits in proptest::collection::vec(any::<prop::sample::Index>(), 1..4)) {
        let files = built_evnt_bytes();
        let mut data = files[which.index(files.len())].clone();
        for b in &bits {
            let bit = b.index(data.len() * 8);
            data[bit / 8] ^= 1 << (bit % 8);
        }
        if let Ok(e) = Evnt::parse(&data) {
            prop_assert_eq!(e.write(), data.clone());
            let _ = e.to_json();
        }
    }
}

/// The timeline is the JSON form's POI objects, each tagged with its kind, in firing order;
/// the same through the crate's renderer and through serde_json.
#[test]
fn the_timeline_is_the_json_forms_pois_in_time_order() {
    for evnt in built_evnts() {
        let dumped: serde_json::Value = serde_json::from_str(&evnt.to_json()).unwrap();
        let mut want: Vec<serde_json::Value> = Vec::new();
        for (key, kind) in [
            ("bool_pois", "bool"),
            ("int32_pois", "int32"),
            ("particle_pois", "particle"),
            ("sound_pois", "sound"),
        ] {
            for p in dumped[key].as_array().into_iter().flatten() {
                let mut p = p.clone();
                p["kind"] = kind.into();
                want.push(p);
            }
        }
        want.sort_by(|a, b| {
            let t = |v: &serde_json::Value| v["time"]["seconds"].as_f64().unwrap();
            t(a).total_cmp(&t(b))
        });
        let timeline = evnt.timeline();
        assert_eq!(timeline.len(), want.len());
        let rendered: serde_json::Value =
            serde_json::from_str(&retro_anim::json::fragment(&timeline)).unwrap();
        assert_eq!(rendered, serde_json::Value::Array(want.clone()));
        assert_eq!(retro_anim::json::to_value(&timeline), rendered);
    }
}

/// JSON cannot hold a NaN time: `to_value` gives null where `dump` writes `NaN`.
#[test]
fn a_non_finite_time_is_null_in_the_timeline_value() {
    let mut evnt = built_evnts()
        .into_iter()
        .find(|e| e.bool_pois.first().is_some_and(|p| p.base.name == b"Loop"))
        .unwrap();
    evnt.bool_pois[0].base.time.seconds = f32::NAN;
    assert!(evnt.to_json().contains("NaN"));
    let v = retro_anim::json::to_value(&evnt.timeline());
    let nan = v
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == "Loop")
        .unwrap();
    assert!(nan["time"]["seconds"].is_null());
}
