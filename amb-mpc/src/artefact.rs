//! The deployable design: everything one control period needs, as plain
//! numbers, with its provenance. Written as JSON for outside tools
//! (`docs/design.schema.json`), as bytes for a firmware that loads its
//! design at start-up, or as a Rust `const` for one that compiles it in;
//! the `amb-embedded` crate runs it without `std` or a heap.
//!
//! Every matrix is a flat row-major list; its shape follows from `dims`
//! and `horizon` (`n_aug = nx + nd`, `nz = horizon nu`):
//!
//! | key | shape | what |
//! |---|---|---|
//! | `estimator.gain` | `n_aug x ny` | the predictor gain `L` of eq (13) |
//! | `estimator.filter_gain` | `n_aug x ny` | the filter gain `M` |
//! | `estimator.corrected`, `estimator.open_loop` | `(n_aug + ny) x (n_aug + nu + 2 ny)` | the fused period `[z+; e+] = Psi [z; u; y; e]` |
//! | `lq_gain` | `nu x nx` | `K` of eq (18), the fallback law |
//! | `target.t_r`, `target.t_d` | `(nx + nu) x ny`, `(nx + nu) x nd` | `[x_T; u_T] = T_r r + T_d d_hat` (eq 17) |
//! | `qp.h_inv`, `qp.hessian` | `nz x nz` | the condensed Hessian `H` of eq (15-16) and its inverse |
//! | `qp.hinv_f`, `qp.hinv_f_c` | `nz x nx` | `H^-1 F`, `H^-1 F_c` |
//! | `model.a`, `model.b`, `model.bd` | `nx x nx`, `nx x nu`, `nx x nd` | the prediction model (eq 9) |
//! | `harmonic.order`, `harmonic.rotation` | `nd`, `nd x 2` | harmonic states: the order of the pair starting at each disturbance state (0 elsewhere), the design's `[cos, sin]` there |
//! | `harmonic.t_h` | `(nx + nu) x nd` | the periodic targets `[Pi; Gamma]` |
//! | `harmonic.bound_shift` | `nz x nd` | the stages' bound shifts `Gamma (A_xi^j - I)` |
//! | `harmonic.c_d`, `harmonic.m_c_d` | `ny x nd`, `n_aug x nd` | `C_a`'s disturbance columns and `M` times them (the filter form's follow) |

use std::collections::BTreeMap;
use std::fmt::Write;

use nalgebra::DMatrix;

use crate::error::{MpcError, Result};
use crate::spec::{OfMpcDesign, OfMpcSpec};
use crate::targets::TargetKind;

/// Version of the artefact's layout (JSON keys and the byte layout); 2
/// added the harmonic states.
pub const ARTEFACT_SCHEMA_VERSION: u32 = 2;

/// The layout version of [`DesignArtefact::to_bytes`]
/// (`amb_embedded::FORMAT_VERSION`): 3 closes the bytes with a CRC-32.
pub const BYTES_FORMAT_VERSION: u32 = 3;

/// The model's sizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ArtefactDims {
    /// Plant states.
    pub nx: usize,
    /// Inputs.
    pub nu: usize,
    /// Outputs.
    pub ny: usize,
    /// Disturbances.
    pub nd: usize,
}

/// The steady-state Kalman estimator (eq 13).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct EstimatorArtefact {
    /// `"predictor"` (eq 13) or `"filter"`.
    pub form: String,
    /// Predictor gain `L` (`n_aug x ny`, row-major).
    pub gain: Vec<f64>,
    /// Filter gain `M` (`n_aug x ny`, row-major).
    pub filter_gain: Vec<f64>,
    /// Measurements beyond this are rejected (units of `y`; `null`: none).
    pub max_abs_measurement: Option<f64>,
    /// `Psi` of a period with the measurement (row-major).
    pub corrected: Vec<f64>,
    /// `Psi_0` of a period without it (row-major).
    pub open_loop: Vec<f64>,
}

