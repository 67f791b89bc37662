//! `import` on hand-written glTF files: every sampler kind, missing channels, extra joints,
//! non-uniform key times, long root motion, and bad input.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use base64::Engine as _;
use retro_anim::cinf::{Bone, BoneName, Cinf};
use retro_anim::encode::{encode_v2, EncodeOptions};
use retro_anim::pose::{pose, PoseMode};
use retro_anim::sample::Interpolation;
use retro_anim::verify::{verify, Severity};
use retro_anim::Anim;
use retro_anim_gltf::import::{import, ImportError, ImportOptions, Pick};
use serde_json::{json, Value};

/// Root (3) at the origin, Hip (4) 1 up, Knee (5) 0.5 below the hip, in Retro Z-up axes.
fn skeleton(extra_bone: bool) -> Cinf {
    let mut bones = vec![
        Bone {
            rotations: None,
            id: 3,
            parent_id: 2,
            origin: [0.0, 0.0, 0.0],
            linked_ids: vec![4],
        },
        Bone {
            rotations: None,
            id: 4,
            parent_id: 3,
            origin: [0.0, 0.0, 1.0],
            linked_ids: vec![3, 5],
        },
        Bone {
            rotations: None,
            id: 5,
            parent_id: 4,
            origin: [0.0, 0.0, 0.5],
            linked_ids: vec![4],
        },
    ];
    if extra_bone {
        bones.push(Bone {
            rotations: None,
            id: 6,
            parent_id: 5,
            origin: [0.0, 0.2, 0.5],
            linked_ids: vec![5],
        });
    }
    let names = [(3, "Root"), (4, "Hip"), (5, "Knee"), (6, "Toe")]
        .iter()
        .filter(|(id, _)| bones.iter().any(|b| b.id == *id))
        .map(|(id, n)| BoneName {
            name: n.as_bytes().to_vec(),
            bone_id: *id,
        })
        .collect();
    Cinf {
        game: retro_anim::Game::Mp1,
        build_order: bones.iter().map(|b| b.id).collect(),
        bones,
        names,
        trailing: Vec::new(),
    }
}

/// Builds a glTF JSON document with one buffer (a data URI) from float arrays.
struct Doc {
    bin: Vec<u8>,
    accessors: Vec<Value>,
    views: Vec<Value>,
}

impl Doc {
    fn new() -> Self {
        Doc {
            bin: Vec::new(),
            accessors: Vec::new(),
            views: Vec::new(),
        }
    }

    fn floats(&mut self, v: &[f32], kind: &str) -> usize {
        let offset = self.bin.len();
        for x in v {
            self.bin.extend_from_slice(&x.to_le_bytes());
        }
        let n = match kind {
            "SCALAR" => 1,
            "VEC3" => 3,
            _ => 4,
        };
        self.views
            .push(json!({"buffer": 0, "byteOffset": offset, "byteLength": v.len() * 4}));
        let mut acc = json!({"bufferView": self.views.len() - 1, "componentType": 5126, "count": v.len() / n, "type": kind});
        if kind == "SCALAR" {
            let min = v.iter().copied().fold(f32::INFINITY, f32::min);
            let max = v.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            acc["min"] = json!([min]);
            acc["max"] = json!([max]);
        }
        self.accessors.push(acc);
        self.accessors.len() - 1
    }

    fn finish(self, nodes: Value, skin_joints: Value, animations: Value) -> Vec<u8> {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&self.bin)
        );
        let mut root = json!({
            "asset": {"version": "2.0"},
            "scene": 0,
            "scenes": [{"nodes": [0]}],
            "nodes": nodes,
            "buffers": [{"byteLength": self.bin.len(), "uri": uri}],
            "bufferViews": self.views,
            "accessors": self.accessors,
            "animations": animations,
        });
        if !skin_joints.is_null() {
            root["skins"] = json!([{"joints": skin_joints}]);
        }
        serde_json::to_vec(&root).unwrap()
    }
}

fn no_files(_: &str) -> Result<Vec<u8>, String> {
    Err("no external files in this test".into())
}

