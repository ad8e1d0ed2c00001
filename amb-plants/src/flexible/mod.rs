//! The flexible rotor: the 4-DOF rotor's shaft and disk as a
//! finite-element model (Timoshenko beam elements with rotary inertia and
//! gyroscopic terms, a rigid disk), its natural frequencies and whirl
//! modes against speed (faer's eigensolvers), for a Campbell diagram.
//!
//! The geometry is the rigid rotor's [`RotorParams`](crate::rotor::RotorParams)
//! (the disk a rigid disk element on top of the full-length shaft, the
//! convention of common rotordynamics codes), so with a very stiff shaft
//! the model is the 4-DOF one ([`rotor_model`](crate::rotor::rotor_model));
//! [`FlexibleShaft`] adds the material, the mesh and the sensor and
//! backup-bearing planes.
//!
//! Validation (the tests of the `modes` module): a free-free slender beam's first
//! three bending frequencies within 0.5 % of Euler-Bernoulli's closed form
//! with 20 elements; a thick simply supported beam (L/d = 3) within 0.5 %
//! of the exact Timoshenko frequency (Euler-Bernoulli is more than 10 %
//! high there); with a very stiff shaft the whirl frequencies of the 4-DOF
//! model within 0.1 % at 0, 10,000 and 30,000 rpm.
//!
//! Mesh convergence of the default rotor (shaft 30 mm x 400 mm, disk
//! 150 mm x 30 mm at the centre, bearings of 2e6 N/m at +-150 mm, at rest,
//! undamped; frequencies in Hz, each a degenerate pair):
//!
//! | longest element \[mm\] | elements | translational | conical | 1st bending | 2nd bending |
//! |---|---|---|---|---|---|
//! | 100 | 10 | 116.052 | 250.552 | 657.078 | 1213.056 |
//! | 50 | 12 | 116.051 | 250.547 | 657.029 | 1212.983 |
//! | 20 (default) | 22 | 116.051 | 250.544 | 657.002 | 1212.937 |
//! | 10 | 40 | 116.051 | 250.544 | 656.992 | 1212.915 |
//! | 5 | 80 | 116.051 | 250.544 | 656.989 | 1212.907 |
//! | 2.5 | 160 | 116.051 | 250.544 | 656.988 | 1212.905 |
//!
//! (The mesh always has nodes at the bearings, sensors, backup bearings
//! and the disk, hence 10 elements at 100 mm.)

mod element;
mod model;
mod modes;
mod plant;
pub mod reduction;
mod shaft;

pub use element::{solid_shear_coefficient, PlaneMatrices, ShaftSection};
pub use model::{Dof, FeRotor, MAX_NODES};
pub use modes::{undamped_frequencies, whirl_modes, Whirl, WhirlMode};
pub use plant::{FlexibleAmbConfig, FlexibleRotorAmb, CONTACT_SUBSTEPS, SPEED_STEP};
pub use shaft::FlexibleShaft;
