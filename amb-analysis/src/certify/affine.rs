//! The box QP of a design as affine functions of its parameters: on the
//! region where the eq (17) target is exact (not saturated), the
//! unconstrained minimiser `z_u` and the bounds `lb`, `ub` of eq (15-16)
//! are affine in `theta = [x_hat, d_hat, r]`, and the Hessian is fixed.

use amb_core::traits::{Target, TargetSolver, TargetStatus};
use amb_mpc::OfMpcDesign;
use nalgebra::{DMatrix, DVector};

use crate::error::AnalysisError;

/// `M theta + c`.
#[derive(Debug, Clone, PartialEq)]
pub struct Affine {
    /// The linear part (rows: outputs, columns: parameters).
    pub m: DMatrix<f64>,
    /// The value at `theta = 0`.
    pub c: DVector<f64>,
}

impl Affine {
    /// The value at `theta`.
    pub fn at(&self, theta: &DVector<f64>) -> DVector<f64> {
        &self.m * theta + &self.c
    }

    /// Row `i` as `(coefficients, constant)`.
    pub fn row(&self, i: usize) -> (DVector<f64>, f64) {
        (self.m.row(i).transpose(), self.c[i])
    }
}

/// The QP `min 1/2 z'Hz + q'z, lb <= z <= ub` of one period as a function
/// of the parameters.
#[derive(Debug, Clone)]
pub struct AffineQp {
    /// The parameters' names with their units, in `theta`'s order.
    pub names: Vec<String>,
    /// `H` (eq 16).
    pub h: DMatrix<f64>,
    /// `W = H^-1`.
    pub w: DMatrix<f64>,
    /// The unconstrained minimiser `z_u = -W q` \[A\].
    pub z_u: Affine,
    /// Lower bounds of the deviations `u - u_T` \[A\].
    pub lb: Affine,
    /// Upper bounds \[A\].
    pub ub: Affine,
    /// The input target `u_T` (eq 17) \[A\].
    pub u_target: Affine,
    /// The input bounds \[A\].
    pub u_min: DVector<f64>,
    /// See `u_min`.
    pub u_max: DVector<f64>,
    /// The active set's iteration cap.
    pub max_iterations: u32,
}

impl AffineQp {
    /// The QP of `design` (a design without harmonic states, whose target
    /// calculator is eq 17's exact map near `theta = 0`), with iteration
    /// cap `max_iterations`; the maps are read from the design's own
    /// target calculator and condensed matrices at `theta = 0` and at
    /// `steps[k]` along each parameter (small enough for the target to be
    /// exact there: e.g. a thousandth of the region's half-widths).
    pub fn of_design(
        design: &OfMpcDesign,
        max_iterations: u32,
        steps: &[f64],
    ) -> Result<Self, AnalysisError> {
        let problem = design.mpc.problem();
        if problem.bound_shift().is_some() || design.model.harmonics().is_some() {
            return Err(AnalysisError::Invalid {
                what: "design with harmonic disturbance states".into(),
                rule: "the certification takes designs with constant disturbance states only"
                    .into(),
            });
        }
        let dims = problem.dims();
        let (nx, nu, nd, ny) = (dims.nx, dims.nu, dims.nd, dims.ny);
        let n = problem.horizon() * nu;
        let p = nx + nd + ny;
        let h = problem.hessian().clone();
        let w = h
            .clone()
            .cholesky()
            .ok_or_else(|| AnalysisError::Invalid {
                what: "the QP's Hessian H".into(),
                rule: "must be positive definite".into(),
            })?
            .inverse();
        let settings = problem.settings();
        let mut targets = design.mpc.target_calculator().clone();
        let (a, b, bd) = (problem.model_a(), problem.model_b(), problem.model_bd());
        let mut eval = |theta: &DVector<f64>| -> Result<[DVector<f64>; 4], AnalysisError> {
            let x_hat = theta.rows(0, nx).into_owned();
            let d_hat = theta.rows(nx, nd).into_owned();
            let r = theta.rows(nx + nd, ny).into_owned();
            let mut t = Target::zeros(nx, nu);
            if targets.solve(&r, &d_hat, &mut t) != TargetStatus::Exact {
                return Err(AnalysisError::Invalid {
                    what: "the design's target calculation".into(),
                    rule:
                        "must be eq (17)'s exact map at the region's centre (square, not saturated)"
                            .into(),
                });
            }
            let dx0 = &x_hat - &t.x;
            let mut c = a * &t.x + b * &t.u - &t.x;
            if settings.disturbance_in_prediction {
                c += bd * &d_hat;
            }
            let q = problem.f() * dx0 + problem.f_c() * c;
            let z_u = -(&w * q);
            let lb = DVector::from_fn(n, |i, _| settings.u_min[i % nu] - t.u[i % nu]);
            let ub = DVector::from_fn(n, |i, _| settings.u_max[i % nu] - t.u[i % nu]);
            Ok([z_u, lb, ub, t.u])
        };
        if steps.len() != p || steps.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(AnalysisError::Invalid {
                what: format!("{} evaluation steps", steps.len()),
                rule: format!("need one finite, positive step per parameter ({p})"),
            });
        }
        let zero = DVector::zeros(p);
        let base = eval(&zero)?;
        let mut ms: Vec<DMatrix<f64>> = base.iter().map(|v| DMatrix::zeros(v.len(), p)).collect();
        for k in 0..p {
            let mut e = DVector::zeros(p);
            e[k] = steps[k];
            let v = eval(&e)?;
            for (m, (vk, v0)) in ms.iter_mut().zip(v.iter().zip(&base)) {
                m.set_column(k, &((vk - v0) / steps[k]));
            }
        }
        let mut it = ms.into_iter().zip(base);
        let mut next = || {
            let (m, c) = it
                .next()
                .unwrap_or((DMatrix::zeros(0, p), DVector::zeros(0)));
            Affine { m, c }
        };
        let (z_u, lb, ub, u_target) = (next(), next(), next(), next());
        let mut names = Vec::with_capacity(p);
        for i in 0..nx {
            names.push(match (nx, i) {
                (2, 0) => "q_hat [m]".to_string(),
                (2, 1) => "v_hat [m/s]".to_string(),
                _ => format!("x_hat[{i}]"),
            });
        }
        for i in 0..nd {
            names.push(if nd == 1 {
                "d_hat [N]".into()
            } else {
                format!("d_hat[{i}]")
            });
        }
        for i in 0..ny {
            names.push(if ny == 1 {
                "r [m]".into()
            } else {
                format!("r[{i}] [m]")
            });
        }
        Ok(Self {
            names,
            h,
            w,
            z_u,
            lb,
            ub,
            u_target,
            u_min: settings.u_min.clone(),
            u_max: settings.u_max.clone(),
            max_iterations,
        })
    }

    /// Number of decision variables.
    pub fn n(&self) -> usize {
        self.h.nrows()
    }

    /// Number of parameters.
    pub fn p(&self) -> usize {
        self.names.len()
    }
}