/// The bounded target problem.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SaturationArtefact {
    /// Inverse Hessian (`nu x nu`).
    pub h_inv: Vec<f64>,
    /// Hessian (`nu x nu`).
    pub hessian: Vec<f64>,
    /// `G' Q_s` (`nu x ny`).
    pub g_t_qs: Vec<f64>,
    /// `G_d` (`ny x nd`).
    pub g_d: Vec<f64>,
    /// `S_u` (`nx x nu`).
    pub s_u: Vec<f64>,
    /// `S_d` (`nx x nd`).
    pub s_d: Vec<f64>,
    /// Active-set iteration cap.
    pub max_iterations: u32,
}

/// The target calculation (eq 17).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TargetArtefact {
    /// `"square"`, `"minimum-norm"`, `"least-squares"` or `"origin"`.
    pub kind: String,
    /// `T_r` (`(nx + nu) x ny`).
    pub t_r: Vec<f64>,
    /// `T_d` (`(nx + nu) x nd`).
    pub t_d: Vec<f64>,
    /// The bounded target problem, used when `u_T` violates the bounds.
    pub saturation: Option<SaturationArtefact>,
}

/// The condensed QP (eq 15-16).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct QpArtefact {
    /// `H^-1` (`nz x nz`).
    pub h_inv: Vec<f64>,
    /// The condensed Hessian `H` (`nz x nz`).
    pub hessian: Vec<f64>,
    /// `H^-1 F` (`nz x nx`).
    pub hinv_f: Vec<f64>,
    /// `H^-1 F_c` (`nz x nx`).
    pub hinv_f_c: Vec<f64>,
    /// Active-set iteration cap.
    pub max_iterations: u32,
    /// The disturbance estimate enters the prediction.
    pub disturbance_in_prediction: bool,
}

/// The prediction model (eq 9).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ModelArtefact {
    /// `A` (`nx x nx`).
    pub a: Vec<f64>,
    /// `B` (`nx x nu`).
    pub b: Vec<f64>,
    /// `B_d` (`nx x nd`).
    pub bd: Vec<f64>,
}

/// The harmonic disturbance states (`amb_core::harmonic`) and what the
/// run time needs to follow a measured frequency with them.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HarmonicArtefact {
    /// The design's fundamental frequency \[Hz\].
    pub fundamental_hz: f64,
    /// Per disturbance state: the order of the oscillator pair whose
    /// cosine it is, 0 elsewhere (`nd`).
    pub order: Vec<u32>,
    /// Per disturbance state: the design's `[cos, sin]` of `2 pi h f Ts`
    /// at a pair's cosine, zero elsewhere (`nd x 2`).
    pub rotation: Vec<f64>,
    /// The periodic targets `[Pi; Gamma]` (`(nx + nu) x nd`).
    pub t_h: Vec<f64>,
    /// The stages' bound shifts `Gamma (A_xi^j - I)` (`nz x nd`).
    pub bound_shift: Vec<f64>,
    /// `C_a`'s disturbance columns (`ny x nd`).
    pub c_d: Vec<f64>,
    /// `M C_d`, `M` the filter gain (`n_aug x nd`).
    pub m_c_d: Vec<f64>,
}

/// Where a design came from.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Provenance {
    /// The `amb-mpc` version that made it.
    pub crate_version: String,
    /// The spec it was designed from, if known.
    pub spec: Option<OfMpcSpec>,
    /// The plant parameters (name and SI value), if given.
    pub plant: BTreeMap<String, f64>,
}

