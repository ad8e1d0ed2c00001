use amb_core::model::{ContinuousLti, StateSpace};
use amb_core::Result;
use nalgebra::DMatrix;

use super::params::RotorParams;

/// The rotor's linear model in bearing coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorModel {
    /// Mass matrix in bearing coordinates `s = [x_A, x_B, y_A, y_B]`.
    pub mass: DMatrix<f64>,
    /// Gyroscopic matrix at the given speed (skew-symmetric).
    pub gyroscopic: DMatrix<f64>,
    /// The state-space model: `x = [s; ds/dt]` \[m, m/s\], `u` = the four
    /// bearing forces \[N\] (or currents, with `k_i`), `y = s`.
    pub lti: ContinuousLti,
}

/// The standard rigid-rotor equations, in centre-of-mass coordinates
/// `p = [x, y, theta_x, theta_y]` (spin `Omega` about `z`):
///
/// ```text
/// m x''  = F_xA + F_xB                 m y'' = F_yA + F_yB
/// I_t theta_x'' + I_p Omega theta_y' = -a F_yA + b F_yB
/// I_t theta_y'' - I_p Omega theta_x' =  a F_xA - b F_xB
/// ```
///
/// transformed to the bearing displacements `x_A = x + a theta_y`,
/// `x_B = x - b theta_y`, `y_A = y - a theta_x`, `y_B = y + b theta_x`
/// (`s = T p`, so `M_b = T^-T M T^-1`, `G_b = T^-T G T^-1`, and the forces
/// act as `T^T F`). Each bearing adds the linearised actuator of eq (3):
/// `F = k_i u + k_q s` (`k_q > 0` a negative stiffness; a negative `k_q` is
/// a spring). Returns the model for speed `omega` \[rad/s\].
pub fn rotor_model(p: &RotorParams, omega: f64, k_i: f64, k_q: f64) -> Result<RotorModel> {
    p.validate()?;
    let (a, b) = (p.a, p.b);
    let (m, ip, it) = (p.mass(), p.polar_inertia(), p.transverse_inertia());
    // s = T p with p = [x, y, tx, ty], s = [xA, xB, yA, yB]
    let t = DMatrix::from_row_slice(
        4,
        4,
        &[
            1.0, 0.0, 0.0, a, //
            1.0, 0.0, 0.0, -b, //
            0.0, 1.0, -a, 0.0, //
            0.0, 1.0, b, 0.0,
        ],
    );
    let t_inv = t
        .clone()
        .try_inverse()
        .ok_or(amb_core::CoreError::Singular {
            what: "bearing coordinate transform (a + b = 0)",
        })?;
    let mp = DMatrix::from_diagonal(&nalgebra::dvector![m, m, it, it]);
    // rows: x, y, tx, ty equations; G p' terms: + ip W ty' in tx row, - ip W tx' in ty row
    let mut gp = DMatrix::zeros(4, 4);
    gp[(2, 3)] = ip * omega;
    gp[(3, 2)] = -ip * omega;
    // generalised forces Q = T^T F (virtual work: F . s = F . T p)
    let mb = t_inv.transpose() * &mp * &t_inv;
    let gb = t_inv.transpose() * &gp * &t_inv;
    let mb_inv = mb
        .clone()
        .try_inverse()
        .ok_or(amb_core::CoreError::Singular {
            what: "mass matrix",
        })?;
    let mut a_m = DMatrix::zeros(8, 8);
    a_m.view_mut((0, 4), (4, 4)).fill_with_identity();
    a_m.view_mut((4, 0), (4, 4)).copy_from(&(&mb_inv * k_q));
    a_m.view_mut((4, 4), (4, 4)).copy_from(&(-&mb_inv * &gb));
    let mut b_m = DMatrix::zeros(8, 4);
    b_m.view_mut((4, 0), (4, 4)).copy_from(&(&mb_inv * k_i));
    let mut bd = DMatrix::zeros(8, 4);
    bd.view_mut((4, 0), (4, 4)).copy_from(&mb_inv);
    let mut c = DMatrix::zeros(4, 8);
    c.view_mut((0, 0), (4, 4)).fill_with_identity();
    let lti = ContinuousLti::new(StateSpace::new(a_m, b_m, bd, c, DMatrix::zeros(4, 4))?);
    Ok(RotorModel {
        mass: mb,
        gyroscopic: gb,
        lti,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use amb_core::structure::eigenvalues;

    /// With springs `k` at both bearings of a symmetric rotor (a = b), the
    /// translational modes are at sqrt(2k/m) for any speed and the conical
    /// whirl frequencies solve I_t w^2 -+ I_p W w - 2 k a^2 = 0.
    #[test]
    fn whirl_frequencies_match_the_closed_form() {
        let p = RotorParams::default();
        let k = 2e6;
        let (m, ip, it) = (p.mass(), p.polar_inertia(), p.transverse_inertia());
        let kc = k * (p.a * p.a + p.b * p.b);
        for rpm in [0.0, 10_000.0, 30_000.0] {
            let w = rpm * 2.0 * core::f64::consts::PI / 60.0;
            let model = rotor_model(&p, w, 1.0, -k).unwrap();
            let mut freqs: Vec<f64> = eigenvalues(model.lti.a())
                .unwrap()
                .iter()
                .filter(|l| l.im > 0.0)
                .map(|l| l.im)
                .collect();
            freqs.sort_by(|a, b| a.total_cmp(b));
            let trans = (2.0 * k / m).sqrt();
            let fw = (ip * w + ((ip * w).powi(2) + 4.0 * it * kc).sqrt()) / (2.0 * it);
            let bw = (-ip * w + ((ip * w).powi(2) + 4.0 * it * kc).sqrt()) / (2.0 * it);
            let mut want = vec![trans, trans, fw, bw];
            want.sort_by(|a, b| a.total_cmp(b));
            assert_eq!(freqs.len(), 4, "{rpm} rpm: {freqs:?}");
            for (g, e) in freqs.iter().zip(&want) {
                assert!(
                    (g - e).abs() <= 1e-9 * e,
                    "{rpm} rpm: {freqs:?} vs {want:?}"
                );
            }
        }
    }

    #[test]
    fn gyroscopic_matrix_is_skew_and_mass_symmetric() {
        let model = rotor_model(&RotorParams::default(), 3000.0, 1.0, 1e5).unwrap();
        assert!(
            (&model.gyroscopic + model.gyroscopic.transpose()).norm()
                < 1e-12 * model.gyroscopic.norm()
        );
        assert!((&model.mass - model.mass.transpose()).norm() < 1e-12 * model.mass.norm());
        // total mass seen by a pure translation of both bearings
        let ones = nalgebra::dvector![1.0, 1.0, 0.0, 0.0];
        let m = (ones.transpose() * &model.mass * &ones)[0];
        assert!((m - RotorParams::default().mass()).abs() < 1e-9 * m);
    }
}
