//! The archive's JSON forms (`NAME.pak.json` of the test vectors, `listing.json` of
//! `pak extract`): the `json` feature.

use super::tools::ExtractReport;
use super::{sha256_hex, Pak, Segment};
use crate::error::Result;
use crate::json::{self, Inline};
use crate::Game;
use serde::Serialize;
use std::borrow::Cow;

impl Pak {
    /// The resource listing of `NAME.pak.json` (the test vectors' `header`, `names` and
    /// `resources` members), byte for byte. Fails when a compressed block does not inflate.
    ///
    /// Needs the `json` feature (on by default).
    pub fn to_listing_json(&self) -> Result<String> {
        Ok(json::to_string(&self.listing()?))
    }

    /// [`Pak::to_listing_json`] with the members of `extra` (a struct or map) appended after
    /// `resources`, for documents that say more about the archive (the vectors' characters and
    /// files, `pak extract`'s files).
    ///
    /// Needs the `json` feature (on by default).
    pub fn to_listing_json_with<E: Serialize>(&self, extra: &E) -> Result<String> {
        #[derive(Serialize)]
        struct With<'a, E> {
            #[serde(flatten)]
            listing: ListingJson<'a>,
            #[serde(flatten)]
            extra: &'a E,
        }
        Ok(json::to_string(&With {
            listing: self.listing()?,
            extra,
        }))
    }

    fn listing(&self) -> Result<ListingJson<'_>> {
        let mut resources = Vec::with_capacity(self.resources.len());
        for (i, e) in self.resources.iter().enumerate() {
            let data = self.resource_data(i)?;
            resources.push(ResourceJson {
                index: i,
                id: e.id,
                kind: e.kind.as_str(),
                compressed: e.is_compressed(),
                compressed_flag: e.compressed_flag,
                offset: e.offset,
                size: e.size,
                data_size: data.len(),
                sha256: sha256_hex(&data),
                segments: match self.game {
                    Game::Mp1 => None,
                    Game::Mp2 => Some(self.segments(i)?),
                },
            });
        }
        Ok(ListingJson {
            header: HeaderJson {
                version: self.version,
                unused: self.unused,
                header_gap: self.header_gap(),
            },
            names: self
                .names
                .iter()
                .map(|n| NameJson {
                    name: n.name_str(),
                    kind: n.kind.as_str(),
                    id: n.id,
                })
                .collect(),
            resources,
        })
    }

    /// The listing JSON with the extracted files (`listing.json` of `pak extract`), each on one
    /// line: `{"id": 1, "type": "ANIM", "file": "00000001.ANIM"}`.
    ///
    /// Needs the `json` feature (on by default).
    pub fn extract_listing_json(&self, report: &ExtractReport) -> Result<String> {
        #[derive(Serialize)]
        struct FileJson<'a> {
            id: u32,
            #[serde(rename = "type")]
            kind: Cow<'a, str>,
            file: &'a str,
        }
        #[derive(Serialize)]
        struct Files<'a> {
            files: Inline<Vec<FileJson<'a>>>,
        }
        self.to_listing_json_with(&Files {
            files: Inline(
                report
                    .files
                    .iter()
                    .map(|f| FileJson {
                        id: f.id,
                        kind: f.kind.as_str(),
                        file: &f.file,
                    })
                    .collect(),
            ),
        })
    }
}

/// The listing of [`Pak::to_listing_json`].
#[derive(Serialize)]
struct ListingJson<'a> {
    header: HeaderJson,
    names: Vec<NameJson<'a>>,
    resources: Vec<ResourceJson<'a>>,
}

#[derive(Serialize)]
struct HeaderJson {
    version: u32,
    unused: u32,
    header_gap: usize,
}

#[derive(Serialize)]
struct NameJson<'a> {
    name: Cow<'a, str>,
    #[serde(rename = "type")]
    kind: Cow<'a, str>,
    id: u32,
}

#[derive(Serialize)]
struct ResourceJson<'a> {
    index: usize,
    id: u32,
    #[serde(rename = "type")]
    kind: Cow<'a, str>,
    compressed: bool,
    compressed_flag: u32,
    offset: u32,
    size: u32,
    data_size: usize,
    sha256: String,
    /// MP2 only: the LZO segments (null for a stored block).
    #[serde(skip_serializing_if = "Option::is_none")]
    segments: Option<Option<Vec<Segment>>>,
}
