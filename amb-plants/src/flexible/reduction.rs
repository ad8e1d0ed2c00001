//! Reduced models of the finite-element rotor at its actuator and sensor
//! ports (inputs: forces at the actuator nodes; outputs: displacements at
//! the sensor nodes, and at the actuator nodes where the magnets' negative
//! stiffness acts), both orders `[x_A, x_B, y_A, y_B]`.
//!
//! * **Modal truncation** ([`ModalRotor`]): the free rotor's undamped modes
//!   at rest (mass-normalised, faer's Cholesky and self-adjoint
//!   eigensolver), the two rigid-body modes per plane and the first `k`
//!   bending modes kept. The projected gyroscopic matrix keeps the
//!   coupling at every speed; with `k = 0` this is exactly the 4-DOF
//!   rigid model.
//! * **Balanced truncation** ([`balanced_truncation`] of [`plane_flexible`]): the bending part at
//!   rest (stable: every bending mode has some damping) balanced by the
//!   square-root method. Its Gramians solve `A P + P A^T + B B^T = 0` and
//!   `A^T Q + Q A + C^T C = 0` in the eigenbasis of `A` (diagonal there:
//!   `P~_ij = -(B~ B~^*)_ij / (lambda_i + conj(lambda_j))`); the Hankel
//!   singular values are the square roots of the eigenvalues of `P Q`.
//!   The rigid-body part stays exact.
//!
//! [`frf_error`] compares a reduced model's frequency response at the
//! ports with the full model's.

use amb_core::model::{ContinuousLti, StateSpace};
use amb_core::{CoreError, Result};
use faer::{Mat, Side};
use nalgebra::{Complex, DMatrix};

use super::model::FeRotor;

fn to_faer(m: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

fn from_faer(m: faer::MatRef<'_, f64>) -> DMatrix<f64> {
    DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

fn evd_error(what: &'static str) -> CoreError {
    CoreError::NoConvergence {
        what,
        iterations: 0,
        change: f64::NAN,
    }
}

/// The port matrices of `rotor`: actuator forces in (`4n x 4`), sensor and
/// actuator displacements out (`4 x 4n` each).
pub fn ports(rotor: &FeRotor) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let actuator = rotor.translations(rotor.bearing_nodes);
    (
        actuator.transpose(),
        rotor.translations(rotor.sensor_nodes),
        actuator,
    )
}

/// Mass-normalised undamped modes of one bending plane of the free rotor:
/// natural frequencies \[rad/s\] ascending (two rigid-body modes first)
/// and the modes as columns (`Phi^T M_p Phi = I`).
pub fn plane_modes(rotor: &FeRotor) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let p = 2 * rotor.node_count();
    let mp = to_faer(&rotor.mass.view((0, 0), (p, p)).into_owned());
    let kp = to_faer(&rotor.stiffness.view((0, 0), (p, p)).into_owned());
    let llt = mp.llt(Side::Lower).map_err(|_| CoreError::Singular {
        what: "mass matrix (not positive definite)",
    })?;
    let l = llt.L();
    let mut x = kp.clone();
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut c = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(c.as_mut());
    let sym = Mat::from_fn(p, p, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let evd = sym
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| evd_error("self-adjoint eigendecomposition (one plane)"))?;
    let mut phi = evd.U().to_owned();
    l.transpose().solve_upper_triangular_in_place(phi.as_mut());
    let w = (0..p).map(|i| evd.S()[i].max(0.0).sqrt()).collect();
    Ok((w, from_faer(phi.as_ref())))
}

/// The rotor projected on its rigid-body and first bending modes: per
/// plane `r = 2 + bending` modal coordinates `eta`, both planes
/// `eta = [eta_x; eta_y]`, so that
///
/// ```text
/// eta'' + (C_r + Omega G_r) eta' + K_r eta = B_r f,   y_s = C_s eta,  y_a = B_r^T eta
/// ```
///
/// with `K_r = diag(omega_i^2)`, `C_r = alpha I + beta K_r`,
/// `G_r = Phi^T G Phi`.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalRotor {
    /// Natural frequencies of the kept modes of one plane \[rad/s\].
    pub frequencies: Vec<f64>,
    /// Modal stiffness `K_r` (`2r x 2r`) \[1/s^2\].
    pub stiffness: DMatrix<f64>,
    /// Modal damping `C_r` \[1/s\].
    pub damping: DMatrix<f64>,
    /// Modal gyroscopic matrix per unit speed `G_r` \[-\].
    pub gyroscopic: DMatrix<f64>,
    /// Actuator forces to modal forces `B_r` (`2r x 4`).
    pub input: DMatrix<f64>,
    /// Modal coordinates to sensor displacements `C_s` (`4 x 2r`).
    pub sensor: DMatrix<f64>,
    /// The modes (`4n x 2r`), columns `[plane x; plane y]`.
    pub modes: DMatrix<f64>,
}

