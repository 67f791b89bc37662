//! The viewer's HTTP surface against a server started in this process on port 0: the token,
//! the Host check, no paths, the upload limit, no CORS headers, malformed requests that do not
//! stop it, and the API (list, GLB, uploads with the CLI's error line).
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retroanim_view::{Inputs, NamedFile, Viewer, ViewerOptions};
use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

fn file(dir: &str, name: &str) -> NamedFile {
    NamedFile {
        name: name.into(),
        bytes: test_support::vector_bytes(dir, name),
    }
}

const LIMIT: u64 = 64 * 1024;

fn start() -> Viewer {
    let inputs = Inputs {
        paks: vec![file("vectors-character", "characters.pak")],
        ..Inputs::default()
    };
    let options = ViewerOptions {
        open_browser: false,
        max_upload: LIMIT,
        ..ViewerOptions::default()
    };
    Viewer::start(&options, inputs).unwrap()
}

/// A parsed answer.
#[derive(Debug)]
struct Answer {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl Answer {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }
    fn text(&self) -> String {
        String::from_utf8_lossy(&self.body).into_owned()
    }
}

/// Sends raw bytes, reads until the server closes; `None` when it closes without an answer.
fn raw(port: u16, bytes: &[u8]) -> Option<Answer> {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    // The server may close before reading everything (a refused upload): not an error here.
    let _ = s.write_all(bytes);
    let _ = s.shutdown(std::net::Shutdown::Write);
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    let end = out.windows(4).position(|w| w == b"\r\n\r\n")?;
    let head = String::from_utf8_lossy(&out[..end]).into_owned();
    let mut lines = head.split("\r\n");
    let status = lines.next()?.split(' ').nth(1)?.parse().ok()?;
    let headers = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        .collect();
    Some(Answer {
        status,
        headers,
        body: out[end + 4..].to_vec(),
    })
}

fn request(port: u16, method: &str, target: &str, host: &str, body: &[u8]) -> Answer {
    let mut r = format!(
        "{method} {target} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\nContent-Length: {}\r\n\r\n",
        body.len()
    )
    .into_bytes();
    r.extend_from_slice(body);
    raw(port, &r).unwrap_or_else(|| panic!("no answer to {method} {target}"))
}

fn get(v: &Viewer, target: &str) -> Answer {
    request(
        v.port(),
        "GET",
        target,
        &format!("127.0.0.1:{}", v.port()),
        b"",
    )
}

fn api(v: &Viewer, rest: &str) -> String {
    format!("/t/{}/{rest}", v.token())
}

/// The character list the page gets.
fn characters(v: &Viewer) -> serde_json::Value {
    serde_json::from_slice(&get(v, &api(v, "api/characters")).body).unwrap()
}

/// Uploads a vector file under its own name, as a drop on the page does.
fn upload_vector(v: &Viewer, set: &str, name: &str) -> Answer {
    let bytes = test_support::vector_bytes(set, name);
    let host = format!("127.0.0.1:{}", v.port());
    let target = api(v, &format!("api/upload?name={name}"));
    request(v.port(), "POST", &target, &host, &bytes)
}

/// Still serving: the page loads.
fn alive(v: &Viewer) {
    let a = get(v, &format!("/?token={}", v.token()));
    assert_eq!(a.status, 200, "the server stopped answering");
}

