//! # amb-plants
//!
//! Plant models implementing [`amb_core::traits::Plant`].
//!
//! * [`one_dof`]: the paper's rig. [`one_dof::OneDofAmb`] is the nonlinear
//!   plant (eq 1-2: the electromagnet pair in differential mode with
//!   switch-off, coils with back-EMF, PI current loops at 20 kHz with
//!   H-bridge saturation and anti-windup, touchdown stops, a noisy sensor);
//!   [`one_dof::LinearOneDof`] the linear model of eq (7) with the same
//!   stops, sensor and disturbances. Both offer the nominal model of eq (7)
//!   from Table 1.
//! * [`schedule::Schedule`]: piecewise-constant disturbance inputs.
//!
//! The mechanics (eq 1) and the force of the electromagnet pair (eq 2, with
//! \\( \Gamma = \mu_0 n^2 S / 4 \\)):
//!
//! $$ m \dot v = f_m + f_d, \qquad
//!    f_m = \Gamma \cos\alpha \left( \frac{i_1^2}{(q_0 - q)^2} - \frac{i_2^2}{(q_0 + q)^2} \right),
//!    \quad i_{1,2} = \max(i_0 \pm i_c, 0) , $$
//!
//! each coil \\( L_0 \\, di/dt = V - R i \mp k_m v / 2 \\) driven by a PI loop
//! \\( V = \operatorname{sat}_{\pm 24\\,\mathrm{V}}\left(K_p (e + \tfrac{1}{\tau_i}\int e)\right) \\), \\( \tau_i = L_0 / R \\).
//!
//! ```
//! use amb_core::traits::Plant;
//! use amb_plants::one_dof::{OneDofAmb, OneDofConfig};
//! use nalgebra::DVector;
//!
//! let mut rig = OneDofAmb::new(OneDofConfig::default())?;
//! let status = rig.step(&DVector::zeros(1), 200e-6); // one 5 kHz period, 4 current-loop periods
//! assert!(!status.touchdown);
//! assert!((rig.state().i1 - 0.5).abs() < 1e-9); // both coils at the bias current
//! # Ok::<(), amb_core::CoreError>(())
//! ```
//!
//! * [`rotor`]: the 4-DOF rigid rotor on two radial AMBs. [`rotor::RotorAmb`]
//!   is a rapier3d-f64 body (gyroscopic forces on, gravity, unbalance, a
//!   spin drive, backup bearings) between four electromagnet pairs built
//!   from the 1-DOF actuator, coil and PI current-loop models;
//!   [`rotor::rotor_model`] its analytic linear model in bearing coordinates
//!   with the speed-dependent gyroscopic matrix.
//!
//! What it does not hold: controllers. Estimators and MPC never depend on
//! this crate; they see only the nominal model a plant offers.

#![warn(missing_docs)]

pub mod channel;
pub mod flexible;
pub mod one_dof;
pub mod rotor;
pub mod schedule;

pub use channel::ActuatorChannel;
pub use schedule::{Schedule, Tone};
