//! Linear stability of the two rotor architectures against speed: each
//! unconstrained controller as its equivalent compensator
//! ([`EquivalentCompensator`]) in closed loop with the coupled rotor model
//! (gyroscopic terms at the given speed) and its four current loops
//! (first order, `tau = L0 / K_p`:
//! [`RotorAmbConfig::model_with_current_loops_at`](amb_plants::rotor::RotorAmbConfig::model_with_current_loops_at)),
//! discretised by ZOH at the controller period. This is independent of the
//! nonlinear simulation: it predicts where the run-up of the decentralised
//! design must fail, and how much margin the centralised one has.
//!
//! Three figures per speed:
//!
//! * the **spectral radius** of the closed loop (below 1: stable);
//! * the **worst damping ratio** of its oscillatory poles (every whirl mode
//!   among them): a discrete pole `z` is the continuous `s = ln(z) / Ts`,
//!   `zeta = -Re(s) / |s|`;
//! * the centralised schedule's **speed-error margin**: the largest error
//!   `e` of the measured speed such that every measured speed within
//!   `e` of the actual one picks (by the run-time rule, the nearest grid
//!   speed) a design that is stable at the actual speed. A measured speed
//!   below the grid picks its first design, above it its last; a margin
//!   that no error exhausts is `None`. [`REQUIRED_SPEED_ERROR`] is what a
//!   speed measurement is allowed to be off by.
//!
//! And each loop's steady once-per-revolution response to the rotor's
//! unbalance ([`unbalance_response_at`]), for the run-up plot beside the
//! simulated one.

use amb_core::discretise::zoh;
use amb_core::model::{ContinuousLti, StateSpace};
use amb_core::structure::eigenvalues;
use amb_mpc::analysis::EquivalentCompensator;
use amb_mpc::compose::nearest_index;
use amb_mpc::OfMpcDesign;
use nalgebra::{Complex, DMatrix, DVector};

use amb_rotor::{rpm_to_rad_s, Architecture, RotorControlSpec, SynchronousSpec};

use crate::error::AnalysisError;

/// The speed error a schedule must tolerate at speed `rpm`: 5 % of the
/// speed or 1000 rpm, whichever is larger \[rpm\].
pub fn required_speed_error(rpm: f64) -> f64 {
    (REQUIRED_SPEED_ERROR.0 * rpm.abs()).max(REQUIRED_SPEED_ERROR.1)
}

/// The speed-measurement error a schedule must tolerate: (relative \[-\],
/// absolute \[rpm\]), the larger of the two ([`required_speed_error`]).
pub const REQUIRED_SPEED_ERROR: (f64, f64) = (0.05, 1000.0);

/// The closed loop of one architecture at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LoopFigures {
    /// Spectral radius \[-\] (below 1: stable).
    pub spectral_radius: f64,
    /// Smallest damping ratio of the oscillatory closed-loop poles \[-\]
    /// (negative: unstable; infinite, `null` in JSON, if none oscillates).
    pub worst_damping: f64,
    /// Frequency of that pole \[Hz\] (NaN, `null` in JSON, if none).
    pub worst_damping_hz: f64,
}

/// Both architectures' closed loops at one speed, the measured speed
/// equal to the actual one.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct StabilityPoint {
    /// Speed \[rpm\].
    pub rpm: f64,
    /// The four decentralised controllers.
    pub decentralised: LoopFigures,
    /// The centralised controller (the grid design nearest to the speed,
    /// as at run time).
    pub centralised: LoopFigures,
    /// The centralised schedule's speed-error margin \[rpm\] (see the
    /// module docs; `None`: no error makes it unstable).
    pub speed_error_margin_rpm: Option<f64>,
    /// The error it must tolerate here ([`required_speed_error`]) \[rpm\].
    pub required_speed_error_rpm: f64,
    /// The linear 1× unbalance response per bearing `[A, B]` \[m\] (RMS of
    /// x and y, [`crate::synchronous::per_bearing`]) of the decentralised
    /// and the centralised loop (`None` where unstable).
    pub unbalance_response_m: [Option<[f64; 2]>; 2],
}

