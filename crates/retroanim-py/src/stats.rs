//! `stats`: what `retroanim stats` prints, over files given as bytes.

use crate::anim::json_loads;
use crate::args;
use crate::errors::guarded;
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use retro_anim::detect::Hints;
use retro_anim::error::chain;
use retro_anim::stats::AnimStats;

/// One file, or one ANIM of an archive, that could not be read: ``(file, resource, message)``
/// with ``file`` the position in the list given and ``resource`` the ANIM's id (None for the
/// file itself).
type Failure = (usize, Option<u32>, String);

/// Statistics over many ANIMs, as :func:`stats` gathers them.
#[pyclass(frozen, module = "retroanim", name = "Stats")]
pub struct PyStats {
    inner: AnimStats,
    /// ``list[tuple[int, Optional[int], str]]``: each file (by position) or ANIM of an archive
    /// (by id) that could not be read, and why. Such ANIMs count as unreadable.
    #[pyo3(get)]
    failures: Vec<Failure>,
}

#[pymethods]
impl PyStats {
    /// The JSON text ``retroanim stats --json`` prints.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// :meth:`to_json` parsed into Python objects.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_loads(py, &self.inner.to_json())
    }

    /// The table ``retroanim stats`` prints.
    fn __str__(&self) -> String {
        self.inner.to_text()
    }

    fn __repr__(&self) -> String {
        let first = self.inner.to_text();
        format!(
            "<retroanim.Stats: {}, {} failures>",
            first.lines().next().unwrap_or_default(),
            self.failures.len()
        )
    }
}

/// Statistics over every ANIM of ``files`` (each the bytes of a PAK, whose ANIMs are all
/// counted, or of one loose ANIM), as ``retroanim stats`` gathers them: versions, channels,
/// keys, intervals, bit widths, sizes and scratch-size rules. A file or ANIM that cannot be
/// read is listed in :attr:`Stats.failures` instead of raising. ``game`` forces the game of
/// loose ANIMs (archives tell their own).
#[pyfunction]
#[pyo3(signature = (files, game = None))]
pub fn stats(py: Python<'_>, files: Vec<PyBackedBytes>, game: Option<&str>) -> PyResult<PyStats> {
    let hints = Hints {
        game: args::game(game)?,
        ..Hints::default()
    };
    guarded(py, || {
        let mut inner = AnimStats::default();
        let mut failures = Vec::new();
        for (i, bytes) in files.iter().enumerate() {
            match inner.add_file(bytes, &hints, &|| {}).result {
                Ok(bad) => {
                    failures.extend(bad.into_iter().map(|f| (i, Some(f.id), chain(&f.error))))
                }
                Err(e) => failures.push((i, None, chain(&e))),
            }
        }
        PyStats { inner, failures }
    })
}
