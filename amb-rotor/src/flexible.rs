//! The finite-element rotor's two centralised designs: OF-MPCs on the
//! current-loop-lagged model in bearing coordinates with the sensors where
//! they are, scheduled on a speed grid like the rigid rotor's centralised
//! controller; they differ in the prediction model:
//!
//! * [`FlexDesign::RigidModel`]: the rigid-body modes only (the 4-DOF
//!   model, its outputs at the sensor planes), blind to the bending modes;
//! * [`FlexDesign::FlexibleModel`]: the rigid-body modes and the first
//!   [`FlexibleSpec::model_bending_modes`] bending modes of each plane
//!   ([`ModalRotor::bearing_lti`]), so that the predictions, the Kalman
//!   filter and the cost see them, with a weight on the bending rates that
//!   damps them.

use amb_core::model::ContinuousLti;
use amb_mpc::{ActiveSetOfMpc, Formulation, MpcError, OfMpcDesign, OfMpcSpec, Scheduled};
use amb_plants::flexible::reduction::ModalRotor;
use amb_plants::flexible::{FeRotor, FlexibleAmbConfig};
use amb_plants::rotor::RotorAmbConfig;

use crate::error::RotorError;
use crate::spec::RotorControlSpec;
use crate::synchronous::{SpeedFollowing, SynchronousMode, SynchronousSpec};

/// How many bending modes the flexible plant and the flexible design keep,
/// and the design's weights on them.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct FlexibleSpec {
    /// Bending modes per plane in the plant and in the analysis' plant
    /// model (default 4).
    pub plant_bending_modes: usize,
    /// Bending modes per plane in the flexible design's model (default 2:
    /// the ones below the Nyquist frequency of the 0.2 ms period).
    pub model_bending_modes: usize,
    /// State weights on each bending mode's amplitude and its rate
    /// `[b, b']` (default `[0, 5e3]`, in `1/m^2`, `s^2/m^2`: damping, no
    /// stiffness).
    pub q_bending: [f64; 2],
    /// Process-noise variances on them `[b, b']` (default `[1e-12, 1e-3]`
    /// in `m^2`, `(m/s)^2`). More (a faster filter) damps the bending modes
    /// more in the linear loop but passes more sensor noise to the
    /// currents: at `1e-1` the rotor no longer lifts off cleanly.
    pub w_bending: [f64; 2],
    /// Process-noise variance of the disturbance forces \[N^2\] (default
    /// 100; the centralised rigid design's 1 leaves a slow pole, 87 ms,
    /// between the static bending and the load estimate).
    pub w_disturbance: f64,
    /// Speed band \[rpm\] in which the flexible design's unbalance
    /// compensation is bypassed ([`SynchronousSpec::bypass_rpm`], default
    /// `[13500, 16500]`): the outboard sensors' transmission zero for the
    /// bearing forces at 1x near 15,000 rpm, where the 1x states are not
    /// detectable (14,900-15,100 rpm) or their estimator poles damped
    /// less than 2 % (13,750-16,250 rpm at the default noise); the edges
    /// are midpoints of the default grid.
    pub synchronous_bypass_rpm: [f64; 2],
    /// Upper bound on the oscillators' process noise of the flexible
    /// design \[N^2\] ([`SynchronousSpec::w_max`], default 3000, reached at
    /// 11,700 rpm): uncapped, the noise the 1x states let into the
    /// currents above 25,000 rpm saturates the 24 V H-bridges, and the
    /// rotor drifts at 10-100 Hz into the backup bearings.
    pub synchronous_w_max: f64,
}

impl Default for FlexibleSpec {
    fn default() -> Self {
        Self {
            plant_bending_modes: 4,
            model_bending_modes: 2,
            q_bending: [0.0, 5e3],
            w_bending: [1e-12, 1e-3],
            w_disturbance: 100.0,
            synchronous_bypass_rpm: [13_500.0, 16_500.0],
            synchronous_w_max: 3000.0,
        }
    }
}

