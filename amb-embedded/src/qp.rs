//! The exact primal active-set method for `min 1/2 z'Hz + q'z` subject to
//! `lb <= z <= ub`, working from the unconstrained minimiser
//! `z_u = -W q` with `W = H^-1` precomputed.
//!
//! With the variables of a working set `B` fixed at their bounds `v_B`,
//! the equality-constrained minimiser is
//!
//! ```text
//! z = z_u - W[:, B] mu,    W_BB mu = z_u[B] - v_B
//! ```
//!
//! and `mu = -(Hz + q)_B` are the bound multipliers. Each iteration
//! solves whichever system is smaller: with `b` bounds active of `n`, the
//! `b x b` block `W_BB` above, or, when more than half the variables sit at
//! a bound (a long saturation), the free block of `H` in the step from
//! `z_u`, `H_FF (z - z_u)_F = -H_FB (v_B - z_u[B])`, with the multipliers
//! from the gradient `H (z - z_u)`. Either is an `LDL'` factorisation (no
//! square root) of at most `n/2` variables. The iterate stays feasible; an
//! iteration steps towards the minimiser and stops at the first bound it
//! would cross (which joins `B`), or, at the minimiser, releases the bound
//! whose multiplier has the wrong sign. With `H` positive definite the
//! method ends at the exact optimum; the iteration cap bounds the run time.
//!
//! The method works on slices ([`solve_slices`], with a [`Workspace`]), for
//! callers with a size known only at run time; [`BoxQp`] runs it on arrays,
//! where it inlines with the size as a constant.

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpOutcome {
    /// The unconstrained minimiser was feasible.
    Unconstrained,
    /// Optimal with at least one bound active.
    Optimal,
    /// The iteration cap was hit; the returned point is feasible.
    IterationLimit,
    /// Non-finite data, crossed bounds, mismatched lengths, or a block that
    /// is not positive definite.
    Failed,
}

/// Outcome and iteration count of a solve.
#[must_use = "a QP solve reports whether its point is optimal"]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct QpStatus {
    /// How the solve ended.
    pub outcome: QpOutcome,
    /// Active-set iterations (0 when unconstrained).
    pub iterations: u32,
}

/// Where a variable is in the working set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BoundState {
    /// Not at a bound.
    #[default]
    Free,
    /// Fixed at its lower bound.
    Lower,
    /// Fixed at its upper bound.
    Upper,
}

/// The scratch of an `n`-variable solve: `state`, `fixed`, `free` of
/// length `n`, `ldl` of `n^2`, and `vectors` of `5 n` (`diag`, `mu`,
/// `cand`, `delta`, `rhs`).
#[derive(Debug)]
pub struct Workspace<'a> {
    /// The working set.
    pub state: &'a mut [BoundState],
    /// Indices of the fixed variables (the first `b`).
    pub fixed: &'a mut [usize],
    /// Indices of the free variables (the first `n - b`).
    pub free: &'a mut [usize],
    /// The factorised block, row-major with stride `n`.
    pub ldl: &'a mut [f64],
    /// Five vectors of length `n`.
    pub vectors: &'a mut [f64],
}

const FAILED: QpStatus = QpStatus {
    outcome: QpOutcome::Failed,
    iterations: 0,
};

