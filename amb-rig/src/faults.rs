//! `amb-rig run faults`: sensor, solver and actuator faults on the 1-DOF
//! rig, each reported as recovered or touchdown with its peak displacement
//! and time to recover.

use amb_core::traits::{MpcBackend, SolveOutcome, SolveStatus, Target};
use amb_core::Dims;
use amb_plants::one_dof::{SensorFault, SensorFaultKind};
use amb_plants::Schedule;
use nalgebra::DVector;
use serde::Serialize;

use crate::config::RigConfig;
use crate::controller::{self, ControllerKind};
use crate::error::RigError;
use crate::metrics::SETTLING_BAND;
use crate::runner::run_named;

/// A backend that fails in a window of periods (to exercise the fallback).
pub struct FailingBackend<B> {
    inner: B,
    fail_from: usize,
    fail_to: usize,
    calls: usize,
}

impl<B: MpcBackend> FailingBackend<B> {
    /// Fails on calls `fail_from..fail_to` (0-based), otherwise delegates.
    pub fn new(inner: B, fail_from: usize, fail_to: usize) -> Self {
        Self {
            inner,
            fail_from,
            fail_to,
            calls: 0,
        }
    }
}

impl<B: MpcBackend> MpcBackend for FailingBackend<B> {
    fn dims(&self) -> Dims {
        self.inner.dims()
    }
    fn sample_time(&self) -> Option<f64> {
        self.inner.sample_time()
    }
    fn solve(
        &mut self,
        x: &DVector<f64>,
        d: &DVector<f64>,
        t: &Target,
        u: &mut DVector<f64>,
    ) -> SolveStatus {
        let k = self.calls;
        self.calls += 1;
        if (self.fail_from..self.fail_to).contains(&k) {
            u.fill(f64::NAN);
            return SolveStatus {
                outcome: SolveOutcome::Failed,
                iterations: 0,
            };
        }
        self.inner.solve(x, d, t, u)
    }
}

/// The outcome of one fault case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FaultResult {
    /// The case.
    pub name: String,
    /// `"recovered"`, `"touchdown"` or `"diverged"` (the plant state became
    /// non-finite).
    pub outcome: String,
    /// Expected by physics: `true` where the loop can survive the fault.
    pub survivable: bool,
    /// Largest |q| from the fault's start \[m\].
    pub peak_displacement_m: f64,
    /// From the end of the fault until |q| stays within 5 um \[s\]
    /// (`null` after a touchdown or if it never settles).
    pub time_to_recover_s: Option<f64>,
    /// Time of the touchdown \[s\], if any.
    pub touchdown_at_s: Option<f64>,
    /// No NaN or infinity reached `u`, `x_hat` or `d_hat`.
    pub finite_throughout: bool,
}

const T_FAULT: f64 = 0.2;
/// Duration of every fault case's run \[s\].
pub const DURATION: f64 = 0.7;
/// Number of fault cases.
pub const CASES: usize = 9;

fn sensor(kind: SensorFaultKind, length: f64) -> Vec<SensorFault> {
    vec![SensorFault {
        start: T_FAULT,
        end: T_FAULT + length,
        kind,
    }]
}

/// One fault case: what is broken, whether the loop can survive it, and how.
struct Case {
    /// Shown in the table.
    name: &'static str,
    /// Expected by physics: the loop can survive this fault.
    survivable: bool,
    /// End of the fault \[s\] (recovery is timed from here).
    fault_end: f64,
    /// How the plant is broken.
    modify: Box<dyn Fn(&mut amb_plants::one_dof::OneDofConfig)>,
    /// A window `[from, to)` \[s\] in which the MPC solve fails.
    failing_solver: Option<(f64, f64)>,
}

