//! An exact primal active-set method for small dense box-constrained QPs,
//! with every buffer preallocated.
//!
//! The iterate is always feasible. Each iteration solves the
//! equality-constrained problem on the free set (a Cholesky factorisation of
//! `H_FF`, at most `n^3/6` flops), then either steps to it, stopping at the
//! first bound it would cross (that bound joins the working set), or, when
//! it is feasible, checks the multipliers of the fixed variables and
//! releases the one with the most negative multiplier. With a positive
//! definite `H` the method terminates in finitely many iterations at the
//! exact optimum; an iteration cap bounds the run time, and if it is hit the
//! current (feasible) iterate is returned with
//! [`BoxQpOutcome::IterationLimit`].
//!
//! When the free variables are a trailing run (in an MPC: the first inputs
//! of the horizon at their bounds, the common saturation), `H_FF` is the
//! leading block of `H` factorised once in reverse order, and an
//! iteration needs only the triangular solves.
//!
//! Memory: `5 n^2 + 2 n` floats, `n` indices and `n` flags, allocated in
//! [`BoxQp::new`].

use std::sync::Arc;

use nalgebra::{DMatrix, DVector};

/// How a box-QP solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxQpOutcome {
    /// The unconstrained minimiser was feasible.
    Unconstrained,
    /// Optimal with at least one bound active.
    Optimal,
    /// The iteration cap was hit; the returned point is feasible.
    IterationLimit,
    /// Non-finite data, or `H_FF` not positive definite.
    Failed,
}

/// Outcome and iteration count of a box-QP solve.
#[must_use = "a QP solve reports whether its point is optimal"]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoxQpStatus {
    /// How the solve ended.
    pub outcome: BoxQpOutcome,
    /// Active-set iterations (0 when unconstrained).
    pub iterations: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Bound {
    Free,
    Lower,
    Upper,
}

/// The design data of a [`BoxQp`]: `H`, its inverse and the iteration cap,
/// shared between solvers of the same problem.
#[derive(Debug, Clone)]
pub struct BoxQpFactors {
    n: usize,
    h: DMatrix<f64>,
    /// `H` column-major as a flat slice (symmetric: column j is row j).
    h_flat: Vec<f64>,
    h_inv: DMatrix<f64>,
    /// The lower Cholesky factor of `H` in reverse index order (row `r` is
    /// variable `n - 1 - r`), column-major: when the free variables are a
    /// trailing run `n-k..n` (the first inputs of the horizon at their
    /// bounds), `H_FF` is its leading `k x k` block, already factorised.
    rev_chol: Vec<f64>,
    /// `rev_chol` is out of date ([`BoxQp::refactor`] leaves it so): the
    /// trailing subproblem forms it at its first use, so a period whose QP
    /// never frees a trailing run factorises `H` once.
    rev_stale: bool,
    /// The lower Cholesky factor of `H` (column-major), set by
    /// [`BoxQp::refactor`], which leaves `h_inv` out of date (NaN) and
    /// `solve` uses the factor instead.
    h_chol: Option<Vec<f64>>,
    max_iterations: u32,
}

/// Overwrites the lower triangle of the column-major symmetric `a` (`n x
/// n`) with its Cholesky factor and zeroes the strict upper triangle;
/// `false` on a pivot that is not positive and finite.
fn cholesky_lower(a: &mut [f64], n: usize) -> bool {
    // right-looking, column by column: every inner loop runs down a
    // contiguous column
    for j in 0..n {
        let d = a[j * n + j];
        if !(d.is_finite() && d > 0.0) {
            return false;
        }
        let d = d.sqrt();
        let inv = 1.0 / d;
        let (left, right) = a.split_at_mut((j + 1) * n);
        let col = &mut left[j * n..];
        col[j] = d;
        for v in &mut col[j + 1..] {
            *v *= inv;
        }
        for v in &mut col[..j] {
            *v = 0.0;
        }
        // trailing update: column c -= L_cj L_{c.., j}
        for c in (j + 1)..n {
            let lcj = col[c];
            let target = &mut right[(c - j - 1) * n..(c - j) * n];
            for (t, &l) in target[c..].iter_mut().zip(&col[c..]) {
                *t -= l * lcj;
            }
        }
    }
    true
}

