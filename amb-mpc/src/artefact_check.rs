//! The checks of a [`DesignArtefact`]: every matrix the size its
//! dimensions give, the horizon and sizes in range, the period finite and
//! positive. A design read from JSON is checked as it is read (issue 36: a
//! tampered file used to deserialise and then panic in `to_bytes`), and
//! [`DesignArtefact::check`] checks one built by hand.

use crate::artefact::{ArtefactDims, DesignArtefact, ARTEFACT_SCHEMA_VERSION};
#[cfg(feature = "serde")]
use crate::artefact::{
    EstimatorArtefact, HarmonicArtefact, ModelArtefact, Provenance, QpArtefact, TargetArtefact,
};
use crate::error::{MpcError, Result};

/// The largest of each size an artefact may have.
const MAX_DIM: usize = 64;
/// The longest horizon.
const MAX_HORIZON: usize = 500;
/// The most decision variables `N nu`.
const MAX_NZ: usize = 2000;

fn bad(message: String) -> MpcError {
    MpcError::Artefact(message)
}

fn len(name: &str, v: &[f64], rows: usize, cols: usize) -> Result<()> {
    if v.len() == rows * cols {
        Ok(())
    } else {
        Err(bad(format!(
            "{name} has {} entries, its shape {rows} x {cols} needs {}",
            v.len(),
            rows * cols
        )))
    }
}

impl DesignArtefact {
    /// Checks the artefact before it is used: the schema version, the
    /// sizes (each at most 64, the horizon 1 to 500, `N nu` at most 2000),
    /// the period (finite, > 0), and every matrix's length against them.
    pub fn check(&self) -> Result<()> {
        if self.schema_version != ARTEFACT_SCHEMA_VERSION {
            return Err(bad(format!(
                "schema_version {} (this amb-mpc reads {ARTEFACT_SCHEMA_VERSION})",
                self.schema_version
            )));
        }
        let ArtefactDims { nx, nu, ny, nd } = self.dims;
        if [nx, nu, ny].contains(&0) || [nx, nu, ny, nd].iter().any(|&d| d > MAX_DIM) {
            return Err(bad(format!(
                "dims nx {nx}, nu {nu}, ny {ny}, nd {nd}: nx, nu, ny must be 1 to {MAX_DIM}, nd 0 to {MAX_DIM}"
            )));
        }
        if !(1..=MAX_HORIZON).contains(&self.horizon) || self.horizon * nu > MAX_NZ {
            return Err(bad(format!(
                "horizon {} with nu {nu}: the horizon must be 1 to {MAX_HORIZON} and N nu at most {MAX_NZ}",
                self.horizon
            )));
        }
        if !(self.ts_s.is_finite() && self.ts_s > 0.0) {
            return Err(bad(format!("ts_s {} must be finite and > 0", self.ts_s)));
        }
        let (na, nz) = (nx + nd, self.horizon * nu);
        let e = &self.estimator;
        for (name, v) in [
            ("estimator.corrected", &e.corrected),
            ("estimator.open_loop", &e.open_loop),
        ] {
            len(name, v, na + ny, na + nu + 2 * ny)?;
        }
        len("estimator.gain", &e.gain, na, ny)?;
        len("estimator.filter_gain", &e.filter_gain, na, ny)?;
        len("u_min", &self.u_min, nu, 1)?;
        len("u_max", &self.u_max, nu, 1)?;
        len("lq_gain", &self.lq_gain, nu, nx)?;
        len("target.t_r", &self.target.t_r, nx + nu, ny)?;
        len("target.t_d", &self.target.t_d, nx + nu, nd)?;
        if let Some(s) = &self.target.saturation {
            len("target.saturation.h_inv", &s.h_inv, nu, nu)?;
            len("target.saturation.hessian", &s.hessian, nu, nu)?;
            len("target.saturation.g_t_qs", &s.g_t_qs, nu, ny)?;
            len("target.saturation.g_d", &s.g_d, ny, nd)?;
            len("target.saturation.s_u", &s.s_u, nx, nu)?;
            len("target.saturation.s_d", &s.s_d, nx, nd)?;
        }
        let q = &self.qp;
        len("qp.h_inv", &q.h_inv, nz, nz)?;
        len("qp.hessian", &q.hessian, nz, nz)?;
        len("qp.hinv_f", &q.hinv_f, nz, nx)?;
        len("qp.hinv_f_c", &q.hinv_f_c, nz, nx)?;
        len("model.a", &self.model.a, nx, nx)?;
        len("model.b", &self.model.b, nx, nu)?;
        len("model.bd", &self.model.bd, nx, nd)?;
        if let Some(h) = &self.harmonic {
            if h.order.len() != nd {
                return Err(bad(format!(
                    "harmonic.order has {} entries, nd is {nd}",
                    h.order.len()
                )));
            }
            len("harmonic.rotation", &h.rotation, nd, 2)?;
            len("harmonic.t_h", &h.t_h, nx + nu, nd)?;
            len("harmonic.bound_shift", &h.bound_shift, nz, nd)?;
            len("harmonic.c_d", &h.c_d, ny, nd)?;
            len("harmonic.m_c_d", &h.m_c_d, na, nd)?;
        }
        Ok(())
    }
}

/// A [`DesignArtefact`] as read, before [`DesignArtefact::check`]: the same
/// fields.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
pub(crate) struct Unchecked {
    schema_version: u32,
    ts_s: f64,
    horizon: usize,
    dims: ArtefactDims,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    lq_gain: Vec<f64>,
    fallback: bool,
    estimator: EstimatorArtefact,
    target: TargetArtefact,
    qp: QpArtefact,
    model: ModelArtefact,
    #[serde(default)]
    harmonic: Option<HarmonicArtefact>,
    provenance: Provenance,
}

#[cfg(feature = "serde")]
impl TryFrom<Unchecked> for DesignArtefact {
    type Error = MpcError;

    fn try_from(u: Unchecked) -> Result<Self> {
        let a = DesignArtefact {
            schema_version: u.schema_version,
            ts_s: u.ts_s,
            horizon: u.horizon,
            dims: u.dims,
            u_min: u.u_min,
            u_max: u.u_max,
            lq_gain: u.lq_gain,
            fallback: u.fallback,
            estimator: u.estimator,
            target: u.target,
            qp: u.qp,
            model: u.model,
            harmonic: u.harmonic,
            provenance: u.provenance,
        };
        a.check()?;
        Ok(a)
    }
}
