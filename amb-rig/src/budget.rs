//! What a command will cost, counted before it starts, and the budget it
//! must fit.
//!
//! [`estimate`] counts the work a scenario does for a configuration: plant
//! integration steps (current-loop rate times substeps times simulated
//! time), controller periods (each costing `O(n^2)` in the `n = N nu`
//! decision variables, `O(n^3)` per interior-point iteration with
//! Clarabel), designs (`O(n^3)` each) and rapier substeps for the rotor,
//! and converts the counts to seconds with per-unit costs measured on the
//! reference machine (2 cores, x86_64; `BENCHMARKS.md`) rounded up. It also
//! counts the bytes of the traces and the condensed problems. A command
//! whose estimate exceeds its [`Budget`] is refused before it starts, with
//! the terms that dominate and the keys that set them.
//!
//! The active-set solve's iterations depend on how often the input bound
//! binds, which only the run knows (a horizon of 500 with `u_max = 0.3 A`
//! binds every period and takes 300 times its unconstrained time), so the
//! estimate is backed by a [`Deadline`] that the runs check every period:
//! a run still going at the end of the time budget stops with
//! [`RigError::Budget`].

use std::fmt::Write;

use crate::config::RigConfig;
use crate::controller::{BackendKind, ControllerKind};
use crate::entry::{Entry, Kind};
use crate::error::RigError;

pub use crate::deadline::{Budget, Deadline};

/// Per-unit costs on the reference machine, rounded up about twofold
/// (`cargo test --release -p amb-rig --test budget -- --ignored --nocapture`
/// prints the estimate beside the wall time of each scenario).
mod unit {
    /// One RK4 substep of the 1-DOF plant with its current loops \[s\].
    pub const ONE_DOF_SUBSTEP: f64 = 100e-9;
    /// Fixed cost of one controller period (estimator, targets) \[s\].
    pub const PERIOD: f64 = 600e-9;
    /// Per squared decision variable of one active-set period \[s\].
    pub const PERIOD_N2: f64 = 0.3e-9;
    /// Fixed cost of one Clarabel solve \[s\].
    pub const CLARABEL: f64 = 150e-6;
    /// Per cubed decision variable of one Clarabel solve \[s\] (about 20
    /// iterations of a dense factorisation).
    pub const CLARABEL_N3: f64 = 10e-9;
    /// Fixed cost of one nonlinear OF-MPC period (EKF, Newton target, the
    /// linear fallback beside it) \[s\] (`BENCHMARKS.md`: about 3 us of
    /// its 7 us at N = 12).
    pub const NONLINEAR_PERIOD: f64 = 3e-6;
    /// Per horizon step of a nonlinear period (one RK4 step with its
    /// sensitivities in the rollout) \[s\].
    pub const NONLINEAR_STEP: f64 = 150e-9;
    /// Per squared decision variable of a nonlinear period (condensing) \[s\].
    pub const NONLINEAR_N2: f64 = 10e-9;
    /// Per cubed decision variable of a nonlinear period (the Cholesky
    /// factor of the period's Hessian) \[s\].
    pub const NONLINEAR_N3: f64 = 0.2e-9;
    /// Fixed cost of one design (Riccati, Kalman, targets) \[s\].
    pub const DESIGN: f64 = 2e-3;
    /// Per cubed decision variable of one design (condensing, factors) \[s\].
    pub const DESIGN_N3: f64 = 1e-9;
    /// One current-loop period of one rotor axis \[s\].
    pub const ROTOR_AXIS_STEP: f64 = 100e-9;
    /// One rapier substep \[s\].
    pub const RAPIER_SUBSTEP: f64 = 0.4e-6;
    /// One linear stability point of the rotor: the plant model, the
    /// decentralised loop and the unbalance responses \[s\].
    pub const STABILITY_POINT: f64 = 2e-3;
    /// One centralised grid design's closed loop at one stability point
    /// (28 eigenvalues) \[s\].
    pub const STABILITY_LOOP: f64 = 200e-6;
    /// Bytes per recorded period of a 1-DOF run (sample, solve time).
    pub const ONE_DOF_SAMPLE: f64 = 104.0;
    /// Bytes per recorded period of a rotor run.
    pub const ROTOR_SAMPLE: f64 = 400.0;
    /// Bytes per squared decision variable of one condensed problem.
    pub const DESIGN_N2: f64 = 64.0;
}

/// One term of an estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// What is counted, e.g. `plant steps`.
    pub what: String,
    /// The keys that set it.
    pub keys: &'static str,
    /// Its time \[s\].
    pub seconds: f64,
    /// Its memory \[bytes\].
    pub bytes: f64,
}

