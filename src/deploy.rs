//! The exported design run by the `no_std` run time ([`amb_embedded`])
//! behind the std [`Control`] trait, so that the simulator (and any std
//! program) can run exactly the code a controller board runs.

use amb_core::traits::{
    Control, EstimatorStatus, MeasurementFault, SolveOutcome, SolveStatus, TargetStatus,
};
use amb_core::{controller::PeriodStatus, CoreError, Dims, Result};
use amb_embedded as emb;
use emb::Real;
use nalgebra::DVector;

/// A 1-DOF design of the paper's shape (`nx = 2`, `nu = ny = 1`, N = 12)
/// with `ND` disturbance states (`NA = 2 + ND`) on the embedded run time,
/// as a [`Control`]: [`EmbeddedPaperControl`] (the paper's, `ND = 1`) or
/// [`EmbeddedHarmonicControl`] (a constant state and one harmonic pair,
/// `ND = 3`; [`Control::follow`] turns it at a measured frequency), in the
/// run time's scalar `T`: `f64`, or `f32` as on a single-precision FPU
/// ([`EmbeddedPaperControlF32`]; the design's numbers, the measurement and
/// the reference rounded to `f32` once, the input and estimates read back
/// exactly).
#[derive(Debug, Clone)]
pub struct EmbeddedOneDof<const ND: usize, const NA: usize, T: Real = f64> {
    inner: emb::Controller<Box<emb::Design<2, ND, NA, 1, 1, 12, T>>, 2, ND, NA, 1, 1, 12, T>,
    /// The design's period as exported \[s\] (in `f32` it would not be the
    /// closed loop's).
    ts: f64,
    x_hat: DVector<f64>,
    d_hat: DVector<f64>,
    u: DVector<f64>,
}

/// The paper's design on the embedded run time.
pub type EmbeddedPaperControl = EmbeddedOneDof<1, 3>;

/// The paper's design on the embedded run time in single precision.
pub type EmbeddedPaperControlF32 = EmbeddedOneDof<1, 3, f32>;

/// The paper's rig with one harmonic pair (e.g. the `harmonic`
/// scenario's 120 Hz force state) on the embedded run time.
pub type EmbeddedHarmonicControl = EmbeddedOneDof<3, 5>;

impl<const ND: usize, const NA: usize, T: Real> EmbeddedOneDof<ND, NA, T> {
    /// Loads the design from the bytes of
    /// [`DesignArtefact::to_bytes`](amb_mpc::DesignArtefact::to_bytes).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        let exported = emb::Design::<2, ND, NA, 1, 1, 12>::from_bytes(bytes).map_err(|e| {
            CoreError::InvalidParameter {
                what: "embedded design bytes (a 1-DOF shape: nx 2, nu 1, ny 1, N 12; nd as built)",
                value: ND as f64,
                rule: match e {
                    emb::LoadError::Magic => "do not start with AMBD",
                    emb::LoadError::Version(_) => "have another layout version",
                    emb::LoadError::Sizes => "are of another shape",
                    emb::LoadError::Length => "have the wrong length",
                    emb::LoadError::Checksum => "do not match their CRC-32 (corrupted)",
                },
            }
        })?;
        // read once in f64: the period as exported (not rounded to T), and
        // the design rounded to T once, as `from_bytes` into T rounds it
        let ts = exported.ts;
        let design = exported.cast::<T>();
        let inner =
            emb::Controller::new(Box::new(design)).map_err(|_| CoreError::InvalidParameter {
                what: "embedded design",
                value: f64::NAN,
                rule: "has non-finite numbers, crossed bounds or malformed harmonic pairs",
            })?;
        Ok(Self {
            inner,
            ts,
            x_hat: DVector::zeros(2),
            d_hat: DVector::zeros(ND),
            u: DVector::zeros(1),
        })
    }

    fn publish(&mut self) {
        let wide = |dst: &mut DVector<f64>, src: &[T]| {
            for (d, s) in dst.iter_mut().zip(src) {
                *d = s.to_f64();
            }
        };
        wide(&mut self.x_hat, &self.inner.x_hat());
        wide(&mut self.d_hat, &self.inner.d_hat());
        wide(&mut self.u, &self.inner.last_input());
    }
}

