//! The assembled finite-element rotor: the mesh, the global mass,
//! stiffness, damping and gyroscopic matrices, and where the bearings,
//! sensors and backup bearings sit in it.
//!
//! Coordinates: every node has a displacement and a cross-section rotation
//! in each bending plane. The vector of all of them is
//! `q = [x_1, psi_x1, ..., x_n, psi_xn, y_1, psi_y1, ..., y_n, psi_yn]`:
//! the x-z plane's `2n` coordinates, then the y-z plane's, where
//! `psi_x ~ dx/dz` and `psi_y ~ dy/dz` (rotations about `+y` and `-x`).
//! Spinning at `Omega` about `+z`, the rotor obeys
//!
//! ```text
//! M q'' + (C + Omega G) q' + K q = f,     G = [0  G_p; -G_p  0]
//! ```
//!
//! with `M = diag(M_p, M_p)`, `K = diag(K_p, K_p)` and `C = alpha M + beta K`
//! (the two planes are identical; the gyroscopic matrix couples them). A
//! rigid disk at node `j` adds `m_d` to both displacements, `I_t` to both
//! rotations and `I_p` to `G_p` there: the rigid rotor's equations
//! ([`rotor_model`](crate::rotor::rotor_model)) in slope coordinates.

use amb_core::{CoreError, Result};
use nalgebra::DMatrix;

use super::element::ShaftSection;
use super::shaft::FlexibleShaft;
use crate::rotor::RotorParams;

/// Positions closer than this are one node \[m\].
const SAME_NODE: f64 = 1e-9;

/// The assembled rotor.
#[derive(Debug, Clone, PartialEq)]
pub struct FeRotor {
    /// Node positions along the shaft, ascending \[m\].
    pub nodes: Vec<f64>,
    /// The node of each bearing `[A, B]`.
    pub bearing_nodes: [usize; 2],
    /// The node of each sensor `[A, B]`.
    pub sensor_nodes: [usize; 2],
    /// The node of each backup bearing `[A, B]`.
    pub backup_nodes: [usize; 2],
    /// The disk's node.
    pub disk_node: usize,
    /// Global mass matrix \[kg, kg m, kg m^2\] (`4n x 4n`).
    pub mass: DMatrix<f64>,
    /// Global stiffness matrix of the free rotor \[N/m, N, N m\].
    pub stiffness: DMatrix<f64>,
    /// Global damping matrix `alpha M + beta K`.
    pub damping: DMatrix<f64>,
    /// Global gyroscopic matrix per unit spin speed \[kg m^2\]
    /// (skew-symmetric).
    pub gyroscopic: DMatrix<f64>,
}

/// Which coordinate of a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dof {
    /// Displacement along x \[m\].
    X,
    /// Rotation in the x-z plane \[rad\].
    PsiX,
    /// Displacement along y \[m\].
    Y,
    /// Rotation in the y-z plane \[rad\].
    PsiY,
}

