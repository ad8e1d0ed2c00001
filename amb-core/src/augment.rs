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
use crate::model::DiscreteLti;
use crate::structure::{check_detectable, rank};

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

/// The augmented model of eq (10), validated against eq (12).
#[derive(Debug, Clone, PartialEq)]
pub struct AugmentedModel {
    plant: DiscreteLti,
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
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
                    rank: eq12_rank(&plant),
                    required: nx + nd,
                    nd,
                    ny,
                })
            }
        };
        check_detectable("C, A", plant.c(), plant.a())?;
        let r = eq12_rank(&plant);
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
            plant,
            a,
            b,
            c,
            kind,
            rank: r,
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
    /// Which disturbance model this is.
    pub fn kind(&self) -> DisturbanceModel {
        self.kind
    }
    /// The rank of eq (12) (equal to `nx + nd`).
    pub fn rank_eq12(&self) -> usize {
        self.rank
    }
    /// Dimensions (of the plant and the disturbance).
    pub fn dims(&self) -> Dims {
        self.plant.dims()
    }
    /// Sample time \[s\].
    pub fn ts(&self) -> f64 {
        self.plant.ts()
    }
}

/// Numerical rank of `[A - I, B_d; C, C_d]` (eq 12), with each column scaled
/// to unit norm first so that the units of `x` and `d` do not matter.
pub fn eq12_rank(plant: &DiscreteLti) -> usize {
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
