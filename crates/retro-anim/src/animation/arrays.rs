//! An animation's keys as dense, channel-major arrays: the layout numpy, GPU buffers and other
//! array code want, and the way back.

use super::{Animation, Channel};
use crate::error::{Error, Result};

/// The keys of an [`Animation`] as flat channel-major arrays: channel `c`'s key `k` is row
/// `c × keys + k` of each. Tracks a channel lacks are NaN rows (floats) or zero rows
/// (integers), with a flag per channel saying which it has.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct KeyArrays {
    /// Keys per channel.
    pub keys: usize,
    /// The bone of each channel.
    pub bone_ids: Vec<u32>,
    /// (channels, keys, 4): local rotations, w first.
    pub rotations: Vec<f32>,
    /// (channels, keys, 3): local translations.
    pub translations: Vec<f32>,
    /// (channels, keys, 3): scales (MP2); `None` when no channel has any.
    pub scales: Option<Vec<f32>>,
    /// Per channel: whether it has a rotation track (an MP2 version 2 channel may not; its
    /// rotations are then the identity).
    pub has_rotation: Vec<bool>,
    /// Per channel: whether it has translation keys.
    pub has_translation: Vec<bool>,
    /// Per channel: whether it has scale keys.
    pub has_scale: Vec<bool>,
    /// (channels, keys, 4): version 2's rotation accumulators X, Y, Z and the w sign bit, when
    /// the animation carries them.
    pub rotation_ints: Option<Vec<i16>>,
    /// (channels, keys, 3): version 2's translation accumulators.
    pub translation_ints: Option<Vec<i16>>,
    /// (channels, keys, 3): version 2's scale accumulators (MP2, when a channel has scales).
    pub scale_ints: Option<Vec<i16>>,
}

/// Appends `k` rows of `N` values, `fill` where the track is missing or short.
fn rows<T: Copy, const N: usize>(out: &mut Vec<T>, track: Option<&[[T; N]]>, k: usize, fill: T) {
    let start = out.len();
    if let Some(t) = track {
        out.extend(t.iter().take(k).flatten());
    }
    out.resize(start + k * N, fill);
}

/// Channel `c`'s rows of a (channels, k, N) buffer as keys.
fn keys_of<T: Copy + Default, const N: usize>(buf: &[T], c: usize, k: usize) -> Vec<[T; N]> {
    buf[c * k * N..(c + 1) * k * N]
        .chunks_exact(N)
        .map(|r| core::array::from_fn(|i| r[i]))
        .collect()
}

impl KeyArrays {
    /// The arrays of `a`'s keys.
    pub fn of(a: &Animation) -> Self {
        let (c, k) = (a.channels.len(), a.key_count());
        let ints = a.channels.iter().any(|ch| ch.rotation_ints.is_some());
        let scaled = a.channels.iter().any(|ch| ch.scales.is_some());
        let size = |on: bool, n: usize| if on { c * k * n } else { 0 };
        let mut out = KeyArrays {
            keys: k,
            bone_ids: a.channels.iter().map(|ch| ch.bone_id).collect(),
            rotations: Vec::with_capacity(c * k * 4),
            translations: Vec::with_capacity(c * k * 3),
            has_rotation: Vec::with_capacity(c),
            has_translation: Vec::with_capacity(c),
            has_scale: Vec::with_capacity(c),
            ..KeyArrays::default()
        };
        let mut sc = Vec::with_capacity(size(scaled, 3));
        let mut ri = Vec::with_capacity(size(ints, 4));
        let mut ti = Vec::with_capacity(size(ints, 3));
        let mut si = Vec::with_capacity(size(ints && scaled, 3));
        for ch in &a.channels {
            rows(&mut out.rotations, Some(&ch.rotations), k, f32::NAN);
            rows(
                &mut out.translations,
                ch.translations.as_deref(),
                k,
                f32::NAN,
            );
            if scaled {
                rows(&mut sc, ch.scales.as_deref(), k, f32::NAN);
            }
            // Version 0 stores no integers: every channel has its rotation track there.
            out.has_rotation
                .push(!ints || ch.rotation_ints.is_some() || a.format_version == 0);
            out.has_translation.push(ch.translations.is_some());
            out.has_scale.push(ch.scales.is_some());
            if ints {
                rows(&mut ri, ch.rotation_ints.as_deref(), k, 0);
                rows(&mut ti, ch.translation_ints.as_deref(), k, 0);
                if scaled {
                    rows(&mut si, ch.scale_ints.as_deref(), k, 0);
                }
            }
        }
        out.scales = scaled.then_some(sc);
        if ints {
            out.rotation_ints = Some(ri);
            out.translation_ints = Some(ti);
            out.scale_ints = scaled.then_some(si);
        }
        out
    }

