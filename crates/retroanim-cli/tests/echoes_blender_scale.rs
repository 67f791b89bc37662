//! Echoes scale channels through Blender: `retroanim export-gltf` of a clip with non-uniform
//! animated scale, imported and re-exported by headless Blender (`tests/blender/roundtrip.py`
//! with no edit) under each of its bone heuristics, then `retroanim import-gltf` as version 0:
//! every channel comes back at the original's keys (rotation, translation, and each scale axis
//! on its own axis), and scales under an unscaled parent at every frame.
//!
//! FORTUNE turns the armature by an angle that is no quarter turn, and Blender keeps a bone's
//! scale along the bone's own axes without turning it: an uneven scale then scales other axes
//! in Blender itself, so under FORTUNE only even scales, and offsets below them, are compared
//! (and the rotations, which the import takes from the nearest rotation of each joint's
//! matrix).
//!
//! Blender gives its bones their own rest frames, so this runs the import's model-space path,
//! which once read a joint's scale along the joint's axes and so swapped the axes of the scale
//! of every bone whose Blender frame is turned.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::encode::encode_v0;
use retro_anim::sample::{locate, sample_channel, Interpolation};
use retro_anim::{Anim, Animation, Cinf, DecodeMode, Game};
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use test_support::{repo, vector, vector_bytes};

mod common;

use common::{ok, ok_with_stderr, out_dir};

const SET: &str = "vectors-echoes";
/// Blender's f32 matrix decompositions, relative to the value.
const TOLERANCE: f32 = 1e-4;

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn read(path: &Path) -> Animation {
    Anim::parse(&std::fs::read(path).unwrap(), Game::Mp2)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap()
}

fn near(a: [f32; 3], b: [f32; 3]) -> bool {
    (0..3).all(|i| (a[i] - b[i]).abs() <= TOLERANCE * b[i].abs().max(1.0))
}

/// v2_scale's skeleton (its path, parsed) and animation, decoded as the engine does.
fn v2_scale() -> (PathBuf, Cinf, Animation) {
    let cinf = Cinf::parse(&vector_bytes(SET, "v2_scale.cinf"), Game::Mp2).unwrap();
    let anim = Anim::parse(&vector_bytes(SET, "v2_scale.anim"), Game::Mp2)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    (vector(SET, "v2_scale.cinf"), cinf, anim)
}

/// The source a Blender round trip starts from: `anim` written as version 0 into `dir`, and
/// exported there by `retroanim export-gltf`. Returns the file as read back, the export's
/// GLB and what the export printed.
fn source(
    dir: &Path,
    anim: &Animation,
    cinf: &Cinf,
    cinf_path: &Path,
) -> (Animation, PathBuf, String) {
    let src = dir.join("source.anim");
    std::fs::write(&src, encode_v0(anim, Some(cinf)).unwrap().bytes).unwrap();
    let glb = dir.join("source.glb");
    let said = ok(&[
        "export-gltf",
        s(&src),
        "--skeleton",
        s(cinf_path),
        "-o",
        s(&glb),
    ]);
    (read(&src), glb, said)
}

