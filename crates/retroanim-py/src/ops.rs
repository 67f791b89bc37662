//! The module functions: what the CLI's commands do, one library call each: `parse`, `detect`,
//! `dump`, `summary`, `verify`, `pose`, `encode`, `export_gltf`, `read_gltf`, `import_gltf`
//! (`stats` is in its own module).

use crate::anim::{AnimArg, Flat, PyAnimation};
use crate::args::{self, array, to_vec};
use crate::errors::{guarded, run, value_error};
use crate::files::{PyCinf, PyCmdl, PyCskr, PyEvnt, PyFinding};
use crate::pak::typed;
use numpy::ndarray::{Array1, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray3};
use pyo3::exceptions::PyUserWarning;
use pyo3::prelude::*;
use pyo3::pybacked::PyBackedBytes;
use pyo3::types::{PyBytes, PyDict, PyString};
use retro_anim::cinf::Cinf;
use retro_anim::detect::{detect, Hints};
use retro_anim::encode::{encode_v0, encode_v2, EncodeOptions, EncodeReport, Encoded, VectorNorm};
use retro_anim::file::{AnyFile, VerifyOptions};
use retro_anim::pose::{pose_document, PoseArrays, PoseDocument, PoseOptions, PoseRequest, Rig};
use retro_anim::{Animation, DecodeMode};
use retro_anim_gltf::import::{import, ImportOptions, ImportedAnimation, Pick};
use retro_anim_gltf::{
    export_character, AnimationSource, CharacterModel, EventSource, ExportOptions, Sampling, UpAxis,
};
use std::collections::HashMap;

fn hints<'a>(format: Option<&str>, game: Option<&str>) -> PyResult<Hints<'a>> {
    Ok(Hints {
        format: args::format(format)?,
        game: args::game(game)?,
        extension: None,
    })
}

/// Parses a file of any supported format into its class (:class:`Anim`, :class:`Cinf`,
/// :class:`Evnt`, :class:`Cmdl`, :class:`Cskr`, :class:`Ancs` or :class:`Pak`). ``format``
/// (``"anim"``, ``"cinf"``, ...) and ``game`` are detected from the bytes when None.
#[pyfunction]
#[pyo3(signature = (data, format = None, game = None))]
fn parse<'py>(
    py: Python<'py>,
    data: PyBackedBytes,
    format: Option<&str>,
    game: Option<&str>,
) -> PyResult<Bound<'py, PyAny>> {
    let h = hints(format, game)?;
    let found = guarded(py, || detect(&data, &h))?;
    typed(py, &data, found.format, Some(found.game.name()))
}

/// What the bytes are: ``(format, game)``, e.g. ``("anim", "mp1")`` (format and game as the
/// ``format=`` and ``game=`` arguments spell them). Nothing that reads cleanly gives
/// ``"anim"``, the format whose error is most likely to help.
#[pyfunction]
fn detect_format(py: Python<'_>, data: PyBackedBytes) -> PyResult<(String, &'static str)> {
    let found = guarded(py, || detect(&data, &Hints::default()))?;
    Ok((found.format.name().to_ascii_lowercase(), found.game.name()))
}

fn parse_any(
    py: Python<'_>,
    data: &[u8],
    format: Option<&str>,
    game: Option<&str>,
) -> PyResult<AnyFile> {
    let h = hints(format, game)?;
    run(py, || {
        let found = detect(data, &h);
        AnyFile::parse(data, found.format, found.game)
    })
}

/// The canonical JSON of any file, exactly what ``retroanim dump --decode MODE`` prints (an
/// ANIM decoded in ``mode``, a PAK's listing, ...).
#[pyfunction]
#[pyo3(signature = (data, format = None, game = None, mode = "engine"))]
fn dump(
    py: Python<'_>,
    data: PyBackedBytes,
    format: Option<&str>,
    game: Option<&str>,
    mode: &str,
) -> PyResult<String> {
    let mode = args::decode_mode(mode)?;
    let file = parse_any(py, &data, format, game)?;
    run(py, || file.to_json(mode))
}

