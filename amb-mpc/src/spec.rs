//! The one design pipeline of an offset-free MPC, from a continuous-time
//! plant model to a controller (Sections 3-4 of the paper):
//!
//! ```text
//! ContinuousLti --ZOH (eq 9)--> DiscreteLti --input disturbance (eq 10, 12)--> AugmentedModel
//!   --> SteadyStateKalman (eq 13, W, V)
//!   --> MpcDesign: targets (eq 17), condensed MPC (eq 15-16), terminal cost P (eq 18)
//!   --> OffsetFreeMpc with the clipped LQ law as its fallback
//! ```
//!
//! [`OfMpcSpec`] holds the numbers a user chooses (Tables 2-3 and Section
//! 4.1 by default) with diagonal weights; [`OfMpcSpec::design`] runs the
//! pipeline on any model and returns an [`OfMpcDesign`], from which
//! controllers with any backend are built.

use amb_core::augment::AugmentedModel;
use amb_core::discretise::zoh;
use amb_core::harmonic::{Harmonic, HarmonicSet, HarmonicSide};
use amb_core::model::ContinuousLti;
use amb_core::traits::MpcBackend;
use amb_core::Dims;
use amb_estimators::{EstimatorForm, KalmanSettings, SteadyStateKalman};
use nalgebra::{DMatrix, DVector};

use crate::backend::ActiveSetBackend;
use crate::design::{MpcDesign, OffsetFreeMpc};
use crate::error::{MpcError, Result};
use crate::settings::MpcSettings;
use crate::targets::HarmonicObjective;

/// The paper's controller period: 5 kHz (Section 4.1).
pub const PAPER_TS: f64 = 200e-6;

/// Which controller the pipeline builds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Formulation {
    /// The offset-free MPC: targets from eq (17), `d_hat` in the prediction.
    #[default]
    OffsetFree,
    /// The paper's plain MPC of Fig. 5b: targets at the origin, no
    /// disturbance in the prediction (the estimator still runs).
    Plain,
}

impl Formulation {
    /// The name used on command lines and in JSON: `of-mpc` or `mpc`.
    pub fn name(self) -> &'static str {
        match self {
            Self::OffsetFree => "of-mpc",
            Self::Plain => "mpc",
        }
    }
}

/// Which controller a configuration builds from its [`OfMpcSpec`]
/// (`[controller] kind`): the names `of-mpc` (the default), `mpc` and
/// `nonlinear`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum ControllerKind {
    /// The offset-free MPC (targets from eq 17, `d_hat` in the prediction).
    #[default]
    OfMpc,
    /// The paper's plain MPC of Fig. 5b (targets at the origin, no
    /// disturbance in the prediction).
    Mpc,
    /// The nonlinear OF-MPC (Section 6's outlook): eq (2) in the
    /// prediction, the extended Kalman filter, one real-time iteration a
    /// period, the OF-MPC of the same spec beside it as the fallback
    /// ([`crate::nonlinear::NonlinearOfMpc::from_spec`]).
    Nonlinear,
}

impl ControllerKind {
    /// The linear pipeline's formulation (for the nonlinear controller:
    /// that of its fallback, the OF-MPC).
    pub fn formulation(self) -> Formulation {
        match self {
            Self::OfMpc | Self::Nonlinear => Formulation::OffsetFree,
            Self::Mpc => Formulation::Plain,
        }
    }

    /// The name used on command lines, in configurations and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Self::Nonlinear => "nonlinear",
            _ => self.formulation().name(),
        }
    }

    /// `true` for the default, the OF-MPC (a spec's `kind` is written out
    /// only when it is another).
    pub fn is_default(&self) -> bool {
        *self == Self::OfMpc
    }
}

/// The design choices of one offset-free MPC, with diagonal weights and
/// noise covariances. Defaults: the paper's Tables 2-3 and Section 4.1 for
/// the 1-DOF rig (`x = [q [m], v [m/s]]`, `u = i_c [A]`, `d` \[N\]).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct OfMpcSpec {
    /// Controller sample time `Ts` \[s\] (default 200e-6: the paper's 5 kHz).
    pub ts: f64,
    /// Prediction and control horizon `N` (default 12, Table 3).
    pub horizon: usize,
    /// Diagonal of the state weight `Q`, one entry per model state
    /// (default `[5e6, 0.1]` on `[q, v]`, Table 3; units `1/m^2`, `s^2/m^2`
    /// per `A^2` of cost).
    pub q: Vec<f64>,
    /// Input weight: `R = r I` (default 1, Table 3).
    pub r: f64,
    /// Input bound `|u_i| <= u_max` \[A\] (default 5, eq 16).
    pub u_max: f64,
    /// Diagonal of the process-noise covariance `W` of the augmented state
    /// `[x; d]` (default `[4e-10, 4e-10, 1]` in `[m^2, (m/s)^2, N^2]`,
    /// Table 2).
    pub w: Vec<f64>,
    /// Measurement-noise covariance: `V = v I` \[m^2\] (default 4e-10, Table 2).
    pub v: f64,
    /// Estimator form: `predictor` (eq 13, the default) or `filter`.
    pub form: EstimatorForm,
    /// Harmonic disturbance states beside the constant ones (`None`: the
    /// paper's constant model only).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub harmonic: Option<HarmonicSpec>,
    /// Which controller is built from this spec where a configuration
    /// chooses (`[controller] kind`; default the OF-MPC, not written out).
    /// [`design`](Self::design) runs the linear pipeline whatever it says
    /// (for `Nonlinear` that is the fallback's design): the caller passes
    /// the formulation, e.g. `kind.formulation()`.
    #[cfg_attr(
        feature = "serde",
        serde(skip_serializing_if = "ControllerKind::is_default")
    )]
    pub kind: ControllerKind,
}

