//! Files a rotor scenario writes: a trace CSV and plots per architecture
//! (time traces, orbits at both bearings), the run-up's unbalance response
//! and stability against speed (the JSON result is written by the
//! registry).

use std::path::Path;

use core::f64::consts::PI;

use amb_analysis::flexible_stability::{FlexLoop, CONTROLLERS};
use amb_analysis::rotor_stability::{LoopFigures, StabilityPoint};

use super::run::RotorSample;
use super::scenario::{FinishedRotorRun, RotorReport};
use crate::error::RigError;
use crate::io::{csv_err, io_err};
use crate::output::figure::{
    self, Figure, Line, Mark, Panel, Stroke, BLUE, GREEN, GREY, ORANGE, PURPLE, RED,
};

/// Column names of the rotor trace CSV (units in the names).
pub const HEADER: [&str; 26] = [
    "t_s",
    "xa_m",
    "xb_m",
    "ya_m",
    "yb_m",
    "xa_hat_m",
    "xb_hat_m",
    "ya_hat_m",
    "yb_hat_m",
    "d_xa_hat_n",
    "d_xb_hat_n",
    "d_ya_hat_n",
    "d_yb_hat_n",
    "u_xa_a",
    "u_xb_a",
    "u_ya_a",
    "u_yb_a",
    "f_xa_n",
    "f_xb_n",
    "f_ya_n",
    "f_yb_n",
    "spin_rad_per_s",
    "contact_a",
    "contact_b",
    "grid_index",
    "spin_rpm",
];

/// Writes the trace as CSV.
pub fn write_csv(path: &Path, samples: &[RotorSample]) -> Result<(), RigError> {
    crate::io::atomic(path, |tmp| write_csv_to(tmp, samples))
}

/// One sample as the columns of [`HEADER`] (SI units as named there; the
/// contact flags 0 or 1, the grid index a whole number).
pub fn row(s: &RotorSample) -> [f64; 26] {
    let mut r = [0.0; 26];
    r[0] = s.t;
    for (g, group) in [&s.s, &s.s_hat, &s.d_hat, &s.u, &s.f_ext]
        .iter()
        .enumerate()
    {
        r[1 + 4 * g..5 + 4 * g].copy_from_slice(&group[..]);
    }
    r[21] = s.spin;
    r[22] = f64::from(u8::from(s.contact[0]));
    r[23] = f64::from(u8::from(s.contact[1]));
    r[24] = s.grid_index as f64;
    r[25] = s.spin * 30.0 / PI;
    r
}

fn write_csv_to(path: &Path, samples: &[RotorSample]) -> Result<(), RigError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| csv_err(path, e))?;
    w.write_record(HEADER).map_err(|e| csv_err(path, e))?;
    for s in samples {
        let v = row(s);
        let mut cells: Vec<String> = v[..22].iter().map(|&x| crate::io::csv_number(x)).collect();
        cells.push(u8::from(s.contact[0]).to_string());
        cells.push(u8::from(s.contact[1]).to_string());
        cells.push(s.grid_index.to_string());
        cells.push(format!("{:.1}", v[25]));
        w.write_record(&cells).map_err(|e| csv_err(path, e))?;
    }
    w.flush().map_err(|e| io_err(path, e))
}

/// The x and y curves of one bearing (`j`: 0 for A, 1 for B).
fn bearing_axes(
    s: &[RotorSample],
    j: usize,
    scale: f64,
    f: impl Fn(&RotorSample) -> [f64; 4],
) -> Vec<Line> {
    [("x", j, BLUE), ("y", 2 + j, ORANGE)]
        .iter()
        .map(|&(name, k, color)| {
            Line::new(
                name,
                color,
                s.iter().map(|x| (x.t, scale * f(x)[k])).collect(),
            )
            .width(1)
        })
        .collect()
}

