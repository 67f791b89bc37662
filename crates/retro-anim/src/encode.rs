//! Encoders: float curves → game-safe version 2 (and version 0) files (spec §4, §6, §14).
//!
//! The version 2 encoder quantises against the engine's own decode (FastSinR and the w
//! reconstruction), chooses the rotation divisor and the translation multiplier from the data
//! and the error budget, uses the minimal bit width per component, and drops frames through the
//! bitmap where the engine's interpolation reproduces them within the budget. Every candidate is
//! decoded and sampled again at every original frame; the budget is an upper bound, never
//! exceeded.

use crate::anim::v0::AnimV0;
use crate::anim::v2::{AnimV2, ChannelDescriptor, Component, KeyBlock};
use crate::anim::{Anim, CharAnimTime, DecodeMode};
use crate::animation::{Animation, Channel};
use crate::bits::{signed_width, BitWriter};
use crate::cinf::Cinf;
use crate::error::{Error, Result};
use crate::math::{fast_sin_r, lerp_engine, slerp_engine, Quat, Vec3};
use crate::pose::{pose, PoseMode, ROOT_MOTION_BONE};
use crate::sample::{sample, Interpolation};

/// What to optimise for and within which bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct EncodeOptions {
    /// Largest rotation error allowed at any original frame, in degrees.
    pub max_rotation_error_deg: f64,
    /// Largest translation error allowed at any original frame, in model units.
    pub max_translation_error: f64,
    /// Keep every frame instead of dropping the ones interpolation reproduces.
    pub keep_all_frames: bool,
    /// Reproduce metaforce's encoder (spec §14.1) instead, for comparisons.
    pub baseline: bool,
    /// Largest model-space joint position error (needs a skeleton): per-bone errors add up down
    /// a chain, so the per-channel budgets are tightened until every joint is within this.
    pub max_position_error: Option<f64>,
}

impl Default for EncodeOptions {
    fn default() -> Self {
        EncodeOptions {
            max_rotation_error_deg: 0.05,
            max_translation_error: 0.0005,
            keep_all_frames: false,
            baseline: false,
            max_position_error: None,
        }
    }
}

/// How good an encode is, measured on the engine's decode sampled at every original frame.
#[derive(Debug, Clone, PartialEq)]
pub struct EncodeReport {
    /// Largest rotation error in degrees.
    pub max_rotation_error_deg: f64,
    /// Mean rotation error in degrees (over every channel and original frame).
    pub mean_rotation_error_deg: f64,
    /// Largest translation error (Euclidean distance, model units).
    pub max_translation_error: f64,
    /// Mean translation error.
    pub mean_translation_error: f64,
    /// Largest model-space joint position error, when a skeleton was given (posed both in
    /// engine mode and with bone 3 applied).
    pub max_model_position_error: Option<f64>,
    /// File size.
    pub bytes: usize,
    /// Bits per stored key row (version 2), or the float bits per frame (version 0).
    pub bits_per_key: u64,
    /// Keys kept (frame 0 included).
    pub frames_kept: usize,
    /// Original keyed frames.
    pub frames_total: usize,
    /// The rotation divisor chosen (version 2).
    pub rotation_divisor: Option<u32>,
    /// The translation multiplier chosen (version 2).
    pub translation_multiplier: Option<f32>,
    /// Notes about changes the encoder had to make (added bone 3, resampling, ...).
    pub notes: Vec<String>,
}

/// The encoded file with its report.
#[derive(Debug, Clone)]
pub struct Encoded {
    /// The file, ready to write.
    pub anim: Anim,
    /// Its bytes.
    pub bytes: Vec<u8>,
    /// How close it is to the input.
    pub report: EncodeReport,
}

