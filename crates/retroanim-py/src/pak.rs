//! `Pak` (a game archive) and `Resource` (one entry, inflated only when its data is asked for).

use crate::anim::{json_loads, Flat, PyAnim};
use crate::args;
use crate::errors::{guarded, run, to_py_in, value_error, GilTurns};
use crate::files::{PyAncs, PyCinf, PyCmdl, PyCskr, PyEvnt, PyFinding};
use crate::progress::Progress;
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use pyo3::types::{PyBytes, PyDict, PyList};
use retro_anim::detect::{detect_game, Format};
use retro_anim::file::parse_as;
use retro_anim::pak::{NamedResource, NewResource, Pak};
use retro_anim::Game;

/// A PAK archive of Metroid Prime 1 (zlib) or 2 (LZO): its resources by index, id, type and
/// name. Iterating gives :class:`Resource` objects without inflating anything; a resource's
/// ``data`` is inflated when asked for. Archives are immutable: :meth:`replace` returns a new
/// one.
#[pyclass(frozen, eq, module = "retroanim", name = "Pak")]
#[derive(PartialEq)]
pub struct PyPak {
    pub inner: Pak,
}

/// One entry of a :class:`Pak`.
#[pyclass(frozen, module = "retroanim", name = "Resource")]
pub struct PyResource {
    pak: Py<PyPak>,
    /// Index in the resource table.
    #[pyo3(get)]
    index: usize,
    /// Resource id.
    #[pyo3(get)]
    id: u32,
    kind: retro_anim::pak::FourCC,
    /// Whether the block is compressed.
    #[pyo3(get)]
    compressed: bool,
    /// File offset of the block.
    #[pyo3(get)]
    offset: u32,
    /// Bytes the block occupies in the archive (padding included).
    #[pyo3(get)]
    size: u32,
}

/// A resource for :meth:`Pak.build`: ``(type, id, data)`` or ``(type, id, data, compression)``.
#[derive(FromPyObject)]
enum NewArg {
    Plain((String, u32, PyBackedBytes)),
    Compressed((String, u32, PyBackedBytes, String)),
}

impl PyPak {
    /// Parses `data` as a PAK of `game` (detected when None), without the GIL.
    pub fn parse(py: Python<'_>, data: &[u8], game: Option<&str>) -> PyResult<Self> {
        let game = args::game(game)?;
        let inner = run(py, || {
            let game = game.unwrap_or_else(|| detect_game(data, Format::Pak));
            parse_as(data, Format::Pak, |b| Pak::parse(b, game))
        })?;
        Ok(PyPak { inner })
    }

    fn resource(slf: &Bound<'_, PyPak>, index: usize) -> PyResource {
        let e = slf.get().inner.resources()[index];
        PyResource {
            pak: slf.clone().unbind(),
            index,
            id: e.id,
            kind: e.kind,
            compressed: e.is_compressed(),
            offset: e.offset,
            size: e.size,
        }
    }
}

#[pymethods]
impl PyPak {
    /// Parses an archive. ``game`` is ``"mp1"`` or ``"mp2"``; None detects it (LZO blocks mean
    /// MP2). Raises :class:`FormatError` when the tables cannot be read.
    #[staticmethod]
    #[pyo3(signature = (data, game = None))]
    fn from_bytes(py: Python<'_>, data: PyBackedBytes, game: Option<&str>) -> PyResult<Self> {
        PyPak::parse(py, &data, game)
    }

