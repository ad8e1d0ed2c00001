//! The design data of one controller, as fixed-size arrays (row-major:
//! `m[i][j]` is row `i`, column `j`), in the scalar `T` (`f64` unless
//! named: [`Real`]).

use crate::real::Real;

/// The fused estimator matrix of one period, `o = Psi w` with
/// `w = [z; u; y; e_prev]` and `o = [z_next; e_next]`, in blocks (rows `z`
/// and `e`, columns `z`, `u`, `y`, `e`). See `amb_estimators`'s kernel for
/// how the predictor (eq 13) and filter forms are written this way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fused<const NA: usize, const NU: usize, const NY: usize, T = f64> {
    /// `z` rows, `z` columns.
    pub zz: [[T; NA]; NA],
    /// `z` rows, `u` columns.
    pub zu: [[T; NU]; NA],
    /// `z` rows, `y` columns.
    pub zy: [[T; NY]; NA],
    /// `z` rows, `e` columns.
    pub ze: [[T; NY]; NA],
    /// `e` rows, `z` columns.
    pub ez: [[T; NA]; NY],
    /// `e` rows, `u` columns.
    pub eu: [[T; NU]; NY],
    /// `e` rows, `y` columns.
    pub ey: [[T; NY]; NY],
    /// `e` rows, `e` columns.
    pub ee: [[T; NY]; NY],
}

/// The bounded target problem: `min 1/2 ||G u + G_d d - r||^2_Qs` over the
/// input bounds, `x_T = S_u u + S_d d`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Saturation<const NX: usize, const ND: usize, const NU: usize, const NY: usize, T = f64> {
    /// Inverse of the problem's Hessian (`NU x NU`).
    pub h_inv: [[T; NU]; NU],
    /// The Hessian (`NU x NU`).
    pub h: [[T; NU]; NU],
    /// `G' Q_s` (`NU x NY`).
    pub g_t_qs: [[T; NY]; NU],
    /// `G_d` (`NY x ND`).
    pub g_d: [[T; ND]; NY],
    /// `S_u` (`NX x NU`).
    pub s_u: [[T; NU]; NX],
    /// `S_d` (`NX x ND`).
    pub s_d: [[T; ND]; NX],
    /// Active-set iteration cap.
    pub max_iterations: u32,
}

/// The harmonic disturbance states of a design (`amb_core::harmonic`):
/// oscillator pairs among the disturbance states, their periodic targets
/// and stage bound shifts, and what [`Controller::follow`] needs to turn
/// them at a measured frequency. Disturbance state `j` is augmented state
/// `NX + j`.
///
/// [`Controller::follow`]: crate::Controller::follow
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonics<
    const NX: usize,
    const ND: usize,
    const NA: usize,
    const NU: usize,
    const NY: usize,
    const NZ: usize,
    T = f64,
> {
    /// The design's fundamental frequency `f` \[Hz\].
    pub fundamental_hz: T,
    /// Per disturbance state: the order `h` (1..=16) of the oscillator pair
    /// that starts there (its cosine; the sine is the next state), 0
    /// elsewhere.
    pub order: [u32; ND],
    /// Per pair start: the design's rotation `[cos, sin]` of `2 pi h f Ts`
    /// (the entries of `A_d`; zero elsewhere).
    pub rotation: [[T; 2]; ND],
    /// `x_T += T_xh d_hat`: the periodic state targets `Pi` (zero on the
    /// constant states).
    pub t_xh: [[T; ND]; NX],
    /// `u_T += T_uh d_hat`: the periodic input targets `Gamma`.
    pub t_uh: [[T; ND]; NU],
    /// The bounds of decision variable `i` move by `-(S d_hat)_i`: `S =
    /// Gamma (A_xi^j - I)` of its stage `j` (`NZ x ND`).
    pub bound_shift: [[T; ND]; NZ],
    /// `C_a`'s columns of the disturbance states (`NY x ND`): the filter
    /// form's innovation moves by `-C_d delta` when the oscillators turn by
    /// other than the design's angle.
    pub c_d: [[T; ND]; NY],
    /// `M C_d` (`NA x ND`), `M` the filter gain: the filter form's update
    /// moves by `-M C_d delta` likewise.
    pub m_c_d: [[T; ND]; NA],
}

