//! The valid range of every configuration value, with its unit and the
//! reason for the bounds (physics, or the cost of a run): one table that
//! [`RigConfig::validate`](crate::config::RigConfig::validate) checks, that
//! `amb-rig config` prints beside each key and that `docs/config.md`
//! lists (a test keeps that file equal to [`markdown`]).
//!
//! The bounds are wide: they hold every bearing from a gram-scale rotor to
//! a ten-tonne one, and refuse only values that no bearing has or that the
//! simulation cannot represent (a 5e-324 m quantisation step, a 1 m
//! unbalance, an inductance of 1e-20 H). Relations between keys (the
//! clearance inside the air gap, `Ts` a multiple of the plant period, the
//! discrete current loop stable) are checked after the ranges, by the
//! library structs' own `validate`.

use std::fmt::Write;

use crate::config::error::{ConfigError, MAX_TS};

/// The range of one key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limit {
    /// The key's name inside its section, e.g. `mass`.
    pub name: &'static str,
    /// Smallest valid value (inclusive unless [`Limit::above_min`]).
    pub min: f64,
    /// Largest valid value (inclusive).
    pub max: f64,
    /// The value must be strictly greater than `min`.
    pub above_min: bool,
    /// `0` is also valid (it switches the effect off), below `min`.
    pub zero_off: bool,
    /// Unit, e.g. `kg` (`-` for a pure number).
    pub unit: &'static str,
    /// Why these bounds.
    pub why: &'static str,
}

const fn lim(
    name: &'static str,
    min: f64,
    max: f64,
    unit: &'static str,
    why: &'static str,
) -> Limit {
    Limit {
        name,
        min,
        max,
        above_min: false,
        zero_off: false,
        unit,
        why,
    }
}

/// `min < value <= max`.
const fn pos(
    name: &'static str,
    min: f64,
    max: f64,
    unit: &'static str,
    why: &'static str,
) -> Limit {
    Limit {
        above_min: true,
        ..lim(name, min, max, unit, why)
    }
}

/// `value == 0` or `min <= value <= max`.
const fn off_or(
    name: &'static str,
    min: f64,
    max: f64,
    unit: &'static str,
    why: &'static str,
) -> Limit {
    Limit {
        zero_off: true,
        ..lim(name, min, max, unit, why)
    }
}

/// The largest integer a TOML float holds exactly.
const EXACT_INT: f64 = 9_007_199_254_740_992.0;

const GAP: &str = "magnetic bearings have air gaps of 0.1-2 mm";

/// An electromagnet pair ([`OneDofParams`](amb_plants::one_dof::OneDofParams)).
pub const ELECTROMAGNET: &[Limit] = &[
    lim("mass", 1e-3, 1e4, "kg", "a gram to ten tonnes per axis (the paper: 3.41 kg)"),
    lim("pole_area", 1e-6, 0.1, "m^2", "1 mm^2 to 1000 cm^2 per pole"),
    lim("nominal_gap", 1e-5, 0.01, "m", GAP),
    lim("turns", 1.0, 1e5, "-", "at least one turn; 1e5 turns is beyond any coil former"),
    lim("coil_resistance", 1e-4, 1e3, "Ohm", "0.1 mOhm to 1 kOhm"),
    lim("coil_inductance", 1e-5, 10.0, "H", "10 uH to 10 H; below 10 uH the coil's time constant is shorter than any current loop's period"),
    lim("force_current_factor", 1e-3, 1e5, "N/A", "k_i of eq (2)"),
    lim("negative_stiffness", 1e-3, 1e10, "N/m", "k_q of eq (2): an electromagnet pair is open-loop unstable, k_q > 0"),
    lim("back_emf_factor", 1e-6, 1e5, "V s/m", "k_m: the voltage moving the rotor induces in the coil"),
    lim("bias_current", 1e-3, 100.0, "A", "1 mA to 100 A premagnetisation"),
    pos("pole_angle", 0.0, 1.5, "rad", "half the angle between the poles of a radial magnet, below pi/2"),
    lim("mu0", 1.2e-6, 1.3e-6, "H/m", "the vacuum permeability 4 pi 1e-7 = 1.2566e-6 (the paper rounds it to 1.26e-6)"),
];

/// The PI current loops ([`CurrentLoopParams`](amb_plants::one_dof::CurrentLoopParams)).
pub const CURRENT_LOOP: &[Limit] = &[
    lim("kp", 1e-3, 1e5, "V/A", "proportional gain of the PI current loop"),
    lim("tau_i", 1e-6, 100.0, "s", "integral time (default L0/R)"),
    lim("v_max", 0.1, 1e4, "V", "H-bridge supply voltage"),
    lim("rate_hz", 1e3, 1e6, "Hz", "1 kHz to 1 MHz: the plant integrates one step per loop period, so the rate sets the cost of a run"),
];