#[test]
fn the_page_and_its_files_need_the_token() {
    let v = start();
    assert!(v
        .url()
        .starts_with(&format!("http://127.0.0.1:{}/?token=", v.port())));
    assert_eq!(v.token().len(), 32);
    let page = get(&v, &format!("/?token={}", v.token()));
    assert_eq!(page.status, 200);
    assert!(page
        .text()
        .contains(&format!("<base href=\"/t/{}/\">", v.token())));
    assert!(page
        .header("Content-Security-Policy")
        .unwrap()
        .contains("default-src 'none'"));
    assert_eq!(get(&v, &api(&v, "")).status, 200);
    let js = get(&v, &api(&v, "vendor/three/build/three.module.js"));
    assert_eq!(js.status, 200);
    assert!(js
        .header("Content-Type")
        .unwrap()
        .starts_with("text/javascript"));
    assert_eq!(get(&v, &api(&v, "app.js")).status, 200);

    for target in [
        "/".to_string(),
        "/app.js".into(),
        "/api/characters".into(),
        "/?token=".into(),
        "/?token=0123456789abcdef0123456789abcdef".into(),
        format!("/?token={}x", v.token()),
        format!("/?token={}", &v.token()[..31]),
        "/t/0123456789abcdef0123456789abcdef/app.js".into(),
        format!("/t/{}app.js", v.token()),
        format!("/T/{}/app.js", v.token()),
    ] {
        let a = get(&v, &target);
        assert_eq!(a.status, 403, "{target}");
    }
    // The token as a query parameter works on any path.
    let a = get(&v, &format!("/api/characters?token={}", v.token()));
    assert_eq!(a.status, 200);
    alive(&v);
}

#[test]
fn only_loopback_host_names_with_the_port_are_answered() {
    let v = start();
    let p = v.port();
    let target = format!("/?token={}", v.token());
    for host in [
        format!("127.0.0.1:{p}"),
        format!("localhost:{p}"),
        format!("LOCALHOST:{p}"),
    ] {
        assert_eq!(request(p, "GET", &target, &host, b"").status, 200, "{host}");
    }
    for host in [
        format!("evil.example:{p}"),
        format!("127.0.0.1.evil.example:{p}"),
        format!("localhost.:{p}"),
        "127.0.0.1".to_string(),
        "localhost".into(),
        format!("127.0.0.1:{}", p.wrapping_add(1)),
        format!("[::1]:{p}"),
        format!("0.0.0.0:{p}"),
        String::new(),
    ] {
        assert_eq!(
            request(p, "GET", &target, &host, b"").status,
            403,
            "Host: {host}"
        );
    }
    // No Host at all, and two of them.
    let none = raw(p, format!("GET {target} HTTP/1.0\r\n\r\n").as_bytes()).unwrap();
    assert_eq!(none.status, 403);
    let two = raw(
        p,
        format!("GET {target} HTTP/1.1\r\nHost: 127.0.0.1:{p}\r\nHost: evil.example\r\nConnection: close\r\n\r\n")
            .as_bytes(),
    )
    .unwrap();
    assert_eq!(two.status, 403);
    alive(&v);
}

#[test]
fn no_path_reaches_the_file_system() {
    let v = start();
    let t = v.token();
    for target in [
        format!("/t/{t}/../../../../etc/passwd"),
        format!("/t/{t}/vendor/three/../../app.js"),
        format!("/t/{t}/vendor/three/build/../LICENSE"),
        format!("/t/{t}//etc/passwd"),
        format!("/t/{t}/%2e%2e/%2e%2e/etc/passwd"),
        format!("/t/{t}/..%2f..%2fetc%2fpasswd"),
        format!("/t/{t}/C:/Windows/win.ini"),
        format!("/t/{t}/assets/app.js"),
        format!("/t/{t}/src/lib.rs"),
        format!("/t/{t}/Cargo.toml"),
        format!("/etc/passwd?token={t}"),
        format!("/..?token={t}"),
        format!("/t/{t}/api/glb?character=/etc/passwd&anim=1"),
        format!("/t/{t}/api/glb?character=..%2F..%2Fetc&anim=2715811841"),
        format!("/t/{t}/api/glb?character=0&anim=/etc/passwd"),
        format!("/t/{t}/api/glb?character=9&anim=2715811841"),
        format!("/t/{t}/api/glb?character=0&anim=2715811843"),
        format!("/t/{t}/api/glb"),
        format!("/t/{t}/api/nothing"),
    ] {
        let a = get(&v, &target);
        assert_eq!(a.status, 404, "{target}: {}", a.text());
    }
    // A name with folders is cut to its last part: no upload is written anywhere.
    let a = request(
        v.port(),
        "POST",
        &api(&v, "api/upload?name=%2Fetc%2Fpasswd"),
        &format!("127.0.0.1:{}", v.port()),
        b"root:x:0:0",
    );
    assert_eq!(a.status, 400);
    assert_eq!(
        a.text(),
        "passwd: not a .pak, .anim, .cinf, .cmdl or .cskr file\n"
    );
    alive(&v);
}

