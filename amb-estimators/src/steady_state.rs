//! The steady-state Kalman estimator (eq 13 with constant gains).

use std::sync::Arc;

use amb_core::augment::AugmentedModel;
use amb_core::traits::{
    incompatible_design, Estimator, EstimatorStatus, MeasurementFault, Redesign,
};
use amb_core::{CoreError, Dims};
use nalgebra::{DMatrix, DVector, DVectorView};

use crate::design::KalmanDesign;
use crate::error::Result;
use crate::estimate::check_estimate;
use crate::kernel::{blocks, stack, Fused, Layout};
use crate::measurement::{check_lengths, classify, status};
use crate::settings::{EstimatorForm, KalmanSettings};

/// Steady-state Kalman estimator of the augmented model (eq 10), with gains
/// from the filter Riccati equation.
///
/// Predictor form (eq 13, innovation sign as in a stable predictor):
///
/// ```text
/// z(k+1|k) = A z(k|k-1) + B u(k) + L (y(k) - C z(k|k-1)),   z = [x_hat; d_hat]
/// ```
///
/// Filter form:
///
/// ```text
/// z(k|k-1) = A z(k-1|k-1) + B u(k-1) + G e(k-1),    G = N (C S C' + V)^-1
/// z(k|k)   = z(k|k-1) + M e(k),                     e(k) = y(k) - C z(k|k-1)
/// ```
///
/// (`G = 0` without cross-covariance; then `z(k+1|k) = A z(k|k) + B u(k)`).
/// All forms are fused into one product per period (see the `kernel`
/// module): `O(n^2)`, no allocation.
///
/// The design data (gains and the fused matrices) is shared behind an
/// [`Arc`] and apart from the state: cloning an estimator copies only its
/// state, and [`Redesign::swap_design`] exchanges the design of a running
/// estimator without allocating.
#[derive(Debug, Clone)]
pub struct SteadyStateKalman {
    rt: Arc<KalmanRuntime>,
    /// Published halves of `z` (`z` itself lives in `w[..n]`).
    x: DVector<f64>,
    d: DVector<f64>,
    layout: Layout,
    /// `w = [z; u; y; e_prev]`; `w[..n]` is the estimate `z`.
    w: Vec<f64>,
    /// `o = [z_next; e_next]`.
    o: Vec<f64>,
    /// Predictor: `y(k-1)` in `w` is usable. Filter: `e(k-1)` in `w` is usable.
    pending_valid: bool,
    /// `(cos, sin)` of each oscillator pair's rotation per period at the
    /// followed frequency (the design's until [`SteadyStateKalman::follow`]).
    rotation: Vec<(f64, f64)>,
    /// The followed fundamental \[Hz\] (`None`: the design's).
    followed_hz: Option<f64>,
    /// Scratch: the rotation's correction on the oscillator states, and `C` of it.
    delta: Vec<f64>,
    c_delta: Vec<f64>,
}

/// The design data of a [`SteadyStateKalman`]: the design and the fused
/// matrices of one period.
#[derive(Debug)]
pub struct KalmanRuntime {
    design: KalmanDesign,
    layout: Layout,
    /// `Psi` for a period that uses a measurement.
    corrected: Fused,
    /// `Psi` for a period without one (pure prediction).
    open_loop: Fused,
    /// `settings.form == Filter` and `settings.max_abs_measurement`, kept at
    /// hand for the hot path.
    filter: bool,
    limit: f64,
    /// `(index of the cosine state, order, cos, sin)` of each oscillator
    /// pair at the design's frequency.
    oscillators: Vec<(usize, u32, f64, f64)>,
    /// `C` on the oscillator states (`ny x 2 pairs`) and `M` times it
    /// (`n x 2 pairs`, the filter form), column-major.
    c_osc: Vec<f64>,
    m_c_osc: Vec<f64>,
}

impl KalmanRuntime {
    /// The design (gains, covariances, settings).
    pub fn design(&self) -> &KalmanDesign {
        &self.design
    }
}