/// A whole controller design, ready to deploy. Read from JSON, it is
/// checked ([`DesignArtefact::check`]) as it is read.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(try_from = "crate::artefact_check::Unchecked")
)]
pub struct DesignArtefact {
    /// [`ARTEFACT_SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Controller period \[s\].
    pub ts_s: f64,
    /// Prediction horizon `N`.
    pub horizon: usize,
    /// Sizes.
    pub dims: ArtefactDims,
    /// Input bounds \[units of u\].
    pub u_min: Vec<f64>,
    /// See `u_min`.
    pub u_max: Vec<f64>,
    /// The LQ gain `K` of eq (18) (`nu x nx`): the unconstrained MPC's
    /// first move and the fallback law.
    pub lq_gain: Vec<f64>,
    /// The fallback law (the clipped LQ law) is used when the QP fails.
    pub fallback: bool,
    /// The estimator.
    pub estimator: EstimatorArtefact,
    /// The targets.
    pub target: TargetArtefact,
    /// The QP.
    pub qp: QpArtefact,
    /// The prediction model.
    pub model: ModelArtefact,
    /// The harmonic disturbance states, if the design has any.
    #[cfg_attr(feature = "serde", serde(default))]
    pub harmonic: Option<HarmonicArtefact>,
    /// Provenance.
    pub provenance: Provenance,
}

/// The harmonic part of `design`'s artefact (`None` without harmonic
/// states).
fn harmonic_artefact(design: &OfMpcDesign) -> Option<HarmonicArtefact> {
    let kd = design.kalman.design();
    let fundamental_hz = kd.fundamental_hz()?;
    let dims = kd.dims();
    let (nx, nu, nd) = (dims.nx, dims.nu, dims.nd);
    let n_aug = nx + nd;
    let mut order = vec![0u32; nd];
    let mut rotation = vec![0.0; 2 * nd];
    for &(i, h) in kd.oscillators() {
        let j = i - nx;
        order[j] = h;
        rotation[2 * j] = kd.a()[(i, i)];
        rotation[2 * j + 1] = kd.a()[(i + 1, i)];
    }
    let problem = design.mpc.problem();
    let nz = problem.horizon() * nu;
    let t_h = design
        .mpc
        .target_calculator()
        .harmonic_map()
        .cloned()
        .unwrap_or_else(|| DMatrix::zeros(nx + nu, nd));
    let shift = problem
        .bound_shift()
        .cloned()
        .unwrap_or_else(|| DMatrix::zeros(nz, nd));
    let c_d = kd.c().columns(nx, nd).into_owned();
    let m_c_d = kd.filter_gain() * &c_d;
    debug_assert_eq!(m_c_d.nrows(), n_aug);
    Some(HarmonicArtefact {
        fundamental_hz,
        order,
        rotation,
        t_h: flat(&t_h),
        bound_shift: flat(&shift),
        c_d: flat(&c_d),
        m_c_d: flat(&m_c_d),
    })
}

/// The row-major `cols x rows` transpose of a row-major `rows x cols` matrix.
fn transposed(v: &[f64], rows: usize, cols: usize) -> Vec<f64> {
    (0..cols)
        .flat_map(|c| (0..rows).map(move |r| v[r * cols + c]))
        .collect()
}

fn flat(m: &DMatrix<f64>) -> Vec<f64> {
    // row-major
    let mut v = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        v.extend(m.row(i).iter());
    }
    v
}

