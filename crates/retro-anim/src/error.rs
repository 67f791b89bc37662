//! The one error type of the core crate.

use core::fmt;

/// Result alias used throughout the crate.
pub type Result<T> = core::result::Result<T, Error>;

/// Everything that can go wrong while reading or checking a file.
///
/// Every variant names the field being read and where it sits, so that a user can look at the
/// offending bytes with a hex editor.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// The input ended before `field` could be read.
    UnexpectedEof {
        /// What was being read.
        field: &'static str,
        /// Byte offset where the field starts.
        offset: usize,
        /// Bytes the field needs.
        needed: usize,
        /// Bytes that were left.
        available: usize,
    },
    /// A count asks for more elements than the rest of the input could hold.
    CountTooLarge {
        /// The count field.
        field: &'static str,
        /// Byte offset of the count.
        offset: usize,
        /// The stored count.
        count: u64,
        /// The largest count the remaining bytes can justify.
        max: u64,
    },
    /// A version word the reader does not know.
    UnknownVersion {
        /// What kind of file.
        format: &'static str,
        /// Byte offset of the version word.
        offset: usize,
        /// The stored value.
        found: u32,
    },
    /// A field holds a value the layout cannot accept.
    BadValue {
        /// The field.
        field: &'static str,
        /// Byte offset of the field.
        offset: usize,
        /// Why the value is wrong.
        reason: String,
    },
    /// The v2 bitstream ended before every key was read.
    BitstreamOverrun {
        /// Bit offset (from the first bitstream bit) of the field that could not be read.
        bit_offset: u64,
        /// Byte offset of the bitstream in the file.
        stream_offset: usize,
        /// Key ordinal being read.
        key: u32,
        /// Channel index being read.
        channel: usize,
    },
    /// Stored counts disagree with each other, so the data cannot be decoded.
    Inconsistent {
        /// The field whose value disagrees.
        field: &'static str,
        /// Byte offset of that field.
        offset: usize,
        /// What disagrees with what.
        reason: String,
    },
    /// An operation needs a value the caller passed wrongly (encoders, builders).
    InvalidInput(String),
    /// The bytes are not the format that was expected, but read cleanly as another.
    WrongFormat {
        /// What the caller needed.
        expected: crate::detect::Format,
        /// What the bytes read as.
        found: crate::detect::Format,
        /// The error of reading them as `expected`.
        source: Box<Error>,
    },
    /// The bytes are the right format for the other game: a Metroid Prime skeleton given for
    /// an Echoes animation, or the reverse.
    WrongGame {
        /// The format both readings share.
        format: crate::detect::Format,
        /// The game the caller needed (the animation's, or `--game`).
        expected: crate::Game,
        /// The game whose layout the bytes read as.
        found: crate::Game,
        /// The error of reading them as `expected`.
        source: Box<Error>,
    },
    /// A JSON document (the canonical decoded form) could not be read.
    Json {
        /// Line of the problem (1-based).
        line: usize,
        /// Column of the problem (1-based).
        column: usize,
        /// What is wrong, as the JSON reader says it.
        message: String,
    },
}

impl Error {
    /// The byte offset in the file that the error is about: the field's, or for a bitstream
    /// overrun the byte holding the bit (within its big-endian 32-bit word). None for errors
    /// that are not about a place in the bytes (JSON, the caller's input).
    pub fn offset(&self) -> Option<usize> {
        match self {
            Error::UnexpectedEof { offset, .. }
            | Error::CountTooLarge { offset, .. }
            | Error::UnknownVersion { offset, .. }
            | Error::BadValue { offset, .. }
            | Error::Inconsistent { offset, .. } => Some(*offset),
            Error::BitstreamOverrun {
                bit_offset,
                stream_offset,
                ..
            } => usize::try_from(bit_offset / 8)
                .ok()
                .and_then(|b| stream_offset.checked_add(b)),
            Error::WrongFormat { source, .. } | Error::WrongGame { source, .. } => source.offset(),
            Error::InvalidInput(_) | Error::Json { .. } => None,
        }
    }

