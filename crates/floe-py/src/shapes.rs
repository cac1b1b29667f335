//! Dimension-specific wall builders exposed as functions returning element arrays.

use crate::convert::{rows, to_array2};
use floe_math::{d2, d3};
use floe_sph::d2::wall_shapes as shapes2;
use floe_sph::d3::wall_shapes as shapes3;
use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

type ElementArrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<f64>>);

fn export<'py, V: nalgebra::Scalar + Copy>(
    py: Python<'py>,
    positions: &[V],
    normals: &[V],
    sizes: Vec<f64>,
    dim: usize,
    flatten: impl Fn(&V) -> Vec<f64>,
) -> PyResult<ElementArrays<'py>> {
    let p: Vec<f64> = positions.iter().flat_map(&flatten).collect();
    let n: Vec<f64> = normals.iter().flat_map(&flatten).collect();
    Ok((to_array2(py, p, dim)?, to_array2(py, n, dim)?, PyArray1::from_vec(py, sizes)))
}

/// Elements along a 2D polyline (`points`: (n, 2)); normals on the left of the direction of
/// travel. Returns (positions, normals, sizes).
#[pyfunction]
pub fn polyline_elements<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    closed: bool,
    spacing: f64,
) -> PyResult<ElementArrays<'py>> {
    let pts: Vec<d2::Vector> = rows("points", &points, 2)?.iter().map(|r| d2::vector_from_slice(r)).collect();
    if pts.len() < 2 {
        return Err(PyValueError::new_err(format!("a polyline needs at least 2 points, got {}", pts.len())));
    }
    let e = shapes2::polyline(&pts, closed, spacing);
    export(py, &e.position, &e.normal, e.size, 2, |v| v.as_slice().to_vec())
}

fn triangles_of(triangles: &PyReadonlyArray2<'_, i64>, nv: usize) -> PyResult<Vec<[usize; 3]>> {
    let view = triangles.as_array();
    if view.ncols() != 3 {
        return Err(PyValueError::new_err(format!("triangles must have shape (m, 3), got {:?}", view.shape())));
    }
    view.rows()
        .into_iter()
        .map(|r| {
            let t = [r[0], r[1], r[2]];
            if t.iter().any(|&i| i < 0 || i as usize >= nv) {
                Err(PyValueError::new_err(format!("triangle {t:?} refers to a vertex outside 0..{nv}")))
            } else {
                Ok([t[0] as usize, t[1] as usize, t[2] as usize])
            }
        })
        .collect()
}

/// Elements on a 3D triangle mesh; normals `(b − a) × (c − a)` of each triangle.
#[pyfunction]
pub fn mesh_elements<'py>(
    py: Python<'py>,
    vertices: PyReadonlyArray2<'py, f64>,
    triangles: PyReadonlyArray2<'py, i64>,
    spacing: f64,
) -> PyResult<ElementArrays<'py>> {
    let v: Vec<d3::Vector> = rows("vertices", &vertices, 3)?.iter().map(|r| d3::vector_from_slice(r)).collect();
    let t = triangles_of(&triangles, v.len())?;
    let e = shapes3::mesh(&v, &t, spacing);
    export(py, &e.position, &e.normal, e.size, 3, |v| v.as_slice().to_vec())
}

/// Signed volume of a closed triangle mesh (positive when normals point outward).
#[pyfunction]
pub fn mesh_signed_volume(vertices: PyReadonlyArray2<'_, f64>, triangles: PyReadonlyArray2<'_, i64>) -> PyResult<f64> {
    let v: Vec<d3::Vector> = rows("vertices", &vertices, 3)?.iter().map(|r| d3::vector_from_slice(r)).collect();
    let t = triangles_of(&triangles, v.len())?;
    Ok(shapes3::signed_volume(&v, &t))
}