/// Everything one period needs, made at design time (`amb-mpc`) and
/// exported by `amb-rig export`. Units as in the design: SI (`m`, `m/s`,
/// `N`, `A`, `s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design<
    const NX: usize,
    const ND: usize,
    const NA: usize,
    const NU: usize,
    const NY: usize,
    const NZ: usize,
    T = f64,
> {
    /// Controller period `Ts` \[s\].
    pub ts: T,
    /// Estimator in filter form (`false`: the predictor form of eq 13).
    pub filter: bool,
    /// Measurements with `|y_i|` above this are rejected (units of `y`;
    /// infinite: no check).
    pub max_abs_measurement: T,
    /// The estimator's period with the measurement.
    pub corrected: Fused<NA, NU, NY, T>,
    /// The estimator's period without it (prediction only).
    pub open_loop: Fused<NA, NU, NY, T>,
    /// `x_T = T_xr r + T_xd d_hat` (eq 17).
    pub t_xr: [[T; NY]; NX],
    /// See `t_xr`.
    pub t_xd: [[T; ND]; NX],
    /// `u_T = T_ur r + T_ud d_hat` (eq 17).
    pub t_ur: [[T; NY]; NU],
    /// See `t_ur`.
    pub t_ud: [[T; ND]; NU],
    /// The target is a least-squares one (status `LeastSquares`).
    pub least_squares: bool,
    /// The bounded target problem, if the model has one.
    pub saturation: Option<Saturation<NX, ND, NU, NY, T>>,
    /// Input bounds \[A\].
    pub u_min: [T; NU],
    /// See `u_min`.
    pub u_max: [T; NU],
    /// Prediction model `A` (eq 9).
    pub a: [[T; NX]; NX],
    /// Prediction model `B`.
    pub b: [[T; NU]; NX],
    /// Prediction model `B_d`.
    pub bd: [[T; ND]; NX],
    /// The disturbance enters the prediction (`c` of the condensed QP).
    pub disturbance_in_prediction: bool,
    /// `H^-1 F` of the condensed QP (eq 15-16), by columns:
    /// `hinv_f_cols[j][i]` is row `i`, column `j` (the period sums whole
    /// columns, which vectorises).
    pub hinv_f_cols: [[T; NZ]; NX],
    /// `H^-1 F_c`, by columns like `hinv_f_cols`.
    pub hinv_f_c_cols: [[T; NZ]; NX],
    /// `H^-1`.
    pub h_inv: [[T; NZ]; NZ],
    /// The condensed Hessian `H`.
    pub h: [[T; NZ]; NZ],
    /// Active-set iteration cap.
    pub max_iterations: u32,
    /// The LQ gain `K` of eq (18) (`u = u_T - K (x - x_T)`, clipped): the
    /// fallback law.
    pub lq_gain: [[T; NX]; NU],
    /// Use the fallback law when the QP fails.
    pub has_fallback: bool,
    /// Harmonic disturbance states, if the design has any.
    pub harmonics: Option<Harmonics<NX, ND, NA, NU, NY, NZ, T>>,
}

/// Why a design cannot run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DesignError {
    /// `NA != NX + ND`, or `NZ` is not a multiple of `NU`.
    Sizes,
    /// A number is not finite (`max_abs_measurement` may be infinite), or
    /// `ts <= 0`, or `max_abs_measurement <= 0` (every sample would be
    /// rejected), or an input's bounds are empty or a point (`u_min >=
    /// u_max`, as the std design refuses).
    Values,
    /// A harmonic pair whose order is outside 1..=16, or that starts at
    /// the last disturbance state (no room for its sine), or overlaps
    /// another pair.
    Harmonics,
    /// A predictor-form estimator (eq 13) with a nonzero innovation block
    /// (`ze`, `ez`, `eu`, `ey` or `ee`): that form carries no innovation,
    /// and its period skips those blocks.
    PredictorInnovation,
}

