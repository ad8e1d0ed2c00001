//! The figure of `amb-rig analyse`: sensitivity against the ISO 14839-3
//! zones, and the loop transfer's magnitude and unwrapped phase with the
//! stability margins marked.

use std::path::Path;

use super::figure::{self, Band, Figure, Line, Mark, Panel, Stroke, BLUE, GREEN, ORANGE, RED};
use crate::error::RigError;
use amb_analysis::one_dof::AnalysisReport;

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

/// Where the unwrapped phase crosses an odd multiple of 180 deg: the
/// frequency \[Hz\] and `|L|` there \[dB\] (log-frequency interpolation).
/// The gain margin at such a crossover is `-|L|`.
fn phase_crossovers(phase: &[(f64, f64)], loop_db: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for k in 1..phase.len().min(loop_db.len()) {
        let ((f0, p0), (f1, p1)) = (phase[k - 1], phase[k]);
        // the odd multiples of 180 deg between p0 and p1
        let (lo, hi) = (p0.min(p1), p0.max(p1));
        let mut n = ((lo - 180.0) / 360.0).ceil();
        while 180.0 + 360.0 * n <= hi {
            let target = 180.0 + 360.0 * n;
            if p1 != p0 && target != p0 {
                let t = (target - p0) / (p1 - p0);
                let f = (f0.ln() + t * (f1.ln() - f0.ln())).exp();
                let db = loop_db[k - 1] + t * (loop_db[k] - loop_db[k - 1]);
                out.push((f, db));
            }
            n += 1.0;
        }
    }
    out
}

/// The sensitivity and Bode figure of `amb-rig analyse` to
/// `dir/sensitivity.png` (and `.svg`).
pub fn plot_analysis(dir: &Path, a: &AnalysisReport) -> Result<(), RigError> {
    let fr = &a.frequency_response;
    let db = |v: f64| 20.0 * v.log10();
    let [l_ab, l_bc, l_cd] = a.zone_limits.map(db);
    let mut sens = Panel::new(
        "(a) sensitivity |S| and complementary sensitivity |T| in the ISO 14839-3 zones",
        "frequency [Hz]",
        "magnitude [dB]",
        vec![
            Line::new(
                "|S| analytic",
                BLUE,
                fr.iter().map(|p| (p.f_hz, p.sensitivity_db)).collect(),
            ),
            Line::new(
                "|T| analytic",
                ORANGE,
                fr.iter().map(|p| (p.f_hz, p.complementary_db)).collect(),
            ),
            Line::new(
                "|S| sine injection (nonlinear rig)",
                GREEN,
                a.injection
                    .iter()
                    .map(|p| (p.f_hz, p.measured_db))
                    .collect(),
            )
            .stroke(Stroke::Dots)
            .width(4),
        ],
    );
    sens.log_x = true;
    sens.bands = vec![
        Band {
            lo: f64::NEG_INFINITY,
            hi: l_ab,
            label: format!("zone A: peak |S| below {l_ab:.1} dB"),
            color: GREEN,
        },
        Band {
            lo: l_ab,
            hi: l_bc,
            label: format!("B: {l_ab:.1}-{l_bc:.1} dB"),
            color: BLUE,
        },
        Band {
            lo: l_bc,
            hi: l_cd,
            label: format!("C: {l_bc:.1}-{l_cd:.1} dB"),
            color: ORANGE,
        },
        Band {
            lo: l_cd,
            hi: f64::INFINITY,
            label: format!("D: above {l_cd:.1} dB"),
            color: RED,
        },
    ];

    let loop_db: Vec<f64> = fr.iter().map(|p| p.loop_db).collect();
    let phase = unwrap_deg(fr.iter().map(|p| (p.f_hz, p.loop_phase_deg)));
    let crossings = phase_crossovers(&phase, &loop_db);
    let mut gain_marks: Vec<Mark> = crossings
        .iter()
        .map(|&(f, l)| Mark {
            value: f,
            label: format!("GM {:+.1} dB at {f:.0} Hz", -l),
        })
        .collect();
    let mut phase_marks = Vec::new();
    if let (Some(pm), Some(fc)) = (a.phase_margin_deg, a.crossover_hz) {
        let mark = Mark {
            value: fc,
            label: format!("PM {pm:.1}° at {fc:.0} Hz"),
        };
        gain_marks.push(mark.clone());
        phase_marks.push(mark);
    }
    let mut mag = Panel::new(
        "(b) loop transfer |L| (gain margins where the phase crosses ±180° + k 360°)",
        "frequency [Hz]",
        "magnitude [dB]",
        vec![Line::new(
            "|L|",
            BLUE,
            fr.iter().map(|p| (p.f_hz, p.loop_db)).collect(),
        )],
    );
    mag.log_x = true;
    mag.h_marks = vec![Mark {
        value: 0.0,
        label: "0 dB".into(),
    }];
    mag.v_marks = gain_marks;

    let (p_lo, p_hi) = phase
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &(_, p)| (a.min(p), b.max(p)));
    let mut h_marks = Vec::new();
    let mut n = ((p_lo - 180.0) / 360.0).floor();
    while 180.0 + 360.0 * n <= p_hi + 360.0 {
        let v = 180.0 + 360.0 * n;
        if v >= p_lo - 90.0 && v <= p_hi + 90.0 {
            h_marks.push(Mark {
                value: v,
                label: format!("{v:.0}°"),
            });
        }
        n += 1.0;
    }
    let mut ph = Panel::new(
        "(c) loop transfer phase, unwrapped (phase margin at the gain crossover)",
        "frequency [Hz]",
        "phase [deg]",
        vec![Line::new("arg L", BLUE, phase)],
    );
    ph.log_x = true;
    ph.h_marks = h_marks;
    ph.v_marks = phase_marks;

    let mut fig = Figure::stacked(
        format!(
            "OF-MPC loop: peak |S| = {:.2} dB ({:.0} Hz), zone {}",
            a.peak_sensitivity_db, a.peak_frequency_hz, a.zone
        ),
        vec![sens, mag, ph],
    );
    fig.panel_size = (1000, 300);
    figure::write(&dir.join("sensitivity.png"), &fig)
}

#[cfg(test)]
mod tests {
    use super::{phase_crossovers, unwrap_deg};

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

    #[test]
    fn crossovers_interpolate_in_log_frequency() {
        // phase 200 -> 160 deg between 10 and 1000 Hz crosses 180 deg at
        // the geometric middle, 100 Hz, where |L| is halfway: -10 dB
        let phase = [(10.0, 200.0), (1000.0, 160.0)];
        let c = phase_crossovers(&phase, &[0.0, -20.0]);
        assert_eq!(c.len(), 1);
        assert!(
            (c[0].0 - 100.0).abs() < 1e-9 && (c[0].1 + 10.0).abs() < 1e-12,
            "{c:?}"
        );
        // -170 -> -560 deg crosses -180 and -540
        let c = phase_crossovers(&[(1.0, -170.0), (2.0, -560.0)], &[0.0, 0.0]);
        assert_eq!(c.len(), 2, "{c:?}");
    }
}
