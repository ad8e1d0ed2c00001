//! Timing statistics of a run from its [`PeriodRecord`]s: start-time
//! jitter, compute time and sensor-to-actuator latency as percentiles and
//! a histogram, and the deadline misses.

use crate::control_loop::PeriodRecord;

/// Percentiles of one quantity \[us\].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Percentiles {
    /// Median \[us\].
    pub p50: f64,
    /// 99th percentile \[us\].
    pub p99: f64,
    /// 99.9th percentile \[us\].
    pub p999: f64,
    /// Largest \[us\].
    pub max: f64,
    /// Mean \[us\].
    pub mean: f64,
}

impl Percentiles {
    /// Of `values` \[us\] (sorted here; type-7 interpolation); zeros when
    /// empty.
    pub fn of(values: &mut [f64]) -> Self {
        if values.is_empty() {
            return Self::default();
        }
        values.sort_by(f64::total_cmp);
        let q = |p: f64| {
            let h = (values.len() - 1) as f64 * p;
            let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
            let (a, b) = (values[lo], values[hi.min(values.len() - 1)]);
            a + (b - a) * (h - h.floor())
        };
        Self {
            p50: q(0.5),
            p99: q(0.99),
            p999: q(0.999),
            max: values[values.len() - 1],
            mean: values.iter().sum::<f64>() / values.len() as f64,
        }
    }
}

/// Upper edges of the jitter histogram's bins \[us\]; the last bin holds
/// everything above the last edge.
pub const JITTER_EDGES_US: [f64; 14] = [
    1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1e3, 2e3, 5e3, 1e4, 1e5,
];

/// The timing of a run.
#[derive(Debug, Clone, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct TimingStats {
    /// Periods recorded.
    pub periods: u64,
    /// Controller period \[s\].
    pub ts_s: f64,
    /// Wake-up time minus deadline \[us\].
    pub start_jitter_us: Percentiles,
    /// Counts per bin of [`JITTER_EDGES_US`] (one more than edges).
    pub jitter_histogram: Vec<u64>,
    /// Read to write \[us\]: the controller period's work.
    pub compute_us: Percentiles,
    /// Sample taken (plant side) to command written \[us\], fresh periods
    /// only (one clock on one host).
    pub latency_us: Percentiles,
    /// Periods written after the next deadline.
    pub deadline_misses: u64,
    /// Periods with a fresh sample.
    pub fresh: u64,
    /// Periods without one.
    pub stale: u64,
}

impl TimingStats {
    /// Of `records` at period `ts` \[s\].
    pub fn of(records: &[PeriodRecord], ts: f64) -> Self {
        let ts_ns = (ts * 1e9).round() as i64;
        let us = |ns: i64| ns as f64 * 1e-3;
        let mut jitter: Vec<f64> = records
            .iter()
            .map(|r| us(r.woke_ns - r.deadline_ns))
            .collect();
        let mut hist = vec![0u64; JITTER_EDGES_US.len() + 1];
        for &j in &jitter {
            let bin = JITTER_EDGES_US
                .iter()
                .position(|&e| j <= e)
                .unwrap_or(JITTER_EDGES_US.len());
            hist[bin] += 1;
        }
        let mut compute: Vec<f64> = records.iter().map(|r| us(r.done_ns - r.read_ns)).collect();
        let mut latency: Vec<f64> = records
            .iter()
            .filter(|r| r.fresh)
            .map(|r| us(r.done_ns - r.sample_ns))
            .collect();
        Self {
            periods: records.len() as u64,
            ts_s: ts,
            start_jitter_us: Percentiles::of(&mut jitter),
            jitter_histogram: hist,
            compute_us: Percentiles::of(&mut compute),
            latency_us: Percentiles::of(&mut latency),
            deadline_misses: records
                .iter()
                .filter(|r| r.done_ns > r.deadline_ns + ts_ns)
                .count() as u64,
            fresh: records.iter().filter(|r| r.fresh).count() as u64,
            stale: records.iter().filter(|r| !r.fresh).count() as u64,
        }
    }
}
