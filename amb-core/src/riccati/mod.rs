//! Discrete algebraic Riccati equations.
//!
//! * [`solve_dare`] (and [`solve_dare_with_cross`]) solve the control DARE of
//!   eq (18), `P = A'PA - (A'PB + N)(R + B'PB)^-1 (B'PA + N') + Q`, and return
//!   the stabilising solution with its LQ gain `K` (`u = -K x`).
//! * [`kalman_gains`] solves the dual (filter) equation for the steady-state
//!   Kalman predictor and filter gains.
//!
//! The solver is the structure-preserving doubling algorithm (SDA) of Chu,
//! Fan and Lin, which works on the symplectic structure directly and needs
//! neither an eigen-decomposition nor a stable initial gain, so it is robust
//! for open-loop unstable plants such as the AMB (a pole at +57.8 rad/s). It
//! converges quadratically whenever `(A, B)` is stabilisable and `(Q^1/2, A)`
//! is detectable; both are checked beforehand (PBH), so a structurally
//! unsolvable problem returns a typed error, and the result is verified
//! (residual, closed-loop spectral radius) before it is returned. Where the
//! doubling result's residual is above 1e-13 (badly scaled weights), up to
//! three Newton steps refine it, keeping the best iterate.

mod dare;
mod kalman;
mod refine;
mod sda;

pub use dare::{solve_dare, solve_dare_with_cross, DareSolution, RESIDUAL_LIMIT};
pub use kalman::{kalman_gains, KalmanGains};
