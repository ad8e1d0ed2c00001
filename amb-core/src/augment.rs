//! Disturbance augmentation (eq 10) and its observability condition (eq 12).
//!
//! ```text
//! | x(k+1) |   | A  B_d | | x(k) |   | B |            | x |
//! | d(k+1) | = | 0   I  | | d(k) | + | 0 | u(k),  y = [C  C_d] | d |
//! ```
//!
//! The plant's own `B_d` and `C_d` say which disturbance model is used:
//! `C_d = 0` is the input-disturbance model of the paper (`d` a force),
//! `B_d = 0` the output-disturbance model, both nonzero a general one.
//! The augmented pair is detectable exactly when `(C, A)` is detectable and
//!
//! ```text
//! rank | A - I  B_d | = nx + nd                                      (12)
//!      |   C    C_d |
//! ```
//!
//! which needs `nd <= ny`; both are checked by [`AugmentedModel::new`].

use nalgebra::DMatrix;

use crate::dims::Dims;
use crate::error::{CoreError, Result};
use crate::harmonic::{DisturbanceState, HarmonicSet, HarmonicSide};
use crate::model::DiscreteLti;
use crate::structure::{check_detectable, eigenvalues, rank, unobservable_at};

/// A harmonic at `e^{j theta}` closer than this to a pole of the plant's
/// `A` sits on it (the regulator equations of its targets have no solution).
pub const HARMONIC_POLE_DISTANCE: f64 = 1e-6;

/// Relative tolerance of the eq (12) rank test (after column scaling).
pub const RANK_RTOL: f64 = 1e-10;

/// Which disturbance model an augmented model carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DisturbanceModel {
    /// `B_d != 0`, `C_d = 0`: the disturbance acts on the state (a force).
    Input,
    /// `B_d = 0`, `C_d != 0`: the disturbance is added to the measurement.
    Output,
    /// Both `B_d` and `C_d` nonzero.
    General,
}

/// The augmented model of eq (10), validated against eq (12), optionally
/// with harmonic disturbance states ([`AugmentedModel::with_harmonics`]):
///
/// ```text
/// | x(k+1) |   | A  B_d | | x(k) |   | B |
/// | d(k+1) | = | 0  A_d | | d(k) | + | 0 | u(k),   y = [C  C_d] [x; d]
/// ```
///
/// with `A_d = I` on the constant states and a rotation per oscillator pair.
#[derive(Debug, Clone, PartialEq)]
pub struct AugmentedModel {
    plant: DiscreteLti,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    bd: DMatrix<f64>,
    cd: DMatrix<f64>,
    ad: DMatrix<f64>,
    states: Vec<DisturbanceState>,
    harmonics: Option<HarmonicSet>,
    kind: DisturbanceModel,
    rank: usize,
}

impl AugmentedModel {
    /// Builds `[A B_d; 0 I]`, `[B; 0]`, `[C C_d]` from the plant's discrete
    /// model and checks detectability of `(C, A)` and eq (12).
    ///
    /// Errors: [`CoreError::InvalidParameter`] when `nd = 0`,
    /// [`CoreError::RankCondition`] when eq (12) fails,
    /// [`CoreError::NotDetectable`] when `(C, A)` is not detectable.
    pub fn new(plant: DiscreteLti) -> Result<Self> {
        let Dims { nx, nu, ny, nd } = plant.dims();
        if nd == 0 {
            return Err(CoreError::InvalidParameter {
                what: "number of disturbances nd",
                value: 0.0,
                rule: "an offset-free design needs nd >= 1 (B_d or C_d with columns)",
            });
        }
        let kind = match (plant.bd().amax() > 0.0, plant.cd().amax() > 0.0) {
            (true, false) => DisturbanceModel::Input,
            (false, true) => DisturbanceModel::Output,
            (true, true) => DisturbanceModel::General,
            (false, false) => {
                return Err(CoreError::RankCondition {
                    rank: eq12_rank(&plant)?,
                    required: nx + nd,
                    nd,
                    ny,
                })
            }
        };
        check_detectable("C, A", plant.c(), plant.a())?;
        let r = eq12_rank(&plant)?;
        if r != nx + nd {
            return Err(CoreError::RankCondition {
                rank: r,
                required: nx + nd,
                nd,
                ny,
            });
        }
        let n = nx + nd;
        let mut a = DMatrix::<f64>::identity(n, n);
        a.view_mut((0, 0), (nx, nx)).copy_from(plant.a());
        a.view_mut((0, nx), (nx, nd)).copy_from(plant.bd());
        let mut b = DMatrix::<f64>::zeros(n, nu);
        b.view_mut((0, 0), (nx, nu)).copy_from(plant.b());
        let mut c = DMatrix::<f64>::zeros(ny, n);
        c.view_mut((0, 0), (ny, nx)).copy_from(plant.c());
        c.view_mut((0, nx), (ny, nd)).copy_from(plant.cd());
        Ok(Self {
            bd: plant.bd().clone(),
            cd: plant.cd().clone(),
            ad: DMatrix::identity(nd, nd),
            states: (0..nd)
                .map(|channel| DisturbanceState::Constant { channel })
                .collect(),
            harmonics: None,
            plant,
            a,
            b,
            c,
            kind,
            rank: r,
        })
    }

