//! Linear stability of the two rotor architectures against speed: each
//! unconstrained controller as its equivalent compensator
//! ([`EquivalentCompensator`]) in closed loop with the coupled rotor model
//! (gyroscopic terms at the given speed) and first-order current loops
//! (`tau = L0 / K_p`), discretised by ZOH at the controller period. A
//! spectral radius below 1 is a stable loop. This is independent of the
//! nonlinear simulation: it predicts where the run-up of the decentralised
//! design must fail.

use amb_core::discretise::zoh;
use amb_core::model::{ContinuousLti, StateSpace};
use amb_core::structure::spectral_radius;
use amb_mpc::analysis::EquivalentCompensator;
use amb_mpc::compose::nearest_index;
use amb_mpc::OfMpcDesign;
use nalgebra::DMatrix;
use serde::Serialize;

use super::config::rpm_to_rad_s;
use super::control::Architecture;
use crate::config::RigConfig;
use crate::controller::rotor_spec;
use crate::error::RigError;

/// Closed-loop spectral radii at one speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StabilityPoint {
    /// Speed \[rpm\].
    pub rpm: f64,
    /// Spectral radius with the decentralised controllers.
    pub decentralised: f64,
    /// Spectral radius with the centralised controller (grid design nearest
    /// to the speed, as at run time).
    pub centralised: f64,
}

/// The rotor with its four current loops at `omega` \[rad/s\], discretised at
/// the controller period: states `[s; ds/dt; i]` (12), input the current
/// references, output the bearing displacements.
fn plant(cfg: &RigConfig, omega: f64) -> Result<StateSpace, RigError> {
    let rc = &cfg.rotor.plant;
    let m = rc.model_at(omega)?;
    let tau = rc.actuator.coil_inductance / rc.current_loop.kp;
    let (am, bm) = (m.lti.a(), m.lti.b());
    let mut ac = DMatrix::zeros(12, 12);
    ac.view_mut((0, 0), (8, 8)).copy_from(am);
    // the rotor is driven by the coil currents i, which lag the references
    ac.view_mut((0, 8), (8, 4)).copy_from(bm);
    ac.view_mut((8, 8), (4, 4))
        .copy_from(&(DMatrix::<f64>::identity(4, 4) * (-1.0 / tau)));
    let mut bc = DMatrix::zeros(12, 4);
    bc.view_mut((8, 0), (4, 4))
        .copy_from(&(DMatrix::<f64>::identity(4, 4) * (1.0 / tau)));
    let mut cc = DMatrix::zeros(4, 12);
    cc.view_mut((0, 0), (4, 4)).fill_with_identity();
    let ss = StateSpace::new(ac, bc, DMatrix::zeros(12, 4), cc, DMatrix::zeros(4, 4))?;
    Ok(zoh(&ContinuousLti::new(ss), cfg.controller.ts)?
        .state_space()
        .clone())
}

/// The part of a compensator the loop at zero reference needs:
/// `s+ = a s + b_y y`, `u = c s`.
#[derive(Debug, Clone)]
struct Compensator {
    a: DMatrix<f64>,
    b_y: DMatrix<f64>,
    c: DMatrix<f64>,
}

/// The equivalent compensator of one design.
fn equivalent(d: &OfMpcDesign) -> Result<EquivalentCompensator, RigError> {
    Ok(EquivalentCompensator::new(
        &d.model,
        d.kalman.design().predictor_gain(),
        d.mpc.target_calculator(),
        d.mpc.problem(),
    )?)
}

/// The four per-axis compensators side by side (they do not depend on the
/// speed).
fn decentralised_compensator(cfg: &RigConfig) -> Result<Compensator, RigError> {
    let (mut a, mut b, mut c) = (
        DMatrix::zeros(12, 12),
        DMatrix::zeros(12, 4),
        DMatrix::zeros(4, 12),
    );
    for (k, d) in amb::rotor::axis_designs(&cfg.rotor.plant, &rotor_spec(cfg))?
        .iter()
        .enumerate()
    {
        let e = equivalent(d)?;
        a.view_mut((3 * k, 3 * k), (3, 3)).copy_from(&e.a);
        b.view_mut((3 * k, k), (3, 1)).copy_from(&e.b_y);
        c.view_mut((k, 3 * k), (1, 3)).copy_from(&e.c);
    }
    Ok(Compensator { a, b_y: b, c })
}

