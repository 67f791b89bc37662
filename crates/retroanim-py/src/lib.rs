//! test
use numpy::{IntoPyArray, PyArray3};
use pyo3::prelude::*;

pyo3::create_exception!(retroanim, FormatError, pyo3::exceptions::PyValueError, "bad file");

#[pyclass(frozen, module = "retroanim")]
struct Foo {
    #[pyo3(get)]
    x: u32,
}

#[pyfunction]
fn arr(py: Python<'_>, n: usize) -> Bound<'_, PyArray3<f32>> {
    let v = py.detach(|| vec![1.0f32; n * 4]);
    numpy::ndarray::Array3::from_shape_vec((n, 1, 4), v).unwrap().into_pyarray(py)
}

#[pymodule]
fn retroanim(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Foo>()?;
    m.add_function(wrap_pyfunction!(arr, m)?)?;
    m.add("FormatError", m.py().get_type::<FormatError>())?;
    Ok(())
}