/// The displacement sensors ([`SensorParams`](amb_plants::one_dof::SensorParams)).
pub const SENSOR: &[Limit] = &[
    lim("noise_rms", 0.0, 1e-4, "m", "0 to 100 um rms: beyond that the noise is larger than the air gap"),
    off_or("quantisation", 1e-9, 1e-4, "m", "0 (off) or a 1 nm to 100 um step: no sensor resolves below 1 nm, and a step near 5e-324 m overflows the rounding"),
    pos("bandwidth_hz", 0.0, 1e7, "Hz", "first-order sensor bandwidth (absent: ideal)"),
    lim("seed", 0.0, EXACT_INT, "-", "noise seed, an integer"),
];

/// `[plant]` ([`OneDofConfig`](amb_plants::one_dof::OneDofConfig)).
pub const PLANT: &[Limit] = &[
    pos("clearance", 0.0, 0.01, "m", "backup clearance, inside the air gap (checked against nominal_gap)"),
    lim("substeps", 1.0, 100.0, "-", "RK4 substeps per current-loop period: one resolves the paper's coil (L/R = 16.6 ms) at 20 kHz; each one costs a plant step"),
    lim("initial_displacement", -0.01, 0.01, "m", "start position, inside the clearance (checked against clearance)"),
];

/// `[controller]` ([`OfMpcSpec`](amb_mpc::OfMpcSpec)).
pub const CONTROLLER: &[Limit] = &[
    pos("ts", 0.0, MAX_TS, "s", "controller period, a multiple of the plant period; at most 10 ms so that the open-loop pole (58 rad/s on the rig) is sampled well (the paper: 0.2 ms)"),
    lim("horizon", 1.0, 1000.0, "-", "prediction horizon N: the condensed QP has N nu variables and costs O(N^2) memory and up to O(N^3) per solve (the paper: 12)"),
    lim("q", 0.0, 1e15, "per state^2", "diagonal state weights [q, v], >= 0 (the paper: 5e6, 0.1)"),
    lim("r", 1e-30, 1e15, "1/A^2", "input weight R, at least 1e-30 (a subnormal weight underflows the Riccati iteration; the paper: 1)"),
    pos("u_max", 0.0, 1e3, "A", "input bound |u| <= u_max (the paper: 5 A)"),
    lim("w", 0.0, 1e12, "per state^2", "process-noise variances [q, v, d] of the Kalman filter, >= 0"),
    lim("v", 1e-30, 1.0, "m^2", "measurement-noise variance, at least 1e-30 (a subnormal variance underflows the Riccati iteration; the paper: 4e-10)"),
];

/// `[controller.harmonic]` ([`HarmonicSpec`](amb_mpc::HarmonicSpec)).
pub const CONTROLLER_HARMONIC: &[Limit] = &[
    pos("fundamental_hz", 0.0, 1e5, "Hz", "frequency f of the harmonic disturbance states (harmonic h at h f, below the controller's Nyquist frequency; a rotor's spin frequency)"),
    pos("w", 0.0, 1e12, "N^2 or m^2", "process-noise variance of each oscillator state, one per harmonic (input side in N^2, output side in m^2)"),
];

/// `[[controller.harmonic.harmonics]]`.
pub const CONTROLLER_HARMONICS: &[Limit] = &[lim(
    "order",
    1.0,
    16.0,
    "-",
    "the harmonic's order h (an integer; 1x unbalance, 2x runout)",
)];

/// `[rotor.synchronous]` ([`SynchronousSpec`](amb_rotor::SynchronousSpec)).
pub const ROTOR_SYNCHRONOUS: &[Limit] = &[
    lim("orders", 1.0, 16.0, "-", "orders h of the harmonic states on the bearing forces (1: unbalance)"),
    pos("w", 0.0, 1e12, "N^2", "process-noise variance of each oscillator state at w_reference_rpm, scaled by the speed to the fourth power (the unbalance force grows with its square)"),
    pos("w_reference_rpm", 0.0, 2e5, "rpm", "the speed at which the oscillators' process noise is w"),
    pos("min_speed_rpm", 0.0, 2e5, "rpm", "lowest speed the oscillators follow (they hold it below)"),
    lim("engage_rpm", 0.0, 2e5, "rpm", "the mode's objective from this speed up; below it (the fade-in band) every mode centres the rotor at 1x"),
    lim("runout_orders", 1.0, 16.0, "-", "orders h of the runout states on every sensor with runout = \"reject\" (an order may carry a force state or a runout state, not both)"),
    pos("w_runout", 0.0, 1e-6, "m^2", "process-noise variance of each runout state (1e-11: damping of their poles 7-20 %)"),
];

