//! `convert`: a character carried to the other game through the command line, what cannot
//! go refused by file, and inputs never overwritten.

use super::*;

fn echoes(name: &str) -> String {
    test_support::vector("vectors-echoes-character", name)
        .display()
        .to_string()
}

#[test]
fn an_echoes_character_becomes_a_metroid_prime_one() {
    let dir = out_dir("convert-mp1");
    let out = ok(&[
        "convert",
        "--to",
        "mp1",
        "--drop-scale",
        "--evnt",
        "0x1234ABCD",
        "--skeleton",
        &echoes("warden.cinf"),
        "--skin",
        &echoes("warden.cskr"),
        &echoes("warden_walk.anim"),
        &echoes("warden_turn.anim"),
        "-o",
        dir.to_str().unwrap(),
    ]);
    let cinf = dir.join("warden.cinf");
    let skin = dir.join("warden.cskr");
    assert!(
        out.contains(&format!("{}: skin rules\n", skin.display())),
        "{out}"
    );
    let skin_info = ok(&["info", skin.to_str().unwrap()]);
    assert!(
        skin_info.contains("rule 0: 4 vertices, bone 4 × 1"),
        "{skin_info}"
    );
    assert!(
        out.starts_with(&format!(
            "{}: Metroid Prime 2: Echoes → Metroid Prime, bones 0→3 1→4 2→5",
            cinf.display()
        )),
        "{out}"
    );
    assert!(
        out.contains("bone 3 is scaled") && out.contains("left out"),
        "{out}"
    );
    let walk = dir.join("warden_walk.anim");
    let turn = dir.join("warden_turn.anim");
    // (warden_turn keeps the long-way blends the vector has, which `verify` reports.)
    ok(&[
        "verify",
        "--skeleton",
        cinf.to_str().unwrap(),
        walk.to_str().unwrap(),
        cinf.to_str().unwrap(),
    ]);
    assert!(turn.exists());
    let info = ok(&["info", walk.to_str().unwrap()]);
    assert!(info.contains("EVNT 0x1234ABCD, root bone 3"), "{info}");
    // And back: the same keys as the original, bone for bone.
    let back = out_dir("convert-back");
    ok(&[
        "convert",
        "--to",
        "mp2",
        "--skeleton",
        cinf.to_str().unwrap(),
        walk.to_str().unwrap(),
        "-o",
        back.to_str().unwrap(),
    ]);
    let original = ok_json(&["dump", &echoes("warden_walk.anim")]);
    let again = ok_json(&["dump", back.join("warden_walk.anim").to_str().unwrap()]);
    assert_eq!(original["bones"], again["bones"]);
    assert_eq!(original["frames"], again["frames"]);
}

#[test]
fn a_scaled_animation_is_refused_by_name_and_the_others_are_written() {
    let dir = out_dir("convert-scaled");
    let out = run(&[
        "convert",
        "--to",
        "mp1",
        "--skeleton",
        &echoes("warden.cinf"),
        &echoes("warden_turn.anim"),
        &echoes("warden_walk.anim"),
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("warden_turn.anim: invalid input: bone 3 is scaled")
            && err.contains("--drop-scale"),
        "{err}"
    );
    assert!(dir.join("warden_walk.anim").exists());
    assert!(!dir.join("warden_turn.anim").exists());
}

#[test]
fn inputs_are_not_overwritten_and_games_not_mixed() {
    let dir = out_dir("convert-inputs");
    let cinf = dir.join("humanoid.cinf");
    let walk = dir.join("humanoid_walk.anim");
    std::fs::copy(chars("humanoid.cinf"), &cinf).unwrap();
    std::fs::copy(chars("humanoid_walk.anim"), &walk).unwrap();
    let err = error_line(&[
        "convert",
        "--to",
        "mp2",
        "--skeleton",
        cinf.to_str().unwrap(),
        walk.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(err.contains("refusing to overwrite an input file"), "{err}");
    assert_eq!(
        std::fs::read(&walk).unwrap(),
        std::fs::read(chars("humanoid_walk.anim")).unwrap()
    );
    let err = error_line(&[
        "convert",
        "--to",
        "mp2",
        "--skeleton",
        cinf.to_str().unwrap(),
        &echoes("warden_walk.anim"),
        "-o",
        out_dir("convert-mixed").to_str().unwrap(),
    ]);
    assert!(
        err.contains("warden_walk.anim")
            && err.contains("Metroid Prime 2: Echoes, not Metroid Prime"),
        "{err}"
    );
    let err = error_line(&[
        "convert",
        "--to",
        "mp1",
        "--skeleton",
        cinf.to_str().unwrap(),
        "-o",
        out_dir("convert-same").to_str().unwrap(),
    ]);
    assert!(err.contains("already a Metroid Prime skeleton"), "{err}");
    // Two inputs of one file name would write one output twice.
    let twin = out_dir("convert-twin").join("humanoid_walk.anim");
    std::fs::copy(chars("humanoid_walk.anim"), &twin).unwrap();
    let out = out_dir("convert-twins");
    let err = error_line(&[
        "convert",
        "--to",
        "mp2",
        "--skeleton",
        chars("humanoid.cinf").to_str().unwrap(),
        chars("humanoid_walk.anim").to_str().unwrap(),
        twin.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(
        err.contains("humanoid_walk.anim: two inputs have this file name"),
        "{err}"
    );
    assert!(!out.join("humanoid.cinf").exists(), "nothing is written");
}
