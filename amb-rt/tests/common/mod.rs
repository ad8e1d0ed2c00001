//! The paper's design on the embedded run time, its rig, and the
//! supervisor the tests use.

#![allow(dead_code)]

use std::collections::BTreeMap;

use amb::deploy::EmbeddedPaperControl;
use amb_embedded::safety::{SafetyConfig, Supervisor};
use amb_mpc::{DesignArtefact, Formulation, OfMpcSpec};
use amb_plants::one_dof::{OneDofAmb, OneDofConfig, OneDofParams};
use amb_plants::Schedule;

/// 0.5 s of pre-fault buffer at 5 kHz.
pub type Sup = Supervisor<1, 1, 2500, 256>;

pub const TS: f64 = 200e-6;

pub fn controller() -> EmbeddedPaperControl {
    let spec = OfMpcSpec::default();
    let params = OneDofParams::default();
    let model = params.linear_model().unwrap();
    let design = spec
        .design(&model, params.nominal_gap, Formulation::OffsetFree)
        .unwrap();
    let artefact = DesignArtefact::new(&design, spec.ts, Some(spec), BTreeMap::new()).unwrap();
    EmbeddedPaperControl::from_bytes(&artefact.to_bytes()).unwrap()
}

/// The rig with a 10 N load from 0.1 s (noise as configured by default,
/// seeded).
pub fn plant() -> OneDofAmb {
    OneDofAmb::new(OneDofConfig {
        external_force: Schedule::step_at(0.1, 0.0, 10.0).unwrap(),
        ..OneDofConfig::default()
    })
    .unwrap()
}

pub fn plant_config() -> OneDofConfig {
    OneDofConfig::default()
}

pub fn supervisor() -> Sup {
    let cfg = plant_config();
    Sup::new(SafetyConfig::for_rig(cfg.clearance, 5.0, TS)).unwrap()
}