/// `[[rotor.plant.runout]]` ([`RunoutHarmonic`](amb_plants::rotor::RunoutHarmonic)).
pub const ROTOR_RUNOUT: &[Limit] = &[
    lim("order", 1.0, 16.0, "-", "the runout component turns at h times the spin"),
    lim("amplitude", 0.0, 1e-3, "m", "per sensor [x_A, x_B, y_A, y_B]; their sum at a sensor must stay below the backup clearance"),
    lim("phase", -100.0, 100.0, "rad", "per sensor at rotor angle 0 (any angle; a track's y sensor lags its x sensor by h pi / 2)"),
];

/// `[scenarios]`.
pub const SCENARIOS: &[Limit] = &[lim(
    "fig5_external_force",
    -1e4,
    1e4,
    "N",
    "the constant load in fig5; 10 kN is beyond any bearing this size (the rig carries about 70 N)",
)];

/// `[rotor]` ([`RotorSection`](crate::config::rotor::RotorSection)).
pub const ROTOR: &[Limit] = &[
    pos("u_max", 0.0, 1e3, "A", "input bound of every axis"),
    lim("speed_grid_rpm", 0.0, 2e5, "rpm", "speeds of the gain-scheduled design grid (1 to 1000 of them, increasing); 200,000 rpm is beyond the fastest AMB spindles"),
    lim("load_force", -1e4, 1e4, "N", "rotor-load: the load step at bearing A"),
    lim("speed_rpm", -2e5, 2e5, "rpm", "rotor-load and rotor-levitate: the spin speed"),
    lim("runup_speed_rpm", -2e5, 2e5, "rpm", "rotor-runup: the final speed"),
    lim("runup_duration", 1e-3, 60.0, "s", "rotor-runup: the ramp (the trace is kept in memory at the controller rate)"),
];

/// `[rotor.centralised]` ([`CentralisedSpec`](amb_rotor::CentralisedSpec)).
pub const ROTOR_CENTRALISED: &[Limit] = &[
    lim("q", 0.0, 1e15, "per state^2", "per-axis state weights of the coupled design, [s, v, i] with the current loops in the model, [s, v] without; >= 0"),
    lim("w", 0.0, 1e12, "per state^2", "per-axis process-noise variances of its Kalman filter, [s, v, i, d] or [s, v, d]; >= 0"),
];

/// `[rotor.speed_measurement]` ([`SpeedMeasurement`](crate::config::rotor::SpeedMeasurement)).
pub const SPEED_MEASUREMENT: &[Limit] = &[
    pos(
        "scale",
        0.0,
        10.0,
        "-",
        "measured speed = scale x true speed + offset: a speed sensor's gain error (1: exact)",
    ),
    lim(
        "offset_rpm",
        -2e5,
        2e5,
        "rpm",
        "the speed sensor's offset (0: exact)",
    ),
];

/// `[rotor.flexible]` ([`FlexibleShaft`](amb_plants::flexible::FlexibleShaft)).
pub const FLEXIBLE: &[Limit] = &[
    pos("youngs_modulus", 1e6, 1e13, "Pa", "the shaft's Young's modulus (steel: 211e9; rubber to beyond diamond)"),
    pos("shear_modulus", 1e5, 1e13, "Pa", "the shaft's shear modulus (steel: E / 2.6); E / (2 G) - 1 must be a Poisson's ratio in (-1, 0.5)"),
    lim("shear_coefficient", 0.0, 2.0, "-", "Timoshenko shear coefficient (0: Hutchinson's for a solid circle, 0.925 for steel)"),
    pos("max_element_length", 1e-4, 10.0, "m", "longest finite element (at most 400 nodes)"),
    lim("sensor_z", -10.0, 10.0, "m", "sensor planes [A, B] from the centre, on the shaft"),
    lim("backup_z", -10.0, 10.0, "m", "backup-bearing planes [A, B] from the centre, on the shaft"),
    lim("mass_damping", 0.0, 1e4, "1/s", "alpha of the proportional damping alpha M + beta K"),
    lim("stiffness_damping", 0.0, 1.0, "s", "beta of the proportional damping (5e-7: 0.1 % at 650 Hz)"),
];

