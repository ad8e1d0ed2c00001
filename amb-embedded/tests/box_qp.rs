//! The box QP against the optimality conditions and against brute force:
//! over seeded random problems (positive definite `H`, bounds that cut the
//! unconstrained minimiser in every pattern, from nothing clamped to every
//! variable clamped), the solution satisfies the KKT conditions of
//! `min 1/2 z'Hz + q'z, lb <= z <= ub`, and for 6 variables its objective
//! equals the best of all 3^6 working sets, each solved on its own by
//! Gaussian elimination.

// tests may panic: the run-time lints of the crate do not apply here
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic,
    clippy::needless_range_loop
)]

use amb_embedded::{BoundState, BoxQp, QpOutcome, QpStatus};

/// A small seeded generator (xorshift64*), uniform in [-1, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let v = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        v as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// `A'A + eps I` for a random `A`, and its inverse (Gauss-Jordan).
fn spd<const N: usize>(rng: &mut Rng, eps: f64) -> ([[f64; N]; N], [[f64; N]; N]) {
    let mut a = [[0.0; N]; N];
    for row in &mut a {
        for v in row.iter_mut() {
            *v = rng.next();
        }
    }
    let mut h = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            h[i][j] =
                (0..N).map(|k| a[k][i] * a[k][j]).sum::<f64>() + if i == j { eps } else { 0.0 };
        }
    }
    (h, inverse(&h))
}

fn inverse<const N: usize>(m: &[[f64; N]; N]) -> [[f64; N]; N] {
    let mut a = *m;
    let mut inv = [[0.0; N]; N];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for c in 0..N {
        let p = (c..N)
            .max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))
            .unwrap();
        a.swap(c, p);
        inv.swap(c, p);
        let d = a[c][c];
        for j in 0..N {
            a[c][j] /= d;
            inv[c][j] /= d;
        }
        for r in 0..N {
            if r != c {
                let f = a[r][c];
                for j in 0..N {
                    a[r][j] -= f * a[c][j];
                    inv[r][j] -= f * inv[c][j];
                }
            }
        }
    }
    inv
}

fn objective<const N: usize>(h: &[[f64; N]; N], q: &[f64; N], z: &[f64; N]) -> f64 {
    let mut f = 0.0;
    for i in 0..N {
        f += q[i] * z[i] + 0.5 * z[i] * (0..N).map(|j| h[i][j] * z[j]).sum::<f64>();
    }
    f
}

/// The largest violation of the KKT conditions, relative to the scale of
/// the gradient: feasibility, zero gradient on the free variables, and the
/// right sign at each bound.
fn kkt_violation<const N: usize>(
    h: &[[f64; N]; N],
    q: &[f64; N],
    lb: &[f64; N],
    ub: &[f64; N],
    z: &[f64; N],
) -> f64 {
    let g: Vec<f64> = (0..N)
        .map(|i| q[i] + (0..N).map(|j| h[i][j] * z[j]).sum::<f64>())
        .collect();
    let scale = 1.0 + q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    for i in 0..N {
        worst = worst.max(lb[i] - z[i]).max(z[i] - ub[i]);
        let v = if z[i] <= lb[i] {
            (-g[i]).max(0.0)
        } else if z[i] >= ub[i] {
            g[i].max(0.0)
        } else {
            g[i].abs()
        };
        worst = worst.max(v / scale);
    }
    worst
}

/// `(H, W = H^-1, z_u, lb, ub)`.
type Problem<const N: usize> = ([[f64; N]; N], [[f64; N]; N], [f64; N], [f64; N], [f64; N]);

/// A problem whose unconstrained minimiser `z_u` the bounds cut with
/// probability `cut` per variable.
fn problem<const N: usize>(rng: &mut Rng, cut: f64) -> Problem<N> {
    let (h, w) = spd::<N>(rng, 0.05);
    let mut z_u = [0.0; N];
    let (mut lb, mut ub) = ([0.0; N], [0.0; N]);
    for i in 0..N {
        z_u[i] = 3.0 * rng.next();
        let width = 0.2 + rng.next().abs();
        let centre = if (rng.next() + 1.0) / 2.0 < cut {
            // the box misses z_u on one side
            z_u[i] + (1.0 + rng.next().abs()) * width * rng.next().signum()
        } else {
            z_u[i] + 0.5 * width * rng.next()
        };
        lb[i] = centre - width;
        ub[i] = centre + width;
    }
    (h, w, z_u, lb, ub)
}

fn q_of<const N: usize>(h: &[[f64; N]; N], z_u: &[f64; N]) -> [f64; N] {
    let mut q = [0.0; N];
    for i in 0..N {
        q[i] = -(0..N).map(|j| h[i][j] * z_u[j]).sum::<f64>();
    }
    q
}