/// Runs every fault case.
pub fn run_all(cfg: &RigConfig) -> Result<Vec<FaultResult>, RigError> {
    let ts = cfg.controller.ts;
    let load = Schedule::step_at(0.05, 0.0, 3.0)?; // a 3 N load throughout
    let mut out = Vec::new();
    let cases: Vec<Case> = vec![
        Case {
            name: "sensor NaN burst (1 ms)",
            survivable: true,
            fault_end: T_FAULT + 1e-3,
            modify: Box::new(|p| p.sensor_faults = sensor(SensorFaultKind::NonFinite, 1e-3)),
            failing_solver: None,
        },
        Case {
            name: "sensor dropout (20 ms)",
            survivable: true,
            fault_end: T_FAULT + 20e-3,
            modify: Box::new(|p| p.sensor_faults = sensor(SensorFaultKind::NonFinite, 20e-3)),
            failing_solver: None,
        },
        Case {
            name: "stuck sensor (10 ms)",
            survivable: true,
            fault_end: T_FAULT + 10e-3,
            modify: Box::new(|p| p.sensor_faults = sensor(SensorFaultKind::Stuck, 10e-3)),
            failing_solver: None,
        },
        Case {
            name: "spike beyond the air gap (1 sample)",
            survivable: true,
            fault_end: T_FAULT + ts,
            modify: Box::new(move |p| p.sensor_faults = sensor(SensorFaultKind::Spike(1e-3), ts)),
            failing_solver: None,
        },
        Case {
            name: "solver failure (50 ms, LQ fallback)",
            survivable: true,
            fault_end: T_FAULT + 50e-3,
            modify: Box::new(|_| {}),
            failing_solver: Some((T_FAULT, T_FAULT + 50e-3)),
        },
        Case {
            name: "amplifier saturation (6 V bus, 0.3 A disturbance step)",
            survivable: true,
            fault_end: T_FAULT,
            modify: Box::new(|p| {
                p.current_loop.v_max = 6.0;
                p.disturbance_current =
                    Schedule::step_at(T_FAULT, 0.0, 0.3).expect("valid schedule");
            }),
            failing_solver: None,
        },
        Case {
            name: "bias current drift 0.5 -> 0.35 A",
            survivable: true,
            fault_end: T_FAULT + 0.3,
            modify: Box::new(|p| {
                let steps = (1..=15)
                    .map(|k| (T_FAULT + 0.02 * k as f64, 0.5 - 0.01 * k as f64))
                    .collect();
                p.bias_schedule = Some(Schedule::steps(0.5, steps).expect("valid schedule"));
            }),
            failing_solver: None,
        },
        // the load pushes towards +q: the -q magnet alone can still hold it ...
        Case {
            name: "coil open-circuit (+q magnet, the one the load relieves)",
            survivable: true,
            fault_end: T_FAULT,
            modify: Box::new(|p| p.open_coil = Some((0, T_FAULT))),
            failing_solver: None,
        },
        // ... but nothing can pull against the load when the -q magnet is open
        Case {
            name: "coil open-circuit (-q magnet, the one holding the load)",
            survivable: false,
            fault_end: T_FAULT,
            modify: Box::new(|p| p.open_coil = Some((1, T_FAULT))),
            failing_solver: None,
        },
    ];
    debug_assert_eq!(cases.len(), CASES, "faults::CASES counts the cases");
    for Case {
        name,
        survivable,
        fault_end,
        modify,
        failing_solver: failing,
    } in cases
    {
        let mut plant = cfg.one_dof_config();
        plant.external_force = load.clone();
        modify(&mut plant);
        let label = format!("faults/{name}");
        let result = match failing {
            Some((a, b)) => {
                let design = controller::design(cfg, ControllerKind::OfMpc)?;
                let backend = FailingBackend::new(
                    design.mpc.active_set_backend()?,
                    (a / ts) as usize,
                    (b / ts) as usize,
                );
                let mut ctl = design.controller_with(backend)?;
                run_named(&label, &mut ctl, plant, ts, DURATION, 0.0)?
            }
            None => {
                let mut ctl = controller::build(
                    cfg,
                    ControllerKind::OfMpc,
                    crate::controller::BackendKind::Fast,
                )?;
                run_named(&label, &mut ctl, plant, ts, DURATION, 0.0)?
            }
        };
        let s = &result.samples;
        let after: Vec<_> = s.iter().filter(|x| x.t >= T_FAULT).collect();
        let peak = after.iter().map(|x| x.q.abs()).fold(0.0, f64::max);
        // the controller's signals and the plant's state
        let finite = result.diverged_at.is_none()
            && s.iter().all(|x| {
                [x.u, x.q_hat, x.v_hat, x.d_hat, x.q, x.i1, x.i2]
                    .iter()
                    .all(|v| v.is_finite())
            });
        let time_to_recover_s = if result.touchdown_at.is_some() || result.diverged_at.is_some() {
            None
        } else {
            let last_out = s
                .iter()
                .rposition(|x| x.t >= fault_end && x.q.abs() > SETTLING_BAND);
            match last_out {
                None => Some(0.0),
                Some(i) if i + 1 < s.len() => Some(s[i + 1].t - fault_end),
                Some(_) => None,
            }
        };
        out.push(FaultResult {
            name: name.into(),
            outcome: if result.diverged_at.is_some() {
                "diverged"
            } else if result.touchdown_at.is_some() {
                "touchdown"
            } else {
                "recovered"
            }
            .into(),
            survivable,
            peak_displacement_m: peak,
            time_to_recover_s,
            touchdown_at_s: result.touchdown_at,
            finite_throughout: finite,
        });
    }
    Ok(out)
}

/// Markdown table of the results.
pub fn table(results: &[FaultResult]) -> String {
    use std::fmt::Write;
    let mut s = String::from("| fault (at 0.2 s, 3 N load) | outcome | peak abs q [um] | time to recover [s] | finite |\n|---|---|---|---|---|\n");
    for r in results {
        let _ = writeln!(
            s,
            "| {} | {}{} | {:.1} | {} | {} |",
            r.name,
            r.outcome,
            r.touchdown_at_s
                .map_or(String::new(), |t| format!(" at {t:.3} s")),
            r.peak_displacement_m * 1e6,
            r.time_to_recover_s
                .map_or("-".into(), |t| format!("{t:.3}")),
            if r.finite_throughout { "yes" } else { "NO" }
        );
    }
    s
}
