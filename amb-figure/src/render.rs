//! The one renderer: a [`Figure`] drawn by plotters onto a PNG or an SVG
//! file, its legends placed where the curves leave room.

use std::path::Path;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::model::{Figure, Line, Panel, Stroke, FONT, GREY};
use crate::FigureError;

/// Registers [`FONT`] as plotters' `sans-serif` once (`path`: the plot,
/// for the error).
pub fn ensure_font(path: &Path) -> Result<(), FigureError> {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    });
    if !ok {
        return Err(err(path, "the shipped font could not be read"));
    }
    Ok(())
}

/// Draws `fig` as a PNG file at `path` (after [`Figure::check`]).
pub fn render_png(fig: &Figure, path: &Path) -> Result<(), FigureError> {
    fig.check(path)?;
    ensure_font(path)?;
    let root = BitMapBackend::new(path, fig.size()).into_drawing_area();
    render(&root, fig).map_err(|e| err(path, e))
}

/// Draws `fig` as an SVG file at `path` (after [`Figure::check`]).
pub fn render_svg(fig: &Figure, path: &Path) -> Result<(), FigureError> {
    fig.check(path)?;
    ensure_font(path)?;
    let root = SVGBackend::new(path, fig.size()).into_drawing_area();
    render(&root, fig).map_err(|e| err(path, e))
}

fn render<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), String> {
    let s = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(s)?;
    let root = root.titled(&fig.title, ("sans-serif", 22)).map_err(s)?;
    let cols = fig.columns.max(1);
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let areas = root.split_evenly((rows, cols));
    for (area, panel) in areas.iter().zip(&fig.panels) {
        let (x0, x1) = x_range(panel);
        let (y0, y1, corner) = y_range_and_legend(area, panel, (x0, x1));
        let (x0, x1, y0, y1) = if panel.equal_axes {
            let lim = [x0, x1, y0, y1].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            (-lim, lim, -lim, lim)
        } else {
            (x0, x1, y0, y1)
        };
        if panel.log_x {
            draw_panel(area, panel, (x0..x1).log_scale(), (y0, y1), corner).map_err(s)?;
        } else {
            draw_panel(area, panel, x0..x1, (y0, y1), corner).map_err(s)?;
        }
    }
    root.present().map_err(s)
}

/// The largest magnitude drawn: points beyond it are left out like
/// non-finite ones (the curve breaks there), and ranges are kept within it.
/// Plotters' search for tick positions does not end on a range near
/// `f64::MAX` (a trace holding 1e308); 1e30 is far beyond any quantity in
/// SI units these figures show.
pub const MAX_PLOTTED: f64 = 1e30;

/// Whether `v` is drawn: finite and at most [`MAX_PLOTTED`] in magnitude.
fn plottable(v: f64) -> bool {
    v.is_finite() && v.abs() <= MAX_PLOTTED
}

/// A given axis range, or `None` when it is not a drawable one.
fn given(r: Option<(f64, f64)>) -> Option<(f64, f64)> {
    r.filter(|&(a, b)| plottable(a) && plottable(b) && a < b)
}

fn finite_points(panel: &Panel) -> impl Iterator<Item = (f64, f64)> + '_ {
    panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().copied())
        .filter(|&(x, y)| plottable(x) && plottable(y))
}

/// The x range: given, or the data's (padded 4 % where dots would sit on
/// the frame).
fn x_range(panel: &Panel) -> (f64, f64) {
    if let Some(r) = given(panel.x_range) {
        return r;
    }
    let dots = panel.lines.iter().any(|l| l.stroke == Stroke::Dots);
    let (mut x0, mut x1) = (f64::MAX, f64::MIN);
    for (x, _) in finite_points(panel) {
        x0 = x0.min(x);
        x1 = x1.max(x);
    }
    if x0 > x1 {
        return (0.0, 1.0);
    }
    if x0 == x1 {
        return (x0 - 0.5, x1 + 0.5);
    }
    if dots && !panel.log_x {
        let pad = 0.04 * (x1 - x0);
        return (x0 - pad, x1 + pad);
    }
    (x0, x1)
}

/// A corner of the plotting area.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Corner {
    right: bool,
    top: bool,
}

/// Legend corners in the order they are tried.
const CORNERS: [Corner; 4] = [
    Corner {
        right: true,
        top: true,
    },
    Corner {
        right: true,
        top: false,
    },
    Corner {
        right: false,
        top: true,
    },
    Corner {
        right: false,
        top: false,
    },
];