/// Harmonic disturbance states of a design ([`amb_core::harmonic`]): the
/// frequency, the harmonics, their process noise and the objective of
/// their periodic targets ([`HarmonicObjective`]).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct HarmonicSpec {
    /// Fundamental frequency `f` \[Hz\] (harmonic `h` is at `h f`; for a
    /// rotor the spin frequency `Omega / 2 pi`).
    pub fundamental_hz: f64,
    /// The harmonics, each on the input (force) or the output (sensor) side.
    pub harmonics: Vec<Harmonic>,
    /// Process-noise covariance of each oscillator state, one entry per
    /// harmonic (\[N^2\] on the input side, \[m^2\] on the output side, as
    /// the constant state's entry of `w`): how fast its amplitude and phase
    /// may drift.
    pub w: Vec<f64>,
    /// What the periodic targets keep at zero (default: centring).
    #[cfg_attr(feature = "serde", serde(default))]
    pub objective: HarmonicObjective,
}

impl HarmonicSpec {
    /// One harmonic of order `order` on `side` at `order * fundamental_hz`
    /// with process noise `w` and the centring objective.
    pub fn single(fundamental_hz: f64, order: u32, side: HarmonicSide, w: f64) -> Self {
        Self {
            fundamental_hz,
            harmonics: vec![Harmonic { order, side }],
            w: vec![w],
            objective: HarmonicObjective::Centring,
        }
    }

    /// The set of harmonics (for [`AugmentedModel::with_harmonics`]).
    pub fn set(&self) -> HarmonicSet {
        HarmonicSet {
            fundamental_hz: self.fundamental_hz,
            harmonics: self.harmonics.clone(),
        }
    }

    /// The diagonal of `W` over the oscillator states of a plant with `nd`
    /// disturbance channels and `ny` outputs (each harmonic's entry repeated
    /// over its pairs); [`MpcError::WeightLength`] unless `w` has one entry
    /// per harmonic, and an error naming any entry that is not finite and > 0.
    pub fn w_diagonal(&self, nd: usize, ny: usize) -> Result<Vec<f64>> {
        if self.w.len() != self.harmonics.len() {
            return Err(MpcError::WeightLength {
                what: "harmonic process noise w (one entry per harmonic)",
                expected: self.harmonics.len(),
                got: self.w.len(),
            });
        }
        let mut out = Vec::new();
        for (h, &w) in self.harmonics.iter().zip(&self.w) {
            amb_core::validate::positive("harmonic process noise w", w)?;
            let states = HarmonicSet::single(self.fundamental_hz, h.order, h.side).states(nd, ny);
            out.extend(std::iter::repeat_n(w, states));
        }
        Ok(out)
    }
}

impl Default for OfMpcSpec {
    fn default() -> Self {
        Self {
            ts: PAPER_TS,
            horizon: 12,
            q: vec![5e6, 0.1],
            r: 1.0,
            u_max: 5.0,
            w: vec![4e-10, 4e-10, 1.0],
            v: 4e-10,
            form: EstimatorForm::Predictor,
            harmonic: None,
            kind: ControllerKind::OfMpc,
        }
    }
}

/// `"predictor"` or `"filter"`.
pub fn form_str(form: EstimatorForm) -> &'static str {
    match form {
        EstimatorForm::Predictor => "predictor",
        EstimatorForm::Filter => "filter",
    }
}

/// The products of [`OfMpcSpec::design`].
#[derive(Debug, Clone)]
pub struct OfMpcDesign {
    /// The discretised model augmented with the input disturbance (eq 10).
    pub model: AugmentedModel,
    /// The steady-state Kalman estimator (eq 13).
    pub kalman: SteadyStateKalman,
    /// Targets (eq 17) and the condensed MPC (eq 15-16, 18).
    pub mpc: MpcDesign,
}

impl OfMpcDesign {
    /// A controller with `backend` and the clipped LQ law as its fallback.
    pub fn controller_with<B: MpcBackend>(
        &self,
        backend: B,
    ) -> Result<OffsetFreeMpc<SteadyStateKalman, B>> {
        self.mpc
            .controller(self.kalman.clone(), backend)?
            .with_fallback(self.mpc.lq_backend())
            .map_err(MpcError::from)
    }

    /// The controller with the exact active-set backend (allocation-free)
    /// and the LQ fallback.
    pub fn controller(&self) -> Result<ActiveSetOfMpc> {
        self.controller_with(self.mpc.active_set_backend()?)
    }
}

