use nalgebra::DVector;

use crate::error::Result;
use crate::model::ContinuousLti;

/// What happened during one [`Plant::step`].
#[must_use = "a plant step reports touchdowns, rejected inputs and divergence"]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlantStatus {
    /// The moving part touched a backup (touchdown) bearing during the step.
    pub touchdown: bool,
    /// The input contained a non-finite value; the plant used a safe value
    /// (its documented choice, e.g. zero control current) instead.
    pub input_rejected: bool,
    /// The simulated state became non-finite (the model left its range of
    /// validity, e.g. an absurd force or inductance): the plant keeps its
    /// last finite state from then on, and a run should stop. Sticky.
    pub diverged: bool,
}

/// A simulated (or real) plant: advances under a held input, produces
/// measurements, and offers its nominal linear model for design.
///
/// ```
/// use amb_core::prelude::*;
/// use nalgebra::{dmatrix, DVector};
///
/// /// A mass on a spring-free rail, `m dv/dt = u`, position measured.
/// struct Cart { q: f64, v: f64, t: f64, mass: f64 }
///
/// impl Plant for Cart {
///     fn nu(&self) -> usize { 1 }
///     fn ny(&self) -> usize { 1 }
///     fn time(&self) -> f64 { self.t }
///     fn step(&mut self, u: &DVector<f64>, dt: f64) -> PlantStatus {
///         let (f, rejected) = if u[0].is_finite() { (u[0], false) } else { (0.0, true) };
///         let acc = f / self.mass;
///         self.q += self.v * dt + 0.5 * acc * dt * dt;
///         self.v += acc * dt;
///         self.t += dt;
///         PlantStatus { input_rejected: rejected, ..PlantStatus::default() }
///     }
///     fn measure(&mut self, y: &mut DVector<f64>) { y[0] = self.q; }
///     fn nominal_model(&self) -> Result<ContinuousLti, CoreError> {
///         let ss = StateSpace::new(
///             dmatrix![0.0, 1.0; 0.0, 0.0], dmatrix![0.0; 1.0 / self.mass],
///             dmatrix![0.0; 1.0 / self.mass], dmatrix![1.0, 0.0], dmatrix![0.0])?;
///         Ok(ContinuousLti::new(ss))
///     }
/// }
///
/// let mut cart = Cart { q: 0.0, v: 0.0, t: 0.0, mass: 2.0 };
/// cart.step(&DVector::from_element(1, 4.0), 1.0);
/// let mut y = DVector::zeros(1);
/// cart.measure(&mut y);
/// assert_eq!(y[0], 1.0);
/// assert_eq!(cart.nominal_model().unwrap().dims().nx, 2);
/// ```
pub trait Plant {
    /// Number of inputs (length of `u` in [`step`](Plant::step)).
    fn nu(&self) -> usize;
    /// Number of measured outputs (length of `y` in [`measure`](Plant::measure)).
    fn ny(&self) -> usize;
    /// Simulated time \[s\].
    fn time(&self) -> f64;
    /// Advances the plant by `dt` \[s\] with the input `u` (SI units, e.g.
    /// control current \[A\]) held constant. Must not allocate; must not panic
    /// on a non-finite `u` (report it in the status).
    fn step(&mut self, u: &DVector<f64>, dt: f64) -> PlantStatus;
    /// Writes the current measurement (e.g. displacement \[m\]) into `y`.
    fn measure(&mut self, y: &mut DVector<f64>);
    /// The nominal continuous-time linear model used for design (design
    /// time: may allocate).
    fn nominal_model(&self) -> Result<ContinuousLti>;
}

impl<P: Plant + ?Sized> Plant for Box<P> {
    fn nu(&self) -> usize {
        (**self).nu()
    }
    fn ny(&self) -> usize {
        (**self).ny()
    }
    fn time(&self) -> f64 {
        (**self).time()
    }
    fn step(&mut self, u: &DVector<f64>, dt: f64) -> PlantStatus {
        (**self).step(u, dt)
    }
    fn measure(&mut self, y: &mut DVector<f64>) {
        (**self).measure(y)
    }
    fn nominal_model(&self) -> Result<ContinuousLti> {
        (**self).nominal_model()
    }
}