/// The y range (data, marks and finite band edges, padded 8 %) and the
/// legend corner that covers no point of a curve; if every corner covers
/// one, the range grows at the top until the upper right is free.
fn y_range_and_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    (x0, x1): (f64, f64),
) -> (f64, f64, Corner) {
    let (mut y0, mut y1) = match given(panel.y_range) {
        Some(r) => r,
        None => {
            let (mut y0, mut y1) = (f64::MAX, f64::MIN);
            let marks = panel.h_marks.iter().map(|m| m.value);
            let bands = panel.bands.iter().flat_map(|b| [b.lo, b.hi]);
            for y in finite_points(panel).map(|p| p.1).chain(marks).chain(bands) {
                if plottable(y) {
                    y0 = y0.min(y);
                    y1 = y1.max(y);
                }
            }
            if y0 > y1 {
                (y0, y1) = (0.0, 1.0);
            }
            if y1 - y0 <= 1e-12 * y1.abs().max(1.0) {
                // a constant curve: a unit-sized range around it
                let half = 0.5 * y1.abs().max(1.0);
                (y0 - half, y1 + half)
            } else {
                let pad = (y1 - y0) * 0.08;
                (y0 - pad, y1 + pad)
            }
        }
    };
    let labels: Vec<&str> = panel
        .lines
        .iter()
        .map(|l| l.label.as_str())
        .filter(|l| !l.is_empty())
        .collect();
    if labels.is_empty() || panel.equal_axes {
        return (y0, y1, CORNERS[0]);
    }
    // the legend's size as a fraction of the plotting area (which is the
    // panel less its caption, label areas and margins)
    let style = legend_font();
    let text_w = labels
        .iter()
        .map(|l| {
            area.estimate_text_size(l, &style)
                .map_or(8 * l.len() as i32, |d| d.0 as i32)
        })
        .max()
        .unwrap_or(0);
    let (lw, lh) = legend_size(text_w, labels.len());
    let (w, h) = area.dim_in_pixel();
    let plot_w = (w as f64 - 70.0 - 16.0).max(1.0);
    let plot_h = (h as f64 - 26.0 - 32.0 - 16.0).max(1.0);
    // the legend plus its inset and a few pixels of air
    let fw = ((lw + 2 * LEGEND_PAD) as f64 * 1.05 / plot_w).min(1.0);
    let fh = ((lh + 2 * LEGEND_PAD) as f64 * 1.05 / plot_h).min(0.9);
    let nx = |x: f64| {
        if panel.log_x && x > 0.0 && x0 > 0.0 {
            (x / x0).ln() / (x1 / x0).ln()
        } else {
            (x - x0) / (x1 - x0)
        }
    };
    let covered = |corner: &Corner, y0: f64, y1: f64| -> bool {
        let (right, top) = (corner.right, corner.top);
        finite_points(panel).any(|(x, y)| {
            let (u, v) = (nx(x), (y - y0) / (y1 - y0));
            let in_x = if right { u >= 1.0 - fw } else { u <= fw };
            let in_y = if top { v >= 1.0 - fh } else { v <= fh };
            in_x && in_y && (0.0..=1.0).contains(&u) && (0.0..=1.0).contains(&v)
        })
    };
    if let Some(c) = CORNERS.iter().find(|c| !covered(c, y0, y1)) {
        return (y0, y1, *c);
    }
    if panel.y_range.is_none() {
        // data then fill the lower 1 - fh of the plot, the legend the rest
        y1 = y0 + (y1 - y0) / (1.0 - fh * 1.05);
    } else {
        y0 = y0.min(y1);
    }
    (y0, y1, CORNERS[0])
}

