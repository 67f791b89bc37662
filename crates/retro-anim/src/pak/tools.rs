//! What the archive commands do with a parsed PAK: the readable listing, extracting every
//! resource to a sink, replacing a resource by id.

use super::{compressed_by_default, Compression, FourCC, Pak};
use crate::detect::Format;
use crate::error::{Error, Result};
use crate::file::AnyFile;
use core::fmt::Write as _;
use rayon::prelude::*;
use std::collections::HashSet;

/// Parses a resource id written `0xA1E00001`, `A1E00001` (8 hex digits) or in decimal.
pub fn parse_id(s: &str) -> Option<u32> {
    let t = s.trim();
    let hex = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X"));
    match hex {
        Some(h) => u32::from_str_radix(h, 16).ok(),
        None if t.len() == 8 && t.chars().all(|c| c.is_ascii_hexdigit()) => {
            u32::from_str_radix(t, 16).ok()
        }
        None => t.parse::<u32>().ok(),
    }
}

/// The file name a resource is extracted to: `A1E00001.ANIM`.
pub fn resource_file_name(kind: FourCC, id: u32) -> String {
    format!("{id:08X}.{}", kind.as_str())
}

/// An error from the caller's sink (writing an extracted file).
pub type SinkError = Box<dyn std::error::Error + Send + Sync>;

/// Where [`Pak::extract`] hands each resource: `(file name, data)`.
pub type Sink<'a> = dyn Fn(&str, &[u8]) -> core::result::Result<(), SinkError> + Sync + 'a;

/// Which resources to extract.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ExtractOptions {
    /// Only these types (all when empty).
    pub types: Vec<FourCC>,
}

/// One extracted resource.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Extracted {
    /// Resource type.
    pub kind: FourCC,
    /// Resource id.
    pub id: u32,
    /// The file name it was given.
    pub file: String,
}

/// A resource that could not be extracted.
#[derive(Debug)]
pub struct ExtractFailure {
    /// Resource type.
    pub kind: FourCC,
    /// Resource id.
    pub id: u32,
    /// Why (the archive's error or the sink's).
    pub error: SinkError,
}

/// What [`Pak::extract`] did.
#[derive(Debug, Default)]
pub struct ExtractReport {
    /// The resources handed to the sink, in table order.
    pub files: Vec<Extracted>,
    /// The ones that failed, in table order.
    pub failures: Vec<ExtractFailure>,
}

impl Pak {
    /// The readable listing of `retroanim pak list`, headed by `name`.
    pub fn listing_text(&self, name: &str) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{name}: PAK, {} resources, {} named",
            self.resources().len(),
            self.names().len()
        );
        let _ = writeln!(
            s,
            "{:>5}  {:<4}  {:<10}  {:<6}  {:>10}  {:>10}  {:>10}  name",
            "index", "type", "id", "stored", "offset", "bytes", "size"
        );
        let method = match self.game() {
            crate::Game::Mp1 => "zlib",
            crate::Game::Mp2 => "lzo",
        };
        for (i, e) in self.resources().iter().enumerate() {
            let size = match self.resource_data(i) {
                Ok(d) => d.len().to_string(),
                Err(_) => "broken".into(),
            };
            let name = self
                .names()
                .iter()
                .find(|n| n.id == e.id && n.kind == e.kind)
                .map(|n| n.name_str().into_owned())
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "{i:>5}  {:<4}  0x{:08X}  {:<6}  {:>10}  {:>10}  {:>10}  {name}",
                e.kind.as_str(),
                e.id,
                if e.is_compressed() { method } else { "raw" },
                e.offset,
                e.size,
                size,
            );
        }
        s
    }

    /// Hands every wanted resource (inflated, in parallel) to `sink(file_name, data)`; the first
    /// copy of a repeated (type, id) wins its file name. `progress` is called once per resource.
    pub fn extract(
        &self,
        opts: &ExtractOptions,
        sink: &Sink<'_>,
        progress: &(dyn Fn() + Sync),
    ) -> ExtractReport {
        let mut seen = HashSet::new();
        let picked: Vec<usize> = (0..self.resources().len())
            .filter(|&i| {
                let e = self.resources()[i];
                (opts.types.is_empty() || opts.types.contains(&e.kind))
                    && seen.insert((e.kind, e.id))
            })
            .collect();
        let results: Vec<(usize, core::result::Result<String, SinkError>)> = picked
            .par_iter()
            .map(|&i| {
                let e = self.resources()[i];
                let r = self
                    .resource_data(i)
                    .map_err(SinkError::from)
                    .and_then(|data| {
                        let file = resource_file_name(e.kind, e.id);
                        sink(&file, &data).map(|()| file)
                    });
                progress();
                (i, r)
            })
            .collect();
        let mut report = ExtractReport::default();
        for (i, r) in results {
            let e = self.resources()[i];
            match r {
                Ok(file) => report.files.push(Extracted {
                    kind: e.kind,
                    id: e.id,
                    file,
                }),
                Err(error) => report.failures.push(ExtractFailure {
                    kind: e.kind,
                    id: e.id,
                    error,
                }),
            }
        }
        report
    }

    /// A copy with every resource of id `id` holding `data`, stored as `compression` says
    /// ([`Compression::Auto`]: the game's rule per type, compressing even when that saves no
    /// block, since a stored resource reads back padded to 32 bytes). An ANIM's data must read
    /// as an ANIM of the archive's game. Returns the new archive and the resource's type.
    pub fn replace_id(
        &self,
        id: u32,
        data: &[u8],
        compression: Compression,
    ) -> Result<(Pak, FourCC)> {
        let matches: Vec<usize> = (0..self.resources().len())
            .filter(|&i| self.resources()[i].id == id)
            .collect();
        let Some(&first) = matches.first() else {
            return Err(Error::InvalidInput(format!(
                "no resource with id 0x{id:08X}"
            )));
        };
        let kind = self.resources()[first].kind;
        // Catch the most common mistake before it reaches the game: a file of the wrong type.
        if let Some(format @ Format::Anim) = Format::from_fourcc(&kind.0) {
            AnyFile::parse(data, format, self.game())?;
        }
        let game_method = match self.game() {
            crate::Game::Mp1 => Compression::Zlib,
            crate::Game::Mp2 => Compression::Lzo,
        };
        let comp = match compression {
            Compression::Auto if compressed_by_default(kind, data.len()) => game_method,
            Compression::Auto => Compression::Stored,
            c => c,
        };
        let mut new = self.clone();
        for &i in &matches {
            new = new.with_replaced(i, data, comp)?;
        }
        Ok((new, kind))
    }
}
