//! The loop's configuration from TOML text, read by the libraries' own
//! serde structs: `[plant]` (`amb_plants::one_dof::OneDofConfig`, Table 1
//! in SI units) and `[controller]` (`amb_mpc::OfMpcSpec`, Tables 2-3), each
//! key defaulting where the text is silent, unknown keys refused, each
//! section checked by its library's validation. The other sections of
//! `amb-rig`'s configuration (`[scenarios]`, `[rotor]`, `[sweep]`) are for
//! `amb.run` and `amb.sweep`, which read the whole file through amb-rig.

use amb::mpc::OfMpcSpec;
use amb::plants::one_dof::OneDofConfig;
use pyo3::exceptions::PyValueError;
use pyo3::PyResult;

/// The sections of `amb-rig`'s configuration this module does not read.
const OTHER_SECTIONS: [&str; 3] = ["scenarios", "rotor", "sweep"];

/// The 1-DOF loop of a configuration: its plant and its controller spec.
#[derive(Debug, Clone, Default)]
pub struct LoopConfig {
    /// `[plant]`.
    pub plant: OneDofConfig,
    /// `[controller]`.
    pub controller: OfMpcSpec,
}

fn bad(section: &str, e: impl std::fmt::Display) -> pyo3::PyErr {
    PyValueError::new_err(format!("config: [{section}]: {e}"))
}

impl LoopConfig {
    /// Reads `text` (`None`: the defaults).
    pub fn from_toml(text: Option<&str>) -> PyResult<Self> {
        let Some(text) = text else {
            return Ok(Self::default());
        };
        let mut table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| PyValueError::new_err(format!("config: {e}")))?;
        let mut section = |name: &str| {
            table
                .remove(name)
                .unwrap_or(toml::Value::Table(Default::default()))
        };
        let plant: OneDofConfig = section("plant").try_into().map_err(|e| bad("plant", e))?;
        let controller: OfMpcSpec = section("controller")
            .try_into()
            .map_err(|e| bad("controller", e))?;
        if let Some(k) = table.keys().find(|k| !OTHER_SECTIONS.contains(&k.as_str())) {
            return Err(PyValueError::new_err(format!(
                "config: unknown section [{k}] (known: plant, controller, scenarios, rotor, sweep)"
            )));
        }
        plant.validate().map_err(|e| bad("plant", e))?;
        controller.validate().map_err(|e| bad("controller", e))?;
        Ok(Self { plant, controller })
    }

    /// The linear design of the loop (the pipeline every amb-rig command
    /// runs: the nominal model of eq (7), readings beyond the air gap
    /// rejected) in the formulation of `[controller] kind` (for the
    /// nonlinear controller: its fallback's OF-MPC).
    pub fn design(&self) -> PyResult<amb::mpc::OfMpcDesign> {
        let p = &self.plant.params;
        let model = p.linear_model().map_err(|e| bad("plant", e))?;
        self.controller
            .design(&model, p.nominal_gap, self.controller.kind.formulation())
            .map_err(|e| bad("controller", e))
    }
}
