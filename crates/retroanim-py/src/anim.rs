//! `Anim` (an ANIM file as stored) and `Animation` (its decoded keys as numpy arrays).

use crate::args::{self, array, to_vec, vec1};
use crate::errors::{run, value_error};
use numpy::ndarray::Array3;
use numpy::{Element, IntoPyArray, PyArray1, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use pyo3::types::{PyBytes, PyDict, PyString};
use retro_anim::animation::KeyArrays;
use retro_anim::detect::{detect_game, Format};
use retro_anim::file::parse_as;
use retro_anim::{Animation, DecodeMode, Game};

/// An ANIM file as stored (version 0 or 2, Metroid Prime 1 or 2): its header now, its keys on
/// :meth:`decode`. ``to_bytes()`` gives back the parsed bytes exactly.
#[pyclass(frozen, eq, module = "retroanim", name = "Anim")]
#[derive(PartialEq)]
pub struct PyAnim {
    pub inner: retro_anim::Anim,
}

impl PyAnim {
    /// Parses `data` as an ANIM of `game` (detected when None), without the GIL.
    pub fn parse(py: Python<'_>, data: &[u8], game: Option<&str>) -> PyResult<Self> {
        let game = args::game(game)?;
        let inner = run(py, || {
            let game = game.unwrap_or_else(|| detect_game(data, Format::Anim));
            parse_as(data, Format::Anim, |b| retro_anim::Anim::parse(b, game))
        })?;
        Ok(PyAnim { inner })
    }

    /// The decoded model, without the GIL.
    pub fn decoded(&self, py: Python<'_>, mode: DecodeMode) -> PyResult<Animation> {
        run(py, || self.inner.decode(mode))
    }
}

#[pymethods]
impl PyAnim {
    /// Parses an ANIM file. ``game`` is ``"mp1"`` or ``"mp2"``; None detects it from the bytes.
    /// Raises :class:`FormatError` naming the field and byte offset when the bytes are not a
    /// well-formed ANIM.
    #[staticmethod]
    #[pyo3(signature = (data, game = None))]
    fn from_bytes(py: Python<'_>, data: PyBackedBytes, game: Option<&str>) -> PyResult<Self> {
        PyAnim::parse(py, &data, game)
    }

    /// The file's bytes: the parsed input, byte for byte.
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.inner.write())
    }

    fn __bytes__<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        self.to_bytes(py)
    }

    /// ``"mp1"`` or ``"mp2"``: the game whose layout the file uses.
    #[getter]
    fn game(&self) -> &'static str {
        self.inner.game().name()
    }

    /// The format version: 0 (plain floats) or 2 (compressed bitstream).
    #[getter]
    fn version(&self) -> u32 {
        self.inner.version()
    }

    /// Duration in seconds.
    #[getter]
    fn duration(&self) -> f32 {
        self.inner.duration()
    }

    /// Seconds between frame slots.
    #[getter]
    fn interval(&self) -> f32 {
        self.inner.interval()
    }

    /// The stored root bone id.
    #[getter]
    fn root_bone_id(&self) -> u32 {
        self.inner.root_bone_id()
    }

    /// The EVNT resource id the animation names (0 means none); None for MP2, whose ANIMs hold
    /// none (their events live in the ANCS).
    #[getter]
    fn evnt(&self) -> Option<u32> {
        self.inner.evnt_id()
    }

    /// The looping flag (version 2); None for version 0, which has none.
    #[getter]
    fn looping(&self) -> Option<bool> {
        self.inner.looping()
    }

    /// Number of channels (animated bones).
    #[getter]
    fn channel_count(&self) -> usize {
        self.inner.channel_count()
    }

    /// The frame index of each key, ``numpy.uint32`` (decodes the keys; raises
    /// :class:`FormatError` when they cannot be decoded).
    #[getter]
    fn frames(&self, py: Python<'_>) -> PyResult<Py<PyArray1<u32>>> {
        Ok(vec1(py, self.decoded(py, DecodeMode::Engine)?.frames))
    }

    /// The bone id of each channel, in file order (decodes the keys, as :attr:`frames`).
    #[getter]
    fn bone_ids(&self, py: Python<'_>) -> PyResult<Vec<u32>> {
        let a = self.decoded(py, DecodeMode::Engine)?;
        Ok(a.channels.iter().map(|c| c.bone_id).collect())
    }

    /// Decodes every key into numpy arrays (an :class:`Animation`). ``mode="engine"`` gives what
    /// the GameCube shows (FastSinR, the engine's float order); ``"precise"`` the C library's
    /// ``sinf``, as PC tools decode. Version 0 stores floats, the same in both modes.
    #[pyo3(signature = (mode = "engine"))]
    fn decode(&self, py: Python<'_>, mode: &str) -> PyResult<PyAnimation> {
        let mode = args::decode_mode(mode)?;
        let flat = run(py, || {
            self.inner.decode(mode).map(|a| Flat::new(&a, Some(mode)))
        })?;
        flat.into_py(py)
    }

    /// The canonical JSON text, exactly what ``retroanim dump --decode MODE`` prints (with the
    /// engine's integers in ``engine`` mode).
    #[pyo3(signature = (mode = "engine"))]
    fn to_json(&self, py: Python<'_>, mode: &str) -> PyResult<String> {
        let mode = args::decode_mode(mode)?;
        run(py, || {
            self.inner
                .decode(mode)
                .map(|a| a.to_json(mode == DecodeMode::Engine))
        })
    }

    /// :meth:`to_json` parsed into Python objects.
    #[pyo3(signature = (mode = "engine"))]
    fn to_dict<'py>(&self, py: Python<'py>, mode: &str) -> PyResult<Bound<'py, PyAny>> {
        json_loads(py, &self.to_json(py, mode)?)
    }

    fn __repr__(&self) -> String {
        format!(
            "<retroanim.Anim {} version {}, {} channels, {} s at {:.4} s per frame>",
            self.game(),
            self.version(),
            self.channel_count(),
            self.duration(),
            self.interval()
        )
    }
}

