//! PyO3 bindings of dlcs: the extension module `dlcs._core`. Thin by design: every class wraps a
//! Rust type, long work runs with the GIL released, results leave as numpy columns.

mod classifier;
mod errors;
mod experiment;
mod results;

#[pyo3::pymodule]
mod _core {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::classifier::PyClassifierSystem;
    #[pymodule_export]
    use crate::classifier::multiplexer;
    #[pymodule_export]
    use crate::experiment::PyExperiment;
    #[pymodule_export]
    use crate::experiment::curve_labels;
    #[pymodule_export]
    use crate::experiment::latest_checkpoint;

    /// Default configs as JSON, keyed by their Python class names (the schema lives in Rust).
    #[pyfunction]
    fn default_config_json() -> String {
        let v = serde_json::json!({
            "LcsConfig": serde_json::from_str::<serde_json::Value>(&lcs_core::LcsConfig::default().to_json()).expect("valid JSON"),
            "WorldConfig": serde_json::to_value(sim2d::WorldConfig::default()).expect("serialisable"),
            "ExperimentConfig": serde_json::from_str::<serde_json::Value>(&dlcs::ExperimentConfig::default().to_json()).expect("valid JSON"),
        });
        v.to_string()
    }

    /// Parse and validate an `ExperimentConfig` JSON text (partial allowed); return it complete.
    #[pyfunction]
    fn normalise_config_json(text: &str) -> PyResult<String> {
        let cfg =
            dlcs::ExperimentConfig::from_json_str(text).map_err(crate::errors::controller_error)?;
        cfg.validate().map_err(crate::errors::controller_error)?;
        Ok(cfg.to_json())
    }

    /// Parse and validate a `WorldConfig` JSON text (partial allowed); return it complete.
    #[pyfunction]
    fn normalise_world_config_json(text: &str) -> PyResult<String> {
        let cfg: sim2d::WorldConfig = serde_json::from_str(text)
            .map_err(|e| crate::errors::config_error(format!("world config JSON: {e}")))?;
        cfg.validate()
            .map_err(|e| crate::errors::config_error(e.to_string()))?;
        serde_json::to_string(&cfg).map_err(|e| crate::errors::config_error(e.to_string()))
    }

    /// The default `LcsConfig` as JSON (the schema and defaults live in Rust).
    #[pyfunction]
    fn default_lcs_config_json() -> String {
        lcs_core::LcsConfig::default().to_json()
    }

    /// Parse and validate an `LcsConfig` JSON text; return it complete (defaults filled in).
    #[pyfunction]
    fn normalise_lcs_config_json(text: &str) -> PyResult<String> {
        let cfg = lcs_core::LcsConfig::from_json(text).map_err(crate::errors::PyLcsError::from)?;
        Ok(cfg.to_json())
    }

    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        crate::errors::register(m)?;
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
