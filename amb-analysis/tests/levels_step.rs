//! The reference-step figures of a level on a trace whose answer is known
//! by construction: from 0 to 100 um, the displacement rises linearly to
//! 112 um at 10 ms, falls linearly back to 101 um at 20 ms and stays there:
//! the overshoot is 12 %, the 2 % band (2 um) is entered at 19.09 ms and
//! never left; a level without a step has neither figure, and a step
//! never settled reports that.

use amb_analysis::levels::{evaluate, LevelSpec, ReferenceStep, Sample};

fn trace(q: impl Fn(f64) -> f64) -> Vec<Sample> {
    (0..=250)
        .map(|k| {
            let t = k as f64 * 1e-4;
            Sample {
                t,
                q: q(t),
                y: q(t),
                q_hat: q(t),
                v_hat: 0.0,
                d_hat: 0.0,
                u: 0.0,
                i1: 0.5,
                i2: 0.5,
                f_ext: 0.0,
                i_d: 0.0,
                i0: 0.5,
            }
        })
        .collect()
}

fn level(step: Option<ReferenceStep>) -> LevelSpec {
    LevelSpec {
        label: "step".into(),
        start: 0.0,
        end: 0.025,
        d_applied: None,
        rms_window: None,
        tone: None,
        step,
    }
}

#[test]
fn overshoot_and_two_percent_settling_of_a_known_trace() {
    let q = |t: f64| {
        if t <= 0.01 {
            112e-6 * t / 0.01
        } else if t <= 0.02 {
            112e-6 - 11e-6 * (t - 0.01) / 0.01
        } else {
            101e-6
        }
    };
    let step = ReferenceStep {
        from: 0.0,
        to: 100e-6,
    };
    let m = evaluate(&trace(q), &level(Some(step)), 100e-6);
    assert!(
        (m.overshoot.unwrap() - 0.12).abs() < 1e-12,
        "{:?}",
        m.overshoot
    );
    // 112 - 11 (t - 0.01) / 0.01 = 102 um at t = 19.0909 ms: the first
    // sample inside is at 19.1 ms
    let settled = m.step_settling_time_s.unwrap().unwrap();
    assert!((settled - 0.0191).abs() < 1e-9, "{settled}");
    // the same trace as a step down, mirrored
    let down = evaluate(
        &trace(|t| -q(t)),
        &level(Some(ReferenceStep {
            from: 0.0,
            to: -100e-6,
        })),
        -100e-6,
    );
    assert!((down.overshoot.unwrap() - 0.12).abs() < 1e-12);
    // no step, no figures; a trace that ends 6 um off (outside the 2 um
    // band): the step is there, its settling null
    let none = evaluate(&trace(q), &level(None), 100e-6);
    assert_eq!((none.overshoot, none.step_settling_time_s), (None, None));
    let never = evaluate(&trace(|t| q(t) + 5e-6), &level(Some(step)), 100e-6);
    assert_eq!(never.step_settling_time_s, Some(None));
}
