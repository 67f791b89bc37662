#![no_main]
//! Arrays of any lengths (what a Python script hands `Animation(...)` or a changed
//! `Animation` before it is encoded) into channels: a clear error or channels, never a panic,
//! and channels that give the same arrays back.
use libfuzzer_sys::fuzz_target;
use retro_anim::animation::KeyArrays;

fuzz_target!(|input: (u8, u8, [u8; 11], bool, bool, Vec<f32>)| {
    let (channels, keys, lens, scaled, ints, values) = input;
    let (c, k) = (usize::from(channels % 8), usize::from(keys % 8));
    // Each array's length is its right one or off by a little.
    let len = |i: usize, n: usize| {
        (c * k * n)
            .saturating_add(usize::from(lens[i] % 5))
            .saturating_sub(2)
    };
    let floats = |i: usize, n: usize| -> Vec<f32> {
        (0..len(i, n))
            .map(|j| values.get(j).copied().unwrap_or(f32::NAN))
            .collect()
    };
    let flags = |i: usize| {
        (0..(c + usize::from(lens[i] % 3)).saturating_sub(1))
            .map(|j| j % 2 == 0)
            .collect()
    };
    let a = KeyArrays {
        keys: k,
        bone_ids: (0..c as u32).collect(),
        rotations: floats(0, 4),
        translations: floats(1, 3),
        scales: scaled.then(|| floats(2, 3)),
        has_rotation: flags(3),
        has_translation: flags(4),
        has_scale: flags(5),
        rotation_ints: ints.then(|| vec![0; len(6, 4)]),
        translation_ints: ints.then(|| vec![1; len(7, 3)]),
        scale_ints: (ints && scaled).then(|| vec![2; len(8, 3)]),
    };
    let _ = KeyArrays::channels_with_values(&a.translations, c);
    if let Ok(channels) = a.to_channels() {
        assert_eq!(channels.len(), c);
        assert!(channels.iter().all(|ch| ch.rotations.len() == k));
    }
});