/// Solver for `min 1/2 z'Hz + q'z` s.t. `lb <= z <= ub` with a fixed
/// positive definite `H`. The factors of `H` are shared ([`BoxQpFactors`]
/// behind an [`Arc`]); the solver owns only its scratch, so
/// [`swap_factors`](Self::swap_factors) exchanges the problem of a running
/// solver without allocating.
#[derive(Debug, Clone)]
pub struct BoxQp {
    f: Arc<BoxQpFactors>,
    n: usize,
    // scratch
    chol: Vec<f64>,
    free: Vec<usize>,
    state: Vec<Bound>,
    rhs: Vec<f64>,
    cand: Vec<f64>,
}

impl BoxQp {
    /// Prepares the solver for `H` (`n x n`, symmetric positive definite,
    /// checked by the caller) and an iteration cap.
    ///
    /// Returns `None` if `H` cannot be inverted.
    pub fn new(h: DMatrix<f64>, max_iterations: u32) -> Option<Self> {
        let n = h.nrows();
        let h_inv = h.clone().cholesky()?.inverse();
        let h_flat = h.as_slice().to_vec();
        let reversed = DMatrix::from_fn(n, n, |i, j| h[(n - 1 - i, n - 1 - j)]);
        let rev_chol = reversed.cholesky()?.l().as_slice().to_vec();
        Some(Self {
            f: Arc::new(BoxQpFactors {
                n,
                h,
                h_flat,
                h_inv,
                rev_chol,
                rev_stale: false,
                h_chol: None,
                max_iterations,
            }),
            n,
            chol: vec![0.0; n * n],
            free: Vec::with_capacity(n),
            state: vec![Bound::Free; n],
            rhs: vec![0.0; n],
            cand: vec![0.0; n],
        })
    }

    /// The Hessian `H`.
    pub fn hessian(&self) -> &DMatrix<f64> {
        &self.f.h
    }

    /// The iteration cap.
    pub fn max_iterations(&self) -> u32 {
        self.f.max_iterations
    }

    /// `H^-1` (NaN after [`refactor`](Self::refactor), which does not form
    /// it).
    pub fn hessian_inverse(&self) -> &DMatrix<f64> {
        &self.f.h_inv
    }

    /// The shared factors.
    pub fn factors(&self) -> &Arc<BoxQpFactors> {
        &self.f
    }

    /// Uses `f` (of the same size; shared, not copied) and returns `true`,
    /// or returns `false` and changes nothing when the sizes differ. No
    /// allocation.
    pub fn set_factors(&mut self, f: &Arc<BoxQpFactors>) -> bool {
        if f.n != self.n {
            return false;
        }
        self.f = Arc::clone(f);
        true
    }

    /// Exchanges the factors for `f` (of the same size; the old ones are
    /// left in `f`) and returns `true`, or returns `false` and changes
    /// nothing when the sizes differ. No allocation.
    pub fn swap_factors(&mut self, f: &mut Arc<BoxQpFactors>) -> bool {
        if f.n != self.n {
            return false;
        }
        core::mem::swap(&mut self.f, f);
        true
    }

    /// Replaces `H` by `h` (same size, symmetric positive definite) and
    /// factorises it in the buffers made by [`new`](Self::new): no
    /// allocation, `O(n^3)`. For a QP whose Hessian changes every period
    /// (a real-time iteration's, linearised along the trajectory). Returns
    /// `false`, and leaves the solver unusable until a successful call,
    /// when `h` has the wrong size or is not positive definite. Factors
    /// shared with another solver (a clone of this one, or
    /// [`factors`](Self::factors) held elsewhere) are copied first, once:
    /// that call allocates, the later ones do not.
    pub fn refactor(&mut self, h: &DMatrix<f64>) -> bool {
        let n = self.n;
        if h.shape() != (n, n) {
            return false;
        }
        let f = Arc::make_mut(&mut self.f);
        f.h.copy_from(h);
        f.h_flat.copy_from_slice(h.as_slice());
        // the factor of H, and of H in reverse index order (upper zero)
        let chol = f.h_chol.get_or_insert_with(|| vec![0.0; n * n]);
        chol.copy_from_slice(h.as_slice());
        let ok = cholesky_lower(chol, n);
        // the reverse-order factor when first needed; H^-1 is not formed:
        // `solve` uses the factor
        f.rev_stale = true;
        f.h_inv.fill(f64::NAN);
        ok
    }