impl ModalRotor {
    /// The rigid-body modes and the first `bending` bending modes of each
    /// plane of `rotor`, with its proportional damping `alpha`, `beta`.
    pub fn new(rotor: &FeRotor, bending: usize, alpha: f64, beta: f64) -> Result<Self> {
        let (w, phi_p) = plane_modes(rotor)?;
        let r = 2 + bending;
        if r > w.len() {
            return Err(CoreError::InvalidParameter {
                what: "bending modes kept",
                value: bending as f64,
                rule: "must leave at least the rigid-body modes of the mesh",
            });
        }
        let p = phi_p.nrows();
        let mut modes = DMatrix::zeros(2 * p, 2 * r);
        modes
            .view_mut((0, 0), (p, r))
            .copy_from(&phi_p.columns(0, r));
        modes
            .view_mut((p, r), (p, r))
            .copy_from(&phi_p.columns(0, r));
        let frequencies: Vec<f64> = w[..r].to_vec();
        let w2: Vec<f64> = frequencies
            .iter()
            .chain(&frequencies)
            .map(|w| w * w)
            .collect();
        let stiffness = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(w2));
        let damping = DMatrix::identity(2 * r, 2 * r) * alpha + &stiffness * beta;
        let gyroscopic = modes.transpose() * &rotor.gyroscopic * &modes;
        let (b, s_sensor, _) = ports(rotor);
        Ok(Self {
            input: modes.transpose() * b,
            sensor: s_sensor * &modes,
            frequencies,
            stiffness,
            damping,
            gyroscopic,
            modes,
        })
    }

    /// Number of modal coordinates `2r`.
    pub fn coordinates(&self) -> usize {
        self.stiffness.nrows()
    }

    /// The AMB rotor at speed `omega` \[rad/s\] as a first-order model:
    /// states `[eta; eta']`, inputs the control currents \[A\] through
    /// `F = k_i i + k_q s_a` at each actuator (`k_i` \[N/A\], `k_q` \[N/m\],
    /// the negative stiffness), disturbances the actuator-node forces
    /// \[N\], outputs the sensor displacements \[m\].
    pub fn lti(&self, omega: f64, k_i: f64, k_q: f64) -> Result<ContinuousLti> {
        let m = self.coordinates();
        let k_eff = &self.stiffness - &self.input * self.input.transpose() * k_q;
        let d = &self.damping + &self.gyroscopic * omega;
        let mut a = DMatrix::zeros(2 * m, 2 * m);
        a.view_mut((0, m), (m, m)).fill_with_identity();
        a.view_mut((m, 0), (m, m)).copy_from(&(-k_eff));
        a.view_mut((m, m), (m, m)).copy_from(&(-d));
        let mut bd = DMatrix::zeros(2 * m, 4);
        bd.view_mut((m, 0), (m, 4)).copy_from(&self.input);
        let b = &bd * k_i;
        let mut c = DMatrix::zeros(4, 2 * m);
        c.view_mut((0, 0), (4, m)).copy_from(&self.sensor);
        Ok(ContinuousLti::new(StateSpace::new(
            a,
            b,
            bd,
            c,
            DMatrix::zeros(4, 4),
        )?))
    }
}

impl ModalRotor {
    /// Bending modes kept per plane.
    pub fn bending_modes(&self) -> usize {
        self.frequencies.len() - 2
    }