/// Quaternion (x, y, z, w) about glTF's X axis.
fn about_x(deg: f32) -> [f32; 4] {
    let h = deg.to_radians() / 2.0;
    [h.sin(), 0.0, 0.0, h.cos()]
}

/// A glTF of the test skeleton (Y up, identity rest rotations), plus an extra joint, with
/// LINEAR rotations on the hip at non-uniform times, STEP translations on the knee and
/// CUBICSPLINE rotations on the knee. The root has no channel.
fn three_samplers() -> Vec<u8> {
    let mut d = Doc::new();
    let t_lin = d.floats(&[0.0, 0.2, 1.0], "SCALAR");
    let q_lin: Vec<f32> = [0.0, 40.0, 80.0].iter().flat_map(|&a| about_x(a)).collect();
    let q_lin = d.floats(&q_lin, "VEC4");
    let t_step = d.floats(&[0.0, 0.5], "SCALAR");
    let v_step = d.floats(&[0.0, -0.5, 0.0, 0.0, -0.7, 0.1], "VEC3");
    let t_cub = d.floats(&[0.0, 1.0], "SCALAR");
    // Triplets (in-tangent, value, out-tangent); zero tangents give a smoothstep blend.
    let mut cub = Vec::new();
    for a in [0.0, 60.0] {
        cub.extend([0.0; 4]);
        cub.extend(about_x(a));
        cub.extend([0.0; 4]);
    }
    let v_cub = d.floats(&cub, "VEC4");
    let nodes = json!([
        {"name": "Root", "children": [1, 3]},
        {"name": "hip", "translation": [0.0, 1.0, 0.0], "children": [2]},
        {"name": "KNEE", "translation": [0.0, -0.5, 0.0]},
        {"name": "Cape", "translation": [0.0, 1.0, 0.3]}
    ]);
    let anims = json!([{
        "name": "Kick",
        "samplers": [
            {"input": t_lin, "output": q_lin, "interpolation": "LINEAR"},
            {"input": t_step, "output": v_step, "interpolation": "STEP"},
            {"input": t_cub, "output": v_cub, "interpolation": "CUBICSPLINE"}
        ],
        "channels": [
            {"sampler": 0, "target": {"node": 1, "path": "rotation"}},
            {"sampler": 1, "target": {"node": 2, "path": "translation"}},
            {"sampler": 2, "target": {"node": 2, "path": "rotation"}}
        ]
    }]);
    d.finish(nodes, json!([0, 1, 2, 3]), anims)
}

fn angle_about_x(q: [f32; 4]) -> f32 {
    // Retro (w, x, y, z); glTF's X is Retro's X.
    2.0 * q[1].atan2(q[0]).to_degrees()
}

