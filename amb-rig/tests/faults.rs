//! Run-time faults on the 1-DOF rig: the loop survives what physics allows,
//! reports touchdown where it does not, and no NaN ever reaches u or the state.

use amb_rig::config::RigConfig;
use amb_rig::faults::run_all;

#[test]
fn faults_are_survived_where_physics_allows_and_reported_where_not() {
    let results = run_all(&RigConfig::default()).unwrap();
    assert!(results.len() >= 9);
    for r in &results {
        assert!(
            r.finite_throughout,
            "{}: a non-finite value reached u or the state",
            r.name
        );
        if r.survivable {
            assert_eq!(r.outcome, "recovered", "{}", r.name);
            assert!(
                r.time_to_recover_s.is_some_and(|t| t < 0.2),
                "{}: {:?}",
                r.name,
                r.time_to_recover_s
            );
        } else {
            assert_eq!(r.outcome, "touchdown", "{}", r.name);
            assert!(r.touchdown_at_s.is_some());
        }
    }
    let dropout = results
        .iter()
        .find(|r| r.name.starts_with("sensor dropout (20 ms)"))
        .unwrap();
    assert!(
        dropout.peak_displacement_m < 0.1e-3,
        "peak {} m during the dropout",
        dropout.peak_displacement_m
    );
}
