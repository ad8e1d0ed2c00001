//! Settings of the 4-DOF AMB rotor plant: the rotor, the four electromagnet
//! pairs, current loops, sensors, backup bearings, spin drive and loads.

use amb_core::model::ContinuousLti;
use amb_core::{validate, CoreError, Result};

use super::linear::{rotor_model, RotorModel};
use super::params::RotorParams;
use super::runout::RunoutHarmonic;
use crate::one_dof::{CurrentLoopParams, OneDofParams, SensorParams};
use crate::schedule::Schedule;

/// Names of the four bearing axes, in the order used everywhere (inputs,
/// outputs, forces): `x_A, x_B, y_A, y_B`.
pub const AXES: [&str; 4] = ["xA", "xB", "yA", "yB"];

/// The commanded spin speed: `start` until `ramp_start`, a linear ramp to
/// `end` at `ramp_end`, then `end` (all in \[rad/s\] and \[s\]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpinProfile {
    /// Speed before the ramp \[rad/s\].
    pub start: f64,
    /// Speed after the ramp \[rad/s\].
    pub end: f64,
    /// Ramp start time \[s\].
    pub ramp_start: f64,
    /// Ramp end time \[s\].
    pub ramp_end: f64,
}

impl SpinProfile {
    /// A constant speed \[rad/s\].
    pub fn constant(speed: f64) -> Self {
        Self {
            start: speed,
            end: speed,
            ramp_start: 0.0,
            ramp_end: 0.0,
        }
    }

    /// The commanded speed at `t` \[s\] \[rad/s\].
    #[inline]
    pub fn at(&self, t: f64) -> f64 {
        if t <= self.ramp_start {
            self.start
        } else if t >= self.ramp_end {
            self.end
        } else {
            let s = (t - self.ramp_start) / (self.ramp_end - self.ramp_start);
            self.start + s * (self.end - self.start)
        }
    }

    fn validate(&self) -> Result<()> {
        validate::finite_value("spin profile start speed [rad/s]", self.start)?;
        validate::finite_value("spin profile end speed [rad/s]", self.end)?;
        validate::finite_value("spin profile ramp start [s]", self.ramp_start)?;
        validate::finite_value("spin profile ramp end [s]", self.ramp_end)?;
        if self.ramp_end < self.ramp_start {
            return Err(CoreError::InvalidParameter {
                what: "spin profile ramp end [s]",
                value: self.ramp_end,
                rule: "must not be before the ramp start",
            });
        }
        Ok(())
    }
}

/// The spin drive: a speed loop `tau = sat(I_p k_w (Omega_cmd - Omega))`
/// about the rotor's axis (a motor with a torque limit).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct SpinDrive {
    /// Commanded speed.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub command: SpinProfile,
    /// Speed-loop bandwidth `k_w` \[1/s\].
    pub bandwidth: f64,
    /// Torque limit \[N m\].
    pub max_torque: f64,
}

impl Default for SpinDrive {
    fn default() -> Self {
        Self {
            command: SpinProfile::constant(0.0),
            bandwidth: 50.0,
            max_torque: 20.0,
        }
    }
}

/// The backup (touchdown) bearings at A and B: a radial clearance and a
/// stiff, damped, frictionless contact beyond it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct BackupBearing {
    /// Radial clearance \[m\] (default 0.3 mm, half the magnetic air gap).
    pub clearance: f64,
    /// Contact stiffness \[N/m\].
    pub stiffness: f64,
    /// Contact damping \[N s/m\].
    pub damping: f64,
}

impl Default for BackupBearing {
    fn default() -> Self {
        Self {
            clearance: 0.3e-3,
            stiffness: 5e7,
            damping: 1.2e4,
        }
    }
}

/// The electromagnet pair used at each of the four bearing axes: the
/// paper's electromagnet (Table 1: `n`, `S`, `q0`, `R`, `L0`, `alpha`, `k_m`)
/// run at a bias of 2 A instead of 0.5 A.
///
/// Sizing: the default rotor weighs `m g` = 6.38 kg x 9.81 m/s^2 = 62.6 N,
/// 31.3 N per bearing (`a = b`). At `i0` = 2 A eq (2) linearises to
/// `k_i = 4 Gamma cos(alpha) i0 / q0^2` = 54.8 N/A and
/// `k_q = 4 Gamma cos(alpha) i0^2 / q0^3` = 1.83e5 N/m, so the weight share
/// needs a control current of 31.3 / 54.8 = 0.57 A, 29 % of the bias. The
/// flux density at bias, `B = mu0 n i0 / (2 q0)` = 0.30 T (0.89 T at 6 A),
/// stays below the saturation of electrical steel (about 1.5 T).
///
/// The plant uses `pole_area`, `nominal_gap`, `turns`, `coil_resistance`,
/// `coil_inductance`, `back_emf_factor`, `bias_current`, `pole_angle` and
/// `mu0`; `mass`, `force_current_factor` and `negative_stiffness` are the
/// nominal-model values of one axis (the rigid body supplies the inertia).
pub fn rotor_actuator(rotor: &RotorParams) -> OneDofParams {
    let mut p = OneDofParams {
        bias_current: 2.0,
        mass: rotor.bearing_mass_shares()[0],
        ..OneDofParams::default()
    };
    let (ki, kq) = p.linearised_factors(p.bias_current);
    p.force_current_factor = ki;
    p.negative_stiffness = kq;
    p
}