#[test]
fn samplers_missing_channels_and_extra_joints() {
    let cinf = skeleton(false);
    let opts = ImportOptions {
        fps: Some(10.0),
        ..Default::default()
    };
    let got = import(&three_samplers(), &no_files, &cinf, &opts).unwrap();
    assert_eq!(got.len(), 1);
    let im = &got[0];
    assert_eq!(im.name, "Kick");
    assert_eq!(im.unmapped_joints, vec!["Cape".to_string()]);
    assert!(im.unmapped_bones.is_empty());
    let a = &im.animation;
    assert_eq!(a.frames, (0..=10).collect::<Vec<_>>());
    // The root has no channel: it keeps its rest pose (the encoder adds still root motion).
    assert!(a.channel(3).is_none());
    // LINEAR at non-uniform times: 0° → 40° over 0.2 s, then 40° → 80° over 0.8 s.
    let hip = a.channel(4).unwrap();
    for (f, want) in [(0, 0.0), (1, 20.0), (2, 40.0), (6, 60.0), (10, 80.0)] {
        let got = angle_about_x(hip.rotations[f]);
        assert!((got - want).abs() < 1e-3, "frame {f}: {got} vs {want}");
    }
    assert!(
        hip.translations.is_none(),
        "no translation channel, rest offset kept"
    );
    // STEP translations: glTF (0, −0.5, 0) → Retro (0, 0, −0.5); (0, −0.7, 0.1) → (0, −0.1, −0.7).
    let knee = a.channel(5).unwrap();
    let t = knee.translations.as_ref().unwrap();
    assert_eq!(t[4], [0.0, 0.0, -0.5]);
    assert_eq!(t[5], [0.0, -0.1, -0.7]);
    assert_eq!(t[9], [0.0, -0.1, -0.7]);
    // CUBICSPLINE with zero tangents: smoothstep from 0° to 60°.
    for f in [0usize, 3, 5, 8, 10] {
        let s = f as f32 / 10.0;
        let h = s * s * (3.0 - 2.0 * s);
        // Hermite on the quaternion components, then normalised.
        let (a0, a1) = (0.0f32, 30.0f32.to_radians());
        let (w, x) = (
            (1.0 - h) * a0.cos() + h * a1.cos(),
            (1.0 - h) * a0.sin() + h * a1.sin(),
        );
        let want = 2.0 * x.atan2(w).to_degrees();
        let got = angle_about_x(knee.rotations[f]);
        assert!((got - want).abs() < 1e-3, "frame {f}: {got} vs {want}");
    }
    // And it encodes into a game-safe file.
    let e = encode_v2(a, &EncodeOptions::default(), Some(&cinf)).unwrap();
    let findings = verify(&e.anim, &e.bytes);
    assert!(
        findings.iter().all(|f| f.severity != Severity::Error),
        "{findings:#?}"
    );
}

#[test]
fn joints_with_their_own_rest_pose_are_converted_in_model_space() {
    // A Blender-like file: an "Armature" node above the joints, joints with rest rotations,
    // and a skeleton bone (Toe) no joint drives.
    let cinf = skeleton(true);
    let mut d = Doc::new();
    let times = d.floats(&[0.0, 1.0], "SCALAR");
    // The hip's rest rotation is 90° about glTF Y; the animation turns it a further 30° about
    // its local X.
    let rest = [
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
    ];
    let mul = |a: [f32; 4], b: [f32; 4]| -> [f32; 4] {
        let (ax, ay, az, aw) = (a[0], a[1], a[2], a[3]);
        let (bx, by, bz, bw) = (b[0], b[1], b[2], b[3]);
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    };
    let keys: Vec<f32> = [0.0, 30.0]
        .iter()
        .flat_map(|&a| mul(rest, about_x(a)))
        .collect();
    let q = d.floats(&keys, "VEC4");
    // The knee's translation is expressed in the hip's rotated frame: rotating the rest
    // (0, −0.5, 0) by −90° about Y leaves it (0, −0.5, 0).
    let nodes = json!([
        {"name": "Armature", "children": [1]},
        {"name": "Root", "children": [2]},
        {"name": "Hip", "translation": [0.0, 1.0, 0.0], "rotation": rest, "children": [3]},
        {"name": "Knee", "translation": [0.0, -0.5, 0.0]}
    ]);
    let anims = json!([{"name": "Bend", "samplers": [{"input": times, "output": q}],
                        "channels": [{"sampler": 0, "target": {"node": 2, "path": "rotation"}}]}]);
    let bytes = d.finish(nodes, json!([1, 2, 3]), anims);
    let opts = ImportOptions {
        fps: Some(4.0),
        ..Default::default()
    };
    let im = &import(
        &bytes,
        &no_files,
        &cinf,
        &ImportOptions {
            pick: Pick::Named("Bend".into()),
            ..opts.clone()
        },
    )
    .unwrap()[0];
    assert_eq!(im.unmapped_bones, vec![(6, "Toe".to_string())]);
    assert!(
        im.notes.iter().any(|n| n.contains("relative to it")),
        "{:?}",
        im.notes
    );
    // The hip's rotation relative to its rest, in model space: 30° about the axis its local X
    // points along at rest. Rest 90° about glTF Y sends local X to glTF −Z = Retro +Y.
    let a = &im.animation;
    let hip = a.channel(4).unwrap().rotations[4];
    let half = 15f32.to_radians();
    let want = [half.cos(), 0.0, half.sin(), 0.0];
    for j in 0..4 {
        assert!((hip[j] - want[j]).abs() < 1e-5, "{hip:?} vs {want:?}");
    }
    // Posing the result puts the knee where the glTF puts it: the hip at (0, 0, 1), the knee
    // 0.5 below it, rotated 30° about Retro +Y: (−0.5 sin 30°, 0, 1 − 0.5 cos 30°).
    let posed = pose(a, &cinf, 1.0, PoseMode::Engine, Interpolation::Engine);
    let knee = posed.iter().find(|b| b.id == 5).unwrap().model_translation;
    let want = [
        -0.5 * 30f32.to_radians().sin(),
        0.0,
        1.0 - 0.5 * 30f32.to_radians().cos(),
    ];
    for j in 0..3 {
        assert!((knee[j] - want[j]).abs() < 1e-5, "{knee:?} vs {want:?}");
    }
    // The bone no joint drives follows its parent at its rest offset.
    let toe = posed.iter().find(|b| b.id == 6).unwrap();
    assert!(toe.translation.is_none());
}