/// The readable summary ``retroanim info`` prints, headed by ``name``.
#[pyfunction]
#[pyo3(signature = (data, name = "<bytes>", format = None, game = None))]
fn summary(
    py: Python<'_>,
    data: PyBackedBytes,
    name: &str,
    format: Option<&str>,
    game: Option<&str>,
) -> PyResult<String> {
    let file = parse_any(py, &data, format, game)?;
    guarded(py, || file.summary(name, data.len()).text)
}

/// Checks a file as ``retroanim verify`` does: the byte-exact rewrite and each format's engine
/// rules (a PAK: the archive and every resource in it), animations against ``skeleton`` when
/// given. Returns the findings (errors and warnings); an empty list means the file passes. A
/// file that cannot be parsed gives one ``"parse"`` error finding.
#[pyfunction]
#[pyo3(signature = (data, format = None, game = None, skeleton = None))]
fn verify(
    py: Python<'_>,
    data: PyBackedBytes,
    format: Option<&str>,
    game: Option<&str>,
    skeleton: Option<PyRef<'_, PyCinf>>,
) -> PyResult<Vec<PyFinding>> {
    let h = hints(format, game)?;
    let cinf = skeleton.as_ref().map(|c| &c.inner);
    let found = guarded(py, || {
        let found = detect(&data, &h);
        match AnyFile::parse(&data, found.format, found.game) {
            Ok(file) => file.verify(&data, &VerifyOptions { skeleton: cinf }),
            Err(e) => {
                let offset = e.offset().unwrap_or(0);
                vec![retro_anim::Finding::error("parse", offset, e.to_string())]
            }
        }
    })?;
    Ok(PyFinding::list(found))
}

/// Sampled bones at each requested time, as numpy arrays (times, bones, ...) in
/// :attr:`bone_ids` order (the skeleton's :attr:`Cinf.pose_order`; the channel order when posed
/// without a skeleton).
///
/// ``rotations``, ``translations`` and ``scales`` are the sampled local values (NaN rows where
/// a bone has no translation or scale keys); ``model_rotations`` and ``model_translations`` are
/// model space (None without a skeleton); MP2 with animated scale also fills
/// ``model_scales`` and ``model_translations_scaled``.
#[pyclass(frozen, module = "retroanim", name = "Pose")]
pub struct PyPose {
    doc: PoseDocument,
    /// ``float32`` (times,): the sample times.
    #[pyo3(get)]
    times: Py<PyArray1<f32>>,
    /// ``uint32`` (bones,): the bone of each column.
    #[pyo3(get)]
    bone_ids: Py<PyArray1<u32>>,
    /// ``float32`` (times, bones, 4): local rotations, w, x, y, z.
    #[pyo3(get)]
    rotations: Py<PyArray3<f32>>,
    /// ``float32`` (times, bones, 3): local translations (NaN where the bone has none: the
    /// rest offset applies).
    #[pyo3(get)]
    translations: Py<PyArray3<f32>>,
    /// ``float32`` (times, bones, 3): local scales (MP2; NaN where the bone has none).
    #[pyo3(get)]
    scales: Py<PyArray3<f32>>,
    /// ``float32`` (times, bones, 4) or None: model-space rotations.
    #[pyo3(get)]
    model_rotations: Option<Py<PyArray3<f32>>>,
    /// ``float32`` (times, bones, 3) or None: model-space joint positions.
    #[pyo3(get)]
    model_translations: Option<Py<PyArray3<f32>>>,
    /// ``float32`` (times, bones, 3) or None: MP2 with animated scale, each bone's scale.
    #[pyo3(get)]
    model_scales: Option<Py<PyArray3<f32>>>,
    /// ``float32`` (times, bones, 3) or None: MP2 with animated scale, joint positions with the
    /// parents' scale applied to the offsets.
    #[pyo3(get)]
    model_translations_scaled: Option<Py<PyArray3<f32>>>,
}

fn arr3(py: Python<'_>, v: Vec<f32>, shape: (usize, usize, usize)) -> PyResult<Py<PyArray3<f32>>> {
    Ok(Array3::from_shape_vec(shape, v)
        .map_err(value_error)?
        .into_pyarray(py)
        .unbind())
}

#[pymethods]
impl PyPose {
    /// The pose document JSON, as ``retroanim pose`` prints it.
    fn to_json(&self) -> String {
        self.doc.to_json()
    }

