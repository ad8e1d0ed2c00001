//! Table-driven bad inputs across the crates and the command line: each is
//! rejected with the specific error (variant or message), none panics.

use std::process::Command;

use amb_core::prelude::*;
use amb_core::riccati::kalman_gains;
use amb_estimators::{EstimatorError, KalmanSettings, SteadyStateKalman};
use amb_mpc::{CondensedMpc, MpcError, MpcSettings, TargetCalculator};
use amb_plants::one_dof::{OneDofAmb, OneDofConfig, OneDofParams, SensorFault, SensorFaultKind};
use amb_plants::Schedule;
use amb_rig::config::{ConfigError, RigConfig};
use nalgebra::{dmatrix, dvector, DMatrix};

fn model() -> AugmentedModel {
    AugmentedModel::new(zoh(&OneDofParams::default().linear_model().unwrap(), 200e-6).unwrap())
        .unwrap()
}

fn mpc(f: impl FnOnce(&mut MpcSettings)) -> MpcSettings {
    let mut s = MpcSettings::new(
        12,
        DMatrix::from_diagonal(&dvector![5e6, 0.1]),
        dmatrix![1.0],
        5.0,
    );
    f(&mut s);
    s
}

fn plant(f: impl FnOnce(&mut OneDofConfig)) -> OneDofConfig {
    let mut c = OneDofConfig::default();
    f(&mut c);
    c
}

fn core_err<T: std::fmt::Debug>(r: Result<T, CoreError>) -> CoreError {
    r.expect_err("must be rejected")
}

