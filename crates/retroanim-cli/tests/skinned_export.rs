//! Skinned characters: `retroanim export-gltf --model CMDL --skin CSKR` and `retroanim extract`
//! write the character's own mesh, and every consumer skins it as the engine does.
//!
//! * In Rust: the written GLB is read back with the `gltf` crate and skinned by glTF's own rule
//!   (`Σ w · J · IBM · v` with the animated node hierarchy); the result must equal the
//!   character vectors' `*.skin.json` positions and the engine-mode skinning of
//!   `retro_anim::cskr::skin_positions` (1e-5).
//! * In Blender (headless, one run for every file): the depsgraph-evaluated mesh must equal the
//!   engine's skinned positions at every keyed time (1e-4). Blender's vertices are matched to
//!   CMDL positions by their rest (bind) coordinates, since Blender keeps its own vertex order;
//!   every used position must be matched, and where several positions share coordinates the
//!   closest of them counts.
//! * The Khronos validator: zero errors and zero warnings on every file.
//!
//! Bone 3 is covered by a drone skin edited to bind vertices to it (its rest origin is not 0,
//! so the engine's "origin 0 for bone 3" rule is visible), in engine and baked mode.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use test_support::gltf_skin::{buffer_of, closest, max_diff, skin_glb, xyz};
use test_support::repo;
use test_support::validator;

use test_support::character_pak::character_pak;

use retro_anim::cinf::Cinf;
use retro_anim::cmdl::Cmdl;
use retro_anim::cskr::{bone_transforms, Cskr, Weight};
use retro_anim::pose::{pose, PoseMode};
use retro_anim::sample::{key_times, Interpolation};
use retro_anim::{Anim, Animation, DecodeMode};
use retro_anim_gltf::UpAxis;
use serde_json::Value;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

mod common;

use common::{chars, error_line, ok_with_stderr, out_dir, run};

/// Against the vectors and the engine rule: f32 data through one more evaluation.
const EXPORT_TOLERANCE: f64 = 1e-5;
/// Blender's f32 armature deformation after its own bind-pose reconstruction.
const BLENDER_TOLERANCE: f64 = 1e-4;