    /// ``float32`` (times, positions, 3): the model's positions skinned by ``skin`` at each
    /// time, as the engine skins them (Echoes' animated scale included), in the model's
    /// position order. ``skeleton`` is the one the pose was made on.
    fn skinned_positions(
        &self,
        py: Python<'_>,
        model: PyRef<'_, PyCmdl>,
        skin: PyRef<'_, PyCskr>,
        skeleton: PyRef<'_, PyCinf>,
    ) -> PyResult<Py<PyArray3<f32>>> {
        let (cmdl, cskr, cinf) = (&model.inner, &skin.inner, &skeleton.inner);
        let skinned = guarded(py, || {
            self.doc.skinned_positions(cskr, &cmdl.positions, cinf)
        })?
        .ok_or_else(|| {
            value_error("the pose has no skeleton: pose(anim, skeleton, ...) gives model space")
        })?;
        let shape = (skinned.len(), cmdl.positions.len(), 3);
        arr3(py, skinned.into_iter().flatten().flatten().collect(), shape)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "<retroanim.Pose of {} bones at {} times{}>",
            numpy::PyUntypedArrayMethods::len(self.bone_ids.bind(py)),
            numpy::PyUntypedArrayMethods::len(self.times.bind(py)),
            if self.doc.mode.is_some() {
                ", model space"
            } else {
                ", local only"
            }
        )
    }
}

/// Poses ``anim`` (an :class:`Anim` or :class:`Animation`) at every one of ``times`` (seconds;
/// a number, a sequence or an array) on ``skeleton``, as the engine samples and poses; with
/// ``times=None``, at every frame slot. ``mode="engine"`` leaves the root-motion bone (MP1 3,
/// MP2 0) unposed, as the game does; ``"baked"`` applies it. ``interpolation="smooth"`` blends
/// rotations along the short arc instead of the console's slerp. ``decode`` is the decode mode
/// of an :class:`Anim`. Returns a :class:`Pose` of numpy arrays shaped (times, bones, ...).
#[pyfunction]
#[pyo3(signature = (
    anim, skeleton = None, times = None, *, mode = "engine", interpolation = "engine",
    decode = "engine"
))]
#[allow(clippy::too_many_arguments)]
fn pose(
    py: Python<'_>,
    anim: AnimArg<'_>,
    skeleton: Option<PyRef<'_, PyCinf>>,
    times: Option<&Bound<'_, PyAny>>,
    mode: &str,
    interpolation: &str,
    decode: &str,
) -> PyResult<PyPose> {
    let options = PoseOptions {
        mode: args::pose_mode(mode)?,
        interpolation: args::interpolation(interpolation)?,
    };
    let a = anim.model(py, args::decode_mode(decode)?)?;
    let request = PoseRequest {
        times: match times {
            Some(t) => {
                let t = py.import("numpy")?.call_method1("atleast_1d", (t,))?;
                to_vec(&array::<f32>(py, &t, "times", &[None])?)?
            }
            None => Vec::new(),
        },
        every_frame: times.is_none(),
        options,
        skeleton_name: None,
    };
    let cinf = skeleton.as_ref().map(|c| &c.inner);
    let (doc, flat) = run(py, || {
        let rig = cinf.map(Rig::new);
        let doc = pose_document(&a, rig.as_ref(), &request)?;
        let flat = PoseArrays::of(&doc);
        Ok((doc, flat))
    })?;
    warn(py, &doc.notes)?;
    let (t, b) = (flat.times, flat.bones);
    let posed = doc.mode.is_some();
    let scaled = posed && doc.animated_scale;
    let model = |v: Vec<f32>, n, on: bool| on.then(|| arr3(py, v, (t, b, n))).transpose();
    Ok(PyPose {
        times: Array1::from_vec(doc.times.clone())
            .into_pyarray(py)
            .unbind(),
        bone_ids: Array1::from_vec(flat.bone_ids).into_pyarray(py).unbind(),
        rotations: arr3(py, flat.rotation, (t, b, 4))?,
        translations: arr3(py, flat.translation, (t, b, 3))?,
        scales: arr3(py, flat.scale, (t, b, 3))?,
        model_rotations: model(flat.model_rotation, 4, posed)?,
        model_translations: model(flat.model_translation, 3, posed)?,
        model_scales: model(flat.model_scale, 3, scaled)?,
        model_translations_scaled: model(flat.model_translation_scaled, 3, scaled)?,
        doc,
    })
}

