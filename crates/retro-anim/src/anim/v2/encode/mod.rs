//! The version 2 encoder: float curves → game-safe files (spec §4, §6, §14).
//!
//! It quantises against the engine's own decode (FastSinR and the w reconstruction), chooses
//! the frames to store through the bitmap, the rotation divisor and the translation multiplier
//! from the data and the error budget, and moves each stored key's integers inside its error
//! tube so that the largest delta of every component (its bit width) is as small as possible.
//! Every candidate is decoded and blended again at every original frame with the engine's
//! rules; the budget is an upper bound, never exceeded. The finest encoding the format allows
//! for the data (its floor, see [`floor`]) is always a fallback, so a budget at or above the
//! floor is never refused.
//!
//! The stages live in their own modules: input cleanup (`prepare`), integers (`quantise`),
//! error tubes and paths (`tube`), frame selection (`frames`), the search (`search`), file
//! assembly (`build`), measurement (`measure`) and metaforce's rules (`baseline`). The input's game decides the
//! layout: MP1 (bone 3 the root, an EVNT id) or MP2 (spec §9.1: channel i describes bone i,
//! bone 0 the root, scale channels as `s16 × scaleMult`, no rotation block where every stored key
//! is the identity).

mod baseline;
pub(crate) mod build;
mod frames;
mod limits;
mod measure;
pub(crate) mod prepare;
pub(crate) mod quantise;
mod search;
mod solve;
mod tube;

pub use measure::{measure, rotation_error_deg, VectorNorm};

use crate::anim::Anim;
use crate::animation::Animation;
use crate::cinf::Cinf;
use crate::error::{Error, Result};
use crate::game::Game;
use build::{build_v2, Header};
use measure::measure_detail;
use prepare::prepare;

/// What to optimise for and within which bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct EncodeOptions {
    /// Largest rotation error allowed at any original frame, in degrees.
    pub max_rotation_error_deg: f64,
    /// Largest translation error allowed at any original frame, in model units (measured in
    /// [`EncodeOptions::vector_norm`]).
    pub max_translation_error: f64,
    /// Largest scale error allowed at any original frame (MP2 scale channels; over the three
    /// factors).
    pub max_scale_error: f64,
    /// Keep every frame instead of dropping the ones interpolation reproduces.
    pub keep_all_frames: bool,
    /// Reproduce metaforce's encoder (spec §14.1) instead, for comparisons.
    pub baseline: bool,
    /// Largest model-space joint position error (needs a skeleton): per-bone errors add up down
    /// a chain, so the per-channel budgets are tightened until every joint is within this.
    pub max_position_error: Option<f64>,
    /// How translation and scale errors are measured, for the budgets and the report.
    pub vector_norm: VectorNorm,
}

impl Default for EncodeOptions {
    fn default() -> Self {
        EncodeOptions {
            max_rotation_error_deg: 0.05,
            max_translation_error: 0.0005,
            max_scale_error: 0.0005,
            keep_all_frames: false,
            baseline: false,
            max_position_error: None,
            vector_norm: VectorNorm::Euclidean,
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
    /// Largest translation error (model units, in [`EncodeReport::vector_norm`]).
    pub max_translation_error: f64,
    /// Mean translation error.
    pub mean_translation_error: f64,
    /// Largest scale error (over the three factors, in [`EncodeReport::vector_norm`]), when a
    /// channel has scale (MP2).
    pub max_scale_error: Option<f64>,
    /// Mean scale error, when a channel has scale.
    pub mean_scale_error: Option<f64>,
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
    /// The scale multiplier chosen (MP2 version 2).
    pub scale_multiplier: Option<f32>,
    /// How the translation and scale errors are measured.
    pub vector_norm: VectorNorm,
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

/// The smallest errors version 2 can reach on a clip with this encoder: every frame stored,
/// each key's integers the closest the engine's decode allows (near 180°, as close as the
/// clip's worst key), at the rotation divisor whose worst key is best and the finest
/// translation and scale multipliers that keep the 16-bit accumulators in range. Any budget at
/// or above these values is met. A budget below them may still be met by a file that leaves out
/// the frames whose keys set the floor (their pose then comes from the neighbouring keys' blend):
/// the encoder tries that before it refuses.
#[derive(Debug, Clone, PartialEq)]
pub struct Floor {
    /// Largest rotation error of the finest encoding, in degrees.
    pub rotation_deg: f64,
    /// The bone whose key sets it.
    pub rotation_bone: u32,
    /// The frame of that key.
    pub rotation_frame: u32,
    /// The rotation divisor of the finest encoding.
    pub rotation_divisor: u32,
    /// Largest translation error of the finest encoding (model units).
    pub translation: f64,
    /// The bone whose key sets it.
    pub translation_bone: u32,
    /// The frame of that key.
    pub translation_frame: u32,
    /// The translation multiplier of the finest encoding (set by the largest |value|).
    pub translation_multiplier: f32,
    /// Largest scale error of the finest encoding (0 without scale channels).
    pub scale: f64,
    /// The bone whose key sets it.
    pub scale_bone: u32,
    /// The frame of that key.
    pub scale_frame: u32,
    /// The scale multiplier of the finest encoding, when a channel has scale (MP2).
    pub scale_multiplier: Option<f32>,
}

impl core::fmt::Display for Floor {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "rotation {:.6}° (bone {}, frame {}, at rotDiv {}), translation {:.3e} (bone {}, frame {}, at transMult {:e})",
            self.rotation_deg,
            self.rotation_bone,
            self.rotation_frame,
            self.rotation_divisor,
            self.translation,
            self.translation_bone,
            self.translation_frame,
            self.translation_multiplier
        )?;
        if let Some(m) = self.scale_multiplier {
            write!(
                f,
                ", scale {:.3e} (bone {}, frame {}, at scaleMult {m:e})",
                self.scale, self.scale_bone, self.scale_frame
            )?;
        }
        Ok(())
    }
}

/// The three per-channel budgets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Budget {
    /// Degrees.
    pub(crate) rot: f64,
    /// Model units.
    pub(crate) trans: f64,
    /// Scale factor.
    pub(crate) scale: f64,
    /// How translation and scale errors are measured.
    pub(crate) norm: VectorNorm,
}

