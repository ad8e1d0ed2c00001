//! A 1-DOF simulation scenario as data: its runs ([`RunSpec`]: controller,
//! schedules, noise, the levels to evaluate) and its plot layout. The
//! paper's scenarios are in [`crate::paper`].

use amb_mpc::OfMpcSpec;
use amb_plants::Schedule;

use crate::controller::ControllerKind;
use crate::metrics::LevelSpec;

/// One closed-loop run of a scenario.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// Label of the run, e.g. `"noise-free"`.
    pub label: String,
    /// Controller of this run (`None`: the one chosen on the command line).
    pub controller: Option<ControllerKind>,
    /// Duration \[s\].
    pub duration: f64,
    /// Reference \[m\] over time (constant in the paper's scenarios).
    pub reference: Schedule,
    /// The rotor starts at rest on the `-q` backup bearing (at `q =
    /// -clearance`) instead of the configuration's `[plant]
    /// initial_displacement`: its contacts until it first lifts off are
    /// the landed state, not a touchdown.
    pub starts_landed: bool,
    /// Disturbance current schedule \[A\].
    pub disturbance_current: Schedule,
    /// External force schedule \[N\].
    pub external_force: Schedule,
    /// Plant bias schedule \[A\] (`None`: the design bias).
    pub bias: Option<Schedule>,
    /// Sensor noise on.
    pub noise: bool,
    /// Levels to evaluate.
    pub levels: Vec<LevelSpec>,
    /// The controller is a bank of designs over
    /// [`crate::controller::BIAS_GRID`], switched on the plant's bias
    /// current ([`crate::controller::bias_scheduled`]).
    pub bias_scheduled: bool,
    /// The controller design of this run instead of the configuration's
    /// `[controller]` (e.g. with or without harmonic disturbance states).
    pub design: Option<OfMpcSpec>,
    /// The rig's parameters for this run, plant and designs alike,
    /// instead of the configuration's `[plant.params]` (e.g. another bias
    /// with the factors eq (2) gives there).
    pub params: Option<amb_plants::one_dof::OneDofParams>,
}

/// Which panels the plot of one run shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotLayout {
    /// Nominal vs estimated force, command, displacement (Figs 3-4).
    Disturbance,
    /// Displacement, estimated disturbance, plant bias (Fig. 5).
    BiasSweep,
    /// Applied vs estimated load, command, displacement, coil currents (Fig. 7).
    LoadStaircase,
}

/// A scenario: a name, what it reproduces, and its runs.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name for `amb-rig run NAME`.
    pub name: &'static str,
    /// What it reproduces.
    pub description: &'static str,
    /// The runs.
    pub runs: Vec<RunSpec>,
    /// The panels of each run's plot.
    pub plot: PlotLayout,
    /// Also draw the runs in one figure, and how.
    pub overlay: Option<Overlay>,
}

/// How the runs of a scenario share one figure (`<scenario>.png`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Overlay {
    /// Every run's force, displacement and command over each other
    /// (Fig. 4: the three amplitudes).
    Runs,
    /// Two runs, OF-MPC then plain MPC, panel by panel (Fig. 5).
    Controllers,
    /// Runs under a periodic load: the displacement over the whole run and
    /// the displacement and command over its last 50 ms.
    PeriodicLoad,
}
