//! A deterministic character-like clip of any size, for the encoder benchmark: a root (bone 3)
//! walking a circle of radius 5 (up to 10 units from the origin, so every length stays within
//! the default translation budget's 16-bit range) with a bob, limbs swinging with sums of sines at gait
//! frequencies, one joint spinning through 180° and beyond, and about 0.1° of per-frame noise.

use retro_anim::{Animation, Channel};
use test_support::axis_angle;

/// `bones` channels (ids 3, 4, ...) × `frames` keyed frames at 30 fps.
pub fn character(bones: u32, frames: u32) -> Animation {
    let mut rng = test_support::XorShift::new(0x9E37_79B9_7F4A_7C15);
    let mut noise = move || (rng.unit() - 0.5) * 0.2;
    let channels = (0..bones)
        .map(|b| {
            let ph = f64::from(b) * 0.7;
            let rotations = (0..frames)
                .map(|f| {
                    let t = f64::from(f) / 30.0;
                    if b == 5 {
                        axis_angle([0.2, 0.3, 1.0], 90.0 * t + noise())
                    } else {
                        axis_angle(
                            [(0.3 * t + ph).sin(), (0.4 * t + ph).cos(), 0.6],
                            35.0 * (7.0 * t + ph).sin() + 8.0 * (14.0 * t).sin() + noise(),
                        )
                    }
                })
                .collect();
            let translations = (b == 0 || b % 4 == 1).then(|| {
                (0..frames)
                    .map(|f| {
                        let t = f64::from(f) / 30.0;
                        if b == 0 {
                            [
                                (5.0 * (0.24 * t).sin()) as f32,
                                (5.0 * (1.0 - (0.24 * t).cos()) + 0.03 * (7.0 * t).sin()) as f32,
                                (0.9 + 0.02 * (14.0 * t).cos()) as f32,
                            ]
                        } else {
                            [0.1, (0.2 + 0.01 * (7.0 * t + ph).sin()) as f32, 0.0]
                        }
                    })
                    .collect()
            });
            Channel {
                scale_ints: None,
                scales: None,
                bone_id: 3 + b,
                rotations,
                translations,
                rotation_ints: None,
                translation_ints: None,
            }
        })
        .collect();
    Animation {
        game: retro_anim::Game::Mp1,
        format_version: 0,
        duration: (frames.max(2) - 1) as f32 / 30.0,
        interval: 1.0 / 30.0,
        root_bone_id: 3,
        evnt_id: 0,
        looping: Some(true),
        frames: (0..frames).collect(),
        channels,
    }
}
