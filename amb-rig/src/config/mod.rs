//! The rig configuration: the library's own parameter structs, read from
//! TOML through their `serde` feature (`--config FILE`), so every default
//! is written once, where the struct is defined:
//!
//! | section | type | defaults |
//! |---|---|---|
//! | `[plant]`, `[plant.params]`, `[plant.current_loop]`, `[plant.sensor]` | [`OneDofConfig`] | Table 1, Section 4.1 |
//! | `[controller]` | [`OfMpcSpec`] | Tables 2-3, Section 4.1 |
//! | `[scenarios]` | [`ScenarioSection`] | the report's choices |
//! | `[rotor]` and `[rotor.plant]`, `[rotor.plant.*]` | [`RotorSection`](crate::rotor::RotorSection), [`RotorAmbConfig`](amb_plants::rotor::RotorAmbConfig) | the 4-DOF rotor |
//!
//! Missing keys take their defaults; unknown keys and bad values are
//! errors that name the section and the key (or the quantity).

use amb_mpc::{Formulation, OfMpcSpec};
use amb_plants::one_dof::{OneDofConfig, OneDofParams};
use serde::{Deserialize, Serialize};

pub mod error;
pub mod rotor;
pub mod sweep;

/// Scenario options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioSection {
    /// Constant external force in fig5 \[N\] (see the report).
    pub fig5_external_force: f64,
}

impl Default for ScenarioSection {
    fn default() -> Self {
        Self {
            fig5_external_force: 2.0,
        }
    }
}

/// The whole rig configuration.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RigConfig {
    /// The 1-DOF plant: physical parameters (`[plant.params]`), current
    /// loops, sensor, clearance and model options. The scenarios add their
    /// schedules.
    pub plant: OneDofConfig,
    /// The controller design (the design pipeline's spec).
    pub controller: OfMpcSpec,
    /// Scenarios.
    pub scenarios: ScenarioSection,
    /// The 4-DOF rotor.
    pub rotor: rotor::RotorSection,
    /// Monte Carlo distributions of `amb-rig sweep` (configuration key ->
    /// spread; see [`crate::sweep`]); empty by default.
    #[serde(skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub sweep: sweep::SweepSection,
}

pub(crate) use error::{bad, core_to_config};

/// The comment of `[controller] kind` in `amb-rig config`.
const KIND_COMMENT: &str = "# \"of-mpc\" (the paper's), \"mpc\" (Fig 5b's plain MPC) or \"nonlinear\" (eq 2, Section 6): the 1-DOF scenarios' controller where --controller is not given (runs that name their own keep it; the rotor's designs are linear); design and analyse show the linear design (the nonlinear one's fallback), export refuses \"nonlinear\"\n";
pub use error::{ConfigError, MAX_TS};

impl RigConfig {
    /// Parses TOML text and validates it. Missing keys take the values of
    /// [`RigConfig::default`], table by table: the user's tables are laid
    /// over the default configuration before it is read, so a partial
    /// `[rotor.plant.actuator]` keeps the rotor's electromagnet defaults
    /// (2 A bias), not those of a fresh `OneDofParams`.
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let parse = |e: &dyn std::fmt::Display| ConfigError::Parse(e.to_string());
        let user: toml::Table = text.parse().map_err(|e| parse(&e))?;
        let mut merged = toml::Table::try_from(RigConfig::default()).map_err(|e| parse(&e))?;
        tables_stay_tables(&merged, &user, "")?;
        overlay(&mut merged, user);
        let cfg: RigConfig = toml::Value::Table(merged)
            .try_into()
            .map_err(|e| parse(&e))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// The configuration as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }

