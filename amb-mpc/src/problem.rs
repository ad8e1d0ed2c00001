//! The condensed MPC problem of eq (15)-(16), built once at design time.
//!
//! With deviations `dx_j = x_j - x_T`, `du_j = u_j - u_T` and the
//! prediction `x_{j+1} = A x_j + B u_j + B_d d` (`d` held over the horizon),
//!
//! ```text
//! dx_{j+1} = A dx_j + B du_j + c,     c = A x_T + B u_T + B_d d - x_T
//! ```
//!
//! (`c = 0` when the target solves eq 17 exactly). Stacking `z = [du_0; ...;
//! du_{N-1}]`, eq (15) becomes
//!
//! ```text
//! min 1/2 z'Hz + q'z   s.t.  u_min - u_T <= du_j <= u_max - u_T
//! H = G' Qb G + Rb,   q = F dx_0 + F_c c,   F = G' Qb Phi,   F_c = G' Qb Lambda
//! ```
//!
//! With harmonic disturbance states `xi` (`xi+ = A_xi xi`), the targets
//! carry their periodic part `Pi xi`, `Gamma xi` (the regulator equations,
//! [`harmonic_targets`]); along it the deviations obey `dx+ = A dx + B du`
//! exactly, so `c` holds only the constant part (the harmonic columns of
//! the `B_d` used for `c` are `(I - A) Pi - B Gamma`, which cancels
//! the periodic part of `A x_T + B u_T - x_T`), and the bounds of stage `j`
//! move by `-Gamma (A_xi^j - I) xi`.
//!
//! with `Phi = [A; A^2; ...; A^N]`, `G` the block lower-triangular matrix of
//! `A^(j-1-i) B`, `Lambda = [I; I + A; ...; sum_{i<N} A^i]`,
//! `Qb = diag(Q, ..., Q, P)` and `Rb = diag(R, ..., R)`. With `P` from eq (18)
//! the unconstrained minimiser's first move is the LQ law `du_0 = -K dx_0`.

use amb_core::augment::AugmentedModel;
use amb_core::riccati::solve_dare;
use amb_core::{CoreError, Dims};
use nalgebra::{DMatrix, DVector};

use crate::error::{MpcError, Result};
use crate::settings::{MpcSettings, TargetMode};
use crate::targets::harmonic_targets;

/// The condensed QP data and the model it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct CondensedMpc {
    pub(crate) dims: Dims,
    pub(crate) horizon: usize,
    /// Sample time of the model \[s\].
    pub(crate) ts: f64,
    pub(crate) a: DMatrix<f64>,
    pub(crate) b: DMatrix<f64>,
    /// `B_d` as `c` uses it (`nx x nd`): the plant's on the constant states,
    /// `(I - A) Pi - B Gamma` on the harmonic ones.
    pub(crate) bd: DMatrix<f64>,
    /// `Gamma (A_xi^j - I)` stacked over the stages `j = 0..N-1`
    /// (`N nu x nd`): the bound shift of harmonic designs.
    pub(crate) u_shift: Option<DMatrix<f64>>,
    pub(crate) h: DMatrix<f64>,
    pub(crate) f: DMatrix<f64>,
    pub(crate) f_c: DMatrix<f64>,
    /// `H^-1 F` and `H^-1 F_c`: the unconstrained minimiser without `H^-1 q`.
    pub(crate) hinv_f: DMatrix<f64>,
    pub(crate) hinv_f_c: DMatrix<f64>,
    /// Prediction `dX = Phi dx0 + Gamma z + Lambda c` (stages 1..N).
    pub(crate) phi: DMatrix<f64>,
    pub(crate) gamma: DMatrix<f64>,
    pub(crate) lambda: DMatrix<f64>,
    pub(crate) p: DMatrix<f64>,
    pub(crate) k: DMatrix<f64>,
    pub(crate) settings: MpcSettings,
}

