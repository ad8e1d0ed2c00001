//! Files of `amb-rig campbell --out DIR`: `campbell.json`, the Campbell
//! diagram and the mode shapes (PNG and SVG).

use std::path::Path;

use amb_plants::flexible::Whirl;

use super::figure::{self, Figure, Line, Mark, Panel, Stroke, BLUE, GREY, ORANGE, RED};
use crate::error::RigError;
use amb_analysis::campbell::{CampbellReport, ModeAtSpeed};

/// Writes `campbell.json`, `campbell.png/.svg` and `mode_shapes.png/.svg`
/// into `dir`.
pub fn write(dir: &Path, r: &CampbellReport) -> Result<(), RigError> {
    crate::io::write_text(
        &dir.join("campbell.json"),
        &serde_json::to_string_pretty(r)?,
    )?;
    plot_campbell(&dir.join("campbell.png"), r)?;
    plot_shapes(&dir.join("mode_shapes.png"), r)
}

fn plot_campbell(path: &Path, r: &CampbellReport) -> Result<(), RigError> {
    let count = r.modes.iter().map(Vec::len).max().unwrap_or(0);
    let mut lines = Vec::new();
    for k in 0..count {
        let pts = r
            .speeds_rpm
            .iter()
            .zip(&r.modes)
            .filter_map(|(&rpm, ms)| Some((rpm, ms.get(k)?.frequency_hz)))
            .collect();
        lines.push(Line::new("", GREY, pts).width(1));
    }
    for (label, whirl, color) in [
        ("forward whirl", Whirl::Forward, ORANGE),
        ("backward whirl", Whirl::Backward, BLUE),
    ] {
        let pts = r
            .speeds_rpm
            .iter()
            .zip(&r.modes)
            .flat_map(|(&rpm, ms)| {
                ms.iter()
                    .filter(move |m| m.whirl == whirl)
                    .map(move |m| (rpm, m.frequency_hz))
            })
            .collect();
        lines.push(Line::new(label, color, pts).stroke(Stroke::Dots).width(3));
    }
    let top = r
        .frequencies_hz
        .iter()
        .flatten()
        .copied()
        .fold(0.0, f64::max);
    let (lo, hi) = (
        r.speeds_rpm.first().copied().unwrap_or(0.0),
        r.speeds_rpm.last().copied().unwrap_or(0.0),
    );
    lines.push(
        Line::new("1× (rpm / 60)", RED, vec![(lo, lo / 60.0), (hi, hi / 60.0)])
            .stroke(Stroke::Dashed),
    );
    let mut p = Panel::new(
        format!(
            "whirl frequencies on bearings of {:.3e} N/m",
            r.bearing_stiffness_n_per_m
        ),
        "speed [rpm]",
        "frequency [Hz]",
        lines,
    );
    p.y_range = Some((0.0, 1.05 * top.max(hi / 60.0)));
    p.v_marks = r
        .critical_speeds
        .iter()
        .map(|c| Mark {
            value: c.rpm,
            label: format!("critical {:.0} rpm", c.rpm),
        })
        .collect();
    figure::write(
        path,
        &Figure::stacked("Campbell diagram of the finite-element rotor", vec![p]),
    )
}

fn plot_shapes(path: &Path, r: &CampbellReport) -> Result<(), RigError> {
    let (Some(first), Some(last)) = (r.modes.first(), r.modes.last()) else {
        return Ok(());
    };
    let (s0, s1) = (r.speeds_rpm[0], r.speeds_rpm[r.speeds_rpm.len() - 1]);
    let mm = |z: f64| 1e3 * z;
    let mut panels = Vec::new();
    for k in 0..first.len().min(last.len()) {
        let line = |m: &ModeAtSpeed, label: String, color, stroke| {
            let pts = r
                .nodes_m
                .iter()
                .zip(&m.shape)
                .map(|(&z, &s)| (mm(z), s))
                .collect();
            Line::new(label, color, pts).stroke(stroke)
        };
        let mut lines = vec![line(
            &first[k],
            format!("{s0:.0} rpm: {:.1} Hz", first[k].frequency_hz),
            BLUE,
            Stroke::Solid,
        )];
        if r.modes.len() > 1 {
            lines.push(line(
                &last[k],
                format!("{s1:.0} rpm: {:.1} Hz", last[k].frequency_hz),
                ORANGE,
                Stroke::Dashed,
            ));
        }
        let mut p = Panel::new(
            format!("mode {k}"),
            "position along the shaft [mm]",
            "displacement [-]",
            lines,
        );
        p.y_range = Some((-1.15, 1.6));
        p.v_marks = r
            .bearings_m
            .iter()
            .map(|&z| Mark {
                value: mm(z),
                label: "bearing".into(),
            })
            .chain(r.sensors_m.iter().map(|&z| Mark {
                value: mm(z),
                label: "sensor".into(),
            }))
            .collect();
        panels.push(p);
    }
    figure::write(
        path,
        &Figure::grid(
            "mode shapes of the finite-element rotor (one bending plane)",
            panels,
            2,
            (560, 360),
        ),
    )
}
