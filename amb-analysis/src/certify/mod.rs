//! Certification of the iteration count of the embedded run time's box QP
//! (`amb_embedded::BoxQp`, the primal active-set method of eq 15-16) over
//! a region of the parameters `theta = [x_hat, d_hat, r]` (issue 31).
//!
//! # The argument
//!
//! Where the eq (17) target is exact, the QP's data are affine in `theta`
//! ([`AffineQp`]) and its Hessian fixed. The method starts from `z =
//! clamp(z_u)` with the clamped variables as its working set `W`, and each
//! iteration computes the minimiser `cand(W)` with the fixed variables at
//! their bounds and the multipliers `mu(W)` there; both are affine in
//! `theta` for a given `W`. Then:
//!
//! - if every free variable of `cand` is inside its bounds, the step is
//!   full: the solve ends where no fixed variable's multiplier has the
//!   wrong sign, else the worst one is released (its multiplier's wrong
//!   part is the largest): halfspaces of `theta`, exact;
//! - else the step stops at the first bound it crosses, which joins `W`.
//!   Which one that is compares ratios `(v_i - z_i) / (cand_i - z_i)`
//!   with `z` the current iterate: not affine in `theta` after a partial
//!   step. But the blocker is always one of the variables whose `cand`
//!   leaves its bounds (`z` is feasible), each a halfspace.
//!
//! The exploration ([`certify`]) follows every branch whose polyhedron
//! has an interior (an LP, clarabel; a witness point avoids most of them),
//! and at a partial step follows every candidate blocker on the
//! polyhedron where it violates its bound. Every `theta` of the region
//! lies in the piece of its own path, so the largest iteration count of
//! the pieces bounds the method's count over the whole region. Where no
//! partial step of a path had two candidate blockers at once (checked by
//! LP), the pieces of that path are exact; where some had, the pieces
//! cover more than their paths (they overlap) and the bound may be above
//! the true worst case: [`Certificate::exact`] says which, and the
//! validation (every sample's count against the pieces containing it)
//! states the gap.
//!
//! Ties between multipliers or ratios and the release tolerance
//! (`RELEASE_TOLERANCE (1 + max |mu|)`) sit on measure-zero boundaries
//! between pieces; pieces thinner than [`polytope::MIN_DEPTH`] in scaled
//! parameters are dropped.

mod affine;
mod partition;
pub mod polytope;

use std::time::Instant;

use amb_mpc::OfMpcDesign;
use nalgebra::DVector;

pub use affine::{Affine, AffineQp};
pub use partition::{Piece, PieceOutcome};
use polytope::Halfspace;

use crate::error::AnalysisError;

/// The region of parameters: a box in physical units, intersected with
/// the set where the eq (17) input target stays within its bounds.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Region {
    /// The parameters' names with their units (`q_hat [m]`, `v_hat [m/s]`,
    /// `d_hat [N]`, `r [m]`).
    pub names: Vec<String>,
    /// Lower corner (units of the names).
    pub lower: Vec<f64>,
    /// Upper corner.
    pub upper: Vec<f64>,
}

impl Region {
    fn check(&self, p: usize) -> Result<(), AnalysisError> {
        if self.lower.len() != p || self.upper.len() != p {
            return Err(AnalysisError::Invalid {
                what: format!(
                    "region of {} / {} bounds",
                    self.lower.len(),
                    self.upper.len()
                ),
                rule: format!("needs {p} lower and {p} upper bounds (x_hat, d_hat, r)"),
            });
        }
        for (k, (l, u)) in self.lower.iter().zip(&self.upper).enumerate() {
            if !(l.is_finite() && u.is_finite() && l < u) {
                return Err(AnalysisError::Invalid {
                    what: format!(
                        "region {} = [{l}, {u}]",
                        self.names.get(k).map_or("?", |s| s)
                    ),
                    rule: "each parameter needs finite bounds with lower < upper".into(),
                });
            }
        }
        Ok(())
    }

    fn centre(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.lower.len(),
            self.lower
                .iter()
                .zip(&self.upper)
                .map(|(l, u)| 0.5 * (l + u)),
        )
    }

    fn half(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.lower.len(),
            self.lower
                .iter()
                .zip(&self.upper)
                .map(|(l, u)| 0.5 * (u - l)),
        )
    }

    /// Physical parameters from scaled ones (`[-1, 1]` per parameter).
    pub fn unscale(&self, xi: &DVector<f64>) -> DVector<f64> {
        self.centre() + self.half().component_mul(xi)
    }

    /// Scaled parameters from physical ones.
    pub fn scale(&self, theta: &DVector<f64>) -> DVector<f64> {
        (theta - self.centre()).component_div(&self.half())
    }
}

/// The certificate of a design over a region.
#[derive(Debug, Clone)]
pub struct Certificate {
    /// The region.
    pub region: Region,
    /// The largest iteration count over the region (a bound; the worst
    /// case itself where [`exact`](Self::exact)).
    pub max_iterations: u32,
    /// Every piece is exact: the pieces partition the region and each
    /// one's count is the method's there.
    pub exact: bool,
    /// The pieces.
    pub pieces: Vec<Piece>,
    /// A parameter of a worst piece (physical units, deep inside it).
    pub worst_parameter: Vec<f64>,
    /// Pieces per iteration count (index: count).
    pub histogram: Vec<u64>,
    /// Branches explored.
    pub nodes: u64,
    /// LPs solved.
    pub lps: u64,
    /// Interior checks a witness answered.
    pub lps_avoided: u64,
    /// Wall time \[s\].
    pub seconds: f64,
    /// The QP's data over the region.
    pub qp: AffineQp,
}

