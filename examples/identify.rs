//! Identification through the library (`amb::ident`), without the `amb-rig`
//! shell: reads a trace CSV itself (a header row, one row per controller
//! period; the columns `t_s`, `y_m` and the current as `u_a` plus an
//! optional excitation `i_d_a`, or as the coil currents `i1_a`, `i2_a`;
//! optionally the known force `f_ext_n`, the names of `amb-rig`'s traces)
//! and identifies `k_i`, `k_q` and the moving mass with 95 % intervals.
//!
//! Run: `cargo run --release --example identify -- TRACE.csv` (for example
//! `out/ident/ident_stepped_sine.csv` from `amb-rig run ident --out
//! out/ident`). Without an argument it first records such a trace with the
//! library (the OF-MPC on the nonlinear rig, 5-80 Hz tones of 60 mA on the
//! control current, a known +-0.5 N square wave on the mass, the paper's
//! sensor noise), writes it to `target/identify-example.csv` and reads that,
//! checking the result against eq (2)'s linearisation (13.69 N/A,
//! 11410 N/m, DESIGN.md).

use std::collections::HashMap;
use std::error::Error;
use std::path::{Path, PathBuf};

use amb::ident::{identify, Trace};
use amb::mpc::{Formulation, OfMpcSpec};
use amb::plants::one_dof::{OneDofAmb, OneDofConfig};
use amb::plants::schedule::Tone;
use amb::plants::Schedule;
use amb::prelude::*;
use nalgebra::DVector;

const TS: f64 = 200e-6;

/// The columns of the CSV at `path` by name (empty cells and `NaN` read as NaN).
fn read_csv(path: &Path) -> Result<HashMap<String, Vec<f64>>, Box<dyn Error>> {
    let mut r = csv::Reader::from_path(path)?;
    let names: Vec<String> = r.headers()?.iter().map(|h| h.trim().to_string()).collect();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (row, rec) in r.records().enumerate() {
        let rec = rec?;
        for (c, cell) in rec.iter().enumerate().take(names.len()) {
            let cell = cell.trim();
            let v = if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
                f64::NAN
            } else {
                cell.parse()
                    .map_err(|_| format!("row {}, column {}: {cell:?}", row + 2, names[c]))?
            };
            cols[c].push(v);
        }
    }
    Ok(names.into_iter().zip(cols).collect())
}

/// The library's trace from the columns.
fn trace(mut c: HashMap<String, Vec<f64>>) -> Result<Trace, Box<dyn Error>> {
    let mut need = |n: &str| c.remove(n).ok_or(format!("the trace has no column {n}"));
    let (t, y) = (need("t_s")?, need("y_m")?);
    let coil_currents = match (c.remove("i1_a"), c.remove("i2_a")) {
        (Some(a), Some(b)) => Some((a, b)),
        _ => None,
    };
    Ok(Trace {
        t,
        y,
        u: c.remove("u_a"),
        excitation: c.remove("i_d_a"),
        coil_currents,
        force: c.remove("f_ext_n"),
    })
}

/// Records the identification experiment with the library and writes it as
/// a CSV trace at `path`.
fn record(path: &Path) -> Result<(), Box<dyn Error>> {
    let tones_hz = [5.0, 8.0, 13.0, 20.0, 32.0, 50.0, 80.0];
    let settle = 0.3;
    let tones = tones_hz
        .iter()
        .enumerate()
        .map(|(k, &f)| Tone {
            start: settle + k as f64,
            end: settle + (k + 1) as f64,
            f_hz: f,
            amplitude: 0.06,
        })
        .collect();
    let switches = (0..2 * tones_hz.len())
        .map(|k| (settle + 0.5 * k as f64, if k % 2 == 0 { 0.5 } else { -0.5 }))
        .collect();
    let plant_cfg = OneDofConfig {
        disturbance_current: Schedule::constant(0.0).with_tones(tones)?,
        external_force: Schedule::steps(0.0, switches)?,
        ..OneDofConfig::default()
    };
    let p = plant_cfg.params;
    let design =
        OfMpcSpec::default().design(&p.linear_model()?, p.nominal_gap, Formulation::OffsetFree)?;
    let mut ctl = design.controller()?;
    let mut plant = OneDofAmb::new(plant_cfg)?;
    let (r, mut y, mut u) = (DVector::zeros(1), DVector::zeros(1), DVector::zeros(1));
    let mut w = csv::Writer::from_path(path)?;
    w.write_record(["t_s", "y_m", "u_a", "i_d_a", "f_ext_n"])?;
    let periods = ((settle + tones_hz.len() as f64) / TS).round() as usize;
    for k in 0..periods {
        let t = k as f64 * TS;
        plant.measure(&mut y);
        let _ = ctl.step(&r, &y, &mut u);
        let s = plant.state();
        w.write_record(
            [t, y[0], u[0], s.disturbance_current, s.external_force].map(|v| format!("{v:e}")),
        )?;
        if plant.step(&u, TS).touchdown {
            return Err(format!("touchdown at {t:.3} s").into());
        }
    }
    w.flush()?;
    Ok(())
}

fn main() -> Result<(), Box<dyn Error>> {
    let given = std::env::args().nth(1).map(PathBuf::from);
    let path = match &given {
        Some(p) => p.clone(),
        None => {
            let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/identify-example.csv");
            std::fs::create_dir_all(p.parent().unwrap())?;
            record(&p)?;
            println!("recorded {}", p.display());
            p
        }
    };
    let trace = trace(read_csv(&path)?)?;
    let r = identify(&trace, &OneDofConfig::default(), TS)?;
    println!("{} rows, current from {}:", r.rows_used, r.current_from);
    println!(
        "  k_i  = {:.4} +- {:.4} N/A",
        r.force_current_factor, r.force_current_factor_ci95
    );
    println!(
        "  k_q  = {:.1} +- {:.1} N/m",
        r.negative_stiffness, r.negative_stiffness_ci95
    );
    println!(
        "  mass = {:.4} kg ({}), relative residual {:.3}",
        r.mass, r.mass_source, r.relative_residual
    );
    if given.is_none() {
        // eq (2) linearised at the bias (OneDofParams::linearised_factors)
        let (ki, kq) = OneDofParams::default().linearised_factors(0.5);
        let ok = (r.force_current_factor / ki - 1.0).abs() < 0.02
            && (r.negative_stiffness / kq - 1.0).abs() < 0.03;
        if !ok {
            return Err(format!("far from eq (2)'s k_i = {ki:.2} N/A, k_q = {kq:.0} N/m").into());
        }
    }
    Ok(())
}