impl SteadyStateKalman {
    /// Designs the estimator for `model` with `settings`.
    ///
    /// ```
    /// use amb_core::prelude::*;
    /// use amb_estimators::{KalmanSettings, SteadyStateKalman};
    /// use nalgebra::{dmatrix, DMatrix, DVector};
    ///
    /// // eq (7) with Table 1: m = 3.41 kg, k_i = 13.65 N/A, k_q = 11400 N/m
    /// let (m, ki, kq) = (3.41, 13.65, 11400.0);
    /// let ss = StateSpace::new(dmatrix![0.0, 1.0; kq / m, 0.0], dmatrix![0.0; ki / m],
    ///                          dmatrix![0.0; 1.0 / m], dmatrix![1.0, 0.0], dmatrix![0.0])?;
    /// let plant = zoh(&ContinuousLti::new(ss), 1e-3)?;
    /// let model = AugmentedModel::new(plant)?;
    /// let w = DMatrix::from_diagonal(&nalgebra::dvector![4e-10, 4e-10, 1.0]);
    /// let mut kf = SteadyStateKalman::new(&model, KalmanSettings::new(w, dmatrix![4e-10]))?;
    /// // Table 2: L_d = 28325
    /// assert!((kf.design().predictor_gain()[(2, 0)] - 28325.0).abs() < 5.0);
    /// let status = kf.update(&DVector::zeros(1), &DVector::from_element(1, 1e-6));
    /// assert_eq!(status, EstimatorStatus::Corrected);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn new(model: &AugmentedModel, settings: KalmanSettings) -> Result<Self> {
        Ok(Self::from_design(KalmanDesign::new(model, settings)?))
    }

    /// Wraps an existing design.
    pub fn from_design(design: KalmanDesign) -> Self {
        let dims = design.dims();
        let layout = Layout {
            n: dims.n_aug(),
            nu: dims.nu,
            ny: dims.ny,
        };
        let (corrected, open_loop) = fused_matrices(&design, layout);
        let oscillators: Vec<(usize, u32, f64, f64)> = design
            .oscillators
            .iter()
            .map(|&(i, order)| (i, order, design.a[(i, i)], design.a[(i + 1, i)]))
            .collect();
        let cols: Vec<usize> = oscillators.iter().flat_map(|o| [o.0, o.0 + 1]).collect();
        let c_osc = DMatrix::from_fn(layout.ny, cols.len(), |r, k| design.c[(r, cols[k])]);
        let m_c_osc = &design.gains.m_filter * &c_osc;
        Self {
            x: DVector::zeros(dims.nx),
            d: DVector::zeros(dims.nd),
            layout,
            w: vec![0.0; layout.width()],
            o: vec![0.0; layout.height()],
            pending_valid: false,
            rotation: oscillators.iter().map(|o| (o.2, o.3)).collect(),
            followed_hz: None,
            delta: vec![0.0; cols.len()],
            c_delta: vec![0.0; layout.ny],
            rt: Arc::new(KalmanRuntime {
                corrected: Fused::from_matrix(&corrected),
                open_loop: Fused::from_matrix(&open_loop),
                filter: design.settings.form == EstimatorForm::Filter,
                limit: design.settings.max_abs_measurement,
                layout,
                oscillators,
                c_osc: c_osc.as_slice().to_vec(),
                m_c_osc: m_c_osc.as_slice().to_vec(),
                design,
            }),
        }
    }

    /// The design (gains, covariances, settings).
    pub fn design(&self) -> &KalmanDesign {
        &self.rt.design
    }

    /// Rotates the oscillator pairs of harmonic disturbance states by `2 pi
    /// h f Ts` per period from now on (`f` \[Hz\]: the measured spin
    /// frequency), instead of the design's frequency: the internal model
    /// follows the measurement exactly while the gains stay the design's
    /// (a scheduled design keeps them near, [`Redesign::swap_design`]
    /// keeps the followed frequency). Allocation-free, one `sin_cos` per
    /// pair. Returns `false`, and changes nothing, for a design without
    /// oscillators, or an `f` that is not finite and > 0 or puts a
    /// harmonic at or beyond Nyquist.
    pub fn follow(&mut self, f_hz: f64) -> bool {
        if self.rt.oscillators.is_empty() || !(f_hz.is_finite() && f_hz > 0.0) {
            return false;
        }
        let ts = self.rt.design.ts;
        let tau = core::f64::consts::TAU;
        if self
            .rt
            .oscillators
            .iter()
            .any(|o| tau * f64::from(o.1) * f_hz * ts >= core::f64::consts::PI)
        {
            return false;
        }
        self.followed_hz = Some(f_hz);
        self.apply_followed();
        true
    }

    /// The frequency the oscillators follow \[Hz\]: the last accepted
    /// [`follow`](Self::follow), else the design's.
    pub fn followed_hz(&self) -> Option<f64> {
        self.followed_hz.or(self.rt.design.fundamental_hz)
    }

    fn apply_followed(&mut self) {
        let rt = &*self.rt;
        for (r, o) in self.rotation.iter_mut().zip(&rt.oscillators) {
            *r = match self.followed_hz {
                Some(f) => {
                    let (s, c) =
                        (core::f64::consts::TAU * f64::from(o.1) * f * rt.design.ts).sin_cos();
                    (c, s)
                }
                None => (o.2, o.3),
            };
        }
    }

    /// `o += ` the prediction's change when the oscillators turn by
    /// `rotation` instead of the design's: `delta = (R - R_d) xi` on each
    /// pair of `z`, through `I - M C` in the filter form when corrected.
    fn rotate(&mut self, corrected: bool) {
        let rt = &*self.rt;
        let l = self.layout;
        let mut any = false;
        for (k, (o, &(c, s))) in rt.oscillators.iter().zip(&self.rotation).enumerate() {
            let (dc, ds) = (c - o.2, s - o.3);
            let (xc, xs) = (self.w[o.0], self.w[o.0 + 1]);
            self.delta[2 * k] = dc * xc - ds * xs;
            self.delta[2 * k + 1] = ds * xc + dc * xs;
            any |= dc != 0.0 || ds != 0.0;
        }
        if !any {
            return;
        }
        for (k, o) in rt.oscillators.iter().enumerate() {
            self.o[o.0] += self.delta[2 * k];
            self.o[o.0 + 1] += self.delta[2 * k + 1];
        }
        if rt.filter && corrected {
            // x_{k+1|k+1} = (I - M C)(A z + ...) + M y; e = -C (A z + ...) + y
            let p = self.delta.len();
            self.c_delta.fill(0.0);
            for j in 0..p {
                for r in 0..l.ny {
                    self.c_delta[r] += rt.c_osc[j * l.ny + r] * self.delta[j];
                }
                for r in 0..l.n {
                    self.o[r] -= rt.m_c_osc[j * l.n + r] * self.delta[j];
                }
            }
            for r in 0..l.ny {
                self.o[l.n + r] -= self.c_delta[r];
            }
        }
    }

    /// The gain applied to the innovation in this form: `L` (predictor) or `M` (filter).
    pub fn gain(&self) -> &DMatrix<f64> {
        let d = &self.rt.design;
        match d.settings.form {
            EstimatorForm::Predictor => d.predictor_gain(),
            EstimatorForm::Filter => d.filter_gain(),
        }
    }

    /// The two matrices of the run-time product `o = Psi w` (see the
    /// `kernel` module): `(Psi, Psi_0)`, for a period that uses the
    /// measurement and one that does not, each `(n + ny) x (n + nu + 2 ny)`
    /// with `w = [z; u; y; e_prev]`, `o = [z_next; e_next]`. What an
    /// exported design carries to the `amb-embedded` run time.
    pub fn kernel_matrices(&self) -> (DMatrix<f64>, DMatrix<f64>) {
        fused_matrices(&self.rt.design, self.layout)
    }

    /// The full augmented estimate `[x_hat; d_hat]`.
    pub fn augmented_state(&self) -> DVectorView<'_, f64> {
        DVectorView::from_slice(&self.w[..self.layout.n], self.layout.n)
    }
}

