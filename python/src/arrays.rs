//! numpy arguments: float64 arrays of the expected shape, refused otherwise with the expected
//! and the given shape and dtype; copied into stack buffers (no allocation on the Rust side).

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::SpecError;

/// Largest number of entries an argument row has (the chain length bound, with room).
pub const MAX_ROW: usize = 16;

fn describe_shape(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn shape_matches(shape: &[usize], expected: &[usize]) -> bool {
    shape.len() == expected.len()
        && shape
            .iter()
            .zip(expected)
            .all(|(s, e)| *e == usize::MAX || s == e)
}

/// The float64 array behind `obj` (a numpy array, or a list/tuple converted by numpy). The
/// common case, a float64 array of the right shape, costs two type checks and a shape read.
fn as_float_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    expected: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        if shape_matches(a.shape(), expected) {
            return Ok(a.clone());
        }
        return Err(SpecError::new_err(format!(
            "{name}: expected shape {}, got {}",
            describe_expected(expected),
            describe_shape(a.shape())
        )));
    }
    if let Ok(untyped) = obj.cast::<PyUntypedArray>() {
        return Err(PyTypeError::new_err(format!(
            "{name}: expected a float64 array of shape {}, got a {} array of shape {}",
            describe_expected(expected),
            untyped.dtype(),
            describe_shape(untyped.shape())
        )));
    }
    let py = obj.py();
    let converted = py
        .import("numpy")?
        .call_method1("asarray", (obj, "float64"))
        .map_err(|_| {
            PyTypeError::new_err(format!(
                "{name}: expected a float64 array of shape {}, got {}",
                describe_shape(expected),
                obj.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))
        })?;
    as_float_array(&converted, name, expected)
}

fn describe_expected(expected: &[usize]) -> String {
    let parts: Vec<String> = expected
        .iter()
        .map(|&e| {
            if e == usize::MAX {
                "N".to_string()
            } else {
                e.to_string()
            }
        })
        .collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// A vector argument of `len` entries, copied into a stack buffer.
pub fn vector(obj: &Bound<'_, PyAny>, name: &str, len: usize) -> PyResult<[f64; MAX_ROW]> {
    let a = as_float_array(obj, name, &[len])?;
    let mut buf = [0.0; MAX_ROW];
    if a.is_contiguous() {
        // SAFETY: the GIL is held for the whole copy and no Rust code holds a mutable view
        // of this array (the binding never keeps one), so the slice is not aliased mutably;
        // it lives only for the copy. Skipping the borrow tracker is what keeps a call cheap.
        let s = unsafe { a.as_slice() }?;
        buf[..s.len()].copy_from_slice(s);
        return Ok(buf);
    }
    let ro = a.try_readonly()?;
    for (b, x) in buf.iter_mut().zip(ro.as_array().iter()) {
        *b = *x;
    }
    Ok(buf)
}

/// A 4 x 4 matrix argument (a pose), row-major.
pub fn matrix4(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[[f64; 4]; 4]> {
    let a = as_float_array(obj, name, &[4, 4])?;
    let ro = a.try_readonly()?;
    let view = ro.as_array();
    let mut out = [[0.0; 4]; 4];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = view[[i, j]];
        }
    }
    Ok(out)
}

/// A batch argument of shape `(N, width)` (`rows`: the required `N`, if known), returned as
/// the array (read row by row with [`batch_row`]).
pub fn batch<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    rows: Option<usize>,
    width: usize,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    as_float_array(obj, name, &[rows.unwrap_or(usize::MAX), width])
}

/// Row `k` of a batch argument, copied into a stack buffer.
pub fn batch_row(view: &numpy::ndarray::ArrayViewD<'_, f64>, k: usize) -> [f64; MAX_ROW] {
    let mut buf = [0.0; MAX_ROW];
    let row = view.index_axis(numpy::ndarray::Axis(0), k);
    for (b, x) in buf.iter_mut().zip(row.iter()) {
        *b = *x;
    }
    buf
}

/// A new float64 array of `shape` holding `values` (row-major), without the borrow tracker.
pub fn new_array<'py>(
    py: Python<'py>,
    shape: Vec<usize>,
    values: &[f64],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    // SAFETY: the array is fresh (no other reference to it exists), C-contiguous and of
    // `values.len()` entries; every entry is written before it is returned.
    unsafe {
        let out = PyArrayDyn::<f64>::new(py, shape, false);
        out.as_slice_mut()?.copy_from_slice(values);
        Ok(out)
    }
}

/// The first `K` entries of `s` as an array (the caller checked the length).
pub fn array<const K: usize>(s: &[f64]) -> [f64; K] {
    let mut out = [0.0; K];
    for (o, x) in out.iter_mut().zip(s) {
        *o = *x;
    }
    out
}
