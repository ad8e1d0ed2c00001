//! The 1-DOF figures laid out like the paper's (PNG and an SVG beside it;
//! one figure model renders both): one figure per run, Fig. 4's three amplitudes
//! overlaid and Fig. 5's two controllers side by side.

use std::path::Path;

use amb_plants::one_dof::ElectromagnetPair;

use super::figure::{
    self, Figure, Line, Mark, Panel, Stroke, BLUE, GREEN, GREY, ORANGE, PURPLE, RED,
};
use crate::config::RigConfig;
use crate::error::RigError;
use crate::runner::Sample;
use crate::scenario::{PlotLayout, Scenario};
use crate::simulate::FinishedRun;

fn series(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    samples.iter().map(|s| (s.t, f(s))).collect()
}

/// The force the disturbance input of the design model stands for, from
/// the nonlinear force law (eq 2) at the sample's coil currents:
/// `F(i1, i2, q) + F_ext - k_i u - k_q q` \[N\] (the paper's Fig. 3a
/// "force from model simulation"). It holds the disturbance current's
/// force, the external load and the plant-model mismatch; an ideal
/// estimator's `d_hat` converges to it.
fn model_force(cfg: &RigConfig, pair: &ElectromagnetPair, s: &Sample) -> f64 {
    let p = &cfg.plant.params;
    pair.force(s.i1, s.i2, s.q) + s.f_ext
        - p.force_current_factor * s.u
        - p.negative_stiffness * s.q
}

/// The nominal force applied, `k_i i_d + F_ext` \[N\].
fn nominal_force(cfg: &RigConfig, s: &Sample) -> f64 {
    cfg.plant.params.force_current_factor * s.i_d + s.f_ext
}

/// The centred moving mean of `points` over `window` \[s\] (the
/// force-law trace carries the sensor noise through `q` and the coil
/// currents; its mean is what the paper's noise-free simulation shows).
fn moving_mean(points: Vec<(f64, f64)>, window: f64) -> Vec<(f64, f64)> {
    if points.len() < 2 {
        return points;
    }
    let dt = points[1].0 - points[0].0;
    let half = if dt > 0.0 {
        (window / dt / 2.0).round() as usize
    } else {
        0
    };
    let mut prefix = Vec::with_capacity(points.len() + 1);
    prefix.push(0.0);
    for &(_, y) in &points {
        prefix.push(prefix[prefix.len() - 1] + y);
    }
    (0..points.len())
        .map(|k| {
            let (a, b) = (k.saturating_sub(half), (k + half + 1).min(points.len()));
            (points[k].0, (prefix[b] - prefix[a]) / (b - a) as f64)
        })
        .collect()
}

/// Averaging window of the force-law trace \[s\].
const FORCE_LAW_WINDOW: f64 = 5e-3;

fn force_law_line(cfg: &RigConfig, s: &[Sample]) -> Line {
    let pair = ElectromagnetPair::new(&cfg.plant.params);
    Line::new(
        "from the force law (eq 2), 5 ms mean",
        RED,
        moving_mean(series(s, |x| model_force(cfg, &pair, x)), FORCE_LAW_WINDOW),
    )
    .stroke(Stroke::Dashed)
}

fn force_panel(cfg: &RigConfig, s: &[Sample], title: &str) -> Panel {
    Panel::time(
        title,
        "force [N]",
        vec![
            Line::new(
                "nominal k_i i_d + F_ext",
                GREY,
                series(s, |x| nominal_force(cfg, x)),
            )
            .stroke(Stroke::Dotted),
            Line::new("estimated d_hat (Kalman)", BLUE, series(s, |x| x.d_hat)).width(1),
            force_law_line(cfg, s),
        ],
    )
}

fn command_panel(s: &[Sample], title: &str) -> Panel {
    Panel::time(
        title,
        "control current u [A]",
        vec![Line::new("MPC command u", ORANGE, series(s, |x| x.u)).width(1)],
    )
}

/// Sensor and estimate drawn so that both show: the estimate underneath,
/// the noisier measurement over it, half transparent.
fn displacement_panel(s: &[Sample], title: &str) -> Panel {
    Panel::time(
        title,
        "displacement [µm]",
        vec![
            Line::new("estimated q_hat", BLUE, series(s, |x| x.q_hat * 1e6)).width(2),
            Line::new("true q", GREEN, series(s, |x| x.q * 1e6)).width(1),
            Line::new("measured y", GREY, series(s, |x| x.y * 1e6))
                .width(1)
                .opacity(0.45),
        ],
    )
}

