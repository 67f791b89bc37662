//! GameCube disc images on the command line, built by the test writer with PAKs of both games:
//! `extract` of the disc gives exactly what extracting each PAK alone gives (ISO and RVZ),
//! `pak list`/`pak extract` take `DISC PAK`, `info`/`verify`/`stats` go PAK by PAK, and a
//! broken resource or PAK is reported while the rest is still extracted.
#![allow(clippy::unwrap_used)] // tests report failures by panicking

use retro_anim::pak::Compression;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use test_support::character_pak::character_pak;
use test_support::disc::{convert, gamecube_iso, Image};
use test_support::{validator, vector_bytes};

mod common;

use common::{error_line, failing_report, ok, ok_json, out_dir, run};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The PAKs on the test disc: (path on the disc, bytes).
fn disc_paks() -> Vec<(&'static str, Vec<u8>)> {
    vec![
        (
            "Prime1.pak",
            vector_bytes("vectors-character", "characters.pak"),
        ),
        (
            "Echoes.pak",
            vector_bytes("vectors-echoes-character", "characters.pak"),
        ),
        (
            "Worlds/Lzo.pak",
            vector_bytes("vectors-echoes-character", "pak_lzo.pak"),
        ),
    ]
}

/// Writes the disc with `paks` (and a file that is no PAK) to `dir/name`.
fn write_disc(
    dir: &Path,
    name: &str,
    id: &str,
    paks: &[(&str, Vec<u8>)],
    image: Option<Image>,
) -> PathBuf {
    let mut files: Vec<(&str, &[u8])> = paks.iter().map(|(p, b)| (*p, b.as_slice())).collect();
    files.insert(1, ("opening.bnr", b"banner"));
    let iso = gamecube_iso(id, "retro-anim test disc", &files);
    let bytes = match image {
        Some(i) => convert(&iso, i),
        None => iso,
    };
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// Every file under `dir`, by path relative to it (with `/`).
fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(base: &Path, d: &Path, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(base, &p, out);
            } else {
                let rel = p
                    .strip_prefix(base)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                out.insert(rel, std::fs::read(&p).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

fn json(bytes: &[u8]) -> Value {
    serde_json::from_slice(bytes).unwrap()
}

#[test]
fn extract_on_a_disc_equals_extracting_each_pak_alone() {
    let dir = out_dir("extract");
    let iso = write_disc(&dir, "test.iso", "RTST01", &disc_paks(), None);
    let rvz = write_disc(&dir, "test.rvz", "RTST01", &disc_paks(), Some(Image::Rvz));
    // One by one: each PAK as a file, extracted alone into the folder the disc layout names.
    let alone = dir.join("alone");
    for (path, bytes) in disc_paks() {
        let f = dir.join(path.replace('/', "_"));
        std::fs::write(&f, &bytes).unwrap();
        let folder = alone.join(path.trim_end_matches(".pak"));
        ok(&["extract", s(&f), "-o", s(&folder), "-q"]);
    }
    let mut want = tree(&alone);
    // The PAK without characters gets no folder on the disc.
    let lzo_index = want.remove("Worlds/Lzo/index.json").unwrap();
    assert_eq!(json(&lzo_index)["characters"], serde_json::json!([]));
    assert!(want.keys().all(|k| !k.starts_with("Worlds/")));
    for (disc, format) in [(&iso, "ISO"), (&rvz, "RVZ")] {
        let out = dir.join(format!("from-{format}"));
        let stdout = ok(&["extract", s(disc), "-o", s(&out), "-q"]);
        assert!(
            stdout.ends_with(&format!(
                "extracted 4 characters and 7 animations from 3 PAKs to {}\n",
                out.display()
            )),
            "{stdout}"
        );
        let mut got = tree(&out);
        let top = json(&got.remove("index.json").unwrap());
        assert_eq!(got, want, "{format}: the same GLBs and index.json files");
        assert_eq!(top["disc"]["format"], format);
        assert_eq!(top["disc"]["game_id"], "RTST01");
        assert_eq!(top["disc"]["game"], Value::Null);
        let paks: Vec<(String, Value, Value, u64)> = top["paks"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                (
                    p["path"].as_str().unwrap().to_string(),
                    p["game"].clone(),
                    p["folder"].clone(),
                    p["characters"].as_u64().unwrap(),
                )
            })
            .collect();
        assert_eq!(
            paks,
            [
                ("Prime1.pak".into(), "mp1".into(), "Prime1".into(), 2),
                ("Echoes.pak".into(), "mp2".into(), "Echoes".into(), 2),
                ("Worlds/Lzo.pak".into(), "mp2".into(), Value::Null, 0),
            ]
        );
    }
    validator::assert_valid(
        &[
            alone.join("Prime1/Humanoid.glb"),
            alone.join("Echoes/Warden.glb"),
            alone.join("Echoes/Mote.glb"),
        ],
        &[],
    );
}

#[test]
fn the_header_game_id_names_the_game() {
    let dir = out_dir("header-game");
    let paks = vec![(
        "MetroidCWP.pak",
        vector_bytes("vectors-echoes-character", "characters.pak"),
    )];
    let disc = write_disc(&dir, "echoes.iso", "G2ME01", &paks, None);
    let info = ok(&["info", s(&disc)]);
    let first = info.lines().next().unwrap();
    assert_eq!(
        first,
        format!(
            "{}: GameCube disc (ISO), {} bytes, id G2ME01 \"retro-anim test disc\", Metroid Prime 2: Echoes, 2 files, 1 PAKs",
            disc.display(),
            std::fs::metadata(&disc).unwrap().len()
        )
    );
    let out = dir.join("out");
    ok(&["extract", s(&disc), "-o", s(&out), "-q"]);
    let top = json(&std::fs::read(out.join("index.json")).unwrap());
    assert_eq!(top["disc"]["game"], "mp2");
    assert_eq!(top["paks"][0]["game"], "mp2");
    assert!(out.join("MetroidCWP/Warden.glb").is_file());
}

#[test]
fn pak_list_and_extract_take_a_pak_inside_a_disc() {
    let dir = out_dir("pak");
    let disc = write_disc(&dir, "test.iso", "RTST01", &disc_paks(), None);
    let d = s(&disc);
    for (path, bytes) in disc_paks() {
        let f = dir.join(path.replace('/', "_"));
        std::fs::write(&f, &bytes).unwrap();
        // The listing names the PAK `DISC:PATH`, the JSON is the same.
        let from_disc = ok(&["pak", "list", d, path]);
        let from_file = ok(&["pak", "list", s(&f)]);
        assert_eq!(
            from_disc.replacen(&format!("{d}:{path}"), "X", 1),
            from_file.replacen(s(&f), "X", 1)
        );
        assert_eq!(
            ok(&["pak", "list", "--json", d, path]),
            ok(&["pak", "list", "--json", s(&f)])
        );
        let (a, b) = (
            dir.join(format!("x-{}", f.display().to_string().len())),
            dir.join("y"),
        );
        let _ = std::fs::remove_dir_all(&a);
        let _ = std::fs::remove_dir_all(&b);
        ok(&["pak", "extract", d, path, "-o", s(&a), "-q"]);
        ok(&["pak", "extract", s(&f), "-o", s(&b), "-q"]);
        assert_eq!(tree(&a), tree(&b), "{path}");
    }
    // By file name alone, any case.
    assert!(ok(&["pak", "list", d, "lzo.PAK"]).starts_with(&format!("{d}:Worlds/Lzo.pak: PAK")));
    // The disc without a PAK name: its files.
    let listing = ok(&["pak", "list", d]);
    let rows: Vec<&str> = listing.lines().skip(2).collect();
    assert_eq!(rows.len(), 4);
    assert!(
        rows[0].trim_start().starts_with('*') && rows[0].ends_with("  Prime1.pak"),
        "{listing}"
    );
    assert!(
        rows[1].ends_with("  opening.bnr") && !rows[1].contains('*'),
        "{listing}"
    );
    let files = ok_json(&["pak", "list", "--json", d])["files"].clone();
    assert_eq!(files.as_array().unwrap().len(), 4);
    assert_eq!(files[3]["path"], "Worlds/Lzo.pak");
    // A name the disc does not have: the error lists its PAKs.
    assert_eq!(
        error_line(&["pak", "list", d, "Metroid1.pak"]),
        format!("retroanim: {d}: no file \"Metroid1.pak\" on the disc (its PAKs: Prime1.pak, Echoes.pak, Worlds/Lzo.pak)\n")
    );
    // `pak extract` of a disc without a PAK name says what to add.
    let err = error_line(&["pak", "extract", d, "-o", s(&dir.join("z"))]);
    assert!(err.contains("name the PAK inside it"), "{err}");
}

#[test]
fn info_verify_and_stats_go_pak_by_pak() {
    let dir = out_dir("info");
    let disc = write_disc(&dir, "test.iso", "RTST01", &disc_paks(), None);
    let d = s(&disc);
    let info = ok(&["info", d]);
    let lines: Vec<&str> = info.lines().collect();
    assert_eq!(lines.len(), 4, "{info}");
    assert!(lines[0].starts_with(&format!("{d}: GameCube disc (ISO), ")));
    assert!(lines[0].ends_with(", game unknown from the header, 4 files, 3 PAKs"));
    for (line, (path, bytes)) in lines[1..].iter().zip(disc_paks()) {
        let f = dir.join(path.replace('/', "_"));
        std::fs::write(&f, &bytes).unwrap();
        let alone = ok(&["info", s(&f)]);
        assert_eq!(
            line.to_string() + "\n",
            alone.replacen(s(&f), &format!("{d}:{path}"), 1)
        );
        // verify: the same findings under the disc's label.
        let v = run(&["verify", "-w", s(&f)]);
        let from_disc = run(&["verify", "-w", d]);
        let want = String::from_utf8_lossy(&v.stdout).replace(s(&f), &format!("{d}:{path}"));
        let got = String::from_utf8_lossy(&from_disc.stdout).to_string();
        assert!(got.contains(&want), "{path}: {want} not in {got}");
    }
    // The MP2 CINFs of the vectors have no sentinel root parent: verify reports it, so the
    // disc fails like the PAK does.
    failing_report(&["verify", d]);
    let stats = ok_json(&["stats", "--json", "-q", d]);
    let one = |p: &str| ok_json(&["stats", "--json", "-q", p]);
    let files: Vec<PathBuf> = disc_paks()
        .iter()
        .map(|(p, _)| dir.join(p.replace('/', "_")))
        .collect();
    let all = ok_json(&[
        "stats",
        "--json",
        "-q",
        s(&files[0]),
        s(&files[1]),
        s(&files[2]),
    ]);
    assert_eq!(stats, all);
    assert_eq!(
        stats["anims"].as_u64(),
        Some(one(s(&files[0]))["anims"].as_u64().unwrap() + 3)
    );
}

#[test]
fn a_bad_resource_or_pak_on_a_disc_is_reported_and_the_rest_extracts() {
    let dir = out_dir("bad");
    // The MP1 characters with the drone's hover animation cut short, stored uncompressed.
    let hover = 0xA1E0_0003;
    let broken = character_pak(
        |id, data| {
            Some(if id == hover {
                data[..40].to_vec()
            } else {
                data
            })
        },
        |_| Compression::Stored,
    );
    let paks = vec![
        ("Broken.pak", broken),
        ("NotAPak.pak", b"this is not an archive".to_vec()),
        (
            "Echoes.pak",
            vector_bytes("vectors-echoes-character", "characters.pak"),
        ),
    ];
    let disc = write_disc(&dir, "bad.iso", "GM8E01", &paks[..1], None);
    let out = dir.join("out");
    let r = run(&["extract", s(&disc), "-o", s(&out), "-q"]);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains(&format!(
            "{}:Broken.pak: Drone: ANIM 0x{hover:08X}",
            disc.display()
        )),
        "{err}"
    );
    assert!(out.join("Broken/Humanoid.glb").is_file());
    assert!(out.join("Broken/Drone.glb").is_file());
    let index = json(&std::fs::read(out.join("Broken/index.json")).unwrap());
    assert_eq!(index["failures"].as_array().unwrap().len(), 1);

    // A PAK that does not parse (unknown header game: read by content) is reported; the
    // others are extracted.
    let disc = write_disc(&dir, "mixed.iso", "RTST01", &paks, None);
    let out = dir.join("out2");
    let r = run(&["extract", s(&disc), "-o", s(&out), "-q"]);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.lines().any(|l| l.starts_with(&format!(
            "{}:NotAPak.pak: not a Metroid Prime PAK: ",
            disc.display()
        ))),
        "{err}"
    );
    assert!(out.join("Echoes/Warden.glb").is_file());
    let top = json(&std::fs::read(out.join("index.json")).unwrap());
    assert!(top["paks"][1]["error"]
        .as_str()
        .unwrap()
        .starts_with("not a Metroid Prime PAK"));
    // `stats` names both problems and fails, and still counts the readable ANIMs (the
    // Echoes PAK's and the broken PAK's three good ones).
    let r = run(&["stats", "--json", "-q", s(&disc)]);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(err.lines().count(), 2, "{err}");
    assert!(
        err.contains(&format!("Broken.pak: ANIM 0x{hover:08X}")),
        "{err}"
    );
    assert!(
        err.contains("NotAPak.pak: not a Metroid Prime PAK"),
        "{err}"
    );
    let st = json(&r.stdout);
    assert_eq!(
        (st["anims"].as_u64(), st["unreadable"].as_u64()),
        (Some(3 + 3), Some(1))
    );
    // A disc image together with PAKs is refused.
    let err = error_line(&["extract", s(&disc), s(&dir.join("x.pak")), "-o", s(&out)]);
    assert!(
        err.contains("a disc image is extracted on its own"),
        "{err}"
    );
}

#[test]
fn extract_previews_go_beside_each_paks_glbs() {
    let dir = out_dir("preview");
    let disc = write_disc(&dir, "test.iso", "RTST01", &disc_paks(), None);
    let out = dir.join("out");
    let stdout = ok(&["extract", s(&disc), "-o", s(&out), "-q", "--preview"]);
    let previews: Vec<&str> = stdout
        .lines()
        .find_map(|l| l.strip_prefix("previews: "))
        .unwrap()
        .split(", ")
        .collect();
    assert_eq!(previews.len(), 4, "{stdout}");
    for name in [
        "Prime1/Humanoid.gif",
        "Prime1/Drone.gif",
        "Echoes/Warden.gif",
        "Echoes/Mote.gif",
    ] {
        let p = out.join(name);
        assert!(previews.contains(&p.to_str().unwrap()), "{name}: {stdout}");
        assert_eq!(&std::fs::read(&p).unwrap()[..6], b"GIF89a");
    }
}