impl DesignArtefact {
    /// The artefact of `design` (its estimator, targets, condensed QP with
    /// the active-set cap of `ActiveSetBackend::new`, and the LQ fallback),
    /// designed at `ts` \[s\] from `spec` (if known) for a plant described by
    /// `plant` (name, SI value).
    pub fn new(
        design: &OfMpcDesign,
        ts: f64,
        spec: Option<OfMpcSpec>,
        plant: BTreeMap<String, f64>,
    ) -> Result<Self> {
        let kalman = &design.kalman;
        let kd = kalman.design();
        let dims = kd.dims();
        let problem = design.mpc.problem();
        let targets = design.mpc.target_calculator();
        let settings = problem.settings();
        let (corrected, open_loop) = kalman.kernel_matrices();
        let h_inv = problem
            .hessian()
            .clone()
            .cholesky()
            .ok_or(MpcError::Core(amb_core::CoreError::Singular {
                what: "condensed Hessian H",
            }))?
            .inverse();
        let kind = match targets.kind() {
            TargetKind::Square => "square",
            TargetKind::MinimumNorm => "minimum-norm",
            TargetKind::LeastSquares => "least-squares",
            TargetKind::Origin => "origin",
        };
        let saturation = targets
            .saturation_data()
            .map(|(h, hi, gq, gd, su, sd, it)| SaturationArtefact {
                h_inv: flat(hi),
                hessian: flat(h),
                g_t_qs: flat(gq),
                g_d: flat(gd),
                s_u: flat(su),
                s_d: flat(sd),
                max_iterations: it,
            });
        let limit = kd.settings().max_abs_measurement;
        let harmonic = harmonic_artefact(design);
        Ok(Self {
            schema_version: ARTEFACT_SCHEMA_VERSION,
            ts_s: ts,
            horizon: problem.horizon(),
            dims: ArtefactDims {
                nx: dims.nx,
                nu: dims.nu,
                ny: dims.ny,
                nd: dims.nd,
            },
            u_min: settings.u_min.iter().copied().collect(),
            u_max: settings.u_max.iter().copied().collect(),
            lq_gain: flat(problem.lq_gain()),
            fallback: true,
            estimator: EstimatorArtefact {
                form: crate::spec::form_str(kd.settings().form).into(),
                gain: flat(kd.predictor_gain()),
                filter_gain: flat(kd.filter_gain()),
                max_abs_measurement: limit.is_finite().then_some(limit),
                corrected: flat(&corrected),
                open_loop: flat(&open_loop),
            },
            target: TargetArtefact {
                kind: kind.into(),
                t_r: flat(targets.reference_map()),
                t_d: flat(targets.disturbance_map()),
                saturation,
            },
            qp: QpArtefact {
                h_inv: flat(&h_inv),
                hessian: flat(problem.hessian()),
                hinv_f: flat(&problem.hinv_f),
                hinv_f_c: flat(&problem.hinv_f_c),
                max_iterations: 4 * (problem.horizon() * dims.nu) as u32,
                disturbance_in_prediction: settings.disturbance_in_prediction,
            },
            model: ModelArtefact {
                a: flat(problem.model_a()),
                b: flat(problem.model_b()),
                bd: flat(problem.model_bd()),
            },
            harmonic,
            provenance: Provenance {
                crate_version: env!("CARGO_PKG_VERSION").into(),
                spec,
                plant,
            },
        })
    }

    /// `n_aug`, `nz`.
    fn sizes(&self) -> (usize, usize) {
        let d = self.dims;
        (d.nx + d.nd, self.horizon * d.nu)
    }

    /// The estimator blocks of one fused matrix, in the byte layout's
    /// order `zz zu zy ze ez eu ey ee` (each row-major).
    fn fused_blocks(&self, psi: &[f64]) -> Vec<Vec<f64>> {
        let d = self.dims;
        let (na, _) = self.sizes();
        let width = na + d.nu + 2 * d.ny;
        let cols = [
            (0, na),
            (na, d.nu),
            (na + d.nu, d.ny),
            (na + d.nu + d.ny, d.ny),
        ];
        let mut out = Vec::new();
        for (r0, rows) in [(0, na), (na, d.ny)] {
            for (c0, ncols) in cols {
                let mut block = Vec::with_capacity(rows * ncols);
                for r in r0..r0 + rows {
                    block.extend_from_slice(&psi[r * width + c0..r * width + c0 + ncols]);
                }
                out.push(block);
            }
        }
        out
    }

    /// The target maps split into `(T_xr, T_xd, T_ur, T_ud)`.
    fn target_blocks(&self) -> [Vec<f64>; 4] {
        let d = self.dims;
        let split = |m: &[f64], cols: usize| {
            let (x, u) = m.split_at(d.nx * cols);
            (x.to_vec(), u.to_vec())
        };
        let (xr, ur) = split(&self.target.t_r, d.ny);
        let (xd, ud) = split(&self.target.t_d, d.nd);
        [xr, xd, ur, ud]
    }

