use std::sync::Arc;

use amb_core::augment::AugmentedModel;
use amb_core::traits::{incompatible_design, Redesign, Target, TargetSolver, TargetStatus};
use amb_core::{CoreError, Dims};
use nalgebra::{DMatrix, DVector};

use crate::error::{MpcError, Result};
use crate::qp::{BoxQp, BoxQpFactors, BoxQpOutcome};
use crate::settings::{MpcSettings, TargetMode};

/// How the unconstrained target is defined for the model's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TargetKind {
    /// `ny = nu`: eq (17) solved exactly.
    Square,
    /// `nu > ny`: exact tracking with the smallest `||u_T||_{R_s}`.
    MinimumNorm,
    /// `ny > nu`: the least-squares steady state, `min ||C x + C_d d - r||_{Q_s}`.
    LeastSquares,
    /// Targets at the origin (plain MPC).
    Origin,
}

/// Target calculation of eq (17):
///
/// ```text
/// | A - I  B | | x_T |   | -B_d d_hat       |
/// |   C    0 | | u_T | = | r - C_d d_hat    |
/// ```
///
/// Square problems are solved exactly through the inverse computed at
/// design time; non-square ones by minimum-norm or least-squares target
/// selection (Muske and Badgwell 2002). Either way `(x_T, u_T)` is linear in
/// `(r, d_hat)`, so a period costs two matrix-vector products. When `u_T`
/// violates the input bounds, the bounded steady state closest to the
/// reference (`min ||C x + C_d d - r||_{Q_s}` over `u_min <= u <= u_max`,
/// `x = (I - A)^-1 (B u + B_d d)`) is returned with
/// [`TargetStatus::Saturated`].
///
/// For the paper's rig this is `x_T = [r, 0]`, `u_T = -(k_q r + d_hat)/k_i`.
///
/// The maps and the bounded problem's data are shared design data
/// ([`TargetDesign`] behind an [`Arc`]); the calculator owns its buffers and
/// the last target, so [`Redesign::swap_design`] exchanges the design of a
/// running calculator without allocating.
#[derive(Debug, Clone)]
pub struct TargetCalculator {
    d: Arc<TargetDesign>,
    saturation: Option<SaturationScratch>,
    stacked: DVector<f64>,
    last: Target,
}

/// The design data of a [`TargetCalculator`].
#[derive(Debug)]
pub struct TargetDesign {
    dims: Dims,
    kind: TargetKind,
    /// `[x_T; u_T] = t_r r + t_d d`.
    t_r: DMatrix<f64>,
    t_d: DMatrix<f64>,
    /// `[x_T; u_T] += t_h d`: the periodic targets of harmonic states.
    t_h: Option<DMatrix<f64>>,
    u_min: DVector<f64>,
    u_max: DVector<f64>,
    saturation: Option<Saturation>,
}

/// Data of the bounded target problem in `u`:
/// `e(u) = G u + G_d d - r`, `x = S_u u + S_d d`.
#[derive(Debug)]
struct Saturation {
    g_t_qs: DMatrix<f64>,
    g_d: DMatrix<f64>,
    s_u: DMatrix<f64>,
    s_d: DMatrix<f64>,
    factors: Arc<BoxQpFactors>,
}

/// Buffers of the bounded target problem.
#[derive(Debug, Clone)]
struct SaturationScratch {
    qp: BoxQp,
    resid: DVector<f64>,
    q: DVector<f64>,
    u: DVector<f64>,
}

