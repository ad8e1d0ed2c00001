//! # amb-rotor
//!
//! Where the rotor plants of `amb-plants` and the controller crates meet:
//! the controller compositions of the rotors, typed and free of any
//! command line, file format or plotting crate.
//!
//! * [`compose`]: the two OF-MPC architectures of the 4-DOF rigid rotor,
//!   four per-axis controllers ([`decentralised()`]) or one coupled
//!   controller scheduled on the spin speed ([`centralised()`], on the
//!   [`CoupledModel`] with or without the current loops);
//! * [`flexible`]: the finite-element rotor's two centralised designs,
//!   on the rigid-body model and on the model with bending modes
//!   ([`FlexDesign`], [`FlexibleSpec`]);
//! * [`Architecture`]: which of the rigid rotor's two a controller is;
//! * [`RotorControlSpec`]: everything these designs need in one struct
//!   (plant, one axis's spec, the coupled weights, the speed grid, the
//!   shaft), with a method per controller.
//!
//! ```no_run
//! use amb_rotor::{FlexDesign, RotorControlSpec};
//!
//! let spec = RotorControlSpec::default();
//! let per_axis = spec.decentralised()?;
//! let coupled = spec.centralised()?;
//! let flexible = spec.flexible_controller(FlexDesign::FlexibleModel)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod architecture;
pub mod centralised;
pub mod compose;
pub mod error;
pub mod flexible;
pub mod spec;
pub mod speed;
pub mod synchronous;

pub use architecture::Architecture;
pub use centralised::CentralisedSpec;
pub use compose::{axis_designs, centralised, coupled_design, decentralised, CoupledModel};
pub use error::RotorError;
pub use flexible::{FlexDesign, FlexibleSpec};
pub use spec::RotorControlSpec;
pub use speed::rpm_to_rad_s;
pub use synchronous::{RunoutMode, SpeedFollowing, SynchronousMode, SynchronousSpec};
