//! Targets for harmonic disturbance states: the regulator (Francis)
//! equations, the periodic analogue of eq (17).
//!
//! For the oscillator states `xi` of an augmented model
//! ([`AugmentedModel::with_harmonics`]), `xi(k+1) = A_xi xi(k)`, the
//! periodic steady state is linear in `xi`: `x_T = Pi xi`, `u_T = Gamma xi`
//! with
//!
//! ```text
//! Pi A_xi = A Pi + B Gamma + B_xi         (the state follows the disturbance)
//! C_z Pi + D_z Gamma = 0                  (the regulated output has no periodic part)
//! ```
//!
//! For a constant state (`A_xi = I`, `C_z = C`) these are eq (17) at
//! `r = 0`. Along this trajectory the deviations `dx = x - Pi xi`, `du = u -
//! Gamma xi` obey `dx+ = A dx + B du` exactly, so the condensed MPC of eq
//! (15) runs on them unchanged; only its input bounds move with `Gamma
//! A_xi^j xi` over the horizon ([`CondensedMpc`](crate::CondensedMpc)).
//!
//! The regulated output `z = C_z x + D_z u` (as many rows as inputs) is the
//! objective of a synchronous mode ([`HarmonicObjective`]). Output-side
//! states (runout) do not move the plant (`B_xi = 0`) and are not part of
//! `z` (which holds the true state), so their `Pi` and `Gamma` are zero:
//! the loop does not act on the runout it estimates.

use amb_core::augment::AugmentedModel;
use amb_core::harmonic::{DisturbanceState, Harmonic, HarmonicSide};
use amb_core::Dims;
use nalgebra::DMatrix;

use crate::error::{MpcError, Result};

/// What the periodic part of the targets keeps at zero.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum HarmonicObjective {
    /// The measured outputs' periodic part (`C_z = C`, `D_z = 0`): the
    /// orbit at the sensors goes to zero and the inputs cancel the
    /// harmonic force (centring; eq 17's `C x_T = r` for the oscillators).
    #[default]
    Centring,
    /// The inputs' periodic part (`C_z = 0`, `D_z = I`): the control
    /// currents carry no harmonic and the plant moves freely under it
    /// (current-free: a rotor spins about its inertia axis).
    InputFree,
    /// A regulated output `z = C_z x + D_z u` (`nu x nx`, `nu x nu`) of
    /// the user's, e.g. the bearing force `k_q s + k_i i` (force-free).
    Output {
        /// `C_z` (`nu x nx`).
        c_z: DMatrix<f64>,
        /// `D_z` (`nu x nu`).
        d_z: DMatrix<f64>,
    },
}