/// The coupled compensator designed at `grid_rpm`.
fn centralised_compensator(cfg: &RigConfig, grid_rpm: f64) -> Result<Compensator, RigError> {
    let d = amb::rotor::coupled_design(&cfg.rotor.plant, &rotor_spec(cfg), rpm_to_rad_s(grid_rpm))?;
    let k = equivalent(&d)?;
    Ok(Compensator {
        a: k.a,
        b_y: k.b_y,
        c: k.c,
    })
}

/// The centralised design grid \[rpm\] (0 rpm alone if the config has none).
fn grid(cfg: &RigConfig) -> &[f64] {
    match cfg.rotor.speed_grid_rpm.as_slice() {
        [] => &[0.0],
        g => g,
    }
}

/// Index of the grid speed nearest to `rpm`: the run time's rule
/// ([`nearest_index`]) for a run-up from the lowest grid speed.
fn nearest_grid_index(grid: &[f64], rpm: f64) -> usize {
    nearest_index(grid, rpm, 0)
}

/// Spectral radius of `plant` in closed loop with `(A_k, B_y, C_k)`.
fn closed_loop_radius(p: &StateSpace, k: &Compensator) -> Result<f64, RigError> {
    let (ak, bk, ck) = (&k.a, &k.b_y, &k.c);
    let (np, nk) = (p.a().nrows(), ak.nrows());
    let mut acl = DMatrix::zeros(np + nk, np + nk);
    acl.view_mut((0, 0), (np, np)).copy_from(p.a());
    acl.view_mut((0, np), (np, nk)).copy_from(&(p.b() * ck));
    acl.view_mut((np, 0), (nk, np)).copy_from(&(bk * p.c()));
    acl.view_mut((np, np), (nk, nk)).copy_from(ak);
    Ok(spectral_radius(&acl)?)
}

/// Spectral radius of the closed loop of `arch` at `rpm`.
pub fn spectral_radius_at(cfg: &RigConfig, arch: Architecture, rpm: f64) -> Result<f64, RigError> {
    let p = plant(cfg, rpm_to_rad_s(rpm))?;
    let k = match arch {
        Architecture::Decentralised => decentralised_compensator(cfg)?,
        Architecture::Centralised => {
            let grid = grid(cfg);
            centralised_compensator(cfg, grid[nearest_grid_index(grid, rpm)])?
        }
    };
    closed_loop_radius(&p, &k)
}

/// Spectral radii of both architectures at each speed of `rpms`: each
/// design is made once (the per-axis one, and each grid design used).
pub fn sweep(cfg: &RigConfig, rpms: &[f64]) -> Result<Vec<StabilityPoint>, RigError> {
    let grid = grid(cfg);
    let dec = decentralised_compensator(cfg)?;
    let mut cen: Vec<Option<Compensator>> = vec![None; grid.len()];
    rpms.iter()
        .map(|&rpm| {
            let p = plant(cfg, rpm_to_rad_s(rpm))?;
            let g = nearest_grid_index(grid, rpm);
            if cen[g].is_none() {
                cen[g] = Some(centralised_compensator(cfg, grid[g])?);
            }
            let k = cen[g].as_ref().expect("just designed");
            Ok(StabilityPoint {
                rpm,
                decentralised: closed_loop_radius(&p, &dec)?,
                centralised: closed_loop_radius(&p, k)?,
            })
        })
        .collect()
}

/// The lowest speed of `rpms` at which the closed loop of `arch` is
/// unstable (spectral radius >= 1), if any.
pub fn first_unstable(points: &[StabilityPoint], arch: Architecture) -> Option<f64> {
    points
        .iter()
        .find(|p| match arch {
            Architecture::Decentralised => p.decentralised >= 1.0,
            Architecture::Centralised => p.centralised >= 1.0,
        })
        .map(|p| p.rpm)
}
