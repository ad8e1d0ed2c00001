//! # amb-figure
//!
//! A figure as data (panels of curves, reference lines, shaded bands) and
//! its one renderer, which draws every figure as PNG for viewing and SVG
//! for papers and slides ([`render_png`], [`render_svg`]).
//!
//! All text goes through the shipped font ([`FONT`], DejaVu Sans, drawn by
//! plotters' pure-Rust `ab_glyph` path); a text with a character the font
//! lacks is refused ([`FigureError`] naming the text) rather than drawn
//! as a blank box. Legends are placed in the corner their curves leave
//! free; when no corner is free the panel grows headroom for them.
//!
//! ```no_run
//! use amb_figure::{render_png, Figure, Line, Panel, BLUE};
//!
//! let points = (0..100).map(|k| (k as f64 * 1e-3, (k as f64 * 0.1).sin())).collect();
//! let fig = Figure::stacked("a sine", vec![Panel::time("y", "y [m]", vec![Line::new("y", BLUE, points)])]);
//! render_png(&fig, std::path::Path::new("sine.png"))?;
//! # Ok::<(), amb_figure::FigureError>(())
//! ```

#![warn(missing_docs)]

use std::path::{Path, PathBuf};

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

pub use plotters::style::RGBColor;

/// Drawing a figure failed.
#[derive(Debug, Clone, thiserror::Error)]
#[error("plotting {}: {message}", path.display())]
pub struct FigureError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// The font of every plot: DejaVu Sans, shipped in `assets/fonts` under its
/// licence (Bitstream Vera, `LICENSE-DejaVu.txt`) and rendered by plotters'
/// pure-Rust `ab_glyph` path, so plotting needs no system font library.
pub static FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Blue (the matplotlib tab10 palette).
pub const BLUE: RGBColor = RGBColor(31, 119, 180);
/// Orange (the matplotlib tab10 palette).
pub const ORANGE: RGBColor = RGBColor(255, 127, 14);
/// Green (the matplotlib tab10 palette).
pub const GREEN: RGBColor = RGBColor(44, 160, 44);
/// Grey (the matplotlib tab10 palette).
pub const GREY: RGBColor = RGBColor(90, 90, 90);
/// Red (the matplotlib tab10 palette).
pub const RED: RGBColor = RGBColor(214, 39, 40);
/// Purple (the matplotlib tab10 palette).
pub const PURPLE: RGBColor = RGBColor(148, 103, 189);

/// How a curve is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stroke {
    /// A continuous line.
    Solid,
    /// Dashes (the paper's "dashed line").
    Dashed,
    /// Short dashes (the paper's "dotted line").
    Dotted,
    /// Filled circles at the points, no line.
    Dots,
}

/// One curve of a panel.
#[derive(Debug, Clone)]
pub struct Line {
    /// Legend text; empty keeps the curve out of the legend.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// The points `(x, y)` in axis units; non-finite ones break the curve.
    pub points: Vec<(f64, f64)>,
    /// How it is stroked.
    pub stroke: Stroke,
    /// Stroke width (or dot radius) \[px\].
    pub width: u32,
    /// Opacity in `(0, 1]`.
    pub opacity: f64,
}

impl Line {
    /// A solid curve, 2 px.
    pub fn new(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            color,
            points,
            stroke: Stroke::Solid,
            width: 2,
            opacity: 1.0,
        }
    }

    /// With `stroke`.
    pub fn stroke(mut self, stroke: Stroke) -> Self {
        self.stroke = stroke;
        self
    }

    /// With the width (or dot radius) `width` \[px\].
    pub fn width(mut self, width: u32) -> Self {
        self.width = width;
        self
    }

    /// With the opacity `opacity` in `(0, 1]`.
    pub fn opacity(mut self, opacity: f64) -> Self {
        self.opacity = opacity;
        self
    }
}

/// A labelled dashed reference line at a constant value.
#[derive(Debug, Clone)]
pub struct Mark {
    /// The value in axis units.
    pub value: f64,
    /// Legend text.
    pub label: String,
}

/// A labelled shaded band `lo..hi` of the y axis (infinite ends allowed).
#[derive(Debug, Clone)]
pub struct Band {
    /// Lower edge in axis units.
    pub lo: f64,
    /// Upper edge.
    pub hi: f64,
    /// Legend text.
    pub label: String,
    /// Colour (drawn translucent).
    pub color: RGBColor,
}

/// One chart of a figure.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Title.
    pub title: String,
    /// The x axis' label, with its unit.
    pub x_label: String,
    /// The y axis' label, with its unit.
    pub y_label: String,
    /// The curves.
    pub lines: Vec<Line>,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// The x range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// The y range; `None` fits the data, the marks and the finite band
    /// edges.
    pub y_range: Option<(f64, f64)>,
    /// Horizontal reference lines.
    pub h_marks: Vec<Mark>,
    /// Vertical reference lines.
    pub v_marks: Vec<Mark>,
    /// Shaded bands of the y axis.
    pub bands: Vec<Band>,
    /// Same range on both axes (orbits).
    pub equal_axes: bool,
}

