use amb::embedded::{PaperController, PaperDesign};
use amb::mpc::{DesignArtefact, Formulation, OfMpcSpec};
use amb_plants::one_dof::OneDofParams;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::collections::BTreeMap;

#[test]
#[ignore]
fn prof() {
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(300);
    let u_max: f64 = std::env::var("UMAX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1.0);
    let spec = OfMpcSpec {
        u_max,
        ..OfMpcSpec::default()
    };
    let p = OneDofParams::default();
    let d = spec
        .design(
            &p.linear_model().unwrap(),
            p.nominal_gap,
            Formulation::OffsetFree,
        )
        .unwrap();
    let a = DesignArtefact::new(&d, spec.ts, None, BTreeMap::new()).unwrap();
    let des = Box::new(PaperDesign::from_bytes(&a.to_bytes()).unwrap());
    let mut emb = PaperController::new(&des).unwrap();
    let mut rng = StdRng::seed_from_u64(7);
    let states: Vec<([f64; 2], f64, f64)> = (0..10_000)
        .map(|_| {
            (
                [rng.random_range(-6e-4..6e-4), rng.random_range(-0.1..0.1)],
                rng.random_range(-20.0..20.0),
                rng.random_range(-1.0..1.0),
            )
        })
        .collect();
    let mut acc = 0.0;
    let t = std::time::Instant::now();
    for _ in 0..reps {
        for (x, dd, up) in &states {
            emb.reset(x, &[*dd]);
            emb.set_last_input(&[*up]);
            let (u, _st) = emb.step(&[0.0], &[x[0]]);
            acc += u[0];
        }
    }
    eprintln!(
        "{acc} {:.1} ns/period",
        t.elapsed().as_nanos() as f64 / (reps * 10_000) as f64
    );
}
