//! Inputs that once broke `import-gltf` (tests/regressions/, copied unchanged from the shared
//! regression set, and what fuzzing found since): each gives a clean error naming the field, or
//! a result; none panics.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::cinf::Cinf;
use retro_anim::Game;
use retro_anim_gltf::import::{animation_names, import, ImportError, ImportOptions, Pick};
use std::path::Path;

fn file(dir: &str, name: &str) -> Vec<u8> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir).join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn regression(name: &str) -> Vec<u8> {
    file("tests/regressions", name)
}

/// The skeleton the fuzzer used, and one with a bone named `arm` (so a joint matches and the
/// animation is read).
fn skeletons() -> [Cinf; 2] {
    ["v2_mf_smooth.cinf", "v2_spec_example.cinf"]
        .map(|n| Cinf::parse(&file("../../samples", n), Game::Mp1).unwrap())
}

fn no_files(uri: &str) -> Result<Vec<u8>, String> {
    Err(format!("{uri}: no files here"))
}

fn import_all(
    bytes: &[u8],
    cinf: &Cinf,
) -> Result<Vec<retro_anim_gltf::import::ImportedAnimation>, ImportError> {
    import(
        bytes,
        &no_files,
        cinf,
        &ImportOptions {
            pick: Pick::All,
            ..ImportOptions::default()
        },
    )
}

#[test]
fn an_unknown_target_path_is_a_malformed_file() {
    let bytes = regression("gltf_unknown_target_path.gltf");
    let [smooth, named] = skeletons();
    // No joint matches the fuzzer's skeleton; the path is checked all the same.
    for cinf in [&smooth, &named] {
        let e = import_all(&bytes, cinf).unwrap_err();
        assert_eq!(
            e,
            ImportError::Malformed {
                field: "animations[0].channels[0].target.path".into(),
                message: "\"rotatoin\" is not one of glTF's paths (translation, rotation, scale, weights)".into(),
            }
        );
    }
    assert!(animation_names(&bytes).is_err());
}

#[test]
fn a_primitive_naming_a_missing_accessor_is_a_malformed_file() {
    let bytes = regression("gltf_primitive_missing_accessor.glb");
    for cinf in &skeletons() {
        let e = import_all(&bytes, cinf).unwrap_err();
        assert_eq!(
            e.to_string(),
            "malformed glTF file: meshes[0].primitives[0].attributes.POSITION: accessor 1 does not exist (the file has 0)"
        );
    }
}

#[test]
fn the_slow_encode_input_imports() {
    // The time goes into the encoder afterwards (its own tests); the import is bounded by the
    // frame limit of an ANIM: 312 s at the file's 30 fps.
    let bytes = regression("gltf_slow_encode_180_keys.glb");
    let [smooth, _] = skeletons();
    let got = import_all(&bytes, &smooth).unwrap();
    assert_eq!(got.len(), 1);
    let a = &got[0].animation;
    assert_eq!(
        a.frames.len(),
        a.frames.last().map_or(0, |&f| f as usize + 1)
    );
    assert!(a.frames.len() <= 65535);
    for c in &a.channels {
        for q in &c.rotations {
            let n: f32 = q.iter().map(|x| x * x).sum();
            assert!(
                (n - 1.0).abs() < 1e-5,
                "unit keys from unnormalised ones: {q:?}"
            );
        }
    }
}

/// The unknown-path file with its path corrected: a good file whose joint `arm` drives the
/// bone of that name; each case below breaks one thing the glTF crate takes for granted.
fn good() -> serde_json::Value {
    let mut v: serde_json::Value =
        serde_json::from_slice(&regression("gltf_unknown_target_path.gltf")).unwrap();
    v["animations"][0]["channels"][0]["target"]["path"] = "rotation".into();
    v
}

