//! How close an encoded file is to its input, as the engine decodes and samples it at every
//! original frame.

use super::EncodeReport;
use crate::anim::{Anim, DecodeMode};
use crate::animation::{Animation, Channel};
use crate::cinf::Cinf;
use crate::error::{Error, Result};
use crate::math::{Quat, Vec3};
use crate::pose::{pose, PoseMode};
use crate::sample::{sample_channel, Interpolation, KeyPair};

/// The error in degrees of showing `shown` (a key or blend as the engine decodes it) for `want`:
/// the angle between the two rotations (sign-blind), where a `shown` longer than 1 and than
/// `want` (a key whose w the engine clamped to 0) also counts that extra length: the engine
/// composes keys as they are, so it scales everything below the bone by |shown|², and that
/// counts as the angle that moves a point one unit away as far (|shown|² − 1 radians, to first
/// order). Shorter lengths are f32 rounding, or an input's own length, and do not count.
///
/// Computed as 4·atan2(|s − w|, |s + w|), which stays exact for equal keys where acos of a dot
/// product would not; for unit quaternions it is exactly the angle between the rotations.
pub fn rotation_error_deg(shown: Quat, want: Quat) -> f64 {
    let a = shown.map(f64::from);
    let b = want.map(f64::from);
    let na2: f64 = a.iter().map(|v| v * v).sum();
    let nb2: f64 = b.iter().map(|v| v * v).sum();
    if !(na2 > 0.0 && nb2 > 0.0 && na2.is_finite() && nb2.is_finite()) {
        return 180.0;
    }
    // `shown` to its direction, or to its length over max(1, |want|) when that is above 1;
    // `want` to its direction.
    let fa = 1.0 / na2.sqrt().min(nb2.sqrt().max(1.0));
    let fb = 1.0 / nb2.sqrt();
    let d: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
    let s = if d < 0.0 { -fb } else { fb };
    let (mut diff, mut sum) = (0.0, 0.0);
    for (x, y) in a.iter().zip(&b) {
        let (x, y) = (x * fa, s * y);
        diff += (x - y) * (x - y);
        sum += (x + y) * (x + y);
    }
    4.0 * diff.sqrt().atan2(sum.sqrt()).to_degrees()
}

/// How the distance between two translations (or two scales) is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VectorNorm {
    /// The Euclidean distance.
    #[default]
    Euclidean,
    /// The largest per-component difference: the measure of metaforce comparisons, looser than
    /// the Euclidean one by up to √3, so the same budget gives smaller files.
    Component,
}

impl VectorNorm {
    /// Every norm, the default first.
    pub const ALL: [VectorNorm; 2] = [VectorNorm::Euclidean, VectorNorm::Component];

    /// The distance between `a` and `b`.
    pub fn distance(self, a: Vec3, b: Vec3) -> f64 {
        let d = a.iter().zip(&b).map(|(x, y)| f64::from(*x) - f64::from(*y));
        match self {
            VectorNorm::Euclidean => d.map(|v| v * v).sum::<f64>().sqrt(),
            VectorNorm::Component => d.map(f64::abs).fold(0.0, f64::max),
        }
    }

    /// The half-width of the largest axis-aligned box around a point whose every point is
    /// within `budget`.
    pub(crate) fn box_half_width(self, budget: f64) -> f64 {
        match self {
            VectorNorm::Euclidean => budget / 3f64.sqrt(),
            VectorNorm::Component => budget,
        }
    }

    /// The lowercase name the CLI and the Python package use.
    pub fn name(self) -> &'static str {
        match self {
            VectorNorm::Euclidean => "euclidean",
            VectorNorm::Component => "component",
        }
    }

    /// One line on what the norm measures, for help texts.
    pub fn description(self) -> &'static str {
        match self {
            VectorNorm::Euclidean => "the distance",
            VectorNorm::Component => {
                "the largest per-component difference (as metaforce comparisons measure; looser, so smaller files)"
            }
        }
    }

    /// The norm of a [`name`](Self::name).
    pub fn from_name(name: &str) -> Option<VectorNorm> {
        VectorNorm::ALL.into_iter().find(|n| n.name() == name)
    }
}

