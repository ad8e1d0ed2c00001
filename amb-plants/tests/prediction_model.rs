//! The rig's nonlinear prediction model (eq 2) and its RK4 discretisation:
//! the Jacobians agree with central finite differences (both coils on, one
//! coil off, off-centre), the linearisation at the centre is eq (3) with
//! the factors of the linearised eq (2), the RK4 map's Jacobians at the
//! centre are the exact zero-order hold of that linear model (the matrix
//! exponential of amb-core, an independent computation) to the scheme's
//! order, and the sensitivities are those of the discrete map itself.

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_core::discretise::zoh;
use amb_core::model::{ContinuousLti, StateSpace};
use amb_core::nonlinear::{ContinuousModel, DiscreteModel, Jacobians, Rk4};
use amb_plants::one_dof::{OneDofParams, OneDofPrediction};
use nalgebra::{DMatrix, DVector};

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

const TS: f64 = 200e-6;

fn points() -> Vec<([f64; 3], f64)> {
    // (x = [q, v, i], u): centred, off-centre with a load current, one coil
    // off (|i| > i0 = 0.5 A), near the stop
    vec![
        ([0.0, 0.0, 0.0], 0.0),
        ([120e-6, -3e-3, 0.2], 0.3),
        ([-250e-6, 1e-2, -0.8], 0.9),
        ([400e-6, 0.0, 0.7], -0.7),
    ]
}

/// Central differences of `f` in every argument, against the analytic
/// Jacobians (relative to the Jacobian's largest entry).
#[test]
fn jacobians_match_finite_differences() {
    let p = OneDofParams::default();
    for lag in [None, Some(1e-4)] {
        let m = OneDofPrediction::new(&p, p.bias_current, lag).unwrap();
        let dims = m.dims();
        for (x0, u0) in points() {
            let x = &x0[..dims.nx];
            let (_, jac) = m.jacobians(x, &[u0], &[1.5]);
            let eval = |x: &[f64], u: f64, d: f64| {
                let mut f = vec![0.0; dims.nx];
                m.rhs(x, &[u], &[d], &mut f, None);
                f
            };
            let mut num = DMatrix::zeros(dims.nx, dims.nx + 2);
            for k in 0..dims.nx {
                let h = if k == 0 { 1e-9 } else { 1e-6 };
                let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
                xp[k] += h;
                xm[k] -= h;
                let (fp, fm) = (eval(&xp, u0, 1.5), eval(&xm, u0, 1.5));
                for r in 0..dims.nx {
                    num[(r, k)] = (fp[r] - fm[r]) / (2.0 * h);
                }
            }
            let (fp, fm) = (eval(x, u0 + 1e-6, 1.5), eval(x, u0 - 1e-6, 1.5));
            let (gp, gm) = (eval(x, u0, 1.5 + 1e-3), eval(x, u0, 1.5 - 1e-3));
            for r in 0..dims.nx {
                num[(r, dims.nx)] = (fp[r] - fm[r]) / 2e-6;
                num[(r, dims.nx + 1)] = (gp[r] - gm[r]) / 2e-3;
            }
            let mut ana = DMatrix::zeros(dims.nx, dims.nx + 2);
            ana.view_mut((0, 0), (dims.nx, dims.nx)).copy_from(&jac.a);
            ana.view_mut((0, dims.nx), (dims.nx, 1)).copy_from(&jac.b);
            ana.view_mut((0, dims.nx + 1), (dims.nx, 1))
                .copy_from(&jac.bd);
            let err = (&ana - &num).amax() / ana.amax();
            assert!(
                err < 1e-6,
                "lag {lag:?} at {x0:?}, {u0}: {err}\n{ana}\n{num}"
            );
        }
    }
}

/// At the centre the Jacobians are eq (3) with `k_i = 4 Gamma cos(alpha)
/// i0 / q0^2`, `k_q = 4 Gamma cos(alpha) i0^2 / q0^3` (13.69 N/A and
/// 11,410 N/m at the paper's 0.5 A; DESIGN.md), at any bias.
#[test]
fn linearisation_at_the_centre_is_eq3() {
    let p = OneDofParams::default();
    for bias in [0.5, 0.15, 0.10] {
        let m = OneDofPrediction::new(&p, bias, None).unwrap();
        let (f, jac) = m.jacobians(&[0.0, 0.0], &[0.0], &[0.0]);
        let (ki, kq) = p.linearised_factors(bias);
        assert!((jac.b[(1, 0)] * p.mass - ki).abs() < 1e-9 * ki);
        assert!((jac.a[(1, 0)] * p.mass - kq).abs() < 1e-9 * kq);
        assert_eq!(f.as_slice(), [0.0, 0.0]);
        if bias == 0.5 {
            assert!((ki - 13.69).abs() < 0.005 && (kq - 11_410.0).abs() < 5.0);
        }
    }
}

