//! The rig's figures: the library's figure model ([`amb_figure`]) and the
//! one way the rig writes a figure, as PNG and beside it as SVG, each
//! atomically.

use std::path::Path;

pub use amb_figure::{
    Band, Figure, Line, Mark, Panel, Stroke, BLUE, GREEN, GREY, ORANGE, PURPLE, RED,
};

use crate::error::RigError;

fn plot_err(e: amb_figure::FigureError) -> RigError {
    RigError::Plot {
        path: e.path,
        message: e.message,
    }
}

/// Writes `fig` to `path` (PNG) and beside it with the extension `svg`,
/// each atomically.
pub(crate) fn write(path: &Path, fig: &Figure) -> Result<(), RigError> {
    crate::io::atomic(path, |tmp| {
        amb_figure::render_png(fig, tmp).map_err(plot_err)
    })?;
    let svg = path.with_extension("svg");
    crate::io::atomic(&svg, |tmp| {
        amb_figure::render_svg(fig, tmp).map_err(plot_err)
    })
}
