//! A synthetic version 2 file of any size: smooth per-bone rotations about random axes with
//! translations, quantised with fixed widths. Shared by the benchmark and the example.

use retro_anim::anim::v2::{bitstream_words, AnimV2, ChannelDescriptor, Component, KeyBlock};
use retro_anim::bits::BitWriter;
use retro_anim::Anim;

/// Builds `bones` channels (bone ids 3, 4, ...) × `keys` keys after frame 0, every frame kept.
pub fn synthetic_v2(bones: u32, keys: u16) -> Anim {
    let mut rng = test_support::XorShift::new(0x2545_F491_4F6C_DD1D);
    let mut rnd = move || rng.next_u64();
    let k = u32::from(keys);
    let rot_bits = 8u8;
    let trans_bits = 6u8;
    let mut channels = Vec::new();
    let mut deltas: Vec<[i32; 6]> = Vec::new();
    for b in 0..bones {
        let translated = b == 0 || b % 2 == 1;
        channels.push(ChannelDescriptor {
            scale: None,
            bone_id: 3 + b,
            rotation: Some(KeyBlock {
                key_count: keys,
                components: [Component {
                    initial: 0,
                    bits: rot_bits,
                }; 3],
            }),
            translation: translated.then_some(KeyBlock {
                key_count: keys,
                components: [Component {
                    initial: 0,
                    bits: trans_bits,
                }; 3],
            }),
        });
        let r = rnd();
        deltas.push([
            (r % 61) as i32 - 30,
            ((r >> 8) % 61) as i32 - 30,
            ((r >> 16) % 61) as i32 - 30,
            ((r >> 24) % 21) as i32 - 10,
            ((r >> 32) % 21) as i32 - 10,
            ((r >> 40) % 21) as i32 - 10,
        ]);
    }
    let mut w = BitWriter::new();
    for key in 1..=k {
        // A slow sine-like swing: the delta flips sign every 100 keys, so values stay in range.
        let sign = if (key / 100) % 2 == 0 { 1 } else { -1 };
        for (c, d) in channels.iter().zip(&deltas) {
            w.write_bits(1, 0);
            for &v in &d[..3] {
                w.write_signed(u32::from(rot_bits), sign * v * 4);
            }
            if c.translation.is_some() {
                for &v in &d[3..] {
                    w.write_signed(u32::from(trans_bits), sign * v);
                }
            }
        }
    }
    let bitstream = w.finish();
    let interval = 1.0f32 / 30.0;
    let b = k + 1;
    let mut key_bitmap = vec![0u32; b.div_ceil(32) as usize];
    for i in 0..b {
        key_bitmap[(i / 32) as usize] |= 1 << (i % 32);
    }
    let mut a = AnimV2 {
        game: retro_anim::Game::Mp1,
        header_bytes: [0; 2],
        scale_multiplier: 0.0,
        scratch_size: 0,
        evnt_id: 0,
        header_word0: 1,
        duration: k as f32 * interval,
        interval,
        root_bone_id: 3,
        looping: 1,
        rotation_divisor: 32767,
        translation_multiplier: 0.001,
        header_channel_count: bones,
        header_word8: 1,
        bitmap_bit_count: b,
        key_bitmap,
        ignored_word: bones,
        channels,
        bitstream,
        trailing: Vec::new(),
    };
    debug_assert_eq!(
        a.bitstream.len() as u64,
        bitstream_words(a.bits_per_key(), u64::from(k))
    );
    a.scratch_size = (a.scratch_need() + 12) as u32;
    Anim::V2(a)
}
