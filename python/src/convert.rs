//! Conversions between Python values and what the Rust code takes: JSON
//! values (trace lines), feature indices, observations, NumPy arrays.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};

use crate::value_err;

/// `obj` as a JSON value, for a trace line; `what` names it in errors
/// (``field `x` ``). NumPy arrays and scalars go through their `tolist()`.
/// Non-finite floats are refused (JSON cannot hold them).
pub fn to_json(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract::<bool>()?));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::Number(i.into()));
        }
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::Number(u.into()));
        }
        return Err(value_err(format!(
            "{what}: the integer {} does not fit in 64 bits",
            obj.str()?
        )));
    }
    if obj.is_instance_of::<PyFloat>() {
        let x = obj.extract::<f64>()?;
        return Number::from_f64(x).map(Value::Number).ok_or_else(|| {
            value_err(format!(
                "{what}: {x} is not finite (JSON, and so acrl-trace, cannot hold it)"
            ))
        });
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, v) in d.iter() {
            let key: String = k.extract().map_err(|_| {
                value_err(format!(
                    "{what}: keys must be strings, got {}",
                    k.repr().map_or_else(|_| "?".into(), |r| r.to_string())
                ))
            })?;
            let inner = format!("{what}.{key}");
            map.insert(key, to_json(&v, &inner)?);
        }
        return Ok(Value::Object(map));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (k, item) in obj.try_iter()?.enumerate() {
            out.push(to_json(&item?, &format!("{what}[{k}]"))?);
        }
        return Ok(Value::Array(out));
    }
    if obj.hasattr("tolist")? {
        return to_json(&obj.call_method0("tolist")?, what);
    }
    Err(value_err(format!(
        "{what}: cannot write a value of type {} (expected a number, bool, string, None, list, dict or NumPy array)",
        obj.get_type().name()?
    )))
}

/// An iterator over `obj` (a NumPy array through its `tolist`), or the
/// error "WHAT: expected a sequence of OF, got TYPE".
fn sequence<'py>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    of: &str,
) -> PyResult<Bound<'py, pyo3::types::PyIterator>> {
    let obj = if obj.hasattr("tolist")? {
        obj.call_method0("tolist")?
    } else {
        obj.clone()
    };
    obj.try_iter().map_err(|_| {
        value_err(format!(
            "{what}: expected a sequence of {of}, got {}",
            type_name(&obj)
        ))
    })
}

/// `obj` (a sequence of integers of any type with `__index__`: Python's,
/// NumPy's; a NumPy integer array) as feature indices, each checked to be in
/// `0..n` and to appear once (the features are binary: an index given twice
/// would count twice); `what` names it in errors. Every function taking
/// feature lists checks them here, as the trace reader checks a trace's.
pub fn indices(obj: &Bound<'_, PyAny>, n: usize, what: &str) -> PyResult<Vec<u32>> {
    let mut out = Vec::new();
    let mut seen = std::collections::HashMap::new();
    for (k, item) in sequence(obj, what, "feature indices")?.enumerate() {
        let item = item?;
        let boolean = item.is_instance_of::<PyBool>() || type_name(&item) == "bool_";
        let index = if boolean || item.is_instance_of::<PyFloat>() {
            None
        } else {
            item.call_method0("__index__").ok()
        };
        let Some(index) = index else {
            return Err(value_err(format!(
                "{what}[{k}]: expected an integer feature index, got {}",
                describe(&item)
            )));
        };
        let i: i128 = index.extract()?;
        if i < 0 || i >= n as i128 {
            return Err(value_err(format!(
                "{what}[{k}]: feature index {i} is outside 0..{n} (the agent has {n} features)"
            )));
        }
        if let Some(first) = seen.insert(i as u32, k) {
            return Err(value_err(format!(
                "{what}[{k}]: feature index {i} repeats {what}[{first}] (active features are a set)"
            )));
        }
        out.push(i as u32);
    }
    Ok(out)
}

/// `obj` as a finite float; `what` names it in errors.
pub fn finite(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    let obj = if obj.hasattr("tolist")? && !obj.is_instance_of::<PyFloat>() {
        obj.call_method0("tolist")?
    } else {
        obj.clone()
    };
    // A length-1 sequence (Gymnasium's Box actions of shape (1,)).
    let obj = match obj.cast::<PyList>() {
        Ok(l) if l.len() == 1 => l.get_item(0)?,
        Ok(l) => {
            return Err(value_err(format!(
                "{what}: expected a number, got a sequence of {} entries",
                l.len()
            )));
        }
        Err(_) => obj,
    };
    if obj.is_instance_of::<PyBool>() {
        return Err(value_err(format!("{what}: expected a number, got a bool")));
    }
    let x: f64 = obj
        .extract()
        .map_err(|_| value_err(format!("{what}: expected a number, got {}", describe(&obj))))?;
    if !x.is_finite() {
        return Err(value_err(format!("{what}: must be finite, got {x}")));
    }
    Ok(x)
}

/// `obj` as a list of finite floats; `what` names it in errors.
pub fn floats(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
    let mut out = Vec::new();
    for (k, item) in sequence(obj, what, "numbers")?.enumerate() {
        out.push(finite(&item?, &format!("{what}[{k}]"))?);
    }
    Ok(out)
}

/// The type's name, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string())
}

/// A short description of a value for messages: its repr (cut to 60
/// characters) and type.
pub fn describe(obj: &Bound<'_, PyAny>) -> String {
    let repr = obj.repr().map_or_else(|_| "?".into(), |r| r.to_string());
    let repr = if repr.chars().count() > 60 {
        format!("{}…", repr.chars().take(60).collect::<String>())
    } else {
        repr
    };
    format!("{repr} ({})", type_name(obj))
}

/// A NumPy array of `dtype` (`"float32"`, `"float64"`, `"int64"`) holding
/// `values` (a copy).
pub fn numpy<'py, T: for<'a> IntoPyObject<'a> + Copy>(
    py: Python<'py>,
    values: &[T],
    dtype: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let list = PyList::new(py, values.iter().copied())?;
    np.call_method1("array", (list, dtype))
}

/// `obj` (an integer of any type with `__index__`) as one 32-bit key word
/// of the random-number generator (a seed, a run number, a step), checked
/// to be in `0..2**32`; `what` names it in errors.
pub fn key_word(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<u32> {
    let index = if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyFloat>() {
        None
    } else {
        obj.call_method0("__index__").ok()
    };
    let Some(index) = index else {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what}: expected an integer, got {}",
            describe(obj)
        )));
    };
    let i: i128 = index.extract()?;
    u32::try_from(i).map_err(|_| {
        value_err(format!(
            "{what}: must be in 0..2**32 (0 to {}), got {i}",
            u32::MAX
        ))
    })
}