impl CondensedMpc {
    /// Builds the QP for the plant model inside `model` (its `A`, `B`, `B_d`).
    pub fn new(model: &AugmentedModel, settings: MpcSettings) -> Result<Self> {
        let plant = model.plant();
        settings.validate(plant.dims())?;
        let dims = model.dims();
        let (a, b) = (plant.a(), plant.b());
        let (bd, u_shift) = prediction_disturbance(model, &settings)?;
        let lq = solve_dare(a, b, &settings.q, &settings.r)?;
        let p = settings.p.clone().unwrap_or_else(|| lq.p.clone());
        let (nx, nu, n) = (dims.nx, dims.nu, settings.horizon);

        // powers A^0..A^N
        let mut pows = Vec::with_capacity(n + 1);
        pows.push(DMatrix::<f64>::identity(nx, nx));
        for j in 1..=n {
            pows.push(a * &pows[j - 1]);
        }
        let mut phi = DMatrix::zeros(n * nx, nx);
        let mut lambda = DMatrix::zeros(n * nx, nx);
        let mut gam = DMatrix::zeros(n * nx, n * nu);
        let mut acc = DMatrix::<f64>::zeros(nx, nx);
        for j in 1..=n {
            phi.view_mut(((j - 1) * nx, 0), (nx, nx))
                .copy_from(&pows[j]);
            acc += &pows[j - 1];
            lambda.view_mut(((j - 1) * nx, 0), (nx, nx)).copy_from(&acc);
            for i in 0..j {
                gam.view_mut(((j - 1) * nx, i * nu), (nx, nu))
                    .copy_from(&(&pows[j - 1 - i] * b));
            }
        }
        let mut qb = DMatrix::zeros(n * nx, n * nx);
        for j in 0..n {
            let w = if j + 1 == n { &p } else { &settings.q };
            qb.view_mut((j * nx, j * nx), (nx, nx)).copy_from(w);
        }
        let mut rb = DMatrix::zeros(n * nu, n * nu);
        for j in 0..n {
            rb.view_mut((j * nu, j * nu), (nu, nu))
                .copy_from(&settings.r);
        }
        let gq = gam.transpose() * &qb;
        let h = amb_core::validate::symmetrise(&(&gq * &gam + rb));
        let Some(h_chol) = h.clone().cholesky() else {
            return Err(CoreError::NotPositiveDefinite {
                what: "condensed Hessian H",
                min_eigenvalue: amb_core::validate::min_eigenvalue(&h),
            }
            .into());
        };
        let f = &gq * &phi;
        let f_c = &gq * &lambda;
        let hinv_f = h_chol.solve(&f);
        let hinv_f_c = h_chol.solve(&f_c);
        Ok(Self {
            dims,
            horizon: n,
            ts: model.ts(),
            a: a.clone(),
            b: b.clone(),
            bd,
            u_shift,
            h,
            f,
            f_c,
            hinv_f,
            hinv_f_c,
            phi,
            gamma: gam,
            lambda,
            p,
            k: lq.k,
            settings,
        })
    }