/// `[Pi; Gamma]` (`(nx + nu) x nd`) for every disturbance state of
/// `model`: zero on the constant and the output-side states, the solution
/// of the regulator equations on the input-side oscillator states; `None`
/// for a model without harmonic states.
///
/// Errors: [`MpcError::Target`] when the equations have no unique
/// solution (a harmonic at a transmission zero of `(A, B, C_z, D_z)`), or
/// when the objective's matrices have the wrong shape.
pub fn harmonic_targets(
    model: &AugmentedModel,
    objective: &HarmonicObjective,
) -> Result<Option<DMatrix<f64>>> {
    if model.harmonics().is_none() {
        return Ok(None);
    }
    let Dims { nx, nu, nd, .. } = model.dims();
    let plant = model.plant();
    // the input-side oscillator columns
    let cols: Vec<usize> = model
        .disturbance_states()
        .iter()
        .enumerate()
        .filter(|(_, s)| {
            matches!(
                s,
                DisturbanceState::Harmonic {
                    harmonic: Harmonic {
                        side: HarmonicSide::Input,
                        ..
                    },
                    ..
                }
            )
        })
        .map(|(j, _)| j)
        .collect::<Vec<_>>();
    let mut out = DMatrix::<f64>::zeros(nx + nu, nd);
    if cols.is_empty() {
        return Ok(Some(out));
    }
    let (c_z, d_z) = match objective {
        HarmonicObjective::Centring => {
            if plant.dims().ny != nu {
                return Err(MpcError::Target(
                    "centring needs as many outputs as inputs: give the regulated output \
                     as HarmonicObjective::Output",
                ));
            }
            (plant.c().clone(), DMatrix::zeros(nu, nu))
        }
        HarmonicObjective::InputFree => (DMatrix::zeros(nu, nx), DMatrix::identity(nu, nu)),
        HarmonicObjective::Output { c_z, d_z } => {
            amb_core::validate::matrix("regulated output C_z", c_z, nu, nx)?;
            amb_core::validate::matrix("regulated output D_z", d_z, nu, nu)?;
            (c_z.clone(), d_z.clone())
        }
    };
    let m = cols.len();
    // A_xi restricted to those columns (input-side pairs do not couple to others)
    let a_xi = DMatrix::from_fn(m, m, |i, j| model.ad()[(cols[i], cols[j])]);
    let b_xi = DMatrix::from_fn(nx, m, |i, j| model.bd()[(i, cols[j])]);
    // unknowns vec(Pi) (nx m) then vec(Gamma) (nu m), column-major
    let (np, ng) = (nx * m, nu * m);
    let rows = nx * m + nu * m;
    let mut k = DMatrix::<f64>::zeros(rows, np + ng);
    let mut rhs = nalgebra::DVector::<f64>::zeros(rows);
    let (a, b) = (plant.a(), plant.b());
    for col in 0..m {
        // state rows of column `col`: sum_l Pi[:, l] A_xi[l, col] - A Pi[:, col] - B Gamma[:, col] = B_xi[:, col]
        for i in 0..nx {
            let row = col * nx + i;
            for l in 0..m {
                k[(row, l * nx + i)] += a_xi[(l, col)];
            }
            for p in 0..nx {
                k[(row, col * nx + p)] -= a[(i, p)];
            }
            for p in 0..nu {
                k[(row, np + col * nu + p)] -= b[(i, p)];
            }
            rhs[row] = b_xi[(i, col)];
        }
        // regulated rows: C_z Pi[:, col] + D_z Gamma[:, col] = 0
        for i in 0..nu {
            let row = nx * m + col * nu + i;
            for p in 0..nx {
                k[(row, col * nx + p)] = c_z[(i, p)];
            }
            for p in 0..nu {
                k[(row, np + col * nu + p)] = d_z[(i, p)];
            }
        }
    }
    // equilibrate the columns (states in m and m/s beside currents in A)
    let scale: Vec<f64> = (0..k.ncols())
        .map(|j| {
            let n = k.column(j).norm();
            if n > 0.0 {
                n
            } else {
                1.0
            }
        })
        .collect();
    for (j, s) in scale.iter().enumerate() {
        k.column_mut(j).unscale_mut(*s);
    }
    let sv = k.clone().singular_values();
    let (max, min) = (sv.max(), sv.min());
    if min.is_nan() || min <= 1e-12 * max {
        return Err(MpcError::Target(
            "the regulator equations of a harmonic have no unique solution: its frequency \
             is a transmission zero of the regulated output",
        ));
    }
    let sol = k
        .lu()
        .solve(&rhs)
        .ok_or(MpcError::Target("the regulator equations are singular"))?;
    for (col, &j) in cols.iter().enumerate() {
        for i in 0..nx {
            out[(i, j)] = sol[col * nx + i] / scale[col * nx + i];
        }
        for i in 0..nu {
            out[(nx + i, j)] = sol[np + col * nu + i] / scale[np + col * nu + i];
        }
    }
    amb_core::validate::finite("harmonic targets [Pi; Gamma]", &out)?;
    Ok(Some(out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use amb_core::discretise::zoh;
    use amb_core::harmonic::HarmonicSet;
    use amb_core::model::{ContinuousLti, StateSpace};
    use nalgebra::dmatrix;

    /// The paper's rig (Table 1): m = 3.41 kg, k_q = 11400 N/m, k_i = 13.65 N/A.
    fn rig(set: &HarmonicSet) -> AugmentedModel {
        let (m, kq, ki) = (3.41, 11400.0, 13.65);
        let ss = StateSpace::new(
            dmatrix![0.0, 1.0; kq / m, 0.0],
            dmatrix![0.0; ki / m],
            dmatrix![0.0; 1.0 / m],
            dmatrix![1.0, 0.0],
            dmatrix![0.0],
        )
        .unwrap();
        let plant = zoh(&ContinuousLti::new(ss), 200e-6).unwrap();
        AugmentedModel::with_harmonics(plant, set).unwrap()
    }

    /// Along `x = Pi xi`, `u = Gamma xi` the model's own recursion holds and
    /// the regulated output is zero, for each objective; the centring and
    /// current-free answers agree with the closed forms of a mass on a
    /// negative spring: `u = -f / k_i` and `q = f / (k_q - m w^2)` per unit
    /// force amplitude.
    #[test]
    fn regulator_equations_hold_and_match_the_closed_forms() {
        let set = HarmonicSet::single(120.0, 1, HarmonicSide::Input);
        let model = rig(&set);
        let (m, kq, ki) = (3.41, 11400.0, 13.65);
        let w = 2.0 * std::f64::consts::PI * 120.0;
        for objective in [
            HarmonicObjective::Centring,
            HarmonicObjective::InputFree,
            HarmonicObjective::Output {
                c_z: dmatrix![kq, 0.0],
                d_z: dmatrix![ki],
            },
        ] {
            let t = harmonic_targets(&model, &objective).unwrap().unwrap();
            let pi = t.rows(0, 2).into_owned();
            let gamma = t.rows(2, 1).into_owned();
            let p = model.plant();
            let lhs = &pi * model.ad();
            let rhs = p.a() * &pi + p.b() * &gamma + model.bd();
            // the constant column is zero by construction; check the pair
            let res = (lhs - rhs).columns(1, 2).norm();
            assert!(res < 1e-12, "{objective:?}: residual {res}");
            assert_eq!(t.column(0).norm(), 0.0);
            match objective {
                HarmonicObjective::Centring => {
                    assert!(pi.row(0).norm() < 1e-15);
                    // per unit force on the cosine state
                    assert!((gamma[(0, 1)] + 1.0 / ki).abs() < 1e-9 / ki);
                }
                HarmonicObjective::InputFree => {
                    assert!(gamma.norm() < 1e-15);
                    // the discrete forced response of the free mass on its spring:
                    // within (w Ts)^2 of the continuous amplitude 1 / (kq - m w^2)
                    let amp = (pi[(0, 1)].powi(2) + pi[(0, 2)].powi(2)).sqrt();
                    let exact = 1.0 / (kq - m * w * w).abs();
                    assert!((amp - exact).abs() < 0.05 * exact, "{amp} vs {exact}");
                }
                HarmonicObjective::Output { .. } => {
                    let z = kq * pi.row(0) + ki * gamma.row(0);
                    assert!(z.norm() < 1e-9, "{z}");
                }
            }
        }
    }

    #[test]
    fn output_side_states_get_no_target() {
        let set = HarmonicSet::single(120.0, 2, HarmonicSide::Output);
        let model = rig(&set);
        let t = harmonic_targets(&model, &HarmonicObjective::Centring)
            .unwrap()
            .unwrap();
        assert_eq!(t.norm(), 0.0);
    }
}
