//! The exact primal active-set method for `min 1/2 z'Hz + q'z` subject to
//! `lb <= z <= ub`, working from the precomputed inverse `W = H^-1`.
//!
//! With the variables of a working set `B` fixed at their bounds `v_B`,
//! the equality-constrained minimiser is
//!
//! ```text
//! z = z_u - W[:, B] mu,    W_BB mu = z_u[B] - v_B,    z_u = -W q
//! ```
//!
//! and `mu = -(Hz + q)_B` are the bound multipliers. Each iteration
//! solves whichever system is smaller: with `b` bounds active of `n`, the
//! `b x b` block `W_BB` above, or, when more than half the variables sit at
//! a bound (a long saturation), the free block of `H`,
//! `H_FF (z - z_u)_F = -H_FB (v_B - z_u[B])`, and the multipliers from the
//! gradient `H (z - z_u)`. Either is an `LDL'` factorisation (no square root)
//! of at most `n/2` variables. The iterate stays feasible; an iteration
//! steps towards the minimiser and stops at the first bound it would cross
//! (which joins `B`), or, at the minimiser, releases the bound whose
//! multiplier has the wrong sign. With `H` positive definite the method
//! ends at the exact optimum; the iteration cap bounds the run time.

use crate::linalg::get;

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpOutcome {
    /// The unconstrained minimiser was feasible.
    Unconstrained,
    /// Optimal with at least one bound active.
    Optimal,
    /// The iteration cap was hit; the returned point is feasible.
    IterationLimit,
    /// Non-finite data, crossed bounds, or `W_BB` not positive definite.
    Failed,
}

/// Outcome and iteration count of a solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QpStatus {
    /// How the solve ended.
    pub outcome: QpOutcome,
    /// Active-set iterations (0 when unconstrained).
    pub iterations: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Bound {
    Free,
    Lower,
    Upper,
}

/// The scratch of an `N`-variable box QP (no heap).
#[derive(Debug, Clone)]
pub struct BoxQp<const N: usize> {
    state: [Bound; N],
    fixed: [usize; N],
    /// `LDL'` of `W_BB`: unit lower triangle below the diagonal, `D` on it.
    ldl: [[f64; N]; N],
    mu: [f64; N],
    cand: [f64; N],
    free: [usize; N],
    diag: [f64; N],
}

impl<const N: usize> Default for BoxQp<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> BoxQp<N> {
    /// Empty scratch.
    pub const fn new() -> Self {
        Self {
            state: [Bound::Free; N],
            fixed: [0; N],
            ldl: [[0.0; N]; N],
            mu: [0.0; N],
            cand: [0.0; N],
            free: [0; N],
            diag: [0.0; N],
        }
    }