/// Builds `Psi` (measurement used) and `Psi_0` (not used) for the form.
///
/// Predictor, `w = [z(k-1|k-2); u(k-1); y(k-1); -]`:
/// `z_next = (A - L C) z + B u + L y`, or `A z + B u` without `y`.
///
/// Filter, `w = [z(k-1|k-1); u(k-1); y(k); e(k-1)]` with `F = I - M C`:
/// `e_next = y - C (A z + B u + G e)`, `z_next = F (A z + B u + G e) + M y`,
/// or `z_next = A z + B u + G e` without `y`.
fn fused_matrices(d: &KalmanDesign, l: Layout) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, ny) = (l.n, l.ny);
    let zero_e = DMatrix::zeros(n, ny);
    let zero_y = DMatrix::zeros(n, ny);
    let no_e_rows = DMatrix::zeros(ny, l.width());
    match d.settings.form {
        EstimatorForm::Predictor => {
            let lp = &d.gains.l_predictor;
            let a_lc = &d.a - lp * &d.c;
            let corrected = blocks(l, n, &a_lc, &d.b, lp, &zero_e);
            let open = blocks(l, n, &d.a, &d.b, &zero_y, &zero_e);
            (stack(&corrected, &no_e_rows), stack(&open, &no_e_rows))
        }
        EstimatorForm::Filter => {
            let g = &d.g_innovation;
            let m = &d.gains.m_filter;
            let f = DMatrix::identity(n, n) - m * &d.c;
            let eye_y = DMatrix::identity(ny, ny);
            let e_rows = blocks(
                l,
                ny,
                &(-&d.c * &d.a),
                &(-&d.c * &d.b),
                &eye_y,
                &(-&d.c * g),
            );
            let z_rows = blocks(l, n, &(&f * &d.a), &(&f * &d.b), m, &(&f * g));
            let open = blocks(l, n, &d.a, &d.b, &zero_y, g);
            (stack(&z_rows, &e_rows), stack(&open, &no_e_rows))
        }
    }
}

