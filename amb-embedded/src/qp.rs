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
//! square root) of at most `n/2` variables; every product with a whole row
//! of `W` or `H` runs over the row (`W` and `H` are symmetric, so a row is
//! a column), which the compiler vectorises. When every variable is at a
//! bound (the common case of a long saturation), an iteration is one
//! product `H (v - z_u)` and a sign check. The fixed variables' part of
//! the gradient is carried from one working set to the next (one row of
//! `H` added or removed).
//!
//! In an MPC the bounds saturate the first inputs of the horizon: the
//! working set is a leading run of variables, or all but a trailing run.
//! [`BoxQp::prepare`] factorises `W` in index order and `H` in reverse
//! order once; the block of such a working set is then the leading block
//! of one of them, and an iteration needs no gathering or factorising,
//! only the triangular solves.
//!
//! The iterate stays feasible; an iteration steps towards the minimiser
//! and stops at the first bound it would cross (which joins `B`), or, at
//! the minimiser, releases the bound whose multiplier has the wrong sign.
//! With `H` positive definite the method ends at the exact optimum; the
//! iteration cap bounds the run time.

use crate::real::Real;

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpOutcome {
    /// The unconstrained minimiser was feasible.
    Unconstrained,
    /// Optimal with at least one bound active.
    Optimal,
    /// The iteration cap was hit; the returned point is feasible.
    IterationLimit,
    /// Non-finite data, crossed bounds, or a block that is not positive
    /// definite.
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

const FAILED: QpStatus = status(QpOutcome::Failed, 0);

const fn status(outcome: QpOutcome, iterations: u32) -> QpStatus {
    QpStatus {
        outcome,
        iterations,
    }
}

/// The scratch of an `N`-variable box QP (no heap): the working set, its
/// index lists, the factorised block and four vectors.
#[derive(Debug, Clone)]
pub struct BoxQp<const N: usize, T = f64> {
    /// The working set as the side of the bound each variable is fixed
    /// at: `1` lower, `-1` upper, `0` free (a multiplier times it is the
    /// multiplier's wrong-signed part).
    side: [T; N],
    /// Indices of the fixed variables (the first `b`).
    fixed: [usize; N],
    /// Indices of the free variables (the first `N - b`).
    free: [usize; N],
    /// The factorised block (`L` below the diagonal).
    block: [[T; N]; N],
    /// `D` of the block's `L D L'`.
    diag: [T; N],
    /// The block's right-hand side, then its solution.
    sol: [T; N],
    /// The working set's minimiser.
    cand: [T; N],
    /// The bound multipliers at the candidate (zero on the free variables).
    mu: [T; N],
    /// `H[:, B] (v_B - z_u[B])`, the fixed variables' part of the gradient,
    /// kept up to date from one working set to the next when `gfix_valid`.
    gfix: [T; N],
    gfix_valid: bool,
    /// `L D L'` of `W` in index order and of `H` in reverse index order
    /// (row `r` is variable `N - 1 - r`), from [`BoxQp::prepare`]: the
    /// block of a working set that is a leading run of variables (the
    /// first inputs of the horizon at their bounds) or whose free
    /// variables are a trailing run is their leading block, with nothing
    /// to gather or factorise.
    prefix: Option<Prefix<N, T>>,
    /// Whether `prefix` belongs to this solve's `H` and `W`, once
    /// `prefix_checked`.
    prefix_matches: bool,
    prefix_checked: bool,
}

/// See `BoxQp::prefix`.
#[derive(Debug, Clone)]
struct Prefix<const N: usize, T> {
    w_l: [[T; N]; N],
    w_d: [T; N],
    h_l: [[T; N]; N],
    h_d: [T; N],
    /// The diagonals of the `H` and `W` they were made from.
    h_diag: [T; N],
    w_diag: [T; N],
}

impl<const N: usize, T: Real> Default for BoxQp<N, T> {
    fn default() -> Self {
        Self::new()
    }
}

/// The data of one solve: `H`, `W = H^-1`, the unconstrained minimiser
/// and the bounds.
#[derive(Clone, Copy)]
struct Data<'a, const N: usize, T> {
    h: &'a [[T; N]; N],
    w: &'a [[T; N]; N],
    z_u: &'a [T; N],
    lb: &'a [T; N],
    ub: &'a [T; N],
}