    fn flags(&self) -> u32 {
        let mut f = 0;
        if self.estimator.form == "filter" {
            f |= 1;
        }
        if self.target.saturation.is_some() {
            f |= 2;
        }
        if self.target.kind == "least-squares" {
            f |= 4;
        }
        if self.qp.disturbance_in_prediction {
            f |= 8;
        }
        if self.fallback {
            f |= 16;
        }
        if self.harmonic.is_some() {
            f |= 32;
        }
        f
    }

    /// The numbers in the byte layout's order (see `amb-embedded`'s
    /// `bytes` module), each with its name, after the header.
    fn sections(&self) -> Vec<(&'static str, Vec<f64>)> {
        const FUSED: [&str; 8] = ["zz", "zu", "zy", "ze", "ez", "eu", "ey", "ee"];
        let mut s: Vec<(&'static str, Vec<f64>)> = vec![
            ("ts", vec![self.ts_s]),
            (
                "max_abs_measurement",
                vec![self.estimator.max_abs_measurement.unwrap_or(f64::INFINITY)],
            ),
        ];
        for (name, b) in FUSED
            .iter()
            .zip(self.fused_blocks(&self.estimator.corrected))
        {
            s.push((name, b));
        }
        for (name, b) in FUSED
            .iter()
            .zip(self.fused_blocks(&self.estimator.open_loop))
        {
            s.push((name, b));
        }
        let [xr, xd, ur, ud] = self.target_blocks();
        s.extend([
            ("t_xr", xr),
            ("t_xd", xd),
            ("t_ur", ur),
            ("t_ud", ud),
            ("u_min", self.u_min.clone()),
            ("u_max", self.u_max.clone()),
            ("a", self.model.a.clone()),
            ("b", self.model.b.clone()),
            ("bd", self.model.bd.clone()),
            ("hinv_f", self.qp.hinv_f.clone()),
            ("hinv_f_c", self.qp.hinv_f_c.clone()),
            ("h_inv", self.qp.h_inv.clone()),
            ("h", self.qp.hessian.clone()),
            ("lq_gain", self.lq_gain.clone()),
        ]);
        if let Some(sat) = &self.target.saturation {
            s.extend([
                ("sat.h_inv", sat.h_inv.clone()),
                ("sat.h", sat.hessian.clone()),
                ("sat.g_t_qs", sat.g_t_qs.clone()),
                ("sat.g_d", sat.g_d.clone()),
                ("sat.s_u", sat.s_u.clone()),
                ("sat.s_d", sat.s_d.clone()),
            ]);
        }
        if let Some(h) = &self.harmonic {
            let (xh, uh) = h.t_h.split_at(self.dims.nx * self.dims.nd);
            s.extend([
                ("harmonic.fundamental_hz", vec![h.fundamental_hz]),
                (
                    "harmonic.order",
                    h.order.iter().map(|&o| f64::from(o)).collect(),
                ),
                ("harmonic.rotation", h.rotation.clone()),
                ("harmonic.t_xh", xh.to_vec()),
                ("harmonic.t_uh", uh.to_vec()),
                ("harmonic.bound_shift", h.bound_shift.clone()),
                ("harmonic.c_d", h.c_d.clone()),
                ("harmonic.m_c_d", h.m_c_d.clone()),
            ]);
        }
        s
    }

