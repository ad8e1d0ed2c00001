//! The exploration: every path the primal active-set method of
//! `amb_embedded::BoxQp` can take over a polyhedron of parameters, each
//! step's conditions as halfspaces (see the [module](super) docs for the
//! argument).

use std::time::Instant;

use nalgebra::{DMatrix, DVector};

use super::affine::{Affine, AffineQp};
use super::polytope::{interior, interior_with, Halfspace, LpCount};

/// How a piece's solve ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum PieceOutcome {
    /// The unconstrained minimiser is feasible (0 iterations).
    Unconstrained,
    /// Optimal after the piece's iterations.
    Optimal,
    /// The iteration cap is reached.
    IterationLimit,
}

/// One leaf of the exploration: a polyhedron of scaled parameters on
/// which the method takes one sequence of working sets.
#[derive(Debug, Clone)]
pub struct Piece {
    /// Its halfspaces (scaled parameters: the region is the unit box).
    pub rows: Vec<Halfspace>,
    /// A point deep inside it (scaled).
    pub witness: DVector<f64>,
    /// Iterations of the method on it.
    pub iterations: u32,
    /// How the solve ends.
    pub outcome: PieceOutcome,
    /// The final working set: `1` at the lower bound, `-1` at the upper,
    /// `0` free, per variable.
    pub working_set: Vec<i8>,
    /// No step on its path had two candidate blocking bounds at once: the
    /// piece is exact (else it over-covers, see the module docs).
    pub exact: bool,
}

impl Piece {
    /// Whether scaled parameters `xi` lie in it.
    pub fn contains(&self, xi: &DVector<f64>) -> bool {
        self.rows.iter().all(|h| h.holds(xi))
    }
}

/// The QP in scaled parameters.
pub(crate) struct Scaled<'a> {
    pub qp: &'a AffineQp,
    pub z_u: Affine,
    pub lb: Affine,
    pub ub: Affine,
}

pub(crate) struct Explorer<'a> {
    pub s: Scaled<'a>,
    pub pieces: Vec<Piece>,
    pub lp: LpCount,
    pub nodes: u64,
    pub deadline: Option<Instant>,
    pub timed_out: bool,
}

/// `a' xi <= b` from `value(xi) = (coef, constant)` <= 0.
fn le_zero(coef: DVector<f64>, constant: f64) -> Halfspace {
    Halfspace {
        a: coef,
        b: -constant,
    }
}