/// The encoder's choices, as `retroanim encode`'s flags give them.
struct Budget {
    version: u32,
    options: EncodeOptions,
    min_bits: u8,
}

impl Budget {
    fn new(
        version: u32,
        options: EncodeOptions,
        min_bits: u8,
        has_skeleton: bool,
    ) -> PyResult<Budget> {
        if version != 0 && version != 2 {
            return Err(value_error(format!(
                "version {version}: the encoder writes versions 0 and 2"
            )));
        }
        if options.max_position_error.is_some() && !has_skeleton {
            return Err(value_error(
                "max_position_error needs the skeleton (the joints it bounds)",
            ));
        }
        Ok(Budget {
            version,
            options,
            min_bits,
        })
    }

    fn encode(&self, a: &Animation, skeleton: Option<&Cinf>) -> retro_anim::Result<Encoded> {
        let e = match self.version {
            0 => encode_v0(a, skeleton)?,
            _ => encode_v2(a, &self.options, skeleton)?,
        };
        e.with_min_bits(self.min_bits)
    }
}

/// The norm named by ``vector_norm``.
fn norm(name: &str) -> PyResult<VectorNorm> {
    VectorNorm::from_name(name).ok_or_else(|| {
        value_error(format!(
            "vector_norm must be \"euclidean\" or \"component\", not {name:?}"
        ))
    })
}

/// The encoder's report as a dict (the members of ``retroanim encode --json`` but ``output``).
fn report_dict<'py>(py: Python<'py>, r: &EncodeReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("bytes", r.bytes)?;
    d.set_item("frames_kept", r.frames_kept)?;
    d.set_item("frames_total", r.frames_total)?;
    d.set_item("bits_per_key", r.bits_per_key)?;
    d.set_item("rotation_divisor", r.rotation_divisor)?;
    d.set_item("translation_multiplier", r.translation_multiplier)?;
    d.set_item("max_rotation_error_deg", r.max_rotation_error_deg)?;
    d.set_item("mean_rotation_error_deg", r.mean_rotation_error_deg)?;
    d.set_item("max_translation_error", r.max_translation_error)?;
    d.set_item("mean_translation_error", r.mean_translation_error)?;
    d.set_item("max_model_position_error", r.max_model_position_error)?;
    d.set_item("vector_norm", r.vector_norm.name())?;
    d.set_item("notes", r.notes.clone())?;
    Ok(d)
}