/// The rotor with its four current loops at `omega` \[rad/s\], discretised at
/// the controller period: states `[s; ds/dt; i]` (12), input the current
/// references, output the bearing displacements.
fn plant(cfg: &RotorControlSpec, omega: f64) -> Result<StateSpace, AnalysisError> {
    Ok(plant_models(cfg, omega)?.1)
}

/// The same plant in continuous time and discretised.
pub(crate) fn plant_models(
    cfg: &RotorControlSpec,
    omega: f64,
) -> Result<(ContinuousLti, StateSpace), AnalysisError> {
    let lagged = cfg.plant.model_with_current_loops_at(omega)?;
    let discrete = zoh(&lagged, cfg.ts())?.state_space().clone();
    Ok((lagged, discrete))
}

/// The part of a compensator the loop at zero reference needs:
/// `s+ = a s + b_y y`, `u = c s`.
#[derive(Debug, Clone)]
pub struct Compensator {
    /// State matrix.
    pub a: DMatrix<f64>,
    /// Measurement input matrix.
    pub b_y: DMatrix<f64>,
    /// Output matrix (the current references).
    pub c: DMatrix<f64>,
}

impl From<EquivalentCompensator> for Compensator {
    fn from(k: EquivalentCompensator) -> Self {
        Self {
            a: k.a,
            b_y: k.b_y,
            c: k.c,
        }
    }
}

/// The equivalent compensator of one design.
pub fn equivalent(d: &OfMpcDesign) -> Result<Compensator, AnalysisError> {
    Ok(EquivalentCompensator::new(
        &d.model,
        d.kalman.design().predictor_gain(),
        d.mpc.target_calculator(),
        d.mpc.problem(),
    )?
    .into())
}

/// The four per-axis compensators side by side (they do not depend on the
/// speed).
pub fn decentralised_compensator(cfg: &RotorControlSpec) -> Result<Compensator, AnalysisError> {
    let designs = cfg.axis_designs()?;
    let axes = designs
        .iter()
        .map(equivalent)
        .collect::<Result<Vec<_>, _>>()?;
    let (n, ny) = (axes.iter().map(|k| k.a.nrows()).sum(), axes.len());
    let (mut a, mut b, mut c) = (
        DMatrix::zeros(n, n),
        DMatrix::zeros(n, ny),
        DMatrix::zeros(ny, n),
    );
    let mut at = 0;
    for (k, e) in axes.iter().enumerate() {
        let m = e.a.nrows();
        a.view_mut((at, at), (m, m)).copy_from(&e.a);
        b.view_mut((at, k), (m, 1)).copy_from(&e.b_y);
        c.view_mut((k, at), (1, m)).copy_from(&e.c);
        at += m;
    }
    Ok(Compensator { a, b_y: b, c })
}

/// The coupled compensator designed at `grid_rpm` with
/// the spec's centralised model and weights.
fn centralised_compensator(
    cfg: &RotorControlSpec,
    grid_rpm: f64,
) -> Result<Compensator, AnalysisError> {
    equivalent(&cfg.coupled_design(rpm_to_rad_s(grid_rpm))?)
}

/// The centralised design grid \[rpm\] (0 rpm alone if the spec has none).
fn grid(cfg: &RotorControlSpec) -> &[f64] {
    cfg.grid_rpm()
}

/// Index of the grid speed nearest to `rpm`: the run time's rule
/// ([`nearest_index`]) for a run-up from the lowest grid speed.
pub(crate) fn nearest_grid_index(grid: &[f64], rpm: f64) -> usize {
    nearest_index(grid, rpm, 0)
}

/// The poles of `plant` in closed loop with `(A_k, B_y, C_k)`.
pub fn closed_loop_poles(
    p: &StateSpace,
    k: &Compensator,
) -> Result<Vec<Complex<f64>>, AnalysisError> {
    let (ak, bk, ck) = (&k.a, &k.b_y, &k.c);
    let (np, nk) = (p.a().nrows(), ak.nrows());
    let mut acl = DMatrix::zeros(np + nk, np + nk);
    acl.view_mut((0, 0), (np, np)).copy_from(p.a());
    acl.view_mut((0, np), (np, nk)).copy_from(&(p.b() * ck));
    acl.view_mut((np, 0), (nk, np)).copy_from(&(bk * p.c()));
    acl.view_mut((np, np), (nk, nk)).copy_from(ak);
    Ok(eigenvalues(&acl)?)
}