    /// Solves for `z` (written in place). Allocation-free.
    ///
    /// # Panics
    /// If a vector length differs from `n`.
    #[track_caller]
    pub fn solve(
        &mut self,
        q: &DVector<f64>,
        lb: &DVector<f64>,
        ub: &DVector<f64>,
        z: &mut DVector<f64>,
    ) -> BoxQpStatus {
        assert!(q.len() == self.n && z.len() == self.n);
        if q.iter().any(|v| !v.is_finite()) {
            return BoxQpStatus {
                outcome: BoxQpOutcome::Failed,
                iterations: 0,
            };
        }
        // unconstrained minimiser z = -H^-1 q
        match &self.f.h_chol {
            None => z.gemv(-1.0, &self.f.h_inv, q, 0.0),
            Some(l) => {
                // z = -H^-1 q by the two triangular solves with L
                let n = self.n;
                for i in 0..n {
                    let mut s = -q[i];
                    for k in 0..i {
                        s -= l[k * n + i] * z[k];
                    }
                    z[i] = s / l[i * n + i];
                }
                for i in (0..n).rev() {
                    let mut s = z[i];
                    for k in (i + 1)..n {
                        s -= l[i * n + k] * z[k];
                    }
                    z[i] = s / l[i * n + i];
                }
            }
        }
        self.solve_from_unconstrained(q, lb, ub, z)
    }

    /// As [`solve`](Self::solve), with `z` already holding the unconstrained
    /// minimiser `-H^-1 q` (callers that can form it more cheaply than
    /// `H^-1 q` do so, e.g. the MPC backend from precomputed `H^-1 F`).
    #[track_caller]
    pub fn solve_from_unconstrained(
        &mut self,
        q: &DVector<f64>,
        lb: &DVector<f64>,
        ub: &DVector<f64>,
        z: &mut DVector<f64>,
    ) -> BoxQpStatus {
        let n = self.n;
        assert!(q.len() == n && lb.len() == n && ub.len() == n && z.len() == n);
        let failed = BoxQpStatus {
            outcome: BoxQpOutcome::Failed,
            iterations: 0,
        };
        if z.iter().chain(q.iter()).any(|v| !v.is_finite())
            || lb
                .iter()
                .zip(ub.iter())
                .any(|(l, u)| l.is_nan() || u.is_nan() || l > u)
        {
            return failed;
        }
        let mut clamped = false;
        for i in 0..n {
            if z[i] < lb[i] {
                z[i] = lb[i];
                self.state[i] = Bound::Lower;
                clamped = true;
            } else if z[i] > ub[i] {
                z[i] = ub[i];
                self.state[i] = Bound::Upper;
                clamped = true;
            } else {
                self.state[i] = Bound::Free;
            }
        }
        if !clamped {
            return BoxQpStatus {
                outcome: BoxQpOutcome::Unconstrained,
                iterations: 0,
            };
        }
        let mut it = 0;
        while it < self.f.max_iterations {
            it += 1;
            if !self.free_subproblem(q, z) {
                return BoxQpStatus {
                    outcome: BoxQpOutcome::Failed,
                    iterations: it,
                };
            }
            // step length towards the candidate, limited by the first bound
            let mut alpha = 1.0f64;
            let mut blocking: Option<(usize, Bound)> = None;
            for (k, &i) in self.free.iter().enumerate() {
                let d = self.cand[k] - z[i];
                if d < 0.0 && self.cand[k] < lb[i] {
                    let a = (lb[i] - z[i]) / d;
                    if a < alpha {
                        alpha = a.max(0.0);
                        blocking = Some((i, Bound::Lower));
                    }
                } else if d > 0.0 && self.cand[k] > ub[i] {
                    let a = (ub[i] - z[i]) / d;
                    if a < alpha {
                        alpha = a.max(0.0);
                        blocking = Some((i, Bound::Upper));
                    }
                }
            }
            for (k, &i) in self.free.iter().enumerate() {
                z[i] += alpha * (self.cand[k] - z[i]);
                z[i] = z[i].clamp(lb[i], ub[i]);
            }
            if let Some((i, b)) = blocking {
                z[i] = if b == Bound::Lower { lb[i] } else { ub[i] };
                self.state[i] = b;
                continue;
            }
            // at the subproblem optimum: multipliers g_i = (H z + q)_i of
            // the fixed variables
            let zs = z.as_slice();
            let mut release: Option<usize> = None;
            let mut worst = 0.0;
            for i in 0..n {
                let sign = match self.state[i] {
                    Bound::Lower => -1.0,
                    Bound::Upper => 1.0,
                    Bound::Free => continue,
                };
                let row = &self.f.h_flat[i * n..(i + 1) * n];
                let g = q[i] + row.iter().zip(zs).map(|(h, z)| h * z).sum::<f64>();
                let violation = sign * g;
                if violation > worst {
                    worst = violation;
                    release = Some(i);
                }
            }
            match release {
                // tolerance: multipliers this small are rounding noise
                Some(i) if worst > 1e-14 * (1.0 + q.amax()) => {
                    self.state[i] = Bound::Free;
                }
                _ => {
                    return BoxQpStatus {
                        outcome: BoxQpOutcome::Optimal,
                        iterations: it,
                    }
                }
            }
        }
        BoxQpStatus {
            outcome: BoxQpOutcome::IterationLimit,
            iterations: it,
        }
    }

