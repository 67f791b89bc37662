//! `retroanim view` in a real browser: Debian's chromium, headless, driven by
//! `tests/viewer/check.mjs` (npm playwright-core, which downloads no browser). The page must
//! put every joint where `retroanim pose --mode baked` does (within 1e-4) at keyed and
//! in-between times, show a model (a screenshot that is neither blank nor uniform), answer
//! the keyboard, and show the CLI's own error line for a malformed file dropped on it; Ctrl-C
//! stops the server with status 0. It serves a Metroid Prime and an Echoes archive side by side,
//! and checks clips of both. Without node, the npm packages or chromium the test fails loudly: it
//! is never skipped.
//!
//! `RETROANIM_UPDATE_SCREENSHOT=1` also copies the page's screenshot to
//! `crates/retroanim-view/screenshot.png` (the README's; `tests/viewer/screenshot.sh`).
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::sample::key_times;
use retro_anim::{Anim, DecodeMode};
use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use test_support::repo;

mod common;

use common::{chars, data, ok_json, out_dir};

/// f32 data through two evaluations (three.js in the browser, the engine's posing).
const TOLERANCE: f64 = 1e-4;

/// One animation to check: where the page lists it and the loose files (of a vector set) it
/// equals.
struct Clip {
    character: usize,
    anim_id: u32,
    set: &'static str,
    anim: &'static str,
    cinf: &'static str,
    /// Also compared between keys (where three.js slerps and the engine's slerp of spec §5.4
    /// may not).
    between: bool,
}

const MP1: &str = "vectors-character";
const MP2: &str = "vectors-echoes-character";

/// The page lists the MP1 archive's characters (Humanoid, Drone), then the Echoes archive's
/// (Warden, Mote).
const CLIPS: [Clip; 5] = [
    Clip {
        character: 1,
        anim_id: 0xA1E0_0003,
        set: MP1,
        anim: "drone_hover.anim",
        cinf: "drone.cinf",
        between: true,
    },
    // Keys at frames 0, 1, 3: frame 2 is a frame slot between keys.
    Clip {
        character: 0,
        anim_id: 0xA1E0_0002,
        set: MP1,
        anim: "humanoid_wave.anim",
        cinf: "humanoid.cinf",
        between: true,
    },
    // Echoes: version 2 and version 0. The turn is compared at its keys
    // only: bone 1's first two keys are so close that their f32 dot product rounds to 1, where
    // the engine's slerp keeps the first key (spec §5.4) while three.js blends, and the
    // Warden's long bones carry that 0.0003 rad to 0.003 units further down.
    Clip {
        character: 2,
        anim_id: 0xA1E2_0002,
        set: MP2,
        anim: "warden_turn.anim",
        cinf: "warden.cinf",
        between: false,
    },
    Clip {
        character: 3,
        anim_id: 0xA1E2_0003,
        set: MP2,
        anim: "mote_float.anim",
        cinf: "mote.cinf",
        between: true,
    },
    // Last: the one the screenshots show.
    Clip {
        character: 0,
        anim_id: 0xA1E0_0001,
        set: MP1,
        anim: "humanoid_walk.anim",
        cinf: "humanoid.cinf",
        between: true,
    },
];

/// The keyed times, and the midpoints between keys (which include unkeyed frame slots).
fn times(anim: &Path) -> (Vec<f32>, Vec<f32>, f32) {
    let bytes = std::fs::read(anim).unwrap();
    let game = retro_anim::detect::detect_game(&bytes, retro_anim::detect::Format::Anim);
    let d = Anim::parse(&bytes, game)
        .unwrap()
        .decode(DecodeMode::Engine)
        .unwrap();
    let keys = key_times(&d);
    let mids = keys.windows(2).map(|w| (w[0] + w[1]) / 2.0).collect();
    (keys, mids, d.interval)
}

/// `retroanim pose --mode baked` model-space joint positions: per time, (bone id, [x, y, z]).
fn pose(anim: &Path, cinf: &Path, times: &[f32], interpolation: &str) -> Vec<Vec<(u64, [f64; 3])>> {
    let ts: Vec<String> = times.iter().map(|t| t.to_string()).collect();
    let mut args = vec![
        "pose",
        anim.to_str().unwrap(),
        "--skeleton",
        cinf.to_str().unwrap(),
        "--mode",
        "baked",
        "--interpolation",
        interpolation,
    ];
    for t in &ts {
        args.push("--time");
        args.push(t);
    }
    let v = ok_json(&args);
    v["samples"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            s["bones"]
                .as_array()
                .unwrap()
                .iter()
                .map(|b| {
                    // With animated scale (Echoes) the joints sit where the parents' scale
                    // puts them, as glTF's node scale does.
                    let m = match &b["model_translation_scaled"] {
                        serde_json::Value::Null => &b["model_translation"],
                        scaled => scaled,
                    };
                    (
                        b["id"].as_u64().unwrap(),
                        [0, 1, 2].map(|i| m[i].as_f64().unwrap()),
                    )
                })
                .collect()
        })
        .collect()
}

