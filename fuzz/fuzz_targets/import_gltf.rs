#![no_main]
//! Any bytes as a glTF file imported onto two fixed skeletons, Metroid Prime's
//! (`samples/v2_mf_smooth.cinf`) and Echoes' (the Warden, whose import reads scale): as given
//! (a `.glb` when they start with `glTF`, else `.gltf` JSON), and as the JSON chunk of a GLB
//! whose BIN chunk is the same bytes. External buffers are the input itself. Nothing may
//! panic.
use libfuzzer_sys::fuzz_target;
use retro_anim::cinf::Cinf;
use retro_anim::Game;
use retro_anim_gltf::import::{animation_names, import, ImportOptions, Pick};
use std::sync::OnceLock;

fn skeletons() -> &'static [Cinf; 2] {
    static CINF: OnceLock<[Cinf; 2]> = OnceLock::new();
    CINF.get_or_init(|| {
        let mp1 = include_bytes!("../../samples/v2_mf_smooth.cinf");
        let mp2 = include_bytes!("../../tests-data/vectors-echoes-character/warden.cinf");
        [
            Cinf::parse(mp1, Game::Mp1).expect("the sample skeleton parses"),
            Cinf::parse(mp2, Game::Mp2).expect("the Warden's skeleton parses"),
        ]
    })
}

/// `json` as the JSON chunk of a GLB, `bin` as its BIN chunk.
fn glb(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let pad = |n: usize| n.next_multiple_of(4);
    let total = 12 + 8 + pad(json.len()) + 8 + pad(bin.len());
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(pad(json.len()) as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json);
    out.resize(20 + pad(json.len()), b' ');
    out.extend_from_slice(&(pad(bin.len()) as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out.resize(total, 0);
    out
}

fuzz_target!(|data: &[u8]| {
    let opts = ImportOptions {
        pick: Pick::All,
        ..ImportOptions::default()
    };
    let load = |_: &str| -> Result<Vec<u8>, String> { Ok(data.to_vec()) };
    let framed = (!data.starts_with(b"glTF")).then(|| glb(data, data));
    for bytes in std::iter::once(data).chain(framed.as_deref()) {
        let _ = animation_names(bytes);
        for cinf in skeletons() {
            let _ = import(bytes, &load, cinf, &opts);
        }
    }
});