impl<
        const NX: usize,
        const ND: usize,
        const NA: usize,
        const NU: usize,
        const NY: usize,
        const NZ: usize,
        T: Real,
    > Design<NX, ND, NA, NU, NY, NZ, T>
{
    /// Checks the sizes and values before a controller runs it.
    pub fn check(&self) -> Result<(), DesignError> {
        if NA != NX + ND || NU == 0 || NZ == 0 || !NZ.is_multiple_of(NU) {
            return Err(DesignError::Sizes);
        }
        // a measurement limit at or below zero would reject every sample
        let mut ok = self.ts.is_finite() && self.ts > T::ZERO && self.max_abs_measurement > T::ZERO;
        let mut all = |v: &[T]| ok &= v.iter().all(|x| x.is_finite());
        for f in [&self.corrected, &self.open_loop] {
            f.zz.iter().for_each(|r| all(r));
            f.zu.iter().for_each(|r| all(r));
            f.zy.iter().for_each(|r| all(r));
            f.ze.iter().for_each(|r| all(r));
            f.ez.iter().for_each(|r| all(r));
            f.eu.iter().for_each(|r| all(r));
            f.ey.iter().for_each(|r| all(r));
            f.ee.iter().for_each(|r| all(r));
        }
        self.t_xr.iter().for_each(|r| all(r));
        self.t_xd.iter().for_each(|r| all(r));
        self.t_ur.iter().for_each(|r| all(r));
        self.t_ud.iter().for_each(|r| all(r));
        self.a.iter().for_each(|r| all(r));
        self.b.iter().for_each(|r| all(r));
        self.bd.iter().for_each(|r| all(r));
        self.hinv_f_cols.iter().for_each(|r| all(r));
        self.hinv_f_c_cols.iter().for_each(|r| all(r));
        self.h_inv.iter().for_each(|r| all(r));
        self.h.iter().for_each(|r| all(r));
        self.lq_gain.iter().for_each(|r| all(r));
        if let Some(h) = &self.harmonics {
            all(&[h.fundamental_hz]);
            h.rotation.iter().for_each(|r| all(r));
            h.t_xh.iter().for_each(|r| all(r));
            h.t_uh.iter().for_each(|r| all(r));
            h.bound_shift.iter().for_each(|r| all(r));
            h.c_d.iter().for_each(|r| all(r));
            h.m_c_d.iter().for_each(|r| all(r));
        }
        if let Some(s) = &self.saturation {
            s.h_inv.iter().for_each(|r| all(r));
            s.h.iter().for_each(|r| all(r));
            s.g_t_qs.iter().for_each(|r| all(r));
            s.g_d.iter().for_each(|r| all(r));
            s.s_u.iter().for_each(|r| all(r));
            s.s_d.iter().for_each(|r| all(r));
        }
        let innovation_free = |f: &Fused<NA, NU, NY, T>| {
            let zero = |m: &[T]| m.iter().all(|&x| x == T::ZERO);
            f.ze.iter().all(|r| zero(r))
                && f.ez.iter().all(|r| zero(r))
                && f.eu.iter().all(|r| zero(r))
                && f.ey.iter().all(|r| zero(r))
                && f.ee.iter().all(|r| zero(r))
        };
        if let Some(h) = &self.harmonics {
            // pairs: order 1..=16 at j, nothing at j + 1 (its sine)
            let mut sine_next = false;
            for (j, &o) in h.order.iter().enumerate() {
                let bad = (o > 16) || (o > 0 && (sine_next || j + 1 >= ND));
                if bad {
                    return Err(DesignError::Harmonics);
                }
                sine_next = o > 0;
            }
            if h.fundamental_hz.is_nan() || h.fundamental_hz <= T::ZERO {
                return Err(DesignError::Values);
            }
        }
        let predictor_ok = innovation_free(&self.corrected) && innovation_free(&self.open_loop);
        if !self.filter && !predictor_ok {
            return Err(DesignError::PredictorInnovation);
        }
        let bounds = self.u_min.iter().zip(&self.u_max).all(|(l, u)| l < u);
        if !(ok && bounds) {
            return Err(DesignError::Values);
        }
        Ok(())
    }

    /// The horizon `N = NZ / NU`.
    pub const fn horizon(&self) -> usize {
        NZ / NU
    }
}

/// A design held by value inside the controller (`Controller<Inline<Design<..>>, ..>`),
/// for storage that must not point elsewhere, e.g. a block of memory a C
/// program owns and may move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inline<T>(pub T);

impl<T> core::ops::Deref for Inline<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}
