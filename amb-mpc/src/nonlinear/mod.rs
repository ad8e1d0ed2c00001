//! The nonlinear offset-free MPC (the paper's Section 6): eq (2) in the
//! prediction through a [`DiscreteModel`](amb_core::nonlinear::DiscreteModel),
//! the extended Kalman filter
//! ([`ExtendedKalman`](amb_estimators::ExtendedKalman)) for the state and
//! the load, the nonlinear target ([`NonlinearTarget`]) and one real-time
//! iteration a period ([`Rti`]), composed in [`NonlinearOfMpc`] with the
//! linear OF-MPC as its fallback.

mod condense;
mod controller;
mod rti;
mod spec;
mod target;

pub use controller::NonlinearOfMpc;
pub use rti::Rti;
pub use spec::NonlinearMpcSpec;
pub use target::NonlinearTarget;