/// Entry `i` (`NaN` out of range, which fails the solve's finite checks).
#[inline(always)]
fn at<T: Real, const N: usize>(v: &[T; N], i: usize) -> T {
    v.get(i).copied().unwrap_or(T::NAN)
}

/// `y += a x`.
#[inline(always)]
fn axpy<T: Real, const N: usize>(y: &mut [T; N], a: T, x: &[T; N]) {
    for (yi, &xi) in y.iter_mut().zip(x) {
        *yi += a * xi;
    }
}

#[inline(always)]
fn all_finite<T: Real>(v: &[T]) -> bool {
    // no early exit: the compiler checks the vector in wide steps
    v.iter().fold(true, |ok, x| ok & x.is_finite())
}

/// The value of a variable on `side` of its bounds, or `free` if it is free.
#[inline(always)]
fn at_side<T: Real>(side: T, l: T, u: T, free: T) -> T {
    if side > T::ZERO {
        l
    } else if side < T::ZERO {
        u
    } else {
        free
    }
}

impl<const N: usize, T: Real> BoxQp<N, T> {
    /// Empty scratch.
    pub const fn new() -> Self {
        Self {
            side: [T::ZERO; N],
            fixed: [0; N],
            free: [0; N],
            block: [[T::ZERO; N]; N],
            diag: [T::ZERO; N],
            sol: [T::ZERO; N],
            cand: [T::ZERO; N],
            mu: [T::ZERO; N],
            gfix: [T::ZERO; N],
            gfix_valid: false,
            prefix: None,
            prefix_matches: false,
            prefix_checked: false,
        }
    }

    /// Factorises `W = h^-1` in index order and `h` in reverse order once
    /// (at start-up: `O(N^3)`), for the solves with these `h` and `w` that
    /// follow. A working set whose fixed variables are the first `b`, or
    /// whose free ones are the last `k` (a saturation at the start of the
    /// horizon), then costs a triangular solve instead of gathering and
    /// factorising its block. Returns `false` (and solves keep working
    /// without it) if either is not positive definite or not finite.
    /// [`solve`](Self::solve) uses the factors only for the `h` and `w` they
    /// were made from (it compares the diagonals).
    pub fn prepare(&mut self, h: &[[T; N]; N], w: &[[T; N]; N]) -> bool {
        let mut p = Prefix {
            w_l: *w,
            w_d: [T::ZERO; N],
            h_l: [[T::ZERO; N]; N],
            h_d: [T::ZERO; N],
            h_diag: [T::ZERO; N],
            w_diag: [T::ZERO; N],
        };
        for (r, row) in p.h_l.iter_mut().enumerate() {
            for (c, x) in row.iter_mut().enumerate() {
                // variable N - 1 - r against N - 1 - c
                let src = h.get(N - 1 - r).map(|hr| at(hr, N - 1 - c));
                *x = src.unwrap_or(T::NAN);
            }
        }
        for (i, (hd, wd)) in p.h_diag.iter_mut().zip(&mut p.w_diag).enumerate() {
            *hd = h.get(i).map_or(T::NAN, |r| at(r, i));
            *wd = w.get(i).map_or(T::NAN, |r| at(r, i));
        }
        let ok = ldl_factor(&mut p.w_l, &mut p.w_d, N) && ldl_factor(&mut p.h_l, &mut p.h_d, N);
        self.prefix = ok.then_some(p);
        ok
    }

    /// The working set the last solve ended with (all free after an
    /// unconstrained solve).
    pub fn active_set(&self) -> [BoundState; N] {
        self.side.map(|s| {
            if s > T::ZERO {
                BoundState::Lower
            } else if s < T::ZERO {
                BoundState::Upper
            } else {
                BoundState::Free
            }
        })
    }