    /// [`lti`](Self::lti) in bearing coordinates: states
    /// `[s; b; s'; b']` with `s` the actuator-node displacements
    /// `[x_A, x_B, y_A, y_B]` \[m\] (every mode's share) and `b` the
    /// bending modes' amplitudes `[x plane..., y plane...]` \[m\] (each
    /// mode's largest nodal displacement). With no bending mode this is
    /// the rigid rotor's model in bearing coordinates, its outputs at the
    /// sensor planes.
    pub fn bearing_lti(&self, omega: f64, k_i: f64, k_q: f64) -> Result<ContinuousLti> {
        let modal = self.lti(omega, k_i, k_q)?;
        let m = self.coordinates();
        let (r, k) = (self.frequencies.len(), self.bending_modes());
        // P eta = [s; b]: the actuator rows, then the bending coordinates
        let mut p = DMatrix::zeros(m, m);
        p.view_mut((0, 0), (4, m))
            .copy_from(&self.input.transpose());
        let n = self.modes.nrows() / 2;
        for j in 0..k {
            // metres of the largest nodal displacement per modal unit
            let amp = (0..n / 2)
                .map(|node| self.modes[(2 * node, 2 + j)].abs())
                .fold(0.0, f64::max);
            for plane in 0..2 {
                p[(4 + plane * k + j, plane * r + 2 + j)] = amp;
            }
        }
        let p_inv = p.clone().try_inverse().ok_or(CoreError::Singular {
            what: "bearing coordinates of the modal rotor (bearings at one plane?)",
        })?;
        let mut t = DMatrix::zeros(2 * m, 2 * m);
        let mut t_inv = DMatrix::zeros(2 * m, 2 * m);
        for o in [0, m] {
            t.view_mut((o, o), (m, m)).copy_from(&p);
            t_inv.view_mut((o, o), (m, m)).copy_from(&p_inv);
        }
        Ok(ContinuousLti::new(StateSpace::new(
            &t * modal.a() * &t_inv,
            &t * modal.b(),
            &t * modal.bd(),
            modal.c() * &t_inv,
            modal.cd().clone(),
        )?))
    }
}

/// A first-order model `(A, B, C)`: `x' = A x + B u`, `y = C x`.
#[derive(Debug, Clone, PartialEq)]
pub struct FirstOrder {
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Input matrix.
    pub b: DMatrix<f64>,
    /// Output matrix.
    pub c: DMatrix<f64>,
}

impl FirstOrder {
    /// `C (j w I - A)^-1 B` at `w` \[rad/s\].
    pub fn response(&self, w: f64) -> Option<DMatrix<Complex<f64>>> {
        let n = self.a.nrows();
        let jw = DMatrix::<Complex<f64>>::identity(n, n) * Complex::new(0.0, w);
        let lhs = jw - self.a.map(|v| Complex::new(v, 0.0));
        let x = lhs.lu().solve(&self.b.map(|v| Complex::new(v, 0.0)))?;
        Some(self.c.map(|v| Complex::new(v, 0.0)) * x)
    }
}

/// The bending part of one plane of the free rotor at rest, first order:
/// states `[eta_f; eta_f']` of every bending mode, inputs the two
/// actuator forces of the plane, outputs `[sensor A, sensor B, actuator A,
/// actuator B]` displacements.
pub fn plane_flexible(rotor: &FeRotor, alpha: f64, beta: f64) -> Result<FirstOrder> {
    let (w, phi) = plane_modes(rotor)?;
    let f = w.len() - 2;
    let phi_f = phi.columns(2, f).into_owned();
    let (b, s, a_sel) = ports(rotor);
    let p = phi.nrows();
    // the x plane's rows and columns of the port matrices
    let bp = b.view((0, 0), (p, 2)).into_owned();
    let mut out = DMatrix::zeros(4, p);
    out.view_mut((0, 0), (2, p))
        .copy_from(&s.view((0, 0), (2, p)));
    out.view_mut((2, 0), (2, p))
        .copy_from(&a_sel.view((0, 0), (2, p)));
    let mut a = DMatrix::zeros(2 * f, 2 * f);
    a.view_mut((0, f), (f, f)).fill_with_identity();
    for i in 0..f {
        let w2 = w[i + 2] * w[i + 2];
        a[(f + i, i)] = -w2;
        a[(f + i, f + i)] = -(alpha + beta * w2);
    }
    let mut bf = DMatrix::zeros(2 * f, 2);
    bf.view_mut((f, 0), (f, 2))
        .copy_from(&(phi_f.transpose() * bp));
    let mut cf = DMatrix::zeros(4, 2 * f);
    cf.view_mut((0, 0), (4, f)).copy_from(&(out * phi_f));
    Ok(FirstOrder { a, b: bf, c: cf })
}