    /// [`free_subproblem`](Self::free_subproblem) for free variables
    /// `n-k..n`, with the leading block of the reverse-order factor.
    fn trailing_subproblem(&mut self, q: &DVector<f64>, zs: &[f64]) -> bool {
        let (n, k) = (self.n, self.free.len());
        if self.f.rev_stale {
            // unique after `refactor` (no allocation) unless the solver
            // was cloned in between
            let f = Arc::make_mut(&mut self.f);
            for j in 0..n {
                for i in 0..n {
                    f.rev_chol[j * n + i] = f.h_flat[(n - 1 - j) * n + (n - 1 - i)];
                }
            }
            if !cholesky_lower(&mut f.rev_chol, n) {
                return false;
            }
            f.rev_stale = false;
        }
        let l = &self.f.rev_chol;
        // rhs in reverse order: position r is variable n - 1 - r
        for r in 0..k {
            let i = n - 1 - r;
            let row = &self.f.h_flat[i * n..(i + 1) * n];
            let mut s = -q[i];
            for j in 0..n - k {
                s -= row[j] * zs[j];
            }
            self.rhs[r] = s;
        }
        // L y = rhs, then L' x = y (L column-major, stride n)
        for r in 0..k {
            let mut s = self.rhs[r];
            for p in 0..r {
                s -= l[p * n + r] * self.rhs[p];
            }
            let d = l[r * n + r];
            if !(d > 0.0 && d.is_finite()) {
                return false;
            }
            self.rhs[r] = s / d;
        }
        for r in (0..k).rev() {
            let mut s = self.rhs[r];
            for p in (r + 1)..k {
                s -= l[r * n + p] * self.rhs[p];
            }
            self.rhs[r] = s / l[r * n + r];
        }
        // cand is indexed like free (ascending): free[a] = n - k + a
        for a in 0..k {
            self.cand[a] = self.rhs[k - 1 - a];
        }
        true
    }

