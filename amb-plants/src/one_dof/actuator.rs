//! The electromagnet pair in differential driving mode (eq 2).

use super::params::OneDofParams;

/// Force of the pair (eq 2 with `Gamma = mu0 n^2 S / 4`):
///
/// ```text
/// f_m = Gamma cos(alpha) ( i_1^2 / (q0 - q)^2  -  i_2^2 / (q0 + q)^2 )
/// ```
///
/// with `i_1` the current of the electromagnet on the `+q` side and `i_2`
/// the opposite one, both `>= 0` \[A\]; `q` \[m\]; result \[N\], positive towards
/// `+q`. In differential mode `i_1 = i0 + i_c`, `i_2 = i0 - i_c` while both
/// are positive; beyond `|i_c| = i0` one magnet is off (its current is 0)
/// and the force follows the one-magnet law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElectromagnetPair {
    /// `Gamma cos(alpha)` \[N m^2/A^2\].
    pub gain: f64,
    /// Nominal gap `q0` \[m\].
    pub gap: f64,
}

impl ElectromagnetPair {
    /// The pair of the given rig.
    pub fn new(p: &OneDofParams) -> Self {
        Self {
            gain: p.gamma() * p.pole_angle.cos(),
            gap: p.nominal_gap,
        }
    }

    /// Force \[N\] for coil currents `i1`, `i2` \[A\] at displacement `q` \[m\].
    #[inline]
    pub fn force(&self, i1: f64, i2: f64, q: f64) -> f64 {
        let g1 = self.gap - q;
        let g2 = self.gap + q;
        let (a, b) = (i1 * g2, i2 * g1);
        // one division: (i1^2 g2^2 - i2^2 g1^2) / (g1 g2)^2
        self.gain * (a * a - b * b) / ((g1 * g2) * (g1 * g2))
    }

    /// Coil current references of differential driving, `max(i0 + i_c, 0)`
    /// and `max(i0 - i_c, 0)` \[A\].
    #[inline]
    pub fn differential(i0: f64, i_c: f64) -> (f64, f64) {
        ((i0 + i_c).max(0.0), (i0 - i_c).max(0.0))
    }
}
