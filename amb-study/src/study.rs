//! The engine: draws, runs, records, the report.

use rand::{Rng, SeedableRng};
use rand_distr::{Distribution as _, StandardNormal};

use crate::distribution::{Parameter, Shape};
use crate::error::StudyError;
use crate::record::{Outcome, RunRecord};
use crate::summary::{summarise, Summary};

/// What a study's experiment returns: its figures of merit by name (`None`
/// where the run has none, e.g. it never settled) and how it ended.
pub trait Metrics: Send {
    /// The figures of merit, each with a unique name.
    fn figures(&self) -> Vec<(String, Option<f64>)>;

    /// How the run ended (default: [`Outcome::Ok`]).
    fn outcome(&self) -> Outcome {
        Outcome::Ok
    }
}

/// One run's draw: what an experiment gets.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Run index (0-based).
    pub index: usize,
    /// The drawn values, in the order of [`Study::parameters`].
    pub values: Vec<f64>,
    /// A seed for the run's own randomness (sensor noise), 53 bits so that
    /// it is exact as an `f64` and as a TOML integer.
    pub noise_seed: u64,
}

/// An experiment: one run on a draw. A closure
/// `Fn(&Draw) -> Result<M, E>` is one.
pub trait Experiment: Sync {
    /// Its metrics.
    type Metrics: Metrics;
    /// Why a run could not be made (the run is recorded as invalid with
    /// this error's text).
    type Error: std::fmt::Display;

    /// Runs once on `draw`.
    fn run(&self, draw: &Draw) -> Result<Self::Metrics, Self::Error>;
}

impl<F, M, E> Experiment for F
where
    F: Fn(&Draw) -> Result<M, E> + Sync,
    M: Metrics,
    E: std::fmt::Display,
{
    type Metrics = M;
    type Error = E;

    fn run(&self, draw: &Draw) -> Result<M, E> {
        self(draw)
    }
}

/// A study's result: its draws, the counts of outcomes, the percentiles of
/// every figure and every run's record.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyReport<M> {
    /// Runs.
    pub runs: usize,
    /// The seed of the draws.
    pub seed: u64,
    /// The drawn parameters.
    pub parameters: Vec<Parameter>,
    /// Runs that touched down.
    pub touchdowns: usize,
    /// Runs that diverged.
    pub divergences: usize,
    /// Runs that could not run.
    pub invalid: usize,
    /// Percentiles of every figure of merit.
    pub metrics: Vec<Summary>,
    /// Every run, in index order.
    pub records: Vec<RunRecord<M>>,
}

/// The most threads a study runs on: this factor times the available
/// parallelism (more only queue behind each other and cost memory).
pub const THREADS_PER_CORE: usize = 4;

/// A Monte Carlo study: `runs` runs, run `i` on values drawn for each
/// parameter from a generator seeded by `(seed, i)` alone, so a run is the
/// same whichever thread, task or machine runs it and a study gives the
/// same report for a seed whatever the number of threads.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    parameters: Vec<Parameter>,
    runs: usize,
    seed: u64,
}