/// The input, cleaned up: unit quaternions, continuous hemispheres, key 0 with w ≥ 0, bone 3
/// present with a translation.
fn prepare(input: &Animation, notes: &mut Vec<String>) -> Result<Animation> {
    if input.frames.is_empty() {
        return Err(Error::InvalidInput("the animation has no keys".into()));
    }
    if input.channels.is_empty() {
        return Err(Error::InvalidInput("the animation has no channels".into()));
    }
    if !(input.interval.is_finite() && input.interval > 0.0) {
        return Err(Error::InvalidInput(format!(
            "interval {} is not a positive number",
            input.interval
        )));
    }
    if input.frames.windows(2).any(|w| w[1] <= w[0]) {
        return Err(Error::InvalidInput(
            "frames must be strictly increasing".into(),
        ));
    }
    if input.frames[0] != 0 {
        return Err(Error::InvalidInput(
            "the first key must be at frame 0".into(),
        ));
    }
    let k = input.frames.len();
    let mut seen = [false; 100];
    let mut a = input.clone();
    if k == 1 {
        // A still pose: version 2 needs a key after frame 0, so hold the pose for one frame.
        a.frames.push(1);
        a.duration = a.interval;
        for c in &mut a.channels {
            if let Some(&r) = c.rotations.first() {
                c.rotations.push(r);
            }
            if let Some(t) = c.translations.as_mut() {
                if let Some(&v) = t.first() {
                    t.push(v);
                }
            }
        }
        notes.push("a single key: held for one frame (version 2 needs a key after frame 0)".into());
    }
    let k = a.frames.len();
    for c in &mut a.channels {
        if c.bone_id >= 100 {
            return Err(Error::InvalidInput(format!(
                "bone id {} is not below 100",
                c.bone_id
            )));
        }
        if std::mem::replace(&mut seen[c.bone_id as usize], true) {
            return Err(Error::InvalidInput(format!(
                "bone {} has two channels",
                c.bone_id
            )));
        }
        if c.rotations.len() != k || c.translations.as_ref().is_some_and(|t| t.len() != k) {
            return Err(Error::InvalidInput(format!(
                "bone {} has {} rotation keys for {k} frames",
                c.bone_id,
                c.rotations.len()
            )));
        }
        let mut prev: Option<Quat> = None;
        for (i, q) in c.rotations.iter_mut().enumerate() {
            if q.iter().any(|v| !v.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "bone {} key {i}: rotation is not finite",
                    c.bone_id
                )));
            }
            let n = q
                .iter()
                .map(|&v| f64::from(v) * f64::from(v))
                .sum::<f64>()
                .sqrt();
            // Already unit to f32 precision: keep the stored floats exactly (version 0).
            let n = if (n - 1.0).abs() < 1e-6 { 1.0 } else { n };
            if n < 1e-6 {
                return Err(Error::InvalidInput(format!(
                    "bone {} key {i}: rotation has zero length",
                    c.bone_id
                )));
            }
            let mut u = q.map(|v| (f64::from(v) / n) as f32);
            // Key 0 has no sign bit (w ≥ 0); later keys follow the previous one's hemisphere.
            let flip = match prev {
                None => u[0] < 0.0,
                Some(p) => dot(p, u) < 0.0,
            };
            if flip {
                u = u.map(|v| -v);
            }
            *q = u;
            prev = Some(u);
        }
        if let Some(t) = &c.translations {
            if t.iter().flatten().any(|v| !v.is_finite()) {
                return Err(Error::InvalidInput(format!(
                    "bone {}: translation is not finite",
                    c.bone_id
                )));
            }
        }
        c.rotation_ints = None;
        c.translation_ints = None;
    }
    match a
        .channels
        .iter_mut()
        .find(|c| c.bone_id == ROOT_MOTION_BONE)
    {
        Some(c) if c.translations.is_none() => {
            c.translations = Some(vec![[0.0; 3]; k]);
            notes.push(
                "bone 3 had no translation; added a zero one (the engine reads it for root motion)"
                    .into(),
            );
        }
        Some(_) => {}
        None => {
            a.channels.push(Channel {
                bone_id: ROOT_MOTION_BONE,
                rotations: vec![[1.0, 0.0, 0.0, 0.0]; k],
                translations: Some(vec![[0.0; 3]; k]),
                rotation_ints: None,
                translation_ints: None,
                scales: None,
                scale_ints: None,
            });
            notes.push("added a still bone 3 channel (the engine reads it for root motion)".into());
        }
    }
    Ok(a)
}

fn dot(a: Quat, b: Quat) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// Angle in degrees between two rotations (sign-blind; either may be slightly non-unit).
/// Computed as 4·atan2(|â − b̂|, |â + b̂|), which stays exact for equal keys where acos of a dot
/// product would not.
pub fn rotation_error_deg(a: Quat, b: Quat) -> f64 {
    let a64 = a.map(f64::from);
    let b64 = b.map(f64::from);
    let na = a64.iter().map(|v| v * v).sum::<f64>().sqrt();
    let nb = b64.iter().map(|v| v * v).sum::<f64>().sqrt();
    if na == 0.0 || nb == 0.0 {
        return 180.0;
    }
    let d: f64 = a64.iter().zip(&b64).map(|(x, y)| x * y).sum();
    let s = if d < 0.0 { -1.0 } else { 1.0 };
    let (mut diff, mut sum) = (0.0, 0.0);
    for (x, y) in a64.iter().zip(&b64) {
        let (x, y) = (x / na, s * y / nb);
        diff += (x - y) * (x - y);
        sum += (x + y) * (x + y);
    }
    4.0 * diff.sqrt().atan2(sum.sqrt()).to_degrees()
}

