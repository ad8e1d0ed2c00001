//! Natural frequencies and whirl modes of the finite-element rotor, with
//! faer's eigensolvers:
//!
//! * [`undamped_frequencies`]: the symmetric-definite problem
//!   `K phi = omega^2 M phi`, reduced with the Cholesky factor of `M`
//!   (`M = L L^T`, `L^-1 K L^-T` symmetric) and solved by the self-adjoint
//!   eigensolver;
//! * [`whirl_modes`]: the spinning rotor on spring bearings as the
//!   generalized eigenproblem of its first-order form,
//!
//!   ```text
//!   [0  I; -K  -(C + Omega G)] v = lambda [I  0; 0  M] v,    v = [q; lambda q]
//!   ```
//!
//!   solved by faer's QZ algorithm (no inverse of `M`); each pole
//!   `lambda = -zeta omega_n + j omega_d` with `omega_d > 0` is one whirl
//!   mode, forward when its orbit turns with the spin.

use amb_core::{CoreError, Result};
use faer::{Mat, Side};
use nalgebra::{Complex, DMatrix};

use super::model::{Dof, FeRotor};

/// Eigenvalues whose imaginary part is below this are not oscillating
/// (rigid-body modes of a free rotor, overdamped modes) \[rad/s\].
const NOT_OSCILLATING: f64 = 1e-3;

fn to_faer(m: &DMatrix<f64>) -> Mat<f64> {
    Mat::from_fn(m.nrows(), m.ncols(), |i, j| m[(i, j)])
}

/// The undamped natural frequencies `omega` \[rad/s\] of `K phi = omega^2
/// M phi`, ascending (the symmetric parts of `k` and `m` are used; `m`
/// must be positive definite). Rigid-body modes give (numerically) zero.
pub fn undamped_frequencies(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Result<Vec<f64>> {
    amb_core::validate::finite("mass matrix", m)?;
    amb_core::validate::finite("stiffness matrix", k)?;
    let llt = to_faer(m)
        .llt(Side::Lower)
        .map_err(|_| CoreError::Singular {
            what: "mass matrix (not positive definite)",
        })?;
    let l = llt.L();
    // L^-1 K L^-T: two triangular solves, K symmetric
    let mut x = to_faer(k);
    l.solve_lower_triangular_in_place(x.as_mut());
    let mut c = x.transpose().to_owned();
    l.solve_lower_triangular_in_place(c.as_mut());
    let sym = Mat::from_fn(c.nrows(), c.ncols(), |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let values =
        sym.self_adjoint_eigenvalues(Side::Lower)
            .map_err(|_| CoreError::NoConvergence {
                what: "self-adjoint eigenvalues (M^-1 K)",
                iterations: 0,
                change: f64::NAN,
            })?;
    Ok(values.iter().map(|&w2| w2.max(0.0).sqrt()).collect())
}

/// Whether a whirl mode's orbit turns with the spin or against it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "lowercase"))]
pub enum Whirl {
    /// With the spin.
    Forward,
    /// Against the spin.
    Backward,
}

/// One whirl mode of the spinning rotor.
#[derive(Debug, Clone, PartialEq)]
pub struct WhirlMode {
    /// Damped natural frequency `omega_d / 2 pi` \[Hz\].
    pub frequency_hz: f64,
    /// Damping ratio `-Re(lambda) / |lambda|` \[-\].
    pub damping_ratio: f64,
    /// Direction of the whirl (at rest a mode pair is degenerate and
    /// either label may come).
    pub whirl: Whirl,
    /// Mode shape: the displacement of each node in the plane where the
    /// mode is larger (x, or y), phase-aligned to its largest entry and
    /// scaled to 1 there \[-\].
    pub shape: Vec<f64>,
}

/// The lowest `count` whirl modes of `rotor` spinning at `omega` \[rad/s\]
/// on isotropic springs of stiffness `bearing_stiffness` \[N/m\] at both
/// bearing nodes (0: free-free), ascending in frequency. Modes that do
/// not oscillate (rigid-body modes of a free rotor) are left out.
pub fn whirl_modes(
    rotor: &FeRotor,
    bearing_stiffness: f64,
    omega: f64,
    count: usize,
) -> Result<Vec<WhirlMode>> {
    amb_core::validate::non_negative("bearing stiffness [N/m]", bearing_stiffness)?;
    amb_core::validate::finite_value("spin speed [rad/s]", omega)?;
    let n = rotor.dof_count();
    let k = rotor.stiffness_with_bearings(bearing_stiffness);
    let d = &rotor.damping + &rotor.gyroscopic * omega;
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => -k[(i - n, j)],
        (false, false) => -d[(i - n, j - n)],
    });
    let b = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => f64::from(u8::from(i == j)),
        (false, false) => rotor.mass[(i - n, j - n)],
        _ => 0.0,
    });
    let gevd = a
        .generalized_eigen(&b)
        .map_err(|_| CoreError::NoConvergence {
            what: "generalized eigenvalues (QZ) of the rotor",
            iterations: 0,
            change: f64::NAN,
        })?;
    let (sa, sb, u) = (gevd.S_a(), gevd.S_b(), gevd.U());
    let mut modes = Vec::new();
    for j in 0..2 * n {
        let (num, den) = (sa[j], sb[j]);
        let den = Complex::new(den.re, den.im);
        if den.norm() <= 1e-300 {
            continue;
        }
        let lambda = Complex::new(num.re, num.im) / den;
        if lambda.im.is_nan() || lambda.im <= NOT_OSCILLATING || !lambda.re.is_finite() {
            continue;
        }
        let q: Vec<Complex<f64>> = (0..n)
            .map(|i| {
                let c = u[(i, j)];
                Complex::new(c.re, c.im)
            })
            .collect();
        modes.push(WhirlMode {
            frequency_hz: lambda.im / core::f64::consts::TAU,
            damping_ratio: -lambda.re / lambda.norm(),
            whirl: direction(rotor, &q),
            shape: shape(rotor, &q),
        });
    }
    modes.sort_by(|x, y| x.frequency_hz.total_cmp(&y.frequency_hz));
    modes.truncate(count);
    Ok(modes)
}