impl TargetCalculator {
    /// Designs the target calculation for `model` with the bounds, mode and
    /// target weights of `settings`.
    pub fn new(model: &AugmentedModel, settings: &MpcSettings) -> Result<Self> {
        let plant = model.plant();
        settings.validate(plant.dims())?;
        // eq (17) on the constant states; harmonic states are appended below
        let Dims { nx, nu, ny, nd } = plant.dims();
        let dims = model.dims();
        let (a, b, bd, c, cd) = (plant.a(), plant.b(), plant.bd(), plant.c(), plant.cd());
        let qs = settings
            .target_output_weight
            .clone()
            .unwrap_or_else(|| DMatrix::identity(ny, ny));
        let rs = settings
            .target_input_weight
            .clone()
            .unwrap_or_else(|| DMatrix::identity(nu, nu));
        let i_minus_a = DMatrix::identity(nx, nx) - a;
        // steady-state parametrisation (needs I - A invertible)
        let steady = i_minus_a.clone().lu();
        let s_u = steady.solve(b);
        let s_d = steady.solve(bd);

        let (kind, t_r, t_d) = if settings.target == TargetMode::Origin {
            (
                TargetKind::Origin,
                DMatrix::zeros(nx + nu, ny),
                DMatrix::zeros(nx + nu, nd),
            )
        } else if ny == nu {
            let mut m = DMatrix::zeros(nx + ny, nx + nu);
            m.view_mut((0, 0), (nx, nx)).copy_from(&(-&i_minus_a));
            m.view_mut((0, nx), (nx, nu)).copy_from(b);
            m.view_mut((nx, 0), (ny, nx)).copy_from(c);
            let inv = m.try_inverse().ok_or(MpcError::Target(
                "[A - I, B; C, 0] is singular: the plant has a transmission zero at z = 1",
            ))?;
            // rhs = [-B_d d; r - C_d d]
            let t_r = inv.columns(nx, ny).into_owned();
            let t_d = -inv.columns(0, nx) * bd - inv.columns(nx, ny) * cd;
            (TargetKind::Square, t_r, t_d)
        } else {
            let (s_u, s_d) = match (&s_u, &s_d) {
                (Some(u), Some(d)) => (u, d),
                _ => {
                    return Err(MpcError::Target(
                        "non-square target selection needs I - A nonsingular (no integrators)",
                    ))
                }
            };
            let g = c * s_u;
            let g_d = c * s_d + cd;
            // u_T = T (r - G_d d)
            let t = if nu > ny {
                let rs_inv = rs
                    .clone()
                    .try_inverse()
                    .ok_or(CoreError::Singular { what: "R_s" })?;
                let ggt = &g * &rs_inv * g.transpose();
                let inner = ggt.try_inverse().ok_or(MpcError::Target(
                    "the steady-state gain C (I - A)^-1 B has rank < ny: outputs cannot all be tracked",
                ))?;
                rs_inv * g.transpose() * inner
            } else {
                let gtqg = g.transpose() * &qs * &g;
                let inv = gtqg.try_inverse().ok_or(MpcError::Target(
                    "the steady-state gain C (I - A)^-1 B has rank < nu",
                ))?;
                inv * g.transpose() * &qs
            };
            let mut t_r = DMatrix::zeros(nx + nu, ny);
            let mut t_d = DMatrix::zeros(nx + nu, nd);
            t_r.view_mut((nx, 0), (nu, ny)).copy_from(&t);
            t_d.view_mut((nx, 0), (nu, nd)).copy_from(&(-&t * &g_d));
            // x_T = S_u u_T + S_d d
            let xr = s_u * &t;
            let xd = s_u * (-&t * &g_d) + s_d;
            t_r.view_mut((0, 0), (nx, ny)).copy_from(&xr);
            t_d.view_mut((0, 0), (nx, nd)).copy_from(&xd);
            let kind = if nu > ny {
                TargetKind::MinimumNorm
            } else {
                TargetKind::LeastSquares
            };
            (kind, t_r, t_d)
        };

        let saturation = match (&s_u, &s_d) {
            (Some(s_u), Some(s_d)) if kind != TargetKind::Origin => {
                let g = c * s_u;
                let g_d = c * s_d + cd;
                // tiny input weight keeps the Hessian definite for nu > ny
                let hess = g.transpose() * &qs * &g + &rs * (1e-12 * (g.norm_squared() + 1e-300));
                BoxQp::new(amb_core::validate::symmetrise(&hess), 4 * nu as u32 + 8).map(|qp| {
                    (
                        Saturation {
                            g_t_qs: g.transpose() * &qs,
                            g_d,
                            s_u: s_u.clone(),
                            s_d: s_d.clone(),
                            factors: qp.factors().clone(),
                        },
                        SaturationScratch {
                            qp,
                            resid: DVector::zeros(ny),
                            q: DVector::zeros(nu),
                            u: DVector::zeros(nu),
                        },
                    )
                })
            }
            _ => None,
        };
        let (mut saturation, scratch) = match saturation {
            Some((s, b)) => (Some(s), Some(b)),
            None => (None, None),
        };
        // harmonic states: no part in the constant target (zero columns),
        // their periodic targets in t_h (the regulator equations)
        let (t_d, t_h) = if dims.nd > nd {
            let pad = |m: &DMatrix<f64>| {
                let mut p = DMatrix::zeros(m.nrows(), dims.nd);
                p.columns_mut(0, nd).copy_from(m);
                p
            };
            if let Some(sat) = &mut saturation {
                sat.g_d = pad(&sat.g_d);
                sat.s_d = pad(&sat.s_d);
            }
            let t_h = if kind == TargetKind::Origin {
                None
            } else {
                super::harmonic::harmonic_targets(model, &settings.harmonic_objective)?
            };
            (pad(&t_d), t_h)
        } else {
            (t_d, None)
        };

        Ok(Self {
            d: Arc::new(TargetDesign {
                dims,
                kind,
                t_r,
                t_d,
                t_h,
                u_min: settings.u_min.clone(),
                u_max: settings.u_max.clone(),
                saturation,
            }),
            saturation: scratch,
            stacked: DVector::zeros(nx + nu),
            last: Target::zeros(nx, nu),
        })
    }

    /// How the unconstrained target is defined.
    pub fn kind(&self) -> TargetKind {
        self.d.kind
    }

    /// `[x_T; u_T] = T_r r + T_d d`: the reference part.
    pub fn reference_map(&self) -> &DMatrix<f64> {
        &self.d.t_r
    }

    /// `[x_T; u_T] = T_r r + T_d d`: the disturbance part of eq (17)
    /// (zero on harmonic states).
    pub fn disturbance_map(&self) -> &DMatrix<f64> {
        &self.d.t_d
    }