fn translation_error(a: Vec3, b: Vec3) -> f64 {
    a.iter()
        .zip(&b)
        .map(|(x, y)| (f64::from(*x) - f64::from(*y)).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// The engine's rotation step `k = f32(π/2) / f32(rotDiv)`.
fn rot_step(rot_div: u32) -> f32 {
    core::f32::consts::FRAC_PI_2 / rot_div as f32
}

fn decode_rotation(k: f32, v: [i32; 3], neg: bool) -> Quat {
    crate::anim::v2::dequantise_rotation(k, fast_sin_r, v[0] as i16, v[1] as i16, v[2] as i16, neg)
}

/// The integers whose engine decode is closest to `q` (spec §14.3: round, then search the
/// neighbours jointly, since w depends on all three). Near 180° (small w) the w rebuilt from
/// x, y, z is ill-conditioned, so the search widens there. With `prev` (the previous key's
/// decode), candidates whose decode lies in the other hemisphere are avoided: keys exactly 90°
/// apart in quaternion space (dot 0) would otherwise land at dot −0.0000 and blend the long
/// way round.
fn quantise_rotation(q: Quat, k: f32, prev: Option<Quat>) -> ([i32; 3], bool) {
    let neg = q[0] < 0.0;
    let kd = f64::from(k);
    let w = q[0].abs();
    let r: i32 = if w > 0.3 {
        1
    } else if w > 0.1 {
        2
    } else if w > 0.03 {
        4
    } else {
        7
    };
    let mut centre = [0i32; 3];
    let mut table = [[0f32; 15]; 3];
    for j in 0..3 {
        let c = q[j + 1];
        let est = (f64::from(c).clamp(-1.0, 1.0).asin() / kd).round();
        let est = est.clamp(-32767.0, 32767.0) as i32;
        // FastSinR differs from sin by up to a couple of steps: centre on the integer it maps
        // closest to the component.
        let mut bv = est;
        let mut be = f32::INFINITY;
        for v in (est - 3).max(-32767)..=(est + 3).min(32767) {
            let e = (fast_sin_r(k * v as f32) - c).abs();
            if e < be {
                be = e;
                bv = v;
            }
        }
        centre[j] = bv.clamp(-32767 + r, 32767 - r);
        for (i, slot) in table[j].iter_mut().enumerate().take((2 * r + 1) as usize) {
            *slot = fast_sin_r(k * (centre[j] - r + i as i32) as f32);
        }
    }
    let q64 = q.map(f64::from);
    let mut choice = (centre, neg);
    // Best (keeps the hemisphere, cosine of the half-angle error).
    let mut best = (false, f64::NEG_INFINITY);
    let n = (2 * r + 1) as usize;
    // Near w = 0 the sign bit is nearly free; it may be what keeps the hemisphere.
    let signs: &[bool] = if w < 0.05 { &[neg, !neg] } else { &[neg] };
    for &sign in signs {
        for (ix, &x) in table[0][..n].iter().enumerate() {
            for (iy, &y) in table[1][..n].iter().enumerate() {
                for (iz, &z) in table[2][..n].iter().enumerate() {
                    // The engine's w (spec §4.6), then the cosine of the half-angle error.
                    let ss = x * x + y * y + z * z;
                    let w32 = crate::math::sqrt_f((1.0 - ss).max(0.0));
                    let w32 = if sign { -w32 } else { w32 };
                    let keeps = prev.is_none_or(|p| dot(p, [w32, x, y, z]) >= 0.0);
                    let (w, x, y, z) = (f64::from(w32), f64::from(x), f64::from(y), f64::from(z));
                    let d = (w * q64[0] + x * q64[1] + y * q64[2] + z * q64[3]).abs()
                        / (w * w + x * x + y * y + z * z).sqrt();
                    if (keeps, d) > best {
                        best = (keeps, d);
                        choice = (
                            [
                                centre[0] - r + ix as i32,
                                centre[1] - r + iy as i32,
                                centre[2] - r + iz as i32,
                            ],
                            sign,
                        );
                    }
                }
            }
        }
    }
    choice
}

fn quantise_translation(t: Vec3, mult: f32) -> [i32; 3] {
    t.map(|c| {
        let est = (f64::from(c) / f64::from(mult))
            .round()
            .clamp(-32767.0, 32767.0) as i32;
        let mut bv = est;
        let mut be = f32::INFINITY;
        for v in (est - 1).max(-32767)..=(est + 1).min(32767) {
            let e = (v as f32 * mult - c).abs();
            if e < be {
                be = e;
                bv = v;
            }
        }
        bv
    })
}

/// One channel's quantised keys (every input frame), and their engine decode.
struct QChannel {
    bone_id: u32,
    rot: Vec<([i32; 3], bool)>,
    rot_decoded: Vec<Quat>,
    trans: Option<Vec<[i32; 3]>>,
    trans_decoded: Option<Vec<Vec3>>,
}

/// One channel's rotation integers and their engine decode, key by key (each key's search
/// knows the previous key's decode, to keep the hemisphere).
type QRotations = (Vec<([i32; 3], bool)>, Vec<Quat>);

fn quantise_rotations(rotations: &[Quat], k: f32) -> QRotations {
    let mut rot = Vec::with_capacity(rotations.len());
    let mut decoded: Vec<Quat> = Vec::with_capacity(rotations.len());
    for &q in rotations {
        let (v, n) = quantise_rotation(q, k, decoded.last().copied());
        rot.push((v, n));
        decoded.push(decode_rotation(k, v, n));
    }
    (rot, decoded)
}

fn quantise_all(a: &Animation, rot_div: u32, mult: f32) -> Vec<QChannel> {
    let k = rot_step(rot_div);
    a.channels
        .iter()
        .map(|c| {
            let (rot, rot_decoded) = quantise_rotations(&c.rotations, k);
            let trans: Option<Vec<[i32; 3]>> = c
                .translations
                .as_ref()
                .map(|t| t.iter().map(|&v| quantise_translation(v, mult)).collect());
            let trans_decoded = trans
                .as_ref()
                .map(|t| t.iter().map(|v| v.map(|x| x as f32 * mult)).collect());
            QChannel {
                bone_id: c.bone_id,
                rot,
                rot_decoded,
                trans,
                trans_decoded,
            }
        })
        .collect()
}

/// Largest quantisation error over every key (before any frame is dropped).
fn quantisation_error(a: &Animation, q: &[QChannel]) -> (f64, f64) {
    let mut r: f64 = 0.0;
    let mut t: f64 = 0.0;
    for (c, qc) in a.channels.iter().zip(q) {
        for (orig, dec) in c.rotations.iter().zip(&qc.rot_decoded) {
            r = r.max(rotation_error_deg(*orig, *dec));
        }
        if let (Some(o), Some(d)) = (&c.translations, &qc.trans_decoded) {
            for (a, b) in o.iter().zip(d) {
                t = t.max(translation_error(*a, *b));
            }
        }
    }
    (r, t)
}

/// The largest rotation divisor that keeps every integer within ±32767.
fn max_rot_div(a: &Animation) -> u32 {
    let m = a
        .channels
        .iter()
        .flat_map(|c| {
            c.rotations
                .iter()
                .flat_map(|q| q[1..].iter().map(|v| v.abs()))
        })
        .fold(0.0f32, f32::max)
        .min(1.0);
    if m <= 1e-6 {
        return 1 << 22;
    }
    // A small margin so that the engine-side search around the estimate stays in range.
    let limit = 32760.0 * core::f64::consts::FRAC_PI_2 / f64::from(m).asin();
    limit.clamp(64.0, f64::from(1u32 << 22)) as u32
}

/// The smallest rotation divisor (fewest bits) whose quantisation error fits `budget`.
fn choose_rot_div(a: &Animation, budget: f64) -> Option<u32> {
    let hi = max_rot_div(a);
    // Only the rotations depend on the divisor: translations are not quantised here.
    let fits = |d: u32| {
        let k = rot_step(d);
        a.channels.iter().all(|c| {
            let (_, decoded) = quantise_rotations(&c.rotations, k);
            c.rotations
                .iter()
                .zip(&decoded)
                .all(|(orig, dec)| rotation_error_deg(*orig, *dec) <= budget)
        })
    };
    if !fits(hi) {
        return None;
    }
    let (mut lo, mut hi) = (64u32, hi);
    if fits(lo) {
        return Some(lo);
    }
    // Error falls roughly as 1/rotDiv: bisect in log space.
    while hi - lo > (hi / 64).max(1) {
        let mid = ((f64::from(lo) * f64::from(hi)).sqrt()) as u32;
        let mid = mid.clamp(lo + 1, hi - 1);
        if fits(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The translation multiplier: coarse enough that every absolute value fits s16, fine enough
/// that rounding stays within `budget`.
fn choose_trans_mult(a: &Animation, budget: f64) -> f32 {
    let maxabs = a
        .channels
        .iter()
        .filter_map(|c| c.translations.as_ref())
        .flat_map(|t| t.iter().flatten().map(|v| v.abs()))
        .fold(0.0f32, f32::max);
    let floor = f64::from(maxabs) / 32766.0;
    // Half a step per component, so the Euclidean error is at most √3/2 steps.
    let from_budget = 2.0 * budget / 3f64.sqrt();
    let m = floor.max(from_budget);
    if m > 0.0 && m.is_finite() {
        m as f32
    } else {
        1.0
    }
}

/// The engine's blend factor for a sample at frame `f` between stored frames `p` and `n`.
fn blend_t(f: u32, p: u32, n: u32, interval: f32) -> f32 {
    let ts = f as f32 * interval;
    ((ts / interval - p as f32) / (n - p) as f32).min(1.0)
}

/// Whether the engine's interpolation between keys `i` and `j` reproduces every key between.
fn segment_ok(a: &Animation, q: &[QChannel], i: usize, j: usize, br: f64, bt: f64) -> bool {
    let (p, n) = (a.frames[i], a.frames[j]);
    for (c, qc) in a.channels.iter().zip(q) {
        let (ra, rb) = (qc.rot_decoded[i], qc.rot_decoded[j]);
        if dot(ra, rb) < 0.0 {
            return false;
        }
        for f in i + 1..j {
            let t = blend_t(a.frames[f], p, n, a.interval);
            if rotation_error_deg(slerp_engine(ra, rb, t), c.rotations[f]) > br {
                return false;
            }
            if let (Some(o), Some(d)) = (&c.translations, &qc.trans_decoded) {
                if translation_error(lerp_engine(d[i], d[j], t), o[f]) > bt {
                    return false;
                }
            }
        }
    }
    true
}

/// Greedy frame selection: from each kept key, jump as far as interpolation allows.
fn select_frames(a: &Animation, q: &[QChannel], br: f64, bt: f64, keep_all: bool) -> Vec<usize> {
    let k = a.frames.len();
    if keep_all || k <= 2 {
        return (0..k).collect();
    }
    let mut kept = vec![0usize];
    let mut i = 0;
    while i < k - 1 {
        let mut j = i + 1;
        while j + 1 < k && segment_ok(a, q, i, j + 1, br, bt) {
            j += 1;
        }
        kept.push(j);
        i = j;
    }
    kept
}

fn component_bits(deltas: impl Iterator<Item = i32>, min: u32) -> u8 {
    deltas.map(signed_width).max().unwrap_or(0).max(min).min(32) as u8
}

/// Assembles a version 2 file from quantised keys at the kept key indices.
#[allow(clippy::too_many_arguments)]
fn build_v2(
    a: &Animation,
    q: &[QChannel],
    kept: &[usize],
    rot_div: u32,
    mult: f32,
    min_bits: u32,
    looping: bool,
    evnt_id: u32,
) -> Result<AnimV2> {
    let k = kept.len() - 1;
    let key_count = u16::try_from(k).map_err(|_| {
        Error::InvalidInput(format!(
            "{k} keys after frame 0; version 2 holds at most 65535"
        ))
    })?;
    if k == 0 {
        return Err(Error::InvalidInput(
            "version 2 needs at least one key after frame 0".into(),
        ));
    }
    let last = a.frames[kept[k]];
    let interval = a.interval;
    let mut channels = Vec::with_capacity(q.len());
    let mut widths: Vec<([u8; 3], Option<[u8; 3]>)> = Vec::with_capacity(q.len());
    for qc in q {
        let rot_bits: [u8; 3] = core::array::from_fn(|j| {
            component_bits(
                kept.windows(2)
                    .map(|w| qc.rot[w[1]].0[j] - qc.rot[w[0]].0[j]),
                min_bits,
            )
        });
        let init = qc.rot[0].0;
        let tr = qc.trans.as_ref().map(|t| {
            let bits: [u8; 3] = core::array::from_fn(|j| {
                component_bits(kept.windows(2).map(|w| t[w[1]][j] - t[w[0]][j]), min_bits)
            });
            (bits, t[0])
        });
        channels.push(ChannelDescriptor {
            scale: None,
            bone_id: qc.bone_id,
            rotation: Some(KeyBlock {
                key_count,
                components: core::array::from_fn(|j| Component {
                    initial: init[j] as i16,
                    bits: rot_bits[j],
                }),
            }),
            translation: tr.map(|(bits, init)| KeyBlock {
                key_count,
                components: core::array::from_fn(|j| Component {
                    initial: init[j] as i16,
                    bits: bits[j],
                }),
            }),
        });
        widths.push((rot_bits, tr.map(|t| t.0)));
    }
    let mut w = BitWriter::new();
    for pair in kept.windows(2) {
        let (prev, cur) = (pair[0], pair[1]);
        for (qc, (rb, tb)) in q.iter().zip(&widths) {
            let (v, neg) = qc.rot[cur];
            w.write_bits(1, u32::from(neg));
            for j in 0..3 {
                w.write_signed(u32::from(rb[j]), v[j] - qc.rot[prev].0[j]);
            }
            if let (Some(t), Some(tb)) = (&qc.trans, tb) {
                for j in 0..3 {
                    w.write_signed(u32::from(tb[j]), t[cur][j] - t[prev][j]);
                }
            }
        }
    }
    let bitstream = w.finish();
    let b = last + 1;
    let mut key_bitmap = vec![0u32; b.div_ceil(32) as usize];
    for &i in kept {
        let f = a.frames[i];
        key_bitmap[(f / 32) as usize] |= 1 << (f % 32);
    }
    let n = channels.len() as u32;
    let mut v2 = AnimV2 {
        game: crate::Game::Mp1,
        header_bytes: [0; 2],
        scale_multiplier: 0.0,
        scratch_size: 0,
        evnt_id,
        header_word0: 1,
        duration: last as f32 * interval,
        interval,
        root_bone_id: ROOT_MOTION_BONE,
        looping: u32::from(looping),
        rotation_divisor: rot_div,
        translation_multiplier: mult,
        header_channel_count: n,
        header_word8: 1,
        bitmap_bit_count: b,
        key_bitmap,
        ignored_word: n,
        channels,
        bitstream,
        trailing: Vec::new(),
    };
    // RDS's rule (spec §4.8): the byte span from the scratch word to the end, always ≥ Need.
    v2.scratch_size = u32::try_from(v2.scratch_need() + 12)
        .map_err(|_| Error::InvalidInput("the animation is too large for version 2".into()))?;
    Ok(v2)
}

/// Measures an encoded file against the original keys, as the engine decodes and samples it.
pub fn measure(
    original: &Animation,
    encoded: &Anim,
    skeleton: Option<&Cinf>,
) -> Result<EncodeReport> {
    let dec = encoded.decode(DecodeMode::Engine)?;
    let mut max_r: f64 = 0.0;
    let mut sum_r = 0.0;
    let mut n_r = 0usize;
    let mut max_t: f64 = 0.0;
    let mut sum_t = 0.0;
    let mut n_t = 0usize;
    let mut max_m: Option<f64> = skeleton.map(|_| 0.0);
    for (fi, &f) in original.frames.iter().enumerate() {
        let ts = f as f32 * original.interval;
        let got = sample(&dec, ts, Interpolation::Engine);
        for c in &original.channels {
            let Some(s) = got.iter().find(|s| s.bone_id == c.bone_id) else {
                return Err(Error::InvalidInput(format!(
                    "bone {} is missing from the encoded file",
                    c.bone_id
                )));
            };
            let e = rotation_error_deg(s.rotation, c.rotations[fi]);
            max_r = max_r.max(e);
            sum_r += e;
            n_r += 1;
            if let Some(t) = &c.translations {
                let e = translation_error(s.translation.unwrap_or([0.0; 3]), t[fi]);
                max_t = max_t.max(e);
                sum_t += e;
                n_t += 1;
            }
        }
        if let (Some(cinf), Some(m)) = (skeleton, max_m.as_mut()) {
            // Both ways the game shows it: with bone 3 as root motion and with it applied.
            for mode in [PoseMode::Engine, PoseMode::Baked] {
                let want = pose_at_key(original, cinf, fi, mode);
                let have = pose(&dec, cinf, ts, mode, Interpolation::Engine);
                for (a, b) in want.iter().zip(&have) {
                    *m = m.max(translation_error(a.model_translation, b.model_translation));
                }
            }
        }
    }
    let bytes = encoded.write().len();
    let (bits_per_key, rd, tm) = match encoded {
        Anim::V2(v) => (
            v.bits_per_key(),
            Some(v.rotation_divisor),
            Some(v.translation_multiplier),
        ),
        Anim::V0(v) => (v.bits_per_frame(), None, None),
    };
    Ok(EncodeReport {
        max_rotation_error_deg: max_r,
        mean_rotation_error_deg: if n_r > 0 { sum_r / n_r as f64 } else { 0.0 },
        max_translation_error: max_t,
        mean_translation_error: if n_t > 0 { sum_t / n_t as f64 } else { 0.0 },
        max_model_position_error: max_m,
        bytes,
        bits_per_key,
        frames_kept: dec.frames.len(),
        frames_total: original.frames.len(),
        rotation_divisor: rd,
        translation_multiplier: tm,
        notes: Vec::new(),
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
                scales: c.scales.as_ref().map(|s| vec![s[key]]),
                ..Channel::default()
            })
            .collect(),
        game: a.game,
    };
    pose(&single, cinf, 0.0, mode, Interpolation::Engine)
}

/// Encodes a game-safe version 2 file within the budgets of `opts`.
pub fn encode_v2(
    input: &Animation,
    opts: &EncodeOptions,
    skeleton: Option<&Cinf>,
) -> Result<Encoded> {
    let (Some(limit), Some(cinf), false) = (opts.max_position_error, skeleton, opts.baseline)
    else {
        return encode_v2_within(input, opts, skeleton);
    };
    if limit.is_nan() || limit <= 0.0 {
        return Err(Error::InvalidInput(
            "the position budget must be positive".into(),
        ));
    }
    // Model-space error shrinks roughly in proportion to the channel budgets: scale them down
    // by the overshoot until every joint fits.
    let mut scaled = opts.clone();
    // The last rotation budget that could be met: rotations have a quantisation floor (about
    // 0.02° near 180°), below which only the translations can still be tightened.
    let mut rot_ok = opts.max_rotation_error_deg;
    for attempt in 0..10 {
        let e = match encode_v2_within(input, &scaled, Some(cinf)) {
            Ok(e) => e,
            Err(err) if attempt == 0 => return Err(err),
            Err(err) => {
                let only_translation = EncodeOptions {
                    max_rotation_error_deg: rot_ok,
                    ..scaled.clone()
                };
                match encode_v2_within(input, &only_translation, Some(cinf)) {
                    Ok(e) => {
                        scaled = only_translation;
                        e
                    }
                    Err(_) => {
                        return Err(Error::InvalidInput(format!(
                            "cannot keep every joint within {limit} model units: at channel \
                             budgets {:.4}° / {} the encoder says: {err}",
                            scaled.max_rotation_error_deg, scaled.max_translation_error
                        )))
                    }
                }
            }
        };
        rot_ok = scaled.max_rotation_error_deg;
        let measured = e.report.max_model_position_error.unwrap_or(f64::INFINITY);
        if measured <= limit {
            let mut e = e;
            if attempt > 0 {
                e.report.notes.push(format!(
                    "channel budgets tightened to {:.4}° / {:.6} to keep every joint within {limit}",
                    scaled.max_rotation_error_deg, scaled.max_translation_error
                ));
            }
            return Ok(e);
        }
        let factor = (0.9 * limit / measured).clamp(0.1, 0.7);
        scaled.max_rotation_error_deg *= factor;
        scaled.max_translation_error *= factor;
    }
    Err(Error::InvalidInput(format!(
        "cannot keep every joint within {limit} model units (channel budgets down to {:.5}° / {})",
        scaled.max_rotation_error_deg, scaled.max_translation_error
    )))
}

/// [`encode_v2`] under the per-channel budgets only.
fn encode_v2_within(
    input: &Animation,
    opts: &EncodeOptions,
    skeleton: Option<&Cinf>,
) -> Result<Encoded> {
    let mut notes = Vec::new();
    let a = prepare(input, &mut notes)?;
    let looping = input.looping.unwrap_or(false);
    let evnt = if input.evnt_id == 0xFFFF_FFFF {
        notes.push("EVNT id 0xFFFFFFFF written as 0 (the engine's \"none\")".into());
        0
    } else {
        input.evnt_id
    };
    if opts.baseline {
        return encode_baseline(&a, looping, evnt, notes, skeleton);
    }
    let (br, bt) = (opts.max_rotation_error_deg, opts.max_translation_error);
    if !(br > 0.0 && bt > 0.0) {
        return Err(Error::InvalidInput("error budgets must be positive".into()));
    }
    // Split each budget between quantisation and interpolation in a few ways; keep the smallest
    // file whose measured error fits.
    let fractions: &[f64] = if opts.keep_all_frames {
        &[0.95, 0.5, 0.1]
    } else {
        &[0.3, 0.5, 0.7, 0.9, 0.1]
    };
    let mut best: Option<Encoded> = None;
    let mut last_err = None;
    for &frac in fractions {
        let Some(rot_div) = choose_rot_div(&a, br * frac) else {
            last_err = Some(format!(
                "no rotation divisor reaches {:.4}° (quantisation alone)",
                br * frac
            ));
            continue;
        };
        let mult = choose_trans_mult(&a, bt * frac);
        let q = quantise_all(&a, rot_div, mult);
        let (qr, qt) = quantisation_error(&a, &q);
        if qt > bt {
            last_err = Some(format!(
                "translations need a multiplier of at least {mult} to fit 16 bits, which leaves errors of {qt} (budget {bt})"
            ));
            continue;
        }
        // Interpolation may use what quantisation left, with a little headroom for the engine's
        // own time mapping.
        let kept = select_frames(
            &a,
            &q,
            (br - qr) * 0.98 + qr,
            (bt - qt) * 0.98 + qt,
            opts.keep_all_frames,
        );
        let v2 = build_v2(&a, &q, &kept, rot_div, mult, 0, looping, evnt)?;
        let anim = Anim::V2(v2);
        let report = measure(&a, &anim, skeleton)?;
        if report.max_rotation_error_deg > br || report.max_translation_error > bt {
            last_err = Some(format!(
                "measured {:.5}° / {:.6} above the budget",
                report.max_rotation_error_deg, report.max_translation_error
            ));
            continue;
        }
        if best.as_ref().is_none_or(|b| report.bytes < b.report.bytes) {
            let bytes = anim.write();
            best = Some(Encoded {
                anim,
                bytes,
                report,
            });
        }
    }
    let mut best = best.ok_or_else(|| {
        Error::InvalidInput(format!(
            "cannot meet the error budget ({br}°, {bt} units): {}",
            last_err.unwrap_or_default()
        ))
    })?;
    best.report.notes = notes;
    Ok(best)
}

/// metaforce's encoder (spec §14.1), for comparisons: rotDiv 32767, truncating asin
/// quantiser, one multiplier from the largest delta, minimum width 1, every frame kept, and no
/// 16-bit range check (its files can wrap on the console).
fn encode_baseline(
    a: &Animation,
    looping: bool,
    evnt: u32,
    notes: Vec<String>,
    skeleton: Option<&Cinf>,
) -> Result<Encoded> {
    let rot_div = 32767u32;
    let scale = f64::from(rot_div) / core::f64::consts::FRAC_PI_2;
    let mut max_delta = 0.0f64;
    for c in &a.channels {
        if let Some(t) = &c.translations {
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
    let k = rot_step(rot_div);
    let q: Vec<QChannel> = a
        .channels
        .iter()
        .map(|c| {
            let rot: Vec<([i32; 3], bool)> = c
                .rotations
                .iter()
                .map(|r| {
                    (
                        [1, 2, 3].map(|j| {
                            (f64::from(r[j]).clamp(-1.0, 1.0).asin() * scale).trunc() as i32
                        }),
                        r[0] < 0.0,
                    )
                })
                .collect();
            let trans: Option<Vec<[i32; 3]>> = c.translations.as_ref().map(|t| {
                t.iter()
                    .map(|v| v.map(|x| (f64::from(x) / f64::from(mult)).trunc() as i32))
                    .collect()
            });
            QChannel {
                bone_id: c.bone_id,
                rot_decoded: rot.iter().map(|&(v, n)| decode_rotation(k, v, n)).collect(),
                rot,
                trans_decoded: None,
                trans,
            }
        })
        .collect();
    let kept: Vec<usize> = (0..a.frames.len()).collect();
    let v2 = build_v2(a, &q, &kept, rot_div, mult, 1, looping, evnt)?;
    finish(a, Anim::V2(v2), notes, skeleton)
}

/// Encodes a version 0 file (spec §3.1): a 100-entry bone map, the translation map indexed by
/// channel, channel-major keys, EVNT 0 for none. Keys must sit on every frame 0..K; other
/// inputs are resampled at every frame slot with the engine's interpolation.
pub fn encode_v0(input: &Animation, skeleton: Option<&Cinf>) -> Result<Encoded> {
    let mut notes = Vec::new();
    let mut a = prepare(input, &mut notes)?;
    let last = a.frames.last().copied().unwrap_or(0);
    if a.frames.len() as u64 != u64::from(last) + 1 {
        if last > 1 << 16 {
            return Err(Error::InvalidInput(format!(
                "{last} frames are too many to resample"
            )));
        }
        let frames: Vec<u32> = (0..=last).collect();
        let samples: Vec<Vec<_>> = frames
            .iter()
            .map(|&f| sample(&a, f as f32 * a.interval, Interpolation::Engine))
            .collect();
        for (ci, c) in a.channels.iter_mut().enumerate() {
            c.rotations = samples.iter().map(|s| s[ci].rotation).collect();
            if c.translations.is_some() {
                c.translations = Some(
                    samples
                        .iter()
                        .map(|s| s[ci].translation.unwrap_or([0.0; 3]))
                        .collect(),
                );
            }
        }
        a.frames = frames;
        notes.push(format!(
            "resampled at every frame slot (0..={last}): version 0 stores every frame"
        ));
    }
    let k = a.frames.len();
    let mut bone_map = vec![0xFFu8; 100];
    let mut translation_map = Vec::with_capacity(a.channels.len());
    let mut rotation_keys = Vec::with_capacity(a.channels.len() * k);
    let mut translation_keys = Vec::new();
    let mut t_index = 0u8;
    for (ci, c) in a.channels.iter().enumerate() {
        bone_map[c.bone_id as usize] = ci as u8;
        rotation_keys.extend_from_slice(&c.rotations);
        match &c.translations {
            Some(t) => {
                translation_map.push(t_index);
                t_index += 1;
                translation_keys.extend_from_slice(t);
            }
            None => translation_map.push(0xFF),
        }
    }
    let evnt_id = if a.evnt_id == 0xFFFF_FFFF {
        0
    } else {
        a.evnt_id
    };
    let v0 = AnimV0 {
        scale_map: None,
        game: crate::Game::Mp1,
        rotation_map: None,
        scale_keys: Vec::new(),
        // Keys cover 0..K−1; the engine blends the last key back to key 0 after that.
        duration: CharAnimTime::from_seconds((k - 1) as f32 * a.interval),
        interval: CharAnimTime::from_seconds(a.interval),
        key_count: k as u32,
        root_bone_id: ROOT_MOTION_BONE,
        bone_map,
        translation_map,
        rotation_keys,
        translation_keys,
        evnt_id,
        trailing: Vec::new(),
    };
    finish(&a, Anim::V0(v0), notes, skeleton)
}

/// Measures the written file and bundles it with its report.
fn finish(
    original: &Animation,
    anim: Anim,
    notes: Vec<String>,
    skeleton: Option<&Cinf>,
) -> Result<Encoded> {
    let mut report = measure(original, &anim, skeleton)?;
    report.notes = notes;
    let bytes = anim.write();
    Ok(Encoded {
        anim,
        bytes,
        report,
    })
}