/// `[rotor.flexible_control]` ([`FlexibleSpec`](amb_rotor::FlexibleSpec)).
pub const FLEXIBLE_CONTROL: &[Limit] = &[
    lim(
        "plant_bending_modes",
        1.0,
        20.0,
        "-",
        "bending modes per plane of the flexible plant and its analysis model",
    ),
    lim(
        "model_bending_modes",
        0.0,
        20.0,
        "-",
        "bending modes per plane in the flexible design's model (at most the plant's)",
    ),
    lim(
        "q_bending",
        0.0,
        1e15,
        "per state^2",
        "the flexible design's weights on each bending coordinate and its velocity",
    ),
    lim(
        "w_bending",
        0.0,
        1e12,
        "per state^2",
        "its process-noise variances on them",
    ),
    pos(
        "w_disturbance",
        0.0,
        1e12,
        "N^2",
        "the flexible designs' process-noise variance of the disturbance forces",
    ),
    lim(
        "synchronous_bypass_rpm",
        0.0,
        2e5,
        "rpm",
        "speed band [low, high] in which the flexible design's unbalance compensation is off (the outboard sensors' 1x transmission zero)",
    ),
    pos(
        "synchronous_w_max",
        0.0,
        1e12,
        "N^2",
        "upper bound on the flexible design's oscillator process noise (uncapped it saturates the H-bridges at speed)",
    ),
];

/// `[rotor.plant]` ([`RotorAmbConfig`](amb_plants::rotor::RotorAmbConfig)).
pub const ROTOR_PLANT: &[Limit] = &[
    lim("physics_step_periods", 1.0, 100.0, "-", "current-loop periods per rapier step"),
    lim("solver_iterations", 1.0, 256.0, "-", "rapier solver iterations per physics step"),
    lim("max_substep_spin_angle", 1e-4, 1.0, "rad", "largest spin angle per rapier substep (the substeps are capped at 256 per step)"),
    lim("gravity", 0.0, 100.0, "m/s^2", "along -y (0: a vertical or weightless rotor; 9.81 on earth)"),
    lim("unbalance_eccentricity", 0.0, 1e-4, "m", "centre-of-mass offset: ISO 1940 G 2.5 at 30,000 rpm is 0.8 um, 100 um is a rotor that lost a blade (and must stay inside the backup clearance)"),
];

/// `[rotor.plant.rotor]` ([`RotorParams`](amb_plants::rotor::RotorParams)).
pub const ROTOR_GEOMETRY: &[Limit] = &[
    lim(
        "density",
        100.0,
        3e4,
        "kg/m^3",
        "foams to tungsten (steel: 7850)",
    ),
    lim("shaft_radius", 1e-3, 1.0, "m", "shaft radius"),
    lim("shaft_length", 0.01, 20.0, "m", "shaft length"),
    lim("disk_radius", 1e-3, 5.0, "m", "disk radius"),
    lim("disk_thickness", 1e-4, 5.0, "m", "disk thickness"),
    lim("a", 1e-3, 10.0, "m", "bearing A from the centre of mass"),
    lim("b", 1e-3, 10.0, "m", "bearing B from the centre of mass"),
];

/// `[rotor.plant.backup]` ([`BackupBearing`](amb_plants::rotor::BackupBearing)).
pub const BACKUP: &[Limit] = &[
    pos(
        "clearance",
        0.0,
        0.01,
        "m",
        "backup clearance, inside the air gap (checked against nominal_gap)",
    ),
    lim(
        "stiffness",
        1e3,
        1e12,
        "N/m",
        "contact stiffness of the backup bearing",
    ),
    lim("damping", 0.0, 1e9, "N s/m", "contact damping"),
];

/// `[rotor.plant.spin]` ([`SpinDrive`](amb_plants::rotor::SpinDrive)).
pub const SPIN: &[Limit] = &[
    pos(
        "bandwidth",
        0.0,
        1e4,
        "rad/s",
        "speed-loop bandwidth of the drive",
    ),
    pos("max_torque", 0.0, 1e5, "N m", "drive torque limit"),
];

/// Every section and its limits, in the order of `amb-rig config`.
pub const SECTIONS: &[(&str, &[Limit])] = &[
    ("plant", PLANT),
    ("plant.params", ELECTROMAGNET),
    ("plant.current_loop", CURRENT_LOOP),
    ("plant.sensor", SENSOR),
    ("controller", CONTROLLER),
    ("controller.harmonic", CONTROLLER_HARMONIC),
    ("controller.harmonic.harmonics", CONTROLLER_HARMONICS),
    ("scenarios", SCENARIOS),
    ("rotor", ROTOR),
    ("rotor.centralised", ROTOR_CENTRALISED),
    ("rotor.speed_measurement", SPEED_MEASUREMENT),
    ("rotor.flexible", FLEXIBLE),
    ("rotor.flexible_control", FLEXIBLE_CONTROL),
    ("rotor.synchronous", ROTOR_SYNCHRONOUS),
    ("rotor.plant", ROTOR_PLANT),
    ("rotor.plant.runout", ROTOR_RUNOUT),
    ("rotor.plant.rotor", ROTOR_GEOMETRY),
    ("rotor.plant.actuator", ELECTROMAGNET),
    ("rotor.plant.current_loop", CURRENT_LOOP),
    ("rotor.plant.sensor", SENSOR),
    ("rotor.plant.backup", BACKUP),
    ("rotor.plant.spin", SPIN),
];

