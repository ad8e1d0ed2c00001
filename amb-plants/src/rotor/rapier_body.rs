//! The rotor as one rapier3d-f64 rigid body: forces applied at the bearing
//! points every physics step (forces and torques reset first), gyroscopic
//! forces and fast rotation enabled, axial translation locked, never asleep.
//! rapier's glam types stay inside this module.

use amb_core::Result;
use rapier3d_f64::prelude::*;

use super::params::RotorParams;

/// A spinning rigid rotor integrated by rapier.
pub struct RapierRotor {
    world: PhysicsWorld,
    body: RigidBodyHandle,
    a: f64,
    b: f64,
}

impl core::fmt::Debug for RapierRotor {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("RapierRotor")
            .field("a", &self.a)
            .field("b", &self.b)
            .finish_non_exhaustive()
    }
}

impl RapierRotor {
    /// A rotor spinning at `omega` \[rad/s\] about `z`, centre of mass at
    /// `offset = [x, y]` \[m\], transverse angular velocity `tilt_rate =
    /// \[w_x, w_y\]` \[rad/s\], physics step `dt` \[s\], gravity `g` \[m/s^2\]
    /// along `-y`.
    pub fn new(
        p: &RotorParams,
        omega: f64,
        dt: f64,
        g: f64,
        offset: [f64; 2],
        tilt_rate: [f64; 2],
    ) -> Result<Self> {
        p.validate()?;
        amb_core::validate::positive("physics step dt [s]", dt)?;
        let mut world = PhysicsWorld {
            gravity: Vector::new(0.0, -g, 0.0),
            ..PhysicsWorld::default()
        };
        world.integration_parameters.dt = dt;
        let inertia = AngVector::new(
            p.transverse_inertia(),
            p.transverse_inertia(),
            p.polar_inertia(),
        );
        let rb = RigidBodyBuilder::dynamic()
            .translation(Vector::new(offset[0], offset[1], 0.0))
            .additional_mass_properties(MassProperties::new(Vector::ZERO, p.mass(), inertia))
            .locked_axes(LockedAxes::TRANSLATION_LOCKED_Z)
            .angvel(AngVector::new(tilt_rate[0], tilt_rate[1], omega))
            .gyroscopic_forces_enabled(true)
            .allow_fast_rotation(true)
            .can_sleep(false)
            .build();
        let body = world.bodies.insert(rb);
        // a body without colliders gets its mass properties only in the first
        // step otherwise
        let colliders = &world.colliders;
        world.bodies[body].recompute_mass_properties_from_colliders(colliders);
        Ok(Self {
            world,
            body,
            a: p.a,
            b: p.b,
        })
    }

    fn points(&self) -> [Vector; 2] {
        let pose = self.world.bodies[self.body].position();
        [
            pose.transform_point(Vector::new(0.0, 0.0, self.a)),
            pose.transform_point(Vector::new(0.0, 0.0, -self.b)),
        ]
    }

    /// Bearing displacements `[x_A, x_B, y_A, y_B]` \[m\].
    pub fn displacements(&self) -> [f64; 4] {
        let [pa, pb] = self.points();
        [pa.x, pb.x, pa.y, pb.y]
    }

    /// Bearing velocities `[x_A, x_B, y_A, y_B]` \[m/s\].
    pub fn velocities(&self) -> [f64; 4] {
        let rb = &self.world.bodies[self.body];
        let [pa, pb] = self.points();
        let (va, vb) = (rb.velocity_at_point(pa), rb.velocity_at_point(pb));
        [va.x, vb.x, va.y, vb.y]
    }

    /// Spin rate about `z` \[rad/s\].
    pub fn spin(&self) -> f64 {
        self.world.bodies[self.body].angvel().z
    }

    /// One physics step with the bearing forces `[F_xA, F_xB, F_yA, F_yB]` \[N\].
    pub fn step(&mut self, f: [f64; 4]) {
        let [pa, pb] = self.points();
        let rb = &mut self.world.bodies[self.body];
        // rapier accumulates user forces and torques until reset: both, every step
        rb.reset_forces(true);
        rb.reset_torques(true);
        rb.add_force_at_point(Vector::new(f[0], f[2], 0.0), pa, true);
        rb.add_force_at_point(Vector::new(f[1], f[3], 0.0), pb, true);
        self.world.step();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rotor::rotor_model;
    use amb_core::discretise::zoh;
    use nalgebra::DVector;

    /// rapier's rotor on ideal springs against the exact discretisation of
    /// the analytic linear model: small motions agree within 1 % over 0.1 s
    /// at rest and spinning (gyroscopic coupling included).
    #[test]
    fn rapier_trajectory_matches_the_linear_model() {
        let p = RotorParams::default();
        let (k, dt) = (2e5, 2.5e-6);
        for rpm in [0.0, 10_000.0, 30_000.0] {
            let w = rpm * 2.0 * core::f64::consts::PI / 60.0;
            let mut rr = RapierRotor::new(&p, w, dt, 0.0, [10e-6, -5e-6], [2e-3, 1e-3]).unwrap();
            let model = rotor_model(&p, w, 1.0, -k).unwrap();
            let d = zoh(&model.lti, dt).unwrap();
            let mut x =
                DVector::from_iterator(8, rr.displacements().into_iter().chain(rr.velocities()));
            let (mut worst, mut peak) = (0.0f64, 0.0f64);
            for _ in 0..(0.1 / dt) as usize {
                let s = rr.displacements();
                rr.step([-k * s[0], -k * s[1], -k * s[2], -k * s[3]]);
                x = d.a() * &x;
                let s = rr.displacements();
                for i in 0..4 {
                    worst = worst.max((s[i] - x[i]).abs());
                    peak = peak.max(x[i].abs());
                }
            }
            eprintln!("{rpm} rpm: deviation {:.3} % of peak", 100.0 * worst / peak);
            assert!(
                worst <= 0.01 * peak,
                "{rpm} rpm: deviation {worst:e} of peak {peak:e}"
            );
            assert!((rr.spin() - w).abs() <= 1e-6 * w.max(1.0));
        }
    }
}
