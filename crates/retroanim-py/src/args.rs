//! The arguments every function shares: games, modes, formats, compression names, and numpy
//! conversions of the caller's arrays.

use crate::errors::value_error;
use numpy::{Element, PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use retro_anim::detect::Format;
use retro_anim::pak::Compression;
use retro_anim::pose::{Interpolation, PoseMode};
use retro_anim::{DecodeMode, Game};

/// `"mp1"` / `"mp2"` (and the CLI's other spellings), or None.
pub fn game(name: Option<&str>) -> PyResult<Option<Game>> {
    name.map(|s| s.parse::<Game>().map_err(value_error))
        .transpose()
}

/// `"anim"`, `"cinf"`, ... (case-insensitive), or None.
pub fn format(name: Option<&str>) -> PyResult<Option<Format>> {
    name.map(|s| {
        s.parse::<Format>().map_err(|()| {
            value_error(format!(
                "unknown format {s:?} (expected anim, cinf, evnt, cmdl, cskr, ancs or pak)"
            ))
        })
    })
    .transpose()
}

/// `"engine"` or `"precise"`.
pub fn decode_mode(s: &str) -> PyResult<DecodeMode> {
    match s.to_ascii_lowercase().as_str() {
        "engine" => Ok(DecodeMode::Engine),
        "precise" => Ok(DecodeMode::Precise),
        _ => Err(value_error(format!(
            "unknown decode mode {s:?} (expected \"engine\" or \"precise\")"
        ))),
    }
}

/// The name of a decode mode.
pub fn decode_mode_name(m: DecodeMode) -> &'static str {
    match m {
        DecodeMode::Engine => "engine",
        DecodeMode::Precise => "precise",
    }
}

/// `"engine"` or `"baked"`.
pub fn pose_mode(s: &str) -> PyResult<PoseMode> {
    match s.to_ascii_lowercase().as_str() {
        "engine" => Ok(PoseMode::Engine),
        "baked" => Ok(PoseMode::Baked),
        _ => Err(value_error(format!(
            "unknown pose mode {s:?} (expected \"engine\" or \"baked\")"
        ))),
    }
}

/// `"engine"` or `"smooth"`.
pub fn interpolation(s: &str) -> PyResult<Interpolation> {
    match s.to_ascii_lowercase().as_str() {
        "engine" => Ok(Interpolation::Engine),
        "smooth" => Ok(Interpolation::Smooth),
        _ => Err(value_error(format!(
            "unknown interpolation {s:?} (expected \"engine\" or \"smooth\")"
        ))),
    }
}

/// `"auto"`, `"zlib"`, `"lzo"` or `"stored"`.
pub fn compression(s: &str) -> PyResult<Compression> {
    match s.to_ascii_lowercase().as_str() {
        "auto" => Ok(Compression::Auto),
        "zlib" => Ok(Compression::Zlib),
        "lzo" => Ok(Compression::Lzo),
        "stored" => Ok(Compression::Stored),
        _ => Err(value_error(format!(
            "unknown compression {s:?} (expected auto, zlib, lzo or stored)"
        ))),
    }
}

/// A four-character resource type such as `"ANIM"`.
pub fn fourcc(s: &str) -> PyResult<retro_anim::pak::FourCC> {
    s.parse().map_err(crate::errors::to_py)
}

/// `obj` as a C-contiguous numpy array of `T` (`numpy.ascontiguousarray(obj, dtype)`), with
/// `ndim` dimensions and, where given, these sizes.
pub fn array<'py, T: Element>(
    py: Python<'py>,
    obj: &Bound<'py, PyAny>,
    what: &str,
    shape: &[Option<usize>],
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let np = py.import("numpy")?;
    let dtype = numpy::dtype::<T>(py);
    let a = np.call_method1("ascontiguousarray", (obj, dtype))?;
    let a = a
        .cast_into::<PyArrayDyn<T>>()
        .map_err(|e| value_error(format!("{what}: {e}")))?;
    let got = a.shape().to_vec();
    let fits = got.len() == shape.len()
        && got
            .iter()
            .zip(shape)
            .all(|(g, s)| s.is_none_or(|s| s == *g));
    if !fits {
        let want: Vec<String> = shape
            .iter()
            .map(|s| s.map_or("n".to_string(), |n| n.to_string()))
            .collect();
        return Err(value_error(format!(
            "{what} has shape {got:?}, expected ({})",
            want.join(", ")
        )));
    }
    Ok(a)
}

/// A copy of a contiguous array's elements.
pub fn to_vec<T: Element + Copy>(a: &Bound<'_, PyArrayDyn<T>>) -> PyResult<Vec<T>> {
    Ok(a.readonly().as_slice().map_err(value_error)?.to_vec())
}

/// A 1-D numpy array owning `v` (no copy).
pub fn vec1<T: Element>(py: Python<'_>, v: Vec<T>) -> Py<PyArray1<T>> {
    PyArray1::from_vec(py, v).unbind()
}