/// Time traces in two columns, bearing A left and B right:
/// displacements, disturbance estimates, control currents, and the speed
/// and the active design of the speed grid when the rotor spins.
fn plot_traces(path: &Path, title: &str, s: &[RotorSample]) -> Result<(), RigError> {
    type Pick = fn(&RotorSample) -> [f64; 4];
    let rows: [(&str, &str, f64, Pick); 3] = [
        ("displacement (true)", "displacement [µm]", 1e6, |x| x.s),
        ("disturbance estimate d_hat", "force [N]", 1.0, |x| x.d_hat),
        ("control current", "current [A]", 1.0, |x| x.u),
    ];
    let mut panels = Vec::new();
    let mut letter = b'a';
    for (what, unit, scale, pick) in rows {
        for (j, bearing) in ["A", "B"].iter().enumerate() {
            panels.push(Panel::time(
                format!("({}) bearing {bearing}: {what}", letter as char),
                unit,
                bearing_axes(s, j, scale, pick),
            ));
            letter += 1;
        }
    }
    if s.iter().any(|x| x.spin.abs() > 1.0) {
        panels.push(Panel::time(
            format!("({}) spin speed", letter as char),
            "speed [rpm]",
            vec![Line::new(
                "spin",
                BLUE,
                s.iter().map(|x| (x.t, x.spin * 30.0 / PI)).collect(),
            )],
        ));
        panels.push(Panel::time(
            format!(
                "({}) design in use (index into the speed grid)",
                (letter + 1) as char
            ),
            "grid index [-]",
            vec![Line::new(
                "grid index",
                GREEN,
                s.iter().map(|x| (x.t, x.grid_index as f64)).collect(),
            )],
        ));
    }
    figure::write(path, &Figure::grid(title, panels, 2, (620, 280)))
}

/// A circle of radius `r` (the backup clearance) as a closed curve.
fn circle(r: f64) -> Vec<(f64, f64)> {
    (0..=180)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / 180.0;
            (r * a.cos(), r * a.sin())
        })
        .collect()
}

/// Up to three windows `[t0, t1)` \[s\] after `from` for the zoomed
/// orbits: at a third, two thirds and the end of the run, each five
/// revolutions long (50 ms when the rotor does not spin).
fn orbit_windows(s: &[RotorSample], from: f64) -> Vec<(f64, f64, String)> {
    let Some(end) = s.last().map(|x| x.t) else {
        return Vec::new();
    };
    if end <= from {
        return Vec::new();
    }
    (1..=3)
        .filter_map(|k| {
            let t1 = from + (end - from) * k as f64 / 3.0;
            let at = s.iter().rev().find(|x| x.t <= t1)?;
            let rpm = at.spin.abs() * 30.0 / PI;
            let len = if at.spin.abs() > 1.0 {
                5.0 * 2.0 * PI / at.spin.abs()
            } else {
                0.05
            };
            let t0 = (t1 - len).max(from);
            let label = if rpm > 1.0 {
                format!("{rpm:.0} rpm, t = {t0:.2}-{t1:.2} s")
            } else {
                format!("t = {t0:.2}-{t1:.2} s")
            };
            Some((t0, t1, label))
        })
        .collect()
}

/// Orbits (y against x, equal scales) at bearings A and B: the whole run
/// (lift-off included) inside the backup-bearing clearance circle, and
/// zoomed orbits of a few revolutions after `from` \[s\].
fn plot_orbits(
    path: &Path,
    title: &str,
    s: &[RotorSample],
    from: f64,
    clearance: f64,
) -> Result<(), RigError> {
    let um = 1e6;
    let mut panels = Vec::new();
    for (j, name) in ["A", "B"].iter().enumerate() {
        let mut p = Panel::new(
            format!("bearing {name}: lift-off and run in the clearance"),
            "x [µm]",
            "y [µm]",
            vec![
                Line::new(
                    format!("backup clearance {:.2} mm", clearance * 1e3),
                    RED,
                    circle(clearance * um),
                )
                .stroke(Stroke::Dashed)
                .width(1),
                Line::new(
                    "orbit",
                    BLUE,
                    s.iter().map(|x| (um * x.s[j], um * x.s[2 + j])).collect(),
                )
                .width(1),
            ],
        );
        p.equal_axes = true;
        p.x_range = Some((-1.1 * clearance * um, 1.1 * clearance * um));
        p.y_range = p.x_range;
        panels.push(p);
    }
    let windows = orbit_windows(s, from);
    for (j, name) in ["A", "B"].iter().enumerate() {
        let lines = windows
            .iter()
            .zip([GREEN, ORANGE, PURPLE])
            .map(|((t0, t1, label), color)| {
                let pts = s
                    .iter()
                    .filter(|x| x.t >= *t0 && x.t < *t1)
                    .map(|x| (um * x.s[j], um * x.s[2 + j]))
                    .collect();
                Line::new(label.clone(), color, pts).width(1)
            })
            .collect();
        let mut p = Panel::new(
            format!("bearing {name}: zoomed orbits"),
            "x [µm]",
            "y [µm]",
            lines,
        );
        p.equal_axes = true;
        panels.push(p);
    }
    figure::write(path, &Figure::grid(title, panels, 2, (560, 540)))
}

