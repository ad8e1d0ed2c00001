//! `amb-rig certify`: the configuration's design and region mapped to
//! [`amb_analysis::certify`], and the certificate checked against the
//! embedded run time's own `BoxQp` at seeded random parameters and on the
//! region's vertices and edges.

use amb_analysis::certify::{certify, Certificate, CertifyOptions, Region};
use amb_embedded::BoxQp;
use nalgebra::{DMatrix, DVector};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::Serialize;

use crate::config::RigConfig;
use crate::controller::ControllerKind;
use crate::error::RigError;

/// The decision variables the validation's `BoxQp` is built for (the
/// paper's N = 12, one input).
pub const VALIDATED_N: usize = 12;

/// Velocity bound of the default region \[m/s\] (the rig's largest speeds
/// in its scenarios stay below a tenth of it).
pub const DEFAULT_SPEED: f64 = 0.2;

/// The default region of `cfg`: the position estimate within 90 % of the
/// clearance, the velocity within [`DEFAULT_SPEED`], the load within what
/// the current bound can carry (`k_i u_max`), the reference within half
/// the clearance (and the input target within its bounds, always).
pub fn default_region(cfg: &RigConfig) -> Region {
    let c = cfg.plant.clearance;
    let d = cfg.plant.params.force_current_factor * cfg.controller.u_max;
    Region {
        names: vec![
            "q_hat [m]".into(),
            "v_hat [m/s]".into(),
            "d_hat [N]".into(),
            "r [m]".into(),
        ],
        lower: vec![-0.9 * c, -DEFAULT_SPEED, -d, -0.5 * c],
        upper: vec![0.9 * c, DEFAULT_SPEED, d, 0.5 * c],
    }
}

/// `q_hat=LO:HI,v_hat=LO:HI,d_hat=LO:HI,r=LO:HI` (any subset) over
/// `region`.
pub fn parse_region(text: &str, mut region: Region) -> Result<Region, RigError> {
    let keys = ["q_hat", "v_hat", "d_hat", "r"];
    for part in text.split(',').filter(|p| !p.trim().is_empty()) {
        let (key, range) = part.split_once('=').ok_or_else(|| {
            RigError::Usage(format!(
                "--region {part}: expected NAME=LO:HI (names: {})",
                keys.join(", ")
            ))
        })?;
        let k = keys.iter().position(|&n| n == key.trim()).ok_or_else(|| {
            RigError::Usage(format!(
                "--region: '{key}' is not a parameter ({})",
                keys.join(", ")
            ))
        })?;
        let (lo, hi) = range
            .split_once(':')
            .ok_or_else(|| RigError::Usage(format!("--region {part}: the range is LO:HI")))?;
        let num = |s: &str| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| RigError::Usage(format!("--region {part}: '{s}' is not a number")))
        };
        let (lo, hi) = (num(lo)?, num(hi)?);
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(RigError::Usage(format!(
                "--region {part}: needs finite bounds with LO < HI"
            )));
        }
        region.lower[k] = lo;
        region.upper[k] = hi;
    }
    Ok(region)
}

/// The check of a certificate against the run time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Validation {
    /// Random parameters drawn inside the region (seeded).
    pub random: u64,
    /// Points on the region's vertices and edges (inside the region).
    pub boundary: u64,
    /// The largest count the run time took on them.
    pub worst_sampled: u32,
    /// Points whose count exceeded the certificate (must be 0).
    pub above_bound: u64,
    /// Points inside one piece only whose count differed from its count
    /// (must be 0 where the certificate is exact).
    pub single_piece_mismatch: u64,
    /// Points inside several (overlapping) pieces whose count was below
    /// the largest of theirs: where the bound is above the method.
    pub over_covered: u64,
    /// Points in no piece (on a boundary thinner than the pieces' depth).
    pub in_no_piece: u64,
    /// The run time's count at the certificate's worst parameter.
    pub at_worst_parameter: u32,
    /// The largest count of the `f32` run time (the same QP rounded to
    /// `f32` once, as `Design::cast` does) on the same points.
    pub worst_sampled_f32: u32,
    /// Points where the `f32` run time's count exceeded the certificate's
    /// bound.
    pub above_bound_f32: u64,
    /// Points where the `f32` run time's count exceeded that of the
    /// pieces containing the point (rounding near a piece's boundary),
    /// while staying within the bound.
    pub above_piece_f32: u64,
}

fn array(m: &DMatrix<f64>) -> [[f64; VALIDATED_N]; VALIDATED_N] {
    let mut a = [[0.0; VALIDATED_N]; VALIDATED_N];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = m[(i, j)];
        }
    }
    a
}

fn vector(v: &DVector<f64>) -> [f64; VALIDATED_N] {
    let mut a = [0.0; VALIDATED_N];
    for (x, y) in a.iter_mut().zip(v.iter()) {
        *x = *y;
    }
    a
}

