//! Statistics over many ANIMs (`retroanim stats`): versions, channels, keys, intervals, bit
//! widths, bitmap density, sizes, and which scratch-size rule each file follows (spec §17 Q1).

use crate::anim::Anim;
use crate::detect::{detect, detect_game, Format, Hints};
use crate::file::parse_as_game;
use crate::game::Game;
use crate::pak::{FourCC, Pak};
use core::fmt::Write as _;
use rayon::prelude::*;
use std::collections::BTreeMap;

#[cfg(feature = "json")]
mod json_form;

/// Counters over every ANIM added so far.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AnimStats {
    anims: u64,
    by_version: BTreeMap<u32, u64>,
    broken: u64,
    channels: Vec<u64>,
    keys: Vec<u64>,
    intervals: BTreeMap<String, u64>,
    widths: BTreeMap<u8, u64>,
    density: Vec<f64>,
    bytes: Vec<u64>,
    scratch_rule: BTreeMap<String, u64>,
    rot_div: BTreeMap<u32, u64>,
}

/// An ANIM resource of an archive that could not be read or parsed (it counts as unreadable).
#[derive(Debug, Clone, PartialEq)]
pub struct StatsFailure {
    /// The resource id.
    pub id: u32,
    /// Why.
    pub error: crate::Error,
}

/// What [`AnimStats::add_file`] made of one file.
#[derive(Debug, Clone, PartialEq)]
pub struct FileOutcome {
    /// How the file was read: [`Format::Pak`] for an archive, else [`Format::Anim`].
    pub format: Format,
    /// `Err` when the file itself could not be read as `format`; for an archive, the ANIMs in
    /// it that could not be read.
    pub result: crate::Result<Vec<StatsFailure>>,
}

impl AnimStats {
    /// Counts a file given by its bytes: every ANIM of it when it is an archive (by `hints` or
    /// its content), else the file as one loose ANIM. `progress` is called once per ANIM read.
    pub fn add_file(
        &mut self,
        bytes: &[u8],
        hints: &Hints<'_>,
        progress: &(dyn Fn() + Sync),
    ) -> FileOutcome {
        let found = detect(bytes, hints);
        if found.format == Format::Pak {
            // An archive that does not parse holds no ANIM this can count.
            let result = Pak::parse(bytes, found.game).map(|pak| self.add_pak(&pak, progress));
            return FileOutcome {
                format: Format::Pak,
                result,
            };
        }
        let game = hints
            .game
            .unwrap_or_else(|| detect_game(bytes, Format::Anim));
        let result = self.add(bytes, game).map(|()| Vec::new());
        progress();
        FileOutcome {
            format: Format::Anim,
            result,
        }
    }

    /// How many ANIMs were counted: `(read, unreadable)`.
    pub fn counts(&self) -> (u64, u64) {
        (self.anims, self.broken)
    }

    /// Counts one ANIM file of `game`. One that does not parse counts as unreadable, and its
    /// error is returned (saying so when it is another game's ANIM or another format).
    pub fn add(&mut self, bytes: &[u8], game: Game) -> crate::Result<()> {
        let a = match parse_as_game(bytes, Format::Anim, game, Anim::parse) {
            Ok(a) => a,
            Err(e) => {
                self.broken += 1;
                return Err(e);
            }
        };
        self.anims += 1;
        *self.by_version.entry(a.version()).or_default() += 1;
        self.bytes.push(bytes.len() as u64);
        match &a {
            Anim::V0(v) => {
                self.channels.push(v.translation_map.len() as u64);
                self.keys.push(u64::from(v.key_count));
                *self
                    .intervals
                    .entry(format!("{}", v.interval.seconds))
                    .or_default() += 1;
            }
            Anim::V2(v) => {
                self.channels.push(v.channels.len() as u64);
                self.keys.push(u64::from(v.key_count()) + 1);
                *self.intervals.entry(format!("{}", v.interval)).or_default() += 1;
                *self.rot_div.entry(v.rotation_divisor).or_default() += 1;
                for c in &v.channels {
                    for b in [c.rotation, c.translation, c.scale].iter().flatten() {
                        for comp in &b.components {
                            *self.widths.entry(comp.bits).or_default() += 1;
                        }
                    }
                }
                if v.bitmap_bit_count > 0 {
                    self.density
                        .push(v.keyed_frames().len() as f64 / f64::from(v.bitmap_bit_count));
                }
                let need = v.scratch_need();
                let s = u64::from(v.scratch_size);
                // Spec §17 question 1: which rule did the writer follow?
                let rule = match s.checked_sub(need) {
                    Some(0) => "Need".to_string(),
                    Some(2) if v.game == Game::Mp2 => "Need+2 (RDS, MP2)".to_string(),
                    Some(4) => "Need+4 (metaforce)".to_string(),
                    Some(12) => "Need+12 (RDS)".to_string(),
                    Some(d) => format!("Need+{d}"),
                    None => format!("below Need by {}", need - s),
                };
                *self.scratch_rule.entry(rule).or_default() += 1;
            }
        }
        Ok(())
    }

    /// Counts every ANIM of an archive (inflated in parallel), returning the ones that could
    /// not be inflated or parsed.
    pub fn add_pak(&mut self, pak: &Pak, progress: &(dyn Fn() + Sync)) -> Vec<StatsFailure> {
        let anim = FourCC(*b"ANIM");
        let datas: Vec<_> = (0..pak.resources().len())
            .into_par_iter()
            .filter(|&i| pak.resources()[i].kind == anim)
            .map(|i| {
                let d = pak.resource_data(i).map(|c| c.into_owned());
                progress();
                (i, d)
            })
            .collect();
        let mut failures = Vec::new();
        for (i, d) in datas {
            let added = match d {
                Ok(d) => self.add(&d, pak.game()),
                Err(error) => {
                    self.broken += 1;
                    Err(error)
                }
            };
            if let Err(error) = added {
                failures.push(StatsFailure {
                    id: pak.resources()[i].id,
                    error,
                });
            }
        }
        failures
    }

    /// The readable table.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let row = |s: &mut String, k: &str, v: String| {
            let _ = writeln!(s, "  {k:<20} {v}");
        };
        let _ = writeln!(s, "{} ANIM files ({} unreadable)", self.anims, self.broken);
        row(&mut s, "by version", fmt_map(&self.by_version));
        row(&mut s, "channels", fmt_range(&self.channels));
        row(&mut s, "keyed frames", fmt_range(&self.keys));
        row(&mut s, "key intervals", fmt_map(&self.intervals));
        row(&mut s, "bit widths", fmt_map(&self.widths));
        row(&mut s, "rotation divisors", fmt_map(&self.rot_div));
        if !self.density.is_empty() {
            let m = self.density.iter().sum::<f64>() / self.density.len() as f64;
            row(
                &mut s,
                "bitmap density",
                format!("mean {:.1}% of frames keyed", m * 100.0),
            );
        }
        row(&mut s, "bytes", fmt_range(&self.bytes));
        row(&mut s, "scratch size rule", fmt_map(&self.scratch_rule));
        s
    }
}

fn fmt_map<K: core::fmt::Display>(m: &BTreeMap<K, u64>) -> String {
    m.iter()
        .map(|(k, v)| format!("{k}: {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn fmt_range(v: &[u64]) -> String {
    if v.is_empty() {
        return "-".into();
    }
    let min = v.iter().min().copied().unwrap_or(0);
    let max = v.iter().max().copied().unwrap_or(0);
    let mean = v.iter().sum::<u64>() as f64 / v.len() as f64;
    format!("min {min}, max {max}, mean {mean:.1}")
}