/// The viewer process, killed if the test fails before it is interrupted.
struct Running(Option<Child>);

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(mut c) = self.0.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// The viewer as a user starts it; its first stdout line is the URL.
fn start_viewer() -> (Running, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_retroanim"))
        .args([
            "view",
            chars("characters.pak").to_str().unwrap(),
            test_support::vector(MP2, "characters.pak")
                .to_str()
                .unwrap(),
            "--no-open",
            "--port",
            "0",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    if first.is_empty() {
        let mut err = String::new();
        let _ = child.stderr.take().unwrap().read_to_string(&mut err);
        let _ = child.kill();
        let _ = child.wait();
        panic!("retroanim view printed no URL: {err}");
    }
    (Running(Some(child)), first.trim_end().to_string())
}

/// Ctrl-C: the server stops by itself with status 0.
fn interrupt(mut running: Running) {
    let Some(mut child) = running.0.take() else {
        return;
    };
    #[cfg(unix)]
    {
        let s = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(s.success());
        let until = Instant::now() + Duration::from_secs(15);
        loop {
            if let Some(status) = child.try_wait().unwrap() {
                assert!(status.success(), "after Ctrl-C: {status:?}");
                return;
            }
            assert!(Instant::now() < until, "still running 15 s after Ctrl-C");
            std::thread::sleep(Duration::from_millis(50));
        }
    }
    #[cfg(not(unix))]
    {
        let _ = child.kill();
    }
}

fn run_check(plan: &Path) -> serde_json::Value {
    let node = std::env::var("NODE").unwrap_or_else(|_| "node".into());
    let out = Command::new(&node)
        .arg(repo().join("tests/viewer/check.mjs"))
        .arg(plan)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "\n\n*** cannot run `{node}` ({e}): the browser check needs Node.js. Run \
                 .ci/install-deps.sh. This test does not skip. ***\n\n"
            )
        });
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "\n\n*** the browser check did not run (exit {:?}): {}\n{stdout}\nRun \
         .ci/install-deps.sh (Debian's chromium, npm ci in tests/viewer). This test does not \
         skip. ***\n\n",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let line = stdout
        .lines()
        .find_map(|l| l.strip_prefix("VIEWER_RESULT "))
        .unwrap_or_else(|| panic!("no result from the browser: {stdout}"));
    serde_json::from_str(line).unwrap()
}