    /// Solves for `z` from the unconstrained minimiser `z_u = -W q`, with
    /// the Hessian `h` and `W = H^-1` (both symmetric positive definite),
    /// bounds `lb <= ub` and at most `max_iterations` iterations; `z` is
    /// feasible unless the outcome is [`QpOutcome::Failed`].
    #[allow(clippy::too_many_arguments)]
    #[inline(never)]
    pub fn solve(
        &mut self,
        h: &[[T; N]; N],
        w: &[[T; N]; N],
        z_u: &[T; N],
        lb: &[T; N],
        ub: &[T; N],
        max_iterations: u32,
        z: &mut [T; N],
    ) -> QpStatus {
        // `l <= u` is false for a NaN bound
        let ordered = lb.iter().zip(ub).fold(true, |ok, (l, u)| ok & (l <= u));
        if !(all_finite(z_u) && ordered) {
            return FAILED;
        }
        let mut free = 0usize;
        for ((((zi, s), &zu), &l), &u) in z.iter_mut().zip(&mut self.side).zip(z_u).zip(lb).zip(ub)
        {
            let (below, above) = (zu < l, zu > u);
            *zi = if below {
                l
            } else if above {
                u
            } else {
                zu
            };
            *s = T::from_u32(u32::from(below)) - T::from_u32(u32::from(above));
            free += usize::from(!(below | above));
        }
        if free == N {
            return status(QpOutcome::Unconstrained, 0);
        }
        if N == 1 {
            // a convex parabola on an interval: the clamped minimiser is the
            // optimum (the one iteration the general method would take)
            return status(QpOutcome::Optimal, 1);
        }
        let p = Data { h, w, z_u, lb, ub };
        let mut it = 0;
        self.gfix_valid = false;
        self.prefix_checked = false;
        if free == 0 && max_iterations > 0 {
            // every variable clamped (a long saturation): the first
            // iteration is the `H` route with no free block, in whole
            // vectors and without index lists
            it = 1;
            let mut g = [T::ZERO; N];
            for ((hj, &zj), &zu) in h.iter().zip(z.iter()).zip(z_u) {
                axpy(&mut g, zj - zu, hj);
            }
            for (m, &gi) in self.mu.iter_mut().zip(&g) {
                *m = -gi;
            }
            self.gfix = g;
            self.gfix_valid = true;
            if !all_finite(&self.mu) {
                return status(QpOutcome::Failed, it);
            }
            if !self.release_worst(&p, z) {
                return status(QpOutcome::Optimal, it);
            }
        }
        while it < max_iterations {
            it += 1;
            let Some(k) = self.candidate(&p) else {
                return status(QpOutcome::Failed, it);
            };
            if k > 0 {
                if let Some((i, side)) = self.step(&p, z) {
                    // a bound blocks the step: it joins the working set
                    if let (Some(zi), Some(s)) = (z.get_mut(i), self.side.get_mut(i)) {
                        *zi = at_side(side, at(lb, i), at(ub, i), *zi);
                        *s = side;
                        if let (true, Some(hi)) = (self.gfix_valid, h.get(i)) {
                            axpy(&mut self.gfix, *zi - at(z_u, i), hi);
                        }
                    }
                    continue;
                }
            }
            // at the working set's minimiser
            if !self.release_worst(&p, z) {
                return status(QpOutcome::Optimal, it);
            }
        }
        status(QpOutcome::IterationLimit, it)
    }

    /// Releases the fixed variable whose multiplier has the largest wrong
    /// sign; `false` if there is none (the working set's minimiser is the
    /// optimum).
    #[inline(always)]
    fn release_worst(&mut self, p: &Data<'_, N, T>, z: &[T; N]) -> bool {
        match self.worst_multiplier() {
            Some(i) => {
                self.release(i, p, z);
                true
            }
            None => false,
        }
    }