/// Everything the 4-DOF AMB rotor simulation needs besides the controller.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct RotorAmbConfig {
    /// The rotor's geometry.
    pub rotor: RotorParams,
    /// The electromagnet pair of every axis (see [`rotor_actuator`]).
    pub actuator: OneDofParams,
    /// The eight PI current loops (two per axis).
    pub current_loop: CurrentLoopParams,
    /// The four displacement sensors, in the bearing planes (collocated);
    /// channel `k` uses seed `seed + k`.
    pub sensor: SensorParams,
    /// Current-loop periods per rapier step (default 2: 100 us at 20 kHz).
    pub physics_step_periods: usize,
    /// Fewest rapier solver iterations (its internal substeps) per physics
    /// step (default 8: 12.5 us substeps).
    pub solver_iterations: usize,
    /// Largest spin angle per substep \[rad\]: at speed the substeps are
    /// increased so that `Omega h_sub <= max_substep_spin_angle` (default
    /// 0.01 rad: 32 substeps of 3.1 us at 30,000 rpm). rapier's integrator
    /// is first order in the substep, and the gyroscopic whirl of a
    /// lightly damped loop needs the small substep; at rest the coarse one
    /// is as good. The tests of `amb-rig` compare with a fine fixed step.
    pub max_substep_spin_angle: f64,
    /// Gravity along `-y` \[m/s^2\] (a horizontal rotor).
    pub gravity: f64,
    /// Backup bearings.
    pub backup: BackupBearing,
    /// Spin drive.
    pub spin: SpinDrive,
    /// Static unbalance: centre of mass this far off the geometric axis \[m\]
    /// (ISO 1940 grade G 2.5 at 30,000 rpm: `e = 2.5 mm/s / Omega` = 0.8 um).
    pub unbalance_eccentricity: f64,
    /// Back-EMF in the coils.
    pub back_emf: bool,
    /// Sensor runout, turning with the rotor (`[[rotor.plant.runout]]`;
    /// none by default): each component adds `a cos(h theta + phi)` to a
    /// sensor's reading ([`super::runout`]).
    pub runout: Vec<RunoutHarmonic>,
    /// External loads at the bearings `[F_xA, F_xB, F_yA, F_yB]` \[N\].
    #[cfg_attr(feature = "serde", serde(skip))]
    pub external_force: [Schedule; 4],
    /// Initial position of the geometric axis `[x, y]` \[m\] (both bearings
    /// at that offset; `[0, -clearance]` rests on the backup bearings).
    #[cfg_attr(feature = "serde", serde(skip))]
    pub initial_offset: [f64; 2],
}

impl Default for RotorAmbConfig {
    fn default() -> Self {
        let rotor = RotorParams::default();
        Self {
            actuator: rotor_actuator(&rotor),
            rotor,
            current_loop: CurrentLoopParams::default(),
            sensor: SensorParams::default(),
            physics_step_periods: 2,
            solver_iterations: 8,
            max_substep_spin_angle: 0.01,
            gravity: 9.81,
            backup: BackupBearing::default(),
            spin: SpinDrive::default(),
            unbalance_eccentricity: 0.8e-6,
            back_emf: true,
            runout: Vec::new(),
            external_force: Default::default(),
            initial_offset: [0.0, 0.0],
        }
    }
}