impl Budget {
    fn of(opts: &EncodeOptions) -> Budget {
        Budget {
            rot: opts.max_rotation_error_deg,
            trans: opts.max_translation_error,
            scale: opts.max_scale_error,
            norm: opts.vector_norm,
        }
    }

    fn admits(&self, r: &EncodeReport) -> bool {
        r.max_rotation_error_deg <= self.rot
            && r.max_translation_error <= self.trans
            && r.max_scale_error.is_none_or(|e| e <= self.scale)
    }

    fn at_least(&self, fl: &Floor) -> bool {
        self.rot >= fl.rotation_deg && self.trans >= fl.translation && self.scale >= fl.scale
    }
}

/// The header settings the input asks for, with the engine's "no EVNT" spelled 0 (MP2 files
/// have no EVNT id: their events live in the ANCS).
fn header_flags(input: &Animation, notes: &mut Vec<String>) -> (bool, u32) {
    let looping = input.looping.unwrap_or(false);
    let evnt = if input.game == Game::Mp2 {
        if input.evnt_id != 0 && input.evnt_id != 0xFFFF_FFFF {
            notes.push(format!(
                "EVNT id {:#010X} not written: MP2 files carry none (events live in the ANCS)",
                input.evnt_id
            ));
        }
        0
    } else if input.evnt_id == 0xFFFF_FFFF {
        notes.push("EVNT id 0xFFFFFFFF written as 0 (the engine's \"none\")".into());
        0
    } else {
        input.evnt_id
    };
    (looping, evnt)
}

/// Builds and measures a candidate.
fn realise(
    a: &Animation,
    c: &search::Candidate,
    looping: bool,
    evnt_id: u32,
    skeleton: Option<&Cinf>,
    norm: VectorNorm,
) -> Result<(Encoded, measure::Measured)> {
    let frames: Vec<u32> = c.kept.iter().map(|&i| a.frames[i]).collect();
    let v2 = build_v2(
        &frames,
        &c.channels,
        Header {
            game: a.game,
            interval: a.interval,
            rot_div: c.rot_div,
            mult: c.mult,
            scale_mult: c.scale_mult,
            looping,
            evnt_id,
            min_bits: 0,
        },
    )?;
    let anim = Anim::V2(v2);
    let m = measure_detail(a, &anim, skeleton, norm)?;
    let bytes = anim.write();
    Ok((
        Encoded {
            anim,
            bytes,
            report: m.report.clone(),
        },
        m,
    ))
}

/// The format's floor for `input` (see [`Floor`]), with translation and scale errors in `norm`.
pub fn floor(input: &Animation, norm: VectorNorm) -> Result<Floor> {
    let mut notes = Vec::new();
    let a = prepare(input, &mut notes)?;
    floor_of(&a, norm).map(|(f, _)| f)
}

fn floor_of(a: &Animation, norm: VectorNorm) -> Result<(Floor, search::Candidate)> {
    let c = search::floor_candidate(a);
    let (_, m) = realise(a, &c, false, 0, None, norm)?;
    Ok((
        Floor {
            rotation_deg: m.report.max_rotation_error_deg,
            rotation_bone: m.worst_rotation.0,
            rotation_frame: m.worst_rotation.1,
            rotation_divisor: c.rot_div,
            translation: m.report.max_translation_error,
            translation_bone: m.worst_translation.0,
            translation_frame: m.worst_translation.1,
            translation_multiplier: c.mult,
            scale: m.report.max_scale_error.unwrap_or(0.0),
            scale_bone: m.worst_scale.0,
            scale_frame: m.worst_scale.1,
            scale_multiplier: m.report.scale_multiplier,
        },
        c,
    ))
}

