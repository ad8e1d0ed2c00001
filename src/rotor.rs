//! The two OF-MPC architectures of the 4-DOF rotor
//! ([`amb_plants::rotor::RotorAmb`]), composed from the library crates:
//!
//! * [`decentralised`]: four independent single-axis OF-MPCs in a
//!   [`PerAxis`] bank, one per bearing axis `[x_A, x_B, y_A, y_B]`, each
//!   designed on its axis's static mass share
//!   ([`RotorAmbConfig::axis_params`]) and blind to the coupling;
//! * [`centralised`]: one OF-MPC on the coupled model (8 states in bearing
//!   coordinates, 4 inputs, 4 input disturbances = bearing forces, the
//!   gyroscopic terms at the design speed) per speed of a grid, in a
//!   [`Scheduled`] controller that follows the measured spin speed (one
//!   controller and its buffers; the other speeds' design data swapped in
//!   at a switch).
//!
//! Both run the design pipeline [`OfMpcSpec::design`] with the same
//! per-axis weights, so they differ only in the model. The
//! [`closed_loop`](amb_core::closed_loop) runner drives either on the
//! rotor plant; pass the measured spin speed as the scheduling parameter.
//!
//! ```no_run
//! use amb::mpc::OfMpcSpec;
//! use amb::plants::rotor::RotorAmbConfig;
//!
//! let plant = RotorAmbConfig::default();
//! let spec = OfMpcSpec { u_max: 4.0, ..OfMpcSpec::default() };
//! let speeds: Vec<f64> = (0..=30).map(|k| k as f64 * 1000.0 * std::f64::consts::PI / 30.0).collect();
//! let per_axis = amb::rotor::decentralised(&plant, &spec)?;
//! let coupled = amb::rotor::centralised(&plant, &spec, &speeds)?;
//! # Ok::<(), amb::mpc::MpcError>(())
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

/// The coupled design of [`centralised`] at spin speed `omega` \[rad/s\]:
/// `spec`'s per-axis weights replicated over the four axes
/// ([`OfMpcSpec::replicated`]).
pub fn coupled_design(
    plant: &RotorAmbConfig,
    spec: &OfMpcSpec,
    omega: f64,
) -> Result<OfMpcDesign, MpcError> {
    spec.replicated(4).design(
        &plant.model_at(omega)?.lti,
        plant.actuator.nominal_gap,
        Formulation::OffsetFree,
    )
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

/// One coupled OF-MPC per speed of `speeds` \[rad/s\] (strictly
/// increasing), scheduled on the measured speed.
pub fn centralised(
    plant: &RotorAmbConfig,
    spec: &OfMpcSpec,
    speeds: &[f64],
) -> Result<Scheduled<ActiveSetOfMpc>, MpcError> {
    let designs = speeds
        .iter()
        .map(|&w| coupled_design(plant, spec, w)?.controller())
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Scheduled::new(speeds.to_vec(), designs)?)
}