    /// The configuration as TOML with a comment above every key: its
    /// unit, valid range and meaning ([`crate::limits`]). What
    /// `amb-rig config` prints; it reads back as the same configuration.
    pub fn to_commented_toml(&self) -> String {
        let mut out = String::from(
            "# amb-rig configuration: every key with its unit and valid range.\n\
             # Missing keys take these defaults; `amb-rig run NAME --config FILE`.\n",
        );
        let mut section = String::new();
        for line in self.to_toml().lines() {
            if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                section = name.to_string();
                if !out.ends_with("\n\n") {
                    out.push('\n');
                }
                if section == "controller" && self.controller.kind.is_default() {
                    // the default kind is not serialised: shown here
                    out.push_str(line);
                    out.push('\n');
                    out.push_str(KIND_COMMENT);
                    out.push_str("kind = \"of-mpc\"\n");
                    continue;
                }
            } else if let Some((key, _)) = line.split_once(" = ") {
                if section == "controller" && key == "kind" {
                    out.push_str(KIND_COMMENT);
                } else if let Some(l) = crate::limits::find(&section, key) {
                    out.push_str(&format!("# {}: {}\n", l.range(), l.why));
                } else if key == "form" {
                    out.push_str("# \"predictor\" (eq 13, the paper) or \"filter\"\n");
                } else if section == "rotor.synchronous" && key == "mode" {
                    out.push_str(
                        "# \"off\", \"current-free\", \"force-free\" or \"centring\": what the unbalance compensation keeps free of the 1x\n",
                    );
                } else if section == "rotor.synchronous" && key == "runout" {
                    out.push_str(
                        "# \"off\" or \"reject\": runout states on every sensor at runout_orders\n",
                    );
                } else if section == "rotor.plant" && key == "runout" {
                    out.push_str(
                        "# sensor runout: [[rotor.plant.runout]] tables of order, amplitude [m] and phase [rad] per sensor (none by default)\n",
                    );
                } else {
                    out.push_str("# true or false\n");
                }
            }
            out.push_str(line);
            out.push('\n');
        }
        out
    }

    /// Physical parameters of the 1-DOF rig (Table 1).
    pub fn params(&self) -> OneDofParams {
        self.plant.params
    }

    /// The plant simulation settings (scenarios add their schedules).
    pub fn one_dof_config(&self) -> OneDofConfig {
        self.plant.clone()
    }

    /// Checks every value against its documented range
    /// ([`crate::limits`]), then the relations between values; errors name
    /// the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let mut table =
            toml::Table::try_from(self).map_err(|e| ConfigError::Parse(e.to_string()))?;
        // the sweep's spreads are checked by their own rules
        table.remove("sweep");
        crate::limits::check(&table)?;
        sweep::validate(&self.sweep)?;
        self.validate_controller()?;
        if !self.scenarios.fig5_external_force.is_finite() {
            return Err(bad(
                "scenarios.fig5_external_force",
                self.scenarios.fig5_external_force.to_string(),
                "must be finite",
            ));
        }
        // the library checks name the physical quantity; prefix it with the section
        let p = &self.plant;
        p.params
            .validate()
            .map_err(|e| core_to_config("plant.params", e))?;
        p.current_loop
            .validate()
            .and_then(|()| {
                p.current_loop
                    .check_discrete(&p.params, p.tau_i(), p.substeps.max(1))
            })
            .map_err(|e| core_to_config("plant.current_loop", e))?;
        p.sensor
            .validate()
            .map_err(|e| core_to_config("plant.sensor", e))?;
        p.validate().map_err(|e| core_to_config("plant", e))?;
        self.rotor.validate()?;
        // the design itself (eq 12 rank, Riccati, Kalman) is checked when
        // a command designs; its errors name the equation
        Ok(())
    }

    fn validate_controller(&self) -> Result<(), ConfigError> {
        let c = &self.controller;
        if !(c.ts.is_finite() && c.ts > 0.0 && c.ts <= MAX_TS) {
            return Err(bad(
                "controller.ts",
                c.ts.to_string(),
                "must be > 0 s and at most 0.01 s (the paper: 0.0002 s)",
            ));
        }
        let ratio = c.ts * self.plant.current_loop.rate_hz;
        if !(ratio.is_finite() && ratio >= 1.0 && (ratio - ratio.round()).abs() < 1e-6) {
            return Err(bad(
                "controller.ts",
                c.ts.to_string(),
                &format!(
                    "must be an integer multiple of the plant period 1/plant.current_loop.rate_hz = {} us",
                    1e6 / self.plant.current_loop.rate_hz
                ),
            ));
        }
        let max_n = amb_mpc::MpcSettings::MAX_DECISION_VARIABLES;
        if c.horizon == 0 || c.horizon > max_n {
            return Err(bad(
                "controller.horizon",
                c.horizon.to_string(),
                &format!("must be in 1..={max_n} (the paper: 12)"),
            ));
        }
        if c.q.len() != 2 {
            return Err(bad(
                "controller.q",
                format!("{:?}", c.q),
                "needs 2 entries (diagonal on q, v)",
            ));
        }
        if c.w.len() != 3 {
            return Err(bad(
                "controller.w",
                format!("{:?}", c.w),
                "needs 3 entries (diagonal on q, v, d)",
            ));
        }
        if !(c.u_max.is_finite() && c.u_max > 0.0) {
            return Err(bad(
                "controller.u_max",
                c.u_max.to_string(),
                "must be finite and > 0 A",
            ));
        }
        let dims = amb_core::Dims {
            nx: 2,
            nu: 1,
            ny: 1,
            nd: 1,
        };
        c.kalman_settings(dims, self.plant.params.nominal_gap)
            .validate(dims)
            .map_err(|e| ConfigError::Value {
                key: "controller.w / controller.v".into(),
                value: String::new(),
                rule: e.to_string(),
            })?;
        c.mpc_settings(dims, Formulation::OffsetFree)
            .validate(dims)
            .map_err(|e| ConfigError::Value {
                key: "controller.q / controller.r".into(),
                value: String::new(),
                rule: e.to_string(),
            })?;
        Ok(())
    }
}

/// Lays `user` over `base`: tables merge key by key, any other value
/// (numbers, strings, arrays) replaces the default.
/// Refuses a value of `user` that is not a table where the defaults have
/// one (issue 36: `[plant] params = [5.0]` was read positionally, the
/// array's first number taken as the first field), naming the key.
fn tables_stay_tables(
    base: &toml::Table,
    user: &toml::Table,
    prefix: &str,
) -> Result<(), ConfigError> {
    for (key, value) in user {
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        if let Some(toml::Value::Table(b)) = base.get(key) {
            match value {
                toml::Value::Table(u) => tables_stay_tables(b, u, &path)?,
                other => {
                    return Err(error::bad(
                        &path,
                        other.to_string(),
                        &format!(
                        "must be a table (a [{path}] section or {{ key = value, ... }}), not {} {}",
                        if other.type_str().starts_with(['a', 'i']) {
                            "an"
                        } else {
                            "a"
                        },
                        other.type_str()
                    ),
                    ))
                }
            }
        }
    }
    Ok(())
}

fn overlay(base: &mut toml::Table, user: toml::Table) {
    for (key, value) in user {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(u)) => overlay(b, u),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}