/// Damping ratio \[-\] and frequency \[Hz\] of the discrete pole `z` at
/// period `ts` \[s\] (`s = ln(z) / ts`), or `None` for a pole that does not
/// oscillate (real and positive, or at the origin).
pub fn pole_damping(z: Complex<f64>, ts: f64) -> Option<(f64, f64)> {
    let r = z.norm();
    let theta = z.im.atan2(z.re).abs();
    if r < 1e-300 || theta <= 1e-12 {
        return None;
    }
    let sigma = r.ln();
    Some((
        -sigma / sigma.hypot(theta),
        theta / (2.0 * core::f64::consts::PI * ts),
    ))
}

/// The figures of one closed loop from its poles.
pub fn figures(poles: &[Complex<f64>], ts: f64) -> LoopFigures {
    let spectral_radius = poles.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let (worst_damping, worst_damping_hz) = poles.iter().filter_map(|&z| pole_damping(z, ts)).fold(
        (f64::INFINITY, f64::NAN),
        |w, p| if p.0 < w.0 { p } else { w },
    );
    LoopFigures {
        spectral_radius,
        worst_damping,
        worst_damping_hz,
    }
}

/// The closed loop of `arch` at `rpm` (the centralised one with the grid
/// design nearest to `rpm`).
pub fn loop_at(
    cfg: &RotorControlSpec,
    arch: Architecture,
    rpm: f64,
) -> Result<LoopFigures, AnalysisError> {
    let p = plant(cfg, rpm_to_rad_s(rpm))?;
    let k = match arch {
        Architecture::Decentralised => decentralised_compensator(cfg)?,
        Architecture::Centralised => {
            let grid = grid(cfg);
            centralised_compensator(cfg, grid[nearest_grid_index(grid, rpm)])?
        }
    };
    Ok(figures(&closed_loop_poles(&p, &k)?, cfg.ts()))
}

/// Spectral radius of the closed loop of `arch` at `rpm`.
pub fn spectral_radius_at(
    cfg: &RotorControlSpec,
    arch: Architecture,
    rpm: f64,
) -> Result<f64, AnalysisError> {
    Ok(loop_at(cfg, arch, rpm)?.spectral_radius)
}

/// The speed-error margin at `rpm` \[rpm\] from which grid designs are
/// stable there (`stable[j]` for `grid[j]`), by the module docs' rule.
fn speed_error_margin(grid: &[f64], stable: &[bool], rpm: f64) -> Option<f64> {
    let g0 = nearest_grid_index(grid, rpm);
    if !stable[g0] {
        return Some(0.0);
    }
    let mut hi = g0;
    while hi + 1 < grid.len() && stable[hi + 1] {
        hi += 1;
    }
    let mut lo = g0;
    while lo > 0 && stable[lo - 1] {
        lo -= 1;
    }
    // measured speeds in [(g[lo-1] + g[lo]) / 2, (g[hi] + g[hi+1]) / 2] pick a stable design
    let up = (hi + 1 < grid.len()).then(|| 0.5 * (grid[hi] + grid[hi + 1]) - rpm);
    let down = (lo > 0).then(|| rpm - 0.5 * (grid[lo - 1] + grid[lo]));
    match (up, down) {
        (Some(u), Some(d)) => Some(u.min(d).max(0.0)),
        (Some(m), None) | (None, Some(m)) => Some(m.max(0.0)),
        (None, None) => None,
    }
}