    /// The same error with `what` (the structure it was read for, such as a PAK resource) put
    /// before its reason; errors without a reason are returned unchanged.
    pub(crate) fn within(self, what: &str) -> Error {
        match self {
            Error::BadValue {
                field,
                offset,
                reason,
            } => Error::BadValue {
                field,
                offset,
                reason: format!("{what}: {reason}"),
            },
            Error::Inconsistent {
                field,
                offset,
                reason,
            } => Error::Inconsistent {
                field,
                offset,
                reason: format!("{what}: {reason}"),
            },
            other => other,
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::UnexpectedEof {
                field,
                offset,
                needed,
                available,
            } => write!(
                f,
                "unexpected end of file reading {field} at byte 0x{offset:X}: needs {needed} bytes, {available} left"
            ),
            Error::CountTooLarge {
                field,
                offset,
                count,
                max,
            } => write!(
                f,
                "{field} at byte 0x{offset:X} is {count}, but the remaining bytes hold at most {max}"
            ),
            Error::UnknownVersion {
                format,
                offset,
                found,
            } => write!(
                f,
                "unknown {format} version {found} at byte 0x{offset:X}"
            ),
            Error::BadValue {
                field,
                offset,
                reason,
            } => write!(f, "bad {field} at byte 0x{offset:X}: {reason}"),
            Error::BitstreamOverrun {
                bit_offset,
                stream_offset,
                key,
                channel,
            } => write!(
                f,
                "bitstream (at byte 0x{stream_offset:X}) ends at bit {bit_offset} while reading key {key} of channel {channel}"
            ),
            Error::Inconsistent {
                field,
                offset,
                reason,
            } => write!(f, "inconsistent {field} at byte 0x{offset:X}: {reason}"),
            Error::InvalidInput(s) => write!(f, "invalid input: {s}"),
            Error::Json { message, .. } => write!(f, "bad JSON: {message}"),
            Error::WrongFormat {
                expected,
                found,
                source,
            } => write!(
                f,
                "this is {}, not {} (read as {expected}: {source})",
                found.description(),
                expected.description()
            ),
            Error::WrongGame {
                format,
                expected,
                found,
                source,
            } => write!(
                f,
                "this is {} for {}, not {} (read as {expected}: {source})",
                format.description(),
                found.title(),
                expected.title()
            ),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::WrongFormat { source, .. } | Error::WrongGame { source, .. } => {
                Some(source.as_ref())
            }
            _ => None,
        }
    }
}

/// An error and its causes on one line, `outer: inner: …`, the way every front end prints
/// them. A cause whose text the line already holds is left out ([`Error::WrongFormat`] and
/// [`Error::WrongGame`] quote theirs in their own message).
pub fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut s = e.to_string();
    let mut cur = e.source();
    while let Some(c) = cur {
        let next = c.to_string();
        if !s.contains(&next) {
            s.push_str(": ");
            s.push_str(&next);
        }
        cur = c.source();
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_is_the_fields_byte_or_the_byte_holding_the_bit() {
        let eof = Error::UnexpectedEof {
            field: "x",
            offset: 0x6A,
            needed: 4,
            available: 1,
        };
        assert_eq!(eof.offset(), Some(0x6A));
        let bits = Error::BitstreamOverrun {
            bit_offset: 77,
            stream_offset: 0x100,
            key: 3,
            channel: 1,
        };
        assert_eq!(bits.offset(), Some(0x100 + 9));
        let wrapped = Error::WrongFormat {
            expected: crate::detect::Format::Anim,
            found: crate::detect::Format::Cinf,
            source: Box::new(eof),
        };
        assert_eq!(wrapped.offset(), Some(0x6A));
        assert_eq!(Error::InvalidInput("x".into()).offset(), None);
    }

    #[test]
    fn chain_quotes_each_cause_once() {
        let inner = Error::InvalidInput("x".into());
        let e = Error::WrongGame {
            format: crate::detect::Format::Cinf,
            expected: crate::Game::Mp2,
            found: crate::Game::Mp1,
            source: Box::new(inner),
        };
        assert_eq!(
            chain(&e),
            "this is a CINF skeleton for Metroid Prime, not Metroid Prime 2: Echoes (read as mp2: invalid input: x)"
        );
    }
}
