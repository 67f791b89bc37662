#![no_main]
//! Any bytes as a skeleton, an animation and a skin of either game, converted to the other game
//! (and back): nothing may panic, and whatever converts parses in the target game, rewrites
//! byte for byte (the animation also decodes, keeps its frames and converts back).
//!
//! Input layout: `[n: u16 LE][m: u16 LE][flags: u8][n bytes of ANIM][m bytes of CSKR][the
//! rest: CINF]`; flag bit 0 drops Echoes scale. A CINF part that does not parse is replaced by
//! a fixed sample of the game.
use libfuzzer_sys::fuzz_target;
use retro_anim::cinf::Cinf;
use retro_anim::convert::{convert_character, convert_cskr, ConvertOptions};
use retro_anim::cskr::Cskr;
use retro_anim::{Anim, DecodeMode, Game};

const MP1_CINF: &[u8] = include_bytes!("../../samples/v2_mf_smooth.cinf");
const MP2_CINF: &[u8] = include_bytes!("../../tests-data/vectors-echoes/v2_scale.cinf");

fn other(game: Game) -> Game {
    match game {
        Game::Mp1 => Game::Mp2,
        Game::Mp2 => Game::Mp1,
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((head, rest)) = data.split_first_chunk::<5>() else {
        return;
    };
    let n = usize::from(u16::from_le_bytes([head[0], head[1]])).min(rest.len());
    let opts = ConvertOptions {
        drop_scale: head[4] & 1 != 0,
        evnt_id: 0,
    };
    let (anim_bytes, rest) = rest.split_at(n);
    let m = usize::from(u16::from_le_bytes([head[2], head[3]])).min(rest.len());
    let (cskr_bytes, cinf_bytes) = rest.split_at(m);
    for game in Game::ALL {
        let Ok(anim) = Anim::parse(anim_bytes, game) else {
            continue;
        };
        let fixed = match game {
            Game::Mp1 => MP1_CINF,
            Game::Mp2 => MP2_CINF,
        };
        let Ok(cinf) = Cinf::parse(cinf_bytes, game).or_else(|_| Cinf::parse(fixed, game)) else {
            continue;
        };
        let to = other(game);
        let Ok(c) = convert_character(&cinf, std::slice::from_ref(&anim), to, &opts) else {
            continue;
        };
        let cinf_out = c.cinf.value.write();
        let again = Cinf::parse(&cinf_out, to).expect("a converted skeleton parses");
        assert_eq!(again.write(), cinf_out);
        if let Ok(skin) = Cskr::parse(cskr_bytes, game) {
            if let Ok(s) = convert_cskr(&skin, &c.bone_map) {
                let out = s.value.write();
                let parsed = Cskr::parse(&out, to).expect("a converted skin parses");
                assert_eq!(parsed.write(), out);
            }
        }
        let Some(Ok(a)) = c.anims.first() else {
            continue;
        };
        let bytes = a.value.write();
        let parsed = Anim::parse(&bytes, to).expect("a converted animation parses");
        assert_eq!(parsed.write(), bytes);
        let src = anim.decode(DecodeMode::Engine).expect("it decoded to convert");
        let dst = parsed.decode(DecodeMode::Engine).expect("a converted animation decodes");
        assert_eq!(src.frames, dst.frames);
        // Back to the source game (scale, if any, is gone by now).
        let back = convert_character(&again, &[parsed], game, &opts).expect("the skeleton goes back");
        if let Some(Err(e)) = back.anims.first() {
            panic!("a converted animation does not convert back: {e}");
        }
    }
});
