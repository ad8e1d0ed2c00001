//! Problem dimensions shared by every plug-in.

/// Dimensions of a plant model and its disturbance model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Dims {
    /// Number of plant states `nx`.
    pub nx: usize,
    /// Number of manipulated inputs `nu` (control currents).
    pub nu: usize,
    /// Number of measured outputs `ny`.
    pub ny: usize,
    /// Number of integrating disturbances `nd`.
    pub nd: usize,
}

impl Dims {
    /// Size of the augmented state `[x; d]` of eq (10): `nx + nd`.
    pub fn n_aug(&self) -> usize {
        self.nx + self.nd
    }
}