impl Panel {
    /// A panel of `lines` with its title and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        lines: Vec<Line>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            lines,
            log_x: false,
            x_range: None,
            y_range: None,
            h_marks: Vec::new(),
            v_marks: Vec::new(),
            bands: Vec::new(),
            equal_axes: false,
        }
    }

    /// A panel over time \[s\].
    pub fn time(title: impl Into<String>, y_label: impl Into<String>, lines: Vec<Line>) -> Self {
        Self::new(title, "time [s]", y_label, lines)
    }
}

/// A titled grid of panels, filled row by row.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Title.
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Columns of the grid.
    pub columns: usize,
    /// Size of one panel \[px\].
    pub panel_size: (u32, u32),
}

impl Figure {
    /// One column of 1000 x 280 px panels.
    pub fn stacked(title: impl Into<String>, panels: Vec<Panel>) -> Self {
        Self {
            title: title.into(),
            panels,
            columns: 1,
            panel_size: (1000, 280),
        }
    }

    /// `columns` columns of `panel_size` \[px\] panels, filled row by row.
    pub fn grid(
        title: impl Into<String>,
        panels: Vec<Panel>,
        columns: usize,
        panel_size: (u32, u32),
    ) -> Self {
        Self {
            title: title.into(),
            panels,
            columns,
            panel_size,
        }
    }

    /// The size of the whole figure \[px\].
    pub fn size(&self) -> (u32, u32) {
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        (
            self.panel_size.0 * cols as u32,
            self.panel_size.1 * rows as u32 + 40,
        )
    }

    /// Every text the figure draws apart from tick numbers.
    pub fn texts(&self) -> Vec<&str> {
        let mut t = vec![self.title.as_str()];
        for p in &self.panels {
            t.extend([p.title.as_str(), p.x_label.as_str(), p.y_label.as_str()]);
            t.extend(p.lines.iter().map(|l| l.label.as_str()));
            t.extend(p.h_marks.iter().chain(&p.v_marks).map(|m| m.label.as_str()));
            t.extend(p.bands.iter().map(|b| b.label.as_str()));
        }
        t
    }

    /// Refuses a figure without a title, a panel without a title or axis
    /// labels, and any text with a character [`FONT`] has no glyph for.
    pub fn check(&self, path: &Path) -> Result<(), FigureError> {
        let bad = |message: String| Err(err(path, message));
        if self.title.trim().is_empty() {
            return bad("the figure has no title".into());
        }
        for (k, p) in self.panels.iter().enumerate() {
            for (what, text) in [
                ("title", &p.title),
                ("x label", &p.x_label),
                ("y label", &p.y_label),
            ] {
                if text.trim().is_empty() {
                    return bad(format!("panel {} has no {what}", k + 1));
                }
            }
        }
        for text in self.texts() {
            let missing = missing_glyphs(text);
            if !missing.is_empty() {
                return bad(format!(
                    "the text {text:?} uses {missing:?}, which the shipped font has no glyph for"
                ));
            }
        }
        Ok(())
    }
}

/// The characters of `text` that [`FONT`] has no glyph for (all of them if
/// the font cannot be read).
pub fn missing_glyphs(text: &str) -> Vec<char> {
    use ab_glyph::Font;
    match ab_glyph::FontRef::try_from_slice(FONT) {
        Ok(font) => text
            .chars()
            .filter(|&c| !c.is_whitespace() && font.glyph_id(c).0 == 0)
            .collect(),
        Err(_) => text.chars().collect(),
    }
}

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

fn finite_points(panel: &Panel) -> impl Iterator<Item = (f64, f64)> + '_ {
    panel
        .lines
        .iter()
        .flat_map(|l| l.points.iter().copied())
        .filter(|(x, y)| x.is_finite() && y.is_finite())
}

/// The x range: given, or the data's (padded 4 % where dots would sit on
/// the frame).
fn x_range(panel: &Panel) -> (f64, f64) {
    if let Some(r) = panel.x_range {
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
    let (mut y0, mut y1) = match panel.y_range {
        Some(r) => r,
        None => {
            let (mut y0, mut y1) = (f64::MAX, f64::MIN);
            let marks = panel.h_marks.iter().map(|m| m.value);
            let bands = panel.bands.iter().flat_map(|b| [b.lo, b.hi]);
            for y in finite_points(panel).map(|p| p.1).chain(marks).chain(bands) {
                if y.is_finite() {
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
            .filter(|(x, y)| x.is_finite() && y.is_finite());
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
fn err(path: &Path, e: impl std::fmt::Display) -> FigureError {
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

    #[test]
    fn a_character_without_a_glyph_is_refused_naming_the_text() {
        assert!(missing_glyphs("d_hat [µm], 27.6°, ±180°, |S| < 9.5 dB").is_empty());
        let fig = Figure::stacked("磁気軸受", vec![panel(vec![(0.0, 0.0), (1.0, 1.0)])]);
        let e = fig.check(Path::new("x.png")).unwrap_err().to_string();
        assert!(e.contains("磁気軸受") && e.contains("no glyph"), "{e}");
        let mut fig = Figure::stacked("ok", vec![panel(vec![(0.0, 0.0)])]);
        fig.panels[0].y_label = " ".into();
        let e = fig.check(Path::new("x.png")).unwrap_err().to_string();
        assert!(e.contains("panel 1 has no y label"), "{e}");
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
}