/// Forward when the orbit `(x, y) = Re((X, Y) e^{j omega t})` turns from
/// `+x` to `+y` (with the spin about `+z`): `Im(conj(X) Y) < 0` summed over
/// the nodes.
fn direction(rotor: &FeRotor, q: &[Complex<f64>]) -> Whirl {
    let s: f64 = (0..rotor.node_count())
        .map(|i| (q[rotor.dof(i, Dof::X)].conj() * q[rotor.dof(i, Dof::Y)]).im)
        .sum();
    if s < 0.0 {
        Whirl::Forward
    } else {
        Whirl::Backward
    }
}

fn shape(rotor: &FeRotor, q: &[Complex<f64>]) -> Vec<f64> {
    let plane = |d: Dof| -> Vec<Complex<f64>> {
        (0..rotor.node_count())
            .map(|i| q[rotor.dof(i, d)])
            .collect()
    };
    let (x, y) = (plane(Dof::X), plane(Dof::Y));
    let norm = |v: &[Complex<f64>]| v.iter().map(|c| c.norm_sqr()).sum::<f64>();
    let v = if norm(&x) >= norm(&y) { x } else { y };
    let big = v
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(Complex::new(1.0, 0.0));
    if big.norm() == 0.0 {
        return vec![0.0; v.len()];
    }
    let turn = big.conj() / big.norm();
    v.iter().map(|c| (c * turn).re / big.norm()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flexible::FlexibleShaft;
    use crate::rotor::{rotor_model, RotorParams};

    /// Free-free uniform slender beam (no disk, L/d = 100): the first three
    /// bending frequencies against Euler-Bernoulli's `(beta L)^2
    /// sqrt(E I / (rho A L^4))`, `beta L` = 4.7300, 7.8532, 10.9956,
    /// within 0.5 % with 20 elements.
    #[test]
    fn free_free_slender_beam_matches_euler_bernoulli() {
        let geometry = RotorParams {
            shaft_radius: 0.005,
            shaft_length: 1.0,
            disk_radius: 1e-6,
            disk_thickness: 1e-6,
            a: 0.25,
            b: 0.25,
            ..RotorParams::default()
        };
        let shaft = FlexibleShaft {
            max_element_length: 0.05,
            sensor_z: [0.25, -0.25],
            backup_z: [0.25, -0.25],
            ..FlexibleShaft::default()
        };
        let r = FeRotor::new(&geometry, &shaft).unwrap();
        assert_eq!(r.node_count(), 21);
        let w = undamped_frequencies(&r.mass, &r.stiffness).unwrap();
        // 4 rigid-body modes (two per plane), then the bending pairs
        assert!(w[..4].iter().all(|&x| x < 1e-3 * w[4]), "{:?}", &w[..6]);
        let (e, rho) = (shaft.youngs_modulus, geometry.density);
        let (a, i) = (
            core::f64::consts::PI * 0.005f64.powi(2),
            core::f64::consts::PI * 0.005f64.powi(4) / 4.0,
        );
        for (k, bl) in [4.730_040_745, 7.853_204_624, 10.995_607_838]
            .iter()
            .enumerate()
        {
            let want = bl * bl * (e * i / (rho * a)).sqrt();
            for got in [w[4 + 2 * k], w[5 + 2 * k]] {
                assert!(
                    (got - want).abs() < 0.005 * want,
                    "mode {k}: {got} vs {want} rad/s"
                );
            }
        }
    }

    /// A thick simply supported beam (L/d = 3): the exact Timoshenko
    /// frequency of mode n solves
    /// `(kGA k^2 - rho A w^2)(E I k^2 + kGA - rho I w^2) = (kGA k)^2`,
    /// `k = n pi / L`; the FE rotor pinned at both ends gives it within
    /// 0.5 %, while Euler-Bernoulli's `k^2 sqrt(EI / rho A)` is far off.
    #[test]
    fn thick_beam_shows_the_timoshenko_correction() {
        let (l, r) = (0.3, 0.05);
        let geometry = RotorParams {
            shaft_radius: r,
            shaft_length: l,
            disk_radius: 1e-6,
            disk_thickness: 1e-6,
            a: l / 2.0,
            b: l / 2.0,
            ..RotorParams::default()
        };
        let shaft = FlexibleShaft {
            max_element_length: 0.01,
            sensor_z: [0.0, 0.0],
            backup_z: [0.0, 0.0],
            ..FlexibleShaft::default()
        };
        let fe = FeRotor::new(&geometry, &shaft).unwrap();
        // pin both ends in both planes: a very stiff spring at the bearing
        // nodes (the shaft ends) leaves the rotations free
        let k = fe.stiffness_with_bearings(1e16);
        let w = undamped_frequencies(&fe.mass, &k).unwrap();
        let (e, g, kappa, rho) = (
            shaft.youngs_modulus,
            shaft.shear_modulus,
            shaft.kappa(),
            geometry.density,
        );
        let (a, i) = (
            core::f64::consts::PI * r * r,
            core::f64::consts::PI * r.powi(4) / 4.0,
        );
        for n in 1..=2 {
            let kk = n as f64 * core::f64::consts::PI / l;
            let kga = kappa * g * a;
            // quadratic in w^2: c2 w^4 - c1 w^2 + c0 = 0, the lower root
            let c2 = rho * a * rho * i;
            let c1 = rho * a * (e * i * kk * kk + kga) + rho * i * kga * kk * kk;
            let c0 = kga * kk * kk * (e * i * kk * kk + kga) - (kga * kk).powi(2);
            let w2 = (c1 - (c1 * c1 - 4.0 * c2 * c0).sqrt()) / (2.0 * c2);
            let want = w2.sqrt();
            let eb = kk * kk * (e * i / (rho * a)).sqrt();
            let got = w[2 * (n - 1)];
            assert!(
                (got - want).abs() < 0.005 * want,
                "mode {n}: {got} vs Timoshenko {want}"
            );
            assert!(eb > 1.1 * want, "mode {n}: Euler-Bernoulli {eb} vs {want}");
        }
    }

    /// With a very stiff shaft the FE rotor on springs whirls like the
    /// rigid 4-DOF model: its four whirl frequencies within 0.1 % at 0,
    /// 10,000 and 30,000 rpm.
    #[test]
    fn rigid_limit_matches_the_four_dof_model() {
        let g = RotorParams::default();
        let shaft = FlexibleShaft {
            youngs_modulus: 211e9 * 1e3,
            shear_modulus: 211e9 * 1e3 / 2.6,
            stiffness_damping: 0.0,
            ..FlexibleShaft::default()
        };
        let fe = FeRotor::new(&g, &shaft).unwrap();
        let k = 2e6;
        for rpm in [0.0, 10_000.0, 30_000.0] {
            let w = rpm * core::f64::consts::PI / 30.0;
            let modes = whirl_modes(&fe, k, w, 4).unwrap();
            let rigid = rotor_model(&g, w, 1.0, -k).unwrap();
            let mut want: Vec<f64> = amb_core::structure::eigenvalues(rigid.lti.a())
                .unwrap()
                .iter()
                .filter(|l| l.im > 0.0)
                .map(|l| l.im / core::f64::consts::TAU)
                .collect();
            want.sort_by(f64::total_cmp);
            for (m, f) in modes.iter().zip(&want) {
                assert!(
                    (m.frequency_hz - f).abs() < 1e-3 * f,
                    "{rpm} rpm: {:?} vs {want:?}",
                    modes.iter().map(|m| m.frequency_hz).collect::<Vec<_>>()
                );
            }
            if rpm > 0.0 {
                // the conical pair splits: backward below, forward above
                assert_eq!(
                    (modes[2].whirl, modes[3].whirl),
                    (Whirl::Backward, Whirl::Forward),
                    "{modes:?}"
                );
            }
        }
    }

    /// Mesh convergence of the default rotor on 2e6 N/m bearings at rest
    /// (undamped): the default mesh (20 mm elements) gives the first and
    /// second bending frequencies within 0.01 % of a 2.5 mm mesh. Prints
    /// the table of the module docs
    /// (`cargo test -p amb-plants mesh -- --nocapture`).
    #[test]
    fn mesh_convergence_of_the_bending_modes() {
        let g = RotorParams::default();
        let mut rows = Vec::new();
        for h in [0.1, 0.05, 0.02, 0.01, 0.005, 0.0025] {
            let shaft = FlexibleShaft {
                max_element_length: h,
                ..FlexibleShaft::default()
            };
            let fe = FeRotor::new(&g, &shaft).unwrap();
            let w = undamped_frequencies(&fe.mass, &fe.stiffness_with_bearings(2e6)).unwrap();
            let hz: Vec<f64> = w.iter().map(|w| w / core::f64::consts::TAU).collect();
            eprintln!(
                "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} |",
                1e3 * h,
                fe.node_count() - 1,
                hz[0],
                hz[2],
                hz[4],
                hz[6]
            );
            rows.push(hz);
        }
        let (default, fine) = (&rows[2], &rows[5]);
        for k in [4, 6] {
            assert!(
                (default[k] - fine[k]).abs() < 1e-4 * fine[k],
                "{default:?} vs {fine:?}"
            );
        }
    }
}
