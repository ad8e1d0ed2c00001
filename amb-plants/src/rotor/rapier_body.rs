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
    steps: u64,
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
    /// A rotor spinning at `omega` \[rad/s\] about `z`, geometric axis at
    /// `offset = [x, y]` \[m\], transverse angular velocity `tilt_rate =
    /// \[w_x, w_y\]` \[rad/s\], physics step `dt` \[s\], gravity `g` \[m/s^2\]
    /// along `-y`, centre of mass `eccentricity` \[m\] off the geometric axis
    /// (along the body's `x`: a static unbalance `m e`).
    pub fn new(
        p: &RotorParams,
        omega: f64,
        dt: f64,
        g: f64,
        offset: [f64; 2],
        tilt_rate: [f64; 2],
        eccentricity: f64,
    ) -> Result<Self> {
        p.validate()?;
        amb_core::validate::positive("physics step dt [s]", dt)?;
        for (what, v) in [
            ("spin speed [rad/s]", omega),
            ("gravity [m/s^2]", g),
            ("initial offset x [m]", offset[0]),
            ("initial offset y [m]", offset[1]),
            ("initial tilt rate [rad/s]", tilt_rate[0]),
            ("initial tilt rate [rad/s]", tilt_rate[1]),
            ("unbalance eccentricity [m]", eccentricity),
        ] {
            amb_core::validate::finite_value(what, v)?;
        }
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
            .additional_mass_properties(MassProperties::new(
                Vector::new(eccentricity, 0.0, 0.0),
                p.mass(),
                inertia,
            ))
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
            steps: 0,
        })
    }

    fn points(&self) -> [Vector; 2] {
        let pose = self.world.bodies[self.body].position();
        [
            pose.transform_point(Vector::new(0.0, 0.0, self.a)),
            pose.transform_point(Vector::new(0.0, 0.0, -self.b)),
        ]
    }

    /// Sets rapier's solver iterations per step (its internal substeps, 4
    /// unless set; at least 1). rapier's cost is mostly per step, not per
    /// substep: long steps with many substeps are cheap accuracy.
    pub fn with_solver_iterations(mut self, n: usize) -> Self {
        self.set_solver_iterations(n);
        self
    }

    /// Sets rapier's solver iterations (substeps) from the next step on
    /// (at least 1).
    pub fn set_solver_iterations(&mut self, n: usize) {
        self.world.integration_parameters.num_solver_iterations = n.max(1);
    }

    /// The physics step \[s\].
    pub fn dt(&self) -> f64 {
        self.world.integration_parameters.dt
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

    fn axis(&self) -> Vector {
        self.world.bodies[self.body].position().rotation * Vector::Z
    }

    /// The rotor's angle of rotation \[rad\] in `(-pi, pi]`: the direction of
    /// its body `x` (the unbalance's) in the bearing plane, `atan2` of its
    /// world `y` and `x` components (exact for an untilted rotor, the
    /// tilt's second order off otherwise).
    pub fn spin_angle(&self) -> f64 {
        let bx = self.world.bodies[self.body].position().rotation * Vector::X;
        bx.y.atan2(bx.x)
    }

    /// Spin rate about the rotor's own axis \[rad/s\].
    pub fn spin(&self) -> f64 {
        self.world.bodies[self.body].angvel().dot(self.axis())
    }

    /// Simulated time \[s\] (steps taken times `dt`).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.world.integration_parameters.dt
    }

    /// One physics step with the bearing forces `[F_xA, F_xB, F_yA, F_yB]` \[N\].
    pub fn step(&mut self, f: [f64; 4]) {
        self.step_with_torque(f, 0.0);
    }

    /// One physics step with the bearing forces `[F_xA, F_xB, F_yA, F_yB]`
    /// \[N\] and a drive torque about the rotor's axis \[N m\].
    pub fn step_with_torque(&mut self, f: [f64; 4], drive_torque: f64) {
        let [pa, pb] = self.points();
        let axis = self.axis();
        let rb = &mut self.world.bodies[self.body];
        // rapier accumulates user forces and torques until reset: both, every step
        rb.reset_forces(true);
        rb.reset_torques(true);
        rb.add_force_at_point(Vector::new(f[0], f[2], 0.0), pa, true);
        rb.add_force_at_point(Vector::new(f[1], f[3], 0.0), pb, true);
        rb.add_torque(axis * drive_torque, true);
        self.world.step();
        self.steps += 1;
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
        let k = 2e5;
        // 2.5 us steps with rapier's 4 substeps (the AMB plant's default
        // of 100 us with 8 substeps is checked in closed loop, in amb-rig)
        for (rpm, dt, iterations) in [
            (0.0, 2.5e-6, 4),
            (10_000.0, 2.5e-6, 4),
            (30_000.0, 2.5e-6, 4),
        ] {
            let w = rpm * 2.0 * core::f64::consts::PI / 60.0;
            let mut rr = RapierRotor::new(&p, w, dt, 0.0, [10e-6, -5e-6], [2e-3, 1e-3], 0.0)
                .unwrap()
                .with_solver_iterations(iterations);
            let model = rotor_model(&p, w, 1.0, -k).unwrap();
            let d = zoh(&model.lti, dt).unwrap();
            let mut x =
                DVector::from_iterator(8, rr.displacements().into_iter().chain(rr.velocities()));
            let (mut worst, mut peak) = (0.0f64, 0.0f64);
            for _ in 0..(0.1 / dt) as usize {
                // the spring force at the step's predicted midpoint (as the
                // AMB plant evaluates its forces)
                let (s, v) = (rr.displacements(), rr.velocities());
                let f: [f64; 4] = core::array::from_fn(|i| -k * (s[i] + 0.5 * dt * v[i]));
                rr.step(f);
                x = d.a() * &x;
                let s = rr.displacements();
                for i in 0..4 {
                    worst = worst.max((s[i] - x[i]).abs());
                    peak = peak.max(x[i].abs());
                }
            }
            eprintln!(
                "{rpm} rpm, dt {dt:e} s, {iterations} substeps: deviation {:.3} % of peak",
                100.0 * worst / peak
            );
            assert!(
                worst <= 0.01 * peak,
                "{rpm} rpm: deviation {worst:e} of peak {peak:e}"
            );
            assert!((rr.spin() - w).abs() <= 1e-6 * w.max(1.0));
        }
    }

    /// The frequency \[rad/s\] of the largest spectral peak of the complex
    /// signal `z` (sampled every `dt`) within `[lo, hi]` (negative:
    /// clockwise whirl), by a Hann-windowed DFT on a fine grid.
    fn peak_frequency(z: &[(f64, f64)], dt: f64, lo: f64, hi: f64) -> f64 {
        let n = z.len();
        let window =
            |k: usize| 0.5 - 0.5 * (2.0 * core::f64::consts::PI * k as f64 / n as f64).cos();
        let power = |w: f64| {
            let (mut re, mut im) = (0.0, 0.0);
            for (k, &(x, y)) in z.iter().enumerate() {
                let (s, c) = (-w * k as f64 * dt).sin_cos();
                let h = window(k);
                re += h * (x * c - y * s);
                im += h * (x * s + y * c);
            }
            re * re + im * im
        };
        let grid = 400;
        let (mut best, mut best_p) = (lo, f64::MIN);
        for i in 0..=grid {
            let w = lo + (hi - lo) * i as f64 / grid as f64;
            let p = power(w);
            if p > best_p {
                (best, best_p) = (w, p);
            }
        }
        // golden-section refinement around the grid maximum
        let step = (hi - lo) / grid as f64;
        let (mut a, mut b) = (best - step, best + step);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..40 {
            let (c, d) = (b - g * (b - a), a + g * (b - a));
            if power(c) > power(d) {
                b = d;
            } else {
                a = c;
            }
        }
        0.5 * (a + b)
    }

    /// On ideal springs `k` at both bearings, rapier's rotor whirls at the
    /// eigenvalue frequencies of the analytic model: translational at
    /// `+-sqrt(2k/m)`, conical forward (with the spin) and backward (against
    /// it), at 0, 10,000 and 30,000 rpm, within 1 %.
    #[test]
    fn rapier_whirl_frequencies_match_the_eigenvalues() {
        let p = RotorParams::default();
        let (k, dt, steps) = (2e6, 5e-6, 40_000);
        for rpm in [0.0, 10_000.0, 30_000.0] {
            let w = rpm * 2.0 * core::f64::consts::PI / 60.0;
            let model = rotor_model(&p, w, 1.0, -k).unwrap();
            let eig: Vec<f64> = amb_core::structure::eigenvalues(model.lti.a())
                .unwrap()
                .iter()
                .filter(|l| l.im > 0.0)
                .map(|l| l.im)
                .collect();
            // translational excitation: an offset; conical: a tilt rate
            let mut trans =
                RapierRotor::new(&p, w, dt, 0.0, [10e-6, 4e-6], [0.0, 0.0], 0.0).unwrap();
            let mut conic =
                RapierRotor::new(&p, w, dt, 0.0, [0.0, 0.0], [2e-3, 1e-3], 0.0).unwrap();
            let (mut zt, mut zc) = (Vec::with_capacity(steps), Vec::with_capacity(steps));
            // recorded every 4th step (20 us: far above the whirl frequencies)
            let dt_rec = 4.0 * dt;
            for n in 0..steps {
                for (rr, z, sign) in [(&mut trans, &mut zt, 1.0), (&mut conic, &mut zc, -1.0)] {
                    let s = rr.displacements();
                    rr.step([-k * s[0], -k * s[1], -k * s[2], -k * s[3]]);
                    let s = rr.displacements();
                    if n % 4 == 0 {
                        // x_A +- x_B + i (y_A +- y_B)
                        z.push((s[0] + sign * s[1], s[2] + sign * s[3]));
                    }
                }
            }
            let wt = (2.0 * k / p.mass()).sqrt();
            let (ip, it) = (p.polar_inertia(), p.transverse_inertia());
            let root = ((ip * w).powi(2) + 8.0 * it * k * p.a * p.a).sqrt();
            let (fw, bw) = ((ip * w + root) / (2.0 * it), (-ip * w + root) / (2.0 * it));
            let measured = [
                (
                    "translational",
                    peak_frequency(&zt, dt_rec, 0.5 * wt, 1.5 * wt),
                    wt,
                ),
                (
                    "forward",
                    peak_frequency(&zc, dt_rec, 0.7 * fw, 1.3 * fw),
                    fw,
                ),
                (
                    "backward",
                    -peak_frequency(&zc, dt_rec, -1.3 * bw, -0.7 * bw),
                    bw,
                ),
            ];
            for (name, got, want) in measured {
                // the analytic frequency must be an eigenvalue of the model
                assert!(
                    eig.iter().any(|e| (e - want).abs() < 1e-6 * want),
                    "{eig:?}"
                );
                eprintln!("{rpm} rpm {name}: rapier {got:.2} rad/s, eigenvalue {want:.2} rad/s");
                assert!(
                    (got - want).abs() <= 0.01 * want,
                    "{rpm} rpm {name}: rapier {got} rad/s vs eigenvalue {want} rad/s"
                );
            }
        }
    }
}
