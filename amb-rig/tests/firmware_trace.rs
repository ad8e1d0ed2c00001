//! The closed-loop trace `amb-firmware` replays on QEMU's Cortex-M boards
//! (`amb-firmware/data/trace.bin`): 10,000 periods of the paper's design on
//! the embedded run time in closed loop with the nonlinear rig (reference
//! steps of +-150 and +-250 um, a load staircase up to 20 N, the default
//! sensor noise), then one period from each corner of the operating
//! region (the estimate reset there). Each record holds the x86 run
//! time's input and active-set iteration count in `f64` and in `f32` (the
//! same design read into single precision, fed the same numbers rounded
//! to `f32`), which the firmware must reproduce in its precision. This test checks that the committed file is today's
//! (`AMB_WRITE_DOCS=1` rewrites it) and that its inputs, replayed on a
//! fresh x86 controller, give back the closed loop's inputs.
//!
//! Layout (little-endian): `"AMBT"`, `u32` version 2, `u32` periods `P`,
//! `u32` corners `C`, `u32` certified points `K`; `P` records of six `f64`
//! (`r` \[m\], `y` \[m\], `u` \[A\] and iterations in `f64`, `u` \[A\] and
//! iterations in `f32`); `C` records of nine `f64` (`q`, `v`, `d` of the
//! reset estimate \[m, m/s, N\], `r`, `y`, then as a period's); `K`
//! records of 39 `f64` (the box QP's `z_u`, `lb`, `ub` \[A\] at the
//! certificate's worst parameter, then inside each of its pieces; the
//! certificate's bound, and the x86
//! `BoxQp`'s iterations in `f64` and in `f32`). Each corner resets one
//! controller (the estimate, and a last input of zero) and runs one
//! period; each certified point is one bare `BoxQp` solve.

use amb::deploy::EmbeddedPaperControl;
use amb::embedded::{
    Controller, PaperController, PaperControllerF32 as Controller32, PaperDesign,
    PaperDesignF32 as Design32,
};
use amb_plants::schedule::Schedule;
use amb_rig::config::RigConfig;
use amb_rig::controller::ControllerKind;
use amb_rig::runner::{run_scheduled, Drive};

const PERIODS: usize = 10_000;
const PATH: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../amb-firmware/data/trace.bin"
);

struct Trace {
    periods: Vec<[f64; 6]>,
    corners: Vec<[f64; 9]>,
    certified: Vec<[f64; 39]>,
}

impl Trace {
    fn to_bytes(&self) -> Vec<u8> {
        let mut b = b"AMBT".to_vec();
        for n in [
            2,
            self.periods.len() as u32,
            self.corners.len() as u32,
            self.certified.len() as u32,
        ] {
            b.extend_from_slice(&n.to_le_bytes());
        }
        let (p, c) = (self.periods.iter(), self.corners.iter());
        for x in p
            .flatten()
            .chain(c.flatten())
            .chain(self.certified.iter().flatten())
        {
            b.extend_from_slice(&x.to_le_bytes());
        }
        b
    }
}

/// The operating region's corners: displacement within 90 % of the
/// clearance, velocity within 0.1 m/s, load within 30 N, reference within
/// half the clearance (and the centre of each).
fn corners(clearance: f64) -> Vec<[f64; 4]> {
    let mut out = Vec::new();
    for q in [-0.9, 0.0, 0.9] {
        for v in [-0.1, 0.0, 0.1] {
            for d in [-30.0, 0.0, 30.0] {
                for r in [-0.5, 0.0, 0.5] {
                    out.push([q * clearance, v, d, r * clearance]);
                }
            }
        }
    }
    out
}