/// The share of the frame the model covers, the size of its box (as shares of the frame) and
/// how many distinct shades it has; the most common colour is the background.
fn coverage(png: &Path) -> (f64, f64, f64, usize) {
    let img = tiny_skia::Pixmap::decode_png(&std::fs::read(png).unwrap()).unwrap();
    let (w, h) = (img.width() as usize, img.height() as usize);
    let px = img.pixels();
    let mut counts = std::collections::HashMap::new();
    for p in px {
        *counts
            .entry((p.red(), p.green(), p.blue()))
            .or_insert(0usize) += 1;
    }
    let bg = counts
        .into_iter()
        .max_by_key(|(_, n)| *n)
        .map(|(c, _)| c)
        .unwrap();
    // The bottom strip holds the page's help line, drawn over the canvas; the top row is the
    // header's border.
    let rows = h.saturating_sub(40);
    let (mut n, mut x0, mut x1, mut y0, mut y1) = (0usize, w, 0, rows, 0);
    let mut shades = std::collections::HashSet::new();
    for y in 2..rows {
        for x in 0..w {
            let p = px[y * w + x];
            let d = (i32::from(p.red()) - i32::from(bg.0)).abs()
                + (i32::from(p.green()) - i32::from(bg.1)).abs()
                + (i32::from(p.blue()) - i32::from(bg.2)).abs();
            if d > 30 {
                n += 1;
                (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
                shades.insert((p.red() / 8, p.green() / 8, p.blue() / 8));
            }
        }
    }
    if n == 0 {
        return (0.0, 0.0, 0.0, 0);
    }
    (
        n as f64 / (w * rows) as f64,
        (x1 - x0 + 1) as f64 / w as f64,
        (y1 - y0 + 1) as f64 / rows as f64,
        shades.len(),
    )
}

#[test]
fn the_viewer_plays_characters_like_retroanim_pose_in_chromium() {
    let dir = out_dir("glb");
    let (child, url) = start_viewer();
    assert!(
        url.starts_with("http://127.0.0.1:") && url.contains("/?token="),
        "first line: {url}"
    );

    let mut plan_clips = Vec::new();
    let mut expect = Vec::new();
    for c in &CLIPS {
        let (anim, cinf) = (
            test_support::vector(c.set, c.anim),
            test_support::vector(c.set, c.cinf),
        );
        let (keys, mut mids, interval) = times(&anim);
        if !c.between {
            mids.clear();
        }
        let at_keys = pose(&anim, &cinf, &keys, "engine");
        // Between keys three.js slerps the short way: `--interpolation smooth`.
        let between = if mids.is_empty() {
            Vec::new()
        } else {
            pose(&anim, &cinf, &mids, "smooth")
        };
        let all: Vec<f32> = keys.iter().chain(&mids).copied().collect();
        plan_clips.push(serde_json::json!({
            "character": c.character, "anim": c.anim_id, "times": all,
        }));
        expect.push((
            all,
            at_keys.into_iter().chain(between).collect::<Vec<_>>(),
            interval,
        ));
    }
    let bad = data("bad_v0_truncated.anim");
    let screenshot = dir.join("page.png");
    let canvas = dir.join("canvas.png");
    let plan = serde_json::json!({
        "url": url,
        "clips": plan_clips,
        "screenshot": screenshot,
        "canvasShot": canvas,
        "screenshotTime": 0.0,
        "pin": 10,
        "drop": {
            "name": "bad_v0_truncated.anim",
            "path": bad,
        },
    });
    let plan_path = dir.join("plan.json");
    std::fs::write(&plan_path, plan.to_string()).unwrap();
    let result = run_check(&plan_path);

    // Joints.
    let (mut worst, mut compared) = (0.0f64, 0usize);
    for (clip, (times, posed, _)) in result["clips"].as_array().unwrap().iter().zip(&expect) {
        let samples = clip["samples"].as_array().unwrap();
        assert_eq!(samples.len(), times.len());
        for ((s, t), bones) in samples.iter().zip(times).zip(posed) {
            let joints = s["joints"].as_object().unwrap();
            assert_eq!(
                joints.len(),
                bones.len(),
                "t={t}: every joint, and only those"
            );
            for (id, want) in bones {
                let p = &joints[&id.to_string()];
                // glTF (x, y, z) is Retro (x, −z, y).
                let got = [
                    p[0].as_f64().unwrap(),
                    -p[2].as_f64().unwrap(),
                    p[1].as_f64().unwrap(),
                ];
                for k in 0..3 {
                    let e = (got[k] - want[k]).abs();
                    assert!(
                        e < TOLERANCE,
                        "clip {} t={t} bone {id}: page {got:?} vs pose {want:?}",
                        clip["anim"]
                    );
                    worst = worst.max(e);
                    compared += 1;
                }
            }
        }
    }
    assert!(compared > 500, "{compared}");

    // Keyboard, on the last clip.
    let keys = &result["keys"];
    let interval = f64::from(expect.last().unwrap().2);
    assert_eq!(keys["playing"], true, "space plays");
    assert_eq!(keys["paused"], true, "space again pauses");
    for k in ["afterRight", "afterLeft"] {
        let t = keys[k].as_f64().unwrap();
        assert!(
            (t - interval).abs() < 1e-6,
            "{k}: {t} (one frame is {interval})"
        );
    }
    assert!(
        keys["clock"].as_str().unwrap().contains("frame 1 "),
        "{keys}"
    );

    // The model on screen: neither blank nor uniform, a plausible share of the frame.
    assert_eq!(
        result["toggles"],
        serde_json::json!({"grid": false, "skeleton": false})
    );
    let (share, width, height, shades) = coverage(&canvas);
    assert!(
        (0.005..0.6).contains(&share) && width > 0.05 && height > 0.1 && shades >= 8,
        "model covers {share:.4} of the frame, box {width:.3} x {height:.3}, {shades} shades"
    );

    // The dropped malformed ANIM: the line `retroanim info` prints for it.
    let info = Command::new(env!("CARGO_BIN_EXE_retroanim"))
        .current_dir(repo().join("tests-data/vectors"))
        .args(["info", "bad_v0_truncated.anim"])
        .output()
        .unwrap();
    let line = String::from_utf8_lossy(&info.stderr).trim_end().to_string();
    assert!(
        line.starts_with("retroanim: bad_v0_truncated.anim: "),
        "{line}"
    );
    assert_eq!(result["dropError"], line.as_str());

    // The only error the page logged is the refused upload.
    for e in result["pageErrors"].as_array().unwrap() {
        let e = e.as_str().unwrap();
        assert!(e.contains("status of 400"), "page error: {e}");
    }

    if std::env::var_os("RETROANIM_UPDATE_SCREENSHOT").is_some() {
        std::fs::copy(
            &screenshot,
            repo().join("crates/retroanim-view/screenshot.png"),
        )
        .unwrap();
    }
    interrupt(child);
    eprintln!(
        "viewer: {compared} coordinates, largest difference {worst:.3e}; model covers \
         {share:.3} of the frame"
    );
}