/// The rotor's unbalance as bearing forces at `omega` \[rad/s\]: the
/// static unbalance `m e` (`plant.unbalance_eccentricity`) whirls
/// forward with the spin, `F = m e Omega^2 (cos phi, sin phi)` at the centre
/// of mass, shared by the bearings by the lever rule. As phasors
/// (`f(t) = Re(F e^{j Omega t})`) in the order `[x_A, x_B, y_A, y_B]` \[N\].
fn unbalance_phasor(cfg: &RotorControlSpec, omega: f64) -> [Complex<f64>; 4] {
    let p = &cfg.plant;
    let f = p.rotor.mass() * p.unbalance_eccentricity * omega * omega;
    let (a, b) = (p.rotor.a, p.rotor.b);
    let (fa, fb) = (f * b / (a + b), f * a / (a + b));
    [
        Complex::new(fa, 0.0),
        Complex::new(fb, 0.0),
        Complex::new(0.0, -fa),
        Complex::new(0.0, -fb),
    ]
}

fn to_complex(m: &DMatrix<f64>) -> DMatrix<Complex<f64>> {
    m.map(|v| Complex::new(v, 0.0))
}

/// The steady 1× amplitude of each bearing displacement \[m\] of the
/// sampled loop `(lagged, discrete)` + `k` under the unbalance at `omega`
/// \[rad/s\], or `None` if the loop is unstable or resonant there.
///
/// The force is a continuous sinusoid, so its effect over one period is
/// integrated exactly: with `x(t)` driven by `B_d D e^{j Omega t}`,
/// `x(k+1) = Phi x(k) + Gamma u(k) + G D e^{j Omega k Ts}` with
/// `G = (A - j Omega I)^-1 (Phi - e^{j Omega Ts} I) B_d`; the loop's steady
/// state is then `X = (z I - A_cl)^-1 [G D; 0]` at `z = e^{j Omega Ts}`
/// and the amplitude `|C X|` at the sampling instants.
fn forced_response(
    lagged: &ContinuousLti,
    discrete: &StateSpace,
    k: &Compensator,
    omega: f64,
    ts: f64,
    force: &[Complex<f64>; 4],
) -> Result<Option<[f64; 4]>, AnalysisError> {
    let poles = closed_loop_poles(discrete, k)?;
    if figures(&poles, ts).spectral_radius >= 1.0 {
        return Ok(None);
    }
    let np = discrete.a().nrows();
    let z = Complex::from_polar(1.0, omega * ts);
    let eye = DMatrix::<Complex<f64>>::identity(np, np);
    let shifted = to_complex(lagged.a()) - &eye * Complex::new(0.0, omega);
    let phi_minus_z = to_complex(discrete.a()) - &eye * z;
    let d = DVector::from_column_slice(force);
    let rhs = phi_minus_z * to_complex(lagged.bd()) * d;
    let Some(g) = shifted.lu().solve(&rhs) else {
        return Ok(None);
    };
    let nk = k.a.nrows();
    let mut acl = DMatrix::zeros(np + nk, np + nk);
    acl.view_mut((0, 0), (np, np)).copy_from(discrete.a());
    acl.view_mut((0, np), (np, nk))
        .copy_from(&(discrete.b() * &k.c));
    acl.view_mut((np, 0), (nk, np))
        .copy_from(&(&k.b_y * discrete.c()));
    acl.view_mut((np, np), (nk, nk)).copy_from(&k.a);
    let lhs = DMatrix::<Complex<f64>>::identity(np + nk, np + nk) * z - to_complex(&acl);
    let mut forcing = DVector::zeros(np + nk);
    forcing.rows_mut(0, np).copy_from(&g);
    let Some(x) = lhs.lu().solve(&forcing) else {
        return Ok(None);
    };
    let y = to_complex(discrete.c()) * x.rows(0, np);
    Ok(Some(core::array::from_fn(|i| y[i].norm())))
}

/// The linear 1× unbalance response of `arch` at `rpm` per axis \[m\]
/// (the exact forced response of the sampled loop; the centralised loop with the grid design nearest
/// to `rpm`), `None` where that loop is unstable.
pub fn unbalance_response_at(
    cfg: &RotorControlSpec,
    arch: Architecture,
    rpm: f64,
) -> Result<Option<[f64; 4]>, AnalysisError> {
    let omega = rpm_to_rad_s(rpm);
    let (lagged, discrete) = plant_models(cfg, omega)?;
    let k = match arch {
        Architecture::Decentralised => decentralised_compensator(cfg)?,
        Architecture::Centralised => {
            let grid = grid(cfg);
            centralised_compensator(cfg, grid[nearest_grid_index(grid, rpm)])?
        }
    };
    forced_response(
        &lagged,
        &discrete,
        &k,
        omega,
        cfg.ts(),
        &unbalance_phasor(cfg, omega),
    )
}

