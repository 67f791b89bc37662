//! `Disc`: a GameCube disc image (ISO/GCM, RVZ, WIA, WBFS, CISO, GCZ, TGC) and its files.

use crate::args;
use crate::errors::{disc_to_py, guarded, run};
use crate::pak::PyPak;
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use pyo3::types::PyBytes;
use retro_anim::pak::Pak;
use retro_anim_disc::{paks, Disc};
use std::path::PathBuf;

/// A GameCube disc image, opened with the ``nod`` crate: its header, its files, and the PAK
/// archives on it. Files are read when asked for (:meth:`read`, :meth:`pak`); names are
/// full paths (``"/"`` between folders) or, when only one file has it, a file name, matched
/// case-insensitively as the console does.
#[pyclass(frozen, module = "retroanim", name = "Disc")]
pub struct PyDisc {
    inner: Disc,
}

impl PyDisc {
    fn file(&self, name: &str) -> PyResult<&retro_anim_disc::DiscFile> {
        self.inner.find(name).map_err(|e| disc_to_py(&e))
    }
}

#[pymethods]
impl PyDisc {
    /// Opens the image at ``path`` (a ``str`` or ``os.PathLike``). Raises ``OSError`` when it
    /// cannot be read and :class:`FormatError` when it is no GameCube disc image.
    #[staticmethod]
    fn open(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        guarded(py, || Disc::open(&path))?
            .map(|inner| PyDisc { inner })
            .map_err(|e| disc_to_py(&e))
    }

    /// Opens an image held in memory (any format :meth:`open` reads).
    #[staticmethod]
    fn from_bytes(py: Python<'_>, data: PyBackedBytes) -> PyResult<Self> {
        let bytes = data.to_vec();
        guarded(py, || Disc::from_bytes(bytes))?
            .map(|inner| PyDisc { inner })
            .map_err(|e| disc_to_py(&e))
    }

    /// The image format: ``"ISO"``, ``"RVZ"``, ``"WBFS"``, ...
    #[getter]
    fn format(&self) -> String {
        self.inner.format()
    }

    /// The six-character game id, e.g. ``"GM8E01"``.
    #[getter]
    fn game_id(&self) -> String {
        self.inner.game_id()
    }

    /// The title in the disc header.
    #[getter]
    fn title(&self) -> &str {
        self.inner.title()
    }

    /// The game the header's id names (``"mp1"``, ``"mp2"``), or None for another disc.
    #[getter]
    fn game(&self) -> Option<&'static str> {
        self.inner.header_game().map(|g| g.name())
    }

    /// The size in bytes of the disc the image stands for.
    #[getter]
    fn size(&self) -> u64 {
        self.inner.size()
    }

    /// Every file's path, in file-system order.
    #[getter]
    fn files(&self) -> Vec<String> {
        self.inner.files().iter().map(|f| f.path.clone()).collect()
    }

    /// Every ``.pak`` file's path, in file-system order.
    #[getter]
    fn paks(&self) -> Vec<String> {
        self.inner.paks().iter().map(|f| f.path.clone()).collect()
    }

    fn __contains__(&self, name: &str) -> bool {
        self.inner.find(name).is_ok()
    }

    /// The bytes of the file called ``name``. Raises ``KeyError`` (naming the disc's PAKs)
    /// when there is no such file.
    fn read<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyBytes>> {
        let file = self.file(name)?;
        let bytes = guarded(py, || self.inner.read(file))?.map_err(|e| disc_to_py(&e))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// The PAK archive called ``name``, read as ``game`` (default: the disc's game, else what
    /// the archive's content tells).
    #[pyo3(signature = (name, game = None))]
    fn pak(&self, py: Python<'_>, name: &str, game: Option<&str>) -> PyResult<PyPak> {
        let forced = args::game(game)?;
        let file = self.file(name)?;
        let bytes = guarded(py, || self.inner.read(file))?.map_err(|e| disc_to_py(&e))?;
        let game = self.inner.pak_game(&bytes, forced);
        let inner = run(py, || Pak::parse(&bytes, game))?;
        Ok(PyPak { inner })
    }

    /// The disc as JSON (header fields and every file), what ``retroanim info --json DISC``
    /// prints.
    fn to_json(&self) -> String {
        paks::disc_json(&self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "<retroanim.Disc {} {:?} ({}), {} files, {} PAKs>",
            self.inner.game_id(),
            self.inner.title(),
            self.inner.format(),
            self.inner.files().len(),
            self.inner.paks().len()
        )
    }
}
