//! What went wrong with one resource, animation or character: [`CharacterError`] and the
//! one-line [`Failure`] a report lists.

use super::BoxError;
use crate::ExportError;
use retro_anim::pak::FourCC;
use std::fmt;

/// Why one resource, animation or character could not be used. Each variant's message is its
/// own layer; [`std::error::Error::source`] gives the cause, and a [`Failure`] prints the
/// whole chain on one line.
#[derive(Debug)]
#[non_exhaustive]
pub enum CharacterError {
    /// The resource is in none of the archives.
    Missing {
        /// Its type.
        kind: FourCC,
        /// Its id.
        id: u32,
    },
    /// The archive's entry cannot be read (its block or zlib stream is broken).
    Read {
        /// Its type.
        kind: FourCC,
        /// Its id.
        id: u32,
        /// The archive reader's error.
        source: retro_anim::Error,
    },
    /// The resource's bytes do not parse (or an ANIM does not decode).
    Parse {
        /// Its type.
        kind: FourCC,
        /// Its id.
        id: u32,
        /// The reader's error, naming the field and offset.
        source: retro_anim::Error,
    },
    /// The EVNT an animation names cannot be had (events are named once more, after the
    /// animation's reference to them).
    Events {
        /// The EVNT id.
        id: u32,
        /// Why: [`CharacterError::Missing`] or [`CharacterError::Read`].
        source: Box<CharacterError>,
    },
    /// An ANCS of an archive cannot be read or parsed.
    Ancs {
        /// The archive's label.
        archive: String,
        /// The ANCS id.
        id: u32,
        /// The reader's error.
        source: retro_anim::Error,
    },
    /// The character's model and skin do not fit its skeleton (or the model's geometry cannot
    /// be decoded).
    Skin {
        /// CMDL id.
        model: u32,
        /// CSKR id.
        skin: u32,
        /// CINF id.
        skeleton: u32,
        /// The exporter's error.
        source: ExportError,
    },
    /// The glTF document cannot be built.
    Export(ExportError),
    /// The caller's sink (writing the GLB) failed; shows the sink's error as it is.
    Write(BoxError),
    /// Any other error a caller adds to a report (an archive it could not read); shows it as
    /// it is.
    Other(BoxError),
}

impl fmt::Display for CharacterError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CharacterError::Missing { kind, id } => {
                write!(f, "{} 0x{id:08X} is in none of the archives", kind.as_str())
            }
            CharacterError::Read { kind, id, .. } | CharacterError::Parse { kind, id, .. } => {
                write!(f, "{} 0x{id:08X}", kind.as_str())
            }
            CharacterError::Events { id, .. } => write!(f, "EVNT 0x{id:08X}"),
            CharacterError::Ancs { archive, id, .. } => write!(f, "{archive}: ANCS 0x{id:08X}"),
            CharacterError::Skin {
                model,
                skin,
                skeleton,
                ..
            } => write!(
                f,
                "CMDL 0x{model:08X} + CSKR 0x{skin:08X} on CINF 0x{skeleton:08X}"
            ),
            CharacterError::Export(_) => write!(f, "glTF export"),
            CharacterError::Write(e) | CharacterError::Other(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for CharacterError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            CharacterError::Missing { .. } => None,
            CharacterError::Read { source, .. }
            | CharacterError::Parse { source, .. }
            | CharacterError::Ancs { source, .. } => Some(source),
            CharacterError::Events { source, .. } => Some(source.as_ref()),
            CharacterError::Skin { source, .. } => Some(source),
            CharacterError::Export(e) => Some(e),
            // Transparent: the caller's error is shown itself, so its cause comes next.
            CharacterError::Write(e) | CharacterError::Other(e) => e.source(),
        }
    }
}

/// An error and its causes on one line (the core's [`retro_anim::error::chain`]).
pub use retro_anim::error::chain as error_chain;

/// One problem of an export, as `extract` lists it: `CHARACTER: error chain`, with `; exported
/// with the bone mesh` when a broken model was replaced.
#[derive(Debug)]
pub struct Failure {
    /// The character's name (none for problems outside any character).
    pub character: Option<String>,
    /// What went wrong.
    pub error: CharacterError,
    /// The character's model was broken and the bone mesh was exported instead.
    pub bone_mesh_fallback: bool,
}

impl Failure {
    pub(super) fn of(character: &str, error: CharacterError) -> Self {
        Failure {
            character: Some(character.to_string()),
            error,
            bone_mesh_fallback: false,
        }
    }

    /// A problem found outside this module (an archive the caller could not read).
    pub fn other(error: BoxError) -> Self {
        Failure {
            character: None,
            error: CharacterError::Other(error),
            bone_mesh_fallback: false,
        }
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(c) = &self.character {
            write!(f, "{c}: ")?;
        }
        f.write_str(&error_chain(&self.error))?;
        if self.bone_mesh_fallback {
            f.write_str("; exported with the bone mesh")?;
        }
        Ok(())
    }
}