    /// Frees variable `i` (which stays at its bound for now), and removes
    /// it from the fixed part of the gradient.
    #[inline(always)]
    fn release(&mut self, i: usize, p: &Data<'_, N, T>, z: &[T; N]) {
        let Data { h, z_u, .. } = *p;
        if let Some(s) = self.side.get_mut(i) {
            *s = T::ZERO;
        }
        if let (true, Some(hi)) = (self.gfix_valid, h.get(i)) {
            axpy(&mut self.gfix, at(z_u, i) - at(z, i), hi);
        }
    }

    /// Steps the free variables of `z` towards the candidate, as far as the
    /// first bound crossed; returns that variable and the side of its
    /// bound, or `None` when the whole step was taken (`z` is the
    /// candidate).
    #[inline(always)]
    fn step(&self, p: &Data<'_, N, T>, z: &mut [T; N]) -> Option<(usize, T)> {
        let Data { lb, ub, .. } = *p;
        let mut alpha = T::ONE;
        let mut blocking: Option<(usize, T)> = None;
        for (i, ((((&c, &zi), &l), &u), &s)) in self
            .cand
            .iter()
            .zip(z.iter())
            .zip(lb)
            .zip(ub)
            .zip(&self.side)
            .enumerate()
        {
            if s != T::ZERO {
                continue;
            }
            // a free variable is inside its bounds, so `c - zi` is nonzero
            // where `c` is outside them
            let (a, side) = if c < l {
                ((l - zi) / (c - zi), T::ONE)
            } else if c > u {
                ((u - zi) / (c - zi), -T::ONE)
            } else {
                continue;
            };
            if a < alpha {
                alpha = a.max(T::ZERO);
                blocking = Some((i, side));
            }
        }
        for ((((zi, &c), &l), &u), &s) in
            z.iter_mut().zip(&self.cand).zip(lb).zip(ub).zip(&self.side)
        {
            if s == T::ZERO {
                *zi = if blocking.is_some() {
                    (*zi + alpha * (c - *zi)).max(l).min(u)
                } else {
                    c
                };
            }
        }
        blocking
    }

    /// Whether the prefix factors are this solve's (compared once per
    /// solve, when first wanted).
    #[inline(always)]
    fn prefix_usable(&mut self, p: &Data<'_, N, T>) -> bool {
        let Data { h, w, .. } = *p;
        if !self.prefix_checked {
            self.prefix_checked = true;
            self.prefix_matches = self.prefix.as_ref().is_some_and(|f| {
                let same = |m: &[[T; N]; N], d: &[T; N]| {
                    m.iter()
                        .zip(d)
                        .enumerate()
                        .fold(true, |ok, (i, (row, &x))| ok & (at(row, i) == x))
                };
                same(h, &f.h_diag) && same(w, &f.w_diag)
            });
        }
        self.prefix_matches
    }

    /// The fixed variable whose multiplier has the largest wrong sign, if
    /// one is above rounding.
    #[inline(always)]
    fn worst_multiplier(&self) -> Option<usize> {
        // the largest wrong-signed part and the largest multiplier, in whole
        // vectors (the values are finite: plain comparisons); at the lower
        // bound (side 1), mu > 0 means the objective falls upwards
        let (mut worst, mut scale) = (T::ZERO, T::ZERO);
        for (&m, &s) in self.mu.iter().zip(&self.side) {
            let v = s * m;
            worst = if v > worst { v } else { worst };
            let a = m.abs();
            scale = if a > scale { a } else { scale };
        }
        if worst > T::RELEASE_TOLERANCE * (T::ONE + scale) {
            // the first variable with it
            self.mu
                .iter()
                .zip(&self.side)
                .position(|(&m, &s)| s * m == worst)
        } else {
            None
        }
    }