    /// `[x_T; u_T] += T_h d`: the periodic targets `[Pi; Gamma]` of the
    /// harmonic states (the regulator equations), added after eq (17) and
    /// its bounds; `None` without harmonic states.
    pub fn harmonic_map(&self) -> Option<&DMatrix<f64>> {
        self.d.t_h.as_ref()
    }

    /// The bounded target problem, if there is one: `(H, H^-1, G' Q_s,
    /// G_d, S_u, S_d, iteration cap)` of `min 1/2 ||G u + G_d d - r||^2_Qs` over
    /// the bounds, `x_T = S_u u + S_d d`.
    #[allow(clippy::type_complexity)]
    pub(crate) fn saturation_data(
        &self,
    ) -> Option<(
        &DMatrix<f64>,
        &DMatrix<f64>,
        &DMatrix<f64>,
        &DMatrix<f64>,
        &DMatrix<f64>,
        &DMatrix<f64>,
        u32,
    )> {
        let (sat, scratch) = (self.d.saturation.as_ref()?, self.saturation.as_ref()?);
        Some((
            scratch.qp.hessian(),
            scratch.qp.hessian_inverse(),
            &sat.g_t_qs,
            &sat.g_d,
            &sat.s_u,
            &sat.s_d,
            scratch.qp.max_iterations(),
        ))
    }
}

impl Redesign for TargetCalculator {
    type Design = Arc<TargetDesign>;

    fn into_design(self) -> Self::Design {
        self.d
    }

    fn accepts(&self, d: &Self::Design) -> bool {
        d.dims == self.d.dims && d.saturation.is_some() == self.saturation.is_some()
    }

    fn swap_design(&mut self, d: &mut Self::Design) -> amb_core::Result<()> {
        if !self.accepts(d) {
            return Err(incompatible_design("target calculator design"));
        }
        if let (Some(s), Some(sat)) = (&mut self.saturation, &d.saturation) {
            if !s.qp.set_factors(&sat.factors) {
                return Err(incompatible_design("target calculator design"));
            }
        }
        core::mem::swap(&mut self.d, d);
        Ok(())
    }
}

impl TargetSolver for TargetCalculator {
    fn dims(&self) -> Dims {
        self.d.dims
    }

    #[track_caller]
    fn solve(
        &mut self,
        r: &DVector<f64>,
        d_hat: &DVector<f64>,
        target: &mut Target,
    ) -> TargetStatus {
        let d = &*self.d;
        let Dims { nx, nu, ny, nd } = d.dims;
        assert!(
            r.len() == ny && d_hat.len() == nd,
            "TargetCalculator::solve: r must have length {ny}, d_hat {nd}"
        );
        if r.iter().chain(d_hat.iter()).any(|v| !v.is_finite()) {
            target.x.copy_from(&self.last.x);
            target.u.copy_from(&self.last.u);
            return TargetStatus::Rejected;
        }
        self.stacked.gemv(1.0, &d.t_r, r, 0.0);
        self.stacked.gemv(1.0, &d.t_d, d_hat, 1.0);
        target.x.copy_from(&self.stacked.rows(0, nx));
        target.u.copy_from(&self.stacked.rows(nx, nu));
        let mut status = match d.kind {
            TargetKind::LeastSquares => TargetStatus::LeastSquares,
            _ => TargetStatus::Exact,
        };
        let violates = (0..nu).any(|i| target.u[i] < d.u_min[i] || target.u[i] > d.u_max[i]);
        if violates {
            status = TargetStatus::Saturated;
            match (&mut self.saturation, &d.saturation) {
                (Some(s), Some(sd)) => {
                    // min 1/2 ||G u - (r - G_d d)||^2_Qs: q = -G' Qs (r - G_d d)
                    s.resid.copy_from(r);
                    s.resid.gemv(-1.0, &sd.g_d, d_hat, 1.0);
                    s.q.gemv(-1.0, &sd.g_t_qs, &s.resid, 0.0);
                    let st = s.qp.solve(&s.q, &d.u_min, &d.u_max, &mut s.u);
                    if st.outcome == BoxQpOutcome::Failed {
                        for i in 0..nu {
                            target.u[i] = target.u[i].clamp(d.u_min[i], d.u_max[i]);
                        }
                    } else {
                        target.u.copy_from(&s.u);
                        target.x.gemv(1.0, &sd.s_u, &s.u, 0.0);
                        target.x.gemv(1.0, &sd.s_d, d_hat, 1.0);
                    }
                }
                _ => {
                    for i in 0..nu {
                        target.u[i] = target.u[i].clamp(d.u_min[i], d.u_max[i]);
                    }
                }
            }
        }
        if let Some(t_h) = &d.t_h {
            self.stacked.gemv(1.0, t_h, d_hat, 0.0);
            target.x += &self.stacked.rows(0, nx);
            target.u += &self.stacked.rows(nx, nu);
        }
        self.last.x.copy_from(&target.x);
        self.last.u.copy_from(&target.u);
        status
    }
}
