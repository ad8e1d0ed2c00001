//! The rotor scenarios' setups: `rotor-levitate`, `rotor-load`,
//! `rotor-runup`, `rotor-flex-runup`, `rotor-unbalance`,
//! `rotor-flex-unbalance`, `rotor-runout` and `rotor-runout-runup`, each a function of the
//! configuration, and their registry entries ([`ENTRIES`]); adding a rotor
//! scenario is one setup function and one entry in this file.

use amb_plants::rotor::{RotorAmbConfig, SpinProfile};
use amb_plants::Schedule;
use amb_rotor::rpm_to_rad_s;

use super::setup::{RotorSetup, SETTLED};
use crate::config::RigConfig;
use crate::entry::{Entry, Kind};
use crate::error::RigError;

fn at_rest(cfg: &RigConfig) -> RotorAmbConfig {
    let mut plant = cfg.rotor.plant_config();
    plant.initial_offset = [0.0, -plant.backup.clearance];
    plant
}

fn levitate(cfg: &RigConfig) -> Result<RotorSetup, RigError> {
    Ok(RotorSetup {
        plant: at_rest(cfg),
        duration: SETTLED + 0.1,
        runup: None,
        load_window: None,
        flexible: false,
        synchronous: false,
        runout: false,
    })
}

fn load(cfg: &RigConfig) -> Result<RotorSetup, RigError> {
    let mut plant = at_rest(cfg);
    plant.external_force[0] = Schedule::step_at(SETTLED, 0.0, cfg.rotor.load_force)?;
    Ok(RotorSetup {
        plant,
        duration: SETTLED + 0.6,
        runup: None,
        load_window: Some(format!("{} N load at bearing A (x)", cfg.rotor.load_force)),
        flexible: false,
        synchronous: false,
        runout: false,
    })
}

fn runup(cfg: &RigConfig) -> Result<RotorSetup, RigError> {
    let rc = &cfg.rotor;
    let mut plant = at_rest(cfg);
    plant.spin.command = SpinProfile {
        start: 0.0,
        end: rpm_to_rad_s(rc.runup_speed_rpm),
        ramp_start: SETTLED,
        ramp_end: SETTLED + rc.runup_duration,
    };
    Ok(RotorSetup {
        plant,
        duration: SETTLED + rc.runup_duration + 0.2,
        runup: Some((SETTLED, rc.runup_speed_rpm)),
        load_window: None,
        flexible: false,
        synchronous: false,
        runout: false,
    })
}

fn flex_runup(cfg: &RigConfig) -> Result<RotorSetup, RigError> {
    Ok(RotorSetup {
        flexible: true,
        ..runup(cfg)?
    })
}

/// `rotor-flex-unbalance`: the run-up on the finite-element rotor with
/// the flexible-model design beside its current-free compensation.
fn flex_unbalance(cfg: &RigConfig) -> Result<RotorSetup, RigError> {
    Ok(RotorSetup {
        flexible: true,
        synchronous: true,
        ..runup(cfg)?
    })
}

fn unbalance(cfg: &RigConfig) -> Result<RotorSetup, RigError> {
    Ok(RotorSetup {
        synchronous: true,
        ..runup(cfg)?
    })
}

/// `rotor-runout`: lift-off at [`RUNOUT_RPM`] and 0.6 s at that speed with
/// the sensors' runout ([`super::runout::scenario_runout`]).
fn runout(cfg: &RigConfig) -> Result<RotorSetup, RigError> {
    let mut plant = at_rest(cfg);
    plant.spin.command = SpinProfile::constant(rpm_to_rad_s(RUNOUT_RPM));
    plant.runout = super::runout::scenario_runout(cfg);
    Ok(RotorSetup {
        plant,
        duration: SETTLED + 0.6,
        runup: None,
        load_window: None,
        flexible: false,
        synchronous: false,
        runout: true,
    })
}

/// `rotor-runout-runup`: the run-up with the sensors' runout.
fn runout_runup(cfg: &RigConfig) -> Result<RotorSetup, RigError> {
    let mut setup = runup(cfg)?;
    setup.plant.runout = super::runout::scenario_runout(cfg);
    setup.runout = true;
    Ok(setup)
}

/// The speed of `rotor-runout` \[rpm\].
pub const RUNOUT_RPM: f64 = 15_000.0;

/// The registry entries of the rotor scenarios, in report order.
pub const ENTRIES: [Entry; 8] = [
    Entry {
        name: "rotor-levitate",
        description: "4-DOF rotor: lift-off from rest on the backup bearings to the centre",
        kind: Kind::Rotor(levitate),
    },
    Entry {
        name: "rotor-load",
        description:
            "4-DOF rotor: radial load step at bearing A after lift-off; offsets and disturbance estimates",
        kind: Kind::Rotor(load),
    },
    Entry {
        name: "rotor-runup",
        description: "4-DOF rotor: run-up 0-30,000 rpm with unbalance; unbalance response, damping and speed-error margin vs speed",
        kind: Kind::Rotor(runup),
    },
    Entry {
        name: "rotor-flex-runup",
        description: "finite-element rotor (bending modes, sensors 20 mm outboard): run-up 0-30,000 rpm with the rigid-model and the flexible-model OF-MPC; spillover, damping and sensitivity vs speed",
        kind: Kind::Rotor(flex_runup),
    },
    Entry {
        name: "rotor-unbalance",
        description: "4-DOF rotor: run-up 0-30,000 rpm of the centralised design beside its unbalance compensation (1x harmonic states following the speed): current-free, force-free, centring; 1x currents, forces and orbit per 1000 rpm",
        kind: Kind::Rotor(unbalance),
    },
    Entry {
        name: "rotor-flex-unbalance",
        description: "finite-element rotor: run-up 0-30,000 rpm of the flexible-model OF-MPC beside its current-free unbalance compensation (bypassed 13,500-16,500 rpm, the outboard sensors' 1x transmission zero); 1x currents and orbit per 1000 rpm, damping of every in-band pole",
        kind: Kind::Rotor(flex_unbalance),
    },
    Entry {
        name: "rotor-runout",
        description: "4-DOF rotor at 15,000 rpm with 5 um 1x and 2 um 2x sensor runout: the centralised design beside its runout rejection (output-side 1x and 2x states); 1x and 2x currents and true orbit",
        kind: Kind::Rotor(runout),
    },
    Entry {
        name: "rotor-runout-runup",
        description: "4-DOF rotor: run-up 0-30,000 rpm with 5 um 1x and 2 um 2x sensor runout, the centralised design beside its runout rejection; 1x and 2x currents and true orbit per 1000 rpm",
        kind: Kind::Rotor(runout_runup),
    },
];
