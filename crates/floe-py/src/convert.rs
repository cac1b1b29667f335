//! Conversions between numpy arrays and floe's vectors.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// Rows of an `(n, dim)` float array, checked for shape.
pub fn rows(name: &str, array: &PyReadonlyArray2<'_, f64>, dim: usize) -> PyResult<Vec<Vec<f64>>> {
    let shape = array.shape();
    if shape[1] != dim {
        return Err(PyValueError::new_err(format!("{name} must have shape (n, {dim}), got {shape:?}")));
    }
    let view = array.as_array();
    Ok(view.rows().into_iter().map(|r| r.iter().copied().collect()).collect())
}

/// A 1-D float array as a vector of length `len` (when given).
pub fn values(name: &str, array: &PyReadonlyArray1<'_, f64>, len: Option<usize>) -> PyResult<Vec<f64>> {
    let v: Vec<f64> = array.as_array().iter().copied().collect();
    if let Some(n) = len {
        if v.len() != n {
            return Err(PyValueError::new_err(format!("{name} must have length {n}, got {}", v.len())));
        }
    }
    Ok(v)
}

/// An `(n, dim)` numpy array from `n` items of `dim` numbers each.
pub fn to_array2<'py, T: numpy::Element>(
    py: Python<'py>,
    flat: Vec<T>,
    dim: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    let n = flat.len() / dim.max(1);
    PyArray1::from_vec(py, flat).reshape([n, dim])
}

/// Checks a list of `dim` numbers.
pub fn point(name: &str, v: &[f64], dim: usize) -> PyResult<()> {
    if v.len() != dim {
        return Err(PyValueError::new_err(format!("{name} must have {dim} components, got {}", v.len())));
    }
    Ok(())
}

/// The periodic axes as Python hands them over (None: none; else one entry per axis, None or
/// `(lo, hi)`) as the `D` ranges `Periodicity::new` takes, or ValueError naming a wrong count.
pub fn periodic_ranges<const D: usize>(periodic: Option<Vec<Option<(f64, f64)>>>) -> PyResult<[Option<(f64, f64)>; D]> {
    match periodic {
        None => Ok([None; D]),
        Some(axes) if axes.len() == D => Ok(std::array::from_fn(|i| axes[i])),
        Some(axes) => Err(PyValueError::new_err(format!(
            "periodic must give {D} axes (None or (lo, hi) each), got {}",
            axes.len()
        ))),
    }
}
