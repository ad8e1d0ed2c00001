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

mod model;
mod render;

use std::path::PathBuf;

pub use model::{
    missing_glyphs, Band, Figure, Line, Mark, Panel, Stroke, BLUE, FONT, GREEN, GREY, ORANGE,
    PURPLE, RED,
};
pub use plotters::style::RGBColor;
pub use render::{ensure_font, render_png, render_svg, MAX_PLOTTED};

/// Drawing a figure failed.
#[derive(Debug, Clone, thiserror::Error)]
#[error("plotting {}: {message}", path.display())]
pub struct FigureError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}
