//! The finest rotation divisor and the smallest multipliers the data allows: every
//! accumulated integer must stay within the engine's 16 bits.

use crate::animation::{Animation, Channel};
use crate::math::Vec3;

/// The largest rotation divisor that keeps every integer within ±32767.
pub(crate) fn max_rot_div(a: &Animation) -> u32 {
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
    // A small margin: the quantiser searches a few integers around the arcsine estimate.
    let limit = 32760.0 * core::f64::consts::FRAC_PI_2 / f64::from(m).asin();
    limit.clamp(64.0, f64::from(1u32 << 22)) as u32
}

/// The finest multiplier that keeps every integer of the vector tracks `pick` selects (the
/// translations or the scales) within s16; `None` when no channel has one.
pub(crate) fn min_mult(
    a: &Animation,
    pick: impl Fn(&Channel) -> Option<&Vec<Vec3>>,
) -> Option<f32> {
    let mut tracks = a.channels.iter().filter_map(pick).peekable();
    tracks.peek()?;
    let maxabs = tracks
        .flat_map(|t| t.iter().flatten().map(|v| f64::from(v.abs())))
        .fold(0.0f64, f64::max);
    let m = (maxabs / 32767.0) as f32;
    // Rounded up to the next f32 so that round(value / m) never passes 32767.
    let m = if f64::from(m) * 32767.0 < maxabs {
        f32::from_bits(m.to_bits() + 1)
    } else {
        m
    };
    Some(if m > 0.0 && m.is_finite() {
        m
    } else {
        f32::MIN_POSITIVE.max(1e-30)
    })
}

/// The translation multiplier's lower bound (any value when there is no translation).
pub(crate) fn min_trans_mult(a: &Animation) -> f32 {
    min_mult(a, |c| c.translations.as_ref()).unwrap_or(f32::MIN_POSITIVE)
}

/// The scale multiplier's lower bound; without scale tracks the header holds 1/4096, the value
/// of every known file.
pub(crate) fn min_scale_mult(a: &Animation) -> Option<f32> {
    min_mult(a, |c| c.scales.as_ref())
}

/// The header's scale multiplier when no channel has scale.
pub(crate) const NO_SCALE_MULT: f32 = 1.0 / 4096.0;
