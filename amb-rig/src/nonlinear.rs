//! The nonlinear OF-MPC on the 1-DOF rig (the paper's Section 6 outlook,
//! [`amb_mpc::nonlinear`]): `fig7-nl`, Fig 7's load staircase run by the
//! paper's OF-MPC and by the nonlinear one side by side.

use std::fmt::Write;

use crate::config::RigConfig;
use crate::controller::ControllerKind;
use crate::entry::{Entry, Kind, PaperEntry};
use crate::error::RigError;
use crate::paper::load_staircase;
use crate::scenario::{PlotLayout, Scenario};
use crate::simulate::ScenarioReport;

/// The two runs of `fig7-nl`, in order.
pub const RUNS: [(&str, ControllerKind); 2] = [
    ("of-mpc", ControllerKind::OfMpc),
    ("nonlinear", ControllerKind::Nonlinear),
];

fn fig7_nl(_cfg: &RigConfig) -> Result<Scenario, RigError> {
    let runs = RUNS
        .iter()
        .map(|&(label, kind)| {
            let mut run = load_staircase(label, Some(label))?;
            run.controller = Some(kind);
            Ok(run)
        })
        .collect::<Result<Vec<_>, RigError>>()?;
    Ok(Scenario {
        name: "fig7-nl",
        description: ENTRIES[0].description,
        runs,
        plot: PlotLayout::LoadStaircase,
        overlay: None,
    })
}

/// `(load [N], d_hat / F, steady offset [m])` of each loaded level of run
/// `run` of a `fig7-nl` report.
pub fn levels(r: &ScenarioReport, run: &str) -> Vec<(f64, Option<f64>, Option<f64>)> {
    r.levels
        .iter()
        .filter(|l| l.label.starts_with(&format!("{run}:")))
        .filter_map(|l| Some((l.d_applied_n?, l.estimation_ratio, l.steady_offset_m)))
        .collect()
}

fn claims(_cfg: &RigConfig, r: &ScenarioReport) -> String {
    let (lin, nl) = (levels(r, RUNS[0].0), levels(r, RUNS[1].0));
    let pct = |v: Option<f64>| v.map_or("-".into(), |v| format!("{:.1} %", 100.0 * v));
    let um = |v: Option<f64>| v.map_or("-".into(), |v| format!("{:.3}", v * 1e6));
    let mut s = String::new();
    let worst = |v: &[(f64, Option<f64>, Option<f64>)]| {
        v.iter().filter_map(|l| l.1).fold(f64::INFINITY, f64::min)
    };
    let _ = writeln!(
        s,
        "| fig7-nl: smallest load estimate d_hat / F over the levels, nonlinear / linear OF-MPC | >= 99 % (issue 30; not in the paper) | {:.1} / {:.1} % |",
        100.0 * worst(&nl),
        100.0 * worst(&lin)
    );
    for ((f, rl, ol), (_, rn, on)) in lin.iter().zip(&nl) {
        let _ = writeln!(
            s,
            "| fig7-nl: F = {f} N: d_hat / F and offset [um], nonlinear / linear | | {} / {}, {} / {} |",
            pct(*rn),
            pct(*rl),
            um(*on),
            um(*ol)
        );
    }
    s
}

/// The nonlinear controller's scenarios of the 1-DOF rig.
pub const ENTRIES: [Entry; 1] = [Entry {
    name: "fig7-nl",
    description: "Fig 7's load staircase (2-20 N) run by the paper's OF-MPC and by the nonlinear OF-MPC (eq 2 in the prediction, extended Kalman filter, one real-time iteration a period): load estimate and offset at every level",
    kind: Kind::Paper(PaperEntry {
        build: fig7_nl,
        claims,
        notes: None,
    }),
}];