fn glb(json: &[u8], length: Option<u32>, version: u32) -> Vec<u8> {
    let mut out = b"glTF".to_vec();
    out.extend(version.to_le_bytes());
    let total = 12 + 8 + json.len();
    out.extend(length.unwrap_or(total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    out
}

/// One way of breaking [`good`].
type Breaker = Box<dyn Fn(&mut serde_json::Value)>;

#[test]
fn what_the_gltf_crate_would_unwrap_is_checked_first() {
    let [_, named] = skeletons();
    let ok = import_all(&good().to_string().into_bytes(), &named).unwrap();
    assert!(ok[0].animation.channel(4).is_some(), "arm drives bone 4");
    let cases: Vec<(&str, Breaker)> = vec![
        (
            "animations[0].channels[0].target.node",
            Box::new(|v| v["animations"][0]["channels"][0]["target"]["node"] = 9.into()),
        ),
        (
            "accessors[1]",
            Box::new(|v| v["accessors"][1]["componentType"] = 5125.into()), // u32 rotations
        ),
        (
            "accessors[1]",
            Box::new(|v| v["accessors"][1]["type"] = "VEC3".into()),
        ),
        (
            "accessors[0].count",
            Box::new(|v| v["accessors"][0]["count"] = 0.into()),
        ),
        (
            "accessors[1]",
            Box::new(|v| v["accessors"][1]["count"] = 3.into()), // past its view
        ),
        (
            "accessors[1]",
            Box::new(|v| v["accessors"][1]["byteOffset"] = u64::MAX.into()),
        ),
        (
            "bufferViews[1].byteStride",
            Box::new(|v| v["bufferViews"][1]["byteStride"] = 4.into()),
        ),
        (
            "bufferViews[1]",
            Box::new(|v| v["bufferViews"][1]["byteLength"] = 1000.into()), // past the buffer
        ),
        (
            "bufferViews[1]",
            Box::new(|v| v["bufferViews"][1]["byteOffset"] = u64::MAX.into()),
        ),
        (
            "accessors[1].count",
            Box::new(|v| {
                // Sparse without a base view: a billion zeros from 40 bytes.
                let a = &mut v["accessors"][1];
                a.as_object_mut().unwrap().remove("bufferView");
                a["count"] = 1_000_000_000u64.into();
                a["sparse"] = serde_json::json!({
                    "count": 1,
                    "indices": {"bufferView": 0, "componentType": 5125},
                    "values": {"bufferView": 1},
                });
            }),
        ),
        (
            "accessors[1].sparse.count",
            Box::new(|v| {
                v["accessors"][1]["sparse"] = serde_json::json!({
                    "count": 3,
                    "indices": {"bufferView": 0, "componentType": 5125},
                    "values": {"bufferView": 1},
                });
            }),
        ),
    ];
    for (field, break_it) in &cases {
        let mut v = good();
        break_it(&mut v);
        let bytes = v.to_string().into_bytes();
        match import_all(&bytes, &named) {
            Err(ImportError::Malformed { field: f, message }) => {
                assert_eq!(f, *field, "{message}");
            }
            other => panic!("{field}: {other:?}"),
        }
    }
}

#[test]
fn glb_headers_the_gltf_crate_would_subtract_from_are_checked() {
    let [_, named] = skeletons();
    let json = good().to_string().into_bytes();
    assert!(import_all(&glb(&json, None, 2), &named).is_ok());
    for (bytes, field) in [
        (glb(&json, Some(4), 2), "GLB header, byte 8"),
        (glb(&json, Some(u32::MAX), 2), "GLB header, byte 8"),
        (glb(&json, None, 1), "GLB header, byte 4"),
        (b"glTF\x02\0\0\0\x08".to_vec(), "GLB header"),
    ] {
        match import_all(&bytes, &named) {
            Err(ImportError::Malformed { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
        assert!(animation_names(&bytes).is_err());
    }
}

#[test]
fn a_parent_loop_among_the_nodes_gives_a_result() {
    // Validation lets nodes be each other's children; walking up must still end.
    let [_, named] = skeletons();
    let mut v = good();
    v["nodes"][1]["children"] = serde_json::json!([0]);
    v["nodes"][1]["rotation"] = serde_json::json!([0.0, 0.0, 0.6, 0.8]);
    let got = import_all(&v.to_string().into_bytes(), &named).unwrap();
    assert!(got[0].animation.channel(4).is_some());
}
