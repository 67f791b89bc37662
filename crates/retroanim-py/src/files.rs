//! The other formats: `Cinf`, `Evnt`, `Cskr`, `Cmdl`, `Ancs`, each with `from_bytes` /
//! `to_bytes` / `to_json` and the fields a script reads; and `Finding`, one broken rule.

use crate::anim::json_loads;
use crate::args;
use crate::errors::run;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use pyo3::types::{PyBytes, PyDict};
use retro_anim::detect::{detect_game, Format};
use retro_anim::file::parse_as;
use retro_anim::{Finding, Game};

/// Everything the format classes share: parsing (format and game checked, without the GIL),
/// writing back, the canonical JSON.
macro_rules! file_class {
    ($py:ident, $name:literal, $rust:ty, $format:expr, $parse:expr, { $($extra:tt)* }) => {
        impl $py {
            /// Parses `data` as this format of `game` (detected when None), without the GIL.
            pub fn parse(py: Python<'_>, data: &[u8], game: Option<&str>) -> PyResult<Self> {
                let game = args::game(game)?;
                let inner = run(py, || {
                    let game = game.unwrap_or_else(|| detect_game(data, $format));
                    parse_as(data, $format, |b| ($parse)(b, game))
                })?;
                Ok($py { inner })
            }
        }

        #[pymethods]
        impl $py {
            /// Parses the file. ``game`` is ``"mp1"`` or ``"mp2"``; None detects it from the
            /// bytes. Raises :class:`FormatError` (naming the field and byte offset) when the
            /// bytes are not a well-formed file of this format.
            #[staticmethod]
            #[pyo3(signature = (data, game = None))]
            fn from_bytes(py: Python<'_>, data: PyBackedBytes, game: Option<&str>) -> PyResult<Self> {
                $py::parse(py, &data, game)
            }

            /// The file's bytes: the parsed input, byte for byte.
            fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
                PyBytes::new(py, &self.inner.write())
            }

            fn __bytes__<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
                self.to_bytes(py)
            }

            /// The canonical JSON text, what ``retroanim dump`` prints for this file.
            fn to_json(&self) -> String {
                self.inner.to_json()
            }

            /// :meth:`to_json` parsed into Python objects.
            fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                json_loads(py, &self.inner.to_json())
            }

            $($extra)*
        }
    };
}

/// One broken rule found by :func:`verify` (or a ``validate`` method).
#[pyclass(frozen, eq, module = "retroanim", name = "Finding")]
#[derive(PartialEq)]
pub struct PyFinding {
    /// ``"error"`` (the engine misreads the file) or ``"warning"`` (unusual, but the engine
    /// copes).
    #[pyo3(get)]
    severity: &'static str,
    /// Short rule name, e.g. ``"bitmap-last-frame"``.
    #[pyo3(get)]
    rule: &'static str,
    /// Byte offset of the field concerned.
    #[pyo3(get)]
    offset: usize,
    /// What is wrong.
    #[pyo3(get)]
    message: String,
}

impl PyFinding {
    /// The library's findings as Python objects.
    pub fn list(found: Vec<Finding>) -> Vec<PyFinding> {
        found
            .into_iter()
            .map(|f| PyFinding {
                severity: f.severity.as_str(),
                rule: f.rule,
                offset: f.offset,
                message: f.message,
            })
            .collect()
    }
}

#[pymethods]
impl PyFinding {
    /// Whether this is an error (not a warning).
    #[getter]
    fn is_error(&self) -> bool {
        self.severity == "error"
    }

    fn __str__(&self) -> String {
        format!(
            "{} [{}] at 0x{:X}: {}",
            self.severity, self.rule, self.offset, self.message
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "<retroanim.Finding {} [{}] at 0x{:X}: {}>",
            self.severity, self.rule, self.offset, self.message
        )
    }
}

/// A CINF skeleton: bones with parents and rest positions, the build order and bone names.
#[pyclass(frozen, eq, module = "retroanim", name = "Cinf")]
#[derive(PartialEq)]
pub struct PyCinf {
    pub inner: retro_anim::Cinf,
}

/// One bone of a :class:`Cinf`.
#[pyclass(frozen, module = "retroanim", name = "Bone")]
pub struct PyBone {
    /// Bone (segment) id.
    #[pyo3(get)]
    id: u32,
    /// The parent's id (the game's root sentinel, MP1 2 / MP2 97, for the root).
    #[pyo3(get)]
    parent_id: u32,
    /// Rest position in model space (x, y, z).
    #[pyo3(get)]
    origin: (f32, f32, f32),
    /// The bone's name from the name table, if it has one.
    #[pyo3(get)]
    name: Option<String>,
    /// The ids the bone links to (children and parent, as stored).
    #[pyo3(get)]
    linked_ids: Vec<u32>,
}

