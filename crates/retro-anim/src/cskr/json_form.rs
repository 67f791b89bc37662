//! The canonical JSON form of a [`Cskr`] (`NAME.cskr.json` of the character vectors): the
//! `json` feature.

use super::{Cskr, Footer, MatrixBanks, TrailerCount};
use crate::json;
use crate::math::Vec3;
use serde::Serialize;

impl Cskr {
    /// The canonical JSON form (`NAME.cskr.json` of the character vectors), byte for byte.
    /// `trailing_ff` counts the 0xFF bytes among [`Cskr::trailing`] (all of it in PAK-padded
    /// files; [`Cskr::validate`] reports any other byte).
    ///
    /// Needs the `json` feature (on by default).
    pub fn to_json(&self) -> String {
        let (trailer, banks) = match &self.footer {
            Footer::Mp1 { vertices, normals } => (
                Some(TrailersJson {
                    vertices: vertices.json(),
                    normals: normals.json(),
                }),
                None,
            ),
            Footer::Mp2(b) => (None, Some(b)),
        };
        json::to_string(&CskrJson {
            rules: self
                .rules
                .iter()
                .map(|r| RuleJson {
                    weights: r.weights.iter().map(|w| (w.bone_id, w.weight)).collect(),
                    vertex_count: r.vertex_count,
                })
                .collect(),
            vertex_total: self.vertex_total(),
            rule_ranges: self.rule_ranges(),
            trailer,
            matrix_bank_table: banks.map(|b| b.table.as_slice()),
            bank_count: banks.map(MatrixBanks::bank_count),
            vertex_map: banks.map(|b| VertexMapJson {
                count: b.map_count,
                rules: &b.vertex_map,
            }),
            trailing_ff: self.trailing.iter().filter(|&&b| b == 0xFF).count(),
        })
    }
}

impl TrailerCount {
    fn json(&self) -> TrailerJson<'_> {
        match self {
            TrailerCount::Count(n) => TrailerJson {
                form: "count",
                count: u64::from(*n),
                legacy: None,
            },
            TrailerCount::Legacy(v) => TrailerJson {
                form: "legacy",
                count: v.len() as u64,
                legacy: Some(v),
            },
        }
    }
}

/// The JSON form of a [`Cskr`] (borrowed); MP1 has `trailer`, MP2 the bank members.
#[derive(Serialize)]
struct CskrJson<'a> {
    rules: Vec<RuleJson>,
    vertex_total: u64,
    rule_ranges: Vec<(u64, u64)>,
    #[serde(skip_serializing_if = "Option::is_none")]
    trailer: Option<TrailersJson<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    matrix_bank_table: Option<&'a [i16]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    bank_count: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    vertex_map: Option<VertexMapJson<'a>>,
    trailing_ff: usize,
}

#[derive(Serialize)]
struct RuleJson {
    /// `[bone_id, weight]` pairs.
    weights: Vec<(u32, f32)>,
    vertex_count: u32,
}

#[derive(Serialize)]
struct TrailersJson<'a> {
    vertices: TrailerJson<'a>,
    normals: TrailerJson<'a>,
}

#[derive(Serialize)]
struct TrailerJson<'a> {
    form: &'static str,
    count: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    legacy: Option<&'a [Vec3]>,
}

#[derive(Serialize)]
struct VertexMapJson<'a> {
    count: i32,
    rules: &'a [u8],
}