/// Solves the box QP of `n` variables: `h` and `w = H^-1` row-major
/// (`n^2` each), the unconstrained minimiser `z_u`, bounds `lb <= ub`, at
/// most `max_iterations` iterations; `z` receives the solution (feasible
/// unless the outcome is [`QpOutcome::Failed`]).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn solve_slices(
    n: usize,
    h: &[f64],
    w: &[f64],
    z_u: &[f64],
    lb: &[f64],
    ub: &[f64],
    max_iterations: u32,
    z: &mut [f64],
    ws: &mut Workspace<'_>,
) -> QpStatus {
    let nn = n.saturating_mul(n);
    if h.len() != nn
        || w.len() != nn
        || ws.ldl.len() < nn
        || ws.vectors.len() < 5 * n
        || [
            z_u.len(),
            lb.len(),
            ub.len(),
            z.len(),
            ws.state.len(),
            ws.fixed.len(),
            ws.free.len(),
        ]
        .iter()
        .any(|&l| l != n)
    {
        return FAILED;
    }
    // no early exit: the compiler checks the vectors in wide steps
    // (`l <= u` is false for a NaN bound)
    let finite = z_u.iter().fold(true, |ok, v| ok & v.is_finite());
    let ordered = lb.iter().zip(ub).fold(true, |ok, (l, u)| ok & (l <= u));
    if !(finite && ordered) {
        return FAILED;
    }
    let mut clamped = false;
    for ((((zi, &zu), &l), &u), st) in z
        .iter_mut()
        .zip(z_u)
        .zip(lb)
        .zip(ub)
        .zip(ws.state.iter_mut())
    {
        if zu < l {
            *zi = l;
            *st = BoundState::Lower;
            clamped = true;
        } else if zu > u {
            *zi = u;
            *st = BoundState::Upper;
            clamped = true;
        } else {
            *zi = zu;
            *st = BoundState::Free;
        }
    }
    if !clamped {
        return QpStatus {
            outcome: QpOutcome::Unconstrained,
            iterations: 0,
        };
    }
    if n == 1 {
        // a convex parabola on an interval: the clamped minimiser is the
        // optimum (the one iteration the general method would take)
        return QpStatus {
            outcome: QpOutcome::Optimal,
            iterations: 1,
        };
    }
    let (diag, rest) = ws.vectors.split_at_mut(n);
    let (mu, rest) = rest.split_at_mut(n);
    let (cand, rest) = rest.split_at_mut(n);
    let (delta, rest) = rest.split_at_mut(n);
    let rhs = rest.get_mut(..n).unwrap_or_default();
    let mut s = Solver {
        n,
        h,
        w,
        z_u,
        lb,
        ub,
        state: ws.state,
        fixed: ws.fixed,
        free: ws.free,
        ldl: ws.ldl,
        diag,
        mu,
        cand,
        delta,
        rhs,
    };
    let mut it = 0;
    while it < max_iterations {
        it += 1;
        let Some(b) = s.candidate() else {
            return QpStatus {
                outcome: QpOutcome::Failed,
                iterations: it,
            };
        };
        // step towards the candidate, limited by the first bound crossed
        let mut alpha = 1.0f64;
        let mut blocking: Option<(usize, BoundState)> = None;
        for (i, ((((&c, &zi), &l), &u), &st)) in s
            .cand
            .iter()
            .zip(z.iter())
            .zip(lb)
            .zip(ub)
            .zip(s.state.iter())
            .enumerate()
        {
            if st != BoundState::Free {
                continue;
            }
            let d = c - zi;
            if d < 0.0 && c < l {
                let a = (l - zi) / d;
                if a < alpha {
                    alpha = a.max(0.0);
                    blocking = Some((i, BoundState::Lower));
                }
            } else if d > 0.0 && c > u {
                let a = (u - zi) / d;
                if a < alpha {
                    alpha = a.max(0.0);
                    blocking = Some((i, BoundState::Upper));
                }
            }
        }
        for ((((zi, &c), &l), &u), &st) in z
            .iter_mut()
            .zip(s.cand.iter())
            .zip(lb)
            .zip(ub)
            .zip(s.state.iter())
        {
            if st == BoundState::Free {
                *zi = (*zi + alpha * (c - *zi)).clamp(l, u);
            }
        }
        if let Some((i, bound)) = blocking {
            if let (Some(zi), Some(st)) = (z.get_mut(i), s.state.get_mut(i)) {
                *zi = if bound == BoundState::Lower {
                    lb.get(i).copied().unwrap_or(*zi)
                } else {
                    ub.get(i).copied().unwrap_or(*zi)
                };
                *st = bound;
            }
            continue;
        }
        // at the working set's minimiser: release the worst multiplier
        let mut release: Option<usize> = None;
        let (mut worst, mut scale) = (0.0f64, 0.0f64);
        for (&i, &m) in s.fixed.iter().zip(s.mu.iter()).take(b) {
            scale = scale.max(m.abs());
            let violation = match s.state.get(i) {
                Some(BoundState::Lower) => m,
                Some(BoundState::Upper) => -m,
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
                if let Some(st) = s.state.get_mut(i) {
                    *st = BoundState::Free;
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

/// The data and scratch of one solve.
struct Solver<'s> {
    n: usize,
    h: &'s [f64],
    w: &'s [f64],
    z_u: &'s [f64],
    lb: &'s [f64],
    ub: &'s [f64],
    state: &'s mut [BoundState],
    fixed: &'s mut [usize],
    free: &'s mut [usize],
    ldl: &'s mut [f64],
    diag: &'s mut [f64],
    mu: &'s mut [f64],
    cand: &'s mut [f64],
    delta: &'s mut [f64],
    rhs: &'s mut [f64],
}

/// Row `i` of an `n`-column row-major matrix (empty out of range).
#[inline]
fn row(m: &[f64], n: usize, i: usize) -> &[f64] {
    m.get(i * n..i * n + n).unwrap_or_default()
}

#[inline]
fn at(v: &[f64], i: usize) -> f64 {
    v.get(i).copied().unwrap_or(f64::NAN)
}

impl Solver<'_> {
    /// The minimiser with the working set fixed, into `cand`, and its
    /// multipliers into `mu` (indexed like `fixed`); returns the size of
    /// the working set, or `None` if the factorised block is not positive
    /// definite or a number is not finite.
    #[inline(always)]
    fn candidate(&mut self) -> Option<usize> {
        let (mut b, mut k) = (0, 0);
        for (i, st) in self.state.iter().enumerate() {
            let slot = if *st == BoundState::Free {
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
            .zip(self.z_u.iter().zip(self.lb.iter().zip(self.ub)))
            .zip(self.state.iter())
        {
            *c = match st {
                BoundState::Lower => l,
                BoundState::Upper => u,
                BoundState::Free => zu,
            };
        }
        let ok = if b <= k {
            self.w_route(b, k)
        } else {
            self.h_route(b, k)
        };
        let finite = |v: &[f64]| v.iter().fold(true, |ok, x| ok & x.is_finite());
        if !(ok && finite(self.cand) && finite(self.mu.get(..b).unwrap_or_default())) {
            return None;
        }
        Some(b)
    }

    /// `W_BB mu = z_u[B] - v_B`, then `cand_F = z_u[F] - W_FB mu`.
    #[inline(always)]
    fn w_route(&mut self, b: usize, k: usize) -> bool {
        let n = self.n;
        for (r, &ir) in self.fixed.iter().enumerate().take(b) {
            let src = row(self.w, n, ir);
            let Some(dst) = self.ldl.get_mut(r * n..r * n + b) else {
                return false;
            };
            for (x, &ic) in dst.iter_mut().zip(self.fixed.iter()) {
                *x = at(src, ic);
            }
            if let Some(m) = self.mu.get_mut(r) {
                *m = at(self.z_u, ir) - at(self.cand, ir);
            }
        }
        if !ldl_solve(self.ldl, n, self.diag, self.mu, b) {
            return false;
        }
        for &i in self.free.iter().take(k) {
            let wr = row(self.w, n, i);
            let mut s = at(self.z_u, i);
            for (&j, &m) in self.fixed.iter().zip(self.mu.iter()).take(b) {
                s -= at(wr, j) * m;
            }
            if let Some(c) = self.cand.get_mut(i) {
                *c = s;
            }
        }
        true
    }

    /// `H_FF delta_F = -H_FB delta_B` with `delta = z - z_u` and
    /// `delta_B = v_B - z_u[B]`, then `mu = -(H delta)_B`.
    #[inline(always)]
    fn h_route(&mut self, b: usize, k: usize) -> bool {
        let n = self.n;
        self.delta.fill(0.0);
        for &j in self.fixed.iter().take(b) {
            if let Some(x) = self.delta.get_mut(j) {
                *x = at(self.cand, j) - at(self.z_u, j);
            }
        }
        for (r, &i) in self.free.iter().enumerate().take(k) {
            let hr = row(self.h, n, i);
            let mut s = 0.0;
            for &j in self.fixed.iter().take(b) {
                s -= at(hr, j) * at(self.delta, j);
            }
            if let Some(x) = self.rhs.get_mut(r) {
                *x = s;
            }
            let Some(dst) = self.ldl.get_mut(r * n..r * n + k) else {
                return false;
            };
            for (x, &jc) in dst.iter_mut().zip(self.free.iter()) {
                *x = at(hr, jc);
            }
        }
        if !ldl_solve(self.ldl, n, self.diag, self.rhs, k) {
            return false;
        }
        for (&i, &v) in self.free.iter().zip(self.rhs.iter()).take(k) {
            if let (Some(c), Some(d)) = (self.cand.get_mut(i), self.delta.get_mut(i)) {
                *c = at(self.z_u, i) + v;
                *d = v;
            }
        }
        for (m, &i) in self.mu.iter_mut().zip(self.fixed.iter()).take(b) {
            let mut g = 0.0;
            for (a, x) in row(self.h, n, i).iter().zip(self.delta.iter()) {
                g += a * x;
            }
            *m = -g;
        }
        true
    }
}

/// Factorises the leading `m x m` block of `a` (row-major, stride `n`,
/// symmetric) as `L D L'` in place (`L` below the diagonal; `D` into
/// `diag`) and solves `a x = rhs` into `rhs`; `false` if the block is not
/// positive definite.
#[inline(always)]
fn ldl_solve(a: &mut [f64], n: usize, diag: &mut [f64], rhs: &mut [f64], m: usize) -> bool {
    for r in 0..m {
        let (done, rest) = a.split_at_mut(r * n);
        let Some(row_r) = rest.get_mut(..n) else {
            return false;
        };
        for c in 0..r {
            // L_rc = (a_rc - sum_{p<c} L_rp D_p L_cp) / D_c
            let prev = row(done, n, c);
            let mut s = at(row_r, c);
            for ((&lrp, &lcp), &dp) in row_r.iter().zip(prev).zip(diag.iter()).take(c) {
                s -= lrp * dp * lcp;
            }
            let l = s / at(diag, c);
            if let Some(x) = row_r.get_mut(c) {
                *x = l;
            }
        }
        // D_r = a_rr - sum_p L_rp^2 D_p
        let mut d = at(row_r, r);
        for (&l, &dp) in row_r.iter().zip(diag.iter()).take(r) {
            d -= l * l * dp;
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
        let lr = row(a, n, r);
        let (head, tail) = rhs.split_at_mut(r);
        let Some(x) = tail.first_mut() else {
            return false;
        };
        for (l, y) in lr.iter().zip(head.iter()) {
            *x -= l * y;
        }
    }
    // D z = y
    for (x, d) in rhs.iter_mut().zip(diag.iter()).take(m) {
        *x /= d;
    }
    // L' x = z, by columns: x_r is final, then removed from the rows above
    for r in (0..m).rev() {
        let lr = row(a, n, r);
        let xr = at(rhs, r);
        for (x, l) in rhs.iter_mut().zip(lr.iter()).take(r) {
            *x -= l * xr;
        }
    }
    true
}

/// The scratch of an `N`-variable box QP (no heap), for fixed-size callers.
#[derive(Debug, Clone)]
pub struct BoxQp<const N: usize> {
    state: [BoundState; N],
    fixed: [usize; N],
    free: [usize; N],
    ldl: [[f64; N]; N],
    vectors: [[f64; N]; 5],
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
            state: [BoundState::Free; N],
            fixed: [0; N],
            free: [0; N],
            ldl: [[0.0; N]; N],
            vectors: [[0.0; N]; 5],
        }
    }

    /// Solves for `z` from the unconstrained minimiser `z_u = -W q`, with
    /// the Hessian `h` and `W = H^-1` (both symmetric positive definite),
    /// bounds `lb <= ub` and at most `max_iterations` iterations (see
    /// [`solve_slices`]).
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
        let mut ws = Workspace {
            state: &mut self.state,
            fixed: &mut self.fixed,
            free: &mut self.free,
            ldl: self.ldl.as_flattened_mut(),
            vectors: self.vectors.as_flattened_mut(),
        };
        solve_slices(
            N,
            h.as_flattened(),
            w.as_flattened(),
            z_u,
            lb,
            ub,
            max_iterations,
            z,
            &mut ws,
        )
    }
}