/// Both architectures at each speed of `rpms`, and the centralised
/// schedule's speed-error margin there: every grid design is made once and
/// closed with the rotor at every speed.
pub fn sweep(cfg: &RotorControlSpec, rpms: &[f64]) -> Result<Vec<StabilityPoint>, AnalysisError> {
    let ts = cfg.ts();
    let grid = grid(cfg);
    let dec = decentralised_compensator(cfg)?;
    let cen = grid
        .iter()
        .map(|&g| centralised_compensator(cfg, g))
        .collect::<Result<Vec<_>, _>>()?;
    rpms.iter()
        .map(|&rpm| {
            let omega = rpm_to_rad_s(rpm);
            let (lagged, p) = plant_models(cfg, omega)?;
            let force = unbalance_phasor(cfg, omega);
            let g = nearest_grid_index(grid, rpm);
            let response = |k: &Compensator| -> Result<Option<[f64; 2]>, AnalysisError> {
                Ok(forced_response(&lagged, &p, k, omega, ts, &force)?
                    .map(crate::synchronous::per_bearing))
            };
            let unbalance_response_m = [response(&dec)?, response(&cen[g])?];
            let by_design = cen
                .iter()
                .map(|k| Ok(figures(&closed_loop_poles(&p, k)?, ts)))
                .collect::<Result<Vec<_>, AnalysisError>>()?;
            let stable: Vec<bool> = by_design.iter().map(|f| f.spectral_radius < 1.0).collect();
            Ok(StabilityPoint {
                rpm,
                decentralised: figures(&closed_loop_poles(&p, &dec)?, ts),
                centralised: by_design[g],
                speed_error_margin_rpm: speed_error_margin(grid, &stable, rpm),
                required_speed_error_rpm: required_speed_error(rpm),
                unbalance_response_m,
            })
        })
        .collect()
}

/// The closed loop of the unbalance-compensated centralised design at one
/// speed: designed at that speed, its oscillators turning at it (matched).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct SynchronousPoint {
    /// Speed \[rpm\].
    pub rpm: f64,
    /// Spectral radius, worst damping ratio and its frequency.
    pub figures: LoopFigures,
}

/// The closed loops of `cfg`'s centralised design with the unbalance
/// compensation `sync` at each of `rpms`, matched (designed and turning at
/// that speed), with the plant model at that speed (current loops in).
///
/// The objective of the mode does not move these poles: the periodic
/// targets are a feedforward of the estimate, so the closed loop's poles
/// are the regulator's `eig(A - B K)` and the estimator's `eig(A_a - L
/// C_a)` (separation) whatever the mode; the oscillators' process noise
/// ([`SynchronousSpec::w_at`]) sets the damping of their poles at 1x.
pub fn synchronous_sweep(
    cfg: &RotorControlSpec,
    sync: &SynchronousSpec,
    rpms: &[f64],
) -> Result<Vec<SynchronousPoint>, AnalysisError> {
    let ts = cfg.ts();
    rpms.iter()
        .map(|&rpm| {
            let omega = rpm_to_rad_s(rpm);
            let k = equivalent(&cfg.synchronous_design(sync, omega)?)?;
            let (_, p) = plant_models(cfg, omega)?;
            Ok(SynchronousPoint {
                rpm,
                figures: figures(&closed_loop_poles(&p, &k)?, ts),
            })
        })
        .collect()
}

/// The lowest speed of `rpms` at which the closed loop of `arch` is
/// unstable (spectral radius >= 1), if any.
pub fn first_unstable(points: &[StabilityPoint], arch: Architecture) -> Option<f64> {
    points
        .iter()
        .find(|p| match arch {
            Architecture::Decentralised => p.decentralised.spectral_radius >= 1.0,
            Architecture::Centralised => p.centralised.spectral_radius >= 1.0,
        })
        .map(|p| p.rpm)
}

