//! `convert`: a skeleton and its animations carried to the other game.

use crate::anim::PyAnim;
use crate::args;
use crate::errors::{run, to_py_in, value_error};
use crate::files::{PyCinf, PyCskr};
use pyo3::prelude::*;
use retro_anim::convert::{convert_character, convert_cskr, ConvertOptions};
use std::collections::BTreeMap;

/// What :func:`convert` made: the skeleton and animations in the target game's layout, the
/// bone map, and what changed beyond ids and layout.
#[pyclass(frozen, module = "retroanim", name = "Conversion")]
pub struct PyConversion {
    /// The converted skeleton (:class:`Cinf`).
    #[pyo3(get)]
    cinf: Py<PyCinf>,
    /// The converted animations (:class:`Anim`), in the order given.
    #[pyo3(get)]
    anims: Vec<Py<PyAnim>>,
    /// ``{source bone id: target bone id}`` for every bone of the skeleton.
    #[pyo3(get)]
    bone_map: BTreeMap<u32, u32>,
    /// The converted skin rules (:class:`Cskr`), when a skin was given.
    #[pyo3(get)]
    skin: Option<Py<PyCskr>>,
    /// Notes on the skeleton and the skin (e.g. a root that does not rest at the origin).
    #[pyo3(get)]
    notes: Vec<String>,
    /// Notes per animation (channels left out, scale dropped, an EVNT id Echoes cannot hold).
    #[pyo3(get)]
    anim_notes: Vec<Vec<String>>,
}

/// Converts ``skeleton`` and the animations played on it to ``to`` (``"mp1"`` or ``"mp2"``):
/// bone ids renumbered for the target game, every stored key carried over (version 2 keeps its
/// integers, so the target decodes the same values). Echoes scale cannot go to Metroid Prime:
/// ``drop_scale=True`` leaves it out, otherwise :class:`ValueError` names the bone.
/// ``evnt_id`` goes into Metroid Prime animations (0: none). ``skin``, the character's
/// :class:`Cskr`, is converted too (its model is not).
#[pyfunction]
#[pyo3(signature = (skeleton, anims, to, *, skin = None, drop_scale = false, evnt_id = 0))]
pub fn convert(
    py: Python<'_>,
    skeleton: PyRef<'_, PyCinf>,
    anims: Vec<PyRef<'_, PyAnim>>,
    to: &str,
    skin: Option<PyRef<'_, PyCskr>>,
    drop_scale: bool,
    evnt_id: u32,
) -> PyResult<PyConversion> {
    let to = args::game(Some(to))?.ok_or_else(|| value_error("to: \"mp1\" or \"mp2\""))?;
    let raw: Vec<retro_anim::Anim> = anims.iter().map(|a| a.inner.clone()).collect();
    let opts = ConvertOptions {
        drop_scale,
        evnt_id,
    };
    let cinf = &skeleton.inner;
    let c = run(py, || convert_character(cinf, &raw, to, &opts))?;
    let mut notes = c.cinf.notes;
    let skin = match skin {
        Some(s) => {
            let inner = &s.inner;
            let converted = run(py, || convert_cskr(inner, &c.bone_map))?;
            notes.extend(converted.notes);
            Some(Py::new(
                py,
                PyCskr {
                    inner: converted.value,
                },
            )?)
        }
        None => None,
    };
    let mut out = Vec::with_capacity(c.anims.len());
    let mut anim_notes = Vec::with_capacity(c.anims.len());
    for (i, a) in c.anims.into_iter().enumerate() {
        let a = a.map_err(|e| to_py_in(e, &format!("animation {i}: ")))?;
        out.push(Py::new(py, PyAnim { inner: a.value })?);
        anim_notes.push(a.notes);
    }
    Ok(PyConversion {
        cinf: Py::new(
            py,
            PyCinf {
                inner: c.cinf.value,
            },
        )?,
        anims: out,
        bone_map: c.bone_map.pairs.into_iter().collect(),
        skin,
        notes,
        anim_notes,
    })
}

/// Adds the class and the function to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyConversion>()?;
    m.add_function(wrap_pyfunction!(convert, m)?)?;
    Ok(())
}
