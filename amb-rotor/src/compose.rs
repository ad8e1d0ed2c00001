//! The two OF-MPC architectures of the 4-DOF rotor
//! ([`amb_plants::rotor::RotorAmb`]), composed from the library crates:
//!
//! * [`decentralised`]: four independent single-axis OF-MPCs in a
//!   [`PerAxis`] bank, one per bearing axis `[x_A, x_B, y_A, y_B]`, each
//!   designed on its axis's static mass share
//!   ([`RotorAmbConfig::axis_params`]) and blind to the coupling;
//! * [`centralised`]: one OF-MPC on the coupled model (8 states in bearing
//!   coordinates, 4 inputs, 4 input disturbances = bearing forces, the
//!   gyroscopic terms at the design speed; with
//!   [`CoupledModel::WithCurrentLoops`] 4 more states, the coil currents
//!   behind their current loops) per speed of a grid, in a
//!   [`Scheduled`] controller that follows the measured spin speed (one
//!   controller and its buffers; the other speeds' design data swapped in
//!   at a switch).
//!
//! Both run the design pipeline [`OfMpcSpec::design`] with per-axis
//! weights. The
//! [`closed_loop`](amb_core::closed_loop) runner drives either on the
//! rotor plant; pass the measured spin speed as the scheduling parameter.
//!
//! ```no_run
//! use amb_mpc::OfMpcSpec;
//! use amb_plants::rotor::RotorAmbConfig;
//!
//! let plant = RotorAmbConfig::default();
//! let spec = OfMpcSpec { u_max: 4.0, ..OfMpcSpec::default() };
//! let speeds: Vec<f64> = (0..=30).map(|k| k as f64 * 1000.0 * std::f64::consts::PI / 30.0).collect();
//! let per_axis = amb_rotor::decentralised(&plant, &spec)?;
//! let coupled = amb_rotor::centralised(&plant, &spec, &speeds, amb_rotor::CoupledModel::Rigid)?;
//! // with the current loops in the prediction model: weights on [s, v, i], noise on [s, v, i, d]
//! let lagged = OfMpcSpec { q: vec![5e6, 10.0, 0.0], w: vec![4e-10, 4e-6, 1e-6, 1.0], ..spec };
//! let coupled = amb_rotor::centralised(&plant, &lagged, &speeds, amb_rotor::CoupledModel::WithCurrentLoops)?;
//! # Ok::<(), amb_mpc::MpcError>(())
//! ```

use amb_mpc::{ActiveSetOfMpc, Formulation, MpcError, OfMpcDesign, OfMpcSpec, PerAxis, Scheduled};
use amb_plants::rotor::RotorAmbConfig;

/// The four single-axis designs of [`decentralised`], in axis order.
pub fn axis_designs(
    plant: &RotorAmbConfig,
    spec: &OfMpcSpec,
) -> Result<Vec<OfMpcDesign>, MpcError> {
    plant
        .axis_params()
        .iter()
        .map(|p| {
            spec.design(
                &p.linear_model()?,
                plant.actuator.nominal_gap,
                Formulation::OffsetFree,
            )
        })
        .collect()
}

/// The prediction model of the coupled design.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoupledModel {
    /// The rigid rotor driven by the coil currents directly
    /// ([`RotorAmbConfig::model_at`]): states `[s; ds/dt]` (8), per-axis
    /// weights `q = [s, v]`, `w = [s, v, d]`.
    Rigid,
    /// The rigid rotor behind its four current loops
    /// ([`RotorAmbConfig::model_with_current_loops_at`]): states
    /// `[s; ds/dt; i]` (12), per-axis weights `q = [s, v, i]`,
    /// `w = [s, v, i, d]`. The loops' lag (`L0 / K_p`, half a controller
    /// period for the default coil) costs the rigid model most of its
    /// damping at speed.
    WithCurrentLoops,
}

/// The coupled design of [`centralised`] at spin speed `omega` \[rad/s\]
/// on `model`: `spec`'s per-axis weights (one entry per state of one axis,
/// see [`CoupledModel`]) replicated over the four axes
/// ([`OfMpcSpec::replicated`]).
pub fn coupled_design(
    plant: &RotorAmbConfig,
    spec: &OfMpcSpec,
    omega: f64,
    model: CoupledModel,
) -> Result<OfMpcDesign, MpcError> {
    let lti = match model {
        CoupledModel::Rigid => plant.model_at(omega)?.lti,
        CoupledModel::WithCurrentLoops => plant.model_with_current_loops_at(omega)?,
    };
    spec.replicated(4)
        .design(&lti, plant.actuator.nominal_gap, Formulation::OffsetFree)
}

/// Four per-axis OF-MPCs (see the module docs); `spec` holds one axis's
/// weights and the input bound \[A\].
pub fn decentralised(
    plant: &RotorAmbConfig,
    spec: &OfMpcSpec,
) -> Result<PerAxis<ActiveSetOfMpc>, MpcError> {
    let axes = axis_designs(plant, spec)?
        .iter()
        .map(OfMpcDesign::controller)
        .collect::<Result<Vec<_>, _>>()?;
    Ok(PerAxis::new(axes)?)
}

/// One coupled OF-MPC on `model` per speed of `speeds` \[rad/s\]
/// (strictly increasing), scheduled on the measured speed.
pub fn centralised(
    plant: &RotorAmbConfig,
    spec: &OfMpcSpec,
    speeds: &[f64],
    model: CoupledModel,
) -> Result<Scheduled<ActiveSetOfMpc>, MpcError> {
    let designs = speeds
        .iter()
        .map(|&w| coupled_design(plant, spec, w, model)?.controller())
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Scheduled::new(speeds.to_vec(), designs)?)
}