fn make() -> Trace {
    let cfg = RigConfig::default();
    let artefact = amb_rig::export::artefact(&cfg, ControllerKind::OfMpc).unwrap();
    let bytes = artefact.to_bytes();
    let ts = cfg.controller.ts;
    let duration = PERIODS as f64 * ts;
    let reference = Schedule::steps(
        0.0,
        vec![
            (0.05, 150e-6),
            (0.35, 0.0),
            (0.65, -150e-6),
            (0.95, 0.0),
            (1.25, 250e-6),
            (1.55, 0.0),
            (1.85, -250e-6),
        ],
    )
    .unwrap();
    let mut plant = cfg.one_dof_config();
    plant.external_force =
        Schedule::steps(0.0, vec![(0.2, 5.0), (0.5, 10.0), (0.8, 20.0), (1.4, 0.0)]).unwrap();
    let mut ctl = EmbeddedPaperControl::from_bytes(&bytes).unwrap();
    let run = run_scheduled(
        "firmware-trace",
        &mut ctl,
        plant,
        ts,
        duration,
        &Drive {
            reference: &reference,
            schedule_on_bias: false,
            starts_landed: false,
        },
    )
    .unwrap();
    assert_eq!(run.samples.len(), PERIODS);
    assert!(run.touchdown_at.is_none() && run.diverged_at.is_none());

    // the same inputs on a fresh x86 run time: its input in every period
    // is the closed loop's, and its iteration count is recorded; beside it
    // the f32 run time on the same design and inputs
    let design = PaperDesign::from_bytes(&bytes).unwrap();
    let design32 = Design32::from_bytes(&bytes).unwrap();
    let mut c: PaperController<'_> = Controller::new(&design).unwrap();
    let mut c32: Controller32<'_> = Controller::new(&design32).unwrap();
    let mut periods = Vec::with_capacity(PERIODS);
    for s in &run.samples {
        let r = reference.at(s.t);
        let (u, st) = c.step(&[r], &[s.y]);
        assert_eq!(u[0], s.u, "t = {} s", s.t);
        let (u32_, st32) = c32.step(&[r as f32], &[s.y as f32]);
        periods.push([
            r,
            s.y,
            u[0],
            f64::from(st.solve.iterations),
            f64::from(u32_[0]),
            f64::from(st32.solve.iterations),
        ]);
    }
    let mut c: PaperController<'_> = Controller::new(&design).unwrap();
    let mut c32: Controller32<'_> = Controller::new(&design32).unwrap();
    let corners = corners(cfg.plant.clearance)
        .into_iter()
        .map(|[q, v, d, r]| {
            assert!(c.reset(&[q, v], &[d]) && c.set_last_input(&[0.0]));
            let (u, st) = c.step(&[r], &[q]);
            let (q32, r32) = (q as f32, r as f32);
            assert!(c32.reset(&[q32, v as f32], &[d as f32]) && c32.set_last_input(&[0.0]));
            let (u32_, st32) = c32.step(&[r32], &[q32]);
            [
                q,
                v,
                d,
                r,
                q,
                u[0],
                f64::from(st.solve.iterations),
                f64::from(u32_[0]),
                f64::from(st32.solve.iterations),
            ]
        })
        .collect();
    // the certificate's pieces (amb-rig certify on the default region):
    // the worst parameter, then a parameter deep inside every piece (one
    // path of working sets each: the firmware measures every path once)
    let cert = amb_rig::certify::run(&cfg, &amb_rig::certify::default_region(&cfg), 600.0).unwrap();
    let mut points: Vec<nalgebra::DVector<f64>> = cert
        .pieces
        .iter()
        .map(|p| cert.region.unscale(&p.witness))
        .collect();
    points.insert(
        0,
        nalgebra::DVector::from_column_slice(&cert.worst_parameter),
    );
    let mut qp = amb::embedded::BoxQp::<12>::new();
    let mut qp32 = amb::embedded::BoxQp::<12, f32>::new();
    // prepared as the controller prepares its QP
    assert!(qp.prepare(&design.h, &design.h_inv) && qp32.prepare(&design32.h, &design32.h_inv));
    let certified = points
        .iter()
        .map(|theta| {
            let (zu, lb, ub) = cert.qp_at(theta);
            let a = |v: &nalgebra::DVector<f64>| -> [f64; 12] { std::array::from_fn(|i| v[i]) };
            let (zu, lb, ub) = (a(&zu), a(&lb), a(&ub));
            let mut z = [0.0; 12];
            let it = qp
                .solve(
                    &design.h,
                    &design.h_inv,
                    &zu,
                    &lb,
                    &ub,
                    design.max_iterations,
                    &mut z,
                )
                .iterations;
            let r = |v: [f64; 12]| v.map(|x| x as f32);
            let mut z32 = [0.0f32; 12];
            let it32 = qp32
                .solve(
                    &design32.h,
                    &design32.h_inv,
                    &r(zu),
                    &r(lb),
                    &r(ub),
                    design32.max_iterations,
                    &mut z32,
                )
                .iterations;
            let mut rec = [0.0; 39];
            rec[..12].copy_from_slice(&zu);
            rec[12..24].copy_from_slice(&lb);
            rec[24..36].copy_from_slice(&ub);
            rec[36] = f64::from(cert.max_iterations);
            rec[37] = f64::from(it);
            rec[38] = f64::from(it32);
            rec
        })
        .collect();
    Trace {
        periods,
        corners,
        certified,
    }
}

#[test]
fn the_committed_trace_is_todays_and_replays_the_closed_loop() {
    let t = make();
    // the trace exercises the constraints: periods where the QP iterates
    let constrained = t.periods.iter().filter(|p| p[3] > 0.0).count();
    let worst = t.corners.iter().map(|c| c[6]).fold(0.0, f64::max);
    let du = t
        .periods
        .iter()
        .map(|p| (p[4] - p[2]).abs())
        .chain(t.corners.iter().map(|c| (c[7] - c[5]).abs()))
        .fold(0.0, f64::max);
    eprintln!(
        "{} periods ({constrained} with an active bound), {} corners (at most {worst} iterations); largest |u_f32 - u_f64| = {du:e} A",
        t.periods.len(),
        t.corners.len()
    );
    assert!(worst >= 2.0, "the corners should saturate the horizon");
    // every certified point within the bound on x86, in f64 and f32, and
    // the worst parameter at it
    assert!(t.certified.len() > 1);
    for c in &t.certified {
        assert!(c[37] <= c[36] && c[38] <= c[36], "{:?}", &c[36..]);
    }
    assert_eq!(t.certified[0][37], t.certified[0][36]);
    // the target for single precision
    assert!(du <= 1e-4, "{du}");
    let bytes = t.to_bytes();
    if std::env::var_os("AMB_WRITE_DOCS").is_some() {
        std::fs::write(PATH, &bytes).unwrap();
    }
    let committed = std::fs::read(PATH).unwrap();
    assert!(
        committed == bytes,
        "amb-firmware/data/trace.bin is not today's: rerun with AMB_WRITE_DOCS=1"
    );
}