    /// The model of [`AugmentedModel::new`] with the oscillator pairs of
    /// `set` appended after the constant states (see [`crate::harmonic`]):
    /// on the input side one pair per column of the plant's `B_d` (the
    /// cosine enters through that column), on the output side one pair per
    /// output (the cosine is added to it).
    ///
    /// Errors, besides those of [`AugmentedModel::new`]: the set's own
    /// rules ([`HarmonicSet::validate`]: > 0 Hz, below Nyquist), and
    /// [`CoreError::Harmonic`] for a harmonic within
    /// [`HARMONIC_POLE_DISTANCE`] of a pole of `A`, or one the PBH test of
    /// the augmented pair at `e^{j theta}` finds unobservable (an input and
    /// an output harmonic of the same order on a plant whose outputs cannot
    /// tell a force from a sensor signal, for one).
    pub fn with_harmonics(plant: DiscreteLti, set: &HarmonicSet) -> Result<Self> {
        let base = Self::new(plant)?;
        let ts = base.ts();
        set.validate(ts)?;
        let Dims { nx, ny, nd, .. } = base.plant.dims();
        let n_h = set.states(nd, ny);
        let nd_all = nd + n_h;
        let poles = eigenvalues(base.plant.a())?;
        let mut bd = DMatrix::<f64>::zeros(nx, nd_all);
        let mut cd = DMatrix::<f64>::zeros(ny, nd_all);
        let mut ad = DMatrix::<f64>::identity(nd_all, nd_all);
        bd.view_mut((0, 0), (nx, nd)).copy_from(base.plant.bd());
        cd.view_mut((0, 0), (ny, nd)).copy_from(base.plant.cd());
        let mut states = base.states.clone();
        let mut col = nd;
        for &h in &set.harmonics {
            let theta = set.angle(h, ts);
            let lambda = nalgebra::Complex::new(theta.cos(), theta.sin());
            if poles
                .iter()
                .any(|p| (p - lambda).norm() < HARMONIC_POLE_DISTANCE)
            {
                return Err(CoreError::Harmonic {
                    order: h.order,
                    side: h.side.name(),
                    frequency_hz: set.frequency_hz(h),
                    rule: "sits on a pole of the plant (no periodic steady state to aim at)",
                });
            }
            let channels = match h.side {
                HarmonicSide::Input => nd,
                HarmonicSide::Output => ny,
            };
            for channel in 0..channels {
                match h.side {
                    HarmonicSide::Input => bd
                        .column_mut(col)
                        .copy_from(&base.plant.bd().column(channel)),
                    HarmonicSide::Output => cd[(channel, col)] = 1.0,
                }
                let (c, s) = (theta.cos(), theta.sin());
                ad[(col, col)] = c;
                ad[(col, col + 1)] = -s;
                ad[(col + 1, col)] = s;
                ad[(col + 1, col + 1)] = c;
                for quadrature in [false, true] {
                    states.push(DisturbanceState::Harmonic {
                        harmonic: h,
                        channel,
                        quadrature,
                    });
                }
                col += 2;
            }
        }
        let n = nx + nd_all;
        let mut a = DMatrix::<f64>::zeros(n, n);
        a.view_mut((0, 0), (nx, nx)).copy_from(base.plant.a());
        a.view_mut((0, nx), (nx, nd_all)).copy_from(&bd);
        a.view_mut((nx, nx), (nd_all, nd_all)).copy_from(&ad);
        let mut b = DMatrix::<f64>::zeros(n, base.b.ncols());
        b.view_mut((0, 0), (nx, b.ncols()))
            .copy_from(base.plant.b());
        let mut c = DMatrix::<f64>::zeros(ny, n);
        c.view_mut((0, 0), (ny, nx)).copy_from(base.plant.c());
        c.view_mut((0, nx), (ny, nd_all)).copy_from(&cd);
        for &h in &set.harmonics {
            let theta = set.angle(h, ts);
            let lambda = nalgebra::Complex::new(theta.cos(), theta.sin());
            if unobservable_at(&c, &a, lambda) {
                return Err(CoreError::Harmonic {
                    order: h.order,
                    side: h.side.name(),
                    frequency_hz: set.frequency_hz(h),
                    rule: "is not detectable: rank [A_a - e^{j theta} I; C_a] < nx + nd \
                           (the PBH analogue of eq 12 at its frequency)",
                });
            }
        }
        Ok(Self {
            a,
            b,
            c,
            bd,
            cd,
            ad,
            states,
            harmonics: Some(set.clone()),
            ..base
        })
    }

