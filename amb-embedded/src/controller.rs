//! One control period on a [`Design`]: the steady-state Kalman update, the
//! targets, the condensed QP and the fallback law.

use core::ops::Deref;

use crate::design::{Design, DesignError, Fused};
use crate::linalg::{finite, mul, mul_add, mul_sub};
use crate::qp::{BoundState, BoxQp, QpOutcome, QpStatus};
use crate::real::Real;
use crate::status::{EstimatorStatus, Status, TargetStatus};

/// The run-time state of one controller (5 kB for the paper's design, 60 kB
/// for the rotor's: see the crate docs) and its design `D`: a reference, on a
/// board typically to a `static` (`&'static Design<..>`), or any owner
/// that dereferences to the design (a `Box` where there is a heap).
#[derive(Debug, Clone)]
pub struct Controller<
    D,
    const NX: usize,
    const ND: usize,
    const NA: usize,
    const NU: usize,
    const NY: usize,
    const NZ: usize,
    T = f64,
> {
    d: D,
    // estimator: w = [za; u; y; e], za = [x_hat; d_hat]
    za: [T; NA],
    wu: [T; NU],
    wy: [T; NY],
    we: [T; NY],
    pending_valid: bool,
    // harmonic states: the rotation [cos, sin] each pair turns by per
    // period, and the frequency followed (None: the design's)
    rotation: [[T; 2]; ND],
    followed_hz: Option<T>,
    // targets
    x_t: [T; NX],
    u_t: [T; NU],
    sat_qp: BoxQp<NU, T>,
    // MPC
    qp: BoxQp<NZ, T>,
    z_u: [T; NZ],
    z: [T; NZ],
    lb: [T; NZ],
    ub: [T; NZ],
    u: [T; NU],
}

