//! PNG plots laid out like the paper's figures (plotters).

use std::path::Path;

use plotters::prelude::*;

use crate::config::RigConfig;
use crate::error::RigError;
use crate::runner::Sample;
use crate::scenario::{PlotLayout, Scenario};
use crate::simulate::FinishedRun;

/// One line of a panel.
pub(crate) struct Line {
    pub(crate) label: String,
    pub(crate) color: RGBColor,
    pub(crate) points: Vec<(f64, f64)>,
}

/// One panel: a y label and its lines.
pub(crate) struct Panel {
    pub(crate) title: String,
    pub(crate) y_label: String,
    pub(crate) lines: Vec<Line>,
}

/// The font of every plot: DejaVu Sans, shipped in `assets/fonts` under its
/// licence (Bitstream Vera, `LICENSE-DejaVu.txt`) and rendered by plotters'
/// pure-Rust `ab_glyph` path, so plotting needs no system font library.
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers [`FONT`] as plotters' `sans-serif` once; every drawing
/// function calls this before it draws text (`path`: the plot, for the
/// error).
pub(crate) fn ensure_font(path: &Path) -> Result<(), RigError> {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    if !ok {
        return Err(RigError::Plot {
            path: path.to_path_buf(),
            message: "the shipped font could not be read".into(),
        });
    }
    Ok(())
}

