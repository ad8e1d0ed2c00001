use amb_core::model::{ContinuousLti, StateSpace};
use amb_core::{validate, Result};
use nalgebra::DMatrix;

/// Physical parameters of a single-axis AMB with two opposed electromagnets
/// in differential driving mode. [`Default`] is the paper's rig (Table 1, in SI
/// units; bias current and pole angle from Sections 3 and 5).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct OneDofParams {
    /// Equivalent moving mass `m` \[kg\].
    pub mass: f64,
    /// Pole cross-section area at the air gap `S` \[m^2\].
    pub pole_area: f64,
    /// Nominal air gap `q_0` \[m\].
    pub nominal_gap: f64,
    /// Number of turns per electromagnet `n` \[-\].
    pub turns: f64,
    /// Coil resistance `R` \[Ohm\].
    pub coil_resistance: f64,
    /// Coil nominal inductance `L_0` \[H\].
    pub coil_inductance: f64,
    /// Current-force factor `k_i` of eq (3) used by the nominal model \[N/A\].
    pub force_current_factor: f64,
    /// Negative stiffness `k_q` of eq (3) used by the nominal model \[N/m\].
    pub negative_stiffness: f64,
    /// Back-electromotive-force factor `k_m` \[V s/m\].
    pub back_emf_factor: f64,
    /// Bias current `i_0` \[A\].
    pub bias_current: f64,
    /// Angle of each pole to the centre line between the poles `alpha` \[rad\].
    pub pole_angle: f64,
    /// Magnetic permeability of vacuum `mu_0` \[N/A^2\] (the paper's 1.26e-6).
    pub mu0: f64,
}

impl Default for OneDofParams {
    fn default() -> Self {
        Self {
            mass: 3.41,
            pole_area: 420e-6,
            nominal_gap: 0.6e-3,
            turns: 142.0,
            coil_resistance: 0.35,
            coil_inductance: 5.8e-3,
            force_current_factor: 13.65,
            negative_stiffness: 11.4e3,
            back_emf_factor: 13.65,
            bias_current: 0.5,
            pole_angle: 22.5_f64.to_radians(),
            mu0: 1.26e-6,
        }
    }
}

impl OneDofParams {
    /// Checks that every parameter is finite and positive (the pole angle in
    /// `[0, pi/2)`).
    pub fn validate(&self) -> Result<()> {
        validate::positive("mass m [kg]", self.mass)?;
        validate::positive("pole area S [m^2]", self.pole_area)?;
        validate::positive("nominal gap q0 [m]", self.nominal_gap)?;
        validate::positive("turns n", self.turns)?;
        validate::positive("coil resistance R [Ohm]", self.coil_resistance)?;
        validate::positive("coil inductance L0 [H]", self.coil_inductance)?;
        validate::positive("current-force factor k_i [N/A]", self.force_current_factor)?;
        validate::positive("negative stiffness k_q [N/m]", self.negative_stiffness)?;
        validate::positive("back-EMF factor k_m [V s/m]", self.back_emf_factor)?;
        validate::positive("bias current i0 [A]", self.bias_current)?;
        validate::positive("mu0 [N/A^2]", self.mu0)?;
        if !(self.pole_angle.is_finite()
            && (0.0..core::f64::consts::FRAC_PI_2).contains(&self.pole_angle))
        {
            return Err(amb_core::CoreError::InvalidParameter {
                what: "pole angle alpha [rad]",
                value: self.pole_angle,
                rule: "must be in [0, pi/2)",
            });
        }
        Ok(())
    }

    /// Force coefficient `Gamma = mu0 n^2 S / 4` \[N m^2/A^2\] of eq (2).
    ///
    /// The paper prints `Gamma = mu0 n^2 S`, which is four times too strong
    /// for its own Table 1: with the quarter, the linearisation of eq (2)
    /// gives `k_i = 13.69 N/A` and `k_q = 11410 N/m` against Table 1's 13.65
    /// and 11400.
    pub fn gamma(&self) -> f64 {
        self.mu0 * self.turns * self.turns * self.pole_area / 4.0
    }

    /// `(k_i [N/A], k_q [N/m])` from linearising eq (2) at `q = 0, i_c = 0`
    /// with bias `i0` \[A\]: `k_i = 4 Gamma cos(alpha) i0 / q0^2`,
    /// `k_q = 4 Gamma cos(alpha) i0^2 / q0^3`.
    pub fn linearised_factors(&self, i0: f64) -> (f64, f64) {
        let g = 4.0 * self.gamma() * self.pole_angle.cos();
        let q0 = self.nominal_gap;
        (g * i0 / (q0 * q0), g * i0 * i0 / (q0 * q0 * q0))
    }

    /// The continuous-time model of eq (7) with the input-disturbance model:
    /// `x = [q [m], v [m/s]]`, `u = i_c [A]`, `d` a force \[N\], `y = q [m]`:
    ///
    /// ```text
    /// A = [0 1; k_q/m 0],  B = [0; k_i/m],  B_d = [0; 1/m],  C = [1 0],  C_d = 0
    /// ```
    pub fn linear_model(&self) -> Result<ContinuousLti> {
        self.validate()?;
        let m = self.mass;
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, self.negative_stiffness / m, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, self.force_current_factor / m]);
        let bd = DMatrix::from_row_slice(2, 1, &[0.0, 1.0 / m]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        let cd = DMatrix::zeros(1, 1);
        Ok(ContinuousLti::new(StateSpace::new(a, b, bd, c, cd)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq2_with_quarter_gamma_reproduces_table1() {
        let p = OneDofParams::default();
        let (ki, kq) = p.linearised_factors(p.bias_current);
        // DESIGN.md: k_i = 13.69 N/A, k_q = 11410 N/m (Table 1: 13.65, 11400)
        assert!((ki - 13.69).abs() < 0.005, "k_i = {ki}");
        assert!((kq - 11410.0).abs() < 5.0, "k_q = {kq}");
    }

    #[test]
    fn open_loop_pole_is_sqrt_kq_over_m() {
        let p = OneDofParams::default();
        let model = p.linear_model().unwrap();
        let poles = amb_core::structure::eigenvalues(model.a()).unwrap();
        let max = poles.iter().map(|l| l.re).fold(f64::MIN, f64::max);
        // the paper's unstable pole: sqrt(11400 / 3.41) = 57.82 rad/s
        assert!((max - 57.82).abs() < 0.01, "pole {max}");
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        let p = OneDofParams {
            mass: -1.0,
            ..OneDofParams::default()
        };
        let err = p.linear_model().unwrap_err();
        assert!(err.to_string().contains("mass m [kg]"), "{err}");
    }
}
