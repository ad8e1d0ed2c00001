use crate::error::{CoreError, Result};

/// A run-time plug-in whose design data (model, gains, factorisations) is
/// kept apart from its state and scratch buffers, behind shared pointers,
/// so that a controller scheduled over many designs needs one set of
/// buffers: it keeps one instance and exchanges the design data
/// ([`swap_design`](Redesign::swap_design)), a pointer swap.
///
/// The state an exchange keeps is the plug-in's own: an estimator's
/// estimate, a target solver's last target, a backend's workspace.
pub trait Redesign: Sized {
    /// The design data alone: no buffers, moved by pointer.
    type Design;
    /// The design data of `self`, its buffers dropped (design time).
    fn into_design(self) -> Self::Design;
    /// Whether `design` has the dimensions (and form) of the active design,
    /// so that it can take over `self`'s state and buffers.
    fn accepts(&self, design: &Self::Design) -> bool;
    /// Exchanges the design data: `design` becomes active, and the design
    /// that was active is left in `design`. State and buffers are kept. No
    /// allocation. An error (and no change) when [`accepts`](Redesign::accepts)
    /// is `false`.
    fn swap_design(&mut self, design: &mut Self::Design) -> Result<()>;
}

/// The error of a refused [`Redesign::swap_design`].
pub fn incompatible_design(what: &'static str) -> CoreError {
    CoreError::InvalidParameter {
        what,
        value: f64::NAN,
        rule: "a design swapped in must have the dimensions and form of the active one",
    }
}