#[test]
fn thirty_and_more_bad_inputs_are_typed_errors() {
    let mut checked = 0;
    let mut check = |name: &str, ok: bool| {
        assert!(ok, "{name}");
        checked += 1;
    };
    let ss = |a, b, bd, c, cd| StateSpace::new(a, b, bd, c, cd);
    // amb-core: models
    check(
        "A not square",
        matches!(
            core_err(ss(
                DMatrix::zeros(2, 3),
                DMatrix::zeros(2, 1),
                DMatrix::zeros(2, 1),
                DMatrix::zeros(1, 2),
                DMatrix::zeros(1, 1)
            )),
            CoreError::DimensionMismatch { what: "A", .. }
        ),
    );
    check(
        "B rows",
        matches!(
            core_err(ss(
                DMatrix::zeros(2, 2),
                DMatrix::zeros(3, 1),
                DMatrix::zeros(2, 1),
                DMatrix::zeros(1, 2),
                DMatrix::zeros(1, 1)
            )),
            CoreError::DimensionMismatch { what: "B", .. }
        ),
    );
    check(
        "C cols",
        matches!(
            core_err(ss(
                DMatrix::zeros(2, 2),
                DMatrix::zeros(2, 1),
                DMatrix::zeros(2, 1),
                DMatrix::zeros(1, 3),
                DMatrix::zeros(1, 1)
            )),
            CoreError::DimensionMismatch { what: "C", .. }
        ),
    );
    check(
        "NaN in A",
        matches!(
            core_err(ss(
                dmatrix![0.0, f64::NAN; 1.0, 0.0],
                DMatrix::zeros(2, 1),
                DMatrix::zeros(2, 1),
                DMatrix::zeros(1, 2),
                DMatrix::zeros(1, 1)
            )),
            CoreError::NonFinite { what: "A", .. }
        ),
    );
    let cont = OneDofParams::default().linear_model().unwrap();
    check(
        "Ts = 0",
        matches!(
            core_err(zoh(&cont, 0.0)),
            CoreError::InvalidParameter { .. }
        ),
    );
    check(
        "Ts = -1",
        matches!(
            core_err(zoh(&cont, -1.0)),
            CoreError::InvalidParameter { .. }
        ),
    );
    check(
        "Ts = NaN",
        matches!(
            core_err(zoh(&cont, f64::NAN)),
            CoreError::InvalidParameter { .. }
        ),
    );
    // amb-core: Riccati
    let a = dmatrix![1.2, 0.0; 0.0, 0.5];
    check(
        "not stabilisable",
        matches!(
            core_err(solve_dare(
                &a,
                &dmatrix![0.0; 1.0],
                &DMatrix::identity(2, 2),
                &dmatrix![1.0]
            )),
            CoreError::NotStabilisable { .. }
        ),
    );
    check(
        "not detectable",
        matches!(
            core_err(solve_dare(
                &a,
                &dmatrix![1.0; 0.0],
                &dmatrix![0.0, 0.0; 0.0, 1.0],
                &dmatrix![1.0]
            )),
            CoreError::NotDetectable { .. }
        ),
    );
    check(
        "R = 0",
        matches!(
            core_err(solve_dare(
                &a,
                &dmatrix![1.0; 0.0],
                &DMatrix::identity(2, 2),
                &dmatrix![0.0]
            )),
            CoreError::NotPositiveDefinite { what: "R", .. }
        ),
    );
    check(
        "Q indefinite",
        matches!(
            core_err(solve_dare(
                &a,
                &dmatrix![1.0; 0.0],
                &dmatrix![1.0, 0.0; 0.0, -1.0],
                &dmatrix![1.0]
            )),
            CoreError::NotPositiveSemidefinite { what: "Q", .. }
        ),
    );
    check(
        "Q asymmetric",
        matches!(
            core_err(solve_dare(
                &a,
                &dmatrix![1.0; 0.0],
                &dmatrix![1.0, 1.0; 0.0, 1.0],
                &dmatrix![1.0]
            )),
            CoreError::NotSymmetric { what: "Q", .. }
        ),
    );
    check(
        "V = 0",
        matches!(
            core_err(kalman_gains(
                &a,
                &dmatrix![1.0, 0.0],
                &DMatrix::identity(2, 2),
                &dmatrix![0.0],
                &DMatrix::zeros(2, 1)
            )),
            CoreError::NotPositiveDefinite { what: "V", .. }
        ),
    );
    // amb-core: augmentation (eq 12)
    let two_d = cont
        .with_disturbance(DMatrix::identity(2, 2), DMatrix::zeros(1, 2))
        .unwrap();
    check(
        "nd > ny",
        matches!(
            core_err(AugmentedModel::new(
                zoh(&ContinuousLti::new(two_d), 1e-3).unwrap()
            )),
            CoreError::RankCondition { .. }
        ),
    );
    // amb-estimators
    let est = |s: KalmanSettings| {
        SteadyStateKalman::new(&model(), s)
            .map(|_| ())
            .expect_err("rejected")
    };
    let w = DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 1.0]);
    check(
        "W size",
        matches!(
            est(KalmanSettings::new(
                DMatrix::identity(2, 2),
                dmatrix![4e-10]
            )),
            EstimatorError::Core(CoreError::DimensionMismatch { what: "W", .. })
        ),
    );
    check(
        "V negative",
        matches!(
            est(KalmanSettings::new(w.clone(), dmatrix![-1.0])),
            EstimatorError::Core(CoreError::NotPositiveDefinite { what: "V", .. })
        ),
    );
    check(
        "W_d = 0",
        matches!(
            est(KalmanSettings::new(
                DMatrix::from_diagonal(&dvector![4e-10, 4e-10, 0.0]),
                dmatrix![4e-10]
            )),
            EstimatorError::Core(CoreError::NotStabilisable { .. })
        ),
    );
    let mut s = KalmanSettings::new(w.clone(), dmatrix![4e-10]);
    s.max_abs_measurement = -1.0;
    check(
        "negative measurement bound",
        matches!(
            est(s),
            EstimatorError::Core(CoreError::InvalidParameter {
                what: "max_abs_measurement",
                ..
            })
        ),
    );
    // amb-mpc
    let cm = |s: MpcSettings| {
        CondensedMpc::new(&model(), s)
            .map(|_| ())
            .expect_err("rejected")
    };
    check(
        "horizon 0",
        matches!(cm(mpc(|s| s.horizon = 0)), MpcError::Horizon(0)),
    );
    check(
        "u_min >= u_max",
        matches!(
            cm(mpc(|s| s.u_min[0] = 6.0)),
            MpcError::EmptyBounds { index: 0, .. }
        ),
    );
    check(
        "NaN bound",
        matches!(
            cm(mpc(|s| s.u_max[0] = f64::NAN)),
            MpcError::EmptyBounds { .. }
        ),
    );
    check(
        "R = 0 in MPC",
        matches!(
            cm(mpc(|s| s.r = dmatrix![0.0])),
            MpcError::Core(CoreError::NotPositiveDefinite { what: "R", .. })
        ),
    );
    check(
        "Q wrong size",
        matches!(
            cm(mpc(|s| s.q = DMatrix::identity(3, 3))),
            MpcError::Core(CoreError::DimensionMismatch { what: "Q", .. })
        ),
    );
    check(
        "P indefinite",
        matches!(
            cm(mpc(|s| s.p = Some(-DMatrix::identity(2, 2)))),
            MpcError::Core(CoreError::NotPositiveSemidefinite { what: "P", .. })
        ),
    );
    check(
        "target weight",
        matches!(
            TargetCalculator::new(
                &model(),
                &mpc(|s| s.target_output_weight = Some(dmatrix![0.0]))
            )
            .map(|_| ()),
            Err(MpcError::Core(CoreError::NotPositiveDefinite { .. }))
        ),
    );
    // amb-plants
    let pl = |c: OneDofConfig| OneDofAmb::new(c).map(|_| ()).expect_err("rejected");
    check(
        "mass 0",
        matches!(
            pl(plant(|c| c.params.mass = 0.0)),
            CoreError::InvalidParameter {
                what: "mass m [kg]",
                ..
            }
        ),
    );
    check(
        "gap negative",
        matches!(
            pl(plant(|c| c.params.nominal_gap = -1e-3)),
            CoreError::InvalidParameter { .. }
        ),
    );
    check(
        "resistance 0",
        matches!(
            pl(plant(|c| c.params.coil_resistance = 0.0)),
            CoreError::InvalidParameter {
                what: "coil resistance R [Ohm]",
                ..
            }
        ),
    );
    check(
        "inductance inf",
        matches!(
            pl(plant(|c| c.params.coil_inductance = f64::INFINITY)),
            CoreError::InvalidParameter { .. }
        ),
    );
    check(
        "clearance beyond the gap",
        matches!(
            pl(plant(|c| c.clearance = 1e-3)),
            CoreError::InvalidParameter {
                what: "clearance [m]",
                ..
            }
        ),
    );
    check(
        "pole angle 90 deg",
        matches!(
            pl(plant(|c| c.params.pole_angle = std::f64::consts::FRAC_PI_2)),
            CoreError::InvalidParameter { .. }
        ),
    );
    check(
        "loop rate 0",
        matches!(
            pl(plant(|c| c.current_loop.rate_hz = 0.0)),
            CoreError::InvalidParameter { .. }
        ),
    );
    check(
        "fault window reversed",
        matches!(
            pl(plant(|c| c.sensor_faults = vec![SensorFault {
                start: 0.3,
                end: 0.2,
                kind: SensorFaultKind::Stuck
            }])),
            CoreError::InvalidParameter { .. }
        ),
    );
    check(
        "open coil index",
        matches!(
            pl(plant(|c| c.open_coil = Some((2, 0.1)))),
            CoreError::InvalidParameter { .. }
        ),
    );
    check(
        "schedule out of order",
        Schedule::steps(0.0, vec![(0.2, 1.0), (0.1, 2.0)]).is_err(),
    );
    // amb-rig configuration
    let cfg = |t: &str| RigConfig::from_toml(t).expect_err("rejected");
    check(
        "unknown section",
        matches!(cfg("[plantt]\nmass = 1.0\n"), ConfigError::Parse(m) if m.contains("plantt")),
    );
    check(
        "unknown key",
        matches!(cfg("[plant.params]\nmas = 1.0\n"), ConfigError::Parse(m) if m.contains("mas")),
    );
    check(
        "wrong type",
        matches!(cfg("[controller]\nts = \"fast\"\n"), ConfigError::Parse(m) if m.contains("ts")),
    );
    check(
        "ts not a multiple",
        matches!(
            cfg("[controller]\nts = 0.00013\n"),
            ConfigError::Value { key, .. } if key == "controller.ts"
        ),
    );
    check(
        "q with 3 entries",
        matches!(
            cfg("[controller]\nq = [1.0, 2.0, 3.0]\n"),
            ConfigError::Value { key, .. } if key == "controller.q"
        ),
    );
    check(
        "form",
        matches!(
            cfg("[controller]\nform = \"smoother\"\n"),
            ConfigError::Parse(m) if m.contains("form") && m.contains("filter")
        ),
    );
    check(
        "u_max 0",
        matches!(
            cfg("[controller]\nu_max = 0.0\n"),
            ConfigError::Value { key, .. } if key == "controller.u_max"
        ),
    );
    check(
        "negative mass",
        matches!(
            cfg("[plant.params]\nmass = -3.0\n"),
            ConfigError::Value { key, .. } if key == "plant.params.mass"
        ),
    );
    check(
        "negative V",
        matches!(cfg("[controller]\nv = -1.0\n"), ConfigError::Value { .. }),
    );
    // the 4-DOF rotor's section
    for (name, text, key) in [
        (
            "negative sensor noise",
            "[plant.sensor]\nnoise_rms = -1e-6\n",
            "plant.sensor.noise_rms",
        ),
        (
            "a 1 s controller period",
            "[controller]\nts = 1.0\n",
            "controller.ts",
        ),
        (
            "horizon 100000 (aborted allocating 160 GB before)",
            "[controller]\nhorizon = 100000\n",
            "controller.horizon",
        ),
        (
            "horizon 2^63 - 1 (capacity overflow before)",
            "[controller]\nhorizon = 9223372036854775807\n",
            "controller.horizon",
        ),
        (
            "run-up of a million seconds (960 GB of trace before)",
            "[rotor]\nrunup_duration = 1e6\n",
            "rotor.runup_duration",
        ),
        (
            "current loops at 1e300 Hz (looped forever before)",
            "[plant.current_loop]\nrate_hz = 1e300\n",
            "plant.current_loop.rate_hz",
        ),
        (
            "zero current-loop gain",
            "[plant.current_loop]\nkp = 0.0\n",
            "plant.current_loop.kp",
        ),
        (
            "rotor electromagnet with no turns",
            "[rotor.plant.actuator]\nturns = 0.0\n",
            "rotor.plant.actuator.turns",
        ),
        (
            "rotor actuator mass (unused)",
            "[rotor.plant.actuator]\nmass = 2.0\n",
            "rotor.plant.actuator.mass",
        ),
        ("rotor u_max nan", "[rotor]\nu_max = nan\n", "rotor.u_max"),
        (
            "rotor empty speed grid",
            "[rotor]\nspeed_grid_rpm = []\n",
            "rotor.speed_grid_rpm",
        ),
        (
            "rotor negative grid speed",
            "[rotor]\nspeed_grid_rpm = [-100.0, 0.0]\n",
            "rotor.speed_grid_rpm",
        ),
        (
            "rotor run-up of zero length",
            "[rotor]\nrunup_duration = 0.0\n",
            "rotor.runup_duration",
        ),
        (
            "rotor infinite load",
            "[rotor]\nload_force = inf\n",
            "rotor.load_force",
        ),
        (
            "rotor zero shaft radius",
            "[rotor.plant.rotor]\nshaft_radius = 0.0\n",
            "rotor.plant.rotor.shaft_radius",
        ),
        (
            "rotor zero solver iterations",
            "[rotor.plant]\nsolver_iterations = 0\n",
            "rotor.plant.solver_iterations",
        ),
        (
            "rotor clearance beyond the gap",
            "[rotor.plant.backup]\nclearance = 0.0007\n",
            "rotor.plant",
        ),
        (
            "rotor negative damping",
            "[rotor.plant.backup]\ndamping = -1.0\n",
            "rotor.plant.backup.damping",
        ),
    ] {
        check(
            name,
            matches!(cfg(text), ConfigError::Value { key: k, .. } if k == key),
        );
    }
    // the command line: one clear line, non-zero exit
    let rig = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_amb-rig"))
            .args(args)
            .output()
            .unwrap()
    };
    for args in [
        &["design", "--ts", "-1"][..],
        &["design", "--ts", "abc"],
        &["run", "fig9"],
        &["run", "fig3", "--backend", "gurobi"],
        &["run", "fig3", "--controller", "pid"],
        &["run", "fig3", "--config", "/does/not/exist.toml"],
        &["run", "fig3", "--config", "/dev/zero"],
        &["run", "fig3", "--config", "/tmp"],
        &["design", "--ts", "-inf"],
        &["design", "--ts", "1e308"],
        &["run", "rotor-load", "--backend", "clarabel"],
        &["run", "rotor-runup", "--controller", "mpc"],
        &["run", "fig5", "--controller", "mpc"],
        &["run", "tables", "--backend", "clarabel"],
        &["run", "fig3", "--timing"],
        &["run", "rotor-spin"],
        &["frobnicate"],
    ] {
        let out = rig(args);
        let err = String::from_utf8_lossy(&out.stderr);
        check(
            &format!("cli {args:?}"),
            !out.status.success()
                && !err.contains("panicked")
                && err.lines().next().is_some_and(|l| l.starts_with("error")),
        );
    }
    assert!(checked >= 30, "only {checked} bad inputs");
    eprintln!("{checked} bad inputs rejected");
}

