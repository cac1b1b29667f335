//! Checkpoints as dicts of numpy arrays and numbers (saved by `floe` as `.npz`): reading and
//! checking their entries.

use numpy::{PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Version of the checkpoint layout written; a checkpoint of another version is refused except
/// [`OLDEST_FORMAT`] and later (2 added the moving bodies of fluid scenes and the last step's
/// loads, which a reader of version 1 would have ignored).
pub const FORMAT: u32 = 2;
/// Oldest layout still read (its missing entries read as none).
pub const OLDEST_FORMAT: u32 = 1;

/// The entry `key` of `dict`, or a ValueError naming it.
pub fn entry<'py>(dict: &Bound<'py, PyDict>, key: &str) -> PyResult<Bound<'py, PyAny>> {
    dict.get_item(key)?.ok_or_else(|| PyValueError::new_err(format!("checkpoint has no {key:?}")))
}

/// A number entry.
pub fn scalar<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(dict: &Bound<'py, PyDict>, key: &str) -> PyResult<T> {
    entry(dict, key)?.extract().map_err(|_| PyValueError::new_err(format!("checkpoint {key:?} has the wrong type")))
}

/// Rows of an `(n, dim)` float array entry.
pub fn rows_of(dict: &Bound<'_, PyDict>, key: &str, dim: usize) -> PyResult<Vec<Vec<f64>>> {
    let any = entry(dict, key)?;
    let array: PyReadonlyArray2<'_, f64> =
        any.extract().map_err(|_| PyValueError::new_err(format!("checkpoint {key:?} must be a 2-D float64 array")))?;
    let shape = array.shape();
    if shape[1] != dim && shape[0] > 0 {
        return Err(PyValueError::new_err(format!("checkpoint {key:?} must have shape (n, {dim}), got {shape:?}")));
    }
    Ok(array.as_array().rows().into_iter().map(|r| r.iter().copied().collect()).collect())
}

/// A 1-D array entry of element type `T`.
pub fn array_of<T: numpy::Element + Copy>(dict: &Bound<'_, PyDict>, key: &str) -> PyResult<Vec<T>> {
    let any = entry(dict, key)?;
    let array: PyReadonlyArray1<'_, T> = any.extract().map_err(|_| {
        PyValueError::new_err(format!("checkpoint {key:?} must be a 1-D {} array", std::any::type_name::<T>()))
    })?;
    Ok(array.as_array().iter().copied().collect())
}

/// Checks the layout version and the dimension.
pub fn check_header(dict: &Bound<'_, PyDict>, kind: &str, dim: usize) -> PyResult<()> {
    let format: u32 = scalar(dict, "format")?;
    if !(OLDEST_FORMAT..=FORMAT).contains(&format) {
        return Err(PyValueError::new_err(format!("checkpoint format {format} is not {OLDEST_FORMAT} to {FORMAT}")));
    }
    let found: String = scalar(dict, "kind")?;
    if found != kind {
        return Err(PyValueError::new_err(format!("checkpoint kind {found:?} is not {kind:?}")));
    }
    let d: usize = scalar(dict, "dim")?;
    if d != dim {
        return Err(PyValueError::new_err(format!("checkpoint dim {d} is not {dim}")));
    }
    Ok(())
}