/// The RK4 map over 200 us linearised at the centre against the exact
/// zero-order hold of eq (3)'s model (matrix exponential): RK4's local
/// error is O((w Ts)^5) with `w = sqrt(k_q / m)` = 58 rad/s, far below
/// 1e-9 of the entries.
#[test]
fn rk4_at_the_centre_is_the_zoh_of_eq3() {
    let p = OneDofParams::default();
    let (ki, kq) = p.linearised_factors(p.bias_current);
    let m = p.mass;
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, kq / m, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, ki / m]);
    let bd = DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / m]);
    let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let lin = ContinuousLti::new(StateSpace::new(a, b, bd, c, DMatrix::zeros(1, 1)).unwrap());
    let exact = zoh(&lin, TS).unwrap();
    let model = OneDofPrediction::new(&p, p.bias_current, None).unwrap();
    let mut rk = Rk4::new(model, TS, 1).unwrap();
    let z = DVector::zeros;
    let d = rk.linearise(&z(2), &z(1), &z(1)).unwrap();
    let (e, g) = (exact.state_space(), d.state_space());
    for (name, x, y) in [
        ("A", e.a(), g.a()),
        ("B", e.b(), g.b()),
        ("B_d", e.bd(), g.bd()),
    ] {
        let err = (x - y).amax() / x.amax();
        assert!(err < 1e-9, "{name}: {err}");
    }
    assert_eq!(d.ts(), TS);
}

/// The sensitivities are the derivative of the discrete map (checked by
/// central differences of the map itself at off-centre points, one coil
/// off included, with the lag and 4 substeps), and a step allocates
/// nothing.
#[test]
fn rk4_sensitivities_are_the_maps_derivative_and_do_not_allocate() {
    let p = OneDofParams::default();
    for (lag, substeps) in [(None, 1), (Some(1e-4), 4)] {
        let model = OneDofPrediction::new(&p, p.bias_current, lag).unwrap();
        let dims = model.dims();
        let mut rk = Rk4::new(model, TS, substeps).unwrap();
        let mut jac = Jacobians::zeros(dims);
        let mut next = DVector::zeros(dims.nx);
        for (x0, u0) in points() {
            let x = DVector::from_column_slice(&x0[..dims.nx]);
            let (u, d) = (DVector::from_element(1, u0), DVector::from_element(1, -2.0));
            let before = allocations();
            rk.step(&x, &u, &d, &mut next, Some(&mut jac));
            assert_eq!(allocations(), before, "a step allocated");
            let mut map = |x: &DVector<f64>, u: f64, dd: f64| {
                let mut out = DVector::zeros(dims.nx);
                rk.step(
                    x,
                    &DVector::from_element(1, u),
                    &DVector::from_element(1, dd),
                    &mut out,
                    None,
                );
                out
            };
            let mut num = DMatrix::zeros(dims.nx, dims.nx + 2);
            for k in 0..dims.nx {
                let h = [1e-9, 1e-6, 1e-6][k];
                let (mut xp, mut xm) = (x.clone(), x.clone());
                xp[k] += h;
                xm[k] -= h;
                num.set_column(k, &((map(&xp, u0, -2.0) - map(&xm, u0, -2.0)) / (2.0 * h)));
            }
            num.set_column(
                dims.nx,
                &((map(&x, u0 + 1e-6, -2.0) - map(&x, u0 - 1e-6, -2.0)) / 2e-6),
            );
            num.set_column(
                dims.nx + 1,
                &((map(&x, u0, -2.0 + 1e-3) - map(&x, u0, -2.0 - 1e-3)) / 2e-3),
            );
            for k in 0..dims.nx {
                let col = jac.a.column(k);
                let err = (col - num.column(k)).amax() / col.amax().max(1e-12);
                assert!(err < 1e-5, "{lag:?} {x0:?} dx/dx col {k}: {err}");
            }
            for (col, k) in [(jac.b.column(0), dims.nx), (jac.bd.column(0), dims.nx + 1)] {
                let err = (col - num.column(k)).amax() / col.amax();
                assert!(err < 1e-5, "{lag:?} {x0:?} col {k}: {err}");
            }
        }
    }
}

/// Bad parameters are refused by name; a state at (or past) the magnet
/// gives a finite prediction.
#[test]
fn refusals_and_a_state_at_the_magnet() {
    let p = OneDofParams::default();
    let e = OneDofPrediction::new(&p, 0.0, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("bias current"), "{e}");
    let e = OneDofPrediction::new(&p, 0.5, Some(-1.0))
        .unwrap_err()
        .to_string();
    assert!(e.contains("lag"), "{e}");
    let e = Rk4::new(OneDofPrediction::new(&p, 0.5, None).unwrap(), 0.0, 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("period"), "{e}");
    let m = OneDofPrediction::new(&p, 0.5, None).unwrap();
    let mut rk = Rk4::new(m, TS, 1).unwrap();
    let mut next = DVector::zeros(2);
    let mut jac = Jacobians::zeros(rk.dims());
    for q in [p.nominal_gap, -p.nominal_gap, 2.0 * p.nominal_gap] {
        let x = DVector::from_column_slice(&[q, 0.0]);
        rk.step(
            &x,
            &DVector::from_element(1, 5.0),
            &DVector::zeros(1),
            &mut next,
            Some(&mut jac),
        );
        assert!(
            next.iter().chain(jac.a.iter()).all(|v| v.is_finite()),
            "q = {q}"
        );
    }
}