impl<
        D: Deref<Target = Design<NX, ND, NA, NU, NY, NZ, T>>,
        const NX: usize,
        const ND: usize,
        const NA: usize,
        const NU: usize,
        const NY: usize,
        const NZ: usize,
        T: Real,
    > Controller<D, NX, ND, NA, NU, NY, NZ, T>
{
    /// A controller at rest (zero estimate, targets and input) on
    /// `design`, which is checked first.
    pub fn new(design: D) -> Result<Self, DesignError> {
        design.check()?;
        let mut qp = BoxQp::new();
        // a design that passed its checks has a positive definite H (else
        // the solves fail and the fallback law runs)
        let _ = qp.prepare(&design.h, &design.h_inv);
        let rotation = design.harmonics.map_or([[T::ZERO; 2]; ND], |h| h.rotation);
        Ok(Self {
            d: design,
            za: [T::ZERO; NA],
            wu: [T::ZERO; NU],
            wy: [T::ZERO; NY],
            we: [T::ZERO; NY],
            pending_valid: false,
            rotation,
            followed_hz: None,
            x_t: [T::ZERO; NX],
            u_t: [T::ZERO; NU],
            sat_qp: BoxQp::new(),
            qp,
            z_u: [T::ZERO; NZ],
            z: [T::ZERO; NZ],
            lb: [T::ZERO; NZ],
            ub: [T::ZERO; NZ],
            u: [T::ZERO; NU],
        })
    }

    /// The working set the last constrained solve ended with: which inputs
    /// of the horizon sat at a bound (stale after an unconstrained period,
    /// which skips the solver).
    pub fn last_active_set(&self) -> [BoundState; NZ] {
        self.qp.active_set()
    }

    /// The last period's QP data `(z_u, lb, ub)`: the unconstrained
    /// minimiser of the input sequence relative to `u_T` and its bounds
    /// (\[A\]), e.g. to log a period and solve it again offline.
    pub fn last_qp_data(&self) -> (&[T; NZ], &[T; NZ], &[T; NZ]) {
        (&self.z_u, &self.lb, &self.ub)
    }

    /// The design.
    pub fn design(&self) -> &Design<NX, ND, NA, NU, NY, NZ, T> {
        &self.d
    }

    /// One period: the measurement `y` and the reference `r` (units of
    /// `y`, e.g. \[m\]) give the input `u(k)` (e.g. \[A\]) and the status.
    /// Never panics; a non-finite `y` or `r` is reported in the status.
    pub fn step(&mut self, r: &[T; NY], y: &[T; NY]) -> ([T; NU], Status) {
        let estimator = self.estimate(y);
        let target = self.targets(r);
        let solve = self.solve();
        let mut usable = matches!(
            solve.outcome,
            QpOutcome::Unconstrained | QpOutcome::Optimal | QpOutcome::IterationLimit
        );
        let mut candidate = [T::ZERO; NU];
        if usable {
            for ((c, &ut), &dz) in candidate.iter_mut().zip(&self.u_t).zip(&self.z) {
                *c = ut + dz;
            }
            usable = finite(&candidate);
        }
        let mut fallback_used = false;
        if !usable && self.d.has_fallback {
            usable = self.lq(&mut candidate);
            fallback_used = usable;
        }
        if usable {
            self.u = candidate;
        }
        (
            self.u,
            Status {
                estimator,
                target,
                solve,
                fallback_used,
                held_previous_input: !usable,
            },
        )
    }

    /// The estimate `x_hat` (the predictor's `x_hat(k|k-1)` or the filter's
    /// `x_hat(k|k)`).
    pub fn x_hat(&self) -> [T; NX] {
        let mut x = [T::ZERO; NX];
        for (o, &v) in x.iter_mut().zip(&self.za) {
            *o = v;
        }
        x
    }

    /// The disturbance estimate `d_hat`.
    pub fn d_hat(&self) -> [T; ND] {
        let mut d = [T::ZERO; ND];
        for (o, &v) in d.iter_mut().zip(self.za.iter().skip(NX)) {
            *o = v;
        }
        d
    }

    /// The input of the last period.
    pub fn last_input(&self) -> [T; NU] {
        self.u
    }

    /// The targets `(x_T, u_T)` of the last period.
    pub fn last_target(&self) -> ([T; NX], [T; NU]) {
        (self.x_t, self.u_t)
    }

    /// Restarts the estimator at `(x_hat, d_hat)` (the next period predicts
    /// from it without a pending measurement). Returns `false` and changes
    /// nothing if a value is not finite.
    pub fn reset(&mut self, x_hat: &[T; NX], d_hat: &[T; ND]) -> bool {
        if !(finite(x_hat) && finite(d_hat)) {
            return false;
        }
        for (o, &v) in self.za.iter_mut().zip(x_hat.iter().chain(d_hat)) {
            *o = v;
        }
        self.pending_valid = false;
        true
    }

    /// Turns the oscillator pairs of the harmonic disturbance states by
    /// `2 pi h f Ts` per period from now on (`f_hz` \[Hz\]: the measured
    /// spin frequency), instead of the design's angle; the gains stay the
    /// design's (as `amb_estimators::SteadyStateKalman::follow`). One
    /// `sin`/`cos` per pair (libm), no allocation. Returns `false`, and
    /// changes nothing, for a design without harmonic states or an `f_hz`
    /// that is not finite and > 0 or puts a harmonic at or beyond Nyquist.
    pub fn follow(&mut self, f_hz: T) -> bool {
        let Some(h) = &self.d.harmonics else {
            return false;
        };
        if !(f_hz.is_finite() && f_hz > T::ZERO) {
            return false;
        }
        let ts = self.d.ts;
        let beyond = h
            .order
            .iter()
            .any(|&o| o > 0 && T::TAU * T::from_u32(o) * f_hz * ts >= T::PI);
        if beyond {
            return false;
        }
        for (r, &o) in self.rotation.iter_mut().zip(&h.order) {
            if o > 0 {
                let (s, c) = (T::TAU * T::from_u32(o) * f_hz * ts).sincos();
                *r = [c, s];
            }
        }
        self.followed_hz = Some(f_hz);
        true
    }

    /// The frequency the oscillators follow \[Hz\]: the last accepted
    /// [`follow`](Self::follow), else the design's (`None` without
    /// harmonic states).
    pub fn followed_hz(&self) -> Option<T> {
        self.followed_hz
            .or(self.d.harmonics.map(|h| h.fundamental_hz))
    }

    /// Sets the input the estimator is told was applied last. Returns
    /// `false` and changes nothing if a value is not finite.
    pub fn set_last_input(&mut self, u: &[T; NU]) -> bool {
        if !finite(u) {
            return false;
        }
        self.u = *u;
        true
    }

    fn estimate(&mut self, y: &[T; NY]) -> EstimatorStatus {
        let d = &*self.d;
        let fault = if !finite(y) {
            Some(EstimatorStatus::NonFinite)
        } else if y.iter().any(|v| v.abs() > d.max_abs_measurement) {
            Some(EstimatorStatus::OutOfRange)
        } else {
            None
        };
        let use_y = fault.is_none();
        let u_ok = finite(&self.u);
        self.wu = if u_ok { self.u } else { [T::ZERO; NU] };
        if d.filter && !self.pending_valid {
            self.we = [T::ZERO; NY];
        }
        if d.filter && use_y {
            self.wy = *y;
        }
        let corrected = if d.filter { use_y } else { self.pending_valid };
        let psi = if corrected {
            &d.corrected
        } else {
            &d.open_loop
        };
        let (mut z_next, mut e_next) = ([T::ZERO; NA], [T::ZERO; NY]);
        if d.filter {
            apply(
                psi,
                &self.za,
                &self.wu,
                &self.wy,
                &self.we,
                &mut z_next,
                &mut e_next,
            );
        } else {
            // the predictor form carries no innovation: its `e` blocks are
            // zero (eq 13)
            mul(&psi.zz, &self.za, &mut z_next);
            mul_add(&psi.zu, &self.wu, &mut z_next);
            mul_add(&psi.zy, &self.wy, &mut z_next);
        }
        if !(finite(&z_next) && finite(&e_next)) {
            self.pending_valid = false;
            return EstimatorStatus::OutOfRange;
        }
        if self.followed_hz.is_some() {
            self.rotate(d.filter && corrected, &mut z_next, &mut e_next);
        }
        self.za = z_next;
        if use_y {
            if d.filter {
                self.we = e_next;
            } else {
                self.wy = *y;
            }
        }
        self.pending_valid = use_y;
        match (fault, u_ok) {
            (Some(f), _) => f,
            (None, false) => EstimatorStatus::InputRejected,
            (None, true) => EstimatorStatus::Corrected,
        }
    }

    /// The change of the prediction when the oscillators turn by
    /// `rotation` instead of the design's angle: `delta = (R - R_d) xi` on
    /// each pair of the last estimate, through `I - M C` and into the
    /// innovation in a corrected filter period.
    fn rotate(&self, filter_corrected: bool, z_next: &mut [T; NA], e_next: &mut [T; NY]) {
        let Some(h) = &self.d.harmonics else {
            return;
        };
        let mut delta = [T::ZERO; ND];
        let mut any = false;
        let xi = self.za.iter().skip(NX);
        for (j, ((&o, (r, r0)), &xc)) in h
            .order
            .iter()
            .zip(self.rotation.iter().zip(&h.rotation))
            .zip(xi)
            .enumerate()
        {
            if o == 0 {
                continue;
            }
            let xs = self.za.get(NX + j + 1).copied().unwrap_or(T::ZERO);
            let (dc, ds) = (r[0] - r0[0], r[1] - r0[1]);
            if let Some(v) = delta.get_mut(j) {
                *v = dc * xc - ds * xs;
            }
            if let Some(v) = delta.get_mut(j + 1) {
                *v = ds * xc + dc * xs;
            }
            any |= dc != T::ZERO || ds != T::ZERO;
        }
        if !any {
            return;
        }
        for (z, &dj) in z_next.iter_mut().skip(NX).zip(&delta) {
            *z += dj;
        }
        if filter_corrected {
            mul_sub(&h.m_c_d, &delta, z_next);
            mul_sub(&h.c_d, &delta, e_next);
        }
    }

    fn targets(&mut self, r: &[T; NY]) -> TargetStatus {
        let d = &*self.d;
        let dh = self.d_hat();
        if !(finite(r) && finite(&dh)) {
            return TargetStatus::Rejected;
        }
        mul(&d.t_xr, r, &mut self.x_t);
        mul_add(&d.t_xd, &dh, &mut self.x_t);
        mul(&d.t_ur, r, &mut self.u_t);
        mul_add(&d.t_ud, &dh, &mut self.u_t);
        let mut status = if d.least_squares {
            TargetStatus::LeastSquares
        } else {
            TargetStatus::Exact
        };
        let violates = self
            .u_t
            .iter()
            .zip(d.u_min.iter().zip(&d.u_max))
            .any(|(u, (l, h))| u < l || u > h);
        if violates {
            status = TargetStatus::Saturated;
            let mut solved = false;
            if let Some(s) = &d.saturation {
                // q = -G' Qs (r - G_d d); the unconstrained minimiser -H^-1 q
                let mut resid = *r;
                mul_sub(&s.g_d, &dh, &mut resid);
                let mut q = [T::ZERO; NU];
                mul_sub(&s.g_t_qs, &resid, &mut q);
                let mut u_unc = [T::ZERO; NU];
                mul_sub(&s.h_inv, &q, &mut u_unc);
                let mut u = [T::ZERO; NU];
                let st = self.sat_qp.solve(
                    &s.h,
                    &s.h_inv,
                    &u_unc,
                    &d.u_min,
                    &d.u_max,
                    s.max_iterations,
                    &mut u,
                );
                if st.outcome != QpOutcome::Failed {
                    self.u_t = u;
                    mul(&s.s_u, &u, &mut self.x_t);
                    mul_add(&s.s_d, &dh, &mut self.x_t);
                    solved = true;
                }
            }
            if !solved {
                for (u, (l, h)) in self.u_t.iter_mut().zip(d.u_min.iter().zip(&d.u_max)) {
                    *u = u.clamp(*l, *h);
                }
            }
        }
        if let Some(h) = &d.harmonics {
            // the periodic targets, after eq (17) and its bounds
            let (mut xh, mut uh) = ([T::ZERO; NX], [T::ZERO; NU]);
            mul(&h.t_xh, &dh, &mut xh);
            mul(&h.t_uh, &dh, &mut uh);
            for (t, v) in self.x_t.iter_mut().zip(xh) {
                *t += v;
            }
            for (t, v) in self.u_t.iter_mut().zip(uh) {
                *t += v;
            }
        }
        status
    }

    fn solve(&mut self) -> QpStatus {
        let d = &*self.d;
        let failed = QpStatus {
            outcome: QpOutcome::Failed,
            iterations: 0,
        };
        let (x, dh) = (self.x_hat(), self.d_hat());
        if !(finite(&x) && finite(&dh) && finite(&self.x_t) && finite(&self.u_t)) {
            return failed;
        }
        // dx0 = x_hat - x_T;  c = A x_T + B u_T + B_d d_hat - x_T
        let mut dx0 = x;
        for (o, &t) in dx0.iter_mut().zip(&self.x_t) {
            *o -= t;
        }
        let mut c = [T::ZERO; NX];
        mul(&d.a, &self.x_t, &mut c);
        mul_add(&d.b, &self.u_t, &mut c);
        if d.disturbance_in_prediction {
            mul_add(&d.bd, &dh, &mut c);
        }
        for (o, &t) in c.iter_mut().zip(&self.x_t) {
            *o -= t;
        }
        // z_u = -(H^-1 F dx0 + H^-1 F_c c), summed column by column (in
        // wide steps over the horizon), into a local the compiler keeps in
        // registers
        let mut z_u = [T::ZERO; NZ];
        for ((f, fc), (&a, &b)) in d
            .hinv_f_cols
            .iter()
            .zip(&d.hinv_f_c_cols)
            .zip(dx0.iter().zip(&c))
        {
            for ((z, &fi), &fci) in z_u.iter_mut().zip(f).zip(fc) {
                *z -= fi * a + fci * b;
            }
        }
        // the bounds u_min - u_T <= z <= u_max - u_T of every stage, in
        // locals the compiler keeps in registers
        let (mut lb, mut ub) = ([T::ZERO; NZ], [T::ZERO; NZ]);
        for (lbs, ubs) in lb.chunks_exact_mut(NU).zip(ub.chunks_exact_mut(NU)) {
            for ((l, h), ((lo, hi), ut)) in lbs
                .iter_mut()
                .zip(ubs.iter_mut())
                .zip(d.u_min.iter().zip(&d.u_max).zip(&self.u_t))
            {
                *l = *lo - *ut;
                *h = *hi - *ut;
            }
        }
        if let Some(h) = &d.harmonics {
            // the stages' bounds move with the periodic input targets:
            // -(S d_hat) + (u_min - u_T)
            let mut shift = [T::ZERO; NZ];
            mul(&h.bound_shift, &dh, &mut shift);
            for ((l, u), s) in lb.iter_mut().zip(ub.iter_mut()).zip(shift) {
                *l += -s;
                *u += -s;
            }
        }
        (self.z_u, self.lb, self.ub) = (z_u, lb, ub);
        if !finite(&z_u) {
            return failed;
        }
        // whether z_u is inside them (the common, unconstrained period)
        let inside = z_u
            .iter()
            .zip(&lb)
            .zip(&ub)
            .fold(true, |ok, ((z, l), h)| ok & (z >= l) & (z <= h));
        if inside {
            self.z = z_u;
            return QpStatus {
                outcome: QpOutcome::Unconstrained,
                iterations: 0,
            };
        }
        self.qp.solve(
            &d.h,
            &d.h_inv,
            &self.z_u,
            &self.lb,
            &self.ub,
            d.max_iterations,
            &mut self.z,
        )
    }

    /// The clipped LQ law into `u`; `false` if it is not finite.
    fn lq(&self, u: &mut [T; NU]) -> bool {
        let d = &*self.d;
        let mut dx = self.x_hat();
        for (o, &t) in dx.iter_mut().zip(&self.x_t) {
            *o -= t;
        }
        *u = self.u_t;
        mul_sub(&d.lq_gain, &dx, u);
        if !finite(u) {
            return false;
        }
        for (v, (l, h)) in u.iter_mut().zip(d.u_min.iter().zip(&d.u_max)) {
            *v = v.clamp(*l, *h);
        }
        true
    }
}

/// `[z_next; e_next] = Psi [z; u; y; e]`, each output summed over the
/// columns in order (as the `amb-estimators` kernel does).
fn apply<T: Real, const NA: usize, const NU: usize, const NY: usize>(
    psi: &Fused<NA, NU, NY, T>,
    z: &[T; NA],
    u: &[T; NU],
    y: &[T; NY],
    e: &[T; NY],
    z_next: &mut [T; NA],
    e_next: &mut [T; NY],
) {
    mul(&psi.zz, z, z_next);
    mul_add(&psi.zu, u, z_next);
    mul_add(&psi.zy, y, z_next);
    mul_add(&psi.ze, e, z_next);
    mul(&psi.ez, z, e_next);
    mul_add(&psi.eu, u, e_next);
    mul_add(&psi.ey, y, e_next);
    mul_add(&psi.ee, e, e_next);
}