    /// Dimensions of the model.
    pub fn dims(&self) -> Dims {
        self.dims
    }
    /// Horizon `N`.
    pub fn horizon(&self) -> usize {
        self.horizon
    }
    /// Sample time of the prediction model \[s\].
    pub fn sample_time(&self) -> f64 {
        self.ts
    }
    /// Condensed Hessian `H` (`N nu x N nu`).
    pub fn hessian(&self) -> &DMatrix<f64> {
        &self.h
    }
    /// `F` with `q = F dx_0 + F_c c` (`N nu x nx`).
    pub fn f(&self) -> &DMatrix<f64> {
        &self.f
    }
    /// `F_c` with `q = F dx_0 + F_c c` (`N nu x nx`).
    pub fn f_c(&self) -> &DMatrix<f64> {
        &self.f_c
    }
    /// Terminal weight `P` (eq 18 unless given).
    pub fn terminal_weight(&self) -> &DMatrix<f64> {
        &self.p
    }
    /// LQ gain `K` of `(A, B, Q, R)`: `u = u_T - K (x - x_T)`.
    pub fn lq_gain(&self) -> &DMatrix<f64> {
        &self.k
    }
    /// Stacked prediction `[dx_1; ...; dx_N] = Phi dx_0 + Gamma z + Lambda c`:
    /// returns `(Phi, Gamma, Lambda)`.
    pub fn prediction(&self) -> (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>) {
        (&self.phi, &self.gamma, &self.lambda)
    }
    /// Prediction model `A` (`nx x nx`).
    pub fn model_a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Prediction model `B` (`nx x nu`).
    pub fn model_b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Prediction model `B_d` (`nx x nd`).
    pub fn model_bd(&self) -> &DMatrix<f64> {
        &self.bd
    }
    /// The settings.
    pub fn settings(&self) -> &MpcSettings {
        &self.settings
    }

    /// `Gamma (A_xi^j - I)` over the stages (`N nu x nd`) of a design with
    /// harmonic states: the bounds of stage `j` are `u_min - u_T - (this
    /// d_hat)_j` and likewise above.
    pub fn bound_shift(&self) -> Option<&DMatrix<f64>> {
        self.u_shift.as_ref()
    }

    /// Stacked bounds on `z` for input target `u_T` (without the stage
    /// shifts of harmonic states: see [`bound_shift`](Self::bound_shift)).
    pub fn bounds(&self, u_target: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let (nu, n) = (self.dims.nu, self.horizon);
        let lb = DVector::from_fn(n * nu, |i, _| {
            self.settings.u_min[i % nu] - u_target[i % nu]
        });
        let ub = DVector::from_fn(n * nu, |i, _| {
            self.settings.u_max[i % nu] - u_target[i % nu]
        });
        (lb, ub)
    }
}

/// `B_d` as `c` uses it and the stage bound shifts (see the module docs).
fn prediction_disturbance(
    model: &AugmentedModel,
    settings: &MpcSettings,
) -> Result<(DMatrix<f64>, Option<DMatrix<f64>>)> {
    let plant = model.plant();
    if model.harmonics().is_none() {
        return Ok((plant.bd().clone(), None));
    }
    if settings.state_bounds.is_some() {
        return Err(MpcError::Unsupported(
            "soft state bounds with harmonic disturbance states (their targets move over the horizon)",
        ));
    }
    let Dims { nx, nu, nd, .. } = model.dims();
    let mut bd = DMatrix::zeros(nx, nd);
    bd.columns_mut(0, model.constant_states())
        .copy_from(plant.bd());
    let t_h = if settings.target == TargetMode::Origin {
        None
    } else {
        harmonic_targets(model, &settings.harmonic_objective)?
    };
    let Some(t_h) = t_h else {
        return Ok((model.bd().clone(), None));
    };
    let (pi, gamma) = (t_h.rows(0, nx), t_h.rows(nx, nu));
    let nc = model.constant_states();
    let i_minus_a = DMatrix::<f64>::identity(nx, nx) - plant.a();
    let harmonic = &i_minus_a * pi.columns(nc, nd - nc) - plant.b() * gamma.columns(nc, nd - nc);
    bd.columns_mut(nc, nd - nc).copy_from(&harmonic);
    let n = settings.horizon;
    let mut shift = DMatrix::zeros(n * nu, nd);
    let mut ad_j = DMatrix::<f64>::identity(nd, nd);
    for j in 0..n {
        let mut m = ad_j.clone();
        for i in 0..nd {
            m[(i, i)] -= 1.0;
        }
        shift
            .view_mut((j * nu, 0), (nu, nd))
            .copy_from(&(gamma * m));
        ad_j = model.ad() * ad_j;
    }
    Ok((bd, Some(shift)))
}