/// The cost of a command, term by term.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Estimate {
    /// The terms.
    pub terms: Vec<Term>,
}

impl Estimate {
    /// Total time \[s\].
    pub fn seconds(&self) -> f64 {
        self.terms.iter().map(|t| t.seconds).sum()
    }

    /// Peak memory \[bytes\] (every term is held at once: conservative).
    pub fn bytes(&self) -> f64 {
        self.terms.iter().map(|t| t.bytes).sum()
    }

    fn add(&mut self, what: String, keys: &'static str, seconds: f64, bytes: f64) {
        self.terms.push(Term {
            what,
            keys,
            seconds,
            bytes,
        });
    }

    fn extend(&mut self, other: Estimate) {
        self.terms.extend(other.terms);
    }

    /// Refuses the command if it exceeds `budget`, naming the largest
    /// terms and their keys.
    pub fn check(&self, budget: &Budget) -> Result<(), RigError> {
        let (s, b) = (self.seconds(), self.bytes());
        if s <= budget.seconds && b <= budget.bytes {
            return Ok(());
        }
        let mut terms = self.terms.clone();
        let by_time = s > budget.seconds;
        terms.sort_by(|x, y| {
            let (a, c) = if by_time {
                (x.seconds, y.seconds)
            } else {
                (x.bytes, y.bytes)
            };
            c.total_cmp(&a)
        });
        let mut text = if by_time {
            format!(
                "estimated {} (budget {}; --time-budget raises it)",
                seconds(s),
                seconds(budget.seconds)
            )
        } else {
            format!(
                "estimated {} of memory (budget {})",
                bytes(b),
                bytes(budget.bytes)
            )
        };
        for t in terms.iter().take(3) {
            let _ = write!(
                text,
                "; {} {} from {}",
                t.what,
                if by_time {
                    seconds(t.seconds)
                } else {
                    bytes(t.bytes)
                },
                t.keys
            );
        }
        Err(RigError::Budget(text))
    }
}