#[test]
fn long_root_motion_fits_sixteen_bits() {
    // The root walks 120 units in 10 s: with the baseline's multiplier this wraps on the
    // console; the encoder picks one from the absolute range.
    let cinf = skeleton(false);
    let mut d = Doc::new();
    let times = d.floats(&[0.0, 10.0], "SCALAR");
    let walk = d.floats(&[0.0, 0.0, 0.0, 0.0, 0.0, -120.0], "VEC3");
    let nodes = json!([
        {"name": "Root", "children": [1]},
        {"name": "Hip", "translation": [0.0, 1.0, 0.0], "children": [2]},
        {"name": "Knee", "translation": [0.0, -0.5, 0.0]}
    ]);
    let anims = json!([{"name": "Walk", "samplers": [{"input": times, "output": walk}],
                        "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}]}]);
    let bytes = d.finish(nodes, json!([0, 1, 2]), anims);
    let im = &import(&bytes, &no_files, &cinf, &ImportOptions::default()).unwrap()[0];
    let root = im.animation.channel(3).unwrap();
    // glTF −Z is Retro +Y.
    assert_eq!(
        root.translations.as_ref().unwrap().last().copied(),
        Some([0.0, 120.0, 0.0])
    );
    assert_eq!(im.animation.frames.len(), 301);
    let opts = EncodeOptions {
        max_translation_error: 0.01,
        ..Default::default()
    };
    let e = encode_v2(&im.animation, &opts, Some(&cinf)).unwrap();
    assert!(e.report.max_translation_error <= 0.01);
    let parsed = Anim::parse(&e.bytes, retro_anim::Game::Mp1).unwrap();
    let findings = verify(&parsed, &e.bytes);
    assert!(
        findings
            .iter()
            .all(|f| f.rule != "s16-range" && f.severity != Severity::Error),
        "{findings:#?}"
    );
}

#[test]
fn bad_input_gives_clear_errors() {
    let cinf = skeleton(false);
    let opts = ImportOptions::default();
    // Not glTF at all.
    assert!(matches!(
        import(b"hello", &no_files, &cinf, &opts),
        Err(ImportError::Gltf(_))
    ));
    // A game file given by mistake is named for what it is.
    let anim = test_support::vector_bytes("vectors", "v2_spec_example.anim");
    let e = import(&anim, &no_files, &cinf, &opts).unwrap_err();
    assert_eq!(e, ImportError::GameFile(retro_anim::detect::Format::Anim));
    assert_eq!(e.to_string(), "this is an ANIM animation, not a glTF file");
    // No animation.
    let d = Doc::new();
    let none = d.finish(json!([{"name": "Root"}]), Value::Null, json!([]));
    let e = import(&none, &no_files, &cinf, &opts).unwrap_err();
    assert!(matches!(e, ImportError::NoAnimation(_)), "{e}");
    // No joint matches.
    let mut d = Doc::new();
    let t = d.floats(&[0.0, 1.0], "SCALAR");
    let q = d.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], "VEC4");
    let strangers = d.finish(
        json!([{"name": "Tail"}, {"name": "Wing"}]),
        json!([0, 1]),
        json!([{"samplers": [{"input": t, "output": q}], "channels": [{"sampler": 0, "target": {"node": 0, "path": "rotation"}}]}]),
    );
    let e = import(&strangers, &no_files, &cinf, &opts).unwrap_err();
    assert!(matches!(e, ImportError::NoMatchingJoints(_)), "{e}");
    assert!(
        e.to_string().contains("Tail") && e.to_string().contains("--map"),
        "{e}"
    );
    // ... unless renamed.
    let renamed = ImportOptions {
        map: [("tail".to_string(), "Hip".to_string())]
            .into_iter()
            .collect(),
        ..Default::default()
    };
    assert!(import(&strangers, &no_files, &cinf, &renamed).is_ok());
    // A frame rate the encoder cannot use.
    for fps in [0.0, -30.0, f64::NAN, 5000.0] {
        let o = ImportOptions {
            fps: Some(fps),
            ..renamed.clone()
        };
        let e = import(&strangers, &no_files, &cinf, &o).unwrap_err();
        assert!(matches!(e, ImportError::Invalid(_)), "{e}");
        assert!(e.to_string().contains("above 0 and at most 1000"), "{e}");
    }
    // NaN keys.
    let mut d = Doc::new();
    let t = d.floats(&[0.0, 1.0], "SCALAR");
    let q = d.floats(&[0.0, 0.0, 0.0, 1.0, f32::NAN, 0.0, 0.0, 1.0], "VEC4");
    let nan = d.finish(
        json!([{"name": "Root", "children": [1]}, {"name": "Hip", "translation": [0.0, 1.0, 0.0]}]),
        json!([0, 1]),
        json!([{"name": "Bad", "samplers": [{"input": t, "output": q}], "channels": [{"sampler": 0, "target": {"node": 1, "path": "rotation"}}]}]),
    );
    let e = import(&nan, &no_files, &cinf, &opts).unwrap_err();
    assert!(matches!(e, ImportError::BadKeys(_)), "{e}");
    assert!(e.to_string().contains("NaN"), "{e}");
    // Several animations need a choice.
    let two = {
        let mut d = Doc::new();
        let t = d.floats(&[0.0, 1.0], "SCALAR");
        let q = d.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0], "VEC4");
        let ch = json!([{"sampler": 0, "target": {"node": 0, "path": "rotation"}}]);
        let s = json!([{"input": t, "output": q}]);
        d.finish(json!([{"name": "Root"}]), json!([0]), json!([{"name": "A", "samplers": s, "channels": ch}, {"name": "B", "samplers": s, "channels": ch}]))
    };
    let e = import(&two, &no_files, &cinf, &opts).unwrap_err();
    assert!(e.to_string().contains("--animation"), "{e}");
    assert_eq!(
        import(
            &two,
            &no_files,
            &cinf,
            &ImportOptions {
                pick: Pick::All,
                ..opts.clone()
            }
        )
        .unwrap()
        .len(),
        2
    );
    assert_eq!(
        import(
            &two,
            &no_files,
            &cinf,
            &ImportOptions {
                pick: Pick::Named("B".into()),
                ..opts.clone()
            }
        )
        .unwrap()[0]
            .name,
        "B"
    );
    let e = import(
        &two,
        &no_files,
        &cinf,
        &ImportOptions {
            pick: Pick::Named("C".into()),
            ..opts.clone()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("A, B"), "{e}");
}