#[test]
fn uploads_over_the_limit_are_refused() {
    let v = start();
    let host = format!("127.0.0.1:{}", v.port());
    let target = api(&v, "api/upload?name=big.pak");
    // Declared too large: refused before the body is read.
    let big = vec![0u8; LIMIT as usize + 1];
    assert_eq!(request(v.port(), "POST", &target, &host, &big).status, 413);
    let claim = raw(
        v.port(),
        format!("POST {target} HTTP/1.1\r\nHost: {host}\r\nContent-Length: 99999999999\r\nConnection: close\r\n\r\nxx")
            .as_bytes(),
    )
    .unwrap();
    assert_eq!(claim.status, 413);
    // Chunked, no length: refused once the limit is passed.
    let mut chunked = format!(
        "POST {target} HTTP/1.1\r\nHost: {host}\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n"
    )
    .into_bytes();
    for _ in 0..(LIMIT / 4096 + 2) {
        chunked.extend_from_slice(b"1000\r\n");
        chunked.extend_from_slice(&[0u8; 4096]);
        chunked.extend_from_slice(b"\r\n");
    }
    chunked.extend_from_slice(b"0\r\n\r\n");
    assert_eq!(raw(v.port(), &chunked).unwrap().status, 413);
    // At the limit is fine (and then fails as the PAK it is not).
    let at = vec![0u8; LIMIT as usize];
    let a = request(v.port(), "POST", &target, &host, &at);
    assert_eq!(a.status, 400, "{}", a.text());
    alive(&v);
}

#[test]
fn no_response_carries_cors_headers() {
    let v = start();
    let host = format!("127.0.0.1:{}", v.port());
    let t = v.token();
    let mut answers = vec![
        get(&v, &format!("/?token={t}")),
        get(&v, &api(&v, "app.js")),
        get(&v, &api(&v, "api/characters")),
        get(&v, &api(&v, "api/glb?character=0&anim=2715811841")),
        get(&v, "/"),
        get(&v, &api(&v, "nothing")),
    ];
    for (method, target) in [
        ("OPTIONS", api(&v, "api/upload?name=a.anim")),
        ("OPTIONS", format!("/?token={t}")),
        ("PUT", api(&v, "api/upload?name=a.anim")),
        ("DELETE", api(&v, "api/characters")),
    ] {
        let mut r = format!(
            "{method} {target} HTTP/1.1\r\nHost: {host}\r\nOrigin: https://evil.example\r\n\
             Access-Control-Request-Method: POST\r\nConnection: close\r\nContent-Length: 0\r\n\r\n"
        )
        .into_bytes();
        r.extend_from_slice(b"");
        let a = raw(v.port(), &r).unwrap();
        assert_eq!(a.status, 405, "{method} {target}");
        answers.push(a);
    }
    for a in &answers {
        assert!(
            !a.headers
                .iter()
                .any(|(k, _)| k.to_ascii_lowercase().starts_with("access-control-")),
            "{:?}",
            a.headers
        );
    }
    alive(&v);
}