    /// Lays out a new archive as the game's packer does: ``resources`` is a sequence of
    /// ``(type, id, data)`` or ``(type, id, data, compression)`` tuples (compression
    /// ``"auto"`` — the game's rule per type —, ``"zlib"`` (MP1), ``"lzo"`` (MP2) or
    /// ``"stored"``), ``names`` of ``(name, type, id)`` tuples.
    #[staticmethod]
    #[pyo3(signature = (resources, names = None, game = "mp1", compression = "auto"))]
    fn build(
        py: Python<'_>,
        resources: Vec<NewArg>,
        names: Option<Vec<(String, String, u32)>>,
        game: &str,
        compression: &str,
    ) -> PyResult<Self> {
        let game = args::game(Some(game))?.unwrap_or(Game::Mp1);
        let default = args::compression(compression)?;
        let mut new = Vec::with_capacity(resources.len());
        for r in &resources {
            let (kind, id, data, comp) = match r {
                NewArg::Plain((k, id, d)) => (k, *id, d, default),
                NewArg::Compressed((k, id, d, c)) => (k, *id, d, args::compression(c)?),
            };
            new.push(NewResource {
                kind: args::fourcc(kind)?,
                id,
                data,
                compression: comp,
            });
        }
        let names = names
            .unwrap_or_default()
            .into_iter()
            .map(|(name, kind, id)| {
                Ok(NamedResource {
                    kind: args::fourcc(&kind)?,
                    id,
                    name: name.into_bytes(),
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        let inner = run(py, || Pak::build(game, names, &new))?;
        Ok(PyPak { inner })
    }

    /// The archive's bytes (for a parsed archive: the input, byte for byte).
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = guarded(py, || self.inner.write())?;
        Ok(PyBytes::new(py, &bytes))
    }

    fn __bytes__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        self.to_bytes(py)
    }

    /// ``"mp1"`` or ``"mp2"``: the game whose compression the archive uses.
    #[getter]
    fn game(&self) -> &'static str {
        self.inner.game().name()
    }

    /// Every entry of the resource table, in file order (nothing is inflated).
    #[getter]
    fn resources(slf: &Bound<'_, Self>) -> Vec<PyResource> {
        (0..slf.get().inner.resources().len())
            .map(|i| PyPak::resource(slf, i))
            .collect()
    }

    /// The named-resource table: ``(name, type, id)`` tuples in file order.
    #[getter]
    fn names(&self) -> Vec<(String, String, u32)> {
        self.inner
            .names()
            .iter()
            .map(|n| {
                (
                    n.name_str().into_owned(),
                    n.kind.as_str().into_owned(),
                    n.id,
                )
            })
            .collect()
    }

    fn __len__(&self) -> usize {
        self.inner.resources().len()
    }

    fn __iter__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        Ok(PyList::new(slf.py(), PyPak::resources(slf))?
            .as_any()
            .try_iter()?
            .into_any())
    }

    /// The entry at ``index`` of the resource table (negative counts from the end).
    fn __getitem__(slf: &Bound<'_, Self>, index: isize) -> PyResult<PyResource> {
        let n = slf.get().inner.resources().len();
        let i = if index < 0 {
            n.checked_sub(index.unsigned_abs())
        } else {
            Some(index as usize).filter(|&i| i < n)
        };
        match i {
            Some(i) => Ok(PyPak::resource(slf, i)),
            None => Err(PyIndexError::new_err(format!(
                "resource index {index}, but the archive has {n}"
            ))),
        }
    }

    /// Whether a resource has id ``id``.
    fn __contains__(&self, id: u32) -> bool {
        self.inner.find_id(id).is_some()
    }

    /// The first entry with this id (and type, e.g. ``"ANIM"``, if given), or None.
    #[pyo3(signature = (id, type_ = None))]
    fn find(slf: &Bound<'_, Self>, id: u32, type_: Option<&str>) -> PyResult<Option<PyResource>> {
        let pak = &slf.get().inner;
        let i = match type_ {
            Some(t) => pak.find(args::fourcc(t)?, id),
            None => pak.find_id(id),
        };
        Ok(i.map(|i| PyPak::resource(slf, i)))
    }

    /// The entry the name table gives ``name`` (case-insensitive, as the engine looks names
    /// up), or None.
    fn find_name(slf: &Bound<'_, Self>, name: &str) -> Option<PyResource> {
        let pak = &slf.get().inner;
        let n = pak.find_name(name)?;
        pak.find(n.kind, n.id).map(|i| PyPak::resource(slf, i))
    }

    /// A new archive with every resource of id ``id`` holding ``data``, stored as
    /// ``compression`` says (``"auto"``: the game's rule for the type). An ANIM's data must
    /// read as an ANIM of the archive's game.
    #[pyo3(signature = (id, data, compression = "auto"))]
    fn replace(
        &self,
        py: Python<'_>,
        id: u32,
        data: PyBackedBytes,
        compression: &str,
    ) -> PyResult<PyPak> {
        let c = args::compression(compression)?;
        let (inner, _) = run(py, || self.inner.replace_id(id, &data, c))?;
        Ok(PyPak { inner })
    }