/// The test skeleton's glTF nodes (Y up, identity rest rotations), joints 0..3.
fn plain_nodes() -> Value {
    json!([
        {"name": "Root", "children": [1]},
        {"name": "Hip", "translation": [0.0, 1.0, 0.0], "children": [2]},
        {"name": "Knee", "translation": [0.0, -0.5, 0.0]}
    ])
}

fn model_position(a: &retro_anim::Animation, cinf: &Cinf, t: f32, id: u32) -> [f32; 3] {
    pose(a, cinf, t, PoseMode::Engine, Interpolation::Engine)
        .iter()
        .find(|b| b.id == id)
        .unwrap()
        .model_translation
}

#[test]
fn scale_keys_move_the_joints_below_and_unit_ones_are_silent() {
    // Blender writes a scale channel for every bone. Unit scales change nothing: no note, and
    // the file still follows the engine's convention (read directly).
    let cinf = skeleton(false);
    let mut d = Doc::new();
    let t = d.floats(&[0.0, 1.0], "SCALAR");
    let q: Vec<f32> = [0.0, 30.0].iter().flat_map(|&a| about_x(a)).collect();
    let q = d.floats(&q, "VEC4");
    let unit = d.floats(&[1.0; 6], "VEC3");
    let grow = d.floats(&[1.0, 1.0, 1.0, 2.0, 2.0, 2.0], "VEC3");
    let samplers = json!([{"input": t, "output": q}, {"input": t, "output": unit}, {"input": t, "output": grow}]);
    let unit_file = d.finish(
        plain_nodes(),
        json!([0, 1, 2]),
        json!([{"name": "Unit", "samplers": samplers, "channels": [
            {"sampler": 0, "target": {"node": 1, "path": "rotation"}},
            {"sampler": 1, "target": {"node": 1, "path": "scale"}},
            {"sampler": 1, "target": {"node": 2, "path": "scale"}}
        ]}]),
    );
    let opts = ImportOptions {
        fps: Some(2.0),
        ..Default::default()
    };
    let im = &import(&unit_file, &no_files, &cinf, &opts).unwrap()[0];
    assert!(
        im.notes.iter().all(|n| !n.contains("scale")),
        "{:?}",
        im.notes
    );
    assert!(
        im.notes.iter().any(|n| n.contains("read directly")),
        "{:?}",
        im.notes
    );

    // The hip grows to twice its size over a second: MP1 cannot scale the bone, but the knee
    // must still go where the glTF puts it, 2 × 0.5 below the hip at t = 1.
    let mut d = Doc::new();
    let t = d.floats(&[0.0, 1.0], "SCALAR");
    let grow = d.floats(&[1.0, 1.0, 1.0, 2.0, 2.0, 2.0], "VEC3");
    let grow_file = d.finish(
        plain_nodes(),
        json!([0, 1, 2]),
        json!([{"name": "Grow", "samplers": [{"input": t, "output": grow}], "channels": [
            {"sampler": 0, "target": {"node": 1, "path": "scale"}}
        ]}]),
    );
    let im = &import(&grow_file, &no_files, &cinf, &opts).unwrap()[0];
    assert!(
        im.notes
            .iter()
            .any(|n| n.contains("\"Hip\"") && n.contains("scale keys dropped")),
        "{:?}",
        im.notes
    );
    for (t, want_z) in [(0.0, 0.5), (0.5, 0.25), (1.0, 0.0)] {
        let knee = model_position(&im.animation, &cinf, t, 5);
        let want = [0.0, 0.0, want_z];
        for j in 0..3 {
            assert!(
                (knee[j] - want[j]).abs() < 1e-6,
                "t={t}: {knee:?} vs {want:?}"
            );
        }
    }

    // A scale of zero collapses the knee onto the hip and leaves the rotations defined.
    let mut d = Doc::new();
    let t = d.floats(&[0.0, 1.0], "SCALAR");
    let vanish = d.floats(&[1.0, 1.0, 1.0, 0.0, 0.0, 0.0], "VEC3");
    let vanish_file = d.finish(
        plain_nodes(),
        json!([0, 1, 2]),
        json!([{"name": "Vanish", "samplers": [{"input": t, "output": vanish}], "channels": [
            {"sampler": 0, "target": {"node": 1, "path": "scale"}}
        ]}]),
    );
    let im = &import(&vanish_file, &no_files, &cinf, &opts).unwrap()[0];
    let a = &im.animation;
    assert!(a
        .channels
        .iter()
        .all(|c| c.rotations.iter().flatten().all(|v| v.is_finite())));
    let knee = model_position(a, &cinf, 1.0, 5);
    assert!(
        knee.iter()
            .zip([0.0, 0.0, 1.0])
            .all(|(g, w)| (g - w).abs() < 1e-6),
        "{knee:?}"
    );
}