/// What :func:`encode` takes: arrays, the file itself (re-encoded as `recompress` does), or
/// `dump`'s JSON.
#[derive(FromPyObject)]
enum EncodeInput<'py> {
    Anim(AnimArg<'py>),
    Text(Bound<'py, PyString>),
    Dict(Bound<'py, PyDict>),
}

/// Encodes an animation into a game-ready ANIM, as ``retroanim encode`` / ``recompress`` do.
/// ``animation`` is an :class:`Animation` (your curves, or decoded keys), an :class:`Anim`
/// (re-encoded from its engine decode), or ``retroanim dump``'s JSON (text or dict). The budgets
/// bound the error at every original frame (degrees; model units; MP2 scale factors);
/// the animation's game picks the layout written; ``max_position_error``
/// bounds model-space joint positions and needs ``skeleton``. ``version=0`` writes the plain
/// float layout. ``min_bits=1`` widens 0-bit (constant) components to 1 bit, for tools that
/// cannot read 0-bit fields (retro-data-structures 0.38.0); the keys decode the same. Returns
/// ``(bytes, report)`` where ``report`` is a dict: ``bytes``,
/// ``frames_kept``, ``frames_total``, ``bits_per_key``, ``rotation_divisor``,
/// ``translation_multiplier``, ``max_rotation_error_deg``, ``mean_rotation_error_deg``,
/// ``max_translation_error``, ``mean_translation_error``, ``max_model_position_error``,
/// ``vector_norm`` and ``notes``. ``vector_norm`` says how translation and scale errors are
/// measured: ``"euclidean"`` (the distance) or ``"component"`` (the largest per-component
/// difference, as metaforce comparisons measure; looser, so smaller files).
#[pyfunction]
#[pyo3(signature = (
    animation, *, skeleton = None, version = 2, max_rotation_error = 0.05,
    max_translation_error = 0.0005, max_scale_error = 0.0005, max_position_error = None,
    keep_all_frames = false, baseline = false, min_bits = 0, vector_norm = "euclidean"
))]
#[allow(clippy::too_many_arguments)]
fn encode<'py>(
    py: Python<'py>,
    animation: EncodeInput<'py>,
    skeleton: Option<PyRef<'py, PyCinf>>,
    version: u32,
    max_rotation_error: f64,
    max_translation_error: f64,
    max_scale_error: f64,
    max_position_error: Option<f64>,
    keep_all_frames: bool,
    baseline: bool,
    min_bits: u8,
    vector_norm: &str,
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyDict>)> {
    let options = EncodeOptions {
        max_rotation_error_deg: max_rotation_error,
        max_translation_error,
        max_scale_error,
        keep_all_frames,
        baseline,
        max_position_error,
        vector_norm: norm(vector_norm)?,
    };
    let budget = Budget::new(version, options, min_bits, skeleton.is_some())?;
    let a = match animation {
        EncodeInput::Anim(a) => a.model(py, DecodeMode::Engine)?,
        EncodeInput::Text(t) => {
            let text: String = t.extract()?;
            run(py, || Animation::from_json(&text))?
        }
        EncodeInput::Dict(d) => {
            let text: String = py.import("json")?.call_method1("dumps", (d,))?.extract()?;
            run(py, || Animation::from_json(&text))?
        }
    };
    let cinf = skeleton.as_ref().map(|c| &c.inner);
    let encoded = run(py, || budget.encode(&a, cinf))?;
    Ok((
        PyBytes::new(py, &encoded.bytes),
        report_dict(py, &encoded.report)?,
    ))
}

