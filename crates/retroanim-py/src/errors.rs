//! Errors across the boundary: `retro_anim::Error` becomes `retroanim.FormatError` (a
//! `ValueError`) carrying the field and offset, bad arguments become `ValueError`, and a panic
//! anywhere in a call becomes `retroanim.InternalError` instead of unwinding into Python.

use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use retro_anim::Error;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

pyo3::create_exception!(
    retroanim,
    FormatError,
    PyValueError,
    "The bytes are not a well-formed file of the expected format.\n\n\
     Attributes: ``field`` (the field being read, e.g. ``\"resource count\"``), ``offset`` (its\n\
     byte offset in the file, or None), ``bit_offset`` (for a version 2 bitstream: the bit,\n\
     counted from the stream's first bit), ``kind`` (``\"eof\"``, ``\"count\"``, ``\"version\"``,\n\
     ``\"value\"``, ``\"bitstream\"``, ``\"inconsistent\"``, ``\"json\"``,\n\
     ``\"disc\"``) and ``found_format``\n\
     (the format the bytes do read as, when they are another format)."
);

pyo3::create_exception!(
    retroanim,
    InternalError,
    PyRuntimeError,
    "A bug in retroanim: the native code failed where it never should (please report it with\n\
     the input)."
);

/// Where an error points: field, byte offset, bit offset and a short kind.
struct Location {
    field: Option<&'static str>,
    offset: Option<usize>,
    bit_offset: Option<u64>,
    kind: &'static str,
    found_format: Option<&'static str>,
}

fn locate(e: &Error) -> Location {
    let (field, kind) = match e {
        Error::UnexpectedEof { field, .. } => (Some(*field), "eof"),
        Error::CountTooLarge { field, .. } => (Some(*field), "count"),
        Error::UnknownVersion { .. } => (Some("version"), "version"),
        Error::BadValue { field, .. } => (Some(*field), "value"),
        Error::Inconsistent { field, .. } => (Some(*field), "inconsistent"),
        Error::BitstreamOverrun { .. } => (Some("bitstream"), "bitstream"),
        Error::WrongFormat { found, source, .. } => {
            return Location {
                found_format: Some(found.name()),
                ..locate(source)
            }
        }
        Error::WrongGame { source, .. } => return locate(source),
        Error::Json { .. } => (Some("JSON"), "json"),
        _ => (None, "other"),
    };
    let bit_offset = match e {
        Error::BitstreamOverrun { bit_offset, .. } => Some(*bit_offset),
        _ => None,
    };
    Location {
        field,
        offset: e.offset(),
        bit_offset,
        kind,
        found_format: None,
    }
}

/// The Python exception for a library error: `ValueError` for a caller's mistake
/// (`InvalidInput`), `FormatError` with the location for everything about the bytes.
pub fn to_py(e: Error) -> PyErr {
    to_py_in(e, "")
}

/// [`to_py`] with `prefix` before the message (the resource an error is about).
pub fn to_py_in(e: Error, prefix: &str) -> PyErr {
    if let Error::InvalidInput(_) = e {
        return PyValueError::new_err(format!("{prefix}{e}"));
    }
    let loc = locate(&e);
    format_error(format!("{prefix}{}", chain(&e)), &loc)
}

/// A `FormatError` with `message` and the attributes of `loc`.
fn format_error(message: String, loc: &Location) -> PyErr {
    Python::attach(|py| {
        let err = FormatError::new_err(message);
        let value = err.value(py);
        let set = || -> PyResult<()> {
            value.setattr("field", loc.field)?;
            value.setattr("offset", loc.offset)?;
            value.setattr("bit_offset", loc.bit_offset)?;
            value.setattr("kind", loc.kind)?;
            value.setattr("found_format", loc.found_format)?;
            Ok(())
        };
        match set() {
            Ok(()) => err,
            Err(e) => e,
        }
    })
}

/// The Python exception for a disc image error: `KeyError` for a file the disc does not have,
/// `OSError` (`FileNotFoundError`, ...) when the image cannot be read, `FormatError` (kind
/// ``"disc"``, with the field and disc offset when known) when it is not a GameCube disc or
/// its tables are damaged.
pub fn disc_to_py(e: &retro_anim_disc::DiscError) -> PyErr {
    use retro_anim_disc::DiscError;
    let message = chain(e);
    // The image could not be read (no such file, no permission): the cause is an I/O error.
    let mut cause = std::error::Error::source(e);
    while let Some(c) = cause {
        if let Some(io) = c.downcast_ref::<std::io::Error>() {
            return PyErr::from(std::io::Error::new(io.kind(), message));
        }
        cause = c.source();
    }
    let (field, offset) = match e {
        DiscError::NoSuchFile { .. } => return PyKeyError::new_err(message),
        DiscError::BadField { field, offset, .. } => (Some(*field), usize::try_from(*offset).ok()),
        DiscError::NotGameCube { .. } => (Some("disc magic"), Some(0x1C)),
        _ => (None, None),
    };
    format_error(
        message,
        &Location {
            field,
            offset,
            bit_offset: None,
            kind: "disc",
            found_format: None,
        },
    )
}

pub use retro_anim::error::chain;

/// `ValueError` with the error's text (glTF export and import errors, bad arguments).
pub fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Runs `f` without the GIL (other Python threads go on meanwhile), turning a panic into
/// `InternalError`.
pub fn guarded<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> T + Send,
{
    py.detach(|| catch_unwind(AssertUnwindSafe(f)))
        .map_err(|payload| {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            InternalError::new_err(format!("retroanim internal error: {what}"))
        })
}

/// Lets other Python threads run during a long stretch of work that needs the GIL (building
/// thousands of numpy arrays). Call [`GilTurns::offer`] between items: about every switch
/// interval it releases the GIL and pauses long enough for a waiting thread to take it.
///
/// Releasing and at once re-acquiring is not enough: CPython's waiting thread only forces a
/// switch when no other switch happened during its wait, and each quick re-acquire counts as
/// one, so it would wait for the whole loop.
pub struct GilTurns {
    since: Instant,
}

impl GilTurns {
    /// CPython's default switch interval (`sys.getswitchinterval()`).
    const INTERVAL: Duration = Duration::from_millis(5);
    /// Long enough for a thread blocked on the GIL to wake and take it.
    const PAUSE: Duration = Duration::from_micros(50);

    /// Gives other threads a turn if this one has held the GIL for a switch interval.
    pub fn offer(&mut self, py: Python<'_>) {
        if self.since.elapsed() >= Self::INTERVAL {
            py.detach(|| std::thread::sleep(Self::PAUSE));
            self.since = Instant::now();
        }
    }
}

impl Default for GilTurns {
    fn default() -> Self {
        GilTurns {
            since: Instant::now(),
        }
    }
}

/// [`guarded`] for a call that returns a library result.
pub fn run<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> retro_anim::Result<T> + Send,
{
    guarded(py, f)?.map_err(to_py)
}

/// Class attributes so that `FormatError("x").offset` is None, and the module's exceptions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let t = py.get_type::<FormatError>();
    for name in ["field", "offset", "bit_offset", "kind", "found_format"] {
        t.setattr(name, py.None())?;
    }
    m.add("FormatError", t)?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    Ok(())
}