/// Rotation angle about X in degrees, in (−180, 180], of a Retro quaternion (either sign).
fn signed_angle_about_x(q: [f32; 4]) -> f32 {
    let q = if q[0] < 0.0 { q.map(|v| -v) } else { q };
    2.0 * q[1].atan2(q[0]).to_degrees()
}

#[test]
fn keys_in_opposite_hemispheres_do_not_spin_between_frames() {
    // q and −q are the same rotation and glTF's LINEAR blends them the short way; the engine's
    // slerp does not flip, so the imported keys must already lie in one hemisphere.
    let cinf = skeleton(false);
    let mut d = Doc::new();
    let t = d.floats(&[0.0, 1.0, 2.0, 3.0], "SCALAR");
    let q: Vec<f32> = [10.0f32, 20.0, 30.0, 40.0]
        .iter()
        .enumerate()
        .flat_map(|(i, &a)| {
            let q = about_x(a);
            if i % 2 == 1 {
                q.map(|v| -v)
            } else {
                q
            }
        })
        .collect();
    let q = d.floats(&q, "VEC4");
    let file = d.finish(
        plain_nodes(),
        json!([0, 1, 2]),
        json!([{"name": "Flip", "samplers": [{"input": t, "output": q}], "channels": [
            {"sampler": 0, "target": {"node": 1, "path": "rotation"}}
        ]}]),
    );
    let opts = ImportOptions {
        fps: Some(1.0),
        ..Default::default()
    };
    let a = &import(&file, &no_files, &cinf, &opts).unwrap()[0].animation;
    let hip = a.channel(4).unwrap();
    for w in hip.rotations.windows(2) {
        let dot: f32 = (0..4).map(|k| w[0][k] * w[1][k]).sum();
        assert!(dot > 0.0, "{:?}", hip.rotations);
    }
    // Half way between the keys the hip is half way between their angles.
    for (t, want) in [(0.5, 15.0), (1.5, 25.0), (2.5, 35.0)] {
        let b = pose(a, &cinf, t, PoseMode::Engine, Interpolation::Engine);
        let got = signed_angle_about_x(b.iter().find(|b| b.id == 4).unwrap().model_rotation);
        assert!((got - want).abs() < 1e-3, "t={t}: {got}° vs {want}°");
    }
}