/// The optimum by enumeration: every assignment of free / lower / upper,
/// the free block solved by Gaussian elimination, the best feasible one.
fn brute_force<const N: usize>(
    h: &[[f64; N]; N],
    q: &[f64; N],
    lb: &[f64; N],
    ub: &[f64; N],
) -> f64 {
    let mut best = f64::INFINITY;
    for code in 0..3usize.pow(N as u32) {
        let mut z = [0.0; N];
        let mut free = vec![];
        let mut c = code;
        for i in 0..N {
            match c % 3 {
                0 => free.push(i),
                1 => z[i] = lb[i],
                _ => z[i] = ub[i],
            }
            c /= 3;
        }
        // H_FF z_F = -(q_F + H_FB z_B)
        let k = free.len();
        let mut a = vec![vec![0.0; k + 1]; k];
        for (r, &i) in free.iter().enumerate() {
            for (s, &j) in free.iter().enumerate() {
                a[r][s] = h[i][j];
            }
            a[r][k] = -q[i]
                - (0..N)
                    .filter(|j| !free.contains(j))
                    .map(|j| h[i][j] * z[j])
                    .sum::<f64>();
        }
        for col in 0..k {
            let p = (col..k)
                .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
                .unwrap();
            a.swap(col, p);
            for r in 0..k {
                if r != col {
                    let f = a[r][col] / a[col][col];
                    for s in col..=k {
                        a[r][s] -= f * a[col][s];
                    }
                }
            }
        }
        for (r, &i) in free.iter().enumerate() {
            z[i] = a[r][k] / a[r][r];
        }
        if (0..N).all(|i| z[i] >= lb[i] - 1e-12 && z[i] <= ub[i] + 1e-12) {
            best = best.min(objective(h, q, &z));
        }
    }
    best
}

/// Solves with `qp` and checks that the solve ended optimal (or
/// unconstrained) at a point satisfying the KKT conditions.
fn solve_checked<const N: usize>(
    qp: &mut BoxQp<N>,
    (h, w, z_u, lb, ub): &Problem<N>,
    cap: u32,
    case: usize,
) -> ([f64; N], QpStatus) {
    let mut z = [0.0; N];
    let st = qp.solve(h, w, z_u, lb, ub, cap, &mut z);
    assert!(
        matches!(st.outcome, QpOutcome::Optimal | QpOutcome::Unconstrained),
        "case {case}: {st:?}"
    );
    let v = kkt_violation(h, &q_of(h, z_u), lb, ub, &z);
    assert!(v < 1e-9, "case {case}: KKT violated by {v:e}");
    (z, st)
}

#[test]
fn six_variables_match_brute_force_and_kkt() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut qp = BoxQp::<6>::new();
    let mut most = 0;
    for case in 0..3000 {
        let cut = [0.0, 0.3, 0.7, 1.0][case % 4];
        let p = problem::<6>(&mut rng, cut);
        let (z, st) = solve_checked(&mut qp, &p, 50, case);
        let (h, _, z_u, lb, ub) = p;
        let q = q_of(&h, &z_u);
        most = most.max(st.iterations);
        let (f, best) = (objective(&h, &q, &z), brute_force(&h, &q, &lb, &ub));
        assert!(
            (f - best).abs() <= 1e-9 * (1.0 + best.abs()),
            "case {case}: objective {f} against the enumerated optimum {best}"
        );
        // the working set it reports is where z sits
        for (i, s) in qp.active_set().iter().enumerate() {
            match s {
                BoundState::Lower => assert_eq!(z[i], lb[i]),
                BoundState::Upper => assert_eq!(z[i], ub[i]),
                BoundState::Free => {}
            }
        }
    }
    // the cases reach beyond one iteration (releases and blocking steps)
    assert!(most >= 3, "at most {most} iterations");
}

#[test]
fn twelve_variables_satisfy_kkt_in_every_pattern() {
    let mut rng = Rng(12345);
    let mut qp = BoxQp::<12>::new();
    for case in 0..4000 {
        let cut = [0.0, 0.2, 0.5, 0.8, 1.0][case % 5];
        let _ = solve_checked(&mut qp, &problem::<12>(&mut rng, cut), 100, case);
    }
}

#[test]
fn every_variable_clamped_on_both_sides() {
    // z_u far outside the box on alternating sides: every variable starts
    // clamped (the solver's first iteration has no free block)
    let mut rng = Rng(777);
    let mut qp = BoxQp::<12>::new();
    for case in 0..500 {
        let (h, w, _, lb, ub) = problem::<12>(&mut rng, 0.0);
        let mut z_u = [0.0; 12];
        for i in 0..12 {
            z_u[i] = if rng.next() > 0.0 {
                ub[i] + 5.0
            } else {
                lb[i] - 5.0
            };
        }
        let (_, st) = solve_checked(&mut qp, &(h, w, z_u, lb, ub), 100, case);
        assert_eq!(st.outcome, QpOutcome::Optimal);
    }
}