#[pymethods]
impl PyBone {
    fn __repr__(&self) -> String {
        format!(
            "<retroanim.Bone {} {:?} parent {} at ({}, {}, {})>",
            self.id,
            self.name.as_deref().unwrap_or(""),
            self.parent_id,
            self.origin.0,
            self.origin.1,
            self.origin.2
        )
    }
}

file_class!(
    PyCinf,
    "Cinf",
    retro_anim::Cinf,
    Format::Cinf,
    retro_anim::Cinf::parse,
    {
        /// ``"mp1"`` or ``"mp2"``.
        #[getter]
        fn game(&self) -> &'static str {
            self.inner.game.name()
        }

        /// The bones in file order.
        #[getter]
        fn bones(&self) -> Vec<PyBone> {
            self.inner
                .bones
                .iter()
                .map(|b| PyBone {
                    id: b.id,
                    parent_id: b.parent_id,
                    origin: (b.origin[0], b.origin[1], b.origin[2]),
                    name: self.inner.name_of(b.id),
                    linked_ids: b.linked_ids.clone(),
                })
                .collect()
        }

        /// The bone ids in file order.
        #[getter]
        fn bone_ids(&self) -> Vec<u32> {
            self.inner.bones.iter().map(|b| b.id).collect()
        }

        /// ``float32`` (bones, 3): the rest positions, in file order.
        #[getter]
        fn origins<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
            let flat: Vec<f32> = self.inner.bones.iter().flat_map(|b| b.origin).collect();
            let a = Array2::from_shape_vec((self.inner.bones.len(), 3), flat)
                .map_err(crate::errors::value_error)?;
            Ok(a.into_pyarray(py))
        }

        /// The name table: bone name → bone id.
        #[getter]
        fn names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
            let d = PyDict::new(py);
            for n in &self.inner.names {
                d.set_item(n.name_str(), n.bone_id)?;
            }
            Ok(d)
        }

        /// The build order the engine poses MP1 bones in.
        #[getter]
        fn build_order(&self) -> Vec<u32> {
            self.inner.build_order.clone()
        }

        /// The order :func:`pose` lists bones in (MP1: the build order, then any other bone; MP2:
        /// joints 0..N−1).
        #[getter]
        fn pose_order(&self) -> Vec<u32> {
            retro_anim::pose::bone_order(&self.inner)
        }

        /// The name of bone ``id``, if the name table has one.
        fn name_of(&self, id: u32) -> Option<String> {
            self.inner.name_of(id)
        }

        /// The parent of bone ``id`` (None for the root or an unknown bone).
        fn parent_of(&self, id: u32) -> Option<u32> {
            self.inner.parent_of(id)
        }

        /// The rest offset of bone ``id`` from its parent (its origin for the root).
        fn rest_offset(&self, id: u32) -> (f32, f32, f32) {
            let v = self.inner.rest_offset(id);
            (v[0], v[1], v[2])
        }

        /// The skeleton's broken engine rules (as ``retroanim verify`` reports them).
        fn validate(&self) -> Vec<PyFinding> {
            PyFinding::list(self.inner.validate())
        }

        fn __len__(&self) -> usize {
            self.inner.bones.len()
        }

        fn __repr__(&self) -> String {
            format!(
                "<retroanim.Cinf {} with {} bones, {} names>",
                self.inner.game.name(),
                self.inner.bones.len(),
                self.inner.names.len()
            )
        }
    }
);

/// An EVNT event file (MP1): the bool, int32, particle and sound events of an animation.
#[pyclass(frozen, eq, module = "retroanim", name = "Evnt")]
#[derive(PartialEq)]
pub struct PyEvnt {
    pub inner: retro_anim::evnt::Evnt,
}

/// One event of an :class:`Evnt`.
#[pyclass(frozen, module = "retroanim", name = "Event")]
pub struct PyEvent {
    /// When it fires, in seconds.
    #[pyo3(get)]
    time: f32,
    /// ``"bool"``, ``"int32"``, ``"particle"`` or ``"sound"``.
    #[pyo3(get)]
    kind: &'static str,
    /// The event's name.
    #[pyo3(get)]
    name: String,
    /// The stored POI type (0 Loop, 1 EmptyBool, 2 EmptyInt32, 4 SoundInt32, 5 Particle, 6
    /// UserEvent, 7 RandRate, 8 Sound).
    #[pyo3(get)]
    poi_type: u16,
}

