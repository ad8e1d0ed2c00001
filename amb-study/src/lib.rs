//! # amb-study
//!
//! Monte Carlo studies of any experiment: parameters drawn from normal or
//! uniform distributions (relative or absolute spreads) around their
//! nominal values, an experiment given as a closure or an [`Experiment`]
//! that returns a typed metrics struct ([`Metrics`]: its figures of merit
//! by name and how the run ended), the percentiles of every figure and a
//! record per run. Run `i` draws from a generator seeded by `(seed, i)`
//! alone: a study is bit-identical for a seed whatever the number of
//! threads (`rayon` feature) or the tasks it is split into
//! ([`Study::run_indices`], [`Study::report`]).
//!
//! ```
//! use amb_study::{Draw, Metrics, Parameter, Spread, Study};
//!
//! struct Stiffness(f64);
//! impl Metrics for Stiffness {
//!     fn figures(&self) -> Vec<(String, Option<f64>)> {
//!         vec![("k_q [N/m]".into(), Some(self.0))]
//!     }
//! }
//!
//! // k_q = k_i^2 / ... : any computation of the drawn values
//! let study = Study::new(
//!     vec![Parameter { key: "i0".into(), nominal: 0.5, spread: Spread::normal_percent(2.0) }],
//!     200,
//!     7,
//! )?;
//! let report = study.run(&|d: &Draw| -> Result<_, String> {
//!     Ok(Stiffness(11400.0 * (d.values[0] / 0.5).powi(2)))
//! }, 1)?;
//! assert_eq!(report.records.len(), 200);
//! let k = &report.metrics[0];
//! assert!(k.p5 < 11400.0 && 11400.0 < k.p95);
//! # Ok::<(), amb_study::StudyError>(())
//! ```

#![warn(missing_docs)]

pub mod distribution;
pub mod error;
pub mod record;
pub mod study;
pub mod summary;

pub use distribution::{Parameter, Shape, Spread};
pub use error::StudyError;
pub use record::{Outcome, RunRecord};
pub use study::{Draw, Experiment, Metrics, Study, StudyReport, THREADS_PER_CORE};
pub use summary::{percentile, Summary};
