//! Percentiles of the runs' figures of merit.

use crate::record::{Outcome, RunRecord};
use crate::Metrics;

/// Percentiles of one figure of merit over the runs that have it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Summary {
    /// The figure's name, e.g. `i_d = 0.25 A (noisy): settling_time_s`.
    pub name: String,
    /// Runs with a finite value.
    pub n: usize,
    /// Runs that ran without one (`None` or non-finite: e.g. never settled).
    pub missing: usize,
    /// Smallest value.
    pub min: f64,
    /// 5th percentile (linear interpolation between order statistics).
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
    /// Mean.
    pub mean: f64,
}

/// Percentile `p` in `[0, 1]` of sorted, non-empty `v` (linear between
/// order statistics, "type 7" of Hyndman and Fan).
pub fn percentile(v: &[f64], p: f64) -> f64 {
    if v.len() == 1 {
        return v[0];
    }
    let h = p * (v.len() - 1) as f64;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + frac * (v[hi] - v[lo])
}

/// The summary of every figure that some run has, in the order the figures
/// first appear over the records.
pub fn summarise<M: Metrics>(records: &[RunRecord<M>]) -> Vec<Summary> {
    let figures: Vec<Vec<(String, Option<f64>)>> = records
        .iter()
        .map(|r| r.metrics.as_ref().map(Metrics::figures).unwrap_or_default())
        .collect();
    let mut names: Vec<&String> = Vec::new();
    for f in &figures {
        for (k, _) in f {
            if !names.contains(&k) {
                names.push(k);
            }
        }
    }
    let ran = records
        .iter()
        .filter(|r| r.outcome != Outcome::Invalid)
        .count();
    names
        .into_iter()
        .filter_map(|name| {
            let mut v: Vec<f64> = figures
                .iter()
                .filter_map(|f| f.iter().find(|(k, _)| k == name).and_then(|(_, v)| *v))
                .filter(|x| x.is_finite())
                .collect();
            if v.is_empty() {
                return None;
            }
            v.sort_by(f64::total_cmp);
            Some(Summary {
                name: name.clone(),
                n: v.len(),
                missing: ran - v.len(),
                min: v[0],
                p5: percentile(&v, 0.05),
                p50: percentile(&v, 0.5),
                p95: percentile(&v, 0.95),
                max: v[v.len() - 1],
                mean: v.iter().sum::<f64>() / v.len() as f64,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_interpolate_between_order_statistics() {
        let v: Vec<f64> = (1..=11).map(f64::from).collect();
        assert_eq!(percentile(&v, 0.5), 6.0);
        assert_eq!(percentile(&v, 0.05), 1.5);
        assert_eq!(percentile(&v, 0.95), 10.5);
        assert_eq!(percentile(&[4.0], 0.95), 4.0);
    }
}
