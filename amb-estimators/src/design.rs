//! The design-time part shared by both Kalman estimators: the augmented
//! model, validated settings and the steady-state gains.

use amb_core::augment::AugmentedModel;
use amb_core::riccati::{kalman_gains, KalmanGains};
use amb_core::{CoreError, Dims};
use nalgebra::DMatrix;

use crate::error::Result;
use crate::settings::KalmanSettings;

/// A validated Kalman design for the augmented model of eq (10).
///
/// The steady-state gains solve the filter Riccati equation (the dual of
/// eq 18) with `W`, `V` and the cross-covariance `N`:
/// `L = (A S C' + N)(C S C' + V)^-1` (predictor, eq 13) and
/// `M = S C' (C S C' + V)^-1` (filter).
#[derive(Debug, Clone, PartialEq)]
pub struct KalmanDesign {
    pub(crate) dims: Dims,
    pub(crate) a: DMatrix<f64>,
    pub(crate) b: DMatrix<f64>,
    pub(crate) c: DMatrix<f64>,
    pub(crate) gains: KalmanGains,
    /// `N (C S C' + V)^-1`: the part of `L` that is not `A M`.
    pub(crate) g_innovation: DMatrix<f64>,
    /// Decorrelated model for the time-varying filter: `A - N V^-1 C`.
    pub(crate) a_decorrelated: DMatrix<f64>,
    /// `W - N V^-1 N'`.
    pub(crate) w_decorrelated: DMatrix<f64>,
    /// `N V^-1` (the known-input term of the decorrelated model).
    pub(crate) g_measurement: DMatrix<f64>,
    pub(crate) settings: KalmanSettings,
    /// The oscillator pairs of harmonic disturbance states: the index of
    /// each pair's cosine state in `[x; d]` and the harmonic's order.
    pub(crate) oscillators: Vec<(usize, u32)>,
    /// Fundamental frequency of the design's oscillators \[Hz\], if any.
    pub(crate) fundamental_hz: Option<f64>,
    /// Sample time \[s\].
    pub(crate) ts: f64,
}

impl KalmanDesign {
    /// Validates `settings` against `model` and solves for the gains.
    pub fn new(model: &AugmentedModel, settings: KalmanSettings) -> Result<Self> {
        let dims = model.dims();
        settings.validate(dims)?;
        let (n, ny) = (dims.n_aug(), dims.ny);
        let cross = settings
            .cross
            .clone()
            .unwrap_or_else(|| DMatrix::zeros(n, ny));
        let gains = kalman_gains(model.a(), model.c(), &settings.w, &settings.v, &cross)?;
        let innov_chol =
            gains
                .innovation_covariance
                .clone()
                .cholesky()
                .ok_or(CoreError::Singular {
                    what: "innovation covariance C S C' + V",
                })?;
        let g_innovation = innov_chol.solve(&cross.transpose()).transpose();
        let v_chol = settings
            .v
            .clone()
            .cholesky()
            .ok_or(CoreError::Singular { what: "V" })?;
        let g_measurement = v_chol.solve(&cross.transpose()).transpose();
        let a_decorrelated = model.a() - &g_measurement * model.c();
        let w_decorrelated =
            amb_core::validate::symmetrise(&(&settings.w - &g_measurement * cross.transpose()));
        let oscillators = model
            .disturbance_states()
            .iter()
            .enumerate()
            .filter_map(|(j, st)| match st {
                amb_core::harmonic::DisturbanceState::Harmonic {
                    harmonic,
                    quadrature: false,
                    ..
                } => Some((dims.nx + j, harmonic.order)),
                _ => None,
            })
            .collect();
        Ok(Self {
            oscillators,
            fundamental_hz: model.harmonics().map(|h| h.fundamental_hz),
            ts: model.ts(),
            dims,
            a: model.a().clone(),
            b: model.b().clone(),
            c: model.c().clone(),
            gains,
            g_innovation,
            a_decorrelated,
            w_decorrelated,
            g_measurement,
            settings,
        })
    }

    /// Dimensions of the plant and disturbance model.
    pub fn dims(&self) -> Dims {
        self.dims
    }
    /// Steady-state gains and covariance.
    pub fn gains(&self) -> &KalmanGains {
        &self.gains
    }
    /// Predictor gain `L = [L_x; L_d]` of eq (13) (`(nx+nd) x ny`).
    pub fn predictor_gain(&self) -> &DMatrix<f64> {
        &self.gains.l_predictor
    }
    /// Filter gain `M` (`(nx+nd) x ny`).
    pub fn filter_gain(&self) -> &DMatrix<f64> {
        &self.gains.m_filter
    }
    /// The settings it was built from.
    pub fn settings(&self) -> &KalmanSettings {
        &self.settings
    }
    /// Fundamental frequency of the harmonic disturbance states the gains
    /// were designed for \[Hz\] (`None` without them).
    pub fn fundamental_hz(&self) -> Option<f64> {
        self.fundamental_hz
    }
    /// The oscillator pairs of the harmonic disturbance states: the
    /// augmented index of each pair's cosine state (its sine is the next)
    /// and the harmonic's order (empty without them).
    pub fn oscillators(&self) -> &[(usize, u32)] {
        &self.oscillators
    }
    /// Augmented state matrix `[A B_d; 0 I]`.
    pub fn a(&self) -> &DMatrix<f64> {
        &self.a
    }
    /// Augmented input matrix `[B; 0]`.
    pub fn b(&self) -> &DMatrix<f64> {
        &self.b
    }
    /// Augmented output matrix `[C C_d]`.
    pub fn c(&self) -> &DMatrix<f64> {
        &self.c
    }
}
