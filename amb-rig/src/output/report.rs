//! `report.md` of `amb-rig reproduce`.

use std::fmt::Write;

use crate::config::RigConfig;
use crate::scenario::Scenario;
use crate::simulate::{FinishedRun, ScenarioReport};

use super::tables::Tables;
use super::{levels_table, run_stem};

fn level<'a>(r: &'a ScenarioReport, label: &str) -> Option<&'a crate::metrics::LevelMetrics> {
    r.levels.iter().find(|l| l.label == label)
}

fn um(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{:.2} um", x * 1e6))
}

/// Renders the report.
pub fn render(
    cfg: &RigConfig,
    results: &[(Scenario, ScenarioReport, Vec<FinishedRun>)],
    tables: &Tables,
    elapsed_s: f64,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# amb: reproduction of the paper's experiments in simulation\n"
    );
    let _ = writeln!(
        s,
        "Bonfitto, Castellanos Molina, Tonoli, Amati, *Offset-Free Model Predictive Control for Active Magnetic \
         Bearing Systems*, Actuators 2018. The rig is simulated by `amb-plants::one_dof::OneDofAmb` (eq 2 with \
         Gamma/4, coils with back-EMF, PI current loops at {:.0} kHz with 24 V H-bridges, sensor noise {:.2} um RMS); \
         the controller is the paper's OF-MPC (Kalman predictor of eq 13, targets of eq 17, MPC of eq 15-16 with \
         N = {}, |u| <= {} A, terminal cost of eq 18) at {:.0} kHz, designed on the nominal model of Table 1. \
         The paper's figures are experimental: compare shapes and magnitudes, not digits.\n",
        cfg.plant.current_loop.rate_hz / 1e3,
        cfg.plant.sensor.noise_rms * 1e6,
        cfg.controller.horizon,
        cfg.controller.u_max,
        1.0 / cfg.controller.ts / 1e3
    );
    let _ = writeln!(s, "Whole reproduction: {elapsed_s:.1} s of wall time.\n");

    let _ = writeln!(s, "## Paper says / this simulation gives\n");
    let _ = writeln!(s, "| claim | paper | simulation |\n|---|---|---|");
    for (sc, r, _) in results {
        match sc.name {
            "fig3" => {
                let nf = level(r, "i_d = 0.25 A (noise-free)");
                let noisy = level(r, "i_d = 0.25 A (noisy)");
                let _ = writeln!(
                    s,
                    "| fig3: null offset after a 0.25 A disturbance-current step | about 0.06 s | {} s (within 5 um) |",
                    nf.and_then(|l| l.settling_time_s).map_or("-".into(), |v| format!("{v:.3}"))
                );
                let _ = writeln!(
                    s,
                    "| fig3: position RMS, sensor vs Kalman estimate (1 s window) | 1.12 um vs 0.79 um | {} vs {} |",
                    um(noisy.and_then(|l| l.rms_measured_m)),
                    um(noisy.and_then(|l| l.rms_estimated_m))
                );
                let _ = writeln!(
                    s,
                    "| fig3: force estimate vs nominal k_i i_d | consistent | ratio {} |",
                    nf.and_then(|l| l.estimation_ratio)
                        .map_or("-".into(), |v| format!("{v:.4}"))
                );
            }
            "fig4" => {
                let ratios: Vec<String> = r
                    .levels
                    .iter()
                    .filter_map(|l| l.estimation_ratio.map(|x| format!("{x:.3}")))
                    .collect();
                let _ = writeln!(
                    s,
                    "| fig4: steady force estimate at i_d = 0.3, 0.35, 0.4 A | consistent with the current disturbance | ratios {} |",
                    ratios.join(", ")
                );
            }
            "fig5" => {
                let worst = |prefix: &str| {
                    r.levels
                        .iter()
                        .filter(|l| l.label.starts_with(prefix))
                        .filter_map(|l| l.steady_offset_m.map(f64::abs))
                        .fold(0.0, f64::max)
                };
                let _ = writeln!(
                    s,
                    "| fig5: OF-MPC offset at bias 0.3-0.7 A (designed at 0.5 A) | compensated | max abs offset {:.3} um |",
                    worst("of-mpc") * 1e6
                );
                let _ = writeln!(
                    s,
                    "| fig5: plain MPC offset | always present, even at 0.5 A | max abs offset {:.1} um (with a {} N force) |",
                    worst("mpc") * 1e6,
                    cfg.scenarios.fig5_external_force
                );
            }
            "fig7" => {
                let both_on: Vec<f64> = r
                    .levels
                    .iter()
                    .filter(|l| {
                        l.steady_control_current_a
                            .is_some_and(|u| u.abs() < cfg.plant.params.bias_current)
                    })
                    .filter_map(|l| l.estimation_ratio)
                    .collect();
                let one_off: Vec<f64> = r
                    .levels
                    .iter()
                    .filter(|l| {
                        l.steady_control_current_a
                            .is_some_and(|u| u.abs() >= cfg.plant.params.bias_current)
                    })
                    .filter_map(|l| l.estimation_ratio)
                    .collect();
                let range = |v: &[f64]| {
                    if v.is_empty() {
                        "-".to_string()
                    } else {
                        format!(
                            "{:.1}-{:.1} %",
                            100.0 * v.iter().copied().fold(f64::MAX, f64::min),
                            100.0 * v.iter().copied().fold(f64::MIN, f64::max)
                        )
                    }
                };
                let _ = writeln!(s, "| fig7: load estimate while both magnets are on (steady abs i_c < i0) | about 97 % | {} |", range(&both_on));
                let _ = writeln!(
                    s,
                    "| fig7: load estimate with one magnet off | down to about 90 % | {} |",
                    range(&one_off)
                );
                if let Some((run, t)) = r.touchdowns.first() {
                    let _ = writeln!(s, "| fig7: touchdown | none reported | run '{run}' touched down at {t:.3} s |");
                }
            }
            _ => {}
        }
    }
    if let Some((_, r, _)) = results.first() {
        let _ = writeln!(
            s,
            "| MPC computation time | at most 25 us (dSPACE, uAO-MPC) | whole controller period median {:.2} us, max {:.1} us (this machine, active-set backend) |",
            r.solve_time_us.median, r.solve_time_us.max
        );
    }
    let _ = writeln!(s, "\n## Tables 2 and 3\n");
    s.push_str(&tables.markdown());

    for (sc, r, runs) in results {
        let _ = writeln!(s, "\n## {} — {}\n", sc.name, sc.description);
        if sc.name == "fig5" {
            let _ = writeln!(
                s,
                "A symmetric plant shows no offset without a force, yet the paper's plain MPC has one even at \
                 the design bias: this scenario applies a constant external force of {} N \
                 (`scenarios.fig5_external_force`) so that the plain MPC's missing disturbance model shows.\n",
                cfg.scenarios.fig5_external_force
            );
            let _ = writeln!(s, "![fig5](fig5/fig5.png)\n");
        }
        for run in runs {
            let stem = run_stem(sc.name, run);
            let _ = writeln!(s, "![{stem}]({}/{stem}.png)\n", sc.name);
        }
        s.push_str(&levels_table(r));
        for (run, t) in &r.touchdowns {
            let _ = writeln!(
                s,
                "\nTouchdown in run '{run}' at t = {t:.4} s; the run ended there."
            );
        }
    }

    let _ = writeln!(s, "\n## Inconsistencies in the paper found on the way\n");
    let _ = writeln!(
        s,
        "- **Sample time of the tables.** Table 3's P and Table 2's gains are reproduced by a zero-order-hold \
         design at Ts = 1 ms, not at the 5 kHz of Section 4.1 (see the table above). This simulation designs at \
         the configured rate ({} s).",
        cfg.controller.ts
    );
    let _ = writeln!(
        s,
        "- **Gamma in eq (2).** With Gamma = mu0 n^2 S the force is four times too strong for Table 1; \
         Gamma = mu0 n^2 S / 4 gives k_i = 13.69 N/A and k_q = 11410 N/m, matching Table 1's 13.65 N/A and 11.4 N/mm."
    );
    let _ = writeln!(
        s,
        "- **Sign of the innovation in eq (13).** Eq (13) prints L (-y + C x_hat); the stable predictor is \
         x_hat+ = A x_hat + B u + L (y - C x_hat), which is what the gains of Table 2 stabilise."
    );
    let _ = writeln!(
        s,
        "- **Disturbance current of Fig. 3.** The text says 0.2 A (about 3.5 N), the caption 0.25 A; 0.25 A times \
         k_i = 13.65 N/A is 3.4 N, so the caption's value is used."
    );
    s
}