/// The drone's skin with vertices bound to bone 3: rule 0 half to bone 3, rule 6 wholly, and
/// rule 2 with a fourth weight the engine (and the export) ignores.
fn drone_root_skin(dir: &Path) -> PathBuf {
    let mut cskr = Cskr::parse(
        &std::fs::read(chars("drone.cskr")).unwrap(),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    let w = |bone_id, weight| Weight { bone_id, weight };
    cskr.rules[0].weights = vec![w(3, 0.5), w(4, 0.5)];
    cskr.rules[2].weights = vec![w(6, 0.5), w(5, 0.25), w(3, 0.25), w(9, 0.4)];
    cskr.rules[6].weights = vec![w(3, 1.0)];
    let p = dir.join("drone_root.cskr");
    std::fs::write(&p, cskr.write()).unwrap();
    p
}

/// One exported character file and what it should show.
struct Case {
    glb: PathBuf,
    cmdl: Cmdl,
    cskr: Cskr,
    cinf: Cinf,
    /// (glTF animation name, decoded ANIM, skin.json vector if any)
    anims: Vec<(String, Animation, Option<Value>)>,
    mode: PoseMode,
    bake: bool,
}

impl Case {
    /// The sampler times of animation `k` (what the file holds).
    fn times(&self, k: usize) -> Vec<f32> {
        let a = &self.anims[k].1;
        if self.bake {
            retro_anim_gltf::every_frame_times(a)
        } else {
            key_times(a)
        }
    }

    /// The engine's skinned positions (CMDL position order) of animation `k` at `t`.
    fn engine(&self, k: usize, t: f32) -> Vec<[f32; 3]> {
        let posed = pose(
            &self.anims[k].1,
            &self.cinf,
            t,
            self.mode,
            Interpolation::Engine,
        );
        self.cskr
            .skin_positions(&self.cmdl.positions, &self.cinf, &bone_transforms(&posed))
    }
}

#[allow(clippy::too_many_arguments)]
fn export_case(
    dir: &Path,
    out: &str,
    character: &str,
    skin: &Path,
    anims: &[&str],
    mode: &str,
    bake: bool,
    warnings: &[&str],
) -> Case {
    let glb = dir.join(out);
    let cmdl_path = chars(&format!("{character}.cmdl"));
    let cinf_path = chars(&format!("{character}.cinf"));
    let mut args: Vec<String> = vec!["export-gltf".into()];
    for a in anims {
        args.push(chars(&format!("{a}.anim")).display().to_string());
    }
    for (flag, v) in [
        ("--skeleton", &cinf_path),
        ("--model", &cmdl_path),
        ("--skin", &skin.to_path_buf()),
        ("-o", &glb),
    ] {
        args.push(flag.into());
        args.push(v.display().to_string());
    }
    if mode == "engine" {
        args.push("--in-place".into());
    }
    if bake {
        args.push("--bake".into());
    }
    let (stdout, stderr) = ok_with_stderr(&args);
    assert!(stdout.contains("skinned mesh of"), "{stdout}");
    for w in warnings {
        assert!(stderr.contains(w), "expected warning {w:?}: {stderr}");
    }
    if warnings.is_empty() {
        assert!(stderr.is_empty(), "{stderr}");
    }
    let anims = anims
        .iter()
        .map(|a| {
            let decoded = Anim::parse(
                &std::fs::read(chars(&format!("{a}.anim"))).unwrap(),
                retro_anim::Game::Mp1,
            )
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
            let vector = std::fs::read_to_string(chars(&format!("{a}.skin.json")))
                .ok()
                .map(|t| serde_json::from_str(&t).unwrap());
            (a.to_string(), decoded, vector)
        })
        .collect();
    Case {
        glb,
        cmdl: Cmdl::parse(&std::fs::read(cmdl_path).unwrap(), retro_anim::Game::Mp1).unwrap(),
        cskr: Cskr::parse(&std::fs::read(skin).unwrap(), retro_anim::Game::Mp1).unwrap(),
        cinf: Cinf::parse(&std::fs::read(cinf_path).unwrap(), retro_anim::Game::Mp1).unwrap(),
        anims,
        mode: if mode == "baked" {
            PoseMode::Baked
        } else {
            PoseMode::Engine
        },
        bake,
    }
}

// ---------------------------------------------------------------------------------------------
// glTF skinning, evaluated from the file alone

/// One skinned GL vertex of the file: its CMDL position index (from `Cmdl::mesh`'s order,
/// which the export keeps), its file POSITION and its skinned position at each time, all in
/// Retro model axes.
struct Skinned {
    position_index: u32,
    bind: [f32; 3],
    posed: Vec<[f64; 3]>,
}

/// Skins every vertex of the file's one mesh with glTF's rule for `animation` at `times`
/// (`test_support::gltf_skin`), checking that the primitives follow the CMDL's surfaces and
/// that every vertex's weights sum to 1.
fn gltf_skinning(path: &Path, cmdl: &Cmdl, animation: &str, times: &[f32]) -> Vec<Skinned> {
    let surfaces = test_support::gltf_skin::drawn_surfaces(cmdl);
    let prims = skin_glb(path, animation, times);
    assert_eq!(prims.len(), surfaces.len(), "one per surface");
    let mut out = Vec::new();
    for (prim, surface) in prims.iter().zip(&surfaces) {
        assert_eq!(prim.len(), surface.vertices.len());
        for (sv, v) in prim.iter().zip(&surface.vertices) {
            let bind = UpAxis::Y.position_to_model(sv.bind);
            assert_eq!(bind, v.position, "vertex order follows Cmdl::mesh");
            let sum: f64 = sv.weights.iter().map(|&w| f64::from(w)).sum();
            assert!((sum - 1.0).abs() < 1e-6, "weights sum to {sum}");
            out.push(Skinned {
                position_index: v.position_index,
                bind,
                // Y-up file axes back to Retro's Z up.
                posed: sv.posed.iter().map(|p| [p[0], -p[2], p[1]]).collect(),
            });
        }
    }
    out
}

#[test]
fn exported_characters_skin_like_the_engine_and_the_vectors() {
    let d = out_dir("export");
    let root_skin = drone_root_skin(&d);
    let cases = [
        // Both humanoid clips in one file, as `extract` writes them.
        export_case(
            &d,
            "humanoid.glb",
            "humanoid",
            &chars("humanoid.cskr"),
            &["humanoid_walk", "humanoid_wave"],
            "engine",
            false,
            &[],
        ),
        // The v2 clip baked at every frame slot (frame 2 is not keyed).
        export_case(
            &d,
            "humanoid_wave_baked.gltf",
            "humanoid",
            &chars("humanoid.cskr"),
            &["humanoid_wave"],
            "engine",
            true,
            &[],
        ),
        export_case(
            &d,
            "drone.glb",
            "drone",
            &chars("drone.cskr"),
            &["drone_hover", "drone_twitch"],
            "engine",
            false,
            &[],
        ),
        export_case(
            &d,
            "drone_root.glb",
            "drone",
            &root_skin,
            &["drone_hover", "drone_twitch"],
            "engine",
            false,
            &["more than 3 weights"],
        ),
        export_case(
            &d,
            "drone_root_baked.glb",
            "drone",
            &root_skin,
            &["drone_hover"],
            "baked",
            false,
            &["more than 3 weights"],
        ),
    ];
    validator::assert_valid(
        &cases.iter().map(|c| c.glb.clone()).collect::<Vec<_>>(),
        &[],
    );
    let mut worst_vector = 0.0f64;
    let mut worst_engine = 0.0f64;
    let mut vector_checks = 0;
    for c in &cases {
        for (k, (name, _, vector)) in c.anims.iter().enumerate() {
            let times = c.times(k);
            let skinned = gltf_skinning(&c.glb, &c.cmdl, name, &times);
            for (ti, &t) in times.iter().enumerate() {
                let engine = c.engine(k, t);
                for v in &skinned {
                    let want = engine[v.position_index as usize].map(f64::from);
                    let e = max_diff(v.posed[ti], want);
                    assert!(
                        e <= EXPORT_TOLERANCE,
                        "{} {name} t={t} position {}: glTF {:?} vs engine {want:?}",
                        c.glb.display(),
                        v.position_index,
                        v.posed[ti]
                    );
                    worst_engine = worst_engine.max(e);
                }
                // The vectors' own numbers, at the times they list.
                let Some(vec) = vector else { continue };
                let Some(vi) = vec["times"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .position(|x| x.as_f64().unwrap() as f32 == t)
                else {
                    continue;
                };
                for v in &skinned {
                    let want = xyz(&vec["vertices"][vi][v.position_index as usize]);
                    let e = max_diff(v.posed[ti], want);
                    assert!(
                        e <= EXPORT_TOLERANCE,
                        "{} {name} t={t} position {}: glTF {:?} vs {name}.skin.json {want:?}",
                        c.glb.display(),
                        v.position_index,
                        v.posed[ti]
                    );
                    worst_vector = worst_vector.max(e);
                }
                vector_checks += 1;
            }
        }
    }
    // walk: 4 times, wave: 3 (keyed file) + 3 (baked file).
    assert_eq!(vector_checks, 10);
    eprintln!(
        "glTF skinning vs skin.json: largest difference {worst_vector:.3e}; vs engine rule {worst_engine:.3e}"
    );

    // Bone 3 really is in play: its rest origin is not 0, and a vertex wholly bound to it sits
    // at v + origin_3 in engine mode, which the file reproduces (checked above).
    let root = &cases[3];
    assert_ne!(root.cinf.bone(3).unwrap().origin, [0.0; 3]);
    let g = gltf::Gltf::open(&root.glb).unwrap();
    let bin = buffer_of(&root.glb, &g);
    let skin = g.skins().next().unwrap();
    let ibms: Vec<[[f32; 4]; 4]> = skin
        .reader(|_| Some(&bin[..]))
        .read_inverse_bind_matrices()
        .unwrap()
        .collect();
    let joint3 = skin
        .joints()
        .position(|j| j.name() == Some("bone_3"))
        .unwrap();
    assert_eq!(ibms[joint3][3], [0.0, 0.0, 0.0, 1.0], "bone 3 skins from 0");
    let o4 = root.cinf.bone(4).unwrap().origin;
    let joint4 = skin
        .joints()
        .position(|j| j.name() == Some("bone_4"))
        .unwrap();
    let want = UpAxis::Y.position(o4).map(|c| -c);
    assert_eq!(&ibms[joint4][3][..3], &want[..]);

    // One material per CMDL material index, and the file's extras name the sources.
    let j: Value = serde_json::to_value(g.document.into_json()).unwrap();
    let names: Vec<&str> = j["materials"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["material_0", "material_1"]);
    assert_eq!(j["extras"]["mesh"], "character");
    assert_eq!(j["extras"]["skin_source"], "drone_root.cskr");
    assert_eq!(j["meshes"][0]["name"], "drone");
    assert_eq!(
        j["nodes"].as_array().unwrap().len(),
        9,
        "8 joints + the mesh"
    );
}

#[test]
fn blender_skins_our_characters_like_the_engine() {
    let d = out_dir("blender");
    let root_skin = drone_root_skin(&d);
    // One animation per file: Blender keeps a bone's last pose when the next action does not
    // key it, which is Blender's action switching, not the file (glTF resets to the node's
    // default). `extract`-style multi-animation files are covered in Rust above.
    let cases = [
        export_case(
            &d,
            "walk.glb",
            "humanoid",
            &chars("humanoid.cskr"),
            &["humanoid_walk"],
            "engine",
            false,
            &[],
        ),
        export_case(
            &d,
            "wave.glb",
            "humanoid",
            &chars("humanoid.cskr"),
            &["humanoid_wave"],
            "engine",
            false,
            &[],
        ),
        export_case(
            &d,
            "hover_root.glb",
            "drone",
            &root_skin,
            &["drone_hover"],
            "engine",
            false,
            &["more than 3 weights"],
        ),
        export_case(
            &d,
            "twitch_root_baked.gltf",
            "drone",
            &root_skin,
            &["drone_twitch"],
            "baked",
            true,
            &["more than 3 weights"],
        ),
    ];
    validator::assert_valid(
        &cases.iter().map(|c| c.glb.clone()).collect::<Vec<_>>(),
        &[],
    );
    let Some(blender) = test_support::clients::blender("Blender skinning check") else {
        return;
    };
    let script = repo().join("tests/blender/check_skinned.py");
    let mut args: Vec<std::ffi::OsString> = vec!["--heuristic".into(), "TEMPERANCE,BLENDER".into()];
    for c in &cases {
        args.push(c.glb.clone().into());
        args.extend(c.times(0).iter().map(|t| t.to_string().into()));
    }
    let stdout = test_support::clients::run_blender(&blender, &script, &args);
    let results = test_support::clients::result_lines(&stdout, "RETROANIM_SKIN ");
    assert_eq!(results.len(), cases.len() * 2, "{stdout}");
    let mut worst = 0.0f64;
    let mut compared = 0usize;
    for r in &results {
        let c = cases
            .iter()
            .find(|c| r["file"] == c.glb.to_str().unwrap())
            .unwrap();
        let label = format!("{} {}", c.glb.display(), r["heuristic"]);
        assert_eq!(r["animation"], c.anims[0].0.as_str());
        // Which CMDL positions each Blender vertex may be: those at its bind coordinates.
        let candidates = test_support::gltf_skin::client_vertex_positions(
            r["rest"].as_array().unwrap(),
            &c.cmdl,
            &label,
        );
        let times = c.times(0);
        let posed = r["posed"].as_array().unwrap();
        assert_eq!(posed.len(), times.len());
        for (ti, &t) in times.iter().enumerate() {
            let engine = c.engine(0, t);
            for (k, cand) in candidates.iter().enumerate() {
                let got = xyz(&posed[ti][k]);
                let e = closest(got, cand, |p| engine[p].map(f64::from));
                assert!(
                    e < BLENDER_TOLERANCE,
                    "{label} t={t} vertex {k} (positions {cand:?}): Blender {got:?} vs engine {:?}",
                    engine[cand[0] as usize]
                );
                worst = worst.max(e);
                compared += 1;
            }
        }
    }
    assert!(compared > 1000, "{compared} vertices compared");
    eprintln!(
        "Blender {} (glTF add-on {}): {compared} skinned vertices within {BLENDER_TOLERANCE}; largest difference {worst:.3e}",
        results[0]["blender"], results[0]["gltf_addon"]
    );
}

#[test]
fn bad_skins_and_usage_are_reported() {
    let d = out_dir("errors");
    let anim = chars("humanoid_walk.anim");
    let base = |cinf: &str, cskr: &Path, out: &str| -> Vec<OsString> {
        vec![
            "export-gltf".into(),
            anim.clone().into(),
            "--skeleton".into(),
            chars(cinf).into(),
            "--model".into(),
            chars("humanoid.cmdl").into(),
            "--skin".into(),
            cskr.into(),
            "-o".into(),
            d.join(out).into(),
        ]
    };
    // The humanoid's skin on the drone's skeleton: bone 11 is not there.
    let err = error_line(&base("drone.cinf", &chars("humanoid.cskr"), "wrong.glb"));
    assert!(
        err.contains("bone 11 is not in the skeleton") && err.contains("at 0x"),
        "{err}"
    );
    assert!(!d.join("wrong.glb").exists());
    // A skin that covers fewer positions than the model uses.
    let mut short = Cskr::parse(
        &std::fs::read(chars("humanoid.cskr")).unwrap(),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    short.rules.truncate(3);
    let p = d.join("short.cskr");
    std::fs::write(&p, short.write()).unwrap();
    let err = error_line(&base("humanoid.cinf", &p, "short.glb"));
    assert!(err.contains("cover only positions 0..12"), "{err}");
    // Weights that do not sum to 1 are normalised, with a warning.
    let mut loose = Cskr::parse(
        &std::fs::read(chars("humanoid.cskr")).unwrap(),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    loose.rules[1].weights[0].weight = 0.25;
    let p = d.join("loose.cskr");
    std::fs::write(&p, loose.write()).unwrap();
    let (_, err) = ok_with_stderr(&base("humanoid.cinf", &p, "loose.glb"));
    assert!(
        err.contains("do not sum to 1 (first: rule 1, sum 0.75)"),
        "{err}"
    );
    validator::assert_valid(&[d.join("loose.glb")], &[]);
    // A truncated CMDL names the file and the field.
    let err = error_line(&base_with_model(&d, &chars("bad_cmdl_truncated.cmdl")));
    assert!(err.contains("bad_cmdl_truncated.cmdl"), "{err}");
    // --model needs --skin, and replaces the bone mesh (so --no-mesh makes no sense with it).
    for extra in [
        vec!["--model", "x.cmdl"],
        vec!["--skin", "x.cskr"],
        vec!["--model", "x.cmdl", "--skin", "x.cskr", "--no-mesh"],
    ] {
        let mut args = vec![
            "export-gltf",
            anim.to_str().unwrap(),
            "--skeleton",
            "x.cinf",
            "-o",
            "x.glb",
        ];
        args.extend(extra);
        let r = run(&args);
        assert_eq!(r.status.code(), Some(2), "clap usage error for {args:?}");
    }
}

/// `export-gltf` of the humanoid's walk with `cmdl` as its model.
fn base_with_model(d: &Path, cmdl: &Path) -> Vec<OsString> {
    vec![
        "export-gltf".into(),
        chars("humanoid_walk.anim").into(),
        "--skeleton".into(),
        chars("humanoid.cinf").into(),
        "--model".into(),
        cmdl.into(),
        "--skin".into(),
        chars("humanoid.cskr").into(),
        "-o".into(),
        d.join("bad_model.glb").into(),
    ]
}

fn glb_json(p: &Path) -> Value {
    let g = gltf::Gltf::open(p).unwrap();
    serde_json::to_value(g.document.into_json()).unwrap()
}

#[test]
fn extract_uses_each_characters_model_and_falls_back_to_bones() {
    use retro_anim::pak::Compression;
    let d = out_dir("extract");
    let out = d.join("all");
    // In place: the vectors' skinned poses are the engine's, with bone 3 not posed.
    let (_, stderr) = ok_with_stderr(&[
        "extract",
        chars("characters.pak").to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
        "--in-place",
    ]);
    assert!(stderr.is_empty(), "{stderr}");
    let index: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("index.json")).unwrap()).unwrap();
    for (c, name) in index["characters"]
        .as_array()
        .unwrap()
        .iter()
        .zip(["Humanoid", "Drone"])
    {
        assert_eq!(c["name"], name);
        assert_eq!(c["mesh"], "model");
        let j = glb_json(&out.join(format!("{name}.glb")));
        assert_eq!(j["extras"]["mesh"], "character");
        assert_eq!(j["meshes"][0]["name"], name);
        assert_eq!(j["meshes"][0]["primitives"].as_array().unwrap().len(), 2);
        for p in j["meshes"][0]["primitives"].as_array().unwrap() {
            for a in ["POSITION", "NORMAL", "TEXCOORD_0", "JOINTS_0", "WEIGHTS_0"] {
                assert!(p["attributes"].get(a).is_some(), "{name}: {a}");
            }
        }
    }
    // The humanoid GLB skins like the vectors (the same check as the export test).
    let cmdl = Cmdl::parse(
        &std::fs::read(chars("humanoid.cmdl")).unwrap(),
        retro_anim::Game::Mp1,
    )
    .unwrap();
    let walk: Value =
        serde_json::from_str(&std::fs::read_to_string(chars("humanoid_walk.skin.json")).unwrap())
            .unwrap();
    let times: Vec<f32> = walk["times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_f64().unwrap() as f32)
        .collect();
    let skinned = gltf_skinning(&out.join("Humanoid.glb"), &cmdl, "Walk", &times);
    for (ti, _) in times.iter().enumerate() {
        for v in &skinned {
            let want = xyz(&walk["vertices"][ti][v.position_index as usize]);
            assert!(max_diff(v.posed[ti], want) <= EXPORT_TOLERANCE);
            assert_eq!(v.bind, cmdl.positions[v.position_index as usize]);
        }
    }

    // An archive without the drone's model and with a broken humanoid skin: both characters
    // still come out with the bone mesh; only the broken skin is a failure.
    let mut bad_skin = std::fs::read(chars("humanoid.cskr")).unwrap();
    bad_skin.truncate(30);
    let bytes = character_pak(
        |id, data| match id {
            0xC5E1_0001 => Some(bad_skin.clone()),
            0xC0D1_0002 | 0xC5E1_0002 => None,
            _ => Some(data),
        },
        |_| Compression::Stored,
    );
    let pak = d.join("partial.pak");
    std::fs::write(&pak, bytes).unwrap();
    let out2 = d.join("partial");
    let r = run(&[
        "extract",
        pak.to_str().unwrap(),
        "-o",
        out2.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(r.status.code(), Some(1), "the broken skin is a failure");
    let index: Value =
        serde_json::from_str(&std::fs::read_to_string(out2.join("index.json")).unwrap()).unwrap();
    let failures = index["failures"].as_array().unwrap();
    assert_eq!(failures.len(), 1, "{failures:?}");
    let f = failures[0].as_str().unwrap();
    assert!(
        f.contains("Humanoid") && f.contains("CSKR 0xC5E10001") && f.contains("bone mesh"),
        "{f}"
    );
    for (c, name) in index["characters"]
        .as_array()
        .unwrap()
        .iter()
        .zip(["Humanoid", "Drone"])
    {
        assert_eq!(c["mesh"], "bones", "{name}");
        let j = glb_json(&out2.join(format!("{name}.glb")));
        assert_eq!(j["extras"]["mesh"], "bones");
        assert_eq!(j["meshes"][0]["name"], "bones");
    }
    validator::assert_valid(
        &[
            out.join("Humanoid.glb"),
            out.join("Drone.glb"),
            out2.join("Humanoid.glb"),
            out2.join("Drone.glb"),
        ],
        &[],
    );
}