    /// The minimiser with the working set fixed, into `cand`, and its
    /// multipliers into `mu`; returns the number of free variables, or
    /// `None` if the factorised block is not positive definite or a number
    /// is not finite.
    #[inline(always)]
    fn candidate(&mut self, p: &Data<'_, N, T>) -> Option<usize> {
        let Data { z_u, lb, ub, .. } = *p;
        // every variable at its bound (fixed) or at z_u (free, for now),
        // in one pass of whole vectors
        for ((((c, &s), &zu), &l), &u) in self
            .cand
            .iter_mut()
            .zip(&self.side)
            .zip(z_u)
            .zip(lb)
            .zip(ub)
        {
            *c = at_side(s, l, u, zu);
        }
        // the index lists: each index goes into both and one count moves
        let (mut b, mut k) = (0, 0);
        for (i, &s) in self.side.iter().enumerate() {
            if let Some(slot) = self.fixed.get_mut(b) {
                *slot = i;
            }
            if let Some(slot) = self.free.get_mut(k) {
                *slot = i;
            }
            let is_free = s == T::ZERO;
            b += usize::from(!is_free);
            k += usize::from(is_free);
        }
        let ok = if b <= k {
            self.w_route(p, b)
        } else {
            self.h_route(p, k)
        };
        if !(ok && all_finite(&self.cand) && all_finite(&self.mu)) {
            return None;
        }
        Some(k)
    }

    /// `W_BB mu = z_u[B] - v_B`, then `cand_F = (z_u - W[:, B] mu)_F`.
    #[inline(always)]
    fn w_route(&mut self, p: &Data<'_, N, T>, b: usize) -> bool {
        let Data { w, z_u, .. } = *p;
        for (s, &ir) in self.sol.iter_mut().zip(&self.fixed).take(b) {
            *s = at(z_u, ir) - at(&self.cand, ir);
        }
        // the fixed variables are 0..b (the list is in index order)
        let leading = b > 0 && self.fixed.get(b - 1) == Some(&(b - 1)) && self.prefix_usable(p);
        match &self.prefix {
            Some(f) if leading => ldl_solve(&f.w_l, &f.w_d, &mut self.sol, b),
            _ => {
                for (r, &ir) in self.fixed.iter().enumerate().take(b) {
                    let (Some(src), Some(dst)) = (w.get(ir), self.block.get_mut(r)) else {
                        return false;
                    };
                    for (x, &ic) in dst.iter_mut().zip(&self.fixed).take(b) {
                        *x = at(src, ic);
                    }
                }
                if !ldl_factor(&mut self.block, &mut self.diag, b) {
                    return false;
                }
                ldl_solve(&self.block, &self.diag, &mut self.sol, b);
            }
        }
        // accumulated in a local: it stays in registers
        let mut t = *z_u;
        self.mu = [T::ZERO; N];
        for (&j, &m) in self.fixed.iter().zip(&self.sol).take(b) {
            let (Some(wj), Some(mj)) = (w.get(j), self.mu.get_mut(j)) else {
                return false;
            };
            axpy(&mut t, -m, wj);
            *mj = m;
        }
        for ((c, &t), &s) in self.cand.iter_mut().zip(&t).zip(&self.side) {
            if s == T::ZERO {
                *c = t;
            }
        }
        true
    }

