//! Tables as Python dicts of NumPy arrays: one entry per CSV column, in the CSV's order (the
//! library's [`tomslam::report::table`]), so that `pandas.DataFrame(table)` gives the command
//! line's file.

use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use tomslam::report::table::{Column, Table};

/// The table as a dict of NumPy arrays.
pub fn to_dict<'py>(py: Python<'py>, table: Table) -> PyResult<Bound<'py, PyDict>> {
    let dict = PyDict::new(py);
    let numpy = py.import("numpy")?;
    for (name, column) in table {
        match column {
            Column::F64(v) => dict.set_item(name, v.into_pyarray(py))?,
            Column::I64(v) => dict.set_item(name, v.into_pyarray(py))?,
            Column::Str(v) => {
                // `numpy.array([])` would be float64: give the empty text column its type.
                let list = PyList::new(py, v)?;
                dict.set_item(name, numpy.call_method1("array", (list, "U"))?)?;
            }
        }
    }
    Ok(dict)
}

/// A serialisable value as plain Python objects (dicts, lists, floats, strings), exactly as
/// the JSON file the command line writes reads back with `json.loads` (so non-finite numbers
/// are None, as in the file).
pub fn to_python<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| crate::errors::Failure::other(format!("formatting JSON: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}