#[test]
fn names_blender_cut_short_still_match() {
    // Blender keeps 63 bytes of a bone name (cut at a UTF-8 boundary) and exports that.
    let long_hip = format!("Hip_{}", "é".repeat(40)); // 84 bytes
    let cut = format!("Hip_{}", "é".repeat(29)); // 62 bytes: byte 63 is inside an é
    let mut cinf = skeleton(false);
    for n in &mut cinf.names {
        if n.bone_id == 4 {
            n.name = long_hip.as_bytes().to_vec();
        }
    }
    let nodes = |hip: &str| {
        json!([
            {"name": "Root", "children": [1]},
            {"name": hip, "translation": [0.0, 1.0, 0.0], "children": [2]},
            {"name": "Knee", "translation": [0.0, -0.5, 0.0]}
        ])
    };
    let file = |hip: &str| {
        let mut d = Doc::new();
        let t = d.floats(&[0.0, 1.0], "SCALAR");
        let q: Vec<f32> = [0.0, 30.0].iter().flat_map(|&a| about_x(a)).collect();
        let q = d.floats(&q, "VEC4");
        d.finish(
            nodes(hip),
            json!([0, 1, 2]),
            json!([{"name": "Bend", "samplers": [{"input": t, "output": q}], "channels": [
                {"sampler": 0, "target": {"node": 1, "path": "rotation"}}
            ]}]),
        )
    };
    let opts = ImportOptions::default();
    let im = &import(&file(&cut), &no_files, &cinf, &opts).unwrap()[0];
    assert!(im.unmapped_joints.is_empty(), "{:?}", im.unmapped_joints);
    assert!(im.unmapped_bones.is_empty(), "{:?}", im.unmapped_bones);
    let hip = im.animation.channel(4).unwrap();
    assert!((angle_about_x(*hip.rotations.last().unwrap()) - 30.0).abs() < 1e-3);

    // Two bones whose names share those 63 bytes: the cut name could be either, so it is
    // left unmatched rather than guessed.
    for n in &mut cinf.names {
        if n.bone_id == 5 {
            n.name = format!("{long_hip}_knee").into_bytes();
        }
    }
    let im = &import(&file(&cut), &no_files, &cinf, &opts).unwrap()[0];
    assert!(
        im.unmapped_joints.contains(&cut),
        "{:?}",
        im.unmapped_joints
    );
    assert!(
        im.unmapped_bones.iter().any(|(id, _)| *id == 4),
        "{:?}",
        im.unmapped_bones
    );
}