/// `json.loads(text)`.
pub fn json_loads<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A decoded animation flattened into the buffers of its numpy arrays (the core's
/// [`KeyArrays`]), built without the GIL (and, for a whole archive, in parallel);
/// [`Flat::into_py`] hands them to numpy uncopied.
pub struct Flat {
    game: Game,
    version: u32,
    duration: f32,
    interval: f32,
    root_bone_id: u32,
    evnt: Option<u32>,
    looping: Option<bool>,
    decode_mode: Option<DecodeMode>,
    frames: Vec<u32>,
    arrays: KeyArrays,
}

impl Flat {
    /// The model's header and its keys as [`KeyArrays`].
    pub fn new(a: &Animation, decode_mode: Option<DecodeMode>) -> Flat {
        Flat {
            game: a.game,
            version: a.format_version,
            duration: a.duration,
            interval: a.interval,
            root_bone_id: a.root_bone_id,
            evnt: (a.game == Game::Mp1).then_some(a.evnt_id),
            looping: a.looping,
            decode_mode,
            frames: a.frames.clone(),
            arrays: KeyArrays::of(a),
        }
    }

    /// The Python object, taking the buffers over.
    pub fn into_py(self, py: Python<'_>) -> PyResult<PyAnimation> {
        let a = self.arrays;
        let (c, k) = (a.channel_count(), a.keys);
        let ints = |v: Option<Vec<i16>>, n| v.map(|v| dyn3(py, v, (c, k, n))).transpose();
        Ok(PyAnimation {
            game: self.game,
            version: self.version,
            duration: self.duration,
            interval: self.interval,
            root_bone_id: self.root_bone_id,
            evnt: self.evnt,
            looping: self.looping,
            decode_mode: self.decode_mode,
            frames: dyn1(py, self.frames),
            bone_ids: dyn1(py, a.bone_ids),
            rotations: dyn3(py, a.rotations, (c, k, 4))?,
            translations: dyn3(py, a.translations, (c, k, 3))?,
            scales: a.scales.map(|v| dyn3(py, v, (c, k, 3))).transpose()?,
            has_rotation: dyn1(py, a.has_rotation),
            has_translation: dyn1(py, a.has_translation),
            has_scale: dyn1(py, a.has_scale),
            rotation_ints: ints(a.rotation_ints, 4)?,
            translation_ints: ints(a.translation_ints, 3)?,
            scale_ints: ints(a.scale_ints, 3)?,
        })
    }
}

fn dyn1<T: Element>(py: Python<'_>, v: Vec<T>) -> Py<PyArrayDyn<T>> {
    PyArray1::from_vec(py, v).to_dyn().clone().unbind()
}

fn dyn3<T: Element>(
    py: Python<'_>,
    v: Vec<T>,
    shape: (usize, usize, usize),
) -> PyResult<Py<PyArrayDyn<T>>> {
    let a = Array3::from_shape_vec(shape, v).map_err(value_error)?;
    Ok(a.into_pyarray(py).to_dyn().clone().unbind())
}

/// Decoded keys as numpy arrays, channel-major, for scripts to read, change and encode again.
///
/// * ``rotations``: ``float32`` (channels, keys, 4), quaternions in **w, x, y, z** order,
///   local to the parent bone;
/// * ``translations``: ``float32`` (channels, keys, 3); a channel without translation keys has
///   **NaN rows** and ``has_translation[c] == False`` (the engine keeps the bone's rest
///   offset there);
/// * ``scales``: ``float32`` (channels, keys, 3) or None: MP2 scales, NaN rows and
///   ``has_scale[c] == False`` where a channel has none; None when no channel has scales (every
///   MP1 file);
/// * ``frames``: ``uint32`` (keys,), the frame index of each key (its time is
///   ``frames * interval``);
/// * ``bone_ids``: ``uint32`` (channels,);
/// * ``rotation_ints`` / ``translation_ints`` / ``scale_ints``: ``int16`` arrays of the
///   engine's 16-bit accumulators (version 2 files only, else None; zero rows where a track is
///   missing).
///
/// The arrays are the data: change them in place and :meth:`to_json`, :func:`encode` and
/// :func:`pose` see the change. Build one from your own curves with
/// ``Animation(bone_ids, rotations, translations, interval=1/30)``, or from ``retroanim dump``'s
/// JSON with :meth:`from_json`.
#[pyclass(frozen, module = "retroanim", name = "Animation")]
pub struct PyAnimation {
    game: Game,
    version: u32,
    duration: f32,
    interval: f32,
    root_bone_id: u32,
    evnt: Option<u32>,
    looping: Option<bool>,
    decode_mode: Option<DecodeMode>,
    /// ``uint32`` (keys,): the frame index of each key.
    #[pyo3(get)]
    frames: Py<PyArrayDyn<u32>>,
    /// ``uint32`` (channels,): the bone each channel animates.
    #[pyo3(get)]
    bone_ids: Py<PyArrayDyn<u32>>,
    /// ``float32`` (channels, keys, 4): local rotations, w, x, y, z.
    #[pyo3(get)]
    rotations: Py<PyArrayDyn<f32>>,
    /// ``float32`` (channels, keys, 3): local translations; NaN rows where
    /// ``has_translation`` is False.
    #[pyo3(get)]
    translations: Py<PyArrayDyn<f32>>,
    /// ``float32`` (channels, keys, 3) or None: MP2 scales; NaN rows where ``has_scale`` is
    /// False; None when no channel has scales.
    #[pyo3(get)]
    scales: Option<Py<PyArrayDyn<f32>>>,
    /// ``bool`` (channels,): False for an MP2 version 2 channel without a rotation track (its
    /// rotations are the identity).
    #[pyo3(get)]
    has_rotation: Py<PyArrayDyn<bool>>,
    /// ``bool`` (channels,): whether each channel has translation keys.
    #[pyo3(get)]
    has_translation: Py<PyArrayDyn<bool>>,
    /// ``bool`` (channels,): whether each channel has scale keys (MP2).
    #[pyo3(get)]
    has_scale: Py<PyArrayDyn<bool>>,
    /// ``int16`` (channels, keys, 4) or None: version 2's rotation accumulators X, Y, Z and the
    /// w sign bit.
    #[pyo3(get)]
    rotation_ints: Option<Py<PyArrayDyn<i16>>>,
    /// ``int16`` (channels, keys, 3) or None: version 2's translation accumulators.
    #[pyo3(get)]
    translation_ints: Option<Py<PyArrayDyn<i16>>>,
    /// ``int16`` (channels, keys, 3) or None: version 2's scale accumulators (MP2).
    #[pyo3(get)]
    scale_ints: Option<Py<PyArrayDyn<i16>>>,
}

impl PyAnimation {
    fn check<T: Element + Copy>(
        &self,
        py: Python<'_>,
        a: &Py<PyArrayDyn<T>>,
        what: &str,
        shape: &[usize],
    ) -> PyResult<Vec<T>> {
        let a = a.bind(py);
        let got = numpy::PyUntypedArrayMethods::shape(a).to_vec();
        if got != shape {
            return Err(value_error(format!(
                "Animation.{what} has shape {got:?}, but the animation needs {shape:?}"
            )));
        }
        to_vec(a)
    }

    /// The library's model of these arrays (a copy).
    pub fn to_model(&self, py: Python<'_>) -> PyResult<Animation> {
        let frames = to_vec(self.frames.bind(py))?;
        let bone_ids = to_vec(self.bone_ids.bind(py))?;
        let (c, k) = (bone_ids.len(), frames.len());
        let rot = self.check(py, &self.rotations, "rotations", &[c, k, 4])?;
        let tr = self.check(py, &self.translations, "translations", &[c, k, 3])?;
        let sc = self
            .scales
            .as_ref()
            .map(|a| self.check(py, a, "scales", &[c, k, 3]))
            .transpose()?;
        let has_r = self.check(py, &self.has_rotation, "has_rotation", &[c])?;
        let has_t = self.check(py, &self.has_translation, "has_translation", &[c])?;
        let has_s = self.check(py, &self.has_scale, "has_scale", &[c])?;
        let ints = |a: &Option<Py<PyArrayDyn<i16>>>, what, n| {
            a.as_ref()
                .map(|a| self.check(py, a, what, &[c, k, n]))
                .transpose()
        };
        let arrays = KeyArrays {
            keys: k,
            bone_ids,
            rotations: rot,
            translations: tr,
            scales: sc,
            has_rotation: has_r,
            has_translation: has_t,
            has_scale: has_s,
            rotation_ints: ints(&self.rotation_ints, "rotation_ints", 4)?,
            translation_ints: ints(&self.translation_ints, "translation_ints", 3)?,
            scale_ints: ints(&self.scale_ints, "scale_ints", 3)?,
        };
        // The shapes are checked above, so this only fails on what they cannot say.
        let channels = arrays
            .to_channels()
            .map_err(|e| value_error(format!("Animation: {e}")))?;
        Ok(Animation {
            game: self.game,
            format_version: self.version,
            duration: self.duration,
            interval: self.interval,
            root_bone_id: self.root_bone_id,
            evnt_id: self.evnt.unwrap_or(0),
            looping: self.looping,
            frames,
            channels,
        })
    }

    fn key_count(&self, py: Python<'_>) -> usize {
        numpy::PyUntypedArrayMethods::len(self.frames.bind(py))
    }

    fn channel_count(&self, py: Python<'_>) -> usize {
        numpy::PyUntypedArrayMethods::len(self.bone_ids.bind(py))
    }
}

#[pymethods]
impl PyAnimation {
    /// Builds an animation from curves: ``bone_ids`` (channels,), ``rotations`` (channels, keys,
    /// 4) as w, x, y, z, optional ``translations`` and (MP2) ``scales`` (channels, keys, 3),
    /// where a channel whose rows are all NaN has none. ``frames`` defaults to 0, 1, ..., keys−1
    /// and ``duration`` to the last frame's time; ``evnt`` to 0 (none) for MP1;
    /// ``root_bone_id`` to the game's root-motion bone (MP1 3, MP2 0). Array-likes of any dtype
    /// are converted (C-contiguous arrays of the right dtype are used as they are).
    #[new]
    #[pyo3(signature = (
        bone_ids, rotations, translations = None, scales = None, *, interval, frames = None,
        duration = None, looping = None, evnt = None, root_bone_id = None, game = "mp1",
        version = 2
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        bone_ids: &Bound<'_, PyAny>,
        rotations: &Bound<'_, PyAny>,
        translations: Option<&Bound<'_, PyAny>>,
        scales: Option<&Bound<'_, PyAny>>,
        interval: f32,
        frames: Option<&Bound<'_, PyAny>>,
        duration: Option<f32>,
        looping: Option<bool>,
        evnt: Option<u32>,
        root_bone_id: Option<u32>,
        game: &str,
        version: u32,
    ) -> PyResult<Self> {
        let game = args::game(Some(game))?.unwrap_or_default();
        if version != 0 && version != 2 {
            return Err(value_error(format!(
                "version {version}: ANIM versions are 0 and 2"
            )));
        }
        let bone_ids = array::<u32>(py, bone_ids, "bone_ids", &[None])?;
        let c = numpy::PyUntypedArrayMethods::len(&bone_ids);
        let rotations = array::<f32>(py, rotations, "rotations", &[Some(c), None, Some(4)])?;
        let k = numpy::PyUntypedArrayMethods::shape(&rotations)[1];
        let frames = match frames {
            Some(f) => array::<u32>(py, f, "frames", &[Some(k)])?,
            None => PyArray1::from_vec(py, (0..k as u32).collect())
                .to_dyn()
                .clone(),
        };
        let last = to_vec(&frames)?.last().copied().unwrap_or(0);
        let track =
            |t: Option<&Bound<'_, PyAny>>, what| -> PyResult<(Py<PyArrayDyn<f32>>, Vec<bool>)> {
                let a = match t {
                    Some(t) => array::<f32>(py, t, what, &[Some(c), Some(k), Some(3)])?,
                    None => Array3::from_elem((c, k, 3), f32::NAN)
                        .into_pyarray(py)
                        .to_dyn()
                        .clone(),
                };
                let v = to_vec(&a)?;
                let has = KeyArrays::channels_with_values(&v, c);
                Ok((a.unbind(), has))
            };
        let (translations, has_t) = track(translations, "translations")?;
        let (scales, has_s) = match scales {
            Some(s) => {
                let (a, has) = track(Some(s), "scales")?;
                (Some(a), has)
            }
            None => (None, vec![false; c]),
        };
        Ok(PyAnimation {
            game,
            version,
            duration: duration.unwrap_or(last as f32 * interval),
            interval,
            root_bone_id: root_bone_id.unwrap_or(game.root_bone()),
            evnt: match game {
                Game::Mp1 => Some(evnt.unwrap_or(0)),
                Game::Mp2 => None,
            },
            looping,
            decode_mode: None,
            frames: frames.unbind(),
            bone_ids: bone_ids.unbind(),
            rotations: rotations.unbind(),
            translations,
            scales,
            has_rotation: dyn1(py, vec![true; c]),
            has_translation: dyn1(py, has_t),
            has_scale: dyn1(py, has_s),
            rotation_ints: None,
            translation_ints: None,
            scale_ints: None,
        })
    }

    /// Reads ``retroanim dump``'s JSON: the text, or the dict ``json.loads`` made of it (the
    /// ``*_ints`` members are ignored).
    #[staticmethod]
    fn from_json(py: Python<'_>, doc: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text: String = if doc.cast::<PyString>().is_ok() {
            doc.extract()?
        } else if doc.cast::<PyDict>().is_ok() {
            py.import("json")?
                .call_method1("dumps", (doc,))?
                .extract()?
        } else {
            return Err(value_error("from_json takes the JSON text or a dict of it"));
        };
        let flat = run(py, || {
            Animation::from_json(&text).map(|a| Flat::new(&a, None))
        })?;
        flat.into_py(py)
    }

    /// The canonical JSON text (``retroanim dump``'s form). ``with_ints`` lists version 2's
    /// integers; by default they are listed when the animation was decoded in ``engine`` mode,
    /// so ``anim.decode().to_json() == anim.to_json()``.
    #[pyo3(signature = (with_ints = None))]
    fn to_json(&self, py: Python<'_>, with_ints: Option<bool>) -> PyResult<String> {
        let a = self.to_model(py)?;
        let ints = with_ints.unwrap_or(self.decode_mode == Some(DecodeMode::Engine));
        run(py, || Ok(a.to_json(ints)))
    }

    /// :meth:`to_json` parsed into Python objects.
    #[pyo3(signature = (with_ints = None))]
    fn to_dict<'py>(
        &self,
        py: Python<'py>,
        with_ints: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        json_loads(py, &self.to_json(py, with_ints)?)
    }

    /// The time of every frame slot (0, interval, 2·interval, ... up to the last keyed frame),
    /// ``float32``: the times the engine samples.
    fn frame_times(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f32>>> {
        let a = Animation {
            game: self.game,
            format_version: self.version,
            duration: self.duration,
            interval: self.interval,
            frames: to_vec(self.frames.bind(py))?,
            ..Animation::default()
        };
        Ok(vec1(py, a.frame_times()))
    }

    /// ``"mp1"`` or ``"mp2"``.
    #[getter]
    fn game(&self) -> &'static str {
        self.game.name()
    }

    /// The format version the keys came from (0 or 2); it decides how times map to keys.
    #[getter]
    fn version(&self) -> u32 {
        self.version
    }

    /// Duration in seconds.
    #[getter]
    fn duration(&self) -> f32 {
        self.duration
    }

    /// Seconds between frame slots.
    #[getter]
    fn interval(&self) -> f32 {
        self.interval
    }

    /// The stored root bone id.
    #[getter]
    fn root_bone_id(&self) -> u32 {
        self.root_bone_id
    }

    /// The EVNT id (0 means none); None for MP2.
    #[getter]
    fn evnt(&self) -> Option<u32> {
        self.evnt
    }

    /// The looping flag (None for version 0).
    #[getter]
    fn looping(&self) -> Option<bool> {
        self.looping
    }

    /// ``"engine"`` or ``"precise"`` for decoded keys; None for curves built in Python.
    #[getter]
    fn decode_mode(&self) -> Option<&'static str> {
        self.decode_mode.map(args::decode_mode_name)
    }

    /// Keys per channel.
    #[getter(key_count)]
    fn py_key_count(&self, py: Python<'_>) -> usize {
        self.key_count(py)
    }

    /// Number of channels.
    #[getter(channel_count)]
    fn py_channel_count(&self, py: Python<'_>) -> usize {
        self.channel_count(py)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "<retroanim.Animation {} version {}, {} channels × {} keys, {} s at {:.4} s per frame{}>",
            self.game.name(),
            self.version,
            self.channel_count(py),
            self.key_count(py),
            self.duration,
            self.interval,
            self.decode_mode
                .map(|m| format!(", {} decode", args::decode_mode_name(m)))
                .unwrap_or_default()
        )
    }
}

/// An ANIM argument: the stored file (decoded in `mode`) or decoded arrays.
#[derive(FromPyObject)]
pub enum AnimArg<'py> {
    /// An `Anim`.
    Raw(Bound<'py, PyAnim>),
    /// An `Animation`.
    Decoded(Bound<'py, PyAnimation>),
}

impl AnimArg<'_> {
    /// The model: decoded in `mode`, or copied from the arrays.
    pub fn model(&self, py: Python<'_>, mode: DecodeMode) -> PyResult<Animation> {
        match self {
            AnimArg::Raw(a) => a.get().decoded(py, mode),
            AnimArg::Decoded(a) => a.get().to_model(py),
        }
    }
}