/// The limit of `section.name`, if it has one.
pub fn find(section: &str, name: &str) -> Option<&'static Limit> {
    SECTIONS
        .iter()
        .find(|(s, _)| *s == section)
        .and_then(|(_, ls)| ls.iter().find(|l| l.name == name))
}

impl Limit {
    /// Whether `v` is valid.
    pub fn admits(&self, v: f64) -> bool {
        if self.zero_off && v == 0.0 {
            return true;
        }
        let above = if self.above_min {
            v > self.min
        } else {
            v >= self.min
        };
        v.is_finite() && above && v <= self.max
    }

    /// The range in words, e.g. `in [0.001, 10000] kg`.
    pub fn range(&self) -> String {
        let open = if self.above_min { '(' } else { '[' };
        let off = if self.zero_off { "0 or " } else { "" };
        let unit = if self.unit == "-" { "" } else { self.unit };
        format!("{off}in {open}{}, {}] {unit}", num(self.min), num(self.max))
            .trim_end()
            .to_string()
    }
}

/// A bound as people write it: `0.001`, `1e-9`, `20000`.
fn num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Checks every number of `table` (the configuration as TOML, every key
/// present) against its limit; a number without a limit is an error too,
/// so that no key goes unchecked.
pub fn check(table: &toml::Table) -> Result<(), ConfigError> {
    walk("", table)
}

fn walk(section: &str, table: &toml::Table) -> Result<(), ConfigError> {
    for (name, value) in table {
        let path = if section.is_empty() {
            name.clone()
        } else {
            format!("{section}.{name}")
        };
        let numbers: Vec<f64> = match value {
            toml::Value::Table(t) => {
                walk(&path, t)?;
                continue;
            }
            toml::Value::Float(v) => vec![*v],
            toml::Value::Integer(v) => vec![*v as f64],
            toml::Value::Array(items)
                if !items.is_empty() && items.iter().all(|i| i.is_table()) =>
            {
                for t in items.iter().filter_map(toml::Value::as_table) {
                    walk(&path, t)?;
                }
                continue;
            }
            // an empty array of tables (no `[[section]]` given)
            toml::Value::Array(items)
                if items.is_empty() && SECTIONS.iter().any(|(s, _)| *s == path) =>
            {
                continue;
            }
            toml::Value::Array(items) => items
                .iter()
                .filter_map(|i| match i {
                    toml::Value::Float(v) => Some(*v),
                    toml::Value::Integer(v) => Some(*v as f64),
                    _ => None,
                })
                .collect(),
            _ => continue,
        };
        let Some(limit) = find(section, name) else {
            return Err(ConfigError::Value {
                key: path,
                value: String::new(),
                rule: "has no documented range (a key the rig does not know)".into(),
            });
        };
        if let Some(v) = numbers.iter().find(|v| !limit.admits(**v)) {
            return Err(ConfigError::Value {
                key: path,
                value: amb_core::error::readable(*v),
                rule: format!("must be {} ({})", limit.range(), limit.why),
            });
        }
    }
    Ok(())
}

/// The table of every key's range, as `docs/config.md` holds it.
pub fn markdown() -> String {
    let mut s = String::from(
        "# Configuration keys and their valid ranges\n\n\
         Generated from `amb-rig/src/limits.rs` (a test keeps the two equal).\n\
         `amb-rig config` prints the defaults with these ranges as comments;\n\
         a value outside its range is refused with the key, the value and\n\
         the rule. Relations between keys (the clearance inside the air\n\
         gap, `controller.ts` a multiple of the plant period, the discrete\n\
         current loop stable, the unbalance inside the backup clearance)\n\
         are checked after the ranges.\n",
    );
    for (section, limits) in SECTIONS {
        let _ = write!(
            s,
            "\n## `[{section}]`\n\n| key | valid | why |\n|---|---|---|\n"
        );
        for l in *limits {
            let _ = writeln!(s, "| `{}` | {} | {} |", l.name, l.range(), l.why);
        }
    }
    s
}