/// The engine's time → key mapping of version 2 (spec §4.3) for non-decreasing times: the walk
/// from the start always passes the keys the previous call passed, so it resumes there.
pub(crate) struct Walker<'a> {
    frames: &'a [u32],
    interval: f32,
    last_frame: u32,
    prior_key: usize,
    last_ts: f32,
}

impl<'a> Walker<'a> {
    pub(crate) fn new(frames: &'a [u32], duration: f32, interval: f32) -> Self {
        Walker {
            frames,
            interval,
            last_frame: (0.5f32 + duration / interval) as u32,
            prior_key: 0,
            last_ts: f32::NEG_INFINITY,
        }
    }

    /// The same result as [`crate::sample::locate`] on a version 2 animation.
    pub(crate) fn locate(&mut self, ts: f32) -> KeyPair {
        let frames = self.frames;
        if frames.len() < 2 {
            return KeyPair {
                prior: 0,
                next: 0,
                t: 0.0,
            };
        }
        if ts < self.last_ts || ts.is_nan() {
            self.prior_key = 0;
        }
        self.last_ts = ts;
        let interval = self.interval;
        while self.prior_key + 2 < frames.len() {
            let next = frames[self.prior_key + 1];
            if ts > next as f32 * interval && next < self.last_frame {
                self.prior_key += 1;
            } else {
                break;
            }
        }
        let prior = frames[self.prior_key];
        let next = frames[self.prior_key + 1];
        let t = ((ts / interval - prior as f32) / (next.wrapping_sub(prior)) as f32).min(1.0);
        KeyPair {
            prior: self.prior_key,
            next: self.prior_key + 1,
            t,
        }
    }
}

/// A measurement with where its largest errors are.
pub(crate) struct Measured {
    pub(crate) report: EncodeReport,
    /// (bone, frame) of the largest rotation error.
    pub(crate) worst_rotation: (u32, u32),
    /// (bone, frame) of the largest translation error.
    pub(crate) worst_translation: (u32, u32),
    /// (bone, frame) of the largest scale error.
    pub(crate) worst_scale: (u32, u32),
}

/// A running largest and mean error, with where the largest is.
#[derive(Default)]
struct Tally {
    max: f64,
    sum: f64,
    n: usize,
    at: (u32, u32),
}

impl Tally {
    fn add(&mut self, e: f64, at: (u32, u32)) {
        if e > self.max {
            self.max = e;
            self.at = at;
        }
        self.sum += e;
        self.n += 1;
    }

    fn mean(&self) -> f64 {
        if self.n > 0 {
            self.sum / self.n as f64
        } else {
            0.0
        }
    }
}

/// Measures an encoded file against the original keys, as the engine decodes and samples it,
/// with translation and scale errors in `norm`.
pub fn measure(
    original: &Animation,
    encoded: &Anim,
    skeleton: Option<&Cinf>,
    norm: VectorNorm,
) -> Result<EncodeReport> {
    measure_detail(original, encoded, skeleton, norm).map(|m| m.report)
}

