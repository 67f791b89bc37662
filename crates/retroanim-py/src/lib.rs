//! `import retroanim`: the Python package over [`retro_anim`] and [`retro_anim_gltf`].
//!
//! Each Python function is a thin front end like a CLI command: arguments in, one library call
//! (without the GIL, panics caught), the result out as Python objects and numpy arrays.

mod anim;
mod args;
mod convert;
mod disc;
mod errors;
mod extract;
mod files;
mod ops;
mod pak;
mod progress;
mod stats;

use pyo3::prelude::*;

/// Metroid Prime animations from Python: read, decode (numpy), pose, encode, verify and convert
/// ANIM, CINF, EVNT, CSKR, CMDL, ANCS and PAK files of Metroid Prime 1 and 2, and the PAKs of
/// their GameCube disc images.
#[pymodule]
#[pyo3(name = "retroanim")]
fn retroanim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_class::<anim::PyAnim>()?;
    m.add_class::<anim::PyAnimation>()?;
    m.add_class::<files::PyCinf>()?;
    m.add_class::<files::PyBone>()?;
    m.add_class::<files::PyEvnt>()?;
    m.add_class::<files::PyEvent>()?;
    m.add_class::<files::PyCskr>()?;
    m.add_class::<files::PyCmdl>()?;
    m.add_class::<files::PyAncs>()?;
    m.add_class::<files::PyCharacter>()?;
    m.add_class::<files::PyCharacterAnimation>()?;
    m.add_class::<files::PyFinding>()?;
    m.add_class::<pak::PyPak>()?;
    m.add_class::<pak::PyResource>()?;
    m.add_class::<stats::PyStats>()?;
    m.add_class::<disc::PyDisc>()?;
    m.add_class::<extract::PyExtraction>()?;
    m.add_function(wrap_pyfunction!(extract::extract_characters, m)?)?;
    m.add_function(wrap_pyfunction!(stats::stats, m)?)?;
    convert::register(m)?;
    ops::register(m)?;
    Ok(())
}
