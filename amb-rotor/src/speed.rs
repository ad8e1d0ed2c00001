//! Spin speed units.

/// Converts a speed \[rpm\] to \[rad/s\].
pub fn rpm_to_rad_s(rpm: f64) -> f64 {
    rpm * core::f64::consts::PI / 30.0
}
