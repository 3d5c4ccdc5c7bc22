//! numpy ↔ nalgebra. Inputs are array-likes of floats ([`Vector`], [`Matrix`]: lists convert, a
//! contiguous float64 array is read in place); outputs are new numpy arrays, row-major, with the
//! shapes the field expects (nv vectors, 6 × nv Jacobians, 4 × 4 placements).

use nalgebra::{DMatrix, Matrix3xX, Matrix6xX, Vector3};
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;

/// A 1-D array-like of floats.
pub type Vector<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;
/// A 2-D array-like of floats.
pub type Matrix<'py> = PyArrayLike2<'py, f64, AllowTypeChange>;

/// The vector's elements: in place when contiguous, else copied into `scratch`.
pub fn slice<'a>(v: &'a Vector<'_>, scratch: &'a mut Vec<f64>) -> &'a [f64] {
    match v.as_slice() {
        Ok(s) => s,
        Err(_) => {
            scratch.clear();
            scratch.extend(v.as_array().iter().copied());
            scratch
        }
    }
}

/// The vector's elements, copied.
pub fn to_vec(v: &Vector<'_>) -> Vec<f64> {
    v.as_array().to_vec()
}

/// A 3-vector from an array-like of 3 floats.
pub fn vector3(v: &Vector<'_>, what: &str) -> PyResult<Vector3<f64>> {
    let a = v.as_array();
    if a.len() != 3 {
        return Err(crate::errors::WbcError::new_err(format!(
            "{what}: expected 3 values, got {}",
            a.len()
        )));
    }
    Ok(Vector3::new(a[0], a[1], a[2]))
}

/// A dense matrix from a 2-D array-like.
pub fn matrix(m: &Matrix<'_>) -> DMatrix<f64> {
    let a = m.as_array();
    DMatrix::from_fn(a.nrows(), a.ncols(), |i, j| a[(i, j)])
}

/// A new 1-D array.
pub fn array1<'py>(py: Python<'py>, s: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, s)
}

/// A new 2-D array of a column-major nalgebra matrix (any storage).
pub fn array2<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    at: impl Fn(usize, usize) -> f64,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows, cols), |(i, j)| at(i, j)).into_pyarray(py)
}

/// A dense matrix as a new 2-D array.
pub fn dmatrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    array2(py, m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// A 6 × n matrix as a new 2-D array.
pub fn matrix6<'py>(py: Python<'py>, m: &Matrix6xX<f64>) -> Bound<'py, PyArray2<f64>> {
    array2(py, 6, m.ncols(), |i, j| m[(i, j)])
}

/// A 3 × n matrix as a new 2-D array.
pub fn matrix3<'py>(py: Python<'py>, m: &Matrix3xX<f64>) -> Bound<'py, PyArray2<f64>> {
    array2(py, 3, m.ncols(), |i, j| m[(i, j)])
}

/// Points as a new n × 3 array.
pub fn points<'py>(py: Python<'py>, p: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    array2(py, p.len(), 3, |i, j| p[i][j])
}

/// An n × 3 array-like as points.
pub fn to_points(m: &Matrix<'_>, what: &str) -> PyResult<Vec<Vector3<f64>>> {
    let a = m.as_array();
    if a.ncols() != 3 {
        return Err(crate::errors::WbcError::new_err(format!(
            "{what}: expected an n × 3 array, got {} × {}",
            a.nrows(),
            a.ncols()
        )));
    }
    Ok((0..a.nrows())
        .map(|i| Vector3::new(a[(i, 0)], a[(i, 1)], a[(i, 2)]))
        .collect())
}

/// A serde value as plain Python objects (dicts, lists, floats, strings).
pub fn plain<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    pythonize::pythonize(py, value)
        .map_err(|e| crate::errors::WbcError::new_err(format!("cannot convert to Python: {e}")))
}