#[pymethods]
impl PyEvent {
    fn __repr__(&self) -> String {
        format!(
            "<retroanim.Event {} {:?} at {} s>",
            self.kind, self.name, self.time
        )
    }
}

file_class!(
    PyEvnt,
    "Evnt",
    retro_anim::evnt::Evnt,
    Format::Evnt,
    |b: &[u8], _: Game| retro_anim::evnt::Evnt::parse(b),
    {
        /// ``"mp1"``: EVNT files are Metroid Prime 1's (MP2 keeps events in the ANCS).
        #[getter]
        fn game(&self) -> &'static str {
            Game::Mp1.name()
        }

        /// The file version (1 or 2; version 2 has sound events).
        #[getter]
        fn version(&self) -> u32 {
            self.inner.version
        }

        /// Every event in time order (:meth:`to_dict` has every stored field).
        #[getter]
        fn events(&self) -> Vec<PyEvent> {
            retro_anim_gltf::characters::event_markers(&self.inner)
                .into_iter()
                .map(|m| PyEvent {
                    time: m.time,
                    kind: m.kind,
                    name: m.name,
                    poi_type: m.poi_type,
                })
                .collect()
        }

        fn __len__(&self) -> usize {
            let e = &self.inner;
            e.bool_pois.len() + e.int32_pois.len() + e.particle_pois.len() + e.sound_pois.len()
        }

        fn __repr__(&self) -> String {
            format!(
                "<retroanim.Evnt version {} with {} events>",
                self.inner.version,
                self.__len__()
            )
        }
    }
);

/// A CSKR skin: which bones (with which weights) move each vertex of the model.
#[pyclass(frozen, eq, module = "retroanim", name = "Cskr")]
#[derive(PartialEq)]
pub struct PyCskr {
    pub inner: retro_anim::cskr::Cskr,
}

file_class!(
    PyCskr,
    "Cskr",
    retro_anim::cskr::Cskr,
    Format::Cskr,
    retro_anim::cskr::Cskr::parse,
    {
        /// ``"mp1"`` or ``"mp2"``.
        #[getter]
        fn game(&self) -> &'static str {
            self.inner.game().name()
        }

        /// Number of skin rules (bone-weight sets).
        #[getter]
        fn rule_count(&self) -> usize {
            self.inner.rules.len()
        }

        /// Number of vertices the rules cover.
        #[getter]
        fn vertex_count(&self) -> u64 {
            self.inner.vertex_total()
        }

        fn __repr__(&self) -> String {
            format!(
                "<retroanim.Cskr {} with {} rules over {} vertices>",
                self.game(),
                self.inner.rules.len(),
                self.inner.vertex_total()
            )
        }
    }
);

/// A CMDL model: vertex arrays, materials and surfaces.
#[pyclass(frozen, eq, module = "retroanim", name = "Cmdl")]
#[derive(PartialEq)]
pub struct PyCmdl {
    pub inner: retro_anim::cmdl::Cmdl,
}

file_class!(
    PyCmdl,
    "Cmdl",
    retro_anim::cmdl::Cmdl,
    Format::Cmdl,
    retro_anim::cmdl::Cmdl::parse,
    {
        /// ``"mp1"`` or ``"mp2"``.
        #[getter]
        fn game(&self) -> &'static str {
            self.inner.game.name()
        }

        /// The CMDL version word.
        #[getter]
        fn version(&self) -> u32 {
            self.inner.version
        }

        /// ``float32`` (vertices, 3): the position array.
        #[getter]
        fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
            let flat: Vec<f32> = self.inner.positions.iter().flatten().copied().collect();
            let a = Array2::from_shape_vec((self.inner.positions.len(), 3), flat)
                .map_err(crate::errors::value_error)?;
            Ok(a.into_pyarray(py))
        }

        /// The bounding box: ((min x, y, z), (max x, y, z)).
        #[getter]
        fn bounds(&self) -> ((f32, f32, f32), (f32, f32, f32)) {
            let (a, b) = (self.inner.bounds_min, self.inner.bounds_max);
            ((a[0], a[1], a[2]), (b[0], b[1], b[2]))
        }

        /// Number of surfaces (draw batches).
        #[getter]
        fn surface_count(&self) -> usize {
            self.inner.surfaces.len()
        }

        /// The model's broken engine rules.
        fn validate(&self) -> Vec<PyFinding> {
            PyFinding::list(self.inner.validate())
        }

        fn __repr__(&self) -> String {
            format!(
                "<retroanim.Cmdl {} version {}, {} positions, {} surfaces>",
                self.game(),
                self.inner.version,
                self.inner.positions.len(),
                self.inner.surfaces.len()
            )
        }
    }
);

