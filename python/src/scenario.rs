//! The experiment's scenario (every parameter of Section V's simulation) from Python: the
//! default, a TOML file or text, or a dict of the same sections and keys.

use ppfc::ScenarioConfig;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::Value;

use crate::errors::{invalid, ppfc_error};

/// A scenario of the simulated experiment: the sections and keys of `ppfc simulate
/// --print-config` (Table I in `controller`, the layer-height law in `layer_height`, `solver`,
/// `robot`, `plant`, `surface`, `raster`, `calibration`, `sensor`, …), SI units. Missing keys
/// take their defaults; unknown keys and out-of-range values raise `ConfigError` naming them.
#[pyclass(name = "Scenario", module = "ppfc_rs._native")]
#[derive(Clone)]
pub struct PyScenario {
    pub config: ScenarioConfig,
}

/// `value` (a dict) as JSON, through Python's `json` module.
fn dict_to_json(value: &Bound<'_, PyDict>) -> PyResult<Value> {
    let py = value.py();
    let text: String = py
        .import("json")?
        .call_method1("dumps", (value,))
        .map_err(|e| invalid("scenario dict", format!("cannot be written as JSON ({e})")))?
        .extract()?;
    serde_json::from_str(&text).map_err(|e| invalid("scenario dict", e))
}

/// `update` merged into `base`, section by section (a key in `update` replaces the one in `base`;
/// a table is merged key by key).
fn merge(base: &mut Value, update: Value) {
    match (base, update) {
        (Value::Object(base), Value::Object(update)) => {
            for (key, value) in update {
                match base.get_mut(&key) {
                    Some(slot) if slot.is_object() && value.is_object() => merge(slot, value),
                    _ => {
                        base.insert(key, value);
                    }
                }
            }
        }
        (base, update) => *base = update,
    }
}

impl PyScenario {
    fn from_json(value: Value) -> PyResult<Self> {
        let config: ScenarioConfig = serde_json::from_value(value)
            .map_err(|e| crate::errors::config(format!("scenario: {e}")))?;
        config.validate().map_err(ppfc_error)?;
        Ok(Self { config })
    }

    fn json(&self) -> PyResult<Value> {
        serde_json::to_value(&self.config).map_err(|e| invalid("scenario", e))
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

    /// A scenario from a dict of sections (e.g. `{"controller": {"horizon": 4}}`); missing keys
    /// take their defaults.
    #[staticmethod]
    pub fn from_dict(values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut base = Self::new().json()?;
        merge(&mut base, dict_to_json(values)?);
        Self::from_json(base)
    }

    /// A copy of this scenario with the sections and keys of `values` replaced.
    fn updated(&self, values: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut base = self.json()?;
        merge(&mut base, dict_to_json(values)?);
        Self::from_json(base)
    }

    /// Every section and key as a dict (the form `from_dict` takes).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = self.json()?.to_string();
        py.import("json")?.call_method1("loads", (text,))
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
