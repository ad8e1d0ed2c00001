//! The nonlinear OF-MPC on the 1-DOF rig (the paper's Section 6 outlook,
//! [`amb_mpc::nonlinear`]): `fig7-nl`, Fig 7's load staircase run by the
//! paper's OF-MPC and by the nonlinear one side by side, `low-bias`, the
//! same staircase on the rig biased at 0.15 A and 0.10 A, and `fig3-nl`
//! and `fig5-nl`, Figs 3 and 5 with both controllers.

use std::fmt::Write;

use amb_plants::one_dof::OneDofParams;

use crate::config::RigConfig;
use crate::controller::ControllerKind;
use crate::entry::{Entry, Kind, PaperEntry};
use crate::error::RigError;
use crate::paper::{bias_staircase_run, disturbance_current_run, load_staircase, worst_offset};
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

/// Fig 3 (a 0.25 A disturbance-current step, noise-free and noisy) with
/// each controller.
fn fig3_nl(cfg: &RigConfig) -> Result<Scenario, RigError> {
    let mut runs = Vec::new();
    for &(name, kind) in &RUNS {
        for (noise, duration) in [(false, 0.6), (true, 1.6)] {
            let label = format!("{name} {}", if noise { "noisy" } else { "noise-free" });
            let mut run = disturbance_current_run(&label, cfg, 0.25, duration, noise)?;
            run.controller = Some(kind);
            runs.push(run);
        }
    }
    Ok(Scenario {
        name: "fig3-nl",
        description: ENTRIES[2].description,
        runs,
        plot: PlotLayout::Disturbance,
        overlay: None,
    })
}

/// Fig 5's bias staircase (the plant's bias 0.3-0.7 A, the designs at
/// 0.5 A, a constant load) with each controller.
fn fig5_nl(cfg: &RigConfig) -> Result<Scenario, RigError> {
    let runs = RUNS
        .iter()
        .map(|&(name, kind)| bias_staircase_run(cfg, name, kind, false))
        .collect::<Result<Vec<_>, RigError>>()?;
    Ok(Scenario {
        name: "fig5-nl",
        description: ENTRIES[3].description,
        runs,
        plot: PlotLayout::BiasSweep,
        overlay: None,
    })
}

fn fig3_nl_claims(_cfg: &RigConfig, r: &ScenarioReport) -> String {
    let find = |label: &str| r.levels.iter().find(|l| l.label == label);
    let mut s = String::new();
    for &(name, _) in &RUNS {
        let nf = find(&format!("i_d = 0.25 A ({name} noise-free)"));
        let noisy = find(&format!("i_d = 0.25 A ({name} noisy)"));
        let _ = writeln!(
            s,
            "| fig3-nl: {name}: null offset after the 0.25 A step, d_hat / (k_i i_d), RMS sensor vs estimate | about 0.06 s, consistent, 1.12 vs 0.79 um (the paper's OF-MPC) | {} s, {}, {} vs {} um |",
            nf.and_then(|l| l.settling_time_s).map_or("-".into(), |v| format!("{v:.3}")),
            nf.and_then(|l| l.estimation_ratio).map_or("-".into(), |v| format!("{v:.4}")),
            noisy.and_then(|l| l.rms_measured_m).map_or("-".into(), |v| format!("{:.2}", v * 1e6)),
            noisy.and_then(|l| l.rms_estimated_m).map_or("-".into(), |v| format!("{:.2}", v * 1e6)),
        );
    }
    s
}

fn fig5_nl_claims(_cfg: &RigConfig, r: &ScenarioReport) -> String {
    format!(
        "| fig5-nl: largest offset over the plant's bias 0.3-0.7 A (designs at 0.5 A), nonlinear / linear OF-MPC | compensated (the paper's OF-MPC) | {:.3} / {:.3} um |\n",
        worst_offset(r, "nonlinear:") * 1e6,
        worst_offset(r, "of-mpc:") * 1e6
    )
}

/// Plant biases of `low-bias` \[A\] (the paper's rig: 0.5 A).
pub const LOW_BIASES: [f64; 2] = [0.15, 0.10];