    /// `H_FF delta_F = -(H delta_B)_F` with `delta = z - z_u` and
    /// `delta_B = v_B - z_u[B]`, then `mu = -(H delta)_B`. More than half
    /// the variables are fixed here, so `H delta_B` runs over every row of
    /// `H` (`delta` is zero on the free ones) without an index list.
    #[inline(always)]
    fn h_route(&mut self, p: &Data<'_, N, T>, k: usize) -> bool {
        let Data { h, z_u, .. } = *p;
        if !self.gfix_valid {
            // accumulated in a local: it stays in registers
            let mut g = [T::ZERO; N];
            for ((hj, &c), &zu) in h.iter().zip(&self.cand).zip(z_u) {
                axpy(&mut g, c - zu, hj);
            }
            self.gfix = g;
            self.gfix_valid = true;
        }
        let mut g = self.gfix;
        // the free variables are N-k..N (the list is in index order): with
        // the reverse factors, row r is variable N-1-r
        let trailing = k > 0 && self.free.first() == Some(&(N - k)) && self.prefix_usable(p);
        match &self.prefix {
            Some(f) if trailing => {
                for (s, &i) in self.sol.iter_mut().zip(self.free.iter().take(k).rev()) {
                    *s = -at(&g, i);
                }
                ldl_solve(&f.h_l, &f.h_d, &mut self.sol, k);
                self.sol.get_mut(..k).unwrap_or_default().reverse();
            }
            _ => {
                for (r, &i) in self.free.iter().enumerate().take(k) {
                    let (Some(src), Some(dst), Some(s)) =
                        (h.get(i), self.block.get_mut(r), self.sol.get_mut(r))
                    else {
                        return false;
                    };
                    for (x, &jc) in dst.iter_mut().zip(&self.free).take(k) {
                        *x = at(src, jc);
                    }
                    *s = -at(&g, i);
                }
                if !ldl_factor(&mut self.block, &mut self.diag, k) {
                    return false;
                }
                ldl_solve(&self.block, &self.diag, &mut self.sol, k);
            }
        }
        for (&j, &x) in self.free.iter().zip(&self.sol).take(k) {
            let (Some(hj), Some(c)) = (h.get(j), self.cand.get_mut(j)) else {
                return false;
            };
            *c += x;
            axpy(&mut g, x, hj);
        }
        for ((m, &gi), &s) in self.mu.iter_mut().zip(&g).zip(&self.side) {
            *m = if s == T::ZERO { T::ZERO } else { -gi };
        }
        true
    }
}

/// Factorises the leading `m x m` block of `a` (symmetric; on and below
/// the diagonal read) as `L D L'` in place (`L` below the diagonal, `D`
/// into `diag`); `false` if the block is not positive definite.
#[inline(always)]
fn ldl_factor<T: Real, const N: usize>(a: &mut [[T; N]; N], diag: &mut [T; N], m: usize) -> bool {
    for r in 0..m {
        let Some((done, rest)) = a.split_at_mut_checked(r) else {
            return false;
        };
        let Some(row_r) = rest.first_mut() else {
            return false;
        };
        for (c, prev) in done.iter().enumerate() {
            // L_rc = (a_rc - sum_{p<c} L_rp D_p L_cp) / D_c
            let mut s = at(row_r, c);
            for ((&lrp, &lcp), &dp) in row_r.iter().zip(prev).zip(diag.iter()).take(c) {
                s -= lrp * dp * lcp;
            }
            if let Some(x) = row_r.get_mut(c) {
                *x = s / at(diag, c);
            }
        }
        // D_r = a_rr - sum_p L_rp^2 D_p
        let mut d = at(row_r, r);
        for (&l, &dp) in row_r.iter().zip(diag.iter()).take(r) {
            d -= l * l * dp;
        }
        if !(d > T::ZERO && d.is_finite()) {
            return false;
        }
        if let Some(x) = diag.get_mut(r) {
            *x = d;
        }
    }
    true
}

/// Solves `L D L' x = rhs` into `rhs` with the factors of the leading
/// `m x m` block.
#[inline(always)]
fn ldl_solve<T: Real, const N: usize>(a: &[[T; N]; N], diag: &[T; N], rhs: &mut [T; N], m: usize) {
    // L y = rhs
    for (r, lr) in a.iter().enumerate().take(m) {
        let Some((head, tail)) = rhs.split_at_mut_checked(r) else {
            return;
        };
        let Some(x) = tail.first_mut() else {
            return;
        };
        for (&l, &y) in lr.iter().zip(head.iter()) {
            *x -= l * y;
        }
    }
    // D z = y
    for (x, &d) in rhs.iter_mut().zip(diag.iter()).take(m) {
        *x /= d;
    }
    // L' x = z, by columns: x_r is final, then removed from the rows above
    for (r, lr) in a.iter().enumerate().take(m).rev() {
        let xr = at(rhs, r);
        for (x, &l) in rhs.iter_mut().zip(lr.iter()).take(r) {
            *x -= l * xr;
        }
    }
}
