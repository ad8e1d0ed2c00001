//! The paper's single-axis AMB rig (Section 2, Table 1).

mod params;

pub use params::OneDofParams;