    /// The plant model it was built from.
    pub fn plant(&self) -> &DiscreteLti {
        &self.plant
    }
    /// Augmented state matrix `[A B_d; 0 I]` (`(nx+nd) x (nx+nd)`).
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Augmented input matrix `[B; 0]` (`(nx+nd) x nu`).
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Augmented output matrix `[C C_d]` (`ny x (nx+nd)`).
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
    /// `B_d` of every disturbance state, constant and harmonic (`nx x nd`).
    pub fn bd(&self) -> &DMatrix<f64> {
        &self.bd
    }
    /// `C_d` of every disturbance state (`ny x nd`).
    pub fn cd(&self) -> &DMatrix<f64> {
        &self.cd
    }
    /// The disturbance dynamics `A_d` (`nd x nd`): `I` on the constant
    /// states, a rotation by `theta = 2 pi h f Ts` on each oscillator pair.
    pub fn ad(&self) -> &DMatrix<f64> {
        &self.ad
    }
    /// What each disturbance state is, in order.
    pub fn disturbance_states(&self) -> &[DisturbanceState] {
        &self.states
    }
    /// The harmonic set, if the model has oscillator states.
    pub fn harmonics(&self) -> Option<&HarmonicSet> {
        self.harmonics.as_ref()
    }
    /// Number of constant disturbance states (the first ones).
    pub fn constant_states(&self) -> usize {
        self.plant.dims().nd
    }
    /// Which disturbance model this is.
    pub fn kind(&self) -> DisturbanceModel {
        self.kind
    }
    /// The rank of eq (12) (equal to `nx + nd`).
    pub fn rank_eq12(&self) -> usize {
        self.rank
    }
    /// Dimensions (of the plant and the disturbance: `nd` counts the
    /// constant and the harmonic states).
    pub fn dims(&self) -> Dims {
        Dims {
            nd: self.states.len(),
            ..self.plant.dims()
        }
    }
    /// Sample time \[s\].
    pub fn ts(&self) -> f64 {
        self.plant.ts()
    }
}

/// Numerical rank of `[A - I, B_d; C, C_d]` (eq 12), with each column scaled
/// to unit norm first so that the units of `x` and `d` do not matter (an
/// error for a non-finite model, [`rank`]).
pub fn eq12_rank(plant: &DiscreteLti) -> Result<usize> {
    let Dims { nx, ny, nd, .. } = plant.dims();
    let mut m = DMatrix::<f64>::zeros(nx + ny, nx + nd);
    let mut a_minus_i = plant.a().clone();
    for i in 0..nx {
        a_minus_i[(i, i)] -= 1.0;
    }
    m.view_mut((0, 0), (nx, nx)).copy_from(&a_minus_i);
    m.view_mut((0, nx), (nx, nd)).copy_from(plant.bd());
    m.view_mut((nx, 0), (ny, nx)).copy_from(plant.c());
    m.view_mut((nx, nx), (ny, nd)).copy_from(plant.cd());
    for mut col in m.column_iter_mut() {
        let n = col.norm();
        if n > 0.0 {
            col /= n;
        }
    }
    rank(&m, RANK_RTOL)
}
