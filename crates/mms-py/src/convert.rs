//! Conversions between Python and the library's types: JSON values ↔ Python objects,
//! NumPy arrays ↔ per-agent vectors, the five errors ↔ a dict. Nothing here computes
//! anything about the system.

use crate::Error;
use mms_core::{Errors, Metric};
use mms_experiment::Lanes;
use mms_scenario::ScenarioError;
use numpy::ndarray::{ArrayView, ArrayView2, Dimension};
use numpy::prelude::*;
use numpy::{
    PyArray, PyArray1, PyArray2, PyReadonlyArray, PyReadonlyArray2, PyUntypedArray, dtype,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};

/// The metric names, in the order of `Metric::ALL`.
pub(crate) fn metric_names() -> [&'static str; 5] {
    Metric::ALL.map(Metric::name)
}

/// A JSON value as plain Python objects (dict, list, str, int, float, bool, None).
pub(crate) fn value_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else {
                PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any()
            }
        }
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(value_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, item) in map {
                dict.set_item(k, value_to_py(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// The Python type name of `obj`, for messages.
/// The name of `obj`'s type, for error messages.
pub(crate) fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".to_owned())
}

fn type_error(path: &str, expected: &str, found: String) -> Error {
    Error::Scenario(ScenarioError::Type {
        path: path.to_owned(),
        expected: expected.to_owned(),
        found,
    })
}

/// A Python object (dicts with str keys, lists, tuples, str, int, float, bool, None, and
/// NumPy arrays or scalars through their `tolist()`) as a JSON value. Errors name the field
/// path, like the JSON reader's.
pub(crate) fn py_to_value(obj: &Bound<'_, PyAny>, path: &str) -> Result<Value, Error> {
    let py_err = |e: PyErr| Error::Argument(format!("{}: {e}", show(path)));
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if obj.cast::<PyInt>().is_ok() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::Number(i.into()));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::Number(u.into()));
        }
        let text = obj.str().map(|s| s.to_string()).unwrap_or_default();
        return Err(type_error(path, "an integer of at most 64 bits", text));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        let x = f.value();
        return Number::from_f64(x).map(Value::Number).ok_or_else(|| {
            Error::Scenario(ScenarioError::Range {
                path: path.to_owned(),
                message: format!("must be a finite number, got {x}"),
            })
        });
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str().map_err(py_err)?.to_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, item) in d.iter() {
            let Ok(key) = k.cast::<PyString>() else {
                return Err(type_error(
                    path,
                    "an object with string keys",
                    format!(
                        "key {}",
                        k.repr().map(|r| r.to_string()).unwrap_or_default()
                    ),
                ));
            };
            let key = key.to_str().map_err(py_err)?.to_owned();
            let child = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            let v = py_to_value(&item, &child)?;
            map.insert(key, v);
        }
        return Ok(Value::Object(map));
    }
    if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        let mut out = Vec::new();
        for (i, item) in obj.try_iter().map_err(py_err)?.enumerate() {
            out.push(py_to_value(
                &item.map_err(py_err)?,
                &format!("{path}[{i}]"),
            )?);
        }
        return Ok(Value::Array(out));
    }
    // NumPy arrays and scalars (np.float64 is a float subclass and handled above).
    if obj.cast::<PyUntypedArray>().is_ok() || obj.hasattr("tolist").unwrap_or(false) {
        let plain = obj.call_method0("tolist").map_err(py_err)?;
        if plain.cast::<PyUntypedArray>().is_err() {
            return py_to_value(&plain, path);
        }
    }
    Err(type_error(
        path,
        "a JSON value (dict, list, str, int, float, bool or None)",
        format!("a {}", type_name(obj)),
    ))
}

/// The empty path as `(root)`, like the library's messages.
fn show(path: &str) -> &str {
    if path.is_empty() { "(root)" } else { path }
}

/// `(6, 2)`, like Python prints a shape.
pub(crate) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Borrows `obj` as a `(rows, cols)` float64 array (read in place, any strides); other
/// sequences go through `numpy.asarray(obj, dtype=float64)` first. A NumPy array of another
/// dtype, or any other shape, is a `ValueError` naming `name` and the shape expected.
pub(crate) fn borrow_rows<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    rows: usize,
    cols: usize,
) -> Result<PyReadonlyArray2<'py, f64>, Error> {
    borrow_shaped(obj, name, &[rows, cols])
}

