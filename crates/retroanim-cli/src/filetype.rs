//! Which format a file is: from `--type`, the file extension, or its content.

use clap::ValueEnum;
use retro_anim::ancs::Ancs;
use retro_anim::cinf::Cinf;
use retro_anim::cmdl::Cmdl;
use retro_anim::cskr::Cskr;
use retro_anim::evnt::Evnt;
use retro_anim::pak::Pak;
use retro_anim::{Anim, DecodeMode};
use std::path::Path;

/// The formats the CLI reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FileType {
    /// Animation.
    Anim,
    /// Skeleton.
    Cinf,
    /// Events.
    Evnt,
    /// Model geometry.
    Cmdl,
    /// Skin rules.
    Cskr,
    /// Character set.
    Ancs,
    /// Archive.
    Pak,
}

impl FileType {
    fn from_extension(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Self::from_str(&ext, true).ok()
    }

    /// The type of a file: the forced one, else its extension, else the first format whose
    /// parser accepts the whole content cleanly (formats with magic numbers first).
    pub fn detect(path: &Path, bytes: &[u8], forced: Option<FileType>) -> FileType {
        if let Some(t) = forced.or_else(|| Self::from_extension(path)) {
            return t;
        }
        if Pak::parse(bytes, retro_anim::Game::Mp1).is_ok() {
            return FileType::Pak;
        }
        if bytes.starts_with(&[0xDE, 0xAD, 0xBA, 0xBE])
            && Cmdl::parse(bytes, retro_anim::Game::Mp1).is_ok()
        {
            return FileType::Cmdl;
        }
        if Anim::parse(bytes, retro_anim::Game::Mp1)
            .and_then(|a| a.decode(DecodeMode::Engine))
            .is_ok()
        {
            return FileType::Anim;
        }
        if Cinf::parse(bytes, retro_anim::Game::Mp1).is_ok_and(|c| c.validate().is_empty()) {
            return FileType::Cinf;
        }
        if Evnt::parse(bytes).is_ok() {
            return FileType::Evnt;
        }
        if Ancs::parse(bytes, retro_anim::Game::Mp1).is_ok() {
            return FileType::Ancs;
        }
        if Cskr::parse(bytes, retro_anim::Game::Mp1).is_ok() {
            return FileType::Cskr;
        }
        // Nothing fits: report the ANIM parser's error, the most common case.
        FileType::Anim
    }
}
