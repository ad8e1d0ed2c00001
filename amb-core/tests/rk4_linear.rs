//! `Rk4` on linear models `f = A x + B u + B_d d` of several sizes, the
//! ones its kernel is specialised for (`nx <= 6`, one input, one
//! disturbance) and others (two inputs, two disturbances, seven states):
//! one step of the classical scheme on a linear model is the degree-4
//! Taylor polynomial `T(hA) = I + hA + (hA)^2/2 + (hA)^3/6 + (hA)^4/24`,
//! `x+ = T(hA) x + h S(hA) (B u + B_d d)` with
//! `S(hA) = I + hA/2 + (hA)^2/6 + (hA)^3/24`, computed here with nalgebra
//! (independently of the kernel); the map and its Jacobians agree with it,
//! and a step allocates nothing.

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::nonlinear::{ContinuousModel, DiscreteModel, Jacobians, RhsJacobian, Rk4};
use amb_core::Dims;
use nalgebra::{DMatrix, DVector};

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

#[derive(Clone)]
struct Linear {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    bd: DMatrix<f64>,
    c: DMatrix<f64>,
    cd: DMatrix<f64>,
}

impl ContinuousModel for Linear {
    fn dims(&self) -> Dims {
        Dims {
            nx: self.a.nrows(),
            nu: self.b.ncols(),
            ny: 1,
            nd: self.bd.ncols(),
        }
    }

    fn rhs(
        &self,
        x: &[f64],
        u: &[f64],
        d: &[f64],
        dx: &mut [f64],
        jac: Option<&mut RhsJacobian<'_>>,
    ) {
        let n = self.a.nrows();
        for (i, v) in dx.iter_mut().enumerate() {
            *v = (0..n).map(|j| self.a[(i, j)] * x[j]).sum::<f64>()
                + (0..u.len()).map(|j| self.b[(i, j)] * u[j]).sum::<f64>()
                + (0..d.len()).map(|j| self.bd[(i, j)] * d[j]).sum::<f64>();
        }
        if let Some(j) = jac {
            for r in 0..n {
                for c in 0..n {
                    j.set_x(r, c, self.a[(r, c)]);
                }
                for c in 0..u.len() {
                    j.set_u(r, c, self.b[(r, c)]);
                }
                for c in 0..d.len() {
                    j.set_d(r, c, self.bd[(r, c)]);
                }
            }
        }
    }

    fn c(&self) -> &DMatrix<f64> {
        &self.c
    }

    fn cd(&self) -> &DMatrix<f64> {
        &self.cd
    }
}

/// A deterministic, well-scaled matrix (entries in [-1, 1]).
fn fill(rows: usize, cols: usize, seed: f64) -> DMatrix<f64> {
    DMatrix::from_fn(rows, cols, |i, j| {
        (seed + 1.7 * i as f64 + 0.61 * j as f64 + 0.13 * (i * j) as f64).sin()
    })
}

#[test]
fn rk4_is_the_taylor_polynomial_on_linear_models_of_every_size() {
    let h = 0.05;
    for (nx, nu, nd) in [
        (1, 1, 1),
        (2, 1, 1),
        (4, 1, 1),
        (6, 1, 1),
        (2, 2, 1),
        (3, 2, 2),
        (7, 1, 1),
    ] {
        let model = Linear {
            a: fill(nx, nx, 0.3) * 2.0,
            b: fill(nx, nu, 1.1),
            bd: fill(nx, nd, 2.3),
            c: DMatrix::zeros(1, nx),
            cd: DMatrix::zeros(1, nd),
        };
        let ha = &model.a * h;
        let id = DMatrix::<f64>::identity(nx, nx);
        let ha2 = &ha * &ha;
        let ha3 = &ha2 * &ha;
        let t = &id + &ha + &ha2 / 2.0 + &ha3 / 6.0 + &ha3 * &ha / 24.0;
        let s = (&id + &ha / 2.0 + &ha2 / 6.0 + &ha3 / 24.0) * h;
        let x = DVector::from_fn(nx, |i, _| 0.4 - 0.3 * i as f64);
        let u = DVector::from_fn(nu, |i, _| 0.7 + 0.2 * i as f64);
        let d = DVector::from_fn(nd, |i, _| -0.5 + 0.9 * i as f64);
        let want = &t * &x + &s * (&model.b * &u + &model.bd * &d);
        let (want_b, want_bd) = (&s * &model.b, &s * &model.bd);

        let dims = model.dims();
        let mut rk = Rk4::new(model, h, 1).unwrap();
        let mut next = DVector::zeros(nx);
        let mut jac = Jacobians::zeros(dims);
        let before = allocations();
        rk.step(&x, &u, &d, &mut next, Some(&mut jac));
        rk.step(&x, &u, &d, &mut next, None);
        assert_eq!(
            allocations(),
            before,
            "({nx}, {nu}, {nd}): a step allocated"
        );
        let close = |got: &DMatrix<f64>, want: &DMatrix<f64>, what: &str| {
            let err = (got - want).amax() / want.amax().max(1.0);
            assert!(err < 1e-13, "({nx}, {nu}, {nd}) {what}: {err:e}");
        };
        close(
            &DMatrix::from_column_slice(nx, 1, next.as_slice()),
            &DMatrix::from_column_slice(nx, 1, want.as_slice()),
            "x+",
        );
        close(&jac.a, &t, "dF/dx");
        close(&jac.b, &want_b, "dF/du");
        close(&jac.bd, &want_bd, "dF/dd");
    }
}