pub(crate) fn err(path: &Path, e: impl std::fmt::Display) -> RigError {
    RigError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn series(samples: &[Sample], f: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    samples.iter().map(|s| (s.t, f(s))).collect()
}

pub(crate) const BLUE_: RGBColor = RGBColor(31, 119, 180);
pub(crate) const ORANGE_: RGBColor = RGBColor(255, 127, 14);
pub(crate) const GREEN_: RGBColor = RGBColor(44, 160, 44);
pub(crate) const GREY_: RGBColor = RGBColor(90, 90, 90);

fn draw(path: &Path, title: &str, panels: &[Panel]) -> Result<(), RigError> {
    draw_x(path, title, panels, "time [s]")
}

/// Stacked panels sharing the x axis `x_desc`, written atomically.
pub(crate) fn draw_x(
    path: &Path,
    title: &str,
    panels: &[Panel],
    x_desc: &str,
) -> Result<(), RigError> {
    super::atomic(path, |tmp| draw_x_to(tmp, title, panels, x_desc))
}

fn draw_x_to(path: &Path, title: &str, panels: &[Panel], x_desc: &str) -> Result<(), RigError> {
    let h = 280 * panels.len() as u32 + 40;
    ensure_font(path)?;
    let root = BitMapBackend::new(path, (1000, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| err(path, e))?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for l in &panel.lines {
            for &(x, y) in &l.points {
                if x.is_finite() && y.is_finite() {
                    x0 = x0.min(x);
                    x1 = x1.max(x);
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
        }
        if x0 >= x1 {
            x1 = x0 + 1.0;
        }
        let pad = ((y1 - y0) * 0.08).max(1e-9);
        let (y0, y1) = (y0 - pad, y1 + pad);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(path, e))?;
        chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc(panel.y_label.as_str())
            .draw()
            .map_err(|e| err(path, e))?;
        for l in &panel.lines {
            let color = l.color;
            chart
                .draw_series(LineSeries::new(
                    l.points.iter().copied(),
                    color.stroke_width(2),
                ))
                .map_err(|e| err(path, e))?
                .label(l.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}

fn force_panel(cfg: &RigConfig, s: &[Sample], title: &str) -> Panel {
    let k_i = cfg.plant.params.force_current_factor;
    Panel {
        title: title.into(),
        y_label: "force [N]".into(),
        lines: vec![
            Line {
                label: "applied (nominal k_i i_d + F)".into(),
                color: GREY_,
                points: series(s, |x| k_i * x.i_d + x.f_ext),
            },
            Line {
                label: "estimated d_hat (Kalman)".into(),
                color: BLUE_,
                points: series(s, |x| x.d_hat),
            },
        ],
    }
}

fn command_panel(s: &[Sample], title: &str) -> Panel {
    Panel {
        title: title.into(),
        y_label: "control current u [A]".into(),
        lines: vec![Line {
            label: "MPC command u".into(),
            color: ORANGE_,
            points: series(s, |x| x.u),
        }],
    }
}

fn displacement_panel(s: &[Sample], title: &str) -> Panel {
    Panel {
        title: title.into(),
        y_label: "displacement [um]".into(),
        lines: vec![
            Line {
                label: "measured y".into(),
                color: GREY_,
                points: series(s, |x| x.y * 1e6),
            },
            Line {
                label: "estimated q_hat".into(),
                color: BLUE_,
                points: series(s, |x| x.q_hat * 1e6),
            },
            Line {
                label: "true q".into(),
                color: GREEN_,
                points: series(s, |x| x.q * 1e6),
            },
        ],
    }
}

fn currents_panel(s: &[Sample]) -> Panel {
    Panel {
        title: "(d) coil currents (one magnet off when |u| > i0)".into(),
        y_label: "current [A]".into(),
        lines: vec![
            Line {
                label: "i1 (+q magnet)".into(),
                color: ORANGE_,
                points: series(s, |x| x.i1),
            },
            Line {
                label: "i2 (-q magnet)".into(),
                color: BLUE_,
                points: series(s, |x| x.i2),
            },
        ],
    }
}

/// The plot of one run of a scenario, panels chosen by the scenario.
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
/// `path`, with `title` and the panels of `layout`; `cfg` gives the
/// current-force factor of the nominal-force trace.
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
            currents_panel(s),
        ],
        PlotLayout::BiasSweep => vec![
            displacement_panel(s, "(a) displacement"),
            Panel {
                title: "(b) estimated disturbance".into(),
                y_label: "force [N]".into(),
                lines: vec![Line {
                    label: "d_hat".into(),
                    color: BLUE_,
                    points: series(s, |x| x.d_hat),
                }],
            },
            Panel {
                title: "(c) plant bias current".into(),
                y_label: "i0 [A]".into(),
                lines: vec![Line {
                    label: "i0".into(),
                    color: GREY_,
                    points: series(s, |x| x.i0),
                }],
            },
        ],
        PlotLayout::Disturbance => vec![
            force_panel(cfg, s, "(a) nominal vs estimated force"),
            command_panel(s, "(b) MPC command"),
            displacement_panel(s, "(c) displacement: sensor vs Kalman estimate"),
        ],
    };
    draw(path, title, &panels)
}

/// Fig. 5 as in the paper: OF-MPC displacement, MPC displacement, d_hat, bias.
pub fn plot_fig5(path: &Path, of: &FinishedRun, plain: &FinishedRun) -> Result<(), RigError> {
    let (a, b) = (&of.result.samples, &plain.result.samples);
    let panels = [
        Panel {
            title: "(a) OF-MPC displacement".into(),
            y_label: "q [um]".into(),
            lines: vec![Line {
                label: "true q".into(),
                color: GREEN_,
                points: series(a, |x| x.q * 1e6),
            }],
        },
        Panel {
            title: "(b) plain MPC displacement".into(),
            y_label: "q [um]".into(),
            lines: vec![Line {
                label: "true q".into(),
                color: ORANGE_,
                points: series(b, |x| x.q * 1e6),
            }],
        },
        Panel {
            title: "(c) OF-MPC estimate of the equivalent disturbance force".into(),
            y_label: "d_hat [N]".into(),
            lines: vec![Line {
                label: "d_hat".into(),
                color: BLUE_,
                points: series(a, |x| x.d_hat),
            }],
        },
        Panel {
            title: "(d) plant bias current (controller designed at 0.5 A)".into(),
            y_label: "i0 [A]".into(),
            lines: vec![Line {
                label: "i0".into(),
                color: GREY_,
                points: series(a, |x| x.i0),
            }],
        },
    ];
    draw(
        path,
        "fig5: plant-model mismatch, OF-MPC vs plain MPC",
        &panels,
    )
}

/// A phase curve in degrees made continuous: a jump of more than 180 deg
/// between neighbouring frequencies is a wrap at +-180 deg and is undone
/// by whole turns (the data stay wrapped in analysis.json).
fn unwrap_deg(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut turns = 0.0;
    let mut last: Option<f64> = None;
    for (f, phase) in points {
        if let Some(prev) = last {
            let step = phase - prev;
            if step > 180.0 {
                turns -= 360.0 * (step / 360.0).round().max(1.0);
            } else if step < -180.0 {
                turns += 360.0 * (-step / 360.0).round().max(1.0);
            }
        }
        last = Some(phase);
        out.push((f, phase + turns));
    }
    out
}

/// A curve of the analysis plot: points, colour, legend.
type Curve = (Vec<(f64, f64)>, RGBColor, String);

/// Sensitivity and Bode plots of `amb-rig analyse` (log frequency axis).
pub fn plot_analysis(dir: &Path, a: &crate::analysis::AnalysisReport) -> Result<(), RigError> {
    super::atomic(&dir.join("sensitivity.png"), |tmp| plot_analysis_to(tmp, a))
}

fn plot_analysis_to(path: &Path, a: &crate::analysis::AnalysisReport) -> Result<(), RigError> {
    let fr = &a.frequency_response;
    let (f0, f1) = (fr[0].f_hz, fr[fr.len() - 1].f_hz);
    ensure_font(path)?;
    let root = BitMapBackend::new(path, (1000, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let root = root
        .titled(
            &format!(
                "OF-MPC loop: peak |S| = {:.2} dB ({:.0} Hz), zone {}",
                a.peak_sensitivity_db, a.peak_frequency_hz, a.zone
            ),
            ("sans-serif", 22),
        )
        .map_err(|e| err(path, e))?;
    let areas = root.split_evenly((3, 1));
    let panels: [(&str, &str, Vec<Curve>); 3] = [
        (
            "(a) sensitivity |S| and complementary |T|, zone limits dashed",
            "magnitude [dB]",
            vec![
                (
                    fr.iter().map(|p| (p.f_hz, p.sensitivity_db)).collect(),
                    BLUE_,
                    "|S| analytic".into(),
                ),
                (
                    fr.iter().map(|p| (p.f_hz, p.complementary_db)).collect(),
                    ORANGE_,
                    "|T| analytic".into(),
                ),
                (
                    a.injection
                        .iter()
                        .map(|p| (p.f_hz, p.measured_db))
                        .collect(),
                    GREEN_,
                    "|S| sine injection (nonlinear rig)".into(),
                ),
            ],
        ),
        (
            "(b) loop transfer |L|",
            "magnitude [dB]",
            vec![(
                fr.iter().map(|p| (p.f_hz, p.loop_db)).collect(),
                BLUE_,
                "|L|".into(),
            )],
        ),
        (
            "(c) loop transfer phase (unwrapped)",
            "phase [deg]",
            vec![(
                unwrap_deg(fr.iter().map(|p| (p.f_hz, p.loop_phase_deg))),
                BLUE_,
                "arg L".into(),
            )],
        ),
    ];
    for (k, (area, (title, ylabel, lines))) in areas.iter().zip(panels).enumerate() {
        let (mut y0, mut y1) = (f64::MAX, f64::MIN);
        for (pts, _, _) in &lines {
            for &(_, y) in pts {
                if y.is_finite() {
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
        }
        if k == 0 {
            y0 = y0.max(-60.0);
            y1 = y1.max(16.0);
        }
        let pad = (y1 - y0) * 0.08 + 1e-9;
        let mut chart = ChartBuilder::on(area)
            .caption(title, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(32)
            .y_label_area_size(70)
            .build_cartesian_2d((f0..f1).log_scale(), (y0 - pad)..(y1 + pad))
            .map_err(|e| err(path, e))?;
        chart
            .configure_mesh()
            .x_desc("frequency [Hz]")
            .y_desc(ylabel)
            .draw()
            .map_err(|e| err(path, e))?;
        for (pts, color, label) in lines {
            if label.contains("injection") {
                chart
                    .draw_series(
                        pts.iter()
                            .map(|&(x, y)| Circle::new((x, y), 4, color.filled())),
                    )
                    .map_err(|e| err(path, e))?
                    .label(label.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 4, color.filled()));
            } else {
                chart
                    .draw_series(LineSeries::new(pts, color.stroke_width(2)))
                    .map_err(|e| err(path, e))?
                    .label(label.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                    });
            }
        }
        if k == 0 {
            for lim in a.zone_limits {
                let ydb = 20.0 * lim.log10();
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(f0, ydb), (f1, ydb)],
                        6,
                        4,
                        GREY_.stroke_width(1),
                    ))
                    .map_err(|e| err(path, e))?;
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(|e| err(path, e))?;
    }
    root.present().map_err(|e| err(path, e))
}

#[cfg(test)]
mod tests {
    use super::unwrap_deg;

    #[test]
    fn unwrap_undoes_wraps_at_180_degrees() {
        // a phase falling steadily by 50 deg per point, wrapped into (-180, 180]
        let wrapped: Vec<(f64, f64)> = (0..20)
            .map(|k| {
                let p = 170.0 - 50.0 * k as f64;
                (k as f64, (p + 180.0).rem_euclid(360.0) - 180.0)
            })
            .collect();
        let un = unwrap_deg(wrapped.into_iter());
        for (k, (_, p)) in un.iter().enumerate() {
            assert!((p - (170.0 - 50.0 * k as f64)).abs() < 1e-9, "{k}: {p}");
        }
    }
}