    /// Solves for `z` from the unconstrained minimiser `z_u = -W q`, with
    /// the Hessian `h` and `W = H^-1` (both symmetric positive definite),
    /// bounds `lb <= ub` and at most `max_iterations` iterations. `z` is
    /// always feasible unless the outcome is [`QpOutcome::Failed`].
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        h: &[[f64; N]; N],
        w: &[[f64; N]; N],
        z_u: &[f64; N],
        lb: &[f64; N],
        ub: &[f64; N],
        max_iterations: u32,
        z: &mut [f64; N],
    ) -> QpStatus {
        let failed = QpStatus {
            outcome: QpOutcome::Failed,
            iterations: 0,
        };
        if z_u.iter().any(|v| !v.is_finite())
            || lb
                .iter()
                .zip(ub)
                .any(|(l, u)| l.is_nan() || u.is_nan() || l > u)
        {
            return failed;
        }
        let mut clamped = false;
        for ((((zi, &zu), &l), &u), st) in
            z.iter_mut().zip(z_u).zip(lb).zip(ub).zip(&mut self.state)
        {
            if zu < l {
                *zi = l;
                *st = Bound::Lower;
                clamped = true;
            } else if zu > u {
                *zi = u;
                *st = Bound::Upper;
                clamped = true;
            } else {
                *zi = zu;
                *st = Bound::Free;
            }
        }
        if !clamped {
            return QpStatus {
                outcome: QpOutcome::Unconstrained,
                iterations: 0,
            };
        }
        let mut it = 0;
        while it < max_iterations {
            it += 1;
            let b = match self.candidate(h, w, z_u, lb, ub) {
                Some(b) => b,
                None => {
                    return QpStatus {
                        outcome: QpOutcome::Failed,
                        iterations: it,
                    }
                }
            };
            // step towards the candidate, limited by the first bound crossed
            let mut alpha = 1.0f64;
            let mut blocking: Option<(usize, Bound)> = None;
            for (i, ((((&c, &zi), &l), &u), &st)) in self
                .cand
                .iter()
                .zip(z.iter())
                .zip(lb)
                .zip(ub)
                .zip(&self.state)
                .enumerate()
            {
                if st != Bound::Free {
                    continue;
                }
                let d = c - zi;
                if d < 0.0 && c < l {
                    let a = (l - zi) / d;
                    if a < alpha {
                        alpha = a.max(0.0);
                        blocking = Some((i, Bound::Lower));
                    }
                } else if d > 0.0 && c > u {
                    let a = (u - zi) / d;
                    if a < alpha {
                        alpha = a.max(0.0);
                        blocking = Some((i, Bound::Upper));
                    }
                }
            }
            for ((((zi, &c), &l), &u), &st) in z
                .iter_mut()
                .zip(&self.cand)
                .zip(lb)
                .zip(ub)
                .zip(&self.state)
            {
                if st == Bound::Free {
                    *zi = (*zi + alpha * (c - *zi)).clamp(l, u);
                }
            }
            if let Some((i, bound)) = blocking {
                if let (Some(zi), Some(st)) = (z.get_mut(i), self.state.get_mut(i)) {
                    *zi = if bound == Bound::Lower {
                        get(lb, i)
                    } else {
                        get(ub, i)
                    };
                    *st = bound;
                }
                continue;
            }
            // at the working set's minimiser: release the worst multiplier
            let mut release: Option<usize> = None;
            let (mut worst, mut scale) = (0.0f64, 0.0f64);
            for (&i, &mu) in self.fixed.iter().zip(&self.mu).take(b) {
                scale = scale.max(mu.abs());
                let violation = match self.state.get(i) {
                    Some(Bound::Lower) => mu,
                    Some(Bound::Upper) => -mu,
                    _ => continue,
                };
                if violation > worst {
                    worst = violation;
                    release = Some(i);
                }
            }
            match release {
                // multipliers this small against the others are rounding noise
                Some(i) if worst > 1e-14 * (1.0 + scale) => {
                    if let Some(st) = self.state.get_mut(i) {
                        *st = Bound::Free;
                    }
                }
                _ => {
                    return QpStatus {
                        outcome: QpOutcome::Optimal,
                        iterations: it,
                    }
                }
            }
        }
        QpStatus {
            outcome: QpOutcome::IterationLimit,
            iterations: it,
        }
    }

    /// The minimiser with the working set fixed, into `cand`, and its
    /// multipliers into `mu` (indexed like `fixed`); returns the size of
    /// the working set, or `None` if the factorised block is not positive
    /// definite or a number is not finite.
    fn candidate(
        &mut self,
        h: &[[f64; N]; N],
        w: &[[f64; N]; N],
        z_u: &[f64; N],
        lb: &[f64; N],
        ub: &[f64; N],
    ) -> Option<usize> {
        let (mut b, mut k) = (0, 0);
        for (i, st) in self.state.iter().enumerate() {
            let slot = if *st == Bound::Free {
                k += 1;
                self.free.get_mut(k - 1)
            } else {
                b += 1;
                self.fixed.get_mut(b - 1)
            };
            if let Some(slot) = slot {
                *slot = i;
            }
        }
        // every variable at its bound (fixed) or at z_u (free, for now)
        for ((c, (&zu, (&l, &u))), st) in self
            .cand
            .iter_mut()
            .zip(z_u.iter().zip(lb.iter().zip(ub)))
            .zip(&self.state)
        {
            *c = match st {
                Bound::Lower => l,
                Bound::Upper => u,
                Bound::Free => zu,
            };
        }
        let ok = if b <= k {
            self.w_route(w, z_u, b)
        } else {
            self.h_route(h, z_u, b, k)
        };
        if !ok
            || self
                .cand
                .iter()
                .chain(self.mu.iter().take(b))
                .any(|v| !v.is_finite())
        {
            return None;
        }
        Some(b)
    }

    /// `W_BB mu = z_u[B] - v_B`, then `cand_F = z_u[F] - W_FB mu`.
    fn w_route(&mut self, w: &[[f64; N]; N], z_u: &[f64; N], b: usize) -> bool {
        for (r, &ir) in self.fixed.iter().enumerate().take(b) {
            let (Some(dst), Some(src)) = (self.ldl.get_mut(r), w.get(ir)) else {
                return false;
            };
            for (x, &ic) in dst.iter_mut().zip(self.fixed.iter().take(b)) {
                *x = src.get(ic).copied().unwrap_or(f64::NAN);
            }
            if let Some(m) = self.mu.get_mut(r) {
                *m = get(z_u, ir) - get(&self.cand, ir);
            }
        }
        if !ldl_solve(&mut self.ldl, &mut self.diag, &mut self.mu, b) {
            return false;
        }
        for &i in self.free.iter().take(N - b) {
            let Some(row) = w.get(i) else { return false };
            let mut s = get(z_u, i);
            for (&j, &m) in self.fixed.iter().zip(&self.mu).take(b) {
                s -= row.get(j).copied().unwrap_or(f64::NAN) * m;
            }
            if let Some(c) = self.cand.get_mut(i) {
                *c = s;
            }
        }
        true
    }

    /// The free-block system in the step from `z_u`, `delta = z - z_u`
    /// (so that `q = -H z_u` is never formed): `H_FF delta_F = -H_FB
    /// delta_B` with `delta_B = v_B - z_u[B]`, then the multipliers
    /// `mu = -(H z + q)_B = -(H delta)_B`.
    fn h_route(&mut self, h: &[[f64; N]; N], z_u: &[f64; N], b: usize, k: usize) -> bool {
        // delta on the fixed variables, into mu's slots for now
        let mut delta = [0.0f64; N];
        for &j in self.fixed.iter().take(b) {
            if let Some(x) = delta.get_mut(j) {
                *x = get(&self.cand, j) - get(z_u, j);
            }
        }
        let mut rhs = [0.0f64; N];
        for ((r, &i), slot) in self.free.iter().enumerate().take(k).zip(rhs.iter_mut()) {
            let Some(row) = h.get(i) else { return false };
            let mut s = 0.0;
            for &j in self.fixed.iter().take(b) {
                s -= row.get(j).copied().unwrap_or(f64::NAN) * get(&delta, j);
            }
            *slot = s;
            let Some(dst) = self.ldl.get_mut(r) else {
                return false;
            };
            for (x, &jc) in dst.iter_mut().zip(self.free.iter().take(k)) {
                *x = row.get(jc).copied().unwrap_or(f64::NAN);
            }
        }
        if !ldl_solve(&mut self.ldl, &mut self.diag, &mut rhs, k) {
            return false;
        }
        for (&i, &v) in self.free.iter().zip(&rhs).take(k) {
            if let (Some(c), Some(dl)) = (self.cand.get_mut(i), delta.get_mut(i)) {
                *c = get(z_u, i) + v;
                *dl = v;
            }
        }
        for (m, &i) in self.mu.iter_mut().zip(self.fixed.iter()).take(b) {
            let Some(row) = h.get(i) else { return false };
            let mut g = 0.0;
            for (a, x) in row.iter().zip(&delta) {
                g += a * x;
            }
            *m = -g;
        }
        true
    }
}

