//! The coupled (centralised) design's prediction model and per-axis weights.

use amb_mpc::OfMpcSpec;

use crate::compose::CoupledModel;

/// The coupled design's prediction model and its per-axis weights; the
/// rest of the design (`r`, `v`, `N`, `Ts`, the estimator form and the
/// bound) comes from the axis spec it is laid over ([`CentralisedSpec::spec`]).
///
/// The defaults put the current loops in the model and weight velocity
/// more than the paper's 1-DOF rig does, in both the cost and the
/// estimator: at 30,000 rpm the forward conical whirl then has a
/// closed-loop damping ratio of about 12 % (2 % with the rigid model and
/// the paper's weights) and the loop stays stable with a design up to
/// about 3,000 rpm away from the actual speed (500 rpm before).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, default)
)]
pub struct CentralisedSpec {
    /// Whether the four current loops (lag `L0 / K_p`) are in the
    /// prediction model (default true).
    pub current_loops: bool,
    /// Diagonal of the state weight per axis: `[s, v]` with the rigid
    /// model, `[s, v, i]` with the current loops (default `[5e6, 10, 0]`;
    /// units `1/m^2`, `s^2/m^2`, `1/A^2` per `A^2` of cost).
    pub q: Vec<f64>,
    /// Diagonal of the estimator's process-noise covariance per axis:
    /// `[s, v, d]` or `[s, v, i, d]` (default `[4e-10, 4e-6, 1e-6, 1]` in
    /// `[m^2, (m/s)^2, A^2, N^2]`).
    pub w: Vec<f64>,
}

impl Default for CentralisedSpec {
    fn default() -> Self {
        Self {
            current_loops: true,
            q: vec![5e6, 10.0, 0.0],
            w: vec![4e-10, 4e-6, 1e-6, 1.0],
        }
    }
}

impl CentralisedSpec {
    /// The prediction model.
    pub fn model(&self) -> CoupledModel {
        if self.current_loops {
            CoupledModel::WithCurrentLoops
        } else {
            CoupledModel::Rigid
        }
    }

    /// States per axis of the model: 2 (`[s, v]`) or 3 (`[s, v, i]`).
    pub fn states_per_axis(&self) -> usize {
        if self.current_loops {
            3
        } else {
            2
        }
    }

    /// `base` (one axis's spec with the rotor's bound) with this spec's
    /// per-axis weights.
    pub fn spec(&self, base: &OfMpcSpec) -> OfMpcSpec {
        OfMpcSpec {
            q: self.q.clone(),
            w: self.w.clone(),
            ..base.clone()
        }
    }
}
