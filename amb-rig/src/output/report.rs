//! `report.md` of `amb-rig reproduce`: every scenario of the registry in
//! its order, each section written from the scenario's own outcome.

use std::fmt::Write;

use crate::config::RigConfig;
use crate::registry::{Entry, Kind, Outcome};

use super::{levels_table, run_stem};

/// Renders the report of `outcomes` (registry order); `analysis` is the
/// loop analysis summary; plots are referenced under `<scenario>/`.
pub fn render(
    cfg: &RigConfig,
    outcomes: &[(&'static Entry, Outcome)],
    analysis: &str,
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
    let mut first_paper = None;
    for (entry, outcome) in outcomes {
        if let (Kind::Paper(p), Outcome::Paper { report, .. }) = (entry.kind, outcome) {
            s.push_str(&(p.claims)(cfg, report));
            first_paper.get_or_insert(report);
        }
    }
    if let Some(r) = first_paper {
        let _ = writeln!(
            s,
            "| MPC computation time | at most 25 us (dSPACE, uAO-MPC) | whole controller period median {:.2} us, max {:.1} us (this machine, active-set backend) |",
            r.solve_time_us.median, r.solve_time_us.max
        );
    }
    for (_, outcome) in outcomes {
        if let Outcome::Tables(t) = outcome {
            let _ = writeln!(s, "\n## Tables 2 and 3\n");
            s.push_str(&t.markdown());
        }
    }

    for (entry, outcome) in outcomes {
        let (
            Kind::Paper(p),
            Outcome::Paper {
                scenario,
                report,
                runs,
            },
        ) = (entry.kind, outcome)
        else {
            continue;
        };
        let _ = writeln!(s, "\n## {} — {}\n", entry.name, entry.description);
        if let Some(notes) = p.notes {
            s.push_str(&notes(cfg));
        }
        if scenario.overlay.is_some() {
            let _ = writeln!(s, "![{0}]({0}/{0}.png)\n", entry.name);
        }
        for run in runs {
            let stem = run_stem(entry.name, run);
            let _ = writeln!(s, "![{stem}]({}/{stem}.png)\n", entry.name);
        }
        s.push_str(&levels_table(report));
        for (run, t) in &report.touchdowns {
            let _ = writeln!(
                s,
                "\nTouchdown in run '{run}' at t = {t:.4} s; the run ended there."
            );
        }
        for (run, t) in &report.divergences {
            let _ = writeln!(
                s,
                "\nIn run '{run}' the plant state became non-finite at t = {t:.4} s; the run ended there."
            );
        }
    }
    for (entry, outcome) in outcomes {
        if let Outcome::Faults(cases) = outcome {
            let _ = writeln!(s, "\n## {} — {}\n", entry.name, entry.description);
            s.push_str(&crate::faults::table(cases));
        }
    }
    let _ = writeln!(
        s,
        "\n## Loop analysis (unconstrained OF-MPC as an LTI compensator)\n\n![sensitivity](analysis/sensitivity.png)\n\n```text\n{analysis}```"
    );
    let mut rotor_intro = false;
    for (entry, outcome) in outcomes {
        if let Outcome::Rotor { report, .. } = outcome {
            if !rotor_intro {
                s.push('\n');
                s.push_str(crate::rotor::scenario::REPORT_INTRO);
                rotor_intro = true;
            }
            s.push_str(&crate::rotor::scenario::section(report, entry.name));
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