    /// Decodes every ANIM of the archive (in parallel, without the GIL) into a dict of
    /// resource id → :class:`Animation`. ``errors="raise"`` raises :class:`FormatError`
    /// (naming the resource) at the first ANIM that cannot be read; ``"skip"`` leaves such
    /// ANIMs out. An id listed twice keeps its first entry. ``progress``, when given, is called
    /// as ``progress(done, total)`` after each ANIM (from the worker threads, with the GIL
    /// held); an exception it raises is raised when the work is done.
    #[pyo3(signature = (mode = "engine", errors = "raise", progress = None))]
    fn decode_anims<'py>(
        &self,
        py: Python<'py>,
        mode: &str,
        errors: &str,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let mode = args::decode_mode(mode)?;
        let skip = match errors {
            "raise" => false,
            "skip" => true,
            _ => {
                return Err(value_error(format!(
                    "errors={errors:?}: expected \"raise\" or \"skip\""
                )))
            }
        };
        let progress = Progress::new(progress);
        progress.set_total(retro_anim::batch::anim_resources(&self.inner).len());
        let found = guarded(py, || {
            retro_anim::batch::map_anims(&self.inner, mode, |r, a| {
                let flat = a.map(|a| Flat::new(&a, Some(mode)));
                progress.tick();
                (r, flat)
            })
        })?;
        progress.finish()?;
        let out = PyDict::new(py);
        // Building the numpy arrays needs the GIL; on a large archive that would stall the
        // other Python threads for the whole loop.
        let mut turns = GilTurns::default();
        for (r, flat) in found {
            turns.offer(py);
            match flat {
                Ok(flat) => {
                    if !out.contains(r.id)? {
                        out.set_item(r.id, flat.into_py(py)?)?;
                    }
                }
                Err(_) if skip => {}
                Err(e) => return Err(to_py_in(e, &format!("ANIM 0x{:08X}: ", r.id))),
            }
        }
        Ok(out)
    }

    /// The listing ``retroanim pak list --json`` prints: header, names, and every resource with
    /// its sizes and the SHA-256 of its data (inflates everything).
    fn to_json(&self, py: Python<'_>) -> PyResult<String> {
        run(py, || self.inner.to_listing_json())
    }

    /// :meth:`to_json` parsed into Python objects.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_loads(py, &self.to_json(py)?)
    }

    /// The archive's broken engine rules (alignment, sizes, types; not its resources').
    fn validate(&self, py: Python<'_>) -> PyResult<Vec<PyFinding>> {
        Ok(PyFinding::list(guarded(py, || self.inner.validate())?))
    }

    fn __repr__(&self) -> String {
        format!(
            "<retroanim.Pak {} with {} resources, {} names>",
            self.game(),
            self.inner.resources().len(),
            self.inner.names().len()
        )
    }
}

#[pymethods]
impl PyResource {
    /// The resource type, e.g. ``"ANIM"``.
    #[getter(r#type)]
    fn kind(&self) -> String {
        self.kind.as_str().into_owned()
    }

    /// The name the archive's name table gives this resource, if any.
    #[getter]
    fn name(&self, py: Python<'_>) -> Option<String> {
        let pak = &self.pak.bind(py).get().inner;
        pak.names()
            .iter()
            .find(|n| n.kind == self.kind && n.id == self.id)
            .map(|n| n.name_str().into_owned())
    }

    /// The resource's bytes, inflated (without the GIL) if the block is compressed. A stored
    /// block comes with its 0xFF padding to 32 bytes, as the engine reads it.
    #[getter]
    fn data<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let pak = &self.pak.bind(py).get().inner;
        let data = run(py, || pak.resource_data(self.index).map(|d| d.into_owned()))?;
        Ok(PyBytes::new(py, &data))
    }

    /// The resource parsed as its type (:class:`Anim`, :class:`Cinf`, :class:`Evnt`,
    /// :class:`Cmdl`, :class:`Cskr` or :class:`Ancs`), of the archive's game.
    fn parse<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let Some(format) = Format::from_fourcc(&self.kind.0) else {
            return Err(value_error(format!(
                "{} resources are not a format retroanim reads",
                self.kind.as_str()
            )));
        };
        let pak = &self.pak.bind(py).get().inner;
        let data = run(py, || pak.resource_data(self.index).map(|d| d.into_owned()))?;
        typed(py, &data, format, Some(pak.game().name()))
    }

    fn __repr__(&self) -> String {
        format!(
            "<retroanim.Resource {} 0x{:08X} ({} bytes{})>",
            self.kind.as_str(),
            self.id,
            self.size,
            if self.compressed { ", compressed" } else { "" }
        )
    }
}

/// The typed object for a parsed file of `format`.
pub fn typed<'py>(
    py: Python<'py>,
    data: &[u8],
    format: Format,
    game: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    Ok(match format {
        Format::Anim => Bound::new(py, PyAnim::parse(py, data, game)?)?.into_any(),
        Format::Cinf => Bound::new(py, PyCinf::parse(py, data, game)?)?.into_any(),
        Format::Evnt => Bound::new(py, PyEvnt::parse(py, data, game)?)?.into_any(),
        Format::Cmdl => Bound::new(py, PyCmdl::parse(py, data, game)?)?.into_any(),
        Format::Cskr => Bound::new(py, PyCskr::parse(py, data, game)?)?.into_any(),
        Format::Ancs => Bound::new(py, PyAncs::parse(py, data, game)?)?.into_any(),
        Format::Pak => Bound::new(py, PyPak::parse(py, data, game)?)?.into_any(),
    })
}
