//! Figures of merit of a run, per level: the library's
//! [`amb_analysis::levels`].

pub use amb_analysis::levels::{
    evaluate, LevelMetrics, LevelSpec, ReferenceStep, ToneSpec, SETTLING_BAND, STEADY_WINDOW,
};