impl RotorAmbConfig {
    /// Checks every value; the error names the parameter and the rule.
    pub fn validate(&self) -> Result<()> {
        self.rotor.validate()?;
        self.actuator.validate()?;
        self.current_loop.validate()?;
        self.current_loop
            .check_discrete(&self.actuator, self.tau_i(), 1)?;
        self.sensor.validate()?;
        if !(1..=100).contains(&self.physics_step_periods) {
            return Err(CoreError::InvalidParameter {
                what: "current-loop periods per physics step",
                value: self.physics_step_periods as f64,
                rule: "must be in 1..=100",
            });
        }
        if !(1..=super::plant::MAX_SUBSTEPS).contains(&self.solver_iterations) {
            return Err(CoreError::InvalidParameter {
                what: "rapier solver iterations",
                value: self.solver_iterations as f64,
                rule: "must be in 1..=256",
            });
        }
        validate::positive(
            "largest spin angle per substep [rad]",
            self.max_substep_spin_angle,
        )?;
        validate::non_negative("gravity [m/s^2]", self.gravity)?;
        let b = &self.backup;
        validate::positive("backup bearing clearance [m]", b.clearance)?;
        if b.clearance >= self.actuator.nominal_gap {
            return Err(CoreError::InvalidParameter {
                what: "backup bearing clearance [m]",
                value: b.clearance,
                rule: "must be smaller than the magnetic air gap q0",
            });
        }
        validate::positive("backup bearing contact stiffness [N/m]", b.stiffness)?;
        validate::non_negative("backup bearing contact damping [N s/m]", b.damping)?;
        self.spin.command.validate()?;
        validate::positive("spin drive bandwidth [1/s]", self.spin.bandwidth)?;
        validate::positive("spin drive torque limit [N m]", self.spin.max_torque)?;
        validate::non_negative("unbalance eccentricity [m]", self.unbalance_eccentricity)?;
        if self.unbalance_eccentricity >= b.clearance {
            return Err(CoreError::InvalidParameter {
                what: "unbalance eccentricity [m]",
                value: self.unbalance_eccentricity,
                rule: "must be smaller than the backup clearance (the centre of mass lies inside the rotor's journal)",
            });
        }
        super::runout::validate_runout(&self.runout, b.clearance)?;
        let [x, y] = self.initial_offset;
        if !(x.is_finite() && y.is_finite() && x.hypot(y) <= b.clearance) {
            return Err(CoreError::InvalidParameter {
                what: "initial offset [m]",
                value: x.hypot(y),
                rule: "must be finite and within the backup clearance",
            });
        }
        Ok(())
    }

    /// Integral time of the current loops \[s\] (`L0 / R` unless set).
    pub fn tau_i(&self) -> f64 {
        self.current_loop
            .tau_i
            .unwrap_or(self.actuator.coil_inductance / self.actuator.coil_resistance)
    }

    /// The static bearing loads of gravity `[F_yA, F_yB]` \[N\] (negative:
    /// downwards): `-m g b / (a + b)` and `-m g a / (a + b)`.
    pub fn gravity_shares(&self) -> [f64; 2] {
        self.rotor.bearing_mass_shares().map(|m| -m * self.gravity)
    }

    /// The single-axis model parameters of each bearing axis
    /// `[x_A, x_B, y_A, y_B]` ([`AXES`](super::AXES)): the electromagnet
    /// [`actuator`](Self::actuator) (its `k_i`, `k_q`) on the axis's static
    /// mass share ([`RotorParams::bearing_mass_shares`]). The decentralised
    /// design uses these, blind to the coupling.
    pub fn axis_params(&self) -> [OneDofParams; 4] {
        let shares = self.rotor.bearing_mass_shares();
        core::array::from_fn(|k| OneDofParams {
            mass: shares[k % 2],
            ..self.actuator
        })
    }

    /// Time constant of a closed current loop \[s\]: the PI loop with integral
    /// time `L0 / R` cancels the coil's pole, leaving
    /// `i / i_ref = 1 / (tau s + 1)` with `tau = L0 / K_p` (0.105 ms for the
    /// default coil and gain; the controller period is 0.2 ms).
    pub fn current_loop_lag(&self) -> f64 {
        self.actuator.coil_inductance / self.current_loop.kp
    }

    /// [`model_at`](Self::model_at) with the current loops: the four coil
    /// currents follow the references with the lag
    /// [`current_loop_lag`](Self::current_loop_lag)
    /// ([`ContinuousLti::with_input_lag`]); states
    /// `[s; ds/dt; i]` \[m, m/s, A\] (12), inputs the current references
    /// \[A\], outputs the bearing displacements, disturbances the bearing
    /// forces \[N\].
    pub fn model_with_current_loops_at(&self, omega: f64) -> Result<ContinuousLti> {
        self.model_at(omega)?
            .lti
            .with_input_lag(self.current_loop_lag())
    }

    /// The nominal linear model at spin speed `omega` \[rad/s\]: the 4-DOF
    /// rigid-rotor equations in bearing coordinates with every axis's
    /// linearised actuator (`k_i`, `k_q` of [`actuator`](Self::actuator)).
    pub fn model_at(&self, omega: f64) -> Result<RotorModel> {
        rotor_model(
            &self.rotor,
            omega,
            self.actuator.force_current_factor,
            self.actuator.negative_stiffness,
        )
    }
}