/// Runs `amb_embedded::BoxQp` at `samples` seeded random parameters of the
/// region and on its vertices and edges (`edge_points` each), and compares
/// each count with the certificate's pieces.
pub fn validate(
    cert: &Certificate,
    samples: u64,
    edge_points: u64,
    seed: u64,
) -> Result<Validation, RigError> {
    if cert.qp.n() != VALIDATED_N {
        return Err(RigError::Unsupported(format!(
            "the validation runs the embedded BoxQp of the paper's size ({VALIDATED_N} decision variables); this design has {}",
            cert.qp.n()
        )));
    }
    let (h, w) = (array(&cert.qp.h), array(&cert.qp.w));
    let f32s = |m: &[[f64; VALIDATED_N]; VALIDATED_N]| m.map(|row| row.map(|x| x as f32));
    let (h32, w32) = (f32s(&h), f32s(&w));
    let mut qp = BoxQp::<VALIDATED_N>::new();
    let mut qp32 = BoxQp::<VALIDATED_N, f32>::new();
    let mut v = Validation::default();
    let cap = cert.qp.max_iterations;
    let mut solve = |theta: &DVector<f64>| {
        let (zu, lb, ub) = cert.qp_at(theta);
        let (zu, lb, ub) = (vector(&zu), vector(&lb), vector(&ub));
        let mut z = [0.0; VALIDATED_N];
        let it = qp.solve(&h, &w, &zu, &lb, &ub, cap, &mut z).iterations;
        let r = |a: [f64; VALIDATED_N]| a.map(|x| x as f32);
        let mut z32 = [0.0f32; VALIDATED_N];
        let it32 = qp32
            .solve(&h32, &w32, &r(zu), &r(lb), &r(ub), cap, &mut z32)
            .iterations;
        (it, it32)
    };
    let check = |theta: &DVector<f64>, v: &mut Validation, (it, it32): (u32, u32)| {
        v.worst_sampled = v.worst_sampled.max(it);
        v.worst_sampled_f32 = v.worst_sampled_f32.max(it32);
        let pieces = cert.pieces_at(theta);
        let bound = pieces.iter().map(|p| p.iterations).max();
        if it32 > cert.max_iterations {
            v.above_bound_f32 += 1;
        } else if bound.is_some_and(|b| it32 > b) {
            v.above_piece_f32 += 1;
        }
        match (pieces.len(), bound) {
            (0, _) | (_, None) => v.in_no_piece += 1,
            (_, Some(b)) if it > b => v.above_bound += 1,
            (1, Some(b)) if it != b => v.single_piece_mismatch += 1,
            (_, Some(b)) if it < b => v.over_covered += 1,
            _ => {}
        }
    };
    let p = cert.qp.p();
    let (lo, hi) = (&cert.region.lower, &cert.region.upper);
    let mut rng = StdRng::seed_from_u64(seed);
    let mut drawn = 0u64;
    let mut tries = 0u64;
    while drawn < samples {
        tries += 1;
        if tries > 100 * samples.max(1) {
            break;
        }
        let theta = DVector::from_iterator(p, (0..p).map(|k| rng.random_range(lo[k]..hi[k])));
        if !cert.in_region(&theta) {
            continue;
        }
        drawn += 1;
        let it = solve(&theta);
        check(&theta, &mut v, it);
    }
    v.random = drawn;
    // vertices, and points along every edge of the box
    for corner in 0..(1u32 << p) {
        let vertex = |k: usize| if corner & (1 << k) != 0 { hi[k] } else { lo[k] };
        for k in 0..p {
            if corner & (1 << k) != 0 {
                continue;
            }
            for j in 0..=edge_points {
                let f = j as f64 / edge_points.max(1) as f64;
                let theta = DVector::from_fn(p, |i, _| {
                    if i == k {
                        lo[k] + f * (hi[k] - lo[k])
                    } else {
                        vertex(i)
                    }
                });
                if cert.in_region(&theta) {
                    v.boundary += 1;
                    let it = solve(&theta);
                    check(&theta, &mut v, it);
                }
            }
        }
    }
    v.at_worst_parameter = solve(&DVector::from_column_slice(&cert.worst_parameter)).0;
    Ok(v)
}

/// The JSON of `amb-rig certify --json`.
#[derive(Debug, Clone, Serialize)]
pub struct CertifyReport {
    /// The largest iteration count over the region (a proven bound).
    pub max_iterations: u32,
    /// The pieces partition the region with each one's exact count.
    pub exact: bool,
    /// Number of pieces.
    pub pieces: usize,
    /// A parameter of a worst piece (`q_hat` m, `v_hat` m/s, `d_hat` N, `r` m).
    pub worst_parameter: Vec<f64>,
    /// The region (and the input target within its bounds).
    pub region: Region,
    /// Wall time of the certification \[s\].
    pub seconds: f64,
    /// Pieces per iteration count.
    pub histogram: Vec<u64>,
    /// Branches explored.
    pub nodes: u64,
    /// LPs solved.
    pub lps: u64,
    /// The design's iteration cap.
    pub iteration_cap: u32,
    /// The check against the run time (absent with `--validate 0`).
    pub validation: Option<Validation>,
}

/// Certifies the configuration's design over `region`.
pub fn run(cfg: &RigConfig, region: &Region, time_limit_s: f64) -> Result<Certificate, RigError> {
    let design = crate::controller::design(cfg, ControllerKind::OfMpc)?;
    // the exported design's cap, the one the run time stops at
    let cap = crate::controller::artefact(cfg, ControllerKind::OfMpc)?
        .qp
        .max_iterations;
    Ok(certify(
        &design,
        region,
        &CertifyOptions {
            time_limit_s,
            max_iterations: cap,
        },
    )?)
}

/// The report of `cert` (and its validation).
pub fn report(cert: &Certificate, validation: Option<Validation>) -> CertifyReport {
    CertifyReport {
        max_iterations: cert.max_iterations,
        exact: cert.exact,
        pieces: cert.pieces.len(),
        worst_parameter: cert.worst_parameter.clone(),
        region: cert.region.clone(),
        seconds: cert.seconds,
        histogram: cert.histogram.clone(),
        nodes: cert.nodes,
        lps: cert.lps,
        iteration_cap: cert.qp.max_iterations,
        validation,
    }
}
