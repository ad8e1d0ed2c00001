//! Everything the rotor's controller designs need, in one typed spec.

use amb_mpc::{ActiveSetOfMpc, MpcError, OfMpcDesign, OfMpcSpec, PerAxis, Scheduled};
use amb_plants::flexible::FlexibleShaft;
use amb_plants::rotor::RotorAmbConfig;

use amb_core::traits::Control;

use crate::architecture::Architecture;
use crate::centralised::CentralisedSpec;
use crate::flexible::FlexibleSpec;
use crate::speed::rpm_to_rad_s;

/// The rotor's controller designs: the plant they are made for, one axis's
/// design spec (the decentralised weights, and `Ts`, `N`, `r`, `v`, the
/// bound and the estimator form of every design), the coupled design's
/// model and weights, the speed grid of the scheduled designs, and the
/// shaft and bending-mode choices of the flexible rotor's designs.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorControlSpec {
    /// The rotor plant (its linear models at speed are the design models).
    pub plant: RotorAmbConfig,
    /// One axis's spec: the decentralised controllers' weights and the
    /// common design choices (`ts` \[s\], `horizon`, `r`, `v`, `u_max` \[A\],
    /// `form`).
    pub axis: OfMpcSpec,
    /// The coupled design's model and per-axis weights.
    pub centralised: CentralisedSpec,
    /// Speeds of the scheduled designs' grid \[rpm\], strictly increasing.
    pub speed_grid_rpm: Vec<f64>,
    /// The shaft as a finite-element model (the flexible designs).
    pub shaft: FlexibleShaft,
    /// Bending modes and their weights (the flexible designs).
    pub flexible: FlexibleSpec,
}

impl Default for RotorControlSpec {
    /// The default rotor with the paper's weights per axis, a 4 A bound and
    /// a 1000 rpm grid up to 30,000 rpm.
    fn default() -> Self {
        Self {
            plant: RotorAmbConfig::default(),
            axis: OfMpcSpec {
                u_max: 4.0,
                ..OfMpcSpec::default()
            },
            centralised: CentralisedSpec::default(),
            speed_grid_rpm: (0..=30).map(|k| 1000.0 * k as f64).collect(),
            shaft: FlexibleShaft::default(),
            flexible: FlexibleSpec::default(),
        }
    }
}

impl RotorControlSpec {
    /// The controller period \[s\].
    pub fn ts(&self) -> f64 {
        self.axis.ts
    }

    /// The speed grid \[rad/s\].
    pub fn speed_grid(&self) -> Vec<f64> {
        self.speed_grid_rpm
            .iter()
            .map(|&s| rpm_to_rad_s(s))
            .collect()
    }

    /// The speed grid \[rpm\] (0 rpm alone for an empty grid).
    pub fn grid_rpm(&self) -> &[f64] {
        match self.speed_grid_rpm.as_slice() {
            [] => &[0.0],
            g => g,
        }
    }

    /// The four single-axis designs of the decentralised controller.
    pub fn axis_designs(&self) -> Result<Vec<OfMpcDesign>, MpcError> {
        crate::compose::axis_designs(&self.plant, &self.axis)
    }

    /// The coupled design at `omega` \[rad/s\].
    pub fn coupled_design(&self, omega: f64) -> Result<OfMpcDesign, MpcError> {
        crate::compose::coupled_design(
            &self.plant,
            &self.centralised.spec(&self.axis),
            omega,
            self.centralised.model(),
        )
    }

    /// The decentralised controller: four per-axis OF-MPCs.
    pub fn decentralised(&self) -> Result<PerAxis<ActiveSetOfMpc>, MpcError> {
        crate::compose::decentralised(&self.plant, &self.axis)
    }

    /// The controller of `arch`, boxed.
    pub fn controller(&self, arch: Architecture) -> Result<Box<dyn Control>, MpcError> {
        Ok(match arch {
            Architecture::Decentralised => Box::new(self.decentralised()?),
            Architecture::Centralised => Box::new(self.centralised()?),
        })
    }

    /// The centralised controller: one coupled OF-MPC per grid speed,
    /// scheduled on the measured speed \[rad/s\].
    pub fn centralised(&self) -> Result<Scheduled<ActiveSetOfMpc>, MpcError> {
        crate::compose::centralised(
            &self.plant,
            &self.centralised.spec(&self.axis),
            &self.speed_grid(),
            self.centralised.model(),
        )
    }
}