#[test]
fn malformed_requests_do_not_stop_the_server() {
    let v = start();
    let p = v.port();
    let junk: Vec<Vec<u8>> = vec![
        b"\x00\x01\x02\x03\xff\xfe\r\n\r\n".to_vec(),
        b"GET\r\n\r\n".to_vec(),
        b"GET / HTTP/9.9\r\n\r\n".to_vec(),
        b"GET /?token=x HTTP/1.1\r\nHost 127.0.0.1\r\n\r\n".to_vec(),
        b"GET /?token=x HTTP/1.1\r\nHost: \xff\xfe\r\n\r\n".to_vec(),
        format!("GET /{} HTTP/1.1\r\n\r\n", "a".repeat(100_000)).into_bytes(),
        format!("GET / HTTP/1.1\r\nX: {}\r\n\r\n", "b".repeat(100_000)).into_bytes(),
        b"POST /t/x/api/upload HTTP/1.1\r\nContent-Length: -5\r\n\r\n".to_vec(),
        b"POST /t/x/api/upload HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n".to_vec(),
        b"GET / HTTP/1.1\r\nHost: 127.0.0.1".to_vec(),
        Vec::new(),
    ];
    for j in &junk {
        // Any answer, or none; what matters is the next request.
        if let Some(a) = raw(p, j) {
            assert_ne!(
                a.status,
                200,
                "{:?}",
                String::from_utf8_lossy(&j[..j.len().min(60)])
            );
        }
        alive(&v);
    }
    // Malformed API parameters.
    let t = v.token();
    for q in [
        "character=0&anim=2715811841&decode=fast",
        "character=0&anim=2715811841&root=2",
    ] {
        assert_eq!(get(&v, &format!("/t/{t}/api/glb?{q}")).status, 400, "{q}");
    }
    for q in [
        "character=-1&anim=2715811841",
        "character=18446744073709551616&anim=1",
        "character=0&anim=0x1FFFFFFFF",
        "character=0x&anim=",
        "character=%ff%fe&anim=%00",
    ] {
        assert_eq!(get(&v, &format!("/t/{t}/api/glb?{q}")).status, 404, "{q}");
    }
    alive(&v);
    let stop = v.stop_handle();
    stop.stop();
    v.wait();
}

#[test]
fn the_api_lists_builds_and_parses_uploads() {
    let v = start();
    let host = format!("127.0.0.1:{}", v.port());
    let list = characters(&v);
    let cs = list["characters"].as_array().unwrap();
    assert_eq!(cs.len(), 2);
    assert_eq!(cs[0]["name"], "Humanoid");
    assert_eq!(cs[0]["mesh"], "model");
    let walk = &cs[0]["animations"][0];
    assert_eq!(walk["name"], "Walk");
    assert_eq!(walk["id"], 0xA1E0_0001u32);
    assert_eq!(walk["version"], 0);
    assert_eq!(walk["frames"], serde_json::json!([0, 1, 2, 3, 4, 5]));
    assert_eq!(cs[1]["animations"][0]["name"], "Hover");

    let g = get(
        &v,
        &api(
            &v,
            "api/glb?character=1&anim=0xA1E00003&decode=precise&root=0",
        ),
    );
    assert_eq!(g.status, 200);
    assert_eq!(g.header("Content-Type"), Some("model/gltf-binary"));
    assert_eq!(g.header("X-Retroanim-Mesh"), Some("model"));
    let doc = gltf::Gltf::from_slice(&g.body).unwrap();
    let names: Vec<&str> = doc.animations().map(|a| a.name().unwrap()).collect();
    assert_eq!(names, ["Hover"]);

    // A malformed ANIM: 400 and the line `retroanim info` prints for it (after "retroanim: ").
    let bad = test_support::vector_bytes("vectors", "bad_v0_truncated.anim");
    let a = request(
        v.port(),
        "POST",
        &api(&v, "api/upload?name=bad_v0_truncated.anim"),
        &host,
        &bad,
    );
    assert_eq!(a.status, 400);
    let parse_error = retro_anim::Anim::parse(&bad, retro_anim::Game::Mp1).unwrap_err();
    assert_eq!(a.text(), format!("bad_v0_truncated.anim: {parse_error}\n"));
    let a = request(
        v.port(),
        "POST",
        &api(&v, "api/upload?name=x.cinf"),
        &host,
        b"\x00\x00",
    );
    assert_eq!(a.status, 400);
    assert!(a.text().starts_with("x.cinf (CINF): "), "{}", a.text());

    // Loose files make one more character, named after the skeleton.
    for name in ["humanoid.cinf", "humanoid_wave.anim"] {
        let a = upload_vector(&v, "vectors-character", name);
        assert_eq!(a.status, 200, "{name}: {}", a.text());
    }
    let list = characters(&v);
    let cs = list["characters"].as_array().unwrap();
    assert_eq!(cs.len(), 3);
    assert_eq!(cs[2]["name"], "humanoid");
    assert_eq!(cs[2]["mesh"], "bones");
    assert_eq!(cs[2]["archive"], serde_json::Value::Null);
    let wave = &cs[2]["animations"][0];
    assert_eq!(wave["name"], "humanoid_wave");
    assert_eq!(wave["frames"], serde_json::json!([0, 1, 3]));
    let g = get(
        &v,
        &api(&v, &format!("api/glb?character=2&anim={}", wave["id"])),
    );
    assert_eq!(g.status, 200);
    assert_eq!(g.header("X-Retroanim-Mesh"), Some("bones"));
    alive(&v);
}

