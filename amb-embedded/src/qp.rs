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
//! factorises the `b x b` block `W_BB` (`LDL'`, `b^3/6` flops, no square
//! root) instead of the free block of `H` (`(NZ - b)^3 / 6`): with few
//! bounds active, as in an MPC whose input saturates for part of the
//! horizon, that is far cheaper. The iterate stays feasible; an iteration
//! steps towards the minimiser and stops at the first bound it would cross
//! (which joins `B`), or, at the minimiser, releases the bound whose
//! multiplier has the wrong sign. With `H` positive definite the method
//! ends at the exact optimum; the iteration cap bounds the run time.

use crate::linalg::{at, get};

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
        }
    }

    /// Solves for `z` from the unconstrained minimiser `z_u = -W q`, with
    /// `W = H^-1` (symmetric positive definite), bounds `lb <= ub` and at
    /// most `max_iterations` iterations. `z` is always feasible unless the
    /// outcome is [`QpOutcome::Failed`].
    pub fn solve(
        &mut self,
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
            let b = match self.candidate(w, z_u, lb, ub) {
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
    /// the working set, or `None` if `W_BB` is not positive definite.
    fn candidate(
        &mut self,
        w: &[[f64; N]; N],
        z_u: &[f64; N],
        lb: &[f64; N],
        ub: &[f64; N],
    ) -> Option<usize> {
        let mut b = 0;
        for (i, st) in self.state.iter().enumerate() {
            if *st != Bound::Free {
                if let Some(slot) = self.fixed.get_mut(b) {
                    *slot = i;
                    b += 1;
                }
            }
        }
        // rhs_k = z_u[i_k] - v[i_k], solved in place in mu
        for k in 0..b {
            let i = self.fixed.get(k).copied().unwrap_or(usize::MAX);
            let v = match self.state.get(i) {
                Some(Bound::Lower) => get(lb, i),
                _ => get(ub, i),
            };
            if let Some(m) = self.mu.get_mut(k) {
                *m = get(z_u, i) - v;
            }
        }
        // LDL' of W_BB, row by row
        for r in 0..b {
            let ir = self.fixed.get(r).copied().unwrap_or(usize::MAX);
            for c in 0..=r {
                let ic = self.fixed.get(c).copied().unwrap_or(usize::MAX);
                let mut s = at(w, ir, ic);
                for p in 0..c {
                    s -= at(&self.ldl, r, p) * at(&self.ldl, c, p) * at(&self.ldl, p, p);
                }
                let value = if c == r {
                    if !(s > 0.0 && s.is_finite()) {
                        return None;
                    }
                    s
                } else {
                    s / at(&self.ldl, c, c)
                };
                if let Some(x) = self.ldl.get_mut(r).and_then(|row| row.get_mut(c)) {
                    *x = value;
                }
            }
        }
        // forward (L), diagonal (D), backward (L') substitution
        for r in 0..b {
            let mut s = get(&self.mu, r);
            for p in 0..r {
                s -= at(&self.ldl, r, p) * get(&self.mu, p);
            }
            if let Some(m) = self.mu.get_mut(r) {
                *m = s;
            }
        }
        for r in 0..b {
            let d = at(&self.ldl, r, r);
            if let Some(m) = self.mu.get_mut(r) {
                *m /= d;
            }
        }
        for r in (0..b).rev() {
            let mut s = get(&self.mu, r);
            for p in r + 1..b {
                s -= at(&self.ldl, p, r) * get(&self.mu, p);
            }
            if let Some(m) = self.mu.get_mut(r) {
                *m = s;
            }
        }
        // cand = z_u - W[:, B] mu, with the fixed variables exactly at their bounds
        for (i, ((c, &zu), row)) in self.cand.iter_mut().zip(z_u).zip(w).enumerate() {
            let mut s = zu;
            for (&j, &m) in self.fixed.iter().zip(&self.mu).take(b) {
                s -= row.get(j).copied().unwrap_or(f64::NAN) * m;
            }
            *c = match self.state.get(i) {
                Some(Bound::Lower) => get(lb, i),
                Some(Bound::Upper) => get(ub, i),
                _ => s,
            };
        }
        if self
            .cand
            .iter()
            .chain(self.mu.iter().take(b))
            .any(|v| !v.is_finite())
        {
            return None;
        }
        Some(b)
    }
}