/// The two designs run on the flexible rotor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlexDesign {
    /// Rigid-body modes only.
    RigidModel,
    /// Rigid-body modes and `model_bending_modes` bending modes.
    FlexibleModel,
}

impl FlexDesign {
    /// Both, in report order.
    pub const ALL: [FlexDesign; 2] = [FlexDesign::RigidModel, FlexDesign::FlexibleModel];

    /// The name in JSON, file names and plots.
    pub fn name(self) -> &'static str {
        match self {
            Self::RigidModel => "rigid-model",
            Self::FlexibleModel => "flexible-model",
        }
    }

    /// Bending modes per plane in this design's model.
    pub fn bending_modes(self, spec: &FlexibleSpec) -> usize {
        match self {
            Self::RigidModel => 0,
            Self::FlexibleModel => spec.model_bending_modes,
        }
    }
}

impl RotorControlSpec {
    /// The flexible plant: `rigid` (loads, spin, start) with this spec's
    /// shaft and [`FlexibleSpec::plant_bending_modes`].
    pub fn flexible_plant(&self, rigid: RotorAmbConfig) -> FlexibleAmbConfig {
        FlexibleAmbConfig {
            rigid,
            shaft: self.shaft,
            bending_modes: self.flexible.plant_bending_modes,
        }
    }

    /// The finite-element rotor of this spec (the plant's geometry, the
    /// spec's shaft).
    pub fn fe_rotor(&self) -> Result<FeRotor, RotorError> {
        Ok(FeRotor::new(&self.plant.rotor, &self.shaft)?)
    }

    /// The rotor's modal model with `bending` bending modes per plane and
    /// the shaft's material damping.
    pub fn modal(&self, bending: usize) -> Result<ModalRotor, RotorError> {
        let fe = self.fe_rotor()?;
        let s = &self.shaft;
        Ok(ModalRotor::new(
            &fe,
            bending,
            s.mass_damping,
            s.stiffness_damping,
        )?)
    }

    /// The model with the current loops the designs and the analysis use:
    /// `m` at `omega` \[rad/s\] in bearing coordinates, lagged by the
    /// current loops.
    pub fn lagged(&self, m: &ModalRotor, omega: f64) -> Result<ContinuousLti, RotorError> {
        let p = &self.plant.actuator;
        Ok(
            m.bearing_lti(omega, p.force_current_factor, p.negative_stiffness)?
                .with_input_lag(self.plant.current_loop_lag())?,
        )
    }

    /// The spec of a model with `bending` modes a plane: the centralised
    /// per-axis weights on `s, v, i` (its current-loop model), the bending
    /// weights on `b, b'` and the disturbance noise of [`FlexibleSpec`].
    fn flexible_spec(&self, bending: usize) -> OfMpcSpec {
        let c = &self.centralised;
        let fc = &self.flexible;
        let (qs, qv, qi) = (c.q[0], c.q[1], c.q.get(2).copied().unwrap_or(0.0));
        let (ws, wv) = (c.w[0], c.w[1]);
        let wi = if c.w.len() == 4 { c.w[2] } else { 1e-6 };
        let wd = fc.w_disturbance;
        let rep = |v: f64, n: usize| std::iter::repeat_n(v, n);
        let b = 2 * bending;
        let q = rep(qs, 4)
            .chain(rep(fc.q_bending[0], b))
            .chain(rep(qv, 4))
            .chain(rep(fc.q_bending[1], b))
            .chain(rep(qi, 4))
            .collect();
        let w = rep(ws, 4)
            .chain(rep(fc.w_bending[0], b))
            .chain(rep(wv, 4))
            .chain(rep(fc.w_bending[1], b))
            .chain(rep(wi, 4))
            .chain(rep(wd, 4))
            .collect();
        OfMpcSpec {
            q,
            w,
            ..self.axis.clone()
        }
    }

