//! Element matrices of the finite-element rotor, for one bending plane
//! with the nodal coordinates `[w_1, psi_1, w_2, psi_2]` (displacement
//! \[m\] and cross-section rotation \[rad\] at both ends of the element).
//!
//! The shaft element is the Timoshenko beam with interdependent
//! interpolation: cubic displacement and quadratic rotation shape
//! functions that solve the static Timoshenko equations exactly, so the
//! shear strain `w' - psi` is constant over the element. With the shear
//! parameter `Phi = 12 E I / (kappa G A L^2)` and `xi = z / L`:
//!
//! ```text
//! N_w = [1 - 3xi^2 + 2xi^3 + Phi (1 - xi),   L (xi - 2xi^2 + xi^3 + Phi/2 (xi - xi^2)),
//!        3xi^2 - 2xi^3 + Phi xi,             L (-xi^2 + xi^3 + Phi/2 (xi^2 - xi))] / (1 + Phi)
//! N_psi = [6 (xi^2 - xi) / L,   1 - 4xi + 3xi^2 + Phi (1 - xi),
//!          6 (xi - xi^2) / L,   -2xi + 3xi^2 + Phi xi] / (1 + Phi)
//! ```
//!
//! and the matrices are the energy integrals over the element
//! (`rho`, `E`, `G` of the material, `A`, `I` of the section, `J = 2 I`):
//!
//! ```text
//! M = int rho A N_w^T N_w + rho I N_psi^T N_psi dz          (translational + rotary inertia)
//! K = int E I N_psi'^T N_psi' + kappa G A (N_w' - N_psi)^T (N_w' - N_psi) dz
//! G = int rho J N_psi^T N_psi dz                              (gyroscopic, between the planes)
//! ```
//!
//! evaluated by 5-point Gauss-Legendre quadrature (exact: the integrands
//! are polynomials of degree 6 at most). With `Phi = 0` they are the
//! Euler-Bernoulli (Rayleigh, with rotary inertia) matrices.

use nalgebra::Matrix4;

/// Gauss-Legendre nodes and weights on `[0, 1]`, 5 points.
const GAUSS5: [(f64, f64); 5] = [
    (0.046_910_077_030_668_0, 0.118_463_442_528_094_5),
    (0.230_765_344_947_158_4, 0.239_314_335_249_683_2),
    (0.5, 0.284_444_444_444_444_4),
    (0.769_234_655_052_841_6, 0.239_314_335_249_683_2),
    (0.953_089_922_969_332, 0.118_463_442_528_094_5),
];

/// A uniform circular shaft segment of one element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShaftSection {
    /// Length \[m\].
    pub length: f64,
    /// Outer radius \[m\].
    pub radius: f64,
    /// Density \[kg/m^3\].
    pub density: f64,
    /// Young's modulus \[Pa\].
    pub youngs_modulus: f64,
    /// Shear modulus \[Pa\].
    pub shear_modulus: f64,
    /// Shear coefficient `kappa` \[-\]; 0 drops the shear deformation (an
    /// Euler-Bernoulli element with rotary inertia).
    pub shear_coefficient: f64,
}

/// One plane's element matrices.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneMatrices {
    /// Mass \[kg, kg m, kg m^2\].
    pub mass: Matrix4<f64>,
    /// Stiffness \[N/m, N, N m\].
    pub stiffness: Matrix4<f64>,
    /// Gyroscopic coupling per unit spin speed \[kg m^2\] (rows of one
    /// plane, columns of the other; see the module docs).
    pub gyroscopic: Matrix4<f64>,
}

impl ShaftSection {
    /// Cross-section area \[m^2\].
    pub fn area(&self) -> f64 {
        core::f64::consts::PI * self.radius.powi(2)
    }

    /// Second moment of area about a diameter \[m^4\].
    pub fn second_moment(&self) -> f64 {
        core::f64::consts::PI * self.radius.powi(4) / 4.0
    }

    /// The shear parameter `Phi` \[-\] (0 without shear deformation).
    pub fn shear_parameter(&self) -> f64 {
        if self.shear_coefficient == 0.0 {
            return 0.0;
        }
        12.0 * self.youngs_modulus * self.second_moment()
            / (self.shear_coefficient * self.shear_modulus * self.area() * self.length.powi(2))
    }