/// Top of the 1× panels \[µm\]: the decentralised rotor's orbit grows far
/// beyond it as it loses stability.
const SYNCHRONOUS_TOP_UM: f64 = 4.0;

/// The run-up against speed: the once-per-revolution (1×) unbalance
/// response at each bearing (simulated, per speed bin, and the linear
/// loop's), the peak displacement (noise included), and the linear loop's
/// spectral radius, worst damping ratio and speed-error margin.
fn plot_runup(path: &Path, report: &RotorReport) -> Result<(), RigError> {
    let colours = [BLUE, ORANGE];
    let st = &report.stability;
    let mut panels = Vec::new();
    for (j, bearing) in ["A", "B"].iter().enumerate() {
        let mut lines = Vec::new();
        for (a, (run, color)) in report.runs.iter().zip(colours).enumerate() {
            let sim = run
                .speed_bins
                .iter()
                .filter_map(|b| Some((b.rpm, 1e6 * b.synchronous_m?[j])))
                .collect();
            lines.push(Line::new(
                format!("{} (simulation)", run.architecture),
                color,
                sim,
            ));
            let linear = st
                .iter()
                .filter_map(|p| Some((p.rpm, 1e6 * p.unbalance_response_m[a]?[j])))
                .collect();
            lines.push(
                Line::new(
                    format!("{} (linear model)", run.architecture),
                    color,
                    linear,
                )
                .stroke(Stroke::Dashed),
            );
        }
        let mut p = Panel::new(
            format!("bearing {bearing}: once-per-revolution (1×) unbalance response"),
            "speed [rpm]",
            "1× amplitude [µm]",
            lines,
        );
        p.y_range = Some((0.0, SYNCHRONOUS_TOP_UM));
        panels.push(p);
    }
    let mut peaks = Vec::new();
    for (run, color) in report.runs.iter().zip(colours) {
        for (j, (bearing, stroke)) in [("A", Stroke::Solid), ("B", Stroke::Dotted)]
            .into_iter()
            .enumerate()
        {
            let pts = run
                .speed_bins
                .iter()
                .filter(|b| b.samples > 0)
                .map(|b| (b.rpm, 1e6 * [b.peak_a_m, b.peak_b_m][j]))
                .collect();
            peaks.push(
                Line::new(format!("{} {bearing}", run.architecture), color, pts).stroke(stroke),
            );
        }
    }
    panels.push(Panel::new(
        "peak radial displacement per 1000 rpm (sensor noise included)",
        "speed [rpm]",
        "peak [µm]",
        peaks,
    ));
    if !st.is_empty() {
        // one figure of both architectures' loops against speed
        let both = |f: fn(&LoopFigures) -> f64| -> Vec<Line> {
            let line = |name, color, pick: fn(&StabilityPoint) -> &LoopFigures| {
                Line::new(
                    name,
                    color,
                    st.iter().map(|p| (p.rpm, f(pick(p)))).collect(),
                )
            };
            vec![
                line("decentralised", BLUE, |p| &p.decentralised),
                line("centralised", ORANGE, |p| &p.centralised),
            ]
        };
        let mut p = Panel::new(
            "linear closed loop: spectral radius (above 1: unstable)",
            "speed [rpm]",
            "spectral radius [-]",
            both(|l| l.spectral_radius),
        );
        p.h_marks = vec![Mark {
            value: 1.0,
            label: "stability limit".into(),
        }];
        panels.push(p);
        let mut p = Panel::new(
            "linear closed loop: smallest damping ratio of its oscillatory poles",
            "speed [rpm]",
            "damping ratio [-]",
            both(|l| l.worst_damping),
        );
        p.h_marks = vec![Mark {
            value: 0.05,
            label: "5 % (0 and below: unstable)".into(),
        }];
        p.y_range = Some((-0.1, 1.0));
        panels.push(p);
        let margin = st
            .iter()
            .filter_map(|p| Some((p.rpm, p.speed_error_margin_rpm?)))
            .collect();
        let required = st
            .iter()
            .map(|p| (p.rpm, p.required_speed_error_rpm))
            .collect();
        panels.push(Panel::new(
            "centralised schedule: speed-measurement error it tolerates",
            "speed [rpm]",
            "speed error [rpm]",
            vec![
                Line::new("margin", ORANGE, margin),
                Line::new("required: max(5 %, 1000 rpm)", RED, required).stroke(Stroke::Dashed),
            ],
        ));
    }
    let fs = &report.flexible_stability;
    if !fs.is_empty() {
        let colours = [PURPLE, BLUE, ORANGE];
        let series = |f: fn(&FlexLoop) -> Option<f64>| -> Vec<Line> {
            CONTROLLERS
                .iter()
                .zip(colours)
                .map(|((name, pick), color)| {
                    let pts = fs
                        .iter()
                        .filter_map(|p| Some((p.rpm, f(pick(p))?)))
                        .collect();
                    Line::new(*name, color, pts)
                })
                .collect()
        };
        let mut p = Panel::new(
            "linear loop with the FE rotor: spectral radius (above 1: unstable)",
            "speed [rpm]",
            "spectral radius [-]",
            series(|l| Some(l.figures.spectral_radius)),
        );
        p.h_marks = vec![Mark {
            value: 1.0,
            label: "stability limit".into(),
        }];
        panels.push(p);
        let mut p = Panel::new(
            "smallest damping ratio of the modes below the Nyquist frequency (bending modes included)",
            "speed [rpm]",
            "damping ratio [-]",
            series(|l| Some(l.in_band.worst_damping)),
        );
        p.h_marks = vec![
            Mark {
                value: 0.02,
                label: "2 %".into(),
            },
            Mark {
                value: 0.05,
                label: "5 %".into(),
            },
        ];
        p.y_range = Some((-0.15, 0.3));
        panels.push(p);
        let mut p = Panel::new(
            "largest peak of the axes' sensitivity |S_ii| (stable loops)",
            "speed [rpm]",
            "peak sensitivity [dB]",
            series(|l| {
                l.peak_sensitivity_db
                    .map(|s| s.iter().copied().fold(f64::NEG_INFINITY, f64::max))
            }),
        );
        p.h_marks = vec![
            Mark {
                value: 9.5,
                label: "ISO 14839-3 zone A / B".into(),
            },
            Mark {
                value: 12.0,
                label: "zone B / C".into(),
            },
        ];
        panels.push(p);
    }
    figure::write(
        path,
        &Figure::stacked(
            "run-up: unbalance response and stability against speed",
            panels,
        ),
    )
}