pub(crate) fn measure_detail(
    original: &Animation,
    encoded: &Anim,
    skeleton: Option<&Cinf>,
    norm: VectorNorm,
) -> Result<Measured> {
    let dec = encoded.decode(DecodeMode::Engine)?;
    let mut index = [usize::MAX; 256];
    for (i, c) in dec.channels.iter().enumerate().rev() {
        index[(c.bone_id & 0xFF) as usize] = i;
    }
    let mut lookup = Vec::with_capacity(original.channels.len());
    for c in &original.channels {
        let found = (c.bone_id < 256)
            .then(|| index[c.bone_id as usize])
            .filter(|&i| i != usize::MAX && dec.channels[i].bone_id == c.bone_id);
        let Some(i) = found else {
            return Err(Error::InvalidInput(format!(
                "bone {} is missing from the encoded file",
                c.bone_id
            )));
        };
        lookup.push(i);
    }
    let (mut rot, mut trans, mut scale) = (Tally::default(), Tally::default(), Tally::default());
    let mut max_m: Option<f64> = skeleton.map(|_| 0.0);
    let mut walker = Walker::new(&dec.frames, dec.duration, dec.interval);
    let v2 = dec.format_version == 2;
    for (fi, &f) in original.frames.iter().enumerate() {
        let ts = f as f32 * original.interval;
        let kp = if v2 {
            walker.locate(ts)
        } else {
            crate::sample::locate(&dec, ts)
        };
        for (c, &di) in original.channels.iter().zip(&lookup) {
            let s = sample_channel(
                dec.format_version,
                &dec.channels[di],
                kp,
                Interpolation::Engine,
            );
            let at = (c.bone_id, f);
            rot.add(rotation_error_deg(s.rotation, c.rotations[fi]), at);
            if let Some(t) = &c.translations {
                trans.add(norm.distance(s.translation.unwrap_or([0.0; 3]), t[fi]), at);
            }
            if let Some(t) = &c.scales {
                // Without a scale block the engine's scale is 1.
                scale.add(norm.distance(s.scale.unwrap_or([1.0; 3]), t[fi]), at);
            }
        }
        if let (Some(cinf), Some(m)) = (skeleton, max_m.as_mut()) {
            // Both ways the game shows it: with bone 3 as root motion and with it applied.
            for mode in [PoseMode::Engine, PoseMode::Baked] {
                let want = pose_at_key(original, cinf, fi, mode);
                let have = pose(&dec, cinf, ts, mode, Interpolation::Engine);
                for (a, b) in want.iter().zip(&have) {
                    *m = m.max(
                        VectorNorm::Euclidean.distance(a.model_translation, b.model_translation),
                    );
                }
            }
        }
    }
    let bytes = encoded.write().len();
    let has_scale = original.channels.iter().any(|c| c.scales.is_some());
    let (bits_per_key, rd, tm, sm) = match encoded {
        Anim::V2(v) => (
            v.bits_per_key(),
            Some(v.rotation_divisor),
            Some(v.translation_multiplier),
            (v.game == crate::Game::Mp2 && has_scale).then_some(v.scale_multiplier),
        ),
        Anim::V0(v) => (v.bits_per_frame(), None, None, None),
    };
    Ok(Measured {
        report: EncodeReport {
            max_rotation_error_deg: rot.max,
            mean_rotation_error_deg: rot.mean(),
            max_translation_error: trans.max,
            mean_translation_error: trans.mean(),
            max_scale_error: has_scale.then_some(scale.max),
            mean_scale_error: has_scale.then(|| scale.mean()),
            max_model_position_error: max_m,
            bytes,
            bits_per_key,
            frames_kept: dec.frames.len(),
            frames_total: original.frames.len(),
            rotation_divisor: rd,
            translation_multiplier: tm,
            scale_multiplier: sm,
            vector_norm: norm,
            notes: Vec::new(),
        },
        worst_rotation: rot.at,
        worst_translation: trans.at,
        worst_scale: scale.at,
    })
}

/// The original animation's pose at one of its own keys (no interpolation involved).
fn pose_at_key(
    a: &Animation,
    cinf: &Cinf,
    key: usize,
    mode: PoseMode,
) -> Vec<crate::pose::BonePose> {
    let single = Animation {
        game: a.game,
        format_version: a.format_version,
        duration: 0.0,
        interval: a.interval,
        root_bone_id: a.root_bone_id,
        evnt_id: a.evnt_id,
        looping: a.looping,
        frames: vec![0],
        channels: a
            .channels
            .iter()
            .map(|c| Channel {
                bone_id: c.bone_id,
                rotations: vec![c.rotations[key]],
                translations: c.translations.as_ref().map(|t| vec![t[key]]),
                scales: c.scales.as_ref().map(|t| vec![t[key]]),
                ..Channel::default()
            })
            .collect(),
    };
    pose(&single, cinf, 0.0, mode, Interpolation::Engine)
}