/// An animation argument of `export_gltf`: one, or a sequence.
#[derive(FromPyObject)]
enum Anims<'py> {
    One(AnimArg<'py>),
    Many(Vec<AnimArg<'py>>),
}

fn warn(py: Python<'_>, messages: &[String]) -> PyResult<()> {
    let category = py.get_type::<PyUserWarning>();
    for m in messages {
        PyErr::warn(
            py,
            &category,
            &std::ffi::CString::new(m.replace('\0', " "))?,
            1,
        )?;
    }
    Ok(())
}

/// Exports animations on their skeleton as one binary glTF (GLB), as ``retroanim
/// export-gltf`` does: joints named from the CINF, a bone-shaped mesh (or, with ``model`` and
/// ``skin``, the character's own mesh skinned as the engine skins it), one glTF animation per
/// entry of ``anims``. ``names`` name the animations (default ``animation_0``, ...);
/// ``events`` (an :class:`Evnt` or None per animation) go into their extras. ``bake`` samples
/// every frame with the engine's blend instead of the stored keys; ``keep_z_up`` keeps Retro's
/// Z-up axes. The root-motion bone's channel is exported (the character moves as in the game);
/// ``in_place=True`` leaves it out. Things left out are reported as ``UserWarning``.
#[pyfunction]
#[pyo3(signature = (
    anims, skeleton, *, names = None, events = None, model = None, skin = None, bake = false,
    keep_z_up = false, in_place = false, decode = "engine", bone_mesh = true
))]
#[allow(clippy::too_many_arguments)]
fn export_gltf<'py>(
    py: Python<'py>,
    anims: Anims<'py>,
    skeleton: PyRef<'py, PyCinf>,
    names: Option<Vec<String>>,
    events: Option<Vec<Option<PyRef<'py, PyEvnt>>>>,
    model: Option<PyRef<'py, PyCmdl>>,
    skin: Option<PyRef<'py, PyCskr>>,
    bake: bool,
    keep_z_up: bool,
    in_place: bool,
    decode: &str,
    bone_mesh: bool,
) -> PyResult<Bound<'py, PyBytes>> {
    let decode = args::decode_mode(decode)?;
    let anims = match anims {
        Anims::One(a) => vec![a],
        Anims::Many(v) => v,
    };
    let names = names.unwrap_or_default();
    let events = events.unwrap_or_default();
    // Each count is checked on its own, so the message names the one that is wrong.
    for (what, n) in [("names", names.len()), ("events", events.len())] {
        if n > anims.len() {
            return Err(value_error(format!(
                "{n} {what} for {} animations (they pair with the animations in order)",
                anims.len()
            )));
        }
    }
    let decoded: Vec<Animation> = anims
        .iter()
        .map(|a| a.model(py, decode))
        .collect::<PyResult<_>>()?;
    let names: Vec<String> = (0..anims.len())
        .map(|i| {
            names
                .get(i)
                .cloned()
                .unwrap_or_else(|| format!("animation_{i}"))
        })
        .collect();
    let character = match (&model, &skin) {
        (Some(m), Some(k)) => Some((&m.inner, &k.inner)),
        (None, None) => None,
        _ => {
            return Err(value_error(
                "model and skin go together (a CMDL and its CSKR)",
            ))
        }
    };
    let options = ExportOptions {
        up_axis: if keep_z_up { UpAxis::Z } else { UpAxis::Y },
        sampling: if bake {
            Sampling::EveryFrame
        } else {
            Sampling::Keys
        },
        in_place,
        keep_scale: true,
        bone_mesh,
        skeleton_source: None,
    };
    let evnts: Vec<Option<&retro_anim::evnt::Evnt>> = events
        .iter()
        .map(|e| e.as_ref().map(|e| &e.inner))
        .collect();
    let cinf = &skeleton.inner;
    let (glb, warnings) = guarded(py, || {
        let sources: Vec<AnimationSource<'_>> = decoded
            .iter()
            .zip(&names)
            .enumerate()
            .map(|(i, (animation, name))| AnimationSource {
                name: name.clone(),
                source: name.clone(),
                animation,
                decode_mode: decode,
                events: evnts
                    .get(i)
                    .copied()
                    .flatten()
                    .map(|evnt| EventSource { evnt, source: name }),
            })
            .collect();
        let model = character.map(|(cmdl, cskr)| CharacterModel {
            cmdl,
            cskr,
            name: "model",
            model_source: None,
            skin_source: None,
        });
        let doc = export_character(cinf, model.as_ref(), &sources, &options)?;
        Ok::<_, retro_anim_gltf::ExportError>((doc.to_glb()?, doc.warnings))
    })?
    .map_err(value_error)?;
    warn(py, &warnings)?;
    Ok(PyBytes::new(py, &glb))
}

/// The glTF reader's options and buffers, shared by `read_gltf` and `import_gltf`.
fn read(
    py: Python<'_>,
    data: &[u8],
    cinf: &Cinf,
    options: &ImportOptions,
    buffers: &HashMap<String, PyBackedBytes>,
) -> PyResult<Vec<ImportedAnimation>> {
    let load = |uri: &str| -> Result<Vec<u8>, String> {
        buffers
            .get(uri)
            .map(|b| b.to_vec())
            .ok_or_else(|| format!("buffer \"{uri}\" is not in buffers="))
    };
    guarded(py, || import(data, &load, cinf, options))?.map_err(value_error)
}

fn import_options(
    fps: Option<f64>,
    map: Option<HashMap<String, String>>,
    keep_z_up: bool,
    pick: Pick,
) -> ImportOptions {
    ImportOptions {
        fps,
        map: map.unwrap_or_default(),
        up_axis: keep_z_up.then_some(UpAxis::Z),
        pick,
    }
}