/// The solution `X` of `A X + X A^T + W = 0` for a stable, diagonalisable
/// `A` (eigenbasis `A = V L V^-1`: `X~ = -(V^-1 W V^-*) / (l_i + conj(l_j))`).
pub fn lyapunov(a: &DMatrix<f64>, w: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let evd = to_faer(a)
        .eigen()
        .map_err(|_| evd_error("eigendecomposition of a Lyapunov equation"))?;
    let v = DMatrix::from_fn(n, n, |i, j| {
        let c = evd.U()[(i, j)];
        Complex::new(c.re, c.im)
    });
    let l: Vec<Complex<f64>> = (0..n)
        .map(|i| {
            let c = evd.S()[i];
            Complex::new(c.re, c.im)
        })
        .collect();
    if let Some(bad) = l.iter().find(|l| l.re.is_nan() || l.re >= 0.0) {
        return Err(CoreError::InvalidParameter {
            what: "real part of an eigenvalue of a Lyapunov equation's A",
            value: bad.re,
            rule: "must be negative (a stable system)",
        });
    }
    let vi = v.clone().try_inverse().ok_or(CoreError::Singular {
        what: "eigenvectors of a Lyapunov equation's A (not diagonalisable)",
    })?;
    let wt = &vi * w.map(|x| Complex::new(x, 0.0)) * vi.adjoint();
    let xt = DMatrix::from_fn(n, n, |i, j| -wt[(i, j)] / (l[i] + l[j].conj()));
    let x = &v * xt * v.adjoint();
    Ok(DMatrix::from_fn(n, n, |i, j| {
        0.5 * (x[(i, j)].re + x[(j, i)].re)
    }))
}

/// A symmetric positive semi-definite matrix's square root factor `L`
/// (`X = L L^T`), by its eigendecomposition (negative round-off clipped).
fn psd_factor(x: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let evd = to_faer(x)
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| evd_error("self-adjoint eigendecomposition of a Gramian"))?;
    let u = from_faer(evd.U());
    let s: Vec<f64> = (0..x.nrows()).map(|i| evd.S()[i].max(0.0).sqrt()).collect();
    Ok(DMatrix::from_fn(x.nrows(), x.ncols(), |i, j| {
        u[(i, j)] * s[j]
    }))
}

/// A balanced truncation of `sys` to `order` states and all its Hankel
/// singular values (descending).
pub fn balanced_truncation(sys: &FirstOrder, order: usize) -> Result<(FirstOrder, Vec<f64>)> {
    let p = lyapunov(&sys.a, &(&sys.b * sys.b.transpose()))?;
    let q = lyapunov(&sys.a.transpose(), &(sys.c.transpose() * &sys.c))?;
    let (lc, lo) = (psd_factor(&p)?, psd_factor(&q)?);
    let svd = to_faer(&(lo.transpose() * &lc))
        .thin_svd()
        .map_err(|_| evd_error("singular values of the Gramians' product"))?;
    let n = sys.a.nrows();
    let hsv: Vec<f64> = (0..n).map(|i| svd.S()[i]).collect();
    let r = order.min(hsv.iter().filter(|&&s| s > 0.0).count());
    let (u, v) = (from_faer(svd.U()), from_faer(svd.V()));
    let scale = DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
        r,
        hsv[..r].iter().map(|s| 1.0 / s.sqrt()),
    ));
    let t = &lc * v.columns(0, r) * &scale;
    let ti = &scale * u.columns(0, r).transpose() * lo.transpose();
    Ok((
        FirstOrder {
            a: &ti * &sys.a * &t,
            b: &ti * &sys.b,
            c: &sys.c * &t,
        },
        hsv,
    ))
}

