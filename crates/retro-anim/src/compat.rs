//! Files other tools can read. retro-data-structures 0.38.0 (the library randomizers and
//! patchers build on) cannot parse a version 2 component of 0 bits, which the engine reads as
//! "always 0" and the encoder writes for constant components; [`AnimV2::with_min_bits`] widens
//! such components without changing a single decoded value.

use crate::anim::v2::{AnimV2, KeyBlock};
use crate::anim::Anim;
use crate::bits::BitWriter;
use crate::encode::Encoded;
use crate::error::{Error, Result};

fn widen(block: &mut Option<KeyBlock>, min: u8) {
    if let Some(b) = block {
        for c in &mut b.components {
            c.bits = c.bits.max(min);
        }
    }
}

fn write_xyz(w: &mut BitWriter, block: &Option<KeyBlock>, v: &[i32; 3]) {
    if let Some(b) = block {
        for (c, &x) in b.components.iter().zip(v) {
            w.write_signed(u32::from(c.bits), x);
        }
    }
}

impl AnimV2 {
    /// The same file with every component at least `min` bits wide (deltas rewritten, so every
    /// key decodes to the same integers and floats); the scratch size keeps its distance from
    /// the engine's need. `min` must be at most 16.
    pub fn with_min_bits(&self, min: u8) -> Result<AnimV2> {
        if min > 16 {
            return Err(Error::InvalidInput(format!(
                "a minimum width of {min} bits (at most 16)"
            )));
        }
        let deltas = self.deltas()?;
        let mut out = self.clone();
        for c in &mut out.channels {
            widen(&mut c.rotation, min);
            widen(&mut c.translation, min);
            widen(&mut c.scale, min);
        }
        let mut w = BitWriter::new();
        for key in 0..self.key_count() as usize {
            for (c, d) in out.channels.iter().zip(&deltas) {
                if c.rotation.is_some() {
                    let [x, y, z, s] = d.rotation[key];
                    w.write_bits(1, s as u32);
                    write_xyz(&mut w, &c.rotation, &[x, y, z]);
                }
                if let Some(t) = &d.translation {
                    write_xyz(&mut w, &c.translation, &t[key]);
                }
                if let Some(s) = &d.scale {
                    write_xyz(&mut w, &c.scale, &s[key]);
                }
            }
        }
        out.bitstream = w.finish();
        let extra = u64::from(self.scratch_size).saturating_sub(self.scratch_need());
        out.scratch_size = u32::try_from(out.scratch_need() + extra)
            .map_err(|_| Error::InvalidInput("the file is too large".into()))?;
        Ok(out)
    }
}

impl Encoded {
    /// [`AnimV2::with_min_bits`] applied to an encoded version 2 file (a version 0 file has no
    /// widths and comes back unchanged), its bytes and report updated.
    pub fn with_min_bits(self, min: u8) -> Result<Encoded> {
        let Anim::V2(v2) = &self.anim else {
            return Ok(self);
        };
        let wide = v2.with_min_bits(min)?;
        if wide == *v2 {
            return Ok(self);
        }
        let mut report = self.report;
        report.bits_per_key = wide.bits_per_key();
        let anim = Anim::V2(wide);
        let bytes = anim.write();
        report.bytes = bytes.len();
        report.notes.push(format!(
            "components widened to at least {min} bit{}",
            if min == 1 { "" } else { "s" }
        ));
        Ok(Encoded {
            anim,
            bytes,
            report,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::encode::{encode_v2, EncodeOptions};
    use crate::{Anim, DecodeMode, Game};

    fn widths(a: &Anim) -> Vec<u8> {
        let Anim::V2(v) = a else { panic!("version 2") };
        v.channels
            .iter()
            .flat_map(|c| [c.rotation, c.translation].into_iter().flatten())
            .flat_map(|b| b.components.map(|x| x.bits))
            .collect()
    }

    #[test]
    fn widening_keeps_every_decoded_value() {
        let bytes = include_bytes!("../../../samples/v2_spec_example.anim");
        let input = Anim::parse(bytes, Game::Mp1)
            .unwrap()
            .decode(DecodeMode::Engine)
            .unwrap();
        // Constant components (bone 3's rotation x, ...) get 0 bits.
        let narrow = encode_v2(&input, &EncodeOptions::default(), None).unwrap();
        assert!(widths(&narrow.anim).contains(&0));
        let wide = narrow.clone().with_min_bits(1).unwrap();
        assert!(widths(&wide.anim).iter().all(|&b| b >= 1));
        for mode in [DecodeMode::Engine, DecodeMode::Precise] {
            assert_eq!(
                narrow.anim.decode(mode).unwrap(),
                wide.anim.decode(mode).unwrap()
            );
        }
        assert_eq!(wide.bytes, wide.anim.write());
        assert_eq!(wide.report.bytes, wide.bytes.len());
        let Anim::V2(v) = &wide.anim else { panic!() };
        assert_eq!(u64::from(v.scratch_size), v.standard_scratch_size());
        assert_eq!(wide.report.bits_per_key, v.bits_per_key());
        assert_eq!(Anim::parse(&wide.bytes, Game::Mp1).unwrap(), wide.anim);
        // Already wide enough: the same file.
        let again = wide.clone().with_min_bits(1).unwrap();
        assert_eq!(again.bytes, wide.bytes);
        assert!(v.with_min_bits(17).is_err());
    }

    /// Rotations about one axis (the other components constant, so 0 bits wide), a
    /// translation on bone 3 that moves along x only.
    fn one_axis_motion(seed: u64, bones: usize, keys: usize) -> crate::Animation {
        let mut rng = test_support::XorShift::new(seed);
        let mut rnd = move || rng.unit() as f32;
        let channels = (0..bones)
            .map(|b| {
                let speed = rnd() * 0.5;
                let axis = (rnd() * 3.0) as usize % 3;
                crate::Channel {
                    bone_id: 3 + b as u32,
                    rotations: (0..keys)
                        .map(|k| {
                            let h = speed * k as f32 * 0.5;
                            let mut q = [h.cos(), 0.0, 0.0, 0.0];
                            q[1 + axis] = h.sin();
                            q
                        })
                        .collect(),
                    translations: (b == 0)
                        .then(|| (0..keys).map(|k| [0.01 * k as f32, 0.0, 0.25]).collect()),
                    ..crate::Channel::default()
                }
            })
            .collect();
        crate::Animation {
            duration: (keys - 1) as f32 / 30.0,
            interval: 1.0 / 30.0,
            frames: (0..keys as u32).collect(),
            channels,
            ..crate::Animation::default()
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 24, ..Default::default() })]

        #[test]
        fn widening_never_changes_a_decoded_key(
            seed in proptest::prelude::any::<u64>(),
            bones in 1usize..5,
            keys in 2usize..10,
            min in 1u8..5,
        ) {
            let input = one_axis_motion(seed, bones, keys);
            let narrow = encode_v2(&input, &EncodeOptions::default(), None).unwrap();
            // The constant components were written 0 bits wide.
            proptest::prop_assert!(widths(&narrow.anim).contains(&0));
            let wide = narrow.clone().with_min_bits(min).unwrap();
            proptest::prop_assert!(widths(&wide.anim).iter().all(|&b| b >= min));
            for mode in [DecodeMode::Engine, DecodeMode::Precise] {
                proptest::prop_assert_eq!(
                    narrow.anim.decode(mode).unwrap(),
                    wide.anim.decode(mode).unwrap()
                );
            }
            proptest::prop_assert_eq!(Anim::parse(&wide.bytes, Game::Mp1).unwrap(), wide.anim);
        }
    }
}