/// The run-time data of one solve, filled without allocation.
#[derive(Debug, Clone)]
pub(crate) struct QpData {
    pub dx0: DVector<f64>,
    pub c: DVector<f64>,
    pub q: DVector<f64>,
    pub lb: DVector<f64>,
    pub ub: DVector<f64>,
    pub z: DVector<f64>,
}

impl QpData {
    pub fn new(problem: &CondensedMpc) -> Self {
        let (nx, m) = (problem.dims.nx, problem.horizon * problem.dims.nu);
        Self {
            dx0: DVector::zeros(nx),
            c: DVector::zeros(nx),
            q: DVector::zeros(m),
            lb: DVector::zeros(m),
            ub: DVector::zeros(m),
            z: DVector::zeros(m),
        }
    }

    /// Fills `dx0`, `c`, `lb`, `ub` and the unconstrained minimiser
    /// `z = -(H^-1 F dx0 + H^-1 F_c c)` (not `q`: see [`QpData::fill_q`]).
    /// Returns `false` on non-finite data.
    pub fn fill_unconstrained(
        &mut self,
        p: &CondensedMpc,
        x_hat: &DVector<f64>,
        d_hat: &DVector<f64>,
        x_t: &DVector<f64>,
        u_t: &DVector<f64>,
    ) -> bool {
        let finite = |v: &DVector<f64>| v.iter().all(|e| e.is_finite());
        if !(finite(x_hat) && finite(d_hat) && finite(x_t) && finite(u_t)) {
            return false;
        }
        self.dx0.copy_from(x_hat);
        self.dx0 -= x_t;
        // c = A x_T + B u_T + B_d d - x_T
        self.c.gemv(1.0, &p.a, x_t, 0.0);
        self.c.gemv(1.0, &p.b, u_t, 1.0);
        if p.settings.disturbance_in_prediction {
            self.c.gemv(1.0, &p.bd, d_hat, 1.0);
        }
        self.c -= x_t;
        self.z.gemv(-1.0, &p.hinv_f, &self.dx0, 0.0);
        self.z.gemv(-1.0, &p.hinv_f_c, &self.c, 1.0);
        let nu = p.dims.nu;
        if let Some(shift) = &p.u_shift {
            self.lb.gemv(-1.0, shift, d_hat, 0.0);
            self.ub.copy_from(&self.lb);
            for i in 0..self.lb.len() {
                self.lb[i] += p.settings.u_min[i % nu] - u_t[i % nu];
                self.ub[i] += p.settings.u_max[i % nu] - u_t[i % nu];
            }
        } else {
            for i in 0..self.lb.len() {
                self.lb[i] = p.settings.u_min[i % nu] - u_t[i % nu];
                self.ub[i] = p.settings.u_max[i % nu] - u_t[i % nu];
            }
        }
        finite(&self.z)
    }

    /// `true` when the unconstrained minimiser in `z` is within the bounds.
    pub fn unconstrained_feasible(&self) -> bool {
        self.z
            .iter()
            .zip(self.lb.iter().zip(self.ub.iter()))
            .all(|(z, (l, u))| z >= l && z <= u)
    }

    /// `q = F dx0 + F_c c` (after [`fill_unconstrained`](Self::fill_unconstrained)).
    pub fn fill_q(&mut self, p: &CondensedMpc) {
        self.q.gemv(1.0, &p.f, &self.dx0, 0.0);
        self.q.gemv(1.0, &p.f_c, &self.c, 1.0);
    }

    /// All of the QP data: [`fill_unconstrained`](Self::fill_unconstrained) and [`fill_q`](Self::fill_q).
    pub fn fill(
        &mut self,
        p: &CondensedMpc,
        x_hat: &DVector<f64>,
        d_hat: &DVector<f64>,
        x_t: &DVector<f64>,
        u_t: &DVector<f64>,
    ) -> bool {
        let ok = self.fill_unconstrained(p, x_hat, d_hat, x_t, u_t);
        if ok {
            self.fill_q(p);
        }
        ok
    }
}
