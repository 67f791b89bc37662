//! `pak list`, `pak extract`, `pak replace` and `stats`.

use super::*;

#[test]
fn pak_list_json_matches_the_vector_listing() {
    for name in ["characters", "pak_spec_minimal"] {
        let got = ok_json(&[
            "pak",
            "list",
            "--json",
            chars(&format!("{name}.pak")).to_str().unwrap(),
        ]);
        let want: serde_json::Value =
            serde_json::from_str(&text_of(&chars(&format!("{name}.pak.json")))).unwrap();
        for key in ["header", "names", "resources"] {
            assert_eq!(got[key], want[key], "{name} {key}");
        }
        ok(&[
            "pak",
            "list",
            chars(&format!("{name}.pak")).to_str().unwrap(),
        ]);
    }
}

#[test]
fn pak_extract_gives_the_loose_files_and_replace_round_trips() {
    let dir = out_dir("pak");
    ok(&[
        "pak",
        "extract",
        chars("characters.pak").to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "-q",
    ]);
    let want: serde_json::Value =
        serde_json::from_str(&text_of(&chars("characters.pak.json"))).unwrap();
    let listing: serde_json::Value =
        serde_json::from_str(&text_of(&dir.join("listing.json"))).unwrap();
    let files = want["files"].as_array().unwrap();
    assert_eq!(files.len(), 11);
    for f in files {
        let id = f["id"].as_u64().unwrap();
        let ty = f["type"].as_str().unwrap();
        let extracted = dir.join(format!("{id:08X}.{ty}"));
        assert_eq!(
            std::fs::read(&extracted).unwrap(),
            std::fs::read(chars(f["file"].as_str().unwrap())).unwrap(),
            "{ty} {id:08X}"
        );
        assert!(listing["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|l| l["id"] == f["id"]));
    }
    // --type filters.
    let only = out_dir("pak-only");
    ok(&[
        "pak",
        "extract",
        chars("characters.pak").to_str().unwrap(),
        "-o",
        only.to_str().unwrap(),
        "--type",
        "anim,CINF",
    ]);
    assert_eq!(std::fs::read_dir(&only).unwrap().count(), 4 + 2 + 1);

    // Replace an ANIM, then extract it again: the new file comes back exactly.
    let newpak = dir.join("new.pak");
    let replacement = data("v2_mf_gaps.anim");
    ok(&[
        "pak",
        "replace",
        chars("characters.pak").to_str().unwrap(),
        "0xA1E00002",
        replacement.to_str().unwrap(),
        "-o",
        newpak.to_str().unwrap(),
    ]);
    let again = out_dir("pak-again");
    ok(&[
        "pak",
        "extract",
        newpak.to_str().unwrap(),
        "-o",
        again.to_str().unwrap(),
    ]);
    assert_eq!(
        std::fs::read(again.join("A1E00002.ANIM")).unwrap(),
        std::fs::read(&replacement).unwrap()
    );
    // The other resources are untouched.
    assert_eq!(
        std::fs::read(again.join("A1E00003.ANIM")).unwrap(),
        std::fs::read(chars("drone_hover.anim")).unwrap()
    );
    // A file that is not an ANIM is refused for an ANIM slot, and nothing is written.
    let refused = dir.join("refused.pak");
    error_line(&[
        "pak",
        "replace",
        chars("characters.pak").to_str().unwrap(),
        "A1E00002",
        chars("humanoid.cinf").to_str().unwrap(),
        "-o",
        refused.to_str().unwrap(),
    ]);
    assert!(!refused.exists());
}

#[test]
fn bad_paks_fail_with_one_line() {
    for name in ["bad_pak_truncated.pak", "bad_pak_huge_count.pak"] {
        let err = error_line(&["pak", "list", chars(name).to_str().unwrap()]);
        assert!(err.contains(name), "{err}");
    }
}

#[test]
fn stats_over_a_pak() {
    let s = ok_json(&["stats", "--json", chars("characters.pak").to_str().unwrap()]);
    assert_eq!(s["anims"], 4);
    assert_eq!(s["by_version"]["0"], 2);
    assert_eq!(s["by_version"]["2"], 2);
    assert_eq!(s["scratch_rules"]["Need+12 (RDS)"], 1);
    assert_eq!(s["scratch_rules"]["Need+4 (metaforce)"], 1);
}

#[test]
fn stats_name_a_loose_file_that_does_not_parse_and_fail() {
    let (good, bad) = (data("v2_spec_example.anim"), data("bad_v0_truncated.anim"));
    let out = run(&[
        "stats",
        "--json",
        good.to_str().unwrap(),
        bad.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with(&format!("retroanim: {}: ", bad.display())) && err.contains("at byte 0x"),
        "{err}"
    );
    // The good one is still counted, the bad one as unreadable.
    let st: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (st["anims"].as_u64(), st["unreadable"].as_u64()),
        (Some(1), Some(1))
    );
}
