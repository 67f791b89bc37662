//! CSKR conversion (CONTAINERS §4, §6.1): bone ids through the map, the target game's footer.

use super::{BoneMap, Converted};
use crate::cskr::{Cskr, Footer, MatrixBanks, SkinRule, TrailerCount, Weight, BANK_SIZE};
use crate::error::{Error, Result};
use crate::game::Game;

/// Positions a 16-bit display-list index reaches (CONTAINERS §5.4).
const MAX_POSITIONS: u64 = 1 << 16;

/// Rewrites `cskr` for `map.to`: every weight's bone through the skeleton's map, the rules and
/// their vertex counts as they are, and the target game's footer.
///
/// - Metroid Prime: the two trailer counts, each the rules' vertex total (positions and
///   normals come in the same groups). It skins by rule order; where an Echoes vertex map
///   disagrees with that order, a note says how many positions.
/// - Echoes: the matrix-bank table lists the rules in order, ten per bank, and the vertex map
///   gives each position its rule in rule order. A version 4 model drawn with this skin must
///   load those banks (noted): the CMDL is not converted here.
pub fn convert_cskr(cskr: &Cskr, map: &BoneMap) -> Result<Converted<Cskr>> {
    if cskr.game() != map.from {
        return Err(Error::InvalidInput(format!(
            "the skin is a {} skin, the skeleton a {} one",
            cskr.game().title(),
            map.from.title()
        )));
    }
    let mut notes = Vec::new();
    let rules = cskr
        .rules
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let weights = r
                .weights
                .iter()
                .map(|w| match map.target_of(w.bone_id) {
                    Some(bone_id) => Ok(Weight {
                        bone_id,
                        weight: w.weight,
                    }),
                    None => Err(Error::InvalidInput(format!(
                        "rule {i} weights bone {}, which the skeleton lacks",
                        w.bone_id
                    ))),
                })
                .collect::<Result<Vec<_>>>()?;
            Ok(SkinRule {
                weights,
                vertex_count: r.vertex_count,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let total = cskr.vertex_total();
    // Display lists index positions with at most 16 bits, so no model has more.
    if total > MAX_POSITIONS {
        return Err(Error::InvalidInput(format!(
            "the rules skin {total} vertices; a model indexes at most {MAX_POSITIONS} positions"
        )));
    }
    let footer = match map.to {
        Game::Mp1 => {
            let off = cskr.check_consistency().len();
            if off > 0 {
                notes.push(format!(
                    "the vertex map names another rule than the rule order for {off} positions; Metroid Prime skins by rule order"
                ));
            }
            let count = total as u32; // at most MAX_POSITIONS
            Footer::Mp1 {
                vertices: TrailerCount::Count(count),
                normals: TrailerCount::Count(count),
            }
        }
        Game::Mp2 => {
            let too_many = |what: &str| Error::InvalidInput(format!("{what} for Echoes' tables"));
            let table = (0..rules.len())
                .map(|i| i16::try_from(i).map_err(|_| too_many("too many rules")))
                .collect::<Result<Vec<_>>>()?;
            let mut vertex_map = Vec::new();
            for (i, r) in rules.iter().enumerate() {
                let rule = u8::try_from(i)
                    .map_err(|_| too_many("more than 256 rules with vertices are too many"))?;
                vertex_map.extend(std::iter::repeat_n(rule, r.vertex_count as usize));
            }
            let map_count = vertex_map.len() as i32; // at most MAX_POSITIONS
            notes.push(format!(
                "matrix banks: the {} rules in order, {BANK_SIZE} per bank; an Echoes (version 4) model drawn with this skin must load those banks",
                rules.len()
            ));
            Footer::Mp2(MatrixBanks {
                table,
                map_count,
                vertex_map,
            })
        }
    };
    Ok(Converted {
        value: Cskr {
            rules,
            footer,
            trailing: Vec::new(),
        },
        notes,
    })
}