#[test]
fn an_animation_name_used_twice_imports_once() {
    // glTF names need not be unique; asking for one by name gives one animation (the first),
    // not several that would all be written to the same output.
    let cinf = skeleton(false);
    let mut d = Doc::new();
    let t = d.floats(&[0.0, 1.0], "SCALAR");
    let q1: Vec<f32> = [0.0, 10.0].iter().flat_map(|&a| about_x(a)).collect();
    let q2: Vec<f32> = [0.0, 50.0].iter().flat_map(|&a| about_x(a)).collect();
    let (q1, q2) = (d.floats(&q1, "VEC4"), d.floats(&q2, "VEC4"));
    let ch = json!([{"sampler": 0, "target": {"node": 1, "path": "rotation"}}]);
    let file = d.finish(
        plain_nodes(),
        json!([0, 1, 2]),
        json!([
            {"name": "Wave", "samplers": [{"input": t, "output": q1}], "channels": ch},
            {"name": "Wave", "samplers": [{"input": t, "output": q2}], "channels": ch}
        ]),
    );
    let got = import(
        &file,
        &no_files,
        &cinf,
        &ImportOptions {
            pick: Pick::Named("Wave".into()),
            ..ImportOptions::default()
        },
    )
    .unwrap();
    assert_eq!(got.len(), 1);
    let hip = got[0].animation.channel(4).unwrap();
    assert!((angle_about_x(*hip.rotations.last().unwrap()) - 10.0).abs() < 1e-3);
    // --all still gives both.
    let all = import(
        &file,
        &no_files,
        &cinf,
        &ImportOptions {
            pick: Pick::All,
            ..ImportOptions::default()
        },
    )
    .unwrap();
    assert_eq!(all.len(), 2);
}

#[test]
fn a_late_first_key_is_noted() {
    // Blender's actions start at frame 1 unless told otherwise: the first key at 1/30 s.
    let cinf = skeleton(false);
    let mut d = Doc::new();
    let t = d.floats(&[1.0 / 30.0, 1.0], "SCALAR");
    let q: Vec<f32> = [0.0, 30.0].iter().flat_map(|&a| about_x(a)).collect();
    let q = d.floats(&q, "VEC4");
    let file = d.finish(
        plain_nodes(),
        json!([0, 1, 2]),
        json!([{"name": "Late", "samplers": [{"input": t, "output": q}], "channels": [
            {"sampler": 0, "target": {"node": 1, "path": "rotation"}}
        ]}]),
    );
    let im = &import(&file, &no_files, &cinf, &ImportOptions::default()).unwrap()[0];
    assert!(
        im.notes.iter().any(|n| n.contains("first key is at")),
        "{:?}",
        im.notes
    );
    // Frame 0 holds the first key's pose.
    let hip = im.animation.channel(4).unwrap();
    assert_eq!(hip.rotations[0], hip.rotations[1]);
}
