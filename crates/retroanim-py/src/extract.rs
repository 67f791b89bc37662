//! `extract_characters`: what `retroanim extract` writes, as bytes in memory.

use crate::anim::json_loads;
use crate::errors::guarded;
use crate::pak::PyPak;
use crate::progress::Progress;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use retro_anim_gltf::characters::{
    extract_characters as extract, list_characters, CharacterExportOptions, ResourceSet,
};
use std::collections::HashMap;
use std::sync::Mutex;

/// What :func:`extract_characters` made.
#[pyclass(frozen, module = "retroanim", name = "Extraction")]
pub struct PyExtraction {
    /// ``dict[str, bytes]``: each GLB by the file name ``retroanim extract`` gives it.
    #[pyo3(get)]
    files: Py<PyDict>,
    /// The ``index.json`` text ``retroanim extract`` writes: every character, its mesh and
    /// animations, the warnings and failures.
    #[pyo3(get)]
    index_json: String,
    /// What the exports changed or left out, each ``CHARACTER: warning``.
    #[pyo3(get)]
    warnings: Vec<String>,
    /// Every problem, each ``CHARACTER: why`` (a character that failed has no GLB).
    #[pyo3(get)]
    failures: Vec<String>,
}

#[pymethods]
impl PyExtraction {
    /// :attr:`index_json` parsed into Python objects.
    fn index<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_loads(py, &self.index_json)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "<retroanim.Extraction of {} characters, {} failures>",
            self.files.bind(py).len(),
            self.failures.len()
        )
    }
}

/// Every character of every ANCS in ``paks`` as a GLB with all its animations, as
/// ``retroanim extract`` writes them (resources are looked up across the archives, the first
/// archive winning, each read as its own game). ``in_place=True`` leaves out the root-motion
/// bone's channel. A character that cannot be exported is listed in
/// :attr:`Extraction.failures` instead of raising; the rest are still made, in parallel,
/// without the GIL. ``progress``, when given, is called as ``progress(done, total)`` after each
/// character (from the worker threads, with the GIL held); an exception it raises is raised
/// when the work is done.
#[pyfunction]
#[pyo3(signature = (paks, in_place = false, progress = None))]
pub fn extract_characters(
    py: Python<'_>,
    paks: Vec<PyRef<'_, PyPak>>,
    in_place: bool,
    progress: Option<Py<PyAny>>,
) -> PyResult<PyExtraction> {
    let progress = Progress::new(progress);
    let archives: Vec<(String, retro_anim::pak::Pak)> = paks
        .iter()
        .enumerate()
        .map(|(i, p)| (format!("paks[{i}]"), p.inner.clone()))
        .collect();
    let options = CharacterExportOptions {
        in_place,
        ..CharacterExportOptions::default()
    };
    let (glbs, report) = guarded(py, || {
        let set = ResourceSet::from_paks(archives);
        let glbs = Mutex::new(HashMap::new());
        let characters = list_characters(&set);
        progress.set_total(characters.characters.len());
        let tick = || progress.tick();
        let report = extract(&set, characters, &options, &tick, &|c, glb| {
            glbs.lock()
                .unwrap_or_else(|p| p.into_inner())
                .insert(c.file_name.clone(), glb.to_vec());
            Ok(())
        });
        (glbs.into_inner().unwrap_or_else(|p| p.into_inner()), report)
    })?;
    progress.finish()?;
    let files = PyDict::new(py);
    // In the index's (character) order, not the order the threads finished in.
    let mut glbs = glbs;
    for c in &report.characters {
        if let Some(glb) = glbs.remove(&c.character.file_name) {
            files.set_item(&c.character.file_name, PyBytes::new(py, &glb))?;
        }
    }
    let index_json = report.index_json();
    Ok(PyExtraction {
        files: files.unbind(),
        index_json,
        failures: report.failures.iter().map(|f| f.to_string()).collect(),
        warnings: report.warnings,
    })
}
