//! The JSON form of [`AnimStats`]: the `json` feature.

use super::AnimStats;
use crate::json::Inline;
use serde::Serialize;
use std::collections::BTreeMap;

#[derive(Serialize)]
struct Range {
    min: Option<u64>,
    max: Option<u64>,
    mean: Option<f64>,
}

fn range(v: &[u64]) -> Inline<Range> {
    let mean = (!v.is_empty()).then(|| v.iter().sum::<u64>() as f64 / v.len() as f64);
    Inline(Range {
        min: v.iter().min().copied(),
        max: v.iter().max().copied(),
        mean,
    })
}

#[derive(Serialize)]
struct StatsJson<'a> {
    anims: u64,
    unreadable: u64,
    by_version: Inline<&'a BTreeMap<u32, u64>>,
    channels: Inline<Range>,
    keyed_frames: Inline<Range>,
    intervals: Inline<&'a BTreeMap<String, u64>>,
    bit_widths: Inline<&'a BTreeMap<u8, u64>>,
    rotation_divisors: Inline<&'a BTreeMap<u32, u64>>,
    mean_bitmap_density: Option<f64>,
    bytes: Inline<Range>,
    scratch_rules: Inline<&'a BTreeMap<String, u64>>,
}

impl AnimStats {
    /// The JSON form.
    ///
    /// Needs the `json` feature (on by default).
    pub fn to_json(&self) -> String {
        let mean_bitmap_density = (!self.density.is_empty())
            .then(|| self.density.iter().sum::<f64>() / self.density.len() as f64);
        crate::json::to_string(&StatsJson {
            anims: self.anims,
            unreadable: self.broken,
            by_version: Inline(&self.by_version),
            channels: range(&self.channels),
            keyed_frames: range(&self.keys),
            intervals: Inline(&self.intervals),
            bit_widths: Inline(&self.widths),
            rotation_divisors: Inline(&self.rot_div),
            mean_bitmap_density,
            bytes: range(&self.bytes),
            scratch_rules: Inline(&self.scratch_rule),
        })
    }
}
