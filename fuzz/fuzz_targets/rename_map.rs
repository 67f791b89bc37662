#![no_main]
//! Any bytes as a user's joint rename map (`import-gltf --map`, `read_gltf(map=...)`): reading
//! it must not panic, and a map that reads is applied to a fixed import (the sample animation
//! exported on the sample skeleton, re-imported onto it) without panicking, whatever names and
//! ids it holds.
use libfuzzer_sys::fuzz_target;
use retro_anim::cinf::Cinf;
use retro_anim::{Anim, DecodeMode, Game};
use retro_anim_gltf::import::{import, ImportOptions, Pick};
use retro_anim_gltf::names::RenameMap;
use retro_anim_gltf::{export, AnimationSource, ExportOptions};
use std::sync::OnceLock;

fn fixed() -> &'static (Cinf, Vec<u8>) {
    static FIXED: OnceLock<(Cinf, Vec<u8>)> = OnceLock::new();
    FIXED.get_or_init(|| {
        let cinf = Cinf::parse(include_bytes!("../../samples/v2_mf_smooth.cinf"), Game::Mp1)
            .expect("the sample skeleton parses");
        let anim = Anim::parse(include_bytes!("../../samples/v2_mf_smooth.anim"), Game::Mp1)
            .expect("the sample animation parses")
            .decode(DecodeMode::Engine)
            .expect("the sample animation decodes");
        let src = AnimationSource {
            name: "clip".into(),
            source: "clip.anim".into(),
            animation: &anim,
            decode_mode: DecodeMode::Engine,
            events: None,
        };
        let glb = export(&cinf, &[src], &ExportOptions::default())
            .and_then(|d| d.to_glb())
            .expect("the sample exports");
        (cinf, glb)
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = core::str::from_utf8(data) else {
        return;
    };
    let Ok(map) = RenameMap::from_json(text) else {
        return;
    };
    let (cinf, glb) = fixed();
    let opts = ImportOptions {
        map: map.0,
        pick: Pick::All,
        ..ImportOptions::default()
    };
    let load = |_: &str| -> Result<Vec<u8>, String> { Err("no external buffers".into()) };
    if let Ok(found) = import(glb, &load, cinf, &opts) {
        for im in found {
            let _ = im.warnings();
        }
    }
});