#[test]
fn events_of_an_animation_reach_the_list() {
    use retro_anim::evnt::{BoolPoi, Evnt, Int32Poi, PoiBase, SoundPoi};
    use retro_anim::pak::{Compression, FourCC, NewResource, Pak};
    use retro_anim::{Anim, CharAnimTime};
    let base = |name: &[u8], poi_type: u16, t: f32| PoiBase {
        name: name.to_vec(),
        poi_type,
        time: CharAnimTime::from_seconds(t),
        ..PoiBase::default()
    };
    let evnt = Evnt {
        version: 2,
        bool_pois: vec![BoolPoi {
            base: base(b"Loop", 0, 0.0),
            value: 1,
        }],
        int32_pois: vec![Int32Poi {
            base: base(b"Fire", 6, 0.05),
            value: 3,
            locator: b"R_hand".to_vec(),
        }],
        sound_pois: vec![SoundPoi {
            base: base(b"Step", 8, 0.025),
            sound_id: 7,
            falloff: 0.5,
            max_distance: 20.0,
        }],
        ..Evnt::default()
    };
    let evnt_bytes = evnt.write();
    let pak = Pak::build(
        retro_anim::Game::Mp1,
        Vec::new(),
        &[NewResource {
            kind: FourCC(*b"EVNT"),
            id: 0x00E7_0001,
            data: &evnt_bytes,
            compression: Compression::Stored,
        }],
    )
    .unwrap()
    .write();
    let Anim::V2(mut wave) = Anim::parse(
        &file("vectors-character", "humanoid_wave.anim").bytes,
        retro_anim::Game::Mp1,
    )
    .unwrap() else {
        panic!("the wave is version 2");
    };
    wave.evnt_id = 0x00E7_0001;
    let inputs = Inputs {
        paks: vec![NamedFile {
            name: "events.pak".into(),
            bytes: pak,
        }],
        anims: vec![NamedFile {
            name: "wave.anim".into(),
            bytes: Anim::V2(wave).write(),
        }],
        skeleton: Some(file("vectors-character", "humanoid.cinf")),
        ..Inputs::default()
    };
    let v = Viewer::start(
        &ViewerOptions {
            open_browser: false,
            ..ViewerOptions::default()
        },
        inputs,
    )
    .unwrap();
    let list = characters(&v);
    let c = &list["characters"][0];
    assert_eq!(c["name"], "humanoid");
    let a = &c["animations"][0];
    assert_eq!(a["name"], "wave");
    assert_eq!(a["evnt"], 0x00E7_0001);
    let events: Vec<(String, String, u64)> = a["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["name"].as_str().unwrap().to_string(),
                e["kind"].as_str().unwrap().to_string(),
                e["poi_type"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        events,
        [
            ("Loop".into(), "bool".into(), 0),
            ("Step".into(), "sound".into(), 8),
            ("Fire".into(), "int32".into(), 6)
        ]
    );
    assert_eq!(a["events"][2]["time"]["seconds"], 0.05f32);
    // The GLB carries them too.
    let g = get(
        &v,
        &api(&v, &format!("api/glb?character=0&anim={}", a["id"])),
    );
    assert_eq!(g.status, 200);
    let doc = gltf::Gltf::from_slice(&g.body).unwrap();
    let anim = doc.animations().next().unwrap();
    let extras: serde_json::Value =
        serde_json::from_str(anim.extras().as_ref().unwrap().get()).unwrap();
    assert_eq!(extras["events"].as_array().unwrap().len(), 3, "{extras}");
}

/// Echoes archives and files are read as Echoes (LZO blocks, its ANIM and CINF layouts), side
/// by side with Metroid Prime's; a game the user names is the one every file is read as.
#[test]
fn echoes_archives_and_uploads_are_read_as_echoes() {
    let options = ViewerOptions {
        open_browser: false,
        max_upload: LIMIT,
        ..ViewerOptions::default()
    };
    let both = Inputs {
        paks: vec![
            file("vectors-echoes-character", "characters.pak"),
            file("vectors-character", "characters.pak"),
        ],
        ..Inputs::default()
    };
    let v = Viewer::start(&options, both).unwrap();
    let list = characters(&v);
    assert_eq!(list["failures"], serde_json::json!([]));
    let names: Vec<&str> = list["characters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["Warden", "Mote", "Humanoid", "Drone"]);
    let warden = &list["characters"][0];
    assert_eq!(warden["mesh"], "model");
    let anim = &warden["animations"][0]["id"];
    let g = get(&v, &api(&v, &format!("api/glb?character=0&anim={anim}")));
    assert_eq!(g.status, 200, "{}", g.text());
    assert!(
        gltf::Gltf::from_slice(&g.body)
            .unwrap()
            .animations()
            .count()
            == 1
    );

    // Loose Echoes files (one-byte bone ids in the ANIM) make their own character.
    for name in ["warden.cinf", "warden_walk.anim"] {
        let a = upload_vector(&v, "vectors-echoes-character", name);
        assert_eq!(a.status, 200, "{name}: {}", a.text());
    }
    let list = characters(&v);
    let loose = &list["characters"][4];
    assert_eq!(loose["name"], "warden");
    let id = &loose["animations"][0]["id"];
    let g = get(&v, &api(&v, &format!("api/glb?character=4&anim={id}")));
    assert_eq!(g.status, 200, "{}", g.text());
    assert_eq!(g.header("x-retroanim-problems"), Some("[]"));
    // A Metroid Prime animation dropped beside them plays, and its GLB says the games differ.
    let a = upload_vector(&v, "vectors-character", "humanoid_wave.anim");
    assert_eq!(a.status, 200, "{}", a.text());
    let list = characters(&v);
    let wave = &list["characters"][4]["animations"][1];
    assert_eq!(wave["name"], "humanoid_wave");
    let g = get(
        &v,
        &api(&v, &format!("api/glb?character=4&anim={}", wave["id"])),
    );
    assert_eq!(g.status, 200, "{}", g.text());
    let problems: Vec<String> =
        serde_json::from_str(g.header("x-retroanim-problems").unwrap()).unwrap();
    assert!(
        problems.contains(
            &"humanoid_wave: humanoid_wave.anim is a Metroid Prime file, the skeleton \
              (warden.cinf) a Metroid Prime 2: Echoes one: neither game plays them together"
                .to_string()
        ),
        "{problems:?}"
    );
    alive(&v);

    // Told Metroid Prime, the Echoes archive's LZO blocks do not inflate: named, not hidden.
    let forced = Inputs {
        paks: vec![file("vectors-echoes-character", "characters.pak")],
        game: Some(retro_anim::Game::Mp1),
        ..Inputs::default()
    };
    let v = Viewer::start(&options, forced).unwrap();
    let list = characters(&v);
    assert_eq!(list["characters"], serde_json::json!([]));
    let failure = list["failures"][0].as_str().unwrap();
    assert!(failure.contains("characters.pak: ANCS"), "{failure}");
}
