//! Tables 2 and 3 recomputed at Ts = 1 ms next to the paper's values, from
//! the configuration's design (the paper's values need its weights, the
//! defaults).

use std::fmt::Write;

use serde::Serialize;

use crate::config::RigConfig;
use crate::design::DesignReport;
use crate::error::RigError;

pub use amb_analysis::paper_tables::{L_X1_NOTE, PAPER_L, PAPER_P};

/// Whether `cfg` is the paper's design (Tables 1-3 weights, noise
/// covariances and plant parameters), so that its values can stand beside
/// the paper's ([`amb_analysis::paper_tables::is_paper_design`]).
pub fn is_paper_config(cfg: &RigConfig) -> bool {
    amb_analysis::paper_tables::is_paper_design(&cfg.plant.params, &cfg.controller)
}

/// The recomputed tables.
#[derive(Debug, Clone, Serialize)]
pub struct Tables {
    /// Sample time of the recomputation \[s\].
    pub ts_s: f64,
    /// `P` from eq (18).
    pub p: Vec<Vec<f64>>,
    /// The paper's `P`.
    pub paper_p: [[f64; 2]; 2],
    /// Predictor gain `L`.
    pub l: Vec<f64>,
    /// The paper's `L`.
    pub paper_l: [f64; 3],
    /// `P` and `L` at the configured controller rate.
    pub at_controller_rate: DesignReport,
}

impl Tables {
    /// Recomputes the design of `cfg` at 1 ms and at `cfg.controller.ts`.
    pub fn compute(cfg: &RigConfig) -> Result<Self, RigError> {
        let at_1ms = crate::design::compute(cfg, 1e-3)?;
        let at_rate = crate::design::compute(cfg, cfg.controller.ts)?;
        Ok(Self {
            ts_s: 1e-3,
            p: at_1ms.p.clone(),
            paper_p: PAPER_P,
            l: at_1ms.l.iter().map(|r| r[0]).collect(),
            paper_l: PAPER_L,
            at_controller_rate: at_rate,
        })
    }

    /// Markdown rendering.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "| quantity | paper | amb at Ts = 1 ms | deviation | amb at Ts = {} s |",
            self.at_controller_rate.ts_s
        );
        let _ = writeln!(s, "|---|---|---|---|---|");
        for (i, j, name) in [(0, 0, "P11"), (0, 1, "P12"), (1, 1, "P22")] {
            let (paper, got) = (self.paper_p[i][j], self.p[i][j]);
            let _ = writeln!(
                s,
                "| {name} (Table 3) | {paper:.0} | {got:.0} | {:+.3} % | {:.0} |",
                100.0 * (got - paper) / paper,
                self.at_controller_rate.p[i][j]
            );
        }
        for (i, name) in ["L_x1", "L_x2", "L_d"].iter().enumerate() {
            let (paper, got) = (self.paper_l[i], self.l[i]);
            let _ = writeln!(
                s,
                "| {name} (Table 2) | {paper} | {got:.3} | {:+.2} % | {:.3} |",
                100.0 * (got - paper) / paper,
                self.at_controller_rate.l[i][0]
            );
        }
        let _ = writeln!(s, "\n{L_X1_NOTE}");
        s
    }
}

/// The JSON of `amb-rig design --json` (and of the Python `amb.design`):
/// the [`DesignReport`] at sample time `ts` \[s\], with the paper's
/// Tables 2-3 and the note on `L_x1` under `paper_tables` when `cfg` is the
/// paper's configuration and `ts` is its 1 ms.
pub fn design_json(cfg: &RigConfig, ts: f64) -> Result<serde_json::Value, RigError> {
    let mut v = serde_json::to_value(crate::design::compute(cfg, ts)?)?;
    if is_paper_config(cfg) && ts == 1e-3 {
        let t = Tables::compute(cfg)?;
        if let serde_json::Value::Object(map) = &mut v {
            map.insert(
                "paper_tables".into(),
                serde_json::json!({
                    "paper_p": t.paper_p,
                    "paper_l": t.paper_l,
                    "note": L_X1_NOTE,
                }),
            );
        }
    }
    Ok(v)
}