fn std_dev(v: &[f64]) -> f64 {
    let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
    (v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// The last 0.1 s of a noisy run, where the sensor's and the estimate's
/// noise can be told apart (with both RMS values in the title, as the
/// paper quotes them for Fig. 3c); `None` for a noise-free run.
fn zoom_panel(s: &[Sample], letter: char) -> Option<Panel> {
    let end = s.last()?.t;
    let w: Vec<&Sample> = s.iter().filter(|x| x.t >= end - 0.1).collect();
    let y: Vec<f64> = w.iter().map(|x| x.y).collect();
    let qh: Vec<f64> = w.iter().map(|x| x.q_hat).collect();
    let noise: Vec<f64> = w.iter().map(|x| x.y - x.q).collect();
    if w.len() < 2 || std_dev(&noise) < 1e-9 {
        return None;
    }
    Some(Panel::time(
        format!(
            "({letter}) the last 0.1 s: RMS of the sensor {:.2} µm, of the estimate {:.2} µm",
            1e6 * std_dev(&y),
            1e6 * std_dev(&qh)
        ),
        "displacement [µm]",
        vec![
            Line::new(
                "measured y",
                GREY,
                w.iter().map(|x| (x.t, 1e6 * x.y)).collect(),
            )
            .width(1),
            Line::new(
                "estimated q_hat",
                BLUE,
                w.iter().map(|x| (x.t, 1e6 * x.q_hat)).collect(),
            ),
        ],
    ))
}

fn currents_panel(s: &[Sample], title: &str) -> Panel {
    Panel::time(
        title,
        "current [A]",
        vec![
            Line::new("i1 (+q magnet)", ORANGE, series(s, |x| x.i1)).width(1),
            Line::new("i2 (-q magnet)", BLUE, series(s, |x| x.i2)).width(1),
        ],
    )
}

/// The stretches of constant nominal force (> 0.3 s, non-zero) and, for
/// each, `100 d_hat / F` with `d_hat` averaged over the stretch's last
/// [`crate::metrics::STEADY_WINDOW`] (as the level metrics do).
fn estimation_ratios(cfg: &RigConfig, s: &[Sample]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = 0;
    for k in 1..=s.len() {
        let end_of_stretch =
            k == s.len() || nominal_force(cfg, &s[k]) != nominal_force(cfg, &s[start]);
        if !end_of_stretch {
            continue;
        }
        let f = nominal_force(cfg, &s[start]);
        let (t0, t1) = (s[start].t, s[k - 1].t);
        if f != 0.0 && t1 - t0 > 0.3 {
            let steady: Vec<f64> = s[start..k]
                .iter()
                .filter(|x| x.t >= t1 - crate::metrics::STEADY_WINDOW)
                .map(|x| x.d_hat)
                .collect();
            let mean = steady.iter().sum::<f64>() / steady.len() as f64;
            out.push((f, 100.0 * mean / f));
        }
        start = k;
    }
    out
}

fn ratio_panel(cfg: &RigConfig, s: &[Sample]) -> Panel {
    let mut p = Panel::new(
        "(e) estimated over applied force at each load (steady, last 0.2 s)",
        "applied load F [N]",
        "d_hat / F [%]",
        vec![Line::new("this run", BLUE, estimation_ratios(cfg, s))
            .stroke(Stroke::Dots)
            .width(4)],
    );
    p.h_marks = vec![
        Mark {
            value: 97.0,
            label: "paper: about 97 % while |u| < i0".into(),
        },
        Mark {
            value: 90.0,
            label: "paper: down to 90 % with one magnet off".into(),
        },
    ];
    p
}

/// The plot of one run of a scenario, panels chosen by the scenario
/// (PNG at `path`, SVG beside it).
pub fn plot_run(
    path: &Path,
    scenario: &Scenario,
    cfg: &RigConfig,
    run: &FinishedRun,
) -> Result<(), RigError> {
    let title = format!(
        "{}: {} ({})",
        scenario.name,
        run.spec.label,
        run.controller.name()
    );
    plot_samples(path, &title, cfg, &run.result.samples, scenario.plot)
}

/// The plot of any 1-DOF run's samples (e.g. the `samples` of
/// [`crate::runner::run`] with a controller of your own) to the PNG at
/// `path` and an SVG beside it, with `title` and the panels of `layout`;
/// `cfg` gives the design model's coefficients (the nominal and the
/// force-law traces).
pub fn plot_samples(
    path: &Path,
    title: &str,
    cfg: &RigConfig,
    s: &[crate::runner::Sample],
    layout: PlotLayout,
) -> Result<(), RigError> {
    let panels = match layout {
        PlotLayout::LoadStaircase => vec![
            force_panel(cfg, s, "(a) applied load vs estimated force"),
            command_panel(s, "(b) MPC command"),
            displacement_panel(s, "(c) displacement"),
            currents_panel(s, "(d) coil currents (one magnet off when |u| > i0)"),
            ratio_panel(cfg, s),
        ],
        PlotLayout::BiasSweep => vec![
            displacement_panel(s, "(a) displacement"),
            Panel::time(
                "(b) estimated disturbance",
                "force [N]",
                vec![Line::new("d_hat", BLUE, series(s, |x| x.d_hat)).width(1)],
            ),
            currents_panel(s, "(c) coil currents"),
            Panel::time(
                "(d) plant bias current",
                "i0 [A]",
                vec![Line::new("i0", GREY, series(s, |x| x.i0))],
            ),
        ],
        PlotLayout::Disturbance => {
            let mut p = vec![
                force_panel(cfg, s, "(a) nominal, force-law and estimated force"),
                command_panel(s, "(b) MPC command"),
                displacement_panel(s, "(c) displacement: sensor vs Kalman estimate"),
                currents_panel(s, "(d) coil currents"),
            ];
            p.extend(zoom_panel(s, 'e'));
            p
        }
    };
    figure::write(path, &Figure::stacked(title, panels))
}

const RUN_COLOURS: [amb_figure::RGBColor; 4] = [BLUE, ORANGE, GREEN, PURPLE];

/// Fig. 4 as in the paper: the amplitudes' (a) nominal and estimated
/// forces, the estimate less its value before the step (the paper removes
/// that plant-model-mismatch offset in post-processing), (b)
/// displacements, (c) control currents.
pub fn plot_fig4(path: &Path, cfg: &RigConfig, runs: &[FinishedRun]) -> Result<(), RigError> {
    let mut force = Vec::new();
    let mut disp = Vec::new();
    let mut current = Vec::new();
    for (run, &color) in runs.iter().zip(RUN_COLOURS.iter().cycle()) {
        let s = &run.result.samples;
        let before: Vec<f64> = s.iter().filter(|x| x.i_d == 0.0).map(|x| x.d_hat).collect();
        let offset = if before.is_empty() {
            0.0
        } else {
            before.iter().sum::<f64>() / before.len() as f64
        };
        let name = &run.spec.label;
        force.push(
            Line::new(
                format!("nominal, {name}"),
                color,
                series(s, |x| nominal_force(cfg, x)),
            )
            .stroke(Stroke::Dashed),
        );
        force.push(
            Line::new(
                format!("estimated, {name}"),
                color,
                series(s, |x| x.d_hat - offset),
            )
            .width(1),
        );
        disp.push(Line::new(format!("q, {name}"), color, series(s, |x| x.q * 1e6)).width(1));
        current.push(Line::new(format!("u, {name}"), color, series(s, |x| x.u)).width(1));
    }
    let panels = vec![
        Panel::time(
            "(a) nominal (dashed) vs estimated force, offset before the step removed",
            "force [N]",
            force,
        ),
        Panel::time("(b) displacement of the mass", "displacement [µm]", disp),
        Panel::time("(c) MPC command", "control current u [A]", current),
    ];
    figure::write(
        path,
        &Figure::stacked("fig4: step excitation at three amplitudes", panels),
    )
}

/// The runs of a periodic-load scenario over each other: the displacement
/// over the whole run, then the displacement and the command over the
/// last 50 ms (a few periods of the load).
pub fn plot_periodic_load(path: &Path, title: &str, runs: &[FinishedRun]) -> Result<(), RigError> {
    const ZOOM: f64 = 0.05;
    let mut whole = Vec::new();
    let mut zoom = Vec::new();
    let mut current = Vec::new();
    for (run, &color) in runs.iter().zip(RUN_COLOURS.iter().cycle()) {
        let s = &run.result.samples;
        let end = s.last().map_or(0.0, |x| x.t);
        let tail: Vec<Sample> = s.iter().filter(|x| x.t >= end - ZOOM).copied().collect();
        let name = &run.spec.label;
        whole.push(Line::new(format!("q, {name}"), color, series(s, |x| x.q * 1e6)).width(1));
        zoom.push(Line::new(format!("q, {name}"), color, series(&tail, |x| x.q * 1e6)).width(1));
        current.push(Line::new(format!("u, {name}"), color, series(&tail, |x| x.u)).width(1));
    }
    let panels = vec![
        Panel::time("(a) displacement of the mass", "displacement [µm]", whole),
        Panel::time("(b) displacement, last 50 ms", "displacement [µm]", zoom),
        Panel::time(
            "(c) MPC command, last 50 ms",
            "control current u [A]",
            current,
        ),
    ];
    figure::write(path, &Figure::stacked(title, panels))
}

/// Fig. 5 as in the paper: OF-MPC displacement, MPC displacement, d_hat,
/// bias, and the control currents of both.
pub fn plot_fig5(
    path: &Path,
    cfg: &RigConfig,
    of: &FinishedRun,
    plain: &FinishedRun,
) -> Result<(), RigError> {
    let (a, b) = (&of.result.samples, &plain.result.samples);
    let load = cfg.scenarios.fig5_external_force;
    let panels = vec![
        Panel::time(
            "(a) OF-MPC displacement: no offset at any bias",
            "q [µm]",
            vec![Line::new("true q", GREEN, series(a, |x| x.q * 1e6))],
        ),
        Panel::time(
            format!(
                "(b) plain MPC displacement: the constant {load} N load (and the bias mismatch) leave an offset"
            ),
            "q [µm]",
            vec![Line::new("true q", ORANGE, series(b, |x| x.q * 1e6))],
        ),
        Panel::time(
            "(c) OF-MPC estimate of the equivalent disturbance force",
            "force [N]",
            vec![
                Line::new("d_hat", BLUE, series(a, |x| x.d_hat)).width(1),
                force_law_line(cfg, a),
            ],
        ),
        Panel::time(
            "(d) plant bias current (controller designed at 0.5 A)",
            "i0 [A]",
            vec![Line::new("i0", GREY, series(a, |x| x.i0))],
        ),
        Panel::time(
            "(e) control current of both controllers",
            "control current u [A]",
            vec![
                Line::new("OF-MPC u", BLUE, series(a, |x| x.u)).width(1),
                Line::new("plain MPC u", ORANGE, series(b, |x| x.u)).width(1),
            ],
        ),
    ];
    figure::write(
        path,
        &Figure::stacked("fig5: plant-model mismatch, OF-MPC vs plain MPC", panels),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64, i_d: f64, d_hat: f64) -> Sample {
        Sample {
            t,
            q: 0.0,
            y: 0.0,
            q_hat: 0.0,
            v_hat: 0.0,
            d_hat,
            u: 0.0,
            i1: 0.5,
            i2: 0.5,
            f_ext: 0.0,
            i_d,
            i0: 0.5,
        }
    }

    #[test]
    fn ratios_average_the_end_of_each_stretch() {
        let cfg = RigConfig::default();
        let k_i = cfg.plant.params.force_current_factor;
        // 0.5 s at 0, then 0.5 s at i_d = 0.1 A whose estimate reaches
        // 0.9 k_i i_d after 0.25 s
        let s: Vec<Sample> = (0..1000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                let (i_d, d) = if t < 0.5 {
                    (0.0, 0.0)
                } else if t < 0.75 {
                    (0.1, 0.0)
                } else {
                    (0.1, 0.9 * k_i * 0.1)
                };
                sample(t, i_d, d)
            })
            .collect();
        let r = estimation_ratios(&cfg, &s);
        assert_eq!(r.len(), 1);
        assert!((r[0].0 - k_i * 0.1).abs() < 1e-12);
        assert!((r[0].1 - 90.0).abs() < 1e-9, "{:?}", r);
    }

    #[test]
    fn the_force_law_trace_is_the_lumped_disturbance_at_the_centre() {
        // at q = 0 with both coils at i0 +- i_c, eq 2 gives k_i i_c exactly
        // (k_i = 4 gain i0 / q0^2); a control current u leaves the
        // disturbance current's share i_c - u
        let cfg = RigConfig::default();
        let p = &cfg.plant.params;
        let pair = ElectromagnetPair::new(p);
        let (i0, u, i_d) = (p.bias_current, -0.2, 0.25);
        let mut s = sample(0.0, i_d, 0.0);
        s.u = u;
        s.i1 = i0 + u + i_d;
        s.i2 = i0 - u - i_d;
        let d = model_force(&cfg, &pair, &s);
        let k_i_plant = 4.0 * pair.gain * i0 / (pair.gap * pair.gap);
        let expected = k_i_plant * (u + i_d) - p.force_current_factor * u;
        assert!(
            (d - expected).abs() < 1e-9 * expected.abs().max(1.0),
            "{d} vs {expected}"
        );
    }
}