    /// Number of channels.
    pub fn channel_count(&self) -> usize {
        self.bone_ids.len()
    }

    /// Per channel of a (channels, rows, N) float buffer: whether any of its values is a
    /// number (all-NaN rows mean "no such track").
    pub fn channels_with_values(buf: &[f32], channels: usize) -> Vec<bool> {
        let per = buf.len().checked_div(channels).unwrap_or(0);
        (0..channels)
            .map(|c| buf[c * per..(c + 1) * per].iter().any(|v| !v.is_nan()))
            .collect()
    }

    /// The channels these arrays hold; an error naming the first array whose length does not
    /// fit the channel and key counts.
    pub fn to_channels(&self) -> Result<Vec<Channel>> {
        let (c, k) = (self.channel_count(), self.keys);
        let fits = |what: &str, len: usize, n: usize| {
            let need = c.checked_mul(k).and_then(|x| x.checked_mul(n));
            if need == Some(len) {
                Ok(())
            } else {
                Err(Error::InvalidInput(format!(
                    "{what}: {len} values, but {c} channels × {k} keys need {n} each"
                )))
            }
        };
        fits("rotations", self.rotations.len(), 4)?;
        fits("translations", self.translations.len(), 3)?;
        for (what, flags) in [
            ("has_rotation", &self.has_rotation),
            ("has_translation", &self.has_translation),
            ("has_scale", &self.has_scale),
        ] {
            if flags.len() != c {
                return Err(Error::InvalidInput(format!(
                    "{what}: {} flags for {c} channels",
                    flags.len()
                )));
            }
        }
        let vec3 = |v: &Option<Vec<f32>>, what| v.as_ref().map(|v| fits(what, v.len(), 3));
        let int = |v: &Option<Vec<i16>>, what, n| v.as_ref().map(|v| fits(what, v.len(), n));
        vec3(&self.scales, "scales").transpose()?;
        int(&self.rotation_ints, "rotation_ints", 4).transpose()?;
        int(&self.translation_ints, "translation_ints", 3).transpose()?;
        int(&self.scale_ints, "scale_ints", 3).transpose()?;
        Ok((0..c)
            .map(|i| {
                let (r, t, s) = (
                    self.has_rotation[i],
                    self.has_translation[i],
                    self.has_scale[i],
                );
                Channel {
                    bone_id: self.bone_ids[i],
                    rotations: keys_of(&self.rotations, i, k),
                    translations: t.then(|| keys_of(&self.translations, i, k)),
                    scales: self.scales.as_ref().filter(|_| s).map(|v| keys_of(v, i, k)),
                    rotation_ints: self
                        .rotation_ints
                        .as_ref()
                        .filter(|_| r)
                        .map(|v| keys_of(v, i, k)),
                    translation_ints: self
                        .translation_ints
                        .as_ref()
                        .filter(|_| t)
                        .map(|v| keys_of(v, i, k)),
                    scale_ints: self
                        .scale_ints
                        .as_ref()
                        .filter(|_| s)
                        .map(|v| keys_of(v, i, k)),
                }
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::Game;

    fn mixed() -> Animation {
        let k = 3;
        let q = |i: i16| [1.0, 0.0, 0.0, f32::from(i) * 0.1];
        Animation {
            game: Game::Mp2,
            frames: vec![0, 2, 5],
            channels: vec![
                Channel {
                    bone_id: 0,
                    rotations: (0..k).map(q).collect(),
                    translations: Some(vec![[1.0, 2.0, 3.0]; 3]),
                    scales: Some(vec![[1.0, 1.5, 2.0]; 3]),
                    rotation_ints: Some(vec![[1, 2, 3, 0]; 3]),
                    translation_ints: Some(vec![[4, 5, 6]; 3]),
                    scale_ints: Some(vec![[7, 8, 9]; 3]),
                },
                // No rotation track (MP2): identity rotations, no rotation integers.
                Channel {
                    bone_id: 7,
                    rotations: vec![[1.0, 0.0, 0.0, 0.0]; 3],
                    translation_ints: Some(vec![[0; 3]; 3]),
                    ..Channel::default()
                },
            ],
            ..Animation::default()
        }
    }

    #[test]
    fn the_arrays_give_the_channels_back() {
        let a = mixed();
        let arr = KeyArrays::of(&a);
        assert_eq!((arr.channel_count(), arr.keys), (2, 3));
        assert_eq!(arr.has_rotation, [true, false]);
        assert_eq!(arr.has_translation, [true, false]);
        assert_eq!(arr.has_scale, [true, false]);
        // Channel 1's missing tracks are NaN (floats) and zero (integers) rows.
        assert!(arr.translations[9..].iter().all(|v| v.is_nan()));
        assert!(arr.scales.as_ref().unwrap()[9..].iter().all(|v| v.is_nan()));
        assert_eq!(arr.scale_ints.as_ref().unwrap()[9..], [0; 9]);
        assert_eq!(arr.rotations[4 * 2 + 3], 0.2);
        let back = arr.to_channels().unwrap();
        let mut want = a.channels.clone();
        // The second channel's translation integers have no translation track to belong to.
        want[1].translation_ints = None;
        assert_eq!(back, want);
    }

    #[test]
    fn short_tracks_are_padded_and_wrong_lengths_refused() {
        let mut a = mixed();
        a.channels[0].translations = Some(vec![[1.0; 3]]);
        let arr = KeyArrays::of(&a);
        assert_eq!(arr.translations.len(), 2 * 3 * 3);
        assert!(arr.translations[3..9].iter().all(|v| v.is_nan()));
        let mut bad = arr.clone();
        bad.rotations.pop();
        let e = bad.to_channels().unwrap_err().to_string();
        assert!(e.contains("rotations: 23 values"), "{e}");
        let mut bad = arr;
        bad.has_scale.push(true);
        let e = bad.to_channels().unwrap_err().to_string();
        assert!(e.contains("has_scale: 3 flags for 2 channels"), "{e}");
    }

    #[test]
    fn nan_rows_mark_missing_tracks() {
        let buf = [f32::NAN, f32::NAN, 1.0, f32::NAN];
        assert_eq!(KeyArrays::channels_with_values(&buf, 2), [false, true]);
        assert!(KeyArrays::channels_with_values(&[], 0).is_empty());
    }

    /// A channel with its translation and scale tracks present or not, and the integers of
    /// every float track it has when `ints` (as in a decoded version 2 file).
    fn channel(id: u32, k: usize, [t, s]: [bool; 2], ints: bool, v: f32) -> Channel {
        Channel {
            bone_id: id,
            rotations: (0..k).map(|i| [v, i as f32, 0.5, -v]).collect(),
            translations: t.then(|| vec![[v, 1.0, 2.0]; k]),
            scales: s.then(|| vec![[1.0, v, 3.0]; k]),
            rotation_ints: ints.then(|| vec![[1, 2, 3, 1]; k]),
            translation_ints: (ints && t).then(|| vec![[4, 5, 6]; k]),
            scale_ints: (ints && s).then(|| vec![[7, 8, 9]; k]),
        }
    }

    proptest::proptest! {
        /// Any mix of translation and scale tracks, with or without integers, comes back as it
        /// went in.
        #[test]
        fn every_mix_of_tracks_round_trips(
            k in 0usize..6,
            tracks in proptest::collection::vec(proptest::prelude::any::<[bool; 2]>(), 0..6),
            ints in proptest::prelude::any::<bool>(),
            v in -2.0f32..2.0,
        ) {
            let channels: Vec<Channel> = tracks
                .iter()
                .enumerate()
                .map(|(i, &t)| channel(i as u32, k, t, ints, v))
                .collect();
            let a = Animation { frames: (0..k as u32).collect(), channels, ..Animation::default() };
            let arr = KeyArrays::of(&a);
            proptest::prop_assert_eq!(arr.rotations.len(), a.channels.len() * k * 4);
            proptest::prop_assert_eq!(arr.to_channels().unwrap(), a.channels);
        }
    }
}