/// Factorises the leading `m x m` block of `a` (symmetric) as `L D L'` in
/// place (`L` below the diagonal; `D` into `diag`) and solves `a x = rhs`
/// into `rhs`; `false` if the block is not positive definite.
fn ldl_solve<const N: usize>(
    a: &mut [[f64; N]; N],
    diag: &mut [f64; N],
    rhs: &mut [f64; N],
    m: usize,
) -> bool {
    // scaled[p] = L_rp D_p of the row being factorised
    let mut scaled = [0.0f64; N];
    for r in 0..m {
        let (done, rest) = a.split_at_mut(r);
        let Some(row) = rest.first_mut() else {
            return false;
        };
        for (c, prev) in done.iter().enumerate() {
            // L_rc = (a_rc - sum_{p<c} L_rp D_p L_cp) / D_c
            let mut s = row.get(c).copied().unwrap_or(f64::NAN);
            for (&w, &lcp) in scaled.iter().zip(prev.iter()).take(c) {
                s -= w * lcp;
            }
            let dc = diag.get(c).copied().unwrap_or(f64::NAN);
            let l = s / dc;
            if let (Some(x), Some(w)) = (row.get_mut(c), scaled.get_mut(c)) {
                *x = l;
                *w = l * dc;
            }
        }
        // D_r = a_rr - sum_p L_rp^2 D_p
        let mut d = row.get(r).copied().unwrap_or(f64::NAN);
        for (&l, &w) in row.iter().zip(scaled.iter()).take(r) {
            d -= l * w;
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        if let Some(x) = diag.get_mut(r) {
            *x = d;
        }
    }
    // L y = rhs
    for r in 0..m {
        let Some(row) = a.get(r) else { return false };
        let (head, tail) = rhs.split_at_mut(r);
        let Some(x) = tail.first_mut() else {
            return false;
        };
        for (l, y) in row.iter().zip(head.iter()) {
            *x -= l * y;
        }
    }
    // D z = y
    for (x, d) in rhs.iter_mut().zip(diag.iter()).take(m) {
        *x /= d;
    }
    // L' x = z, by columns: x_r is final, then removed from the rows above
    for r in (0..m).rev() {
        let Some(row) = a.get(r) else { return false };
        let xr = get(rhs, r);
        for (x, l) in rhs.iter_mut().zip(row.iter()).take(r) {
            *x -= l * xr;
        }
    }
    true
}