/// [`borrow_rows`] for an array of any shape: `obj` as a float64 array of `shape`.
pub(crate) fn borrow_shaped<'py, D: Dimension>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    shape: &[usize],
) -> Result<PyReadonlyArray<'py, f64, D>, Error> {
    let py = obj.py();
    let expected = format!(
        "{name}: expected a float64 array of shape {}",
        shape_text(shape)
    );
    let array: Bound<'py, PyUntypedArray> = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => numpy::get_array_module(py)
            .and_then(|np| np.call_method1("asarray", (obj, "float64")))
            .map_err(|e| Error::Argument(format!("{expected}, got a {} ({e})", type_name(obj))))?
            .cast_into::<PyUntypedArray>()
            .map_err(|_| Error::Argument(format!("{expected}, got a {}", type_name(obj))))?,
    };
    let is_f64 = array.dtype().is_equiv_to(&dtype::<f64>(py));
    if !is_f64 || array.shape() != shape {
        let dt = array
            .dtype()
            .str()
            .map(|s| s.to_string())
            .unwrap_or_default();
        return Err(Error::Argument(format!(
            "{expected}, got an array of dtype {dt} and shape {}",
            shape_text(array.shape())
        )));
    }
    let typed = array.cast_into::<PyArray<f64, D>>().map_err(|_| {
        Error::Argument(format!(
            "{expected}, got an array NumPy cannot view as float64"
        ))
    })?;
    typed
        .try_readonly()
        .map_err(|e| Error::Argument(format!("{name}: cannot borrow the array: {e}")))
}

/// An array's values checked finite: an error naming `name[i][k]…` of the first that is not.
pub(crate) fn check_finite<D: Dimension>(
    view: &ArrayView<'_, f64, D>,
    name: &str,
) -> Result<(), Error> {
    for (index, x) in view.view().into_dyn().indexed_iter() {
        if !x.is_finite() {
            let at: String = index.slice().iter().map(|i| format!("[{i}]")).collect();
            return Err(Error::Scenario(ScenarioError::Range {
                path: format!("{name}{at}"),
                message: format!("must be a finite number, got {x}"),
            }));
        }
    }
    Ok(())
}

/// Row i of a `(n, m)` view.
#[inline]
pub(crate) fn row(view: &ArrayView2<'_, f64>, i: usize) -> Vec<f64> {
    view.row(i).iter().copied().collect()
}

/// A `(n, m)` view as a row-major flat vector.
pub(crate) fn flat(view: &ArrayView2<'_, f64>) -> Vec<f64> {
    view.iter().copied().collect()
}

/// A row-major flat n × m array as a new `(n, m)` float64 array.
pub(crate) fn flat_to_array<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    m: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = values.len() / m.max(1);
    PyArray1::from_vec(py, values).reshape([n, m])
}

/// The five errors as `{"formation": e_F, "centroid": e_C, "velocity": e_V, "estimator":
/// e_A, "tracking": e_Q}`.
pub(crate) fn errors_to_dict<'py>(
    py: Python<'py>,
    e: &Errors<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    for (name, v) in metric_names().into_iter().zip(e.values()) {
        dict.set_item(name, v)?;
    }
    Ok(dict)
}

/// A `lanes=` argument: `None` for the default, else 1, 4 or 8 (any other integer, negative
/// ones too, is a `ValueError` naming `lanes`).
pub(crate) fn lanes_of(lanes: Option<i64>) -> PyResult<Option<Lanes>> {
    match lanes {
        None => Ok(None),
        Some(w) => {
            let width = usize::try_from(w).ok().and_then(Lanes::from_count);
            let width = width
                .ok_or_else(|| Error::Argument(format!("lanes: expected 1, 4 or 8, got {w}")))?;
            Ok(Some(width))
        }
    }
}

/// An override of one period (`torque`, `leader_torque`, …) given with `n` ≠ 1 periods.
pub(crate) fn one_period(n: u64, what: &str) -> Result<(), Error> {
    match n {
        1 => Ok(()),
        _ => Err(Error::Argument(format!(
            "n: {what} drives exactly one period, got n = {n}"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_print_like_python() {
        assert_eq!(shape_text(&[6, 2]), "(6, 2)");
        assert_eq!(shape_text(&[3]), "(3,)");
        assert_eq!(shape_text(&[]), "()");
    }

    #[test]
    fn metric_names_follow_the_library() {
        assert_eq!(
            metric_names(),
            ["formation", "centroid", "velocity", "estimator", "tracking"]
        );
    }
}