/// The full free rotor's response at rest at one plane's ports (inputs the
/// actuator forces A, B; outputs the sensor and actuator displacements
/// A, B) at `w` \[rad/s\]: `S (K - w^2 M + j w C)^-1 B` on that plane.
pub fn full_plane_response(rotor: &FeRotor, w: f64) -> Option<DMatrix<Complex<f64>>> {
    let p = 2 * rotor.node_count();
    let c = |m: &DMatrix<f64>| m.view((0, 0), (p, p)).map(|v| Complex::new(v, 0.0));
    let dyn_stiffness = c(&rotor.stiffness) - c(&rotor.mass) * Complex::new(w * w, 0.0)
        + c(&rotor.damping) * Complex::new(0.0, w);
    let (b, s, a) = ports(rotor);
    let bp = b.view((0, 0), (p, 2)).map(|v| Complex::new(v, 0.0));
    let x = dyn_stiffness.lu().solve(&bp)?;
    let mut out = DMatrix::zeros(4, p);
    out.view_mut((0, 0), (2, p))
        .copy_from(&s.view((0, 0), (2, p)));
    out.view_mut((2, 0), (2, p))
        .copy_from(&a.view((0, 0), (2, p)));
    Some(out.map(|v| Complex::new(v, 0.0)) * x)
}

/// The rigid-body part's response at one plane's ports at `w` \[rad/s\]
/// (the two rigid modes of the plane, undamped).
fn rigid_plane_response(rotor: &FeRotor, w: f64) -> Result<DMatrix<Complex<f64>>> {
    let (_, phi) = plane_modes(rotor)?;
    let (b, s, a) = ports(rotor);
    let p = phi.nrows();
    let rigid = phi.columns(0, 2);
    let bp = rigid.transpose() * b.view((0, 0), (p, 2));
    let mut out = DMatrix::zeros(4, p);
    out.view_mut((0, 0), (2, p))
        .copy_from(&s.view((0, 0), (2, p)));
    out.view_mut((2, 0), (2, p))
        .copy_from(&a.view((0, 0), (2, p)));
    let cp = out * rigid;
    Ok((cp * bp).map(|v| Complex::new(-v / (w * w), 0.0)))
}

/// The largest relative error over `freqs_hz` of the reduced bending part
/// `flex` plus the exact rigid part against the full model, at one
/// plane's ports: `max_f ||H - H_r||_F / ||H||_F`.
pub fn frf_error(rotor: &FeRotor, flex: &FirstOrder, freqs_hz: &[f64]) -> Result<f64> {
    let mut worst = 0.0f64;
    for &f in freqs_hz {
        let w = core::f64::consts::TAU * f;
        let full = full_plane_response(rotor, w).ok_or(CoreError::Singular {
            what: "dynamic stiffness of the rotor (a natural frequency on the grid)",
        })?;
        let reduced = rigid_plane_response(rotor, w)?
            + flex.response(w).ok_or(CoreError::Singular {
                what: "reduced model at a frequency of the grid",
            })?;
        worst = worst.max((&full - reduced).norm() / full.norm());
    }
    Ok(worst)
}

