//! `retroanim view` from the command line: loose files on a skeleton become one character, a
//! bad input is the same one-line error other commands print (exit 1), and Ctrl-C stops it.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::{chars, error_line, run};

/// `retroanim`, to spawn as a server (`common::run` waits for it to end).
fn retroanim() -> Command {
    Command::new(env!("CARGO_BIN_EXE_retroanim"))
}

/// GET on the viewer, the body when the status is 200.
fn get(port: u16, target: &str) -> (u16, Vec<u8>) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    write!(
        s,
        "GET {target} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nConnection: close\r\n\r\n"
    )
    .unwrap();
    let mut out = Vec::new();
    s.read_to_end(&mut out).unwrap();
    let end = out.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let status = String::from_utf8_lossy(&out[9..12]).parse().unwrap();
    (status, out[end + 4..].to_vec())
}

/// The viewer process, killed if the test fails before it is interrupted.
struct Running(std::process::Child);

impl Drop for Running {
    fn drop(&mut self) {
        // Already gone after Ctrl-C; otherwise the test failed and it must not linger.
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts `retroanim view --no-open ARGS`: the process, its port and token.
fn start_view(args: &[&str]) -> (Running, u16, String) {
    let child = retroanim()
        .arg("view")
        .args(args)
        .arg("--no-open")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut running = Running(child);
    let mut url = String::new();
    BufReader::new(running.0.stdout.take().unwrap())
        .read_line(&mut url)
        .unwrap();
    let rest = url
        .trim_end()
        .strip_prefix("http://127.0.0.1:")
        .unwrap_or_else(|| panic!("first line: {url}"));
    let (port, token) = rest.split_once("/?token=").unwrap();
    (running, port.parse().unwrap(), token.to_string())
}

#[test]
fn loose_files_play_as_one_character_and_ctrl_c_stops_it() {
    let (mut running, port, token) = start_view(&[
        chars("humanoid_walk.anim").to_str().unwrap(),
        chars("humanoid_wave.anim").to_str().unwrap(),
        "--skeleton",
        chars("humanoid.cinf").to_str().unwrap(),
        "--model",
        chars("humanoid.cmdl").to_str().unwrap(),
        "--skin",
        chars("humanoid.cskr").to_str().unwrap(),
    ]);
    let child = &mut running.0;
    let (status, body) = get(port, &format!("/api/characters?token={token}"));
    assert_eq!(status, 200);
    let list: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let c = &list["characters"][0];
    assert_eq!(list["characters"].as_array().unwrap().len(), 1);
    assert_eq!(c["name"], "humanoid");
    assert_eq!(c["mesh"], "model");
    let names: Vec<&str> = c["animations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["humanoid_walk", "humanoid_wave"]);
    let id = &c["animations"][0]["id"];
    let (status, glb) = get(
        port,
        &format!("/api/glb?token={token}&character=0&anim={id}"),
    );
    assert_eq!(status, 200);
    let doc = gltf::Gltf::from_slice(&glb).unwrap();
    assert_eq!(
        doc.animations().next().unwrap().name(),
        Some("humanoid_walk")
    );
    let json = serde_json::to_value(doc.document.into_json()).unwrap();
    assert_eq!(json["extras"]["mesh"], "character");

    #[cfg(unix)]
    {
        assert!(Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap()
            .success());
        let until = Instant::now() + Duration::from_secs(15);
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            assert!(Instant::now() < until, "still running 15 s after Ctrl-C");
            std::thread::sleep(Duration::from_millis(50));
        };
        assert!(status.success(), "{status:?}");
    }
    #[cfg(not(unix))]
    let _ = Instant::now();
}

#[test]
fn bad_inputs_fail_with_the_usual_line() {
    // A broken archive: what `retroanim info` says about it.
    let bad = chars("bad_pak_truncated.pak");
    let bad = bad.to_str().unwrap();
    let out = run(&["view", bad, "--no-open"]);
    assert_eq!(out.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.is_empty(), "no URL: {stdout}");
    let err = String::from_utf8_lossy(&out.stderr);
    let info = error_line(&["info", bad]);
    assert_eq!(err, info);
    assert!(
        err.starts_with(&format!("retroanim: {bad} (PAK): ")),
        "{err}"
    );
    // Animations without their skeleton.
    let anim = chars("humanoid_walk.anim");
    let err = error_line(&["view", anim.to_str().unwrap(), "--no-open"]);
    assert!(err.contains("--skeleton"), "{err}");
    // A file that is not there.
    let err = error_line(&["view", "no-such.pak", "--no-open"]);
    assert!(
        err.starts_with("retroanim: no-such.pak: cannot read: "),
        "{err}"
    );
    // --model without --skin is a usage error.
    let out = run(&[
        "view",
        anim.to_str().unwrap(),
        "--skeleton",
        chars("humanoid.cinf").to_str().unwrap(),
        "--model",
        chars("humanoid.cmdl").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
}

/// A disc image gives every PAK on it (named `DISC:PATH`), an archive is told by its content
/// whatever its name, and each is read as its own game.
#[test]
fn disc_images_and_archives_of_both_games_are_viewed_together() {
    let dir = common::out_dir("view-disc");
    let echoes = test_support::vector_bytes("vectors-echoes-character", "characters.pak");
    let iso = test_support::disc::gamecube_iso("G2ME01", "Echoes", &[("Metroid2.pak", &echoes)]);
    let disc = dir.join("echoes.iso");
    std::fs::write(&disc, iso).unwrap();
    let renamed = dir.join("prime.bin");
    std::fs::copy(chars("characters.pak"), &renamed).unwrap();
    let (_running, port, token) = start_view(&[disc.to_str().unwrap(), renamed.to_str().unwrap()]);
    let (status, body) = get(port, &format!("/api/characters?token={token}"));
    assert_eq!(status, 200);
    let list: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(list["failures"], serde_json::json!([]));
    let cs = list["characters"].as_array().unwrap();
    let names: Vec<&str> = cs.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["Warden", "Mote", "Humanoid", "Drone"]);
    assert_eq!(cs[0]["archive"], format!("{}:Metroid2.pak", disc.display()));
    assert_eq!(cs[2]["archive"], renamed.display().to_string());
    drop(_running);

    // --pak picks PAKs of the disc by name; one it does not have fails naming its PAKs.
    let d = disc.to_str().unwrap();
    let (_running, port, token) = start_view(&[d, "--pak", "metroid2.PAK"]);
    let (_, body) = get(port, &format!("/api/characters?token={token}"));
    let list: serde_json::Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(list["characters"].as_array().unwrap().len(), 2);
    let err = error_line(&["view", d, "--pak", "Metroid4.pak", "--no-open"]);
    assert!(
        err.contains("no file \"Metroid4.pak\" on the disc (its PAKs: Metroid2.pak)"),
        "{err}"
    );
    // Without a disc image, --pak is a usage error.
    let out = run(&[
        "view",
        renamed.to_str().unwrap(),
        "--pak",
        "x.pak",
        "--no-open",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--pak names a PAK inside a disc image"));
}