    /// Solves `H_FF z_F = -(q_F + H_FB z_B)` into `cand` (indexed like
    /// `free`). Returns `false` if `H_FF` is not positive definite.
    fn free_subproblem(&mut self, q: &DVector<f64>, z: &DVector<f64>) -> bool {
        let n = self.n;
        self.free.clear();
        for i in 0..n {
            if self.state[i] == Bound::Free {
                self.free.push(i);
            }
        }
        let k = self.free.len();
        let zs = z.as_slice();
        if k > 0 && self.free[0] == n - k {
            return self.trailing_subproblem(q, zs);
        }
        // rhs = -(q_F + H_FB z_B) and H_FF (column-major k x k in chol)
        for (a, &i) in self.free.iter().enumerate() {
            let row = &self.f.h_flat[i * n..(i + 1) * n];
            let mut r = -q[i];
            for ((hij, zj), st) in row.iter().zip(zs).zip(&self.state) {
                if *st != Bound::Free {
                    r -= hij * zj;
                }
            }
            self.rhs[a] = r;
            let col = &mut self.chol[a * k..(a + 1) * k];
            for (c, &j) in col.iter_mut().zip(&self.free) {
                *c = row[j];
            }
        }
        // Cholesky of the leading k x k block, lower triangle
        for j in 0..k {
            let mut d = self.chol[j * k + j];
            for p in 0..j {
                d -= self.chol[p * k + j] * self.chol[p * k + j];
            }
            if !(d > 0.0 && d.is_finite()) {
                return false;
            }
            let d = d.sqrt();
            self.chol[j * k + j] = d;
            for i in (j + 1)..k {
                let mut s = self.chol[j * k + i];
                for p in 0..j {
                    s -= self.chol[p * k + i] * self.chol[p * k + j];
                }
                self.chol[j * k + i] = s / d;
            }
        }
        // forward and back substitution
        for i in 0..k {
            let mut s = self.rhs[i];
            for p in 0..i {
                s -= self.chol[p * k + i] * self.cand[p];
            }
            self.cand[i] = s / self.chol[i * k + i];
        }
        for i in (0..k).rev() {
            let mut s = self.cand[i];
            for p in (i + 1)..k {
                s -= self.chol[i * k + p] * self.cand[p];
            }
            self.cand[i] = s / self.chol[i * k + i];
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::qp::kkt_residual;
    use nalgebra::{dmatrix, dvector};

    #[test]
    fn two_dimensional_cases_with_known_answers() {
        let h = dmatrix![2.0, 0.5; 0.5, 1.0];
        let mut qp = BoxQp::new(h.clone(), 20).unwrap();
        let mut z = DVector::zeros(2);
        // unconstrained optimum inside the box
        let q = dvector![-1.0, -1.0];
        let (lb, ub) = (dvector![-10.0, -10.0], dvector![10.0, 10.0]);
        let st = qp.solve(&q, &lb, &ub, &mut z);
        assert_eq!(st.outcome, BoxQpOutcome::Unconstrained);
        let exact = -h.clone().try_inverse().unwrap() * &q;
        assert!((&z - exact).norm() < 1e-14);
        // z1 capped at 0.1: then z2 = (1 - 0.5*0.1)/1 = 0.95
        let ub = dvector![0.1, 10.0];
        let st = qp.solve(&q, &lb, &ub, &mut z);
        assert_eq!(st.outcome, BoxQpOutcome::Optimal);
        assert!(
            (z[0] - 0.1).abs() < 1e-15 && (z[1] - 0.95).abs() < 1e-14,
            "{z}"
        );
        assert!(kkt_residual(&h, &q, &lb, &ub, &z, 1e-12) < 1e-14);
    }

    /// A solver refactored to `H2` gives what a solver made for `H2`
    /// gives, over bounds that leave none, the leading or scattered
    /// variables active; a clone's refactor leaves the original alone; a
    /// matrix that is not positive definite is refused.
    #[test]
    fn refactor_matches_a_fresh_solver() {
        let n = 8;
        let spd = |s: f64| {
            DMatrix::from_fn(n, n, |i, j| {
                let base = 1.0 / (1.0 + s * (i as f64 - j as f64).abs());
                if i == j {
                    base + 2.0 + s
                } else {
                    base
                }
            })
        };
        let (h1, h2) = (spd(0.5), spd(2.0));
        let mut qp = BoxQp::new(h1.clone(), 100).unwrap();
        let mut fresh = BoxQp::new(h2.clone(), 100).unwrap();
        let other = qp.clone();
        assert!(qp.refactor(&h2));
        assert_eq!(other.hessian(), &h1, "the clone keeps its factors");
        let q = DVector::from_fn(n, |i, _| (i as f64 * 1.3).sin() * 5.0);
        for (lo, hi) in [(-100.0, 100.0), (-0.5, 0.5), (0.0, 0.2)] {
            let (lb, ub) = (DVector::from_element(n, lo), DVector::from_element(n, hi));
            let (mut z1, mut z2) = (DVector::zeros(n), DVector::zeros(n));
            let s1 = qp.solve(&q, &lb, &ub, &mut z1);
            let s2 = fresh.solve(&q, &lb, &ub, &mut z2);
            assert_eq!(s1.outcome, s2.outcome);
            assert!((&z1 - &z2).amax() < 1e-12, "{lo} {hi}: {z1} vs {z2}");
        }
        let mut bad = h2.clone();
        bad[(0, 0)] = -1.0;
        assert!(!qp.refactor(&bad));
        assert!(!qp.refactor(&DMatrix::identity(3, 3)));
    }

    #[test]
    fn non_finite_data_fails_cleanly() {
        let mut qp = BoxQp::new(DMatrix::identity(2, 2), 20).unwrap();
        let mut z = DVector::zeros(2);
        let st = qp.solve(
            &dvector![f64::NAN, 0.0],
            &dvector![-1.0, -1.0],
            &dvector![1.0, 1.0],
            &mut z,
        );
        assert_eq!(st.outcome, BoxQpOutcome::Failed);
    }
}