/// Reads the animations of a glTF file (GLB bytes, or .gltf JSON whose external buffers are
/// given in ``buffers`` by URI) onto ``skeleton``: joints are matched to bones by name (or by
/// ``map``, glTF joint name → CINF bone name or id) and resampled at ``fps`` (default: the
/// file's key interval if it records one, else 30). ``animation`` picks one by name; ``all``
/// takes every one; otherwise the file must hold exactly one. Returns ``(name, Animation)``
/// pairs, ready for :func:`encode`.
#[pyfunction]
#[pyo3(signature = (
    data, skeleton, *, animation = None, all = false, fps = None, map = None, keep_z_up = false,
    buffers = None
))]
#[allow(clippy::too_many_arguments)]
fn read_gltf(
    py: Python<'_>,
    data: PyBackedBytes,
    skeleton: PyRef<'_, PyCinf>,
    animation: Option<&str>,
    all: bool,
    fps: Option<f64>,
    map: Option<HashMap<String, String>>,
    keep_z_up: bool,
    buffers: Option<HashMap<String, PyBackedBytes>>,
) -> PyResult<Vec<(String, PyAnimation)>> {
    let options = import_options(fps, map, keep_z_up, Pick::from_choice(animation, all));
    let found = read(
        py,
        &data,
        &skeleton.inner,
        &options,
        &buffers.unwrap_or_default(),
    )?;
    // The arrays are built without the GIL; only handing them to numpy needs it.
    let flat = guarded(py, || {
        found
            .into_iter()
            .map(|im| (im.warnings(), im.name, Flat::new(&im.animation, None)))
            .collect::<Vec<_>>()
    })?;
    flat.into_iter()
        .map(|(warnings, name, flat)| {
            warn(py, &warnings)?;
            Ok((name, flat.into_py(py)?))
        })
        .collect()
}

/// Imports one glTF animation (from Blender or any tool) as a game-ready ANIM, as ``retroanim
/// import-gltf`` does: :func:`read_gltf`, then :func:`encode` with these budgets on the
/// skeleton (``min_bits`` as there). ``looping`` sets the loop flag, ``evnt`` the EVNT id to
/// reference. Returns the ANIM bytes (use :func:`read_gltf` and :func:`encode` for the error
/// report).
#[pyfunction]
#[pyo3(signature = (
    data, skeleton, *, animation = None, fps = None, map = None, keep_z_up = false,
    buffers = None, looping = false, evnt = None, version = 2, max_rotation_error = 0.05,
    max_translation_error = 0.0005, max_scale_error = 0.0005, max_position_error = None,
    keep_all_frames = false, min_bits = 0, vector_norm = "euclidean"
))]
#[allow(clippy::too_many_arguments)]
fn import_gltf<'py>(
    py: Python<'py>,
    data: PyBackedBytes,
    skeleton: PyRef<'py, PyCinf>,
    animation: Option<&str>,
    fps: Option<f64>,
    map: Option<HashMap<String, String>>,
    keep_z_up: bool,
    buffers: Option<HashMap<String, PyBackedBytes>>,
    looping: bool,
    evnt: Option<u32>,
    version: u32,
    max_rotation_error: f64,
    max_translation_error: f64,
    max_scale_error: f64,
    max_position_error: Option<f64>,
    keep_all_frames: bool,
    min_bits: u8,
    vector_norm: &str,
) -> PyResult<Bound<'py, PyBytes>> {
    let options = EncodeOptions {
        max_rotation_error_deg: max_rotation_error,
        max_translation_error,
        max_scale_error,
        keep_all_frames,
        max_position_error,
        vector_norm: norm(vector_norm)?,
        ..EncodeOptions::default()
    };
    let budget = Budget::new(version, options, min_bits, true)?;
    let options = import_options(fps, map, keep_z_up, Pick::from_choice(animation, false));
    let cinf = &skeleton.inner;
    let mut found = read(py, &data, cinf, &options, &buffers.unwrap_or_default())?;
    let Some(mut im) = found.pop() else {
        return Err(value_error("the file has no animation"));
    };
    if looping {
        im.animation.looping = Some(true);
    }
    if let Some(e) = evnt {
        im.animation.evnt_id = e;
    }
    warn(py, &im.warnings())?;
    let encoded = run(py, || budget.encode(&im.animation, Some(cinf)))?;
    Ok(PyBytes::new(py, &encoded.bytes))
}

/// Module functions.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(parse, m)?)?;
    m.add_function(wrap_pyfunction!(detect_format, m)?)?;
    m.add_function(wrap_pyfunction!(dump, m)?)?;
    m.add_function(wrap_pyfunction!(summary, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add_function(wrap_pyfunction!(pose, m)?)?;
    m.add_function(wrap_pyfunction!(encode, m)?)?;
    m.add_function(wrap_pyfunction!(export_gltf, m)?)?;
    m.add_function(wrap_pyfunction!(read_gltf, m)?)?;
    m.add_function(wrap_pyfunction!(import_gltf, m)?)?;
    m.add_class::<PyPose>()?;
    Ok(())
}