/// The unbalance compensation against speed: the 1x control current, the
/// 1x bearing force and the 1x orbit (true, and at the sensors dashed) of
/// the baseline design and each mode, per 1000 rpm bin (mean of the two
/// bearings).
fn plot_synchronous(path: &Path, report: &RotorReport) -> Result<(), RigError> {
    let colours = [GREY, BLUE, ORANGE, GREEN, PURPLE];
    let mean = |v: [f64; 2]| 0.5 * (v[0] + v[1]);
    let series = |run: &super::scenario::RotorRunReport,
                  pick: fn(&super::scenario::SpeedBin) -> Option<[f64; 2]>,
                  scale: f64| {
        run.speed_bins
            .iter()
            .filter_map(|b| Some((b.rpm, scale * mean(pick(b)?))))
            .collect::<Vec<_>>()
    };
    let mut current = Vec::new();
    let mut force = Vec::new();
    let mut orbit = Vec::new();
    for (run, &c) in report.runs.iter().zip(colours.iter().cycle()) {
        let name = run.architecture;
        current.push(Line::new(
            name,
            c,
            series(run, |b| b.synchronous_current_a, 1e3),
        ));
        force.push(Line::new(
            name,
            c,
            series(run, |b| b.synchronous_force_n, 1.0),
        ));
        orbit.push(Line::new(
            format!("{name}, true"),
            c,
            series(run, |b| b.synchronous_m, 1e6),
        ));
        orbit.push(
            Line::new(
                format!("{name}, at the sensors"),
                c,
                series(run, |b| b.synchronous_measured_m, 1e6),
            )
            .stroke(Stroke::Dashed),
        );
    }
    // the range of the centralised design's: centring, which cancels the
    // unbalance force, leaves it upwards (its line is clipped)
    let top = |lines: &[Line]| {
        let m = lines
            .first()
            .map_or(0.0, |l| l.points.iter().map(|p| p.1).fold(0.0, f64::max));
        (m > 0.0).then_some((0.0, 2.0 * m))
    };
    let centring = report.runs.iter().any(|r| r.architecture == "centring");
    let mut a = Panel::new(
        if centring {
            "(a) 1× control current (centring leaves the range: it cancels the unbalance force)"
        } else {
            "(a) 1× control current"
        },
        "speed [rpm]",
        "1× amplitude [mA]",
        current,
    );
    a.y_range = top(&a.lines);
    let mut b = Panel::new(
        if centring {
            "(b) 1× bearing force (centring: the unbalance force, off the range)"
        } else {
            "(b) 1× bearing force"
        },
        "speed [rpm]",
        "1× amplitude [N]",
        force,
    );
    b.y_range = top(&b.lines);
    let mut c = Panel::new(
        "(c) 1× orbit at the bearings",
        "speed [rpm]",
        "1× amplitude [µm]",
        orbit,
    );
    c.y_range = top(&c.lines);
    let panels = vec![a, b, c];
    figure::write(
        path,
        &Figure::stacked(
            format!("{}: unbalance compensation per 1000 rpm", report.scenario),
            panels,
        ),
    )
}