impl OfMpcSpec {
    /// The spec for `axes` identical axes stacked quantity-major, as in a
    /// rotor's bearing coordinates `x = [s_1..s_n, v_1..v_n]`,
    /// `d = [d_1..d_n]`: every diagonal entry repeated `axes` times in place.
    pub fn replicated(&self, axes: usize) -> Self {
        let rep = |v: &[f64]| -> Vec<f64> {
            v.iter()
                .flat_map(|&x| std::iter::repeat_n(x, axes))
                .collect()
        };
        Self {
            q: rep(&self.q),
            w: rep(&self.w),
            ..self.clone()
        }
    }

    /// The Kalman settings for a model of dimensions `dims`: `W = diag(w)`,
    /// `V = v I`, the form, and measurements beyond `max_abs_measurement`
    /// (e.g. the air gap \[m\]) rejected.
    pub fn kalman_settings(&self, dims: Dims, max_abs_measurement: f64) -> KalmanSettings {
        let mut s = KalmanSettings::new(
            DMatrix::from_diagonal(&DVector::from_column_slice(&self.w)),
            DMatrix::identity(dims.ny, dims.ny) * self.v,
        )
        .with_form(self.form);
        s.max_abs_measurement = max_abs_measurement;
        s
    }

    /// The MPC settings for a model of dimensions `dims`: `Q = diag(q)`,
    /// `R = r I`, `|u_i| <= u_max`, in `formulation`.
    pub fn mpc_settings(&self, dims: Dims, formulation: Formulation) -> MpcSettings {
        let s = MpcSettings::new(
            self.horizon,
            DMatrix::from_diagonal(&DVector::from_column_slice(&self.q)),
            DMatrix::identity(dims.nu, dims.nu) * self.r,
            self.u_max,
        );
        match formulation {
            Formulation::OffsetFree => s,
            Formulation::Plain => s.plain(),
        }
    }

    /// Checks the numbers that do not depend on a model: `ts`, `u_max`,
    /// `r`, `v` finite and positive, `horizon >= 1`.
    pub fn validate(&self) -> Result<()> {
        for (what, v) in [
            ("sample time Ts [s]", self.ts),
            ("input bound u_max [A]", self.u_max),
            ("input weight r", self.r),
            ("measurement noise covariance v [m^2]", self.v),
        ] {
            amb_core::validate::positive(what, v)?;
        }
        if self.horizon == 0 {
            return Err(MpcError::Horizon(0));
        }
        // N nu against MpcSettings::MAX_DECISION_VARIABLES is checked with
        // the model's nu, before anything is allocated
        Ok(())
    }

    /// Runs the pipeline on the continuous-time `model` (with its input
    /// disturbance `B_d`): ZOH at `ts` (eq 9), augmentation and eq (12)
    /// (with the oscillator states of [`OfMpcSpec::harmonic`] when given,
    /// checked by [`AugmentedModel::with_harmonics`]),
    /// the Kalman predictor or filter (eq 13), targets and MPC (eq 15-18).
    /// `max_abs_measurement` bounds plausible readings (units of `y`).
    pub fn design(
        &self,
        model: &ContinuousLti,
        max_abs_measurement: f64,
        formulation: Formulation,
    ) -> Result<OfMpcDesign> {
        self.validate()?;
        let dims = model.state_space().dims();
        for (what, got, expected) in [
            ("diagonal of Q (one entry per state)", self.q.len(), dims.nx),
            (
                "diagonal of W (one entry per augmented state [x; d])",
                self.w.len(),
                dims.n_aug(),
            ),
        ] {
            if got != expected {
                return Err(MpcError::WeightLength {
                    what,
                    expected,
                    got,
                });
            }
        }
        let plant = zoh(model, self.ts)?;
        let (aug, kalman_settings, mpc_settings) = match &self.harmonic {
            None => (
                AugmentedModel::new(plant)?,
                self.kalman_settings(dims, max_abs_measurement),
                self.mpc_settings(dims, formulation),
            ),
            Some(h) => {
                let mut w = self.w.clone();
                w.extend(h.w_diagonal(dims.nd, dims.ny)?);
                let aug = AugmentedModel::with_harmonics(plant, &h.set())?;
                let ks =
                    Self { w, ..self.clone() }.kalman_settings(aug.dims(), max_abs_measurement);
                let mut ms = self.mpc_settings(dims, formulation);
                ms.harmonic_objective = h.objective.clone();
                (aug, ks, ms)
            }
        };
        let kalman = SteadyStateKalman::new(&aug, kalman_settings)?;
        let mpc = MpcDesign::new(&aug, mpc_settings)?;
        Ok(OfMpcDesign {
            model: aug,
            kalman,
            mpc,
        })
    }
}

/// The controller [`OfMpcDesign::controller`] builds: Kalman estimator,
/// eq (17) targets, the exact active-set backend, the LQ fallback.
pub type ActiveSetOfMpc = OffsetFreeMpc<SteadyStateKalman, ActiveSetBackend>;
