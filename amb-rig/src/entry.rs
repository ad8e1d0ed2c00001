//! What a scenario of the registry is ([`Entry`]): a name, a description
//! and its kind with the functions that make its runs. The entries
//! themselves are listed next to their specs and gathered by
//! [`crate::registry`].

use crate::config::RigConfig;
use crate::error::RigError;
use crate::rotor::setup::RotorSetup;
use crate::scenario::Scenario;
use crate::simulate::ScenarioReport;

/// A 1-DOF experiment of the paper.
#[derive(Debug, Clone, Copy)]
pub struct PaperEntry {
    /// Its runs for a configuration.
    pub build: fn(&RigConfig) -> Result<Scenario, RigError>,
    /// Its rows of the report's "paper says / this simulation gives" table.
    pub claims: fn(&RigConfig, &ScenarioReport) -> String,
    /// Text before its plots in the report, if any.
    pub notes: Option<fn(&RigConfig) -> String>,
}

/// What a scenario is.
#[derive(Debug, Clone, Copy)]
pub enum Kind {
    /// Closed-loop runs of the 1-DOF rig (either controller, either backend).
    Paper(PaperEntry),
    /// The 4-DOF rotor with both architectures (OF-MPC, active set).
    Rotor(fn(&RigConfig) -> Result<RotorSetup, RigError>),
    /// Tables 2 and 3 recomputed (design only).
    Tables,
    /// Sensor, solver and actuator faults on the 1-DOF rig (OF-MPC, active set).
    Faults,
}

impl Kind {
    /// The `kind` key of the JSON result.
    pub fn name(&self) -> &'static str {
        match self {
            Kind::Paper(_) => "paper",
            Kind::Rotor(_) => "rotor",
            Kind::Tables => "tables",
            Kind::Faults => "faults",
        }
    }

    /// Whether `--controller` and `--backend` choose anything.
    pub fn takes_controller_options(&self) -> bool {
        matches!(self, Kind::Paper(_))
    }
}

/// One scenario.
#[derive(Debug, Clone, Copy)]
pub struct Entry {
    /// Name for `amb-rig run NAME`.
    pub name: &'static str,
    /// What it shows.
    pub description: &'static str,
    /// What it is.
    pub kind: Kind,
}
