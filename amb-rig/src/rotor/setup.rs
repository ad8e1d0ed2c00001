//! What a rotor scenario runs ([`RotorSetup`]), and the times every rotor
//! scenario shares.

use amb_plants::rotor::RotorAmbConfig;

/// What a rotor scenario runs: every one starts at rest on the backup
/// bearings and lifts off along a reference ramp; then its own events.
#[derive(Debug, Clone)]
pub struct RotorSetup {
    /// The plant with the scenario's loads and spin command.
    pub plant: RotorAmbConfig,
    /// Duration \[s\].
    pub duration: f64,
    /// Run-up: its start \[s\] and top speed \[rpm\] (speed bins and the
    /// stability sweep).
    pub runup: Option<(f64, f64)>,
    /// Label of a window from 0.3 s after the load step to the end.
    pub load_window: Option<String>,
    /// Run on the finite-element rotor with the rigid-model and the
    /// flexible-model designs ([`amb_rotor::flexible`]) instead of the rigid
    /// rotor with both architectures.
    pub flexible: bool,
    /// Run the centralised design beside its unbalance-compensation modes
    /// ([`amb_rotor::SynchronousMode::ACTIVE`]) instead of both
    /// architectures, with the 1x currents and forces per speed bin (with
    /// `flexible`: the flexible-model design beside its current-free
    /// compensation).
    pub synchronous: bool,
    /// Run the centralised design beside its runout rejection
    /// ([`super::runout`]), with the 1x and 2x parts per speed bin or over
    /// the last [`super::scenario::RUNOUT_WINDOW`] s.
    pub runout: bool,
}

/// Lift-off reference ramp duration \[s\].
pub const LIFT_RAMP: f64 = 0.1;
/// Time the load step or the run-up starts \[s\].
pub const SETTLED: f64 = 0.4;