/// The generator of run `index` of a study with `seed` (SplitMix64 of the
/// pair, so neighbouring seeds and runs give unrelated streams).
fn run_seed(seed: u64, index: u64) -> u64 {
    let mut z = seed
        ^ index
            .wrapping_mul(0x9E37_79B9_7F4A_7C15)
            .wrapping_add(0x6A09_E667_F3BC_C909);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl Study {
    /// A study of `runs` runs over `parameters` with `seed`; each spread is
    /// checked ([`crate::Spread::validate`]).
    pub fn new(parameters: Vec<Parameter>, runs: usize, seed: u64) -> Result<Self, StudyError> {
        if runs == 0 {
            return Err(StudyError::NoRuns);
        }
        for p in &parameters {
            p.spread.validate(&p.key)?;
        }
        Ok(Self {
            parameters,
            runs,
            seed,
        })
    }

    /// The parameters, in draw order.
    pub fn parameters(&self) -> &[Parameter] {
        &self.parameters
    }

    /// Runs of the study.
    pub fn runs(&self) -> usize {
        self.runs
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The draw of run `index`: each parameter's nominal value plus its
    /// width times a standard normal or a uniform draw in `[-1, 1]`, then
    /// the run's noise seed.
    pub fn draw(&self, index: usize) -> Draw {
        let mut rng = rand::rngs::StdRng::seed_from_u64(run_seed(self.seed, index as u64));
        let values = self
            .parameters
            .iter()
            .map(|p| {
                let unit: f64 = match p.spread.distribution {
                    Shape::Normal => StandardNormal.sample(&mut rng),
                    Shape::Uniform => rng.random_range(-1.0..=1.0),
                };
                p.nominal + p.spread.width(p.nominal) * unit
            })
            .collect();
        let noise_seed: u64 = rng.random::<u64>() >> 11;
        Draw {
            index,
            values,
            noise_seed,
        }
    }

    /// Runs `index` of the study.
    pub fn run_one<E: Experiment>(&self, experiment: &E, index: usize) -> RunRecord<E::Metrics> {
        let draw = self.draw(index);
        match experiment.run(&draw) {
            Ok(m) => RunRecord {
                index,
                values: draw.values,
                outcome: m.outcome(),
                error: None,
                metrics: Some(m),
            },
            Err(e) => RunRecord {
                index,
                values: draw.values,
                outcome: Outcome::Invalid,
                error: Some(e.to_string()),
                metrics: None,
            },
        }
    }

    /// Runs `indices` one after the other on this thread: what one task of a
    /// distributed study returns.
    pub fn run_indices<E: Experiment>(
        &self,
        experiment: &E,
        indices: &[usize],
    ) -> Vec<RunRecord<E::Metrics>> {
        indices
            .iter()
            .map(|&i| self.run_one(experiment, i))
            .collect()
    }

    /// Checks a thread count: 0 (one per core) up to [`THREADS_PER_CORE`]
    /// times the available parallelism; returns the threads to use.
    pub fn threads(requested: usize) -> Result<usize, StudyError> {
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        let max = THREADS_PER_CORE * cores;
        match requested {
            0 => Ok(cores),
            n if n > max => Err(StudyError::Threads {
                requested: n,
                max,
                cores,
            }),
            n => Ok(n),
        }
    }

    /// Every run on `threads` threads (0: one per core; more than one
    /// needs the `rayon` feature, without it the runs go one after the
    /// other), then the report.
    pub fn run<E: Experiment>(
        &self,
        experiment: &E,
        threads: usize,
    ) -> Result<StudyReport<E::Metrics>, StudyError> {
        let threads = Self::threads(threads)?;
        let records = self.run_all(experiment, threads)?;
        self.report(records)
    }

    #[cfg(feature = "rayon")]
    fn run_all<E: Experiment>(
        &self,
        experiment: &E,
        threads: usize,
    ) -> Result<Vec<RunRecord<E::Metrics>>, StudyError> {
        use rayon::prelude::*;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| StudyError::Pool {
                threads,
                message: e.to_string(),
            })?;
        Ok(pool.install(|| {
            (0..self.runs)
                .into_par_iter()
                .map(|i| self.run_one(experiment, i))
                .collect()
        }))
    }

    #[cfg(not(feature = "rayon"))]
    fn run_all<E: Experiment>(
        &self,
        experiment: &E,
        _threads: usize,
    ) -> Result<Vec<RunRecord<E::Metrics>>, StudyError> {
        Ok((0..self.runs)
            .map(|i| self.run_one(experiment, i))
            .collect())
    }

    /// The report from the records of every run (in any order: they are
    /// sorted by index; each index must appear once).
    pub fn report<M: Metrics>(
        &self,
        mut records: Vec<RunRecord<M>>,
    ) -> Result<StudyReport<M>, StudyError> {
        records.sort_by_key(|r| r.index);
        let runs = self.runs;
        let complete =
            records.len() == runs && records.iter().enumerate().all(|(k, r)| r.index == k);
        if !complete {
            return Err(StudyError::Records {
                runs,
                got: records.len(),
            });
        }
        let count = |o: Outcome| records.iter().filter(|r| r.outcome == o).count();
        Ok(StudyReport {
            runs,
            seed: self.seed,
            parameters: self.parameters.clone(),
            touchdowns: count(Outcome::Touchdown),
            divergences: count(Outcome::Diverged),
            invalid: count(Outcome::Invalid),
            metrics: summarise(&records),
            records,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Spread;

    #[test]
    fn run_seeds_differ_and_repeat() {
        assert_eq!(run_seed(7, 3), run_seed(7, 3));
        assert_ne!(run_seed(7, 3), run_seed(7, 4));
        assert_ne!(run_seed(7, 3), run_seed(8, 3));
    }

    fn study(runs: usize) -> Study {
        Study::new(
            vec![
                Parameter {
                    key: "k".into(),
                    nominal: 10.0,
                    spread: Spread::normal_percent(5.0),
                },
                Parameter {
                    key: "m".into(),
                    nominal: 2.0,
                    spread: Spread::uniform_percent(10.0),
                },
            ],
            runs,
            11,
        )
        .unwrap()
    }

    #[test]
    fn draws_follow_their_distributions() {
        let s = study(2000);
        let draws: Vec<Draw> = (0..2000).map(|i| s.draw(i)).collect();
        assert!(draws
            .iter()
            .all(|d| (d.values[1] / 2.0 - 1.0).abs() <= 0.1 + 1e-12));
        let k: Vec<f64> = draws.iter().map(|d| d.values[0]).collect();
        let mean = k.iter().sum::<f64>() / k.len() as f64;
        let sd = (k.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / k.len() as f64).sqrt();
        // the sample sigma of 2000 normal draws is within 5 % of the true
        // one (its standard error is 1.6 %)
        assert!((sd / 0.5 - 1.0).abs() < 0.05, "{sd}");
        assert!((mean / 10.0 - 1.0).abs() < 0.005, "{mean}");
        assert!(draws.iter().all(|d| d.noise_seed < 1 << 53));
    }

    struct Square(f64);
    impl Metrics for Square {
        fn figures(&self) -> Vec<(String, Option<f64>)> {
            vec![("square".into(), Some(self.0))]
        }
    }

    #[test]
    fn records_count_invalid_runs_and_summaries_skip_them() {
        let s = study(50);
        let exp = |d: &Draw| -> Result<Square, String> {
            if d.index % 10 == 3 {
                Err(format!("run {} refused", d.index))
            } else {
                Ok(Square(d.values[0] * d.values[0]))
            }
        };
        let r = s.run(&exp, 1).unwrap();
        assert_eq!(r.invalid, 5);
        assert_eq!(r.records[3].error.as_deref(), Some("run 3 refused"));
        assert_eq!(r.metrics[0].n, 45);
        assert_eq!(r.metrics[0].missing, 0);
        let mut v: Vec<f64> = r
            .records
            .iter()
            .filter_map(|x| x.metrics.as_ref().map(|m| m.0))
            .collect();
        v.sort_by(f64::total_cmp);
        assert_eq!(r.metrics[0].p50, v[22]);
        // a report needs every run once
        let mut records = r.records;
        records.remove(0);
        assert!(s.report(records).is_err());
    }

    #[test]
    fn thread_counts_are_bounded() {
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        assert_eq!(Study::threads(0).unwrap(), cores);
        assert!(Study::threads(THREADS_PER_CORE * cores).is_ok());
        let e = Study::threads(THREADS_PER_CORE * cores + 1).unwrap_err();
        assert!(e.to_string().contains("at most"), "{e}");
    }
}