#[test]
fn bad_data_fails_without_panicking() {
    let mut rng = Rng(5);
    let (h, w, z_u, lb, ub) = problem::<12>(&mut rng, 0.5);
    let mut qp = BoxQp::<12>::new();
    let mut z = [0.0; 12];
    let mut nan = z_u;
    nan[3] = f64::NAN;
    assert_eq!(
        qp.solve(&h, &w, &nan, &lb, &ub, 100, &mut z).outcome,
        QpOutcome::Failed
    );
    let mut crossed = lb;
    crossed[0] = ub[0] + 1.0;
    assert_eq!(
        qp.solve(&h, &w, &z_u, &crossed, &ub, 100, &mut z).outcome,
        QpOutcome::Failed
    );
    let mut inf = lb;
    inf[5] = f64::NAN;
    assert_eq!(
        qp.solve(&h, &w, &z_u, &inf, &ub, 100, &mut z).outcome,
        QpOutcome::Failed
    );
    // a block that is not positive definite is refused: variable 0 is
    // free and its diagonal negative
    let mut qp4 = BoxQp::<4>::new();
    let mut bad = [[0.0; 4]; 4];
    for (i, row) in bad.iter_mut().enumerate() {
        row[i] = if i == 0 { -1.0 } else { 1.0 };
    }
    let mut z4 = [0.0; 4];
    let st = qp4.solve(
        &bad,
        &bad,
        &[0.0, 5.0, 5.0, 5.0],
        &[-1.0; 4],
        &[1.0; 4],
        10,
        &mut z4,
    );
    assert_eq!(st.outcome, QpOutcome::Failed);
    // the iteration cap is kept, and the point is feasible
    let (h, w, z_u, lb, ub) = problem::<12>(&mut rng, 1.0);
    for cap in [0, 1] {
        let st = qp.solve(&h, &w, &z_u, &lb, &ub, cap, &mut z);
        assert!(st.iterations <= cap, "{st:?} with a cap of {cap}");
        assert!((0..12).all(|i| z[i] >= lb[i] && z[i] <= ub[i]));
    }
    // every variable clamped, no iteration allowed
    let mut far = z_u;
    for (i, v) in far.iter_mut().enumerate() {
        *v = ub[i] + 10.0;
    }
    let st = qp.solve(&h, &w, &far, &lb, &ub, 0, &mut z);
    assert_eq!((st.outcome, st.iterations), (QpOutcome::IterationLimit, 0));
    assert_eq!(z, ub);
}

#[test]
fn one_variable_is_the_clamped_minimiser() {
    let mut qp = BoxQp::<1>::new();
    let mut z = [0.0];
    let st = qp.solve(&[[2.0]], &[[0.5]], &[3.0], &[-1.0], &[1.0], 10, &mut z);
    assert_eq!((st.outcome, z[0]), (QpOutcome::Optimal, 1.0));
    let st = qp.solve(&[[2.0]], &[[0.5]], &[0.25], &[-1.0], &[1.0], 10, &mut z);
    assert_eq!((st.outcome, z[0]), (QpOutcome::Unconstrained, 0.25));
}

/// A problem cut on a leading run of variables (the fixed set is `0..j`)
/// or everywhere but a trailing run (the free set is `N-k..N`): the
/// working sets the prefix factors of [`BoxQp::prepare`] serve.
fn runs<const N: usize>(rng: &mut Rng, leading: bool) -> Problem<N> {
    let (h, w, mut z_u, lb, ub) = problem::<N>(rng, 0.0);
    let j = ((rng.next() + 1.0) / 2.0 * (N as f64 + 1.0)) as usize;
    let side = rng.next().signum();
    for i in 0..N {
        let cut = if leading { i < j } else { i < N - j.min(N) };
        if cut {
            z_u[i] = if side > 0.0 { ub[i] + 2.0 } else { lb[i] - 2.0 };
        }
    }
    (h, w, z_u, lb, ub)
}

#[test]
fn prepared_factors_give_the_same_optimum() {
    let mut rng = Rng(99);
    let (mut plain, mut prepared) = (BoxQp::<12>::new(), BoxQp::<12>::new());
    for case in 0..3000 {
        let p = match case % 3 {
            0 => runs::<12>(&mut rng, true),
            1 => runs::<12>(&mut rng, false),
            _ => problem::<12>(&mut rng, 0.5),
        };
        let (h, w, z_u, lb, ub) = p;
        assert!(prepared.prepare(&h, &w));
        let mut z1 = [0.0; 12];
        let s1 = plain.solve(&h, &w, &z_u, &lb, &ub, 100, &mut z1);
        let (z2, s2) = solve_checked(&mut prepared, &p, 100, case);
        assert_eq!(s1, s2, "case {case}");
        for (a, b) in z1.iter().zip(&z2) {
            assert!(
                (a - b).abs() <= 1e-9 * (1.0 + a.abs()),
                "case {case}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn factors_of_other_matrices_are_not_used() {
    // prepared for one problem, solving another: still its optimum
    let mut rng = Rng(4242);
    let mut qp = BoxQp::<12>::new();
    let (h0, w0, ..) = problem::<12>(&mut rng, 0.0);
    assert!(qp.prepare(&h0, &w0));
    for case in 0..500 {
        let _ = solve_checked(&mut qp, &runs::<12>(&mut rng, true), 100, case);
    }
    // a matrix that is not positive definite is not prepared
    let mut bad = h0;
    bad[0][0] = -1.0;
    assert!(!qp.prepare(&bad, &w0));
}
