use amb_core::controller::PeriodStatus;
use amb_core::traits::{Control, Redesign};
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
/// grows with speed), made at design time, and one controller that runs
/// them. Before each period [`Control::schedule`] picks the design nearest
/// to the measured parameter ([`nearest_index`]); a switch swaps that
/// design's data into the controller ([`Redesign::swap_design`]: pointer
/// swaps, no allocation, no copy of matrices).
///
/// Design data and controller state are apart: the grid holds only design
/// data (models, gains, factorisations and each design's fallback law),
/// and the one controller holds every buffer and the state: the estimate
/// `x_hat`, `d_hat`, the last input `u(k-1)`, the last target and the QP
/// workspace. At a switch the estimator restarts from its estimate under
/// the new model (the measurement pending from the last period is not
/// used), the last input is kept.
pub struct Scheduled<C: Redesign> {
    controller: C,
    /// `parked[i]`: the design of grid point `i`; `None` at the active one
    /// (its design is in `controller`).
    parked: Vec<Option<C::Design>>,
    grid: Vec<f64>,
    active: usize,
    switches: u64,
    x_buf: DVector<f64>,
    d_buf: DVector<f64>,
}

impl<C: Control + Redesign> Scheduled<C> {
    /// The schedule of `designs`, `designs[i]` made for `grid[i]`. The grid
    /// must be finite and strictly increasing, with one design per point,
    /// all of the same dimensions and form; the first design starts
    /// active. The others keep only their design data (their buffers are
    /// dropped here).
    pub fn new(grid: Vec<f64>, designs: Vec<C>) -> Result<Self> {
        if grid.is_empty() || grid.len() != designs.len() {
            return Err(CoreError::InvalidParameter {
                what: "number of scheduled designs",
                value: designs.len() as f64,
                rule: "must be >= 1 and equal the number of grid points",
            });
        }
        if let Some(&g) = grid.iter().find(|g| !g.is_finite()) {
            return Err(CoreError::InvalidParameter {
                what: "schedule grid point",
                value: g,
                rule: "the grid must be finite and strictly increasing",
            });
        }
        if let Some(w) = grid.windows(2).find(|w| w[1] <= w[0]) {
            return Err(CoreError::InvalidParameter {
                what: "schedule grid point",
                value: w[1],
                rule: "the grid must be finite and strictly increasing",
            });
        }
        let mut designs = designs.into_iter();
        let Some(controller) = designs.next() else {
            return Err(CoreError::InvalidParameter {
                what: "number of scheduled designs",
                value: 0.0,
                rule: "must be >= 1",
            });
        };
        let dims = controller.dims();
        let mut parked = vec![None];
        for c in designs {
            if c.dims() != dims {
                return Err(CoreError::IncompatibleDims {
                    what: "scheduled design",
                    expected: dims,
                    got: c.dims(),
                });
            }
            let d = c.into_design();
            if !controller.accepts(&d) {
                return Err(amb_core::traits::incompatible_design("scheduled design"));
            }
            parked.push(Some(d));
        }
        Ok(Self {
            x_buf: DVector::zeros(dims.nx),
            d_buf: DVector::zeros(dims.nd),
            controller,
            parked,
            grid,
            active: 0,
            switches: 0,
        })
    }

    /// The grid (units of the scheduling parameter).
    pub fn grid(&self) -> &[f64] {
        &self.grid
    }

    /// The controller, running the active design.
    pub fn active(&self) -> &C {
        &self.controller
    }

    /// How many times the active design changed.
    pub fn switches(&self) -> u64 {
        self.switches
    }

    /// Makes design `next` active: its data swapped into the controller,
    /// the active design's data parked in its place; the estimator restarts
    /// from its estimate. Stays if the swap is refused.
    fn switch_to(&mut self, next: usize) {
        let Some(mut design) = self.parked[next].take() else {
            return;
        };
        if self.controller.swap_design(&mut design).is_err() {
            self.parked[next] = Some(design);
            return;
        }
        self.parked[self.active] = Some(design);
        self.active = next;
        self.switches += 1;
        self.x_buf.copy_from(self.controller.x_hat());
        self.d_buf.copy_from(self.controller.d_hat());
        // the estimate is finite (the estimators' contract), so this holds
        let _ = self.controller.reset(&self.x_buf, &self.d_buf);
    }
}

impl<C: Control + Redesign> Control for Scheduled<C> {
    fn dims(&self) -> Dims {
        self.controller.dims()
    }

    fn sample_time(&self) -> Option<f64> {
        self.controller.sample_time()
    }

    fn step(&mut self, r: &DVector<f64>, y: &DVector<f64>, u: &mut DVector<f64>) -> PeriodStatus {
        self.controller.step(r, y, u)
    }

    fn x_hat(&self) -> &DVector<f64> {
        self.controller.x_hat()
    }

    fn d_hat(&self) -> &DVector<f64> {
        self.controller.d_hat()
    }

    fn reset(&mut self, x_hat: &DVector<f64>, d_hat: &DVector<f64>) -> Result<()> {
        self.controller.reset(x_hat, d_hat)
    }

    fn last_input(&self) -> &DVector<f64> {
        self.controller.last_input()
    }

    fn set_last_input(&mut self, u: &DVector<f64>) -> Result<()> {
        self.controller.set_last_input(u)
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

    /// Forwarded to the active design; a switch keeps the followed
    /// frequency (the estimator's [`Redesign::swap_design`]).
    fn follow(&mut self, f_hz: f64) -> bool {
        self.controller.follow(f_hz)
    }
}
