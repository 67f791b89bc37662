#![no_main]
//! Any bytes as an ANIM of either game, decoded both ways and posed on a skeleton through a
//! `Rig`: the CINF in the second part of the input, or a fixed sample of that game when that
//! part does not parse. Nothing may panic, and every pose lists every joint.
//!
//! Input layout: `[n: u16 LE][n bytes of ANIM][the rest: CINF]`.
use libfuzzer_sys::fuzz_target;
use retro_anim::cinf::Cinf;
use retro_anim::pose::{Interpolation, PoseMode, PoseOptions, Rig};
use retro_anim::sample::key_times;
use retro_anim::{Anim, DecodeMode, Game};

const MP1_CINF: &[u8] = include_bytes!("../../samples/v2_mf_smooth.cinf");
const MP2_CINF: &[u8] = include_bytes!("../../tests-data/vectors-echoes/v2_scale.cinf");

fn fixed(game: Game) -> Option<Cinf> {
    let bytes = match game {
        Game::Mp1 => MP1_CINF,
        Game::Mp2 => MP2_CINF,
    };
    Cinf::parse(bytes, game).ok()
}

fuzz_target!(|data: &[u8]| {
    let Some((head, rest)) = data.split_first_chunk::<2>() else {
        return;
    };
    let n = usize::from(u16::from_le_bytes(*head)).min(rest.len());
    let (anim_bytes, cinf_bytes) = rest.split_at(n);
    for game in Game::ALL {
        let Ok(anim) = Anim::parse(anim_bytes, game) else {
            continue;
        };
        let Some(cinf) = Cinf::parse(cinf_bytes, game).ok().or_else(|| fixed(game)) else {
            continue;
        };
        let rig = Rig::new(&cinf);
        let joints = rig.bone_ids().count();
        for decode in [DecodeMode::Engine, DecodeMode::Precise] {
            let Ok(a) = anim.decode(decode) else {
                continue;
            };
            // A few stored key times, both ends, between keys, and times no clip has.
            let mut times: Vec<f32> = key_times(&a).into_iter().take(6).collect();
            times.extend([
                0.0,
                a.interval * 0.5,
                a.duration * 0.5,
                a.duration,
                a.duration + a.interval,
                -1.0,
                f32::NAN,
                f32::INFINITY,
                f32::MAX,
            ]);
            for &t in &times {
                for mode in [PoseMode::Engine, PoseMode::Baked] {
                    for interpolation in [Interpolation::Engine, Interpolation::Smooth] {
                        let p = rig.pose(
                            &a,
                            t,
                            &PoseOptions {
                                mode,
                                interpolation,
                            },
                        );
                        assert_eq!(p.len(), joints);
                    }
                }
            }
        }
    }
});
