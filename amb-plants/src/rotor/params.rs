use amb_core::{validate, Result};

/// A steel shaft with a central disk, supported at bearings A (`z = +a`) and
/// B (`z = -b`) measured from the centre of mass; the spin axis is `z`.
///
/// Mass and inertias are derived from the geometry (solid cylinders of
/// density `density`): shaft (radius `r_s`, length `l_s`) and disk (radius
/// `r_d`, thickness `h_d`), both centred at the centre of mass:
///
/// ```text
/// m   = rho pi (r_s^2 l_s + r_d^2 h_d)
/// I_p = 1/2 m_s r_s^2 + 1/2 m_d r_d^2
/// I_t = m_s (3 r_s^2 + l_s^2) / 12 + m_d (3 r_d^2 + h_d^2) / 12
/// ```
///
/// This is the convention of common rotordynamics codes, and of the
/// finite-element rotor ([`crate::flexible`]): the disk is a rigid disk on
/// top of the full-length shaft (the shaft's mass under the disk is
/// counted in both), so the FE model with a very stiff shaft has exactly
/// these mass and inertias.
///
/// The default (shaft 30 mm x 400 mm, disk 150 mm x 30 mm, bearings at
/// +-150 mm) gives m = 6.38 kg, I_p = 0.0120 kg m^2, I_t = 0.0359 kg m^2
/// (`I_p / I_t` = 0.33), so gyroscopic coupling matters
/// at tens of thousands of rpm.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct RotorParams {
    /// Density \[kg/m^3\] (steel: 7850).
    pub density: f64,
    /// Shaft radius \[m\].
    pub shaft_radius: f64,
    /// Shaft length \[m\].
    pub shaft_length: f64,
    /// Disk radius \[m\].
    pub disk_radius: f64,
    /// Disk thickness \[m\].
    pub disk_thickness: f64,
    /// Distance of bearing A from the centre of mass, towards `+z` \[m\].
    pub a: f64,
    /// Distance of bearing B from the centre of mass, towards `-z` \[m\].
    pub b: f64,
}

impl Default for RotorParams {
    fn default() -> Self {
        Self {
            density: 7850.0,
            shaft_radius: 0.015,
            shaft_length: 0.4,
            disk_radius: 0.075,
            disk_thickness: 0.03,
            a: 0.15,
            b: 0.15,
        }
    }
}

impl RotorParams {
    /// The static share of the mass carried by each bearing `[A, B]` \[kg\]:
    /// `m b / (a + b)` and `m a / (a + b)` (the lever rule about the centre
    /// of mass).
    pub fn bearing_mass_shares(&self) -> [f64; 2] {
        let m = self.mass();
        [
            m * self.b / (self.a + self.b),
            m * self.a / (self.a + self.b),
        ]
    }

    /// Checks that every dimension is finite and positive.
    pub fn validate(&self) -> Result<()> {
        validate::positive("rotor density [kg/m^3]", self.density)?;
        validate::positive("shaft radius [m]", self.shaft_radius)?;
        validate::positive("shaft length [m]", self.shaft_length)?;
        validate::positive("disk radius [m]", self.disk_radius)?;
        validate::positive("disk thickness [m]", self.disk_thickness)?;
        validate::positive("bearing A distance a [m]", self.a)?;
        validate::positive("bearing B distance b [m]", self.b)?;
        Ok(())
    }

    fn masses(&self) -> (f64, f64) {
        let pi = core::f64::consts::PI;
        let m_s = self.density * pi * self.shaft_radius.powi(2) * self.shaft_length;
        let m_d = self.density * pi * self.disk_radius.powi(2) * self.disk_thickness;
        (m_s, m_d)
    }

    /// Mass \[kg\].
    pub fn mass(&self) -> f64 {
        let (m_s, m_d) = self.masses();
        m_s + m_d
    }

    /// Polar moment of inertia about the spin axis \[kg m^2\].
    pub fn polar_inertia(&self) -> f64 {
        let (m_s, m_d) = self.masses();
        0.5 * m_s * self.shaft_radius.powi(2) + 0.5 * m_d * self.disk_radius.powi(2)
    }

    /// Transverse moment of inertia about an axis through the centre of mass
    /// perpendicular to the spin axis \[kg m^2\].
    pub fn transverse_inertia(&self) -> f64 {
        let (m_s, m_d) = self.masses();
        m_s * (3.0 * self.shaft_radius.powi(2) + self.shaft_length.powi(2)) / 12.0
            + m_d * (3.0 * self.disk_radius.powi(2) + self.disk_thickness.powi(2)) / 12.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_mass_and_inertias_follow_the_geometry() {
        let p = RotorParams::default();
        // hand computation: m_s = 2.2193 kg, m_d = 4.1614 kg
        assert!((p.mass() - 6.3807).abs() < 1e-3, "{}", p.mass());
        assert!(
            (p.polar_inertia() - 0.011954).abs() < 1e-5,
            "{}",
            p.polar_inertia()
        );
        assert!(
            (p.transverse_inertia() - 0.035880).abs() < 1e-5,
            "{}",
            p.transverse_inertia()
        );
        assert!(RotorParams { a: 0.0, ..p }.validate().is_err());
    }
}