/// An ANCS character set: characters (model, skin, skeleton) and their named animations.
#[pyclass(frozen, eq, module = "retroanim", name = "Ancs")]
#[derive(PartialEq)]
pub struct PyAncs {
    pub inner: retro_anim::ancs::Ancs,
}

/// One character of an :class:`Ancs`, as an extractor reports it.
#[pyclass(frozen, module = "retroanim", name = "Character")]
pub struct PyCharacter {
    /// The character's index (its map key).
    #[pyo3(get)]
    index: u32,
    /// Its name.
    #[pyo3(get)]
    name: String,
    /// Model (CMDL) id.
    #[pyo3(get)]
    cmdl: u32,
    /// Skin (CSKR) id.
    #[pyo3(get)]
    cskr: u32,
    /// Skeleton (CINF) id.
    #[pyo3(get)]
    cinf: u32,
    /// Overlay model and skin ids, if any.
    #[pyo3(get)]
    overlay: Option<(u32, u32)>,
    /// The named animations, in file order.
    #[pyo3(get)]
    animations: Vec<Py<PyCharacterAnimation>>,
}

/// One named animation of a :class:`Character`.
#[pyclass(frozen, module = "retroanim", name = "CharacterAnimation")]
pub struct PyCharacterAnimation {
    /// The animation's name.
    #[pyo3(get)]
    name: String,
    /// Its character-local id.
    #[pyo3(get)]
    local_id: u32,
    /// The name of the meta-animation it plays, if it resolves.
    #[pyo3(get)]
    meta_name: Option<String>,
    /// The ANIM ids it plays (distinct, in first-occurrence order).
    #[pyo3(get)]
    anim_ids: Vec<u32>,
    /// The EVNT id of each of ``anim_ids`` (None where the table lists none).
    #[pyo3(get)]
    evnt_ids: Vec<Option<u32>>,
}

#[pymethods]
impl PyCharacterAnimation {
    fn __repr__(&self) -> String {
        let ids: Vec<String> = self.anim_ids.iter().map(|i| format!("0x{i:08X}")).collect();
        format!(
            "<retroanim.CharacterAnimation {:?}: ANIM {}>",
            self.name,
            ids.join(", ")
        )
    }
}

#[pymethods]
impl PyCharacter {
    fn __repr__(&self) -> String {
        format!(
            "<retroanim.Character {} {:?}: CMDL 0x{:08X}, CSKR 0x{:08X}, CINF 0x{:08X}, {} animations>",
            self.index,
            self.name,
            self.cmdl,
            self.cskr,
            self.cinf,
            self.animations.len()
        )
    }
}

file_class!(
    PyAncs,
    "Ancs",
    retro_anim::ancs::Ancs,
    Format::Ancs,
    retro_anim::ancs::Ancs::parse,
    {
        /// ``"mp1"`` or ``"mp2"``.
        #[getter]
        fn game(&self) -> &'static str {
            self.inner.game.name()
        }

        /// The characters with their model, skin, skeleton and animations.
        #[getter]
        fn characters(&self, py: Python<'_>) -> PyResult<Vec<PyCharacter>> {
            let lossy = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
            self.inner
                .character_index()
                .into_iter()
                .map(|c| {
                    let animations = c
                        .animations
                        .iter()
                        .map(|a| {
                            Py::new(
                                py,
                                PyCharacterAnimation {
                                    name: lossy(&a.name),
                                    local_id: a.local_id,
                                    meta_name: a.meta_name.as_deref().map(lossy),
                                    anim_ids: a.anim_ids(),
                                    evnt_ids: a.anims.iter().map(|r| r.evnt).collect(),
                                },
                            )
                        })
                        .collect::<PyResult<_>>()?;
                    Ok(PyCharacter {
                        index: c.index,
                        name: lossy(&c.name),
                        cmdl: c.cmdl,
                        cskr: c.cskr,
                        cinf: c.cinf,
                        overlay: c.overlay,
                        animations,
                    })
                })
                .collect()
        }

        fn __repr__(&self) -> String {
            format!(
                "<retroanim.Ancs {} with {} characters>",
                self.game(),
                self.inner.character_set.characters.len()
            )
        }
    }
);