/// Refuses budgets the search cannot work with: each must be a finite number, not negative
/// (the position budget above 0).
fn check_budgets(opts: &EncodeOptions) -> Result<()> {
    let budgets = [
        ("rotation", opts.max_rotation_error_deg),
        ("translation", opts.max_translation_error),
        ("scale", opts.max_scale_error),
    ];
    for (name, v) in budgets {
        if !(v.is_finite() && v >= 0.0) {
            return Err(Error::InvalidInput(format!(
                "the {name} error budget is {v}; it must be a finite number, 0 or more"
            )));
        }
    }
    match opts.max_position_error {
        Some(p) if !(p.is_finite() && p > 0.0) => Err(Error::InvalidInput(format!(
            "the position budget is {p}; it must be a finite number above 0"
        ))),
        _ => Ok(()),
    }
}

/// Encodes a game-safe version 2 file within the budgets of `opts`.
pub fn encode_v2(
    input: &Animation,
    opts: &EncodeOptions,
    skeleton: Option<&Cinf>,
) -> Result<Encoded> {
    check_budgets(opts)?;
    let (Some(limit), Some(cinf), false) = (opts.max_position_error, skeleton, opts.baseline)
    else {
        return encode_v2_within(input, opts, skeleton);
    };
    // Model-space error shrinks roughly in proportion to the channel budgets: scale them down
    // by the overshoot until every joint fits, never below the floor.
    let mut notes = Vec::new();
    let fl = floor(input, opts.vector_norm)?;
    let _ = prepare(input, &mut notes)?;
    let mut scaled = opts.clone();
    for attempt in 0..12 {
        scaled.max_rotation_error_deg = scaled.max_rotation_error_deg.max(fl.rotation_deg);
        scaled.max_translation_error = scaled.max_translation_error.max(fl.translation);
        scaled.max_scale_error = scaled.max_scale_error.max(fl.scale);
        let e = encode_v2_within(input, &scaled, Some(cinf))?;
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
        let at_floor = scaled.max_rotation_error_deg <= fl.rotation_deg
            && scaled.max_translation_error <= fl.translation
            && scaled.max_scale_error <= fl.scale;
        if at_floor {
            break;
        }
        let factor = (0.9 * limit / measured).clamp(0.1, 0.7);
        scaled.max_rotation_error_deg *= factor;
        scaled.max_translation_error *= factor;
        scaled.max_scale_error *= factor;
    }
    Err(Error::InvalidInput(format!(
        "cannot keep every joint within {limit} model units (channel budgets down to {:.5}° / {}; the format's floor for this clip: {fl})",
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
    let (looping, evnt) = header_flags(input, &mut notes);
    if opts.baseline {
        if a.game != Game::Mp1 {
            return Err(Error::InvalidInput(
                "metaforce's encoder (the baseline) writes Metroid Prime files only".into(),
            ));
        }
        let anim = Anim::V2(baseline::encode_baseline(&a, looping, evnt)?);
        return finish(&a, anim, notes, skeleton, opts.vector_norm);
    }
    let b = Budget::of(opts);
    if let Some(c) = search::search(&a, b, opts.keep_all_frames) {
        let (mut e, _) = realise(&a, &c, looping, evnt, skeleton, b.norm)?;
        if b.admits(&e.report) {
            e.report.notes = notes;
            return Ok(e);
        }
    }
    // Nothing smaller fits: the finest encoding does whenever the budget is at or above it.
    let (fl, c) = floor_of(&a, b.norm)?;
    if b.at_least(&fl) {
        let (mut e, _) = realise(&a, &c, looping, evnt, skeleton, b.norm)?;
        if b.admits(&e.report) {
            e.report.notes = notes;
            return Ok(e);
        }
    }
    // Below it, a file that leaves out the frames that set the floor may still fit.
    if !opts.keep_all_frames {
        if let Some(c) = search::search_below_floor(&a, b) {
            let (mut e, _) = realise(&a, &c, looping, evnt, skeleton, b.norm)?;
            if b.admits(&e.report) {
                e.report.notes = notes;
                return Ok(e);
            }
        }
    }
    let scale = if fl.scale_multiplier.is_some() {
        format!(", {} scale", b.scale)
    } else {
        String::new()
    };
    let dropping = if opts.keep_all_frames {
        ""
    } else {
        "; no file that leaves frames out meets it either"
    };
    Err(Error::InvalidInput(format!(
        "cannot meet the error budget ({}°, {} units{scale}): it is below the format's floor for this clip with every frame stored: {fl}{dropping}",
        b.rot, b.trans
    )))
}

/// Measures the written file and bundles it with its report.
pub(crate) fn finish(
    original: &Animation,
    anim: Anim,
    notes: Vec<String>,
    skeleton: Option<&Cinf>,
    norm: VectorNorm,
) -> Result<Encoded> {
    let mut report = measure(original, &anim, skeleton, norm)?;
    report.notes = notes;
    let bytes = anim.write();
    Ok(Encoded {
        anim,
        bytes,
        report,
    })
}