/// `p` at bias `i0` \[A\] with the factors eq (2) gives there (`k_i ~ i0`,
/// `k_q ~ i0^2`, [`OneDofParams::linearised_factors`]): both designs and
/// the plant of a `low-bias` run.
pub fn at_bias(p: &OneDofParams, i0: f64) -> OneDofParams {
    let (ki, kq) = p.linearised_factors(i0);
    OneDofParams {
        bias_current: i0,
        force_current_factor: ki,
        negative_stiffness: kq,
        ..*p
    }
}

/// The label of the `low-bias` run of `controller` at `bias` \[A\].
pub fn low_bias_label(controller: &str, bias: f64) -> String {
    format!("{controller} {bias} A")
}

fn low_bias(cfg: &RigConfig) -> Result<Scenario, RigError> {
    let mut runs = Vec::new();
    for &bias in &LOW_BIASES {
        for &(name, kind) in &RUNS {
            let label = low_bias_label(name, bias);
            let mut run = load_staircase(&label, Some(&label))?;
            run.controller = Some(kind);
            run.params = Some(at_bias(&cfg.params(), bias));
            runs.push(run);
        }
    }
    Ok(Scenario {
        name: "low-bias",
        description: ENTRIES[1].description,
        runs,
        plot: PlotLayout::LoadStaircase,
        overlay: None,
    })
}

fn low_bias_claims(cfg: &RigConfig, r: &ScenarioReport) -> String {
    let p = cfg.params();
    let loss = |i0: f64| i0 * i0 * p.coil_resistance;
    let mut s = String::new();
    for &bias in &LOW_BIASES {
        for &(name, _) in &RUNS {
            let label = low_bias_label(name, bias);
            let lv = levels(r, &label);
            let held = lv.iter().filter(|l| l.1.is_some()).count();
            let worst = lv.iter().filter_map(|l| l.1).fold(f64::INFINITY, f64::min);
            let offset = lv
                .iter()
                .filter_map(|l| l.2)
                .fold(0.0_f64, |a, o| a.max(o.abs()));
            let touchdown = r
                .touchdowns
                .iter()
                .find(|t| t.0 == label)
                .map_or("none".to_string(), |t| format!("at {:.3} s", t.1));
            let _ = writeln!(
                s,
                "| low-bias: {label}: levels held, smallest d_hat / F, largest offset, touchdown | (not in the paper) | {held} of 10, {:.1} %, {:.3} um, {touchdown} |",
                100.0 * worst,
                offset * 1e6
            );
        }
        let _ = writeln!(
            s,
            "| low-bias: bias copper loss per coil i0^2 R at {bias} A against the paper's 0.5 A | (not in the paper) | {:.1} mW against {:.1} mW ({:.0} %) |",
            1e3 * loss(bias),
            1e3 * loss(0.5),
            100.0 * loss(bias) / loss(0.5)
        );
    }
    s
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
pub const ENTRIES: [Entry; 4] = [
    Entry {
        name: "fig7-nl",
        description: "Fig 7's load staircase (2-20 N) run by the paper's OF-MPC and by the nonlinear OF-MPC (eq 2 in the prediction, extended Kalman filter, one real-time iteration a period): load estimate and offset at every level",
        kind: Kind::Paper(PaperEntry {
            build: fig7_nl,
            claims,
            notes: None,
        }),
    },
    Entry {
        name: "low-bias",
        description: "Fig 7's load staircase on the rig biased at 0.15 A and 0.10 A (copper loss 9 % and 4 % of the paper's 0.5 A), each design at the plant's bias: the OF-MPC and the nonlinear OF-MPC",
        kind: Kind::Paper(PaperEntry {
            build: low_bias,
            claims: low_bias_claims,
            notes: None,
        }),
    },
    Entry {
        name: "fig3-nl",
        description: "Fig 3's 0.25 A disturbance-current step (noise-free and noisy) run by the paper's OF-MPC and by the nonlinear OF-MPC: null-offset time, force estimate, noise RMS",
        kind: Kind::Paper(PaperEntry {
            build: fig3_nl,
            claims: fig3_nl_claims,
            notes: None,
        }),
    },
    Entry {
        name: "fig5-nl",
        description: "Fig 5's bias staircase (plant bias 0.3-0.7 A, designs at 0.5 A, a constant load) run by the paper's OF-MPC and by the nonlinear OF-MPC: the offset at every bias",
        kind: Kind::Paper(PaperEntry {
            build: fig5_nl,
            claims: fig5_nl_claims,
            notes: None,
        }),
    },
];
