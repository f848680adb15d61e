//! The experiment's scenario (every parameter of Section V's simulation) from Python: the
//! default, a TOML file or text, or a dict of the same sections and keys.

use ppfc::ScenarioConfig;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use toml::{Table, Value};

use crate::errors::{config, invalid, ppfc_error};

/// A scenario of the simulated experiment: the sections and keys of `ppfc simulate
/// --print-config` (Table I in `controller`, the layer-height law in `layer_height`, `solver`,
/// `robot`, `plant`, `surface`, `raster`, `calibration`, `sensor`, …), SI units. Missing keys
/// take their defaults; unknown keys and out-of-range values raise `ConfigError` naming them.
#[pyclass(name = "Scenario", module = "ppfc_rs._native")]
#[derive(Clone)]
pub struct PyScenario {
    pub config: ScenarioConfig,
}

/// `value` as a TOML value; `key` (e.g. `raster.arc_width`) names it in errors. Numbers, strings,
/// booleans, lists and dicts are taken as they are, numpy arrays and scalars through `tolist()`.
fn to_toml(key: &str, value: &Bound<'_, PyAny>) -> PyResult<Value> {
    if let Ok(flag) = value.downcast::<PyBool>() {
        return Ok(Value::Boolean(flag.is_true()));
    }
    if let Ok(text) = value.downcast::<PyString>() {
        return Ok(Value::String(text.to_str()?.to_owned()));
    }
    if let Ok(dict) = value.downcast::<PyDict>() {
        let mut table = Table::new();
        merge(&mut table, dict, key)?;
        return Ok(Value::Table(table));
    }
    if value.is_instance_of::<PyInt>() {
        return value.extract::<i64>().map(Value::Integer).map_err(|_| {
            config(format!(
                "scenario: {key} = {value} does not fit a 64-bit integer"
            ))
        });
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(Value::Float(value.extract::<f64>()?));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items = value
            .try_iter()?
            .enumerate()
            .map(|(i, item)| to_toml(&format!("{key}[{i}]"), &item?))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(Value::Array(items));
    }
    if value.hasattr("tolist")? {
        return to_toml(key, &value.call_method0("tolist")?);
    }
    Err(config(format!(
        "scenario: {key} is a {}: give a number, a string, a bool, a list or a dict",
        value.get_type().name()?
    )))
}

/// `update` (a dict of sections) merged into `base`, key by key: a dict merges into a table, any
/// other value replaces the key, `None` removes it (the default then applies).
fn merge(base: &mut Table, update: &Bound<'_, PyDict>, prefix: &str) -> PyResult<()> {
    for (key, value) in update.iter() {
        let key: String = key
            .extract()
            .map_err(|_| config(format!("scenario: the keys of {prefix} must be strings")))?;
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        if value.is_none() {
            base.remove(&key);
            continue;
        }
        match (base.get_mut(&key), value.downcast::<PyDict>()) {
            (Some(Value::Table(table)), Ok(dict)) => merge(table, dict, &path)?,
            _ => {
                let converted = to_toml(&path, &value)?;
                base.insert(key, converted);
            }
        }
    }
    Ok(())
}

/// A TOML value as a Python object (tables as dicts, arrays as lists).
fn to_python<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::String(text) => text.into_pyobject(py)?.into_any(),
        Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        Value::Float(f) => f.into_pyobject(py)?.into_any(),
        Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(to_python(py, item)?)?;
            }
            list.into_any()
        }
        Value::Table(table) => {
            let dict = PyDict::new(py);
            for (key, item) in table {
                dict.set_item(key, to_python(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

impl PyScenario {
    /// The scenario as a TOML table.
    fn table(&self) -> PyResult<Table> {
        Table::try_from(&self.config).map_err(|e| invalid("scenario", e))
    }

    /// `table` as a scenario, checked as a TOML file is (errors name the key).
    fn from_table(table: Table) -> PyResult<Self> {
        let text = toml::to_string(&table).map_err(|e| invalid("scenario", e))?;
        let config = ScenarioConfig::from_toml_str(&text, "scenario").map_err(ppfc_error)?;
        config.validate().map_err(ppfc_error)?;
        Ok(Self { config })
    }
}

#[pymethods]
impl PyScenario {
    /// The default scenario (the demo's: Table I, the forearm with its bump, the raster).
    #[new]
    fn new() -> Self {
        Self {
            config: ScenarioConfig::default(),
        }
    }

    /// Reads a TOML scenario file (validated; errors name the file, the section and the key).
    #[staticmethod]
    fn from_toml(path: std::path::PathBuf) -> PyResult<Self> {
        let config = ScenarioConfig::from_toml_file(&path).map_err(ppfc_error)?;
        config
            .validate_named(&path.display().to_string())
            .map_err(ppfc_error)?;
        Ok(Self { config })
    }

    /// Parses a TOML scenario given as text.
    #[staticmethod]
    fn from_toml_string(text: &str) -> PyResult<Self> {
        let config = ScenarioConfig::from_toml_str(text, "scenario text").map_err(ppfc_error)?;
        config.validate().map_err(ppfc_error)?;
        Ok(Self { config })
    }

    /// A scenario from a dict of sections (e.g. `{"controller": {"horizon": 4}}`; numpy values
    /// are taken too); missing keys take their defaults, `None` leaves a key at its default.
    #[staticmethod]
    pub fn from_dict(values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut table = Self::new().table()?;
        merge(&mut table, values, "")?;
        Self::from_table(table)
    }

    /// A copy of this scenario with the sections and keys of `values` replaced (`None` resets a
    /// key to its default).
    fn updated(&self, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut table = self.table()?;
        merge(&mut table, values, "")?;
        Self::from_table(table)
    }

    /// Every section and key as a dict (the form `from_dict` takes).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &Value::Table(self.table()?))
    }

    /// The scenario as TOML (what `ppfc simulate --print-config` prints).
    fn to_toml(&self) -> String {
        self.config.to_toml_string()
    }

    /// The number of control cycles the run may take at most.
    #[getter]
    fn max_cycles(&self) -> usize {
        self.config.max_cycles()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(horizon={}, solver={:?}, dt={} s, max_duration={} s)",
            self.config.controller.horizon,
            self.config.solver.name,
            self.config.controller.dt,
            self.config.run.max_duration
        )
    }
}