fn draw_panel<DB, X>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    x_spec: X,
    (y0, y1): (f64, f64),
    corner: Corner,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend,
    X: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(70)
        .build_cartesian_2d(x_spec, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .draw()?;
    let xr = chart.x_range();
    let (x0, x1) = (xr.start, xr.end);
    let clip = |v: f64| v.clamp(y0, y1);
    // band labels side by side (narrow bands would stack them), mark
    // labels one below the other (close marks would overlap them)
    for (k, b) in panel.bands.iter().enumerate() {
        let (lo, hi) = (clip(b.lo), clip(b.hi));
        if hi <= lo {
            continue;
        }
        chart.draw_series(std::iter::once(Rectangle::new(
            [(x0, lo), (x1, hi)],
            b.color.mix(0.13).filled(),
        )))?;
        // the label sits on the band's lower edge (a thin band's label
        // reaches above it), or under the top for a band open below
        let (label_y, dy) = if b.lo.is_finite() { (lo, -15) } else { (hi, 3) };
        chart.draw_series(std::iter::once(
            EmptyElement::at((x0, label_y))
                + Text::new(
                    b.label.clone(),
                    (6 + 200 * k as i32, dy),
                    ("sans-serif", 13).into_font().color(&b.color),
                ),
        ))?;
    }
    let mark_style = GREY.stroke_width(1);
    for m in &panel.h_marks {
        chart.draw_series(DashedLineSeries::new(
            [(x0, m.value), (x1, m.value)],
            6,
            4,
            mark_style,
        ))?;
        chart.draw_series(std::iter::once(
            EmptyElement::at((x0, m.value))
                + Text::new(
                    m.label.clone(),
                    (6, -15),
                    ("sans-serif", 12).into_font().color(&GREY),
                ),
        ))?;
    }
    for (k, m) in panel.v_marks.iter().enumerate() {
        chart.draw_series(DashedLineSeries::new(
            [(m.value, y0), (m.value, y1)],
            6,
            4,
            mark_style,
        ))?;
        chart.draw_series(std::iter::once(
            EmptyElement::at((m.value, y1))
                + Text::new(
                    m.label.clone(),
                    (5, 4 + 15 * k as i32),
                    ("sans-serif", 12).into_font().color(&BLACK),
                ),
        ))?;
    }
    for l in &panel.lines {
        let style = l.color.mix(l.opacity).stroke_width(l.width);
        let pts = l
            .points
            .iter()
            .copied()
            .filter(|&(x, y)| plottable(x) && plottable(y));
        match l.stroke {
            Stroke::Solid => chart.draw_series(LineSeries::new(pts, style))?,
            Stroke::Dashed => chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))?,
            Stroke::Dotted => chart.draw_series(DashedLineSeries::new(pts, 3, 4, style))?,
            Stroke::Dots => {
                let r = l.width.max(2);
                let fill = l.color.mix(l.opacity).filled();
                chart.draw_series(pts.map(move |p| Circle::new(p, r, fill)))?
            }
        };
    }
    draw_legend(
        &chart.plotting_area().strip_coord_spec(),
        &panel.lines,
        corner,
    )?;
    Ok(())
}

/// Legend geometry \[px\]: row height, symbol length, inner padding,
/// inset from the plot's corner.
const LEGEND_ROW: i32 = 16;
const LEGEND_SYMBOL: i32 = 24;
const LEGEND_PAD: i32 = 6;

/// The legend's size \[px\] for labels `text_w` wide at most, `rows` rows.
fn legend_size(text_w: i32, rows: usize) -> (i32, i32) {
    (
        3 * LEGEND_PAD + LEGEND_SYMBOL + text_w + 4,
        2 * LEGEND_PAD + rows as i32 * LEGEND_ROW,
    )
}

fn legend_font() -> TextStyle<'static> {
    ("sans-serif", 12).into_font().into()
}

/// Draws the labelled curves' legend in `corner` of the plotting area
/// `area` (pixel coordinates).
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    lines: &[Line],
    corner: Corner,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let entries: Vec<&Line> = lines.iter().filter(|l| !l.label.is_empty()).collect();
    if entries.is_empty() {
        return Ok(());
    }
    let font = legend_font();
    let text_w = entries
        .iter()
        .map(|l| {
            area.estimate_text_size(&l.label, &font)
                .map_or(0, |d| d.0 as i32)
        })
        .max()
        .unwrap_or(0);
    let (w, h) = legend_size(text_w, entries.len());
    let (aw, ah) = area.dim_in_pixel();
    let (aw, ah) = (aw as i32, ah as i32);
    let x0 = if corner.right {
        aw - w - LEGEND_PAD
    } else {
        LEGEND_PAD
    };
    let y0 = if corner.top {
        LEGEND_PAD
    } else {
        ah - h - LEGEND_PAD
    };
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        WHITE.mix(0.92).filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        BLACK.stroke_width(1),
    ))?;
    for (k, l) in entries.iter().enumerate() {
        let y = y0 + LEGEND_PAD + k as i32 * LEGEND_ROW + LEGEND_ROW / 2;
        let xs = x0 + LEGEND_PAD;
        let style = l.color.mix(l.opacity).stroke_width(l.width.min(5));
        let dashes: &[(i32, i32)] = match l.stroke {
            Stroke::Solid => &[(0, LEGEND_SYMBOL)],
            Stroke::Dashed => &[(0, 9), (14, LEGEND_SYMBOL)],
            Stroke::Dotted => &[(0, 3), (7, 10), (14, 17), (21, LEGEND_SYMBOL)],
            Stroke::Dots => &[],
        };
        for &(a, b) in dashes {
            area.draw(&PathElement::new(vec![(xs + a, y), (xs + b, y)], style))?;
        }
        if l.stroke == Stroke::Dots {
            area.draw(&Circle::new(
                (xs + LEGEND_SYMBOL / 2, y),
                l.width.clamp(2, 5),
                l.color.mix(l.opacity).filled(),
            ))?;
        }
        area.draw(&Text::new(
            l.label.clone(),
            (xs + LEGEND_SYMBOL + LEGEND_PAD, y - 7),
            font.clone(),
        ))?;
    }
    Ok(())
}

