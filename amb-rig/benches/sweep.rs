//! Monte Carlo throughput: `sweep` of fig3 (two runs, 2.2 s of simulated
//! time, a design per draw) with k_i, mass, bias current and sensor noise
//! drawn, on one thread and on every core. The issue's figure, 1000 runs,
//! is 1000 times the per-run time on all cores.
//!
//! Run: `cargo bench -p amb-rig --bench sweep`

use std::time::Duration;

use amb_rig::budget::Budget;
use amb_rig::config::RigConfig;
use amb_rig::sweep::sweep;
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

const SECTION: &str = r#"
[sweep]
"plant.params.force_current_factor" = { distribution = "normal", percent = 5.0 }
"plant.params.mass" = { distribution = "uniform", percent = 10.0 }
"plant.params.bias_current" = { distribution = "uniform", percent = 10.0 }
"plant.sensor.noise_rms" = { distribution = "uniform", percent = 50.0 }
"#;

fn bench(c: &mut Criterion) {
    let cfg = RigConfig::from_toml(SECTION).unwrap();
    let entry = amb_rig::registry::find("fig3").unwrap();
    let runs = 40;
    let mut g = c.benchmark_group("sweep_fig3");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.throughput(Throughput::Elements(runs as u64));
    for (name, threads) in [("1_thread", 1), ("all_cores", 0)] {
        g.bench_function(name, |b| {
            b.iter(|| sweep(&cfg, entry, runs, 7, threads, &Budget::default()).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
