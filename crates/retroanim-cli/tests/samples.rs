//! The samples the README's first command runs on: `samples/characters.pak` is the vectors' two
#![allow(clippy::unwrap_used)] // tests report failures by panicking
//! characters packed by our own PAK writer (RETROANIM_BLESS=1 rebuilds it), and the README's
//! command extracts GLBs and preview GIFs from it.

use retro_anim::pak::Compression;
use test_support::{character_pak::character_pak, golden, repo};

mod common;

use common::{ok, out_dir};

#[test]
fn the_sample_archive_is_what_our_writer_builds() {
    let built = character_pak(|_, data| Some(data), |_| Compression::Auto);
    golden::check_bytes(&repo().join("samples/characters.pak"), &built).unwrap();
}

#[test]
fn the_readme_command_extracts_glbs_and_previews_and_says_where() {
    let out = out_dir("readme-sample");
    // In the repository root, as the README runs it.
    let stdout = ok(&[
        "extract",
        "samples/characters.pak",
        "-o",
        out.to_str().unwrap(),
        "--preview",
    ]);
    for name in ["Humanoid", "Drone"] {
        for ext in ["glb", "gif"] {
            let f = out.join(format!("{name}.{ext}"));
            assert!(f.is_file(), "{} missing", f.display());
        }
        assert!(
            stdout.contains(&out.join(format!("{name}.gif")).display().to_string()),
            "{stdout}"
        );
    }
    assert!(stdout.contains(&out.display().to_string()), "{stdout}");
    let gif = std::fs::read(out.join("Humanoid.gif")).unwrap();
    assert_eq!(&gif[..6], b"GIF89a");
    test_support::validator::assert_valid(&[out.join("Humanoid.glb"), out.join("Drone.glb")], &[]);
}