/// A plotting error naming the file.
pub(crate) fn err(path: &Path, e: impl std::fmt::Display) -> FigureError {
    FigureError {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panel(points: Vec<(f64, f64)>) -> Panel {
        Panel::time("t", "y [m]", vec![Line::new("a curve", BLUE, points)])
    }

    fn corner_and_range(p: &Panel) -> (f64, f64, Corner) {
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (1000, 280))
            .into_drawing_area()
            .strip_coord_spec();
        ensure_font(Path::new("x.svg")).unwrap();
        y_range_and_legend(&root, p, x_range(p))
    }

    #[test]
    fn the_legend_goes_where_no_curve_is_or_above_the_data() {
        // a curve rising to the upper right: the lower right is free
        let rising: Vec<(f64, f64)> = (0..=100).map(|k| (k as f64, k as f64)).collect();
        let (_, _, c) = corner_and_range(&panel(rising));
        assert_eq!(
            c,
            Corner {
                right: true,
                top: false
            }
        );
        // a curve through all four corners: headroom is added on top, and
        // the data stay below the legend's share of the height
        let zigzag: Vec<(f64, f64)> = (0..=100)
            .map(|k| (k as f64, if k % 2 == 0 { 0.0 } else { 1.0 }))
            .collect();
        let (y0, y1, c) = corner_and_range(&panel(zigzag));
        assert_eq!(
            c,
            Corner {
                right: true,
                top: true
            }
        );
        assert!(y0 < 0.0 && y1 > 1.3, "{y0}..{y1}");
    }

    /// NaN, infinities, 1e308 and constant curves, and ranges given out of
    /// bounds: every panel is drawn (with a finite range) and the file is
    /// written, instead of plotters' tick search running forever.
    #[test]
    fn hostile_values_are_left_out_and_ranges_kept_finite() {
        let big = vec![
            (0.0, 1e308),
            (1.0, -1e308),
            (2.0, f64::NAN),
            (3.0, f64::INFINITY),
        ];
        let mut fixed = panel(vec![(0.0, 1.0), (1.0, 2.0)]);
        fixed.y_range = Some((-f64::MAX, f64::MAX));
        fixed.x_range = Some((f64::NAN, 1.0));
        let fig = Figure::stacked(
            "hostile",
            vec![
                panel(big.clone()),
                panel(vec![(0.0, 1e305), (1.0, 1e305)]),
                panel(vec![(0.0, 3.0), (1.0, 3.0), (2.0, 3.0)]),
                panel(vec![(1e308, 0.0), (f64::NEG_INFINITY, 1.0)]),
                fixed,
            ],
        );
        for p in &fig.panels {
            let (x0, x1) = x_range(p);
            assert!(x0.is_finite() && x1.is_finite() && x0 < x1, "{x0} {x1}");
        }
        let (y0, y1, _) = corner_and_range(&fig.panels[0]);
        assert!(y0.is_finite() && y1.is_finite() && y0 < y1);
        let dir = std::env::temp_dir().join(format!("amb-figure-hostile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        render_svg(&fig, &dir.join("h.svg")).unwrap();
        render_png(&fig, &dir.join("h.png")).unwrap();
        assert!(std::fs::metadata(dir.join("h.png")).unwrap().len() > 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
