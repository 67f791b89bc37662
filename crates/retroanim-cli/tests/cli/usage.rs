//! The command line itself: usage errors, help, and what writing commands print.

use super::*;

#[test]
fn usage_errors_exit_2_and_help_exits_0() {
    let out = run(&["encode", "x.json", "-o", "y.anim", "--version", "1"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--version"));
    let out = run(&["--help"]);
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).contains("Exit status"));
    let out = run(&["info", "--game", "mp3", "x.anim"]);
    assert_eq!(out.status.code(), Some(2));
    // A resource type is four characters; a shorter one is not ignored (that extracted all).
    let pak = chars("characters.pak");
    let dir = out_dir("bad-type");
    let out = run(&[
        "pak",
        "extract",
        pak.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
        "--type",
        "ANIM,FOO",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("\"FOO\" is not four characters"));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    // So is a resource id that is not one (or does not fit 32 bits).
    let anim = data("v2_spec_example.anim");
    let new = dir.join("new.pak");
    for id in ["0xZZ", "99999999999"] {
        let p = pak.to_str().unwrap();
        let replace = [
            "pak",
            "replace",
            p,
            id,
            anim.to_str().unwrap(),
            "-o",
            new.to_str().unwrap(),
        ];
        let out = run(&replace);
        assert_eq!(out.status.code(), Some(2), "{id}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("\"{id}\" is not a resource id")),
            "{err}"
        );
    }
    assert!(!new.exists());
}

/// Each command that writes a file prints lines about it, headed by its name, and one whose folder does not
/// exist fails naming the output asked for (not only the temporary file beside it).
#[test]
fn writing_commands_print_whole_lines_and_name_an_output_they_cannot_create() {
    let dir = out_dir("writing_commands");
    let (anim, cinf) = (data("v2_mf_smooth.anim"), data("v2_mf_smooth.cinf"));
    let json = dir.join("walk.json");
    std::fs::write(&json, ok(&["dump", anim.to_str().unwrap()])).unwrap();
    let skel = cinf.to_str().unwrap();
    let commands: [(&str, Vec<&str>); 4] = [
        (
            "walk.glb",
            vec!["export-gltf", "--skeleton", skel, anim.to_str().unwrap()],
        ),
        ("walk.anim", vec!["encode", json.to_str().unwrap()]),
        ("again.anim", vec!["recompress", anim.to_str().unwrap()]),
        (
            "walk.gif",
            vec!["preview", "--skeleton", skel, anim.to_str().unwrap()],
        ),
    ];
    for (name, args) in commands {
        let out = dir.join(name);
        let mut with_out = args.clone();
        with_out.extend(["-o", out.to_str().unwrap()]);
        let printed = ok(&with_out);
        assert!(printed.ends_with('\n'), "{}: {printed:?}", args[0]);
        assert!(printed.starts_with(out.to_str().unwrap()), "{printed}");
        assert!(out.is_file());
        let missing = dir.join("no such folder").join(name);
        let mut with_missing = args.clone();
        with_missing.extend(["-o", missing.to_str().unwrap()]);
        let err = error_line(&with_missing);
        assert!(
            err.starts_with(&format!("retroanim: {}: cannot create", missing.display())),
            "{}: {err}",
            args[0]
        );
    }
}