/// The sweep's worst figures: the centralised loop's smallest damping
/// ratio (and where), and its smallest margin as a share of the required
/// speed error (at least 1: the schedule tolerates the required error at
/// every speed of the sweep).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Worst {
    /// Smallest damping ratio of the centralised loop \[-\].
    pub damping: f64,
    /// Its speed \[rpm\] and frequency \[Hz\].
    pub damping_at: (f64, f64),
    /// Smallest `margin / required` over the sweep \[-\] (`None`: no
    /// error makes any point unstable).
    pub margin_ratio: Option<f64>,
    /// Its speed \[rpm\].
    pub margin_ratio_rpm: Option<f64>,
}

/// The worst figures of `points` (`None` for an empty sweep).
pub fn worst(points: &[StabilityPoint]) -> Option<Worst> {
    let d = points.iter().min_by(|a, b| {
        a.centralised
            .worst_damping
            .total_cmp(&b.centralised.worst_damping)
    })?;
    let m = points
        .iter()
        .filter_map(|p| {
            Some((
                p.speed_error_margin_rpm? / p.required_speed_error_rpm,
                p.rpm,
            ))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    Some(Worst {
        damping: d.centralised.worst_damping,
        damping_at: (d.rpm, d.centralised.worst_damping_hz),
        margin_ratio: m.map(|m| m.0),
        margin_ratio_rpm: m.map(|m| m.1),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pole pair of known damping and frequency, discretised exactly,
    /// comes back as such.
    #[test]
    fn pole_damping_inverts_the_exact_discretisation() {
        let ts = 2e-4;
        for (zeta, hz) in [(0.05f64, 160.0), (0.7, 14.0), (-0.01, 300.0), (0.3, 2400.0)] {
            let wn = 2.0 * core::f64::consts::PI * hz / (1.0 - zeta * zeta).sqrt();
            let s = Complex::new(-zeta * wn, wn * (1.0 - zeta * zeta).sqrt());
            let z = (s * ts).exp();
            let (got_zeta, got_hz) = pole_damping(z, ts).unwrap();
            assert!((got_zeta - zeta).abs() < 1e-12, "{zeta}: {got_zeta}");
            assert!((got_hz - hz).abs() < 1e-9 * hz, "{hz}: {got_hz}");
            let (c_zeta, _) = pole_damping(z.conj(), ts).unwrap();
            assert!((c_zeta - zeta).abs() < 1e-12);
        }
        // real positive poles do not oscillate; a real negative one sits at
        // the Nyquist frequency
        assert!(pole_damping(Complex::new(0.9, 0.0), ts).is_none());
        assert!(pole_damping(Complex::new(0.0, 0.0), ts).is_none());
        let (_, hz) = pole_damping(Complex::new(-0.5, 0.0), ts).unwrap();
        assert!((hz - 2500.0).abs() < 1e-9);
    }

    /// The margin rule by hand on a grid 0, 1000, ..., 4000 rpm.
    #[test]
    fn speed_error_margin_follows_the_nearest_design_rule() {
        let grid = [0.0, 1000.0, 2000.0, 3000.0, 4000.0];
        // designs 1000..3000 stable at 2000 rpm: measured 500..3500 is fine
        let s = [false, true, true, true, false];
        assert_eq!(speed_error_margin(&grid, &s, 2000.0), Some(1500.0));
        assert_eq!(speed_error_margin(&grid, &s, 2200.0), Some(1300.0));
        // the nearest design unstable: no margin
        assert_eq!(speed_error_margin(&grid, &s, 200.0), Some(0.0));
        // stable down to the first design: only the upper side limits
        let s = [true, true, true, false, false];
        assert_eq!(speed_error_margin(&grid, &s, 1000.0), Some(1500.0));
        // every design stable: unbounded
        assert_eq!(speed_error_margin(&grid, &[true; 5], 1000.0), None);
    }
}
