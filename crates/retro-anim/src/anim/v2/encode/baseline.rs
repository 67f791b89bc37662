//! metaforce's encoder (spec §14.1), for comparisons: rotDiv 32767, a truncating arcsine
//! quantiser, one multiplier from the largest delta, minimum width 1, every frame kept, and no
//! 16-bit range check (its files can wrap on the console).

use super::build::{build_v2, ChannelInts, Header};
use super::quantise::QRot;
use crate::anim::v2::AnimV2;
use crate::animation::Animation;
use crate::error::Result;

/// Encodes the prepared animation as metaforce's cooker does.
pub(crate) fn encode_baseline(a: &Animation, looping: bool, evnt_id: u32) -> Result<AnimV2> {
    let rot_div = 32767u32;
    let scale = f64::from(rot_div) / core::f64::consts::FRAC_PI_2;
    let mut max_delta = 0.0f64;
    for c in &a.channels {
        if let Some(t) = &c.translations {
            // The first key counts against 0.
            let mut prev = [0.0f32; 3];
            for v in t {
                for j in 0..3 {
                    max_delta = max_delta.max((f64::from(v[j]) - f64::from(prev[j])).abs());
                }
                prev = *v;
            }
        }
    }
    let mult = (max_delta / 32767.0) as f32 + f32::EPSILON;
    let channels: Vec<ChannelInts> = a
        .channels
        .iter()
        .map(|c| ChannelInts {
            bone_id: c.bone_id,
            rot: Some(
                c.rotations
                    .iter()
                    .map(|r| QRot {
                        v: [1, 2, 3].map(|j| {
                            (f64::from(r[j]).clamp(-1.0, 1.0).asin() * scale).trunc() as i32
                        }),
                        neg: r[0] < 0.0,
                    })
                    .collect(),
            ),
            trans: c.translations.as_ref().map(|t| {
                t.iter()
                    .map(|v| v.map(|x| (f64::from(x) / f64::from(mult)).trunc() as i32))
                    .collect()
            }),
            scale: None,
        })
        .collect();
    build_v2(
        &a.frames,
        &channels,
        Header {
            game: crate::Game::Mp1,
            scale_mult: 0.0,
            interval: a.interval,
            rot_div,
            mult,
            looping,
            evnt_id,
            min_bits: 1,
        },
    )
}