    /// `base` with the flexible design's bypass band and process-noise
    /// bound ([`FlexibleSpec::synchronous_bypass_rpm`],
    /// [`FlexibleSpec::synchronous_w_max`]) in place of its own.
    pub fn flexible_synchronous_spec(&self, base: &SynchronousSpec) -> SynchronousSpec {
        SynchronousSpec {
            bypass_rpm: vec![self.flexible.synchronous_bypass_rpm],
            w_max: Some(self.flexible.synchronous_w_max),
            ..base.clone()
        }
    }

    /// The designs of `which`, one per grid speed.
    pub fn flexible_designs(&self, which: FlexDesign) -> Result<Vec<OfMpcDesign>, RotorError> {
        self.flexible_synchronous_designs(which, &SynchronousSpec::default())
    }

    /// The designs of `which` with the harmonic states of `synchronous`
    /// (as [`RotorControlSpec::synchronous`] adds them to the rigid
    /// rotor's), one per grid speed; its mode off: [`flexible_designs`](Self::flexible_designs).
    /// Force-free is refused: its regulated force needs the displacements
    /// at the actuators, which the flexible model's outputs (at the
    /// sensors) are not.
    pub fn flexible_synchronous_designs(
        &self,
        which: FlexDesign,
        synchronous: &SynchronousSpec,
    ) -> Result<Vec<OfMpcDesign>, RotorError> {
        let m = self.modal(which.bending_modes(&self.flexible))?;
        self.speed_grid()
            .iter()
            .map(|&w| self.flexible_synchronous_design_on(&m, which, synchronous, w))
            .collect()
    }

    /// One design of [`flexible_synchronous_designs`](Self::flexible_synchronous_designs)
    /// at `omega` \[rad/s\] (designed, and its oscillators, at that speed).
    pub fn flexible_synchronous_design(
        &self,
        which: FlexDesign,
        synchronous: &SynchronousSpec,
        omega: f64,
    ) -> Result<OfMpcDesign, RotorError> {
        let m = self.modal(which.bending_modes(&self.flexible))?;
        self.flexible_synchronous_design_on(&m, which, synchronous, omega)
    }

    fn flexible_synchronous_design_on(
        &self,
        m: &ModalRotor,
        which: FlexDesign,
        synchronous: &SynchronousSpec,
        omega: f64,
    ) -> Result<OfMpcDesign, RotorError> {
        if synchronous.mode == SynchronousMode::ForceFree {
            return Err(MpcError::Unsupported(
                "force-free on the finite-element rotor's designs (its regulated bearing force needs the actuator-plane displacements; use current-free or centring)",
            )
            .into());
        }
        synchronous.check_orders(omega)?;
        synchronous.check_bypass()?;
        let spec = OfMpcSpec {
            harmonic: synchronous.harmonic(self, omega),
            ..self.flexible_spec(which.bending_modes(&self.flexible))
        };
        Ok(spec.design(
            &self.lagged(m, omega)?,
            self.plant.actuator.nominal_gap,
            Formulation::OffsetFree,
        )?)
    }

    /// The scheduled controller of `which` with the unbalance compensation
    /// (or runout rejection) of `synchronous`, its oscillators following
    /// the measured speed.
    pub fn flexible_synchronous(
        &self,
        which: FlexDesign,
        synchronous: &SynchronousSpec,
    ) -> Result<SpeedFollowing<Scheduled<ActiveSetOfMpc>>, RotorError> {
        let ctl = self
            .flexible_synchronous_designs(which, synchronous)?
            .iter()
            .map(OfMpcDesign::controller)
            .collect::<Result<Vec<_>, _>>()?;
        let grid = self.speed_grid();
        Ok(SpeedFollowing::new(
            Scheduled::new(grid.clone(), ctl)?,
            synchronous.clone(),
            &grid,
        ))
    }

    /// The scheduled controller of `which` (one design per grid speed).
    pub fn flexible_controller(
        &self,
        which: FlexDesign,
    ) -> Result<Scheduled<ActiveSetOfMpc>, RotorError> {
        let ctl = self
            .flexible_designs(which)?
            .iter()
            .map(OfMpcDesign::controller)
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Scheduled::new(self.speed_grid(), ctl)?)
    }
}