impl Estimator for SteadyStateKalman {
    fn dims(&self) -> Dims {
        self.rt.design.dims()
    }

    #[track_caller]
    fn update(&mut self, u_prev: &DVector<f64>, y: &DVector<f64>) -> EstimatorStatus {
        check_lengths("SteadyStateKalman", self.rt.design.dims(), u_prev, y);
        let l = self.layout;
        let rt = &*self.rt;
        let fault = classify(y, rt.limit);
        let use_y = fault.is_none();
        // w = [z; u; y; e]: z is already in place
        let mut u_ok = true;
        for (slot, &v) in self.w[l.u()].iter_mut().zip(u_prev.iter()) {
            u_ok &= v.is_finite();
            *slot = v;
        }
        if !u_ok {
            self.w[l.u()].fill(0.0);
        }
        let filter = rt.filter;
        if filter && !self.pending_valid {
            self.w[l.e()].fill(0.0);
        }
        if filter && use_y {
            for (slot, &v) in self.w[l.y()].iter_mut().zip(y.iter()) {
                *slot = v;
            }
        }
        // Predictor: w holds y(k-1), usable if it was valid. Filter: y(k).
        let corrected = if filter { use_y } else { self.pending_valid };
        let psi = if corrected {
            &rt.corrected
        } else {
            &rt.open_loop
        };
        if !psi.apply(&self.w, &mut self.o) {
            // overflow from an absurd (but finite and in-range) measurement:
            // keep the last estimate and forget the measurement
            self.pending_valid = false;
            return EstimatorStatus::PredictedOnly(MeasurementFault::OutOfRange);
        }
        if self.followed_hz.is_some() {
            self.rotate(corrected);
        }
        // commit z and publish x_hat, d_hat
        let nx = self.x.len();
        let (o_x, o_d) = self.o[..l.n].split_at(nx);
        for ((w, x), &v) in self.w.iter_mut().zip(self.x.iter_mut()).zip(o_x) {
            *w = v;
            *x = v;
        }
        for ((w, d), &v) in self.w[nx..].iter_mut().zip(self.d.iter_mut()).zip(o_d) {
            *w = v;
            *d = v;
        }
        if use_y {
            if filter {
                for (e, &v) in self.w[l.e()].iter_mut().zip(&self.o[l.n..]) {
                    *e = v;
                }
            } else {
                for (slot, &v) in self.w[l.y()].iter_mut().zip(y.iter()) {
                    *slot = v;
                }
            }
        }
        self.pending_valid = use_y;
        status(fault, u_ok)
    }

    fn x_hat(&self) -> &DVector<f64> {
        &self.x
    }

    fn d_hat(&self) -> &DVector<f64> {
        &self.d
    }

    fn follow(&mut self, f_hz: f64) -> bool {
        SteadyStateKalman::follow(self, f_hz)
    }

    fn reset(&mut self, x: &DVector<f64>, d: &DVector<f64>) -> Result<(), CoreError> {
        check_estimate(x, d, self.x.len(), self.d.len())?;
        self.x.copy_from(x);
        self.d.copy_from(d);
        let nx = self.x.len();
        self.w[..nx].copy_from_slice(x.as_slice());
        self.w[nx..self.layout.n].copy_from_slice(d.as_slice());
        self.pending_valid = false;
        Ok(())
    }
}

impl Redesign for SteadyStateKalman {
    type Design = Arc<KalmanRuntime>;

    fn into_design(self) -> Self::Design {
        self.rt
    }

    fn accepts(&self, design: &Self::Design) -> bool {
        design.layout == self.layout
            && design.filter == self.rt.filter
            && design.oscillators.len() == self.rt.oscillators.len()
    }

    fn swap_design(&mut self, design: &mut Self::Design) -> Result<(), CoreError> {
        if !self.accepts(design) {
            return Err(incompatible_design("Kalman estimator design"));
        }
        core::mem::swap(&mut self.rt, design);
        // the followed frequency stays, against the new design's rotation
        self.apply_followed();
        Ok(())
    }
}
