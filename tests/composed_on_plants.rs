//! End to end through the facade only: the controller built by the design
//! pipeline (`OfMpcSpec`, the paper's Tables 2-3) runs in the library's
//! closed loop on each plant of `amb-plants` and is offset-free, with a
//! disturbance estimate equal to the load computed by hand.

use amb::plants::one_dof::{LinearOneDof, OneDofAmb, OneDofConfig};
use amb::plants::rotor::{RotorAmb, RotorAmbConfig};
use amb::plants::Schedule;
use amb::prelude::*;
use nalgebra::DVector;

/// Mean of the true first output and the disturbance estimates over the
/// last `window` seconds of a run.
struct Tail<P> {
    window_start: f64,
    n: usize,
    offset: Vec<f64>,
    d_hat: Vec<f64>,
    touchdown: bool,
    /// Last time the plant reported a touchdown \[s\].
    last_contact: Option<f64>,
    /// End the run at the first touchdown.
    trip: bool,
    truth: fn(&P) -> Vec<f64>,
}

impl<P: Plant> Tail<P> {
    fn new(window_start: f64, outputs: usize, truth: fn(&P) -> Vec<f64>) -> Self {
        Self {
            window_start,
            n: 0,
            offset: vec![0.0; outputs],
            d_hat: vec![0.0; outputs],
            touchdown: false,
            last_contact: None,
            trip: true,
            truth,
        }
    }
    fn means(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.n.max(1) as f64;
        (
            self.offset.iter().map(|v| v / n).collect(),
            self.d_hat.iter().map(|v| v / n).collect(),
        )
    }
}

impl<P: Plant> closed_loop::Observer<P> for Tail<P> {
    fn reference(&mut self, _plant: &P, r: &mut DVector<f64>) -> Option<f64> {
        r.fill(0.0);
        None
    }
    fn period(&mut self, p: &closed_loop::Period<'_, P>) {
        if p.plant.time() >= self.window_start {
            self.n += 1;
            for (k, q) in (self.truth)(p.plant).iter().enumerate() {
                self.offset[k] += q;
                self.d_hat[k] += p.d_hat[k];
            }
        }
    }
    fn stepped(&mut self, plant: &P, status: PlantStatus) -> bool {
        self.touchdown |= status.touchdown;
        if status.touchdown {
            self.last_contact = Some(plant.time());
        }
        !(status.touchdown && self.trip)
    }
}

/// The sensor without noise (so that the tail means are exact).
fn quiet() -> amb::plants::one_dof::SensorParams {
    amb::plants::one_dof::SensorParams {
        noise_rms: 0.0,
        ..Default::default()
    }
}

fn one_dof_design() -> amb::mpc::OfMpcDesign {
    let p = OneDofParams::default();
    OfMpcSpec::default()
        .design(
            &p.linear_model().unwrap(),
            p.nominal_gap,
            Formulation::OffsetFree,
        )
        .unwrap()
}

/// Fig. 3's experiment: 0.25 A of disturbance current from 0.1 s on the
/// nonlinear plant (noise-free). The estimate converges to the nominal
/// force k_i i_d = 13.65 N/A x 0.25 A (Table 1) and the offset vanishes.
#[test]
fn pipeline_controller_is_offset_free_on_the_nonlinear_rig() {
    let cfg = OneDofConfig {
        disturbance_current: Schedule::step_at(0.1, 0.0, 0.25).unwrap(),
        sensor: quiet(),
        ..OneDofConfig::default()
    };
    let mut plant = OneDofAmb::new(cfg).unwrap();
    let mut ctl = one_dof_design().controller().unwrap();
    let mut tail = Tail::new(0.4, 1, |p: &OneDofAmb| vec![p.state().q]);
    closed_loop::run(&mut plant, &mut ctl, 200e-6, 3000, &mut tail);
    let (offset, d_hat) = tail.means();
    assert!(!tail.touchdown);
    assert!(offset[0].abs() < 0.1e-6, "offset {:e} m", offset[0]);
    let nominal = 13.65 * 0.25;
    assert!(
        (d_hat[0] - nominal).abs() < 0.03 * nominal,
        "d_hat {} N vs k_i i_d = {nominal} N",
        d_hat[0]
    );
}