/// Blender imports `glb` and exports it again, unedited, under each of `heuristics`; each
/// result is imported as version 0 (with no warning) and verified. `None` without Blender.
fn through_blender(
    dir: &Path,
    glb: &Path,
    cinf_path: &Path,
    heuristics: &[&'static str],
) -> Option<Vec<(&'static str, Animation)>> {
    let blender = test_support::clients::blender("Blender Echoes scale round trip")?;
    let mut args: Vec<std::ffi::OsString> = Vec::new();
    for h in heuristics {
        args.extend([
            glb.into(),
            dir.join(format!("{h}.glb")).into(),
            dir.join(format!("{h}.report.json")).into(),
        ]);
        args.extend(["--heuristic", h, "--angle", "0", "--offset", "0,0,0"].map(Into::into));
    }
    test_support::clients::run_blender(&blender, &repo().join("tests/blender/roundtrip.py"), &args);
    let back = heuristics.iter().map(|&h| {
        let anim = dir.join(format!("{h}.anim"));
        let (_, stderr) = ok_with_stderr(&[
            "import-gltf",
            s(&dir.join(format!("{h}.glb"))),
            "--skeleton",
            s(cinf_path),
            "-o",
            s(&anim),
            "--version",
            "0",
        ]);
        assert!(
            !stderr.contains("warning"),
            "{h}: import-gltf warned:\n{stderr}"
        );
        ok(&["verify", s(&anim), "--skeleton", s(cinf_path)]);
        (h, read(&anim))
    });
    Some(back.collect())
}

#[test]
fn blender_keeps_every_echoes_scale_axis() {
    let dir = out_dir("echoes-scale");
    // v2_scale scales bones 1 to 5, each unevenly. Bone 1 is the parent of 3 and 4, which
    // rotate: glTF's inherited scale would shear them, so the export keeps bone 1's node
    // unscaled and puts its scale on a helper joint `bone_1 (scaled)`.
    let (cinf_path, cinf, mut anim) = v2_scale();
    // The root scales evenly too: the engine never scales the root's own matrix, so its scale
    // goes on a helper as well; Blender makes it a bone, the import reads it as the root's.
    let keys = anim.frames.len();
    let root = anim.channels.iter_mut().find(|c| c.bone_id == 0).unwrap();
    root.scales = Some((0..keys).map(|k| [1.0 + 0.02 * k as f32; 3]).collect());
    let uneven: HashSet<u32> = anim
        .channels
        .iter()
        .filter(|c| {
            c.scales
                .iter()
                .flatten()
                .any(|v| (v[0] - v[1]).abs() > 0.01 || (v[1] - v[2]).abs() > 0.01)
        })
        .map(|c| c.bone_id)
        .collect();
    assert!(uneven.len() >= 3, "{uneven:?}: bones with uneven scale");
    let (anim, glb, said) = source(&dir, &anim, &cinf, &cinf_path);
    // The root's and bone 1's scales are on helper joints.
    assert!(
        said.contains(": 6 joints (+2 holding Echoes scale),"),
        "{said}"
    );
    let heuristics = ["TEMPERANCE", "BLENDER", "FORTUNE"];
    let Some(results) = through_blender(&dir, &glb, &cinf_path, &heuristics) else {
        return;
    };

    let scaled: HashSet<u32> = anim
        .channels
        .iter()
        .filter(|c| c.scales.is_some())
        .map(|c| c.bone_id)
        .collect();
    let keys: HashSet<u32> = anim.frames.iter().copied().collect();
    let last = *anim.frames.last().unwrap();
    for (h, back) in results {
        assert_eq!(back.frames, (0..=last).collect::<Vec<_>>(), "{h}: frames");
        let mut compared = 0;
        for c in &anim.channels {
            let b = back.channel(c.bone_id).unwrap();
            let parent_scaled = cinf
                .parent_of(c.bone_id)
                .is_some_and(|p| scaled.contains(&p));
            let scale_kept = h != "FORTUNE" || !uneven.contains(&c.bone_id);
            // An offset below an uneven scale comes back divided by that scale.
            let offset_kept = h != "FORTUNE"
                || !cinf
                    .parent_of(c.bone_id)
                    .is_some_and(|p| uneven.contains(&p));
            for f in 0..=last {
                let want = sample_channel(
                    anim.format_version,
                    c,
                    locate(&anim, f as f32 * anim.interval),
                    Interpolation::Engine,
                );
                let got = sample_channel(
                    back.format_version,
                    b,
                    locate(&back, f as f32 * back.interval),
                    Interpolation::Engine,
                );
                let at = format!("{h} bone {} frame {f}", c.bone_id);
                // Between keys glTF blends a scale over its parent's, not the engine's scale.
                let compare = scale_kept && (keys.contains(&f) || !parent_scaled);
                if let Some(w) = want.scale.filter(|_| compare) {
                    let g = got.scale.unwrap_or([1.0; 3]);
                    assert!(near(g, w), "{at}: scale {g:?} vs {w:?}");
                    compared += 1;
                }
                if !keys.contains(&f) {
                    continue;
                }
                let (w, g) = (want.rotation, got.rotation);
                let dot: f32 = (0..4).map(|i| w[i] * g[i]).sum();
                assert!(
                    dot.abs() >= 1.0 - TOLERANCE,
                    "{at}: rotation {g:?} vs {w:?}"
                );
                if let Some(w) = want.translation.filter(|_| offset_kept) {
                    let g = got.translation.unwrap();
                    assert!(near(g, w), "{at}: translation {g:?} vs {w:?}");
                }
            }
        }
        // Every scaled bone at every key at least (under FORTUNE only the even bone 1).
        let bones = if h == "FORTUNE" { 1 } else { scaled.len() };
        assert!(
            compared >= bones * keys.len(),
            "{h}: {compared} scales compared"
        );
    }
}

/// Blender's own armature deformation of the Warden with animated scale: even on the root,
/// uneven on bones with children (so the export's `(scaled)` helper joints hold their
/// vertices, and the root's its scale), puts every vertex where the engine's scaled skinning does, at every
/// key, in place and not.
#[test]
fn blender_skins_a_scaled_warden_like_the_engine() {
    use retro_anim::cmdl::Cmdl;
    use retro_anim::cskr::{bone_transforms_scaled, Cskr};
    use retro_anim::pose::{PoseMode, PoseOptions, Rig};
    use test_support::gltf_skin::{client_vertex_positions, closest, xyz};
    const SKIN: &str = "vectors-echoes-character";
    let dir = out_dir("echoes-scale-skin");
    let cinf = Cinf::parse(&vector_bytes(SKIN, "warden.cinf"), Game::Mp2).unwrap();
    let cmdl = Cmdl::parse(&vector_bytes(SKIN, "warden.cmdl"), Game::Mp2).unwrap();
    let cskr = Cskr::parse(&vector_bytes(SKIN, "warden.cskr"), Game::Mp2).unwrap();
    let mut anim = Anim::parse(&vector_bytes(SKIN, "warden_walk.anim"), Game::Mp2)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let keys = anim.frames.len();
    let has_children: HashSet<u32> = cinf
        .bones
        .iter()
        .filter_map(|b| cinf.parent_of(b.id))
        .collect();
    for c in &mut anim.channels {
        let id = c.bone_id;
        let k = |k: usize| 0.04 * k as f32;
        c.scales = match id {
            0 => Some((0..keys).map(|i| [0.9 + k(i); 3]).collect()),
            _ if has_children.contains(&id) && id % 2 == 1 => {
                Some((0..keys).map(|i| [1.0 + k(i), 0.8, 1.2 - k(i)]).collect())
            }
            _ => c.scales.take(),
        };
    }
    let src = dir.join("warden_scaled.anim");
    std::fs::write(&src, encode_v0(&anim, Some(&cinf)).unwrap().bytes).unwrap();
    let anim = read(&src);
    let model = vector(SKIN, "warden.cmdl");
    let skin = vector(SKIN, "warden.cskr");
    let skel = vector(SKIN, "warden.cinf");
    let times: Vec<f32> = retro_anim::sample::key_times(&anim);
    let mut files = Vec::new();
    for in_place in [false, true] {
        let glb = dir.join(format!("warden_scaled_{in_place}.glb"));
        let mut args = vec![
            "export-gltf",
            s(&src),
            "--skeleton",
            s(&skel),
            "--model",
            s(&model),
            "--skin",
            s(&skin),
            "-o",
            s(&glb),
        ];
        if in_place {
            args.push("--in-place");
        }
        ok(&args);
        let names: Vec<String> = gltf::Gltf::open(&glb)
            .unwrap()
            .skins()
            .next()
            .unwrap()
            .joints()
            .filter_map(|j| j.name().map(String::from))
            .collect();
        assert!(names.iter().any(|n| n.ends_with(" (scaled)")), "{names:?}");
        files.push((glb, in_place));
    }

    let Some(blender) = test_support::clients::blender("Blender Echoes scaled skinning") else {
        return;
    };
    let mut args: Vec<std::ffi::OsString> = vec!["--heuristic".into(), "TEMPERANCE,BLENDER".into()];
    for (glb, _) in &files {
        args.push(glb.clone().into());
        args.extend(times.iter().map(|t| t.to_string().into()));
    }
    let stdout = test_support::clients::run_blender(
        &blender,
        &repo().join("tests/blender/check_skinned.py"),
        &args,
    );
    let results = test_support::clients::result_lines(&stdout, "RETROANIM_SKIN ");
    assert_eq!(results.len(), files.len() * 2, "{stdout}");
    let rig = Rig::new(&cinf);
    let mut compared = 0;
    for r in &results {
        let (_, in_place) = files.iter().find(|(g, _)| r["file"] == s(g)).unwrap();
        let label = format!("in place {in_place} {}", r["heuristic"]);
        let candidates = client_vertex_positions(r["rest"].as_array().unwrap(), &cmdl, &label);
        let mode = if *in_place {
            PoseMode::Engine
        } else {
            PoseMode::Baked
        };
        let options = PoseOptions {
            mode,
            ..PoseOptions::default()
        };
        let posed = r["posed"].as_array().unwrap();
        assert_eq!(posed.len(), times.len());
        for (ti, &t) in times.iter().enumerate() {
            let bones = bone_transforms_scaled(&rig.pose(&anim, t, &options));
            let engine = cskr.skin_positions_scaled(&cmdl.positions, &cinf, &bones);
            for (k, cand) in candidates.iter().enumerate() {
                let got = xyz(&posed[ti][k]);
                let e = closest(got, cand, |p| engine[p].map(f64::from));
                assert!(
                    e < TOLERANCE as f64,
                    "{label} t={t} vertex {k}: Blender {got:?} vs engine {:?}",
                    engine[cand[0] as usize]
                );
                compared += 1;
            }
        }
    }
    assert!(
        compared >= 4 * times.len() * 28,
        "{compared} vertices compared"
    );
}

/// Zero and mirrored Echoes scales through Blender (default and BLENDER heuristics): a zero
/// scale comes back as zero (Blender writes about 1e-7), offsets below it as their rest offset
/// at that frame (the file keeps none; any offset poses alike there) and as they were at every
/// other frame, and a negative scale keeps its sign on its axis.
#[test]
fn blender_keeps_zero_and_negative_echoes_scales() {
    let dir = out_dir("echoes-scale-zero");
    let (cinf_path, cinf, mut anim) = v2_scale();
    // Bone 1 (parent of 3 and 4) at zero on its fourth key, bone 2 (a leaf) mirrored on its
    // sixth, bone 5 (a leaf) collapsed on one axis on its third.
    let set = |anim: &mut Animation, id: u32, k: usize, v: [f32; 3]| {
        let c = anim.channels.iter_mut().find(|c| c.bone_id == id).unwrap();
        c.scales.as_mut().unwrap()[k] = v;
    };
    set(&mut anim, 1, 3, [0.0; 3]);
    set(&mut anim, 2, 5, [-0.9, 0.8, 0.95]);
    set(&mut anim, 5, 2, [0.0, 1.0, 1.0]);
    let zero_frame = anim.frames[3];
    let (anim, glb, _) = source(&dir, &anim, &cinf, &cinf_path);
    let Some(results) = through_blender(&dir, &glb, &cinf_path, &["TEMPERANCE", "BLENDER"]) else {
        return;
    };
    for (h, back) in results {
        let last = *anim.frames.last().unwrap();
        for c in &anim.channels {
            let b = back.channel(c.bone_id).unwrap();
            let below_zero = cinf.parent_of(c.bone_id) == Some(1);
            for f in 0..=last {
                let at = |a: &Animation, ch| {
                    sample_channel(
                        a.format_version,
                        ch,
                        locate(a, f as f32 * a.interval),
                        Interpolation::Engine,
                    )
                };
                let (want, got) = (at(&anim, c), at(&back, b));
                let label = format!("{h} bone {} frame {f}", c.bone_id);
                if let (Some(w), true) = (want.scale, anim.frames.contains(&f)) {
                    let g = got.scale.unwrap();
                    assert!(
                        (0..3).all(|i| (g[i] - w[i]).abs() <= TOLERANCE * w[i].abs().max(1.0)),
                        "{label}: scale {g:?} vs {w:?}"
                    );
                }
                let Some(w) = want.translation.filter(|_| anim.frames.contains(&f)) else {
                    continue;
                };
                let w = if below_zero && f == zero_frame {
                    cinf.rest_offset(c.bone_id)
                } else {
                    w
                };
                let g = got.translation.unwrap();
                assert!(near(g, w), "{label}: translation {g:?} vs {w:?}");
            }
        }
    }
}