/// The std status of an embedded period.
pub fn period_status(s: &emb::Status) -> PeriodStatus {
    PeriodStatus {
        estimator: match s.estimator {
            emb::EstimatorStatus::Corrected => EstimatorStatus::Corrected,
            emb::EstimatorStatus::InputRejected => EstimatorStatus::InputRejected,
            emb::EstimatorStatus::NonFinite => {
                EstimatorStatus::PredictedOnly(MeasurementFault::NonFinite)
            }
            emb::EstimatorStatus::OutOfRange => {
                EstimatorStatus::PredictedOnly(MeasurementFault::OutOfRange)
            }
        },
        target: match s.target {
            emb::TargetStatus::Exact => TargetStatus::Exact,
            emb::TargetStatus::LeastSquares => TargetStatus::LeastSquares,
            emb::TargetStatus::Saturated => TargetStatus::Saturated,
            emb::TargetStatus::Rejected => TargetStatus::Rejected,
        },
        solve: SolveStatus {
            outcome: match s.solve.outcome {
                emb::QpOutcome::Unconstrained => SolveOutcome::Unconstrained,
                emb::QpOutcome::Optimal => SolveOutcome::Optimal,
                emb::QpOutcome::IterationLimit => SolveOutcome::IterationLimit,
                emb::QpOutcome::Failed => SolveOutcome::Failed,
            },
            iterations: s.solve.iterations,
        },
        fallback_used: s.fallback_used,
        held_previous_input: s.held_previous_input,
    }
}

fn one(v: &DVector<f64>, what: &'static str) -> Result<f64> {
    match v.as_slice() {
        [x] if x.is_finite() => Ok(*x),
        _ => Err(CoreError::InvalidParameter {
            what,
            value: v.iter().copied().next().unwrap_or(f64::NAN),
            rule: "must be one finite value",
        }),
    }
}

impl<const ND: usize, const NA: usize, T: Real> Control for EmbeddedOneDof<ND, NA, T> {
    fn sample_time(&self) -> Option<f64> {
        Some(self.ts)
    }

    fn dims(&self) -> Dims {
        Dims {
            nx: 2,
            nu: 1,
            ny: 1,
            nd: ND,
        }
    }

    #[track_caller]
    fn step(&mut self, r: &DVector<f64>, y: &DVector<f64>, u: &mut DVector<f64>) -> PeriodStatus {
        assert!(
            r.len() == 1 && y.len() == 1 && u.len() == 1,
            "EmbeddedOneDof::step: r, y and u have length 1"
        );
        let (out, status) = self.inner.step(&[T::from_f64(r[0])], &[T::from_f64(y[0])]);
        u[0] = out[0].to_f64();
        self.publish();
        period_status(&status)
    }

    fn x_hat(&self) -> &DVector<f64> {
        &self.x_hat
    }

    fn d_hat(&self) -> &DVector<f64> {
        &self.d_hat
    }

    fn reset(&mut self, x_hat: &DVector<f64>, d_hat: &DVector<f64>) -> Result<()> {
        if x_hat.len() != 2 || !x_hat.iter().all(|v| v.is_finite()) {
            return Err(CoreError::InvalidParameter {
                what: "x_hat",
                value: f64::NAN,
                rule: "must be 2 finite values",
            });
        }
        let mut d = [T::ZERO; ND];
        if d_hat.len() != ND || !d_hat.iter().all(|v| v.is_finite()) {
            return Err(CoreError::InvalidParameter {
                what: "d_hat (its length is the design's nd)",
                value: d_hat.len() as f64,
                rule: "must be nd finite values",
            });
        }
        for (o, &v) in d.iter_mut().zip(d_hat.iter()) {
            *o = T::from_f64(v);
        }
        let x = [T::from_f64(x_hat[0]), T::from_f64(x_hat[1])];
        self.inner.reset(&x, &d);
        self.publish();
        Ok(())
    }

    fn last_input(&self) -> &DVector<f64> {
        &self.u
    }

    fn set_last_input(&mut self, u: &DVector<f64>) -> Result<()> {
        let v = one(u, "last input u")?;
        self.inner.set_last_input(&[T::from_f64(v)]);
        self.publish();
        Ok(())
    }

    fn follow(&mut self, f_hz: f64) -> bool {
        self.inner.follow(T::from_f64(f_hz))
    }
}