impl Certificate {
    /// The largest count of the pieces containing physical `theta` (`None`
    /// outside the region's pieces: on a boundary thinner than the pieces'
    /// depth, or outside the region).
    pub fn iterations_at(&self, theta: &DVector<f64>) -> Option<u32> {
        let xi = self.region.scale(theta);
        self.pieces
            .iter()
            .filter(|p| p.contains(&xi))
            .map(|p| p.iterations)
            .max()
    }

    /// The pieces containing physical `theta`.
    pub fn pieces_at(&self, theta: &DVector<f64>) -> Vec<&Piece> {
        let xi = self.region.scale(theta);
        self.pieces.iter().filter(|p| p.contains(&xi)).collect()
    }

    /// The QP's data `(z_u, lb, ub)` at physical `theta`.
    pub fn qp_at(&self, theta: &DVector<f64>) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
        (
            self.qp.z_u.at(theta),
            self.qp.lb.at(theta),
            self.qp.ub.at(theta),
        )
    }

    /// Whether physical `theta` is in the certified region (its box, and
    /// the target within its bounds).
    pub fn in_region(&self, theta: &DVector<f64>) -> bool {
        let inside_box = theta
            .iter()
            .zip(self.region.lower.iter().zip(&self.region.upper))
            .all(|(t, (l, u))| t >= l && t <= u);
        let ut = self.qp.u_target.at(theta);
        inside_box
            && ut
                .iter()
                .zip(self.qp.u_min.iter().zip(self.qp.u_max.iter()))
                .all(|(u, (lo, hi))| u >= lo && u <= hi)
    }
}

/// How [`certify`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertifyOptions {
    /// Give up after this long \[s\] (the error says how far it got).
    pub time_limit_s: f64,
    /// The method's iteration cap (the design's
    /// `amb_embedded::Design::max_iterations`).
    pub max_iterations: u32,
}

/// Certifies the iteration count of the box QP of `design` over `region`
/// (see the module docs).
pub fn certify(
    design: &OfMpcDesign,
    region: &Region,
    options: &CertifyOptions,
) -> Result<Certificate, AnalysisError> {
    let start = Instant::now();
    let dims = design.mpc.problem().dims();
    region.check(dims.nx + dims.nd + dims.ny)?;
    let steps: Vec<f64> = region
        .lower
        .iter()
        .zip(&region.upper)
        .map(|(l, u)| 1e-3 * 0.5 * (u - l).abs().max(f64::MIN_POSITIVE))
        .collect();
    let qp = AffineQp::of_design(design, options.max_iterations, &steps)?;
    let p = qp.p();
    let region = Region {
        names: qp.names.clone(),
        ..region.clone()
    };
    let (c, h) = (region.centre(), region.half());
    // theta = c + h xi: M theta + k = (M diag h) xi + (M c + k)
    let scaled = |a: &Affine| Affine {
        m: &a.m * nalgebra::DMatrix::from_diagonal(&h),
        c: &a.m * &c + &a.c,
    };
    let ut = scaled(&qp.u_target);
    let mut rows = partition::unit_box(p);
    for i in 0..ut.c.len() {
        let (a, k) = ut.row(i);
        rows.push(Halfspace {
            a: a.clone(),
            b: qp.u_max[i] - k,
        });
        rows.push(Halfspace {
            a: -a,
            b: k - qp.u_min[i],
        });
    }
    let mut explorer = partition::Explorer {
        s: partition::Scaled {
            qp: &qp,
            z_u: scaled(&qp.z_u),
            lb: scaled(&qp.lb),
            ub: scaled(&qp.ub),
        },
        pieces: Vec::new(),
        lp: Default::default(),
        nodes: 0,
        deadline: (options.time_limit_s.is_finite() && options.time_limit_s > 0.0)
            .then(|| start + std::time::Duration::from_secs_f64(options.time_limit_s)),
        timed_out: false,
    };
    let witness = partition::root_interior(&rows, p, &mut explorer.lp).ok_or_else(|| {
        AnalysisError::Invalid {
            what: "certification region".into(),
            rule: "is empty where the input target is within its bounds".into(),
        }
    })?;
    explorer.start(rows, witness);
    if explorer.timed_out {
        return Err(AnalysisError::Invalid {
            what: format!("certification after {} s", options.time_limit_s),
            rule: format!(
                "not finished: {} pieces and {} branches explored, {} LPs; a smaller region or a longer time limit would finish it",
                explorer.pieces.len(),
                explorer.nodes,
                explorer.lp.solved
            ),
        });
    }
    let pieces = explorer.pieces;
    let max_iterations = pieces.iter().map(|p| p.iterations).max().unwrap_or(0);
    let mut histogram = vec![0u64; max_iterations as usize + 1];
    for pc in &pieces {
        histogram[pc.iterations as usize] += 1;
    }
    let worst = pieces
        .iter()
        .find(|p| p.iterations == max_iterations)
        .map(|p| region.unscale(&p.witness).iter().copied().collect())
        .unwrap_or_default();
    Ok(Certificate {
        exact: pieces.iter().all(|p| p.exact),
        max_iterations,
        worst_parameter: worst,
        histogram,
        nodes: explorer.nodes,
        lps: explorer.lp.solved,
        lps_avoided: explorer.lp.by_witness,
        seconds: start.elapsed().as_secs_f64(),
        pieces,
        region,
        qp,
    })
}
