//! Files a scenario writes (trace CSV, metrics JSON, plots) and the
//! console summary; the reproduction report.

pub mod bode;
pub mod campbell;
pub(crate) mod figure;
pub mod plot;
pub mod replay;
pub mod report;
mod staged;
pub mod sweep;
pub mod tables;
mod trace;

use std::fmt::Write;
use std::path::Path;

use crate::config::RigConfig;
use crate::error::RigError;
use crate::scenario::{Overlay, Scenario};
use crate::simulate::{FinishedRun, ScenarioReport};

pub use staged::Staged;
pub use trace::{row as trace_row, write_csv, HEADER as TRACE_HEADER};

/// An output error naming the file.
pub(crate) fn io_err(path: &Path, source: std::io::Error) -> RigError {
    RigError::Output {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `path` atomically: `write` fills a temporary file beside it
/// (same extension, so that format-by-extension writers work), which then
/// replaces `path` in one rename; a failed write leaves no partial file and
/// its error names `path`.
pub(crate) fn atomic(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), RigError>,
) -> Result<(), RigError> {
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let ext = path
        .extension()
        .map_or_else(String::new, |e| e.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.tmp-{}.{ext}", std::process::id()));
    let renamed = |e: RigError| match e {
        RigError::Output { source, .. } => RigError::Output {
            path: path.to_path_buf(),
            source,
        },
        RigError::Csv { source, .. } => RigError::Csv {
            path: path.to_path_buf(),
            source,
        },
        RigError::Plot { message, .. } => RigError::Plot {
            path: path.to_path_buf(),
            message,
        },
        other => other,
    };
    if let Err(e) = write(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(renamed(e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io_err(path, e)
    })
}

/// The file that marks a folder as amb-rig's output.
pub const OUTPUT_MARKER: &str = ".amb-rig-output";

/// Whether `dir` is an earlier amb-rig output: it has the
/// [`OUTPUT_MARKER`], it is a folder `reproduce` wrote (a scenario's or
/// `analysis`, directly in a folder that has the marker: the `out/fig5`
/// before `run fig5 --out out/fig5`), or it holds nothing but such outputs
/// (the `out/` of `run fig5 --out out/fig5` and `analyse --out out/an`,
/// before `reproduce`).
pub(super) fn is_earlier_output(dir: &Path) -> bool {
    let written_by_reproduce = || {
        let name = dir.file_name().and_then(|n| n.to_str());
        let ours = name.is_some_and(|n| n == "analysis" || crate::registry::names().contains(&n));
        ours && dir
            .parent()
            .is_some_and(|p| p.join(OUTPUT_MARKER).is_file())
    };
    if dir.join(OUTPUT_MARKER).is_file() || written_by_reproduce() {
        return true;
    }
    std::fs::read_dir(dir).is_ok_and(|entries| {
        let mut any = false;
        for e in entries {
            let Ok(e) = e else { return false };
            let p = e.path();
            if !(p.is_dir() && p.join(OUTPUT_MARKER).is_file()) {
                return false;
            }
            any = true;
        }
        any
    })
}

/// Prepares `dir` for a command's output. A new or empty folder is used as
/// it is; a folder that holds an earlier amb-rig output
/// (see `is_earlier_output`) is emptied first, so
/// results never mix; any other non-empty folder is refused unless
/// `force`, then written into as it is (and not marked, so that no later
/// run empties it).
pub fn prepare_out(dir: &Path, force: bool) -> Result<(), RigError> {
    let has_files = std::fs::read_dir(dir).is_ok_and(|mut d| d.next().is_some());
    if has_files {
        if is_earlier_output(dir) {
            std::fs::remove_dir_all(dir).map_err(|e| io_err(dir, e))?;
        } else if force {
            // someone else's folder: write into it, never mark it as ours
            // (a marked folder is emptied by the next run)
            return Ok(());
        } else {
            return Err(RigError::Unsupported(format!(
                "{} is not empty and holds no earlier amb-rig output; choose another --out or pass --force",
                dir.display()
            )));
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let marker = dir.join(OUTPUT_MARKER);
    std::fs::write(
        &marker,
        "written by amb-rig; the next amb-rig run into this folder empties it\n",
    )
    .map_err(|e| io_err(&marker, e))
}

/// Writes `text` to `path` atomically.
pub(crate) fn write_text(path: &Path, text: &str) -> Result<(), RigError> {
    atomic(path, |tmp| {
        std::fs::write(tmp, text).map_err(|e| io_err(tmp, e))
    })
}

/// A CSV error naming the file.
pub(crate) fn csv_err(path: &Path, source: csv::Error) -> RigError {
    RigError::Csv {
        path: path.to_path_buf(),
        source,
    }
}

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
