//! Classification of a measurement before it is used.

use amb_core::traits::{EstimatorStatus, MeasurementFault};
use amb_core::Dims;
use nalgebra::DVector;

/// Panics (at the caller) when `u_prev` or `y` do not have the model's lengths.
#[track_caller]
pub(crate) fn check_lengths(who: &str, dims: Dims, u_prev: &DVector<f64>, y: &DVector<f64>) {
    assert!(
        u_prev.len() == dims.nu && y.len() == dims.ny,
        "{who}::update: u_prev must have length {}, y length {}",
        dims.nu,
        dims.ny
    );
}

/// The status of a period from the measurement fault and the input check.
pub(crate) fn status(fault: Option<MeasurementFault>, u_ok: bool) -> EstimatorStatus {
    match (fault, u_ok) {
        (Some(f), _) => EstimatorStatus::PredictedOnly(f),
        (None, false) => EstimatorStatus::InputRejected,
        (None, true) => EstimatorStatus::Corrected,
    }
}

/// `None` when `y` may be used, else why not: a non-finite entry, or an
/// entry with `|y_i| > limit`.
pub fn classify(y: &DVector<f64>, limit: f64) -> Option<MeasurementFault> {
    if y.iter().any(|v| !v.is_finite()) {
        Some(MeasurementFault::NonFinite)
    } else if y.iter().any(|v| v.abs() > limit) {
        Some(MeasurementFault::OutOfRange)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies() {
        let y = |v: f64| DVector::from_element(1, v);
        assert_eq!(classify(&y(1e-4), 6e-4), None);
        assert_eq!(
            classify(&y(f64::NAN), 6e-4),
            Some(MeasurementFault::NonFinite)
        );
        assert_eq!(
            classify(&y(-f64::INFINITY), f64::INFINITY),
            Some(MeasurementFault::NonFinite)
        );
        assert_eq!(classify(&y(7e-4), 6e-4), Some(MeasurementFault::OutOfRange));
    }
}