impl Explorer<'_> {
    fn p(&self) -> usize {
        self.s.qp.p()
    }

    fn out_of_time(&mut self) -> bool {
        if self.deadline.is_some_and(|d| Instant::now() > d) {
            self.timed_out = true;
        }
        self.timed_out
    }

    /// The bound value each fixed variable sits at, as affine rows.
    fn bound_of(&self, i: usize, side: i8) -> (DVector<f64>, f64) {
        if side > 0 {
            self.s.lb.row(i)
        } else {
            self.s.ub.row(i)
        }
    }

    /// Enumerates the start's clamp patterns (`z = clamp(z_u)`), then
    /// explores each.
    pub fn start(&mut self, rows: Vec<Halfspace>, witness: DVector<f64>) {
        let n = self.s.qp.n();
        self.clamp(rows, witness, vec![0; n], 0);
    }

    fn clamp(&mut self, rows: Vec<Halfspace>, witness: DVector<f64>, side: Vec<i8>, i: usize) {
        if self.out_of_time() {
            return;
        }
        let n = self.s.qp.n();
        if i == n {
            if side.iter().all(|&s| s == 0) {
                self.pieces.push(Piece {
                    rows,
                    witness,
                    iterations: 0,
                    outcome: PieceOutcome::Unconstrained,
                    working_set: side,
                    exact: true,
                });
            } else {
                self.explore(rows, witness, side, 0, true);
            }
            return;
        }
        let (zc, z0) = self.s.z_u.row(i);
        let (lc, l0) = self.s.lb.row(i);
        let (uc, u0) = self.s.ub.row(i);
        let branches = [
            // below: z_u - lb <= 0
            (vec![le_zero(&zc - &lc, z0 - l0)], 1i8),
            // above: ub - z_u <= 0
            (vec![le_zero(&uc - &zc, u0 - z0)], -1i8),
            // inside: lb - z_u <= 0, z_u - ub <= 0
            (
                vec![le_zero(&lc - &zc, l0 - z0), le_zero(&zc - &uc, z0 - u0)],
                0i8,
            ),
        ];
        let p = self.p();
        for (extra, s) in branches {
            if let Some(w) = interior_with(&rows, &extra, &witness, p, &mut self.lp) {
                let mut r = rows.clone();
                r.extend(extra);
                let mut sd = side.clone();
                sd[i] = s;
                self.clamp(r, w, sd, i + 1);
            }
        }
    }

    /// The working set's minimiser `cand` and multipliers `mu` (on the
    /// fixed variables) as affine maps of the scaled parameters.
    fn candidate(&self, side: &[i8]) -> (Affine, Affine) {
        let qp = self.s.qp;
        let (n, p) = (qp.n(), qp.p());
        let fixed: Vec<usize> = (0..n).filter(|&i| side[i] != 0).collect();
        let b = fixed.len();
        // z_u[B] - v_B
        let mut rm = DMatrix::zeros(b, p);
        let mut rc = DVector::zeros(b);
        for (k, &i) in fixed.iter().enumerate() {
            let (zc, z0) = self.s.z_u.row(i);
            let (vc, v0) = self.bound_of(i, side[i]);
            rm.set_row(k, &(zc - vc).transpose());
            rc[k] = z0 - v0;
        }
        let wbb = DMatrix::from_fn(b, b, |r, c| qp.w[(fixed[r], fixed[c])]);
        let (lm, lc) = match wbb.cholesky() {
            Some(ch) => (ch.solve(&rm), ch.solve(&rc)),
            None => (DMatrix::zeros(b, p), DVector::zeros(b)),
        };
        let wcol = DMatrix::from_fn(n, b, |r, c| qp.w[(r, fixed[c])]);
        let cand = Affine {
            m: &self.s.z_u.m - &wcol * &lm,
            c: &self.s.z_u.c - &wcol * &lc,
        };
        // mu_B = W_BB^-1 (z_u[B] - v_B); zero on the free variables
        let mut mm = DMatrix::zeros(n, p);
        let mut mc = DVector::zeros(n);
        for (k, &i) in fixed.iter().enumerate() {
            mm.set_row(i, &lm.row(k));
            mc[i] = lc[k];
        }
        (cand, Affine { m: mm, c: mc })
    }

    /// One iteration of the method from working set `side` after `it`
    /// iterations, on the polyhedron `rows`.
    fn explore(
        &mut self,
        rows: Vec<Halfspace>,
        witness: DVector<f64>,
        side: Vec<i8>,
        it: u32,
        exact: bool,
    ) {
        self.nodes += 1;
        if self.out_of_time() {
            return;
        }
        let qp = self.s.qp;
        if it >= qp.max_iterations {
            self.pieces.push(Piece {
                rows,
                witness,
                iterations: it,
                outcome: PieceOutcome::IterationLimit,
                working_set: side,
                exact,
            });
            return;
        }
        let it = it + 1;
        let n = qp.n();
        let p = self.p();
        let (cand, mu) = self.candidate(&side);
        // the free variables' violations: cand < lb, or cand > ub
        let mut inside = Vec::new();
        let mut violations = Vec::new();
        for i in (0..n).filter(|&i| side[i] == 0) {
            let (cc, c0) = cand.row(i);
            let (lc, l0) = self.s.lb.row(i);
            let (uc, u0) = self.s.ub.row(i);
            inside.push(le_zero(&lc - &cc, l0 - c0));
            inside.push(le_zero(&cc - &uc, c0 - u0));
            violations.push((i, 1i8, le_zero(&cc - &lc, c0 - l0)));
            violations.push((i, -1i8, le_zero(&uc - &cc, u0 - c0)));
        }
        // (a) the candidate is feasible: a full step, then the release test
        if let Some(w) = interior_with(&rows, &inside, &witness, p, &mut self.lp) {
            let mut ra = rows.clone();
            ra.extend(inside);
            self.release(ra, w, &side, &mu, it, exact);
        }
        // (b) a free variable leaves its bounds: it blocks, or another one
        // does first; the blocker is one of them
        let mut feasible = Vec::new();
        for (i, s, h) in violations {
            if let Some(w) =
                interior_with(&rows, std::slice::from_ref(&h), &witness, p, &mut self.lp)
            {
                feasible.push((i, s, h, w));
            }
        }
        let mut ambiguous = false;
        if feasible.len() > 1 {
            'pairs: for a in 0..feasible.len() {
                for b in a + 1..feasible.len() {
                    if feasible[a].0 == feasible[b].0 {
                        continue;
                    }
                    let both = [feasible[a].2.clone(), feasible[b].2.clone()];
                    if interior_with(&rows, &both, &feasible[a].3, p, &mut self.lp).is_some() {
                        ambiguous = true;
                        break 'pairs;
                    }
                }
            }
        }
        for (i, s, h, w) in feasible {
            let mut r = rows.clone();
            r.push(h);
            let mut sd = side.clone();
            sd[i] = s;
            self.explore(r, w, sd, it, exact && !ambiguous);
        }
    }

    /// At the working set's minimiser: the optimum where no multiplier has
    /// the wrong sign, else the release of the worst one (its own
    /// polyhedron: it is the largest).
    fn release(
        &mut self,
        rows: Vec<Halfspace>,
        witness: DVector<f64>,
        side: &[i8],
        mu: &Affine,
        it: u32,
        exact: bool,
    ) {
        let n = self.s.qp.n();
        let p = self.p();
        let fixed: Vec<usize> = (0..n).filter(|&i| side[i] != 0).collect();
        // wrong_j = side_j mu_j
        let wrong: Vec<(DVector<f64>, f64)> = fixed
            .iter()
            .map(|&j| {
                let (c, k) = mu.row(j);
                let s = f64::from(side[j]);
                (c * s, k * s)
            })
            .collect();
        let none: Vec<Halfspace> = wrong.iter().map(|(c, k)| le_zero(c.clone(), *k)).collect();
        if let Some(w) = interior_with(&rows, &none, &witness, p, &mut self.lp) {
            let mut r = rows.clone();
            r.extend(none);
            self.pieces.push(Piece {
                rows: r,
                witness: w,
                iterations: it,
                outcome: PieceOutcome::Optimal,
                working_set: side.to_vec(),
                exact,
            });
        }
        for (a, &j) in fixed.iter().enumerate() {
            // wrong_j >= 0 and wrong_j >= wrong_k for every other k
            let mut extra = vec![le_zero(-wrong[a].0.clone(), -wrong[a].1)];
            for (b, _) in fixed.iter().enumerate() {
                if b != a {
                    extra.push(le_zero(&wrong[b].0 - &wrong[a].0, wrong[b].1 - wrong[a].1));
                }
            }
            if let Some(w) = interior_with(&rows, &extra, &witness, p, &mut self.lp) {
                let mut r = rows.clone();
                r.extend(extra);
                let mut sd = side.to_vec();
                sd[j] = 0;
                self.explore(r, w, sd, it, exact);
            }
        }
    }
}

/// The box `[-1, 1]^p` as halfspaces.
pub(crate) fn unit_box(p: usize) -> Vec<Halfspace> {
    let mut rows = Vec::with_capacity(2 * p);
    for k in 0..p {
        let mut a = DVector::zeros(p);
        a[k] = 1.0;
        rows.push(Halfspace {
            a: a.clone(),
            b: 1.0,
        });
        rows.push(Halfspace { a: -a, b: 1.0 });
    }
    rows
}

/// The interior of `rows` (for the root), counted.
pub(crate) fn root_interior(
    rows: &[Halfspace],
    p: usize,
    lp: &mut LpCount,
) -> Option<DVector<f64>> {
    interior(rows, p, lp)
}
