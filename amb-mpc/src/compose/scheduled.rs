use amb_core::controller::PeriodStatus;
use amb_core::traits::Control;
use amb_core::{CoreError, Dims, Result};
use nalgebra::DVector;

/// Index of the grid point nearest to `parameter`; `current` wins a tie
/// (and is kept for a non-finite parameter), otherwise the lowest index
/// among equally near points. This is the one switching rule of
/// [`Scheduled`], usable by analyses that must pick the design the run
/// time would pick.
///
/// # Panics
/// If `current` is not an index of `grid`.
pub fn nearest_index(grid: &[f64], parameter: f64, current: usize) -> usize {
    if !parameter.is_finite() {
        return current;
    }
    let mut best = current;
    let mut dist = (grid[best] - parameter).abs();
    for (i, &g) in grid.iter().enumerate() {
        if (g - parameter).abs() < dist {
            (best, dist) = (i, (g - parameter).abs());
        }
    }
    best
}

/// A gain-scheduled controller: one design per point of a parameter grid
/// (e.g. the spin speed \[rad/s\] of a rotor whose gyroscopic coupling
/// grows with speed), designed at design time. Before each period
/// [`Control::schedule`] picks the design nearest to the measured
/// parameter ([`nearest_index`]); a switch hands the estimate `x_hat`,
/// `d_hat` and the last input `u(k-1)` to the new design (bumpless, no
/// allocation: copies into its buffers).
///
/// Every design keeps its own buffers (estimator, targets, QP
/// workspace); the designs must share their dimensions.
pub struct Scheduled<C> {
    designs: Vec<C>,
    grid: Vec<f64>,
    active: usize,
    switches: u64,
}

impl<C: Control> Scheduled<C> {
    /// The schedule of `designs`, `designs[i]` made for `grid[i]`. The grid
    /// must be finite and strictly increasing, with one design per point;
    /// the first design starts active.
    pub fn new(grid: Vec<f64>, designs: Vec<C>) -> Result<Self> {
        if grid.is_empty() || grid.len() != designs.len() {
            return Err(CoreError::InvalidParameter {
                what: "number of scheduled designs",
                value: designs.len() as f64,
                rule: "must be >= 1 and equal the number of grid points",
            });
        }
        if let Some(w) = grid
            .windows(2)
            .find(|w| !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]))
        {
            return Err(CoreError::InvalidParameter {
                what: "schedule grid point",
                value: w[1],
                rule: "the grid must be finite and strictly increasing",
            });
        }
        if !grid[0].is_finite() {
            return Err(CoreError::InvalidParameter {
                what: "schedule grid point",
                value: grid[0],
                rule: "the grid must be finite and strictly increasing",
            });
        }
        let dims = designs[0].dims();
        if let Some(bad) = designs.iter().find(|c| c.dims() != dims) {
            return Err(CoreError::IncompatibleDims {
                what: "scheduled design",
                expected: dims,
                got: bad.dims(),
            });
        }
        Ok(Self {
            designs,
            grid,
            active: 0,
            switches: 0,
        })
    }

    /// The grid (units of the scheduling parameter).
    pub fn grid(&self) -> &[f64] {
        &self.grid
    }

    /// The active design.
    pub fn active(&self) -> &C {
        &self.designs[self.active]
    }

    /// How many times the active design changed.
    pub fn switches(&self) -> u64 {
        self.switches
    }

    /// Makes design `next` active with the estimate and last input of the
    /// active one; stays if the hand-over is refused (a non-finite estimate).
    fn switch_to(&mut self, next: usize) {
        let (lo, hi) = self.designs.split_at_mut(next.max(self.active));
        let (from, to) = if next > self.active {
            (&lo[self.active], &mut hi[0])
        } else {
            (&hi[0], &mut lo[next])
        };
        let moved = to
            .reset(from.x_hat(), from.d_hat())
            .and_then(|_| to.set_last_input(from.last_input()));
        if moved.is_ok() {
            self.active = next;
            self.switches += 1;
        }
    }
}

impl<C: Control> Control for Scheduled<C> {
    fn dims(&self) -> Dims {
        self.designs[self.active].dims()
    }

    fn step(&mut self, r: &DVector<f64>, y: &DVector<f64>, u: &mut DVector<f64>) -> PeriodStatus {
        self.designs[self.active].step(r, y, u)
    }

    fn x_hat(&self) -> &DVector<f64> {
        self.designs[self.active].x_hat()
    }

    fn d_hat(&self) -> &DVector<f64> {
        self.designs[self.active].d_hat()
    }

    /// Sets the estimate of every design (a start), so that any design
    /// taking over starts from it.
    fn reset(&mut self, x_hat: &DVector<f64>, d_hat: &DVector<f64>) -> Result<()> {
        for c in &mut self.designs {
            c.reset(x_hat, d_hat)?;
        }
        Ok(())
    }

    fn last_input(&self) -> &DVector<f64> {
        self.designs[self.active].last_input()
    }

    fn set_last_input(&mut self, u: &DVector<f64>) -> Result<()> {
        self.designs[self.active].set_last_input(u)
    }

    fn schedule(&mut self, parameter: f64) {
        let next = nearest_index(&self.grid, parameter, self.active);
        if next != self.active {
            self.switch_to(next);
        }
    }

    fn schedule_index(&self) -> usize {
        self.active
    }
}