    /// The design as bytes for `amb_embedded::Design::from_bytes` (layout
    /// [`BYTES_FORMAT_VERSION`], little-endian, closed by the CRC-32 of
    /// every byte before it).
    pub fn to_bytes(&self) -> Vec<u8> {
        let d = self.dims;
        let (_, nz) = self.sizes();
        let mut out = b"AMBD".to_vec();
        let sat_it = self
            .target
            .saturation
            .as_ref()
            .map_or(0, |s| s.max_iterations);
        for v in [
            BYTES_FORMAT_VERSION,
            d.nx as u32,
            d.nd as u32,
            d.nu as u32,
            d.ny as u32,
            nz as u32,
            self.flags(),
            self.qp.max_iterations,
            sat_it,
        ] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for (_, values) in self.sections() {
            for v in values {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        let crc = crc32fast::hash(&out);
        out.extend_from_slice(&crc.to_le_bytes());
        out
    }

    /// The `amb_embedded::Design` type of this artefact, e.g.
    /// `amb_embedded::Design<2, 1, 3, 1, 1, 12>`.
    pub fn embedded_type(&self) -> String {
        let d = self.dims;
        let (na, nz) = self.sizes();
        format!(
            "amb_embedded::Design<{}, {}, {na}, {}, {}, {nz}>",
            d.nx, d.nd, d.nu, d.ny
        )
    }

    /// The design as Rust source: `pub static DESIGN: amb_embedded::Design<..>`
    /// with every number written exactly (`{:?}` round-trips an `f64`),
    /// for a firmware crate to `include!`.
    pub fn to_rust(&self) -> String {
        self.rust_source(false)
    }

    /// [`to_rust`](Self::to_rust) in single precision
    /// (`amb_embedded::Design<.., f32>`, for a single-precision FPU): every
    /// number rounded once to the nearest `f32` and written exactly, so the
    /// static equals `Design::<.., f32>::from_bytes` of
    /// [`to_bytes`](Self::to_bytes).
    pub fn to_rust_f32(&self) -> String {
        self.rust_source(true)
    }

    fn rust_source(&self, single: bool) -> String {
        let d = self.dims;
        let (na, nz) = self.sizes();
        let scalar = if single { "f32" } else { "f64" };
        let num = |v: f64| -> String {
            if v.is_finite() && single && (v as f32).is_finite() {
                format!("{:?}", v as f32)
            } else if v.is_finite() && !single {
                format!("{v:?}")
            } else if v > 0.0 {
                format!("{scalar}::INFINITY")
            } else if v < 0.0 {
                format!("{scalar}::NEG_INFINITY")
            } else {
                format!("{scalar}::NAN")
            }
        };
        let mat = |v: &[f64], rows: usize, cols: usize| -> String {
            let mut s = String::from("[");
            for r in 0..rows {
                s.push('[');
                for c in 0..cols {
                    if c > 0 {
                        s.push_str(", ");
                    }
                    s.push_str(&num(v[r * cols + c]));
                }
                s.push_str("], ");
            }
            s.push(']');
            s
        };
        let vecs = |v: &[f64]| -> String {
            let items: Vec<String> = v.iter().map(|&x| num(x)).collect();
            format!("[{}]", items.join(", "))
        };
        let fused = |psi: &[f64]| -> String {
            let b = self.fused_blocks(psi);
            let shapes = [
                (na, na),
                (na, d.nu),
                (na, d.ny),
                (na, d.ny),
                (d.ny, na),
                (d.ny, d.nu),
                (d.ny, d.ny),
                (d.ny, d.ny),
            ];
            let names = ["zz", "zu", "zy", "ze", "ez", "eu", "ey", "ee"];
            let mut s = String::from("amb_embedded::Fused {\n");
            for ((name, blk), (r, c)) in names.iter().zip(&b).zip(shapes) {
                let _ = writeln!(s, "        {name}: {},", mat(blk, r, c));
            }
            s.push_str("    }");
            s
        };
        let [xr, xd, ur, ud] = self.target_blocks();
        let saturation = match &self.target.saturation {
            None => "None".to_string(),
            Some(sat) => format!(
                "Some(amb_embedded::Saturation {{\n        h_inv: {},\n        h: {},\n        g_t_qs: {},\n        g_d: {},\n        s_u: {},\n        s_d: {},\n        max_iterations: {},\n    }})",
                mat(&sat.h_inv, d.nu, d.nu),
                mat(&sat.hessian, d.nu, d.nu),
                mat(&sat.g_t_qs, d.nu, d.ny),
                mat(&sat.g_d, d.ny, d.nd),
                mat(&sat.s_u, d.nx, d.nu),
                mat(&sat.s_d, d.nx, d.nd),
                sat.max_iterations
            ),
        };
        let harmonics = match &self.harmonic {
            None => "None".to_string(),
            Some(h) => {
                let (xh, uh) = h.t_h.split_at(d.nx * d.nd);
                let orders: Vec<String> = h.order.iter().map(|o| o.to_string()).collect();
                format!(
                    "Some(amb_embedded::Harmonics {{\n        fundamental_hz: {},\n        order: [{}],\n        rotation: {},\n        t_xh: {},\n        t_uh: {},\n        bound_shift: {},\n        c_d: {},\n        m_c_d: {},\n    }})",
                    num(h.fundamental_hz),
                    orders.join(", "),
                    mat(&h.rotation, d.nd, 2),
                    mat(xh, d.nx, d.nd),
                    mat(uh, d.nu, d.nd),
                    mat(&h.bound_shift, nz, d.nd),
                    mat(&h.c_d, d.ny, d.nd),
                    mat(&h.m_c_d, na, d.nd),
                )
            }
        };
        let mut s = String::new();
        let _ = writeln!(
            s,
            "// Generated by amb-rig export --format {} (amb-mpc {}, artefact schema {}).\n\
             // Ts = {} s, horizon {}, nx {}, nu {}, ny {}, nd {}. Do not edit: export again.\n\
             #[rustfmt::skip]\n\
             pub static DESIGN: {} = amb_embedded::Design {{",
            if single { "rust-f32" } else { "rust" },
            self.provenance.crate_version,
            self.schema_version,
            self.ts_s,
            self.horizon,
            d.nx,
            d.nu,
            d.ny,
            d.nd,
            if single {
                self.embedded_type().replace('>', ", f32>")
            } else {
                self.embedded_type()
            }
        );
        let lines = [
            ("ts", num(self.ts_s)),
            ("filter", (self.estimator.form == "filter").to_string()),
            (
                "max_abs_measurement",
                num(self.estimator.max_abs_measurement.unwrap_or(f64::INFINITY)),
            ),
            ("corrected", fused(&self.estimator.corrected)),
            ("open_loop", fused(&self.estimator.open_loop)),
            ("t_xr", mat(&xr, d.nx, d.ny)),
            ("t_xd", mat(&xd, d.nx, d.nd)),
            ("t_ur", mat(&ur, d.nu, d.ny)),
            ("t_ud", mat(&ud, d.nu, d.nd)),
            (
                "least_squares",
                (self.target.kind == "least-squares").to_string(),
            ),
            ("saturation", saturation),
            ("u_min", vecs(&self.u_min)),
            ("u_max", vecs(&self.u_max)),
            ("a", mat(&self.model.a, d.nx, d.nx)),
            ("b", mat(&self.model.b, d.nx, d.nu)),
            ("bd", mat(&self.model.bd, d.nx, d.nd)),
            (
                "disturbance_in_prediction",
                self.qp.disturbance_in_prediction.to_string(),
            ),
            (
                "hinv_f_cols",
                mat(&transposed(&self.qp.hinv_f, nz, d.nx), d.nx, nz),
            ),
            (
                "hinv_f_c_cols",
                mat(&transposed(&self.qp.hinv_f_c, nz, d.nx), d.nx, nz),
            ),
            ("h_inv", mat(&self.qp.h_inv, nz, nz)),
            ("h", mat(&self.qp.hessian, nz, nz)),
            ("max_iterations", self.qp.max_iterations.to_string()),
            ("lq_gain", mat(&self.lq_gain, d.nu, d.nx)),
            ("has_fallback", self.fallback.to_string()),
            ("harmonics", harmonics),
        ];
        for (name, value) in lines {
            let _ = writeln!(s, "    {name}: {value},");
        }
        s.push_str("};\n");
        s
    }
}