impl FeRotor {
    /// Meshes and assembles the rotor of `geometry` with `shaft`: the
    /// shaft from `-l_s / 2` to `l_s / 2` in elements no longer than
    /// `shaft.max_element_length`, with a node at each bearing (`+a`,
    /// `-b`), sensor, backup bearing and at the disk (`z = 0`); the disk a
    /// rigid disk on top of the shaft (its mass and inertias of
    /// [`RotorParams`] added at its node, the shaft continuing under it).
    pub fn new(geometry: &RotorParams, shaft: &FlexibleShaft) -> Result<Self> {
        geometry.validate()?;
        shaft.validate()?;
        let half = geometry.shaft_length / 2.0;
        let mut keys = vec![-half, half, 0.0, geometry.a, -geometry.b];
        keys.extend(shaft.sensor_z);
        keys.extend(shaft.backup_z);
        if let Some(z) = keys.iter().find(|z| z.abs() > half + SAME_NODE) {
            return Err(CoreError::InvalidParameter {
                what: "bearing, sensor or backup-bearing position [m]",
                value: *z,
                rule: "must lie on the shaft, within half its length of the centre",
            });
        }
        keys.sort_by(f64::total_cmp);
        keys.dedup_by(|a, b| (*a - *b).abs() < SAME_NODE);
        let mut nodes = vec![keys[0]];
        for w in keys.windows(2) {
            let n = ((w[1] - w[0]) / shaft.max_element_length - 1e-9)
                .ceil()
                .max(1.0) as usize;
            if nodes.len() + n > MAX_NODES {
                return Err(CoreError::InvalidParameter {
                    what: "longest element [m]",
                    value: shaft.max_element_length,
                    rule: "gives more than 400 nodes: use longer elements",
                });
            }
            nodes.extend((1..=n).map(|k| {
                if k == n {
                    w[1]
                } else {
                    w[0] + (w[1] - w[0]) * k as f64 / n as f64
                }
            }));
        }
        let node_at = |z: f64| {
            nodes
                .iter()
                .position(|&p| (p - z).abs() < 1e-7)
                .expect("every key position is a node")
        };
        let n = nodes.len();
        let (mut mp, mut kp, mut gp) = (
            DMatrix::zeros(2 * n, 2 * n),
            DMatrix::zeros(2 * n, 2 * n),
            DMatrix::zeros(2 * n, 2 * n),
        );
        for e in 0..n - 1 {
            let m = ShaftSection {
                length: nodes[e + 1] - nodes[e],
                radius: geometry.shaft_radius,
                density: geometry.density,
                youngs_modulus: shaft.youngs_modulus,
                shear_modulus: shaft.shear_modulus,
                shear_coefficient: shaft.kappa(),
            }
            .matrices();
            for i in 0..4 {
                for j in 0..4 {
                    let (r, c) = (2 * e + i, 2 * e + j);
                    mp[(r, c)] += m.mass[(i, j)];
                    kp[(r, c)] += m.stiffness[(i, j)];
                    gp[(r, c)] += m.gyroscopic[(i, j)];
                }
            }
        }
        let disk_node = node_at(0.0);
        let disk = RotorParams {
            shaft_radius: 0.0,
            ..*geometry
        };
        let (md, ipd, itd) = disk_inertias(&disk);
        mp[(2 * disk_node, 2 * disk_node)] += md;
        mp[(2 * disk_node + 1, 2 * disk_node + 1)] += itd;
        gp[(2 * disk_node + 1, 2 * disk_node + 1)] += ipd;
        let both = |p: &DMatrix<f64>| {
            let mut g = DMatrix::zeros(4 * n, 4 * n);
            g.view_mut((0, 0), (2 * n, 2 * n)).copy_from(p);
            g.view_mut((2 * n, 2 * n), (2 * n, 2 * n)).copy_from(p);
            g
        };
        let (mass, stiffness) = (both(&mp), both(&kp));
        let damping = &mass * shaft.mass_damping + &stiffness * shaft.stiffness_damping;
        let mut gyroscopic = DMatrix::zeros(4 * n, 4 * n);
        gyroscopic
            .view_mut((0, 2 * n), (2 * n, 2 * n))
            .copy_from(&gp);
        gyroscopic
            .view_mut((2 * n, 0), (2 * n, 2 * n))
            .copy_from(&(-&gp));
        Ok(Self {
            bearing_nodes: [node_at(geometry.a), node_at(-geometry.b)],
            sensor_nodes: shaft.sensor_z.map(node_at),
            backup_nodes: shaft.backup_z.map(node_at),
            disk_node,
            nodes,
            mass,
            stiffness,
            damping,
            gyroscopic,
        })
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// Number of coordinates `4 n`.
    pub fn dof_count(&self) -> usize {
        4 * self.nodes.len()
    }

    /// Index in `q` of coordinate `dof` of node `node`.
    pub fn dof(&self, node: usize, dof: Dof) -> usize {
        let n = self.nodes.len();
        match dof {
            Dof::X => 2 * node,
            Dof::PsiX => 2 * node + 1,
            Dof::Y => 2 * n + 2 * node,
            Dof::PsiY => 2 * n + 2 * node + 1,
        }
    }

    /// The selector of the x and y displacements of `nodes = [A, B]`, in
    /// the order `[x_A, x_B, y_A, y_B]` (`4 x 4n`).
    pub fn translations(&self, nodes: [usize; 2]) -> DMatrix<f64> {
        let mut s = DMatrix::zeros(4, self.dof_count());
        for (k, (node, dof)) in [
            (nodes[0], Dof::X),
            (nodes[1], Dof::X),
            (nodes[0], Dof::Y),
            (nodes[1], Dof::Y),
        ]
        .into_iter()
        .enumerate()
        {
            s[(k, self.dof(node, dof))] = 1.0;
        }
        s
    }

    /// The stiffness with isotropic springs `k` \[N/m\] at both bearing
    /// nodes (x and y).
    pub fn stiffness_with_bearings(&self, k: f64) -> DMatrix<f64> {
        let mut s = self.stiffness.clone();
        for &b in &self.bearing_nodes {
            for d in [Dof::X, Dof::Y] {
                let i = self.dof(b, d);
                s[(i, i)] += k;
            }
        }
        s
    }
}

/// Most nodes of a mesh.
pub const MAX_NODES: usize = 400;

/// Mass, polar and transverse inertia of the disk alone \[kg, kg m^2\]
/// (`geometry` with a zero shaft radius).
fn disk_inertias(disk_only: &RotorParams) -> (f64, f64, f64) {
    let m_d = disk_only.density
        * core::f64::consts::PI
        * disk_only.disk_radius.powi(2)
        * disk_only.disk_thickness;
    let r = disk_only.disk_radius;
    let h = disk_only.disk_thickness;
    (m_d, m_d * r * r / 2.0, m_d * (3.0 * r * r + h * h) / 12.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The assembled rotor's rigid-body mass and inertias are the rigid
    /// rotor's (the 4-DOF model's): a unit translation sees `m`, a unit
    /// tilt about the centre `I_t`, and the gyroscopic matrix under a unit
    /// tilt in both planes `I_p`.
    #[test]
    fn rigid_body_inertias_match_the_rigid_rotor() {
        let g = RotorParams::default();
        let r = FeRotor::new(&g, &FlexibleShaft::default()).unwrap();
        let n = r.node_count();
        assert_eq!(n, 23, "{:?}", r.nodes);
        let mut t = nalgebra::DVector::zeros(4 * n);
        let mut tilt_x = nalgebra::DVector::zeros(4 * n);
        let mut tilt_y = nalgebra::DVector::zeros(4 * n);
        for (k, &z) in r.nodes.iter().enumerate() {
            t[r.dof(k, Dof::X)] = 1.0;
            tilt_x[r.dof(k, Dof::X)] = z;
            tilt_x[r.dof(k, Dof::PsiX)] = 1.0;
            tilt_y[r.dof(k, Dof::Y)] = z;
            tilt_y[r.dof(k, Dof::PsiY)] = 1.0;
        }
        let quad = |a: &nalgebra::DVector<f64>, m: &DMatrix<f64>, b: &nalgebra::DVector<f64>| {
            (a.transpose() * m * b)[0]
        };
        let close = |got: f64, want: f64| (got - want).abs() < 1e-10 * want.abs();
        assert!(close(quad(&t, &r.mass, &t), g.mass()));
        assert!(close(
            quad(&tilt_x, &r.mass, &tilt_x),
            g.transverse_inertia()
        ));
        assert!(close(
            quad(&tilt_x, &r.gyroscopic, &tilt_y),
            g.polar_inertia()
        ));
        assert!(close(
            -quad(&tilt_y, &r.gyroscopic, &tilt_x),
            g.polar_inertia()
        ));
        // rigid motions strain nothing
        assert!((&r.stiffness * &t).norm() < 1e-6 * r.stiffness.norm());
        assert!((&r.stiffness * &tilt_x).norm() < 1e-6 * r.stiffness.norm());
        assert!((&r.gyroscopic + r.gyroscopic.transpose()).norm() == 0.0);
        assert_eq!(r.bearing_nodes.map(|k| r.nodes[k]), [0.15, -0.15]);
        assert_eq!(r.sensor_nodes.map(|k| r.nodes[k]), [0.17, -0.17]);
    }

    #[test]
    fn positions_off_the_shaft_are_refused() {
        let shaft = FlexibleShaft {
            sensor_z: [0.25, -0.17],
            ..FlexibleShaft::default()
        };
        let e = FeRotor::new(&RotorParams::default(), &shaft).unwrap_err();
        assert!(e.to_string().contains("on the shaft"), "{e}");
    }
}