/// The runout rejection against speed: the 1x (solid) and 2x (dashed)
/// control current, true orbit at the bearings and orbit at the sensors of
/// the centralised design and the rejecting one, per 1000 rpm bin (mean of
/// the two bearings).
fn plot_runout(path: &Path, report: &RotorReport) -> Result<(), RigError> {
    type Pick = fn(&super::runout::OrderAmplitudes) -> [[f64; 2]; 2];
    let colours = [GREY, BLUE];
    let panel = |title: &str, unit: &str, pick: Pick, scale: f64| {
        let mut lines = Vec::new();
        for (run, &c) in report.runs.iter().zip(colours.iter().cycle()) {
            for (h, stroke) in [(0, Stroke::Solid), (1, Stroke::Dashed)] {
                let points = run
                    .speed_bins
                    .iter()
                    .filter_map(|b| {
                        let v = pick(b.orders.as_ref()?)[h];
                        Some((b.rpm, scale * 0.5 * (v[0] + v[1])))
                    })
                    .collect();
                lines.push(
                    Line::new(format!("{}, {}x", run.architecture, h + 1), c, points)
                        .stroke(stroke),
                );
            }
        }
        Panel::new(title, "speed [rpm]", unit, lines)
    };
    let panels = vec![
        panel(
            "(a) control current",
            "amplitude [mA]",
            |o| o.current_a,
            1e3,
        ),
        panel(
            "(b) true orbit at the bearings",
            "amplitude [µm]",
            |o| o.orbit_m,
            1e6,
        ),
        panel(
            "(c) orbit at the sensors (runout included)",
            "amplitude [µm]",
            |o| o.measured_m,
            1e6,
        ),
    ];
    figure::write(
        path,
        &Figure::stacked(
            format!(
                "{}: 1x and 2x per 1000 rpm, runout rejection",
                report.scenario
            ),
            panels,
        ),
    )
}

/// Writes `dir/<scenario>_<architecture>.csv`, `.png`, `_orbit.png`,
/// and `dir/<scenario>_peak.png` (run-ups); every plot also as `.svg`.
pub fn write_rotor_scenario(
    dir: &Path,
    report: &RotorReport,
    runs: &[FinishedRotorRun],
) -> Result<(), RigError> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    for run in runs {
        let stem = format!("{}_{}", report.scenario, run.architecture);
        let s = &run.result.samples;
        write_csv(&dir.join(format!("{stem}.csv")), s)?;
        let title = format!("{} ({})", report.scenario, run.architecture);
        plot_traces(&dir.join(format!("{stem}.png")), &title, s)?;
        plot_orbits(
            &dir.join(format!("{stem}_orbit.png")),
            &format!("{title}: orbits"),
            s,
            0.3,
            report.backup_clearance_m,
        )?;
    }
    let runout_runup = report
        .runs
        .iter()
        .any(|r| r.speed_bins.iter().any(|b| b.orders.is_some()));
    if runout_runup {
        plot_runout(&dir.join(format!("{}_peak.png", report.scenario)), report)?;
    } else if !report.modes.is_empty() {
        plot_synchronous(&dir.join(format!("{}_peak.png", report.scenario)), report)?;
    } else if report.runs.iter().any(|r| !r.speed_bins.is_empty()) {
        plot_runup(&dir.join(format!("{}_peak.png", report.scenario)), report)?;
    }
    Ok(())
}