fn seconds(s: f64) -> String {
    if s < 1e-3 {
        format!("{s:.2e} s")
    } else if s < 1.0 {
        // a 0.01 s budget is not "0.0 s"
        format!("{s:.3} s")
    } else if s < 120.0 {
        format!("{s:.1} s")
    } else if s < 7200.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

fn bytes(b: f64) -> String {
    format!("{:.2} GiB", b / (1024.0 * 1024.0 * 1024.0))
}

/// Decision variables of the 1-DOF design and of the rotor's centralised
/// design (four inputs).
fn decision_variables(cfg: &RigConfig, nu: usize) -> f64 {
    (cfg.controller.horizon * nu) as f64
}

fn design_terms(e: &mut Estimate, what: &str, designs: f64, n: f64) {
    e.add(
        format!("{designs} {what} designs of {n} variables"),
        "controller.horizon",
        designs * (unit::DESIGN + unit::DESIGN_N3 * n.powi(3)),
        unit::DESIGN_N2 * n * n,
    );
}

/// One 1-DOF closed-loop run of `duration` \[s\] with controller `kind`.
fn one_dof_run(
    cfg: &RigConfig,
    duration: f64,
    backend: BackendKind,
    kind: ControllerKind,
) -> Estimate {
    let mut e = Estimate::default();
    let ts = cfg.controller.ts;
    let periods = (duration / ts).ceil();
    let steps = duration * cfg.plant.current_loop.rate_hz * cfg.plant.substeps as f64;
    e.add(
        format!("{steps:.2e} plant substeps"),
        "plant.current_loop.rate_hz, plant.substeps",
        steps * unit::ONE_DOF_SUBSTEP,
        0.0,
    );
    let n = decision_variables(cfg, 1);
    let per_period = match (kind, backend) {
        (ControllerKind::Nonlinear, _) => {
            unit::NONLINEAR_PERIOD
                + unit::NONLINEAR_STEP * n
                + unit::NONLINEAR_N2 * n * n
                + unit::NONLINEAR_N3 * n.powi(3)
        }
        (_, BackendKind::Fast) => unit::PERIOD + unit::PERIOD_N2 * n * n,
        (_, BackendKind::Clarabel) => unit::CLARABEL + unit::CLARABEL_N3 * n.powi(3),
    };
    e.add(
        format!("{periods:.2e} controller periods"),
        match (kind, backend) {
            (ControllerKind::Nonlinear, _) => {
                "controller.ts, controller.horizon, the nonlinear controller"
            }
            (_, BackendKind::Fast) => "controller.ts, controller.horizon",
            (_, BackendKind::Clarabel) => "controller.ts, controller.horizon, --backend clarabel",
        },
        periods * per_period,
        periods * unit::ONE_DOF_SAMPLE,
    );
    design_terms(&mut e, "controller", 1.0, n);
    e
}

/// One rotor run of `duration` \[s\] with a top speed of `rpm`.
fn rotor_run(cfg: &RigConfig, duration: f64, rpm: f64) -> Estimate {
    let mut e = Estimate::default();
    let p = &cfg.rotor.plant;
    let rate = p.current_loop.rate_hz;
    let loop_steps = duration * rate;
    e.add(
        format!("{loop_steps:.2e} current-loop periods of 4 axes"),
        "rotor.plant.current_loop.rate_hz",
        4.0 * loop_steps * unit::ROTOR_AXIS_STEP,
        0.0,
    );
    let physics_dt = p.physics_step_periods as f64 / rate;
    let omega = amb_rotor::rpm_to_rad_s(rpm.abs());
    let substeps = (omega * physics_dt / p.max_substep_spin_angle)
        .ceil()
        .clamp(p.solver_iterations as f64, 256.0);
    let physics = duration / physics_dt * substeps;
    e.add(
        format!("{physics:.2e} rapier substeps"),
        "rotor.plant.physics_step_periods, solver_iterations, max_substep_spin_angle",
        physics * unit::RAPIER_SUBSTEP,
        0.0,
    );
    let periods = (duration / cfg.controller.ts).ceil();
    let n = decision_variables(cfg, 4);
    e.add(
        format!("{periods:.2e} controller periods"),
        "controller.ts, controller.horizon",
        periods * (4.0 * unit::PERIOD + unit::PERIOD_N2 * n * n),
        periods * unit::ROTOR_SAMPLE,
    );
    e
}

/// The cost of running `entry` on `cfg` with controller `kind` (where a
/// run does not name its own) and `backend`.
pub fn estimate(
    cfg: &RigConfig,
    entry: &Entry,
    kind: ControllerKind,
    backend: BackendKind,
) -> Result<Estimate, RigError> {
    let mut e = Estimate::default();
    match entry.kind {
        Kind::Paper(p) => {
            for run in (p.build)(cfg)?.runs {
                let k = run.controller.unwrap_or(kind);
                e.extend(one_dof_run(cfg, run.duration, backend, k));
            }
        }
        Kind::Faults => {
            for _ in 0..crate::faults::CASES {
                e.extend(one_dof_run(
                    cfg,
                    crate::faults::DURATION,
                    BackendKind::Fast,
                    ControllerKind::OfMpc,
                ));
            }
        }
        Kind::Tables => design_terms(&mut e, "Table 2-3", 2.0, decision_variables(cfg, 1)),
        Kind::Rotor(setup) => {
            let s = setup(cfg)?;
            let rpm = s.runup.map_or(cfg.rotor.speed_rpm, |(_, top)| {
                top.abs().max(cfg.rotor.speed_rpm.abs())
            });
            // two architectures, the centralised design and its three
            // unbalance-compensation modes (each a grid of designs), or it
            // and its runout rejection
            let (runs, grids) = match (s.synchronous, s.runout) {
                (true, _) => (4, 4.0),
                (false, true) => (2, 2.0),
                (false, false) => (2, 1.0),
            };
            for _ in 0..runs {
                e.extend(rotor_run(cfg, s.duration, rpm));
            }
            let grid = cfg.rotor.speed_grid_rpm.len() as f64;
            let n = decision_variables(cfg, 4);
            e.add(
                format!("{} centralised designs of {n} variables", grids * grid),
                "rotor.speed_grid_rpm, controller.horizon",
                grids * grid * (unit::DESIGN + unit::DESIGN_N3 * n.powi(3)),
                grid * unit::DESIGN_N2 * n * n,
            );
            if let Some((_, top)) = s.runup {
                // the linear sweep every 500 rpm up to the top speed: every
                // grid design (made again) closed with the rotor at each point
                let points = (top / 500.0).ceil().max(0.0) + 1.0;
                e.add(
                    format!("{points} stability points x {grid} grid designs"),
                    "rotor.runup_speed_rpm, rotor.speed_grid_rpm, controller.horizon",
                    points * (unit::STABILITY_POINT + grid * unit::STABILITY_LOOP)
                        + (grid + 1.0) * (unit::DESIGN + unit::DESIGN_N3 * n.powi(3)),
                    0.0,
                );
            }
        }
    }
    Ok(e)
}
