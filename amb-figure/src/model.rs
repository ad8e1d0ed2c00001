//! The figure as data: curves, reference lines, bands, panels, the grid,
//! the palette and the shipped font; the checks a figure passes before it
//! is drawn.

use std::path::Path;

use plotters::style::RGBColor;

use crate::render::err;
use crate::FigureError;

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
}
