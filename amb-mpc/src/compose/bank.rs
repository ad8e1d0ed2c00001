use amb_core::controller::PeriodStatus;
use amb_core::traits::Control;
use amb_core::{validate, CoreError, Dims, Result};
use nalgebra::DVector;

/// A bank of `n` controllers of equal dimensions, one per axis, acting
/// independently in every period.
///
/// The bank's vectors stack the axes quantity-major: entry `i` of axis `k`
/// is entry `i n + k` of the bank's `r`, `y`, `u`, `x_hat` and `d_hat`. For
/// four single-axis bearing controllers on `[x_A, x_B, y_A, y_B]` with
/// states `[q, v]` this is the rotor's bearing coordinates
/// `x_hat = [q_xA, q_xB, q_yA, q_yB, v_xA, .., v_yB]`.
///
/// The period status is the worst over the axes
/// ([`PeriodStatus::worst`]). Buffers are sized in [`PerAxis::new`];
/// [`Control::step`] does not allocate.
pub struct PerAxis<C> {
    axes: Vec<C>,
    each: Dims,
    r1: DVector<f64>,
    y1: DVector<f64>,
    u1: DVector<f64>,
    x1: DVector<f64>,
    d1: DVector<f64>,
    x_hat: DVector<f64>,
    d_hat: DVector<f64>,
    u_last: DVector<f64>,
}

impl<C: Control> PerAxis<C> {
    /// The bank of `axes` (at least one, all of the same dimensions).
    pub fn new(axes: Vec<C>) -> Result<Self> {
        let each = axes
            .first()
            .map(Control::dims)
            .ok_or(CoreError::InvalidParameter {
                what: "number of axes of a per-axis bank",
                value: 0.0,
                rule: "must be >= 1",
            })?;
        if let Some(bad) = axes.iter().find(|c| c.dims() != each) {
            return Err(CoreError::IncompatibleDims {
                what: "axis controller",
                expected: each,
                got: bad.dims(),
            });
        }
        let n = axes.len();
        let mut bank = Self {
            each,
            r1: DVector::zeros(each.ny),
            y1: DVector::zeros(each.ny),
            u1: DVector::zeros(each.nu),
            x1: DVector::zeros(each.nx),
            d1: DVector::zeros(each.nd),
            x_hat: DVector::zeros(n * each.nx),
            d_hat: DVector::zeros(n * each.nd),
            u_last: DVector::zeros(n * each.nu),
            axes,
        };
        bank.gather();
        Ok(bank)
    }

    /// The controller of axis `k`.
    ///
    /// # Panics
    /// If `k` is not below the number of axes.
    pub fn axis(&self, k: usize) -> &C {
        &self.axes[k]
    }

    /// Number of axes.
    pub fn len(&self) -> usize {
        self.axes.len()
    }

    /// Always `false`: a bank has at least one axis.
    pub fn is_empty(&self) -> bool {
        self.axes.is_empty()
    }

    /// Refreshes the stacked estimates and last input from the axes.
    fn gather(&mut self) {
        let n = self.axes.len();
        for (k, c) in self.axes.iter().enumerate() {
            for (i, v) in c.x_hat().iter().enumerate() {
                self.x_hat[i * n + k] = *v;
            }
            for (i, v) in c.d_hat().iter().enumerate() {
                self.d_hat[i * n + k] = *v;
            }
            for (i, v) in c.last_input().iter().enumerate() {
                self.u_last[i * n + k] = *v;
            }
        }
    }
}

fn take(from: &DVector<f64>, k: usize, n: usize, into: &mut DVector<f64>) {
    for (i, v) in into.iter_mut().enumerate() {
        *v = from[i * n + k];
    }
}

impl<C: Control> Control for PerAxis<C> {
    fn sample_time(&self) -> Option<f64> {
        self.axes.first().and_then(|a| a.sample_time())
    }

    fn dims(&self) -> Dims {
        let n = self.axes.len();
        Dims {
            nx: n * self.each.nx,
            nu: n * self.each.nu,
            ny: n * self.each.ny,
            nd: n * self.each.nd,
        }
    }

    #[track_caller]
    fn step(&mut self, r: &DVector<f64>, y: &DVector<f64>, u: &mut DVector<f64>) -> PeriodStatus {
        let n = self.axes.len();
        assert!(
            r.len() == n * self.each.ny && y.len() == r.len() && u.len() == n * self.each.nu,
            "PerAxis::step: r, y must have length {}, u length {}",
            n * self.each.ny,
            n * self.each.nu
        );
        let mut status: Option<PeriodStatus> = None;
        for k in 0..n {
            take(r, k, n, &mut self.r1);
            take(y, k, n, &mut self.y1);
            let s = self.axes[k].step(&self.r1, &self.y1, &mut self.u1);
            for (i, v) in self.u1.iter().enumerate() {
                u[i * n + k] = *v;
            }
            status = Some(status.map_or(s, |w| w.worst(s)));
        }
        self.gather();
        status.unwrap_or_else(|| unreachable!("a bank has at least one axis"))
    }

    fn x_hat(&self) -> &DVector<f64> {
        &self.x_hat
    }

    fn d_hat(&self) -> &DVector<f64> {
        &self.d_hat
    }

    fn reset(&mut self, x_hat: &DVector<f64>, d_hat: &DVector<f64>) -> Result<()> {
        validate::length("x_hat of the bank", x_hat, self.x_hat.len())?;
        validate::length("d_hat of the bank", d_hat, self.d_hat.len())?;
        let n = self.axes.len();
        for k in 0..n {
            take(x_hat, k, n, &mut self.x1);
            take(d_hat, k, n, &mut self.d1);
            self.axes[k].reset(&self.x1, &self.d1)?;
        }
        self.gather();
        Ok(())
    }

    fn last_input(&self) -> &DVector<f64> {
        &self.u_last
    }

    fn set_last_input(&mut self, u: &DVector<f64>) -> Result<()> {
        validate::length("last input u of the bank", u, self.u_last.len())?;
        let n = self.axes.len();
        for k in 0..n {
            take(u, k, n, &mut self.u1);
            self.axes[k].set_last_input(&self.u1)?;
        }
        self.gather();
        Ok(())
    }

    /// Forwarded to every axis; `true` when every axis follows.
    fn follow(&mut self, f_hz: f64) -> bool {
        let mut all = true;
        for axis in &mut self.axes {
            // every axis is told, also after one refused
            all &= axis.follow(f_hz);
        }
        all
    }
}
