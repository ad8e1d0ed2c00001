//! Files a scenario writes (trace CSV, metrics JSON, plots) and the
//! console summary; the reproduction report.

pub mod bode;
pub mod campbell;
pub mod certify;
pub(crate) mod figure;
pub mod plot;
pub mod replay;
pub mod report;
pub mod sil;
pub mod staged;
pub mod sweep;
pub mod tables;
mod trace;

use std::fmt::Write;
use std::path::Path;

use crate::config::RigConfig;
use crate::error::RigError;
use crate::scenario::{Overlay, Scenario};
use crate::simulate::{FinishedRun, ScenarioReport};

pub use crate::io::{atomic, csv_err, io_err, write_text};
pub use staged::{prepare_out, Staged, OUTPUT_MARKER};
pub use trace::{row as trace_row, write_csv, HEADER as TRACE_HEADER};

/// File-name stem of a run: `fig3_noise-free`.
pub fn run_stem(scenario: &str, run: &FinishedRun) -> String {
    let label: String = run
        .spec
        .label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{scenario}_{label}")
}

/// Writes `dir/<scenario>_<run>.csv`, `.png` and `.svg` for every run,
/// and `dir/<scenario>.png` (and `.svg`) with the runs overlaid where the
/// scenario asks for it (Figs 4 and 5).
pub fn write_scenario(
    dir: &Path,
    cfg: &RigConfig,
    scenario: &Scenario,
    runs: &[FinishedRun],
) -> Result<(), RigError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    for run in runs {
        let stem = run_stem(scenario.name, run);
        write_csv(&dir.join(format!("{stem}.csv")), &run.result.samples)?;
        plot::plot_run(&dir.join(format!("{stem}.png")), scenario, cfg, run)?;
    }
    let path = dir.join(format!("{}.png", scenario.name));
    match (scenario.overlay, runs) {
        (Some(Overlay::Controllers), [of, plain]) => plot::plot_fig5(&path, cfg, of, plain)?,
        (Some(Overlay::Runs), runs) if !runs.is_empty() => plot::plot_fig4(&path, cfg, runs)?,
        (Some(Overlay::PeriodicLoad), runs) if !runs.is_empty() => plot::plot_periodic_load(
            &path,
            &format!("{}: the runs under a periodic load", scenario.name),
            runs,
        )?,
        _ => {}
    }
    Ok(())
}

fn fmt_opt(v: Option<f64>, scale: f64, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{:.*}", digits, x * scale))
}

/// A markdown table of the levels.
pub fn levels_table(report: &ScenarioReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| level | settling [s] | offset [um] | peak [um] | d_hat [N] | applied [N] | ratio | RMS y [um] | RMS q_hat [um] | max abs u [A] | steady i_c [A] |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    for l in &report.levels {
        if let Some(why) = &l.ended {
            // no figure in place of a figure of a run that did not finish
            let _ = writeln!(
                s,
                "| {} | {why}: no figures | | | | {} | | | | | |",
                l.label,
                fmt_opt(l.d_applied_n, 1.0, 3)
            );
            continue;
        }
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            l.label,
            fmt_opt(l.settling_time_s, 1.0, 3),
            fmt_opt(l.steady_offset_m, 1e6, 3),
            fmt_opt(l.peak_displacement_m, 1e6, 1),
            fmt_opt(l.d_hat_n, 1.0, 3),
            fmt_opt(l.d_applied_n, 1.0, 3),
            fmt_opt(l.estimation_ratio, 1.0, 3),
            fmt_opt(l.rms_measured_m, 1e6, 2),
            fmt_opt(l.rms_estimated_m, 1e6, 2),
            fmt_opt(l.max_abs_u_a, 1.0, 3),
            fmt_opt(l.steady_control_current_a, 1.0, 3),
        );
    }
    let tones: Vec<_> = report
        .levels
        .iter()
        .filter(|l| l.tone_displacement_m.is_some() || l.tone_current_a.is_some())
        .collect();
    if !tones.is_empty() {
        let _ = writeln!(
            s,
            "\n| level | periodic load: displacement amplitude [um] | command amplitude [A] |"
        );
        let _ = writeln!(s, "|---|---|---|");
        for l in tones {
            let _ = writeln!(
                s,
                "| {} | {} | {} |",
                l.label,
                fmt_opt(l.tone_displacement_m, 1e6, 4),
                fmt_opt(l.tone_current_a, 1.0, 4),
            );
        }
    }
    s
}

/// The console summary of a scenario.
pub fn summary(sc: &Scenario, report: &ScenarioReport) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "\n## {} — {}\n", sc.name, sc.description);
    let _ = writeln!(
        s,
        "controller {}, backend {}, run time {}, Ts = {} s\n",
        report.controller, report.backend, report.runtime, report.ts_s
    );
    s.push_str(&levels_table(report));
    let _ = writeln!(
        s,
        "\ncontroller period: median {:.2} us, max {:.1} us; real-time factor {:.0}",
        report.solve_time_us.median, report.solve_time_us.max, report.real_time_factor
    );
    for (run, t) in &report.touchdowns {
        let _ = writeln!(
            s,
            "TOUCHDOWN in run '{run}' at t = {t:.4} s (the run ended there)"
        );
    }
    for (run, t) in &report.divergences {
        let _ = writeln!(
            s,
            "DIVERGED in run '{run}' at t = {t:.4} s: the plant state became non-finite, the configuration is outside the model's range (the run ended there)"
        );
    }
    s
}

fn opt(v: Option<f64>, unit: &str) -> String {
    v.map_or("none".into(), |x| format!("{x:.2} {unit}"))
}

/// The console summary of `amb-rig analyse`.
pub fn analysis_summary(a: &amb_analysis::one_dof::AnalysisReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Loop analysis of the OF-MPC design at Ts = {} s (unconstrained, as an LTI compensator):",
        a.ts_s
    );
    let _ = writeln!(
        s,
        "  peak |S| = {:.3} ({:.2} dB) at {:.0} Hz: zone {} (limits A/B {}, B/C {}, C/D {})",
        a.peak_sensitivity,
        a.peak_sensitivity_db,
        a.peak_frequency_hz,
        a.zone,
        a.zone_limits[0],
        a.zone_limits[1],
        a.zone_limits[2]
    );
    let _ = writeln!(
        s,
        "  gain margin {}, lower gain margin {}, phase margin {} at {}",
        opt(a.gain_margin_db, "dB"),
        opt(a.lower_gain_margin_db, "dB"),
        opt(a.phase_margin_deg, "deg"),
        opt(a.crossover_hz, "Hz")
    );
    let _ = writeln!(
        s,
        "  closed-loop spectral radius {:.5}",
        a.closed_loop_radius
    );
    let _ = writeln!(
        s,
        "  sine injection at the sensor output of the nonlinear rig:"
    );
    for p in &a.injection {
        let _ = writeln!(
            s,
            "    {:8.1} Hz: measured {:7.2} dB, analytic {:7.2} dB",
            p.f_hz, p.measured_db, p.analytic_db
        );
    }
    let _ = writeln!(
        s,
        "  largest deviation away from the peak: {:.2} dB",
        a.injection_max_deviation_db
    );
    s
}