/// Modal truncation of the bending part of [`plane_flexible`] to its first
/// `bending` modes (states `[eta; eta']` of those).
pub fn modal_flexible(full: &FirstOrder, bending: usize) -> FirstOrder {
    let f = full.a.nrows() / 2;
    let k = bending.min(f);
    let idx: Vec<usize> = (0..k).chain(f..f + k).collect();
    FirstOrder {
        a: full.a.select_rows(&idx).select_columns(&idx),
        b: full.b.select_rows(&idx),
        c: full.c.select_columns(&idx),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flexible::FlexibleShaft;
    use crate::rotor::RotorParams;

    fn rotor() -> (FeRotor, FlexibleShaft) {
        let shaft = FlexibleShaft::default();
        (
            FeRotor::new(&RotorParams::default(), &shaft).unwrap(),
            shaft,
        )
    }

    /// The Lyapunov solution satisfies its equation.
    #[test]
    fn lyapunov_residual_is_zero() {
        let (fe, s) = rotor();
        let sys = plane_flexible(&fe, s.mass_damping, s.stiffness_damping).unwrap();
        let sys = modal_flexible(&sys, 4);
        let w = &sys.b * sys.b.transpose();
        let x = lyapunov(&sys.a, &w).unwrap();
        let r = &sys.a * &x + &x * sys.a.transpose() + &w;
        assert!(r.norm() < 1e-8 * w.norm(), "{}", r.norm() / w.norm());
    }

    /// Modal truncation with no bending mode is the rigid 4-DOF model:
    /// the same whirl frequencies on springs of 2e6 N/m at 30,000 rpm as
    /// the full FE model with a very stiff shaft (the rigid limit).
    #[test]
    fn modal_rotor_without_bending_is_rigid() {
        let (fe, s) = rotor();
        let m = ModalRotor::new(&fe, 0, 0.0, 0.0).unwrap();
        assert_eq!(m.coordinates(), 4);
        let omega = 30_000.0 * core::f64::consts::PI / 30.0;
        let lti = m.lti(omega, 1.0, -2e6).unwrap();
        let mut f: Vec<f64> = amb_core::structure::eigenvalues(lti.a())
            .unwrap()
            .iter()
            .filter(|l| l.im > 0.0)
            .map(|l| l.im / core::f64::consts::TAU)
            .collect();
        f.sort_by(f64::total_cmp);
        let rigid = crate::rotor::rotor_model(&RotorParams::default(), omega, 1.0, -2e6).unwrap();
        let mut g: Vec<f64> = amb_core::structure::eigenvalues(rigid.lti.a())
            .unwrap()
            .iter()
            .filter(|l| l.im > 0.0)
            .map(|l| l.im / core::f64::consts::TAU)
            .collect();
        g.sort_by(f64::total_cmp);
        for (a, b) in f.iter().zip(&g) {
            assert!((a - b).abs() < 1e-9 * b, "{f:?} vs {g:?}");
        }
        // in bearing coordinates it is the 4-DOF model itself, up to the
        // outputs (here at the sensor planes, 20 mm outboard)
        let bl = m.bearing_lti(omega, 54.8, 1.83e5).unwrap();
        let rig = crate::rotor::rotor_model(&RotorParams::default(), omega, 54.8, 1.83e5).unwrap();
        let scale = rig.lti.a().norm();
        assert!((bl.a() - rig.lti.a()).norm() < 1e-9 * scale, "{}", bl.a());
        assert!((bl.b() - rig.lti.b()).norm() < 1e-9 * rig.lti.b().norm());
        // a rigid translation of 1 reads 1 at both sensors; a tilt reads
        // the sensors' lever arms
        let mut x = nalgebra::DVector::zeros(8);
        x[0] = 1.0;
        x[1] = 1.0;
        let y = bl.c() * &x;
        assert!(
            (y[0] - 1.0).abs() < 1e-12 && (y[1] - 1.0).abs() < 1e-12,
            "{y}"
        );
        x[1] = -1.0; // x_A = +1, x_B = -1: a tilt of 1 / 0.15 rad
        let y = bl.c() * &x;
        assert!((y[0] - 0.17 / 0.15).abs() < 1e-9, "{y}");
        let _ = s;
    }

    /// Both reductions converge at the ports as modes are added: with the
    /// first bending mode (modal, 2 states a plane) or 2 balanced states
    /// the error up to 700 Hz (above the first bending mode, 606 Hz free)
    /// is below 5 %, falls with every mode added, and balanced truncation
    /// is at least as good as modal truncation of the same order.
    #[test]
    fn reductions_converge_at_the_ports() {
        let (fe, s) = rotor();
        let full = plane_flexible(&fe, s.mass_damping, s.stiffness_damping).unwrap();
        let freqs: Vec<f64> = (0..60)
            .map(|k| 10.0 * 1.08f64.powi(k))
            .filter(|f| *f < 700.0)
            .collect();
        let e_modal: Vec<f64> = [1, 2, 3]
            .iter()
            .map(|&k| frf_error(&fe, &modal_flexible(&full, k), &freqs).unwrap())
            .collect();
        let e_bal: Vec<f64> = [2, 4, 6]
            .iter()
            .map(|&r| frf_error(&fe, &balanced_truncation(&full, r).unwrap().0, &freqs).unwrap())
            .collect();
        let (_, hsv) = balanced_truncation(&full, 2).unwrap();
        eprintln!("modal {e_modal:?}, balanced {e_bal:?}, hsv {:?}", &hsv[..6]);
        assert!(hsv.windows(2).all(|w| w[0] >= w[1]));
        assert!(e_modal[0] < 0.05, "{e_modal:?}");
        for e in [&e_modal, &e_bal] {
            assert!(e.windows(2).all(|w| w[1] <= w[0]), "{e:?}");
        }
        for (b, m) in e_bal.iter().zip(&e_modal) {
            assert!(*b <= m * 1.01, "{e_bal:?} vs {e_modal:?}");
        }
    }
}