/// The linear plant is the design model itself: a 5 N load is estimated
/// to 0.1 % and the offset is nulled.
#[test]
fn pipeline_controller_is_offset_free_on_the_linear_plant() {
    let cfg = OneDofConfig {
        external_force: Schedule::step_at(0.05, 0.0, 5.0).unwrap(),
        sensor: quiet(),
        ..OneDofConfig::default()
    };
    let mut plant = LinearOneDof::new(cfg).unwrap();
    let mut ctl = one_dof_design().controller().unwrap();
    let mut tail = Tail::new(0.3, 1, |p: &LinearOneDof| vec![p.position_velocity().0]);
    closed_loop::run(&mut plant, &mut ctl, 200e-6, 2000, &mut tail);
    let (offset, d_hat) = tail.means();
    assert!(offset[0].abs() < 1e-9, "offset {:e} m", offset[0]);
    assert!((d_hat[0] - 5.0).abs() < 5e-3, "d_hat {} N", d_hat[0]);
}

/// Both rotor architectures of `amb::rotor` lift the rotor released at the
/// centre (it may first drop onto the backup bearings while the
/// disturbance estimate builds up), hold it there and estimate the gravity
/// shares at the bearings by hand: the default
/// rotor (steel shaft 30 x 400 mm, disk 150 x 30 mm, bearings symmetric)
/// weighs m g with m = 7850 pi (0.015^2 0.4 + 0.075^2 0.03) kg.
#[test]
fn both_rotor_architectures_carry_the_rotor_weight() {
    let m = 7850.0 * std::f64::consts::PI * (0.015f64.powi(2) * 0.4 + 0.075f64.powi(2) * 0.03);
    let share = -m * 9.81 / 2.0;
    let plant_cfg = RotorAmbConfig {
        sensor: quiet(),
        ..RotorAmbConfig::default()
    };
    let spec = OfMpcSpec {
        u_max: 4.0,
        ..OfMpcSpec::default()
    };
    let truth = |p: &RotorAmb| p.state().displacement.to_vec();
    let mut per_axis = amb::rotor::decentralised(&plant_cfg, &spec).unwrap();
    let mut coupled = amb::rotor::centralised(
        &plant_cfg,
        &spec,
        &[0.0, 100.0],
        amb::rotor::CoupledModel::Rigid,
    )
    .unwrap();
    let lagged_spec = OfMpcSpec {
        q: vec![5e6, 10.0, 0.0],
        w: vec![4e-10, 4e-6, 1e-6, 1.0],
        ..spec.clone()
    };
    let mut lagged = amb::rotor::centralised(
        &plant_cfg,
        &lagged_spec,
        &[0.0, 100.0],
        amb::rotor::CoupledModel::WithCurrentLoops,
    )
    .unwrap();
    let controllers: [&mut dyn Control; 3] = [&mut per_axis, &mut coupled, &mut lagged];
    for ctl in controllers {
        let mut plant = RotorAmb::new(plant_cfg.clone()).unwrap();
        let mut tail = Tail::new(0.25, 4, truth);
        tail.trip = false;
        closed_loop::run(&mut plant, ctl, 200e-6, 2000, &mut tail);
        let (offset, d_hat) = tail.means();
        assert!(
            tail.last_contact.is_none_or(|t| t < 0.15),
            "{:?}",
            tail.last_contact
        );
        for (k, o) in offset.iter().enumerate() {
            assert!(o.abs() < 0.1e-6, "axis {k}: offset {o:e} m");
        }
        for (k, want) in [(0, 0.0), (1, 0.0), (2, share), (3, share)] {
            assert!(
                (d_hat[k] - want).abs() < 0.01 * share.abs(),
                "axis {k}: d_hat {} N vs {want} N",
                d_hat[k]
            );
        }
    }
}

/// A controller designed at 5 kHz, stepped at 1 kHz, is refused by the
/// checked runner with a typed error (the design predicts the wrong
/// plant); at its own period it runs.
#[test]
fn the_checked_runner_refuses_a_period_the_design_was_not_made_for() {
    let design = one_dof_design();
    let mut ctl = design.controller().unwrap();
    assert_eq!(ctl.sample_time(), Some(200e-6));
    let mut plant = OneDofAmb::new(OneDofConfig::default()).unwrap();
    let mut tail = Tail::new(0.0, 1, |p: &OneDofAmb| vec![p.state().q]);
    match closed_loop::try_run(&mut plant, &mut ctl, 1e-3, 10, &mut tail) {
        Err(CoreError::InvalidParameter { value, .. }) => assert_eq!(value, 1e-3),
        other => panic!("{other:?}"),
    }
    assert!(closed_loop::try_run(&mut plant, &mut ctl, 200e-6, 10, &mut tail).is_ok());
    // a bank of per-axis controllers says the same
    let bank = amb::mpc::PerAxis::new(vec![design.controller().unwrap()]).unwrap();
    assert_eq!(bank.sample_time(), Some(200e-6));
}
