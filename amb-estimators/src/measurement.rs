//! Classification of a measurement before it is used.

use amb_core::traits::MeasurementFault;
use nalgebra::DVector;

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