    /// The element's matrices (see the module docs).
    pub fn matrices(&self) -> PlaneMatrices {
        let l = self.length;
        let phi = self.shear_parameter();
        let c = 1.0 / (1.0 + phi);
        let (a, i) = (self.area(), self.second_moment());
        let (rho, e) = (self.density, self.youngs_modulus);
        let kga = self.shear_coefficient * self.shear_modulus * a;
        let mut mass = Matrix4::zeros();
        let mut stiffness = Matrix4::zeros();
        let mut gyro = Matrix4::zeros();
        for (xi, wq) in GAUSS5 {
            let (x2, x3) = (xi * xi, xi * xi * xi);
            let nw = nalgebra::Vector4::new(
                c * (1.0 - 3.0 * x2 + 2.0 * x3 + phi * (1.0 - xi)),
                c * l * (xi - 2.0 * x2 + x3 + 0.5 * phi * (xi - x2)),
                c * (3.0 * x2 - 2.0 * x3 + phi * xi),
                c * l * (-x2 + x3 + 0.5 * phi * (x2 - xi)),
            );
            let np = nalgebra::Vector4::new(
                c * 6.0 * (x2 - xi) / l,
                c * (1.0 - 4.0 * xi + 3.0 * x2 + phi * (1.0 - xi)),
                c * 6.0 * (xi - x2) / l,
                c * (-2.0 * xi + 3.0 * x2 + phi * xi),
            );
            // derivatives along z = L xi
            let dnw = nalgebra::Vector4::new(
                c * (-6.0 * xi + 6.0 * x2 - phi) / l,
                c * (1.0 - 4.0 * xi + 3.0 * x2 + 0.5 * phi * (1.0 - 2.0 * xi)),
                c * (6.0 * xi - 6.0 * x2 + phi) / l,
                c * (-2.0 * xi + 3.0 * x2 + 0.5 * phi * (2.0 * xi - 1.0)),
            );
            let dnp = nalgebra::Vector4::new(
                c * 6.0 * (2.0 * xi - 1.0) / (l * l),
                c * (-4.0 + 6.0 * xi - phi) / l,
                c * 6.0 * (1.0 - 2.0 * xi) / (l * l),
                c * (-2.0 + 6.0 * xi + phi) / l,
            );
            let dz = wq * l;
            let shear = dnw - np;
            mass += (nw * nw.transpose() * (rho * a) + np * np.transpose() * (rho * i)) * dz;
            stiffness += (dnp * dnp.transpose() * (e * i) + shear * shear.transpose() * kga) * dz;
            gyro += np * np.transpose() * (rho * 2.0 * i) * dz;
        }
        PlaneMatrices {
            mass,
            stiffness,
            gyroscopic: gyro,
        }
    }
}

/// Hutchinson's shear coefficient of a solid circular section,
/// `kappa = 6 (1 + nu)^2 / (7 + 12 nu + 4 nu^2)` (0.925 at `nu` = 0.3; the
/// value rotordynamics codes such as ROSS use).
pub fn solid_shear_coefficient(poisson_ratio: f64) -> f64 {
    let nu = poisson_ratio;
    6.0 * (1.0 + nu).powi(2) / (7.0 + 12.0 * nu + 4.0 * nu * nu)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section(shear: f64) -> ShaftSection {
        ShaftSection {
            length: 0.05,
            radius: 0.015,
            density: 7850.0,
            youngs_modulus: 211e9,
            shear_modulus: 211e9 / 2.6,
            shear_coefficient: shear,
        }
    }

    /// Without shear the stiffness is the Hermite beam's closed form
    /// `EI / L^3 [12 6L -12 6L; 6L 4L^2 -6L 2L^2; ...]`, and the mass
    /// carries the element's mass `rho A L` under a rigid translation and
    /// the rotary inertia `rho I L` under a rigid rotation about the
    /// element's first end plus `rho A L^3 / 3`.
    #[test]
    fn euler_bernoulli_limit_and_rigid_body_motions() {
        let s = section(0.0);
        let m = s.matrices();
        let (l, ei) = (s.length, s.youngs_modulus * s.second_moment());
        let k = Matrix4::new(
            12.0,
            6.0 * l,
            -12.0,
            6.0 * l, //
            6.0 * l,
            4.0 * l * l,
            -6.0 * l,
            2.0 * l * l, //
            -12.0,
            -6.0 * l,
            12.0,
            -6.0 * l, //
            6.0 * l,
            2.0 * l * l,
            -6.0 * l,
            4.0 * l * l,
        ) * (ei / l.powi(3));
        assert!((m.stiffness - k).norm() < 1e-9 * k.norm());
        let rho_a = s.density * s.area();
        let t = nalgebra::Vector4::new(1.0, 0.0, 1.0, 0.0);
        assert!(((t.transpose() * m.mass * t)[0] - rho_a * l).abs() < 1e-12 * rho_a * l);
        // w = z (rotation by 1 rad about the first end): w1 = 0, psi = 1, w2 = L
        let r = nalgebra::Vector4::new(0.0, 1.0, l, 1.0);
        let want = rho_a * l.powi(3) / 3.0 + s.density * s.second_moment() * l;
        assert!(((r.transpose() * m.mass * r)[0] - want).abs() < 1e-12 * want);
        // rigid motions strain nothing, with or without shear
        for s in [section(0.0), section(0.9)] {
            let k = s.matrices().stiffness;
            assert!((k * t).norm() < 1e-6 && (k * r).norm() < 1e-6 * k.norm());
        }
    }

    /// A cantilever of one element under a tip force F: the tip deflection
    /// is `F L^3 / (3 E I) + F L / (kappa G A)` (bending plus shear), exact
    /// for the interdependent interpolation.
    #[test]
    fn cantilever_tip_deflection_includes_shear() {
        let s = section(solid_shear_coefficient(0.3));
        let k = s.matrices().stiffness;
        // clamp node 1: solve the 2x2 block of node 2
        let k22 = nalgebra::Matrix2::new(k[(2, 2)], k[(2, 3)], k[(3, 2)], k[(3, 3)]);
        let f = 100.0;
        let x = k22.lu().solve(&nalgebra::Vector2::new(f, 0.0)).unwrap();
        let l = s.length;
        let want = f * l.powi(3) / (3.0 * s.youngs_modulus * s.second_moment())
            + f * l / (s.shear_coefficient * s.shear_modulus * s.area());
        assert!((x[0] - want).abs() < 1e-9 * want, "{} vs {want}", x[0]);
        assert!((solid_shear_coefficient(0.3) - 10.14 / 10.96).abs() < 1e-12);
    }
}