/// Every key of the configuration refuses values outside its documented
/// range ([`amb_rig::limits`]) with an error naming exactly that key: just
/// below the minimum (or the minimum itself where it is excluded), above
/// the maximum, NaN and both infinities.
#[test]
fn every_key_refuses_values_outside_its_range() {
    // the defaults with the optional harmonic section present
    let mut with_optional = RigConfig::default();
    with_optional.controller.harmonic = Some(amb_mpc::HarmonicSpec::single(
        120.0,
        1,
        amb_core::harmonic::HarmonicSide::Input,
        1.0,
    ));
    with_optional.rotor.plant.runout = vec![amb_plants::rotor::RunoutHarmonic::track(
        1,
        [1e-6, 1e-6],
        [0.0, 0.0],
    )];
    let defaults = toml::Table::try_from(with_optional).unwrap();
    let mut checked = 0;
    for (section, limits) in amb_rig::limits::SECTIONS {
        let mut t = &defaults;
        for part in section.split('.') {
            t = match &t[part] {
                // an array of tables: its first entry carries the keys
                toml::Value::Array(items) => items[0].as_table().unwrap(),
                v => v.as_table().unwrap(),
            };
        }
        for l in *limits {
            // `orders` and `runout_orders` are lists of unsigned integers
            let integer = matches!(t.get(l.name), Some(toml::Value::Integer(_)))
                || matches!(l.name, "orders" | "runout_orders");
            let below = if l.above_min {
                l.min
            } else if l.min > 0.0 {
                l.min / 2.0
            } else if l.min < 0.0 {
                l.min * 2.0
            } else {
                -1.0
            };
            let mut values = vec![below, l.max * 2.0 + 1.0];
            if !integer {
                values.extend([f64::NAN, f64::INFINITY, f64::NEG_INFINITY]);
            }
            for v in values {
                if integer && v < 0.0 {
                    // an unsigned key: the parser refuses a negative count
                    continue;
                }
                let written = if integer {
                    format!("{}", v.floor() as i64)
                } else if v.is_nan() {
                    "nan".into()
                } else if v.is_infinite() {
                    (if v > 0.0 { "inf" } else { "-inf" }).into()
                } else {
                    format!("{v:e}")
                };
                let value = match (*section, l.name) {
                    ("rotor.centralised", "q") => format!("[{written}, 10.0, 0.0]"),
                    ("rotor.centralised", "w") => format!("[{written}, 4e-6, 1e-6, 1.0]"),
                    ("rotor.synchronous", "w") => written.clone(),
                    (_, "q") => format!("[{written}, 0.1]"),
                    (_, "w") => format!("[{written}, 4e-10, 1.0]"),
                    (_, "speed_grid_rpm" | "orders" | "runout_orders") => format!("[{written}]"),
                    ("rotor.plant.runout", "amplitude" | "phase") => {
                        format!("[{written}, 0.0, 0.0, 0.0]")
                    }
                    (
                        _,
                        "sensor_z"
                        | "backup_z"
                        | "q_bending"
                        | "w_bending"
                        | "synchronous_bypass_rpm",
                    ) => {
                        format!("[{written}, 0.0]")
                    }
                    _ => written.clone(),
                };
                // the harmonic tables need their other fields to parse
                let complete = |name: &str, line: String| {
                    let mut fields = vec![
                        ("fundamental_hz", "120.0".to_string()),
                        ("w", "[1.0]".to_string()),
                        ("harmonics", "[{ order = 1, side = \"input\" }]".to_string()),
                    ];
                    fields.retain(|(k, _)| *k != name);
                    let rest: Vec<String> =
                        fields.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                    format!("[controller.harmonic]\n{}\n{line}\n", rest.join("\n"))
                };
                let text = match *section {
                    "controller.harmonic" => {
                        let v = if l.name == "w" {
                            format!("[{written}]")
                        } else {
                            value.clone()
                        };
                        complete(l.name, format!("{} = {v}", l.name))
                    }
                    "controller.harmonic.harmonics" => complete(
                        "harmonics",
                        format!(
                            "harmonics = [{{ {} = {written}, side = \"input\" }}]",
                            l.name
                        ),
                    ),
                    "rotor.plant.runout" => {
                        let mut fields = [
                            ("order", "1".to_string()),
                            ("amplitude", "[0.0, 0.0, 0.0, 0.0]".to_string()),
                            ("phase", "[0.0, 0.0, 0.0, 0.0]".to_string()),
                        ];
                        for f in fields.iter_mut().filter(|(k, _)| *k == l.name) {
                            f.1 = value.clone();
                        }
                        let lines: Vec<String> =
                            fields.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                        format!("[[rotor.plant.runout]]\n{}\n", lines.join("\n"))
                    }
                    _ => format!("[{section}]\n{} = {value}\n", l.name),
                };
                let key = format!("{section}.{}", l.name);
                match RigConfig::from_toml(&text) {
                    Err(ConfigError::Value { key: k, rule, .. }) => {
                        assert_eq!(k, key, "{text}");
                        assert!(rule.contains(&l.range()), "{text}: {rule}");
                    }
                    other => panic!("{text}: {other:?}"),
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 300, "only {checked}");
    eprintln!("{checked} out-of-range values refused, each naming its key");
}

/// The examples of issue 18, class by class, as a user would meet them:
/// each is refused with its key, or runs and says what happened.
#[test]
fn the_reported_bad_inputs_behave_as_documented() {
    let refused = [
        ("[plant.current_loop]\nrate_hz = 1e300\n", "plant.current_loop.rate_hz"),
        ("[plant.current_loop]\nrate_hz = 1e9\n", "plant.current_loop.rate_hz"),
        ("[controller]\nhorizon = 100000\n", "controller.horizon"),
        ("[controller]\nhorizon = 9223372036854775807\n", "controller.horizon"),
        ("[controller]\nhorizon = 5000\n", "controller.horizon"),
        ("[rotor]\nrunup_duration = 1e6\n", "rotor.runup_duration"),
        ("[scenarios]\nfig5_external_force = 1e100\n", "scenarios.fig5_external_force"),
        ("[plant.params]\ncoil_inductance = 1e-20\n", "plant.params.coil_inductance"),
        ("[rotor.plant]\nunbalance_eccentricity = 1.0\n", "rotor.plant.unbalance_eccentricity"),
        // inside the range, outside a 40 um backup clearance
        (
            "[rotor.plant]\nunbalance_eccentricity = 0.00005\n[rotor.plant.backup]\nclearance = 0.00004\n",
            "rotor.plant",
        ),
        ("[plant.sensor]\nquantisation = 5e-324\n", "plant.sensor.quantisation"),
        ("[plant.params]\nmass = 1e308\n", "plant.params.mass"),
        ("[rotor.plant.actuator]\nturns = 1e200\n", "rotor.plant.actuator.turns"),
        ("[plant]\nsubsteps = 1000000000\n", "plant.substeps"),
        ("[plant.current_loop]\nkp = 5000.0\n", "plant.current_loop"),
        ("[rotor.plant.current_loop]\nkp = 5000.0\n", "rotor.plant.current_loop"),
        ("[rotor.plant]\nmax_substep_spin_angle = 1e-300\n", "rotor.plant.max_substep_spin_angle"),
        ("[rotor]\nspeed_rpm = 1e9\n", "rotor.speed_rpm"),
    ];
    for (text, key) in refused {
        match RigConfig::from_toml(text) {
            Err(ConfigError::Value { key: k, .. }) => assert_eq!(k, key, "{text}"),
            other => panic!("{text}: {other:?}"),
        }
    }
    let rig = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_amb-rig"))
            .args(args)
            .output()
            .unwrap()
    };
    // budgets: refused as usage (bad value) or before starting (error)
    for (args, code) in [
        (&["run", "fig3", "--time-budget", "0"][..], 2),
        (&["run", "fig3", "--time-budget", "nan"], 2),
        (&["run", "fig3", "--time-budget", "-1"], 2),
        (&["reproduce", "--time-budget", "inf"], 2),
        (&["run", "fig7", "--time-budget", "0.001"], 1),
    ] {
        let out = rig(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {err}");
        assert!(
            !err.contains("panicked") && err.contains("budget"),
            "{args:?}: {err}"
        );
    }
}

/// The flexible design's bypass band must run from low to high: a
/// reversed band is refused by its key after the ranges.
#[test]
fn a_reversed_bypass_band_is_refused_by_name() {
    let text = "[rotor.flexible_control]\nsynchronous_bypass_rpm = [16500.0, 13500.0]\n";
    match RigConfig::from_toml(text) {
        Err(ConfigError::Value { key, rule, .. }) => {
            assert_eq!(key, "rotor.flexible_control.synchronous_bypass_rpm");
            assert!(rule.contains("low < high"), "{rule}");
        }
        other => panic!("{other:?}"),
    }
}
