//! Polyhedra `{xi : a_i' xi <= b_i}` of the scaled parameters and the one
//! question asked of them: is the interior non-empty (an LP, clarabel),
//! with a point deep inside as the witness.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DVector;

/// Depth of the Chebyshev ball below which a piece counts as empty (in
/// scaled parameters, where the region is the unit box): a piece thinner
/// than this has no room for a sample (boundaries and ties).
pub const MIN_DEPTH: f64 = 1e-9;

/// One halfspace `a' xi <= b`.
#[derive(Debug, Clone, PartialEq)]
pub struct Halfspace {
    /// Its normal.
    pub a: DVector<f64>,
    /// Its offset.
    pub b: f64,
}

impl Halfspace {
    /// `a' xi < b` by more than `margin` times `|a|`.
    pub fn holds_deep(&self, xi: &DVector<f64>, margin: f64) -> bool {
        self.a.dot(xi) + margin * self.a.norm() < self.b
    }

    /// `a' xi <= b`.
    pub fn holds(&self, xi: &DVector<f64>) -> bool {
        self.a.dot(xi) <= self.b
    }
}

/// LPs solved, for the report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LpCount {
    /// Interior checks answered by a witness, without an LP.
    pub by_witness: u64,
    /// LPs solved.
    pub solved: u64,
}

/// A point deep inside `rows` (the Chebyshev centre of the polyhedron,
/// capped at depth 1), or `None` when its interior is empty (depth below
/// [`MIN_DEPTH`]). `p` parameters.
pub fn interior(rows: &[Halfspace], p: usize, count: &mut LpCount) -> Option<DVector<f64>> {
    count.solved += 1;
    let m = rows.len() + 1;
    // variables [xi (p), t]; rows: a_i' xi + |a_i| t <= b_i, t <= 1
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..=p {
        for (i, h) in rows.iter().enumerate() {
            let v = if j < p { h.a[j] } else { h.a.norm() };
            if v != 0.0 {
                rowval.push(i);
                nzval.push(v);
            }
        }
        if j == p {
            rowval.push(rows.len());
            nzval.push(1.0);
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, p + 1, colptr, rowval, nzval);
    let mut b: Vec<f64> = rows.iter().map(|h| h.b).collect();
    b.push(1.0);
    let mut q = vec![0.0; p + 1];
    q[p] = -1.0;
    let pm = CscMatrix::new(p + 1, p + 1, vec![0; p + 2], Vec::new(), Vec::new());
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-11)
        .tol_gap_rel(1e-11)
        .tol_feas(1e-11)
        .max_iter(200)
        .build()
        .ok()?;
    let cones = [SupportedConeT::NonnegativeConeT(m)];
    let mut solver = DefaultSolver::new(&pm, &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x = &solver.solution.x;
            let depth = x[p];
            (depth > MIN_DEPTH).then(|| DVector::from_iterator(p, x.iter().take(p).copied()))
        }
        _ => None,
    }
}

/// [`interior`] of `parent` and `extra`, answered by `witness` (a point
/// deep inside `parent`) when it is deep inside `extra` too.
pub fn interior_with(
    parent: &[Halfspace],
    extra: &[Halfspace],
    witness: &DVector<f64>,
    p: usize,
    count: &mut LpCount,
) -> Option<DVector<f64>> {
    if extra.iter().all(|h| h.holds_deep(witness, 1e-7)) {
        count.by_witness += 1;
        return Some(witness.clone());
    }
    let mut rows = parent.to_vec();
    rows.extend_from_slice(extra);
    interior(&rows, p, count)
}
