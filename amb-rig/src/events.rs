//! What happened during a run, as `tracing` events with the simulated time
//! (`amb-rig -v` shows them on standard error): episodes of rejected
//! measurements, fallback and held inputs, design switches of a scheduled
//! controller, and touchdowns and divergences (warnings, shown by default).
//! A burst of bad periods is one episode with its start, end and length,
//! not one line per period.

use amb_core::controller::PeriodStatus;

/// One kind of episode (named `what`): when it started and how many
/// periods it has lasted.
#[derive(Debug)]
struct Episode {
    what: &'static str,
    since: Option<(f64, usize)>,
}

impl Episode {
    const fn new(what: &'static str) -> Self {
        Self { what, since: None }
    }

    /// Advances by one period in which the condition is `on` at time `t`
    /// \[s\].
    fn step(&mut self, on: bool, t: f64, run: &str) {
        let what = self.what;
        match (&mut self.since, on) {
            (None, true) => {
                tracing::debug!("{run}: t = {t:.4} s: {what} begins");
                self.since = Some((t, 1));
            }
            (Some((_, n)), true) => *n += 1,
            (Some((t0, n)), false) => {
                tracing::debug!(
                    "{run}: t = {t:.4} s: {what} ends (from t = {t0:.4} s, {n} periods)"
                );
                self.since = None;
            }
            (None, false) => {}
        }
    }
}

/// The events of one run.
#[derive(Debug)]
pub(crate) struct EventLog {
    run: String,
    rejected: Episode,
    fallback: Episode,
    held: Episode,
    design: Option<usize>,
}

impl EventLog {
    /// A log for the run called `run`.
    pub(crate) fn new(run: &str) -> Self {
        Self {
            run: run.to_string(),
            rejected: Episode::new("measurement rejected"),
            fallback: Episode::new("fallback law (the QP gave no input)"),
            held: Episode::new("previous input held (no usable input)"),
            design: None,
        }
    }

    /// One controller period at time `t` \[s\].
    pub(crate) fn period(&mut self, t: f64, status: &PeriodStatus, schedule_index: usize) {
        let run = &self.run;
        self.rejected.step(status.measurement_rejected(), t, run);
        self.fallback.step(status.fallback_used, t, run);
        self.held.step(status.held_previous_input, t, run);
        if let Some(old) = self.design.filter(|&d| d != schedule_index) {
            tracing::debug!("{run}: t = {t:.4} s: design {old} -> {schedule_index} (schedule)");
        }
        self.design = Some(schedule_index);
    }

    /// A touchdown at time `t` \[s\].
    pub(crate) fn touchdown(&self, t: f64) {
        tracing::warn!(
            "{}: t = {t:.4} s: touchdown on the backup bearing",
            self.run
        );
    }

    /// A divergence at time `t` \[s\].
    pub(crate) fn diverged(&self, t: f64) {
        tracing::warn!(
            "{}: t = {t:.4} s: the plant state diverged (non-finite or beyond the air gap)",
            self.run
        );
    }

    /// The end of the run at time `t` \[s\]: open episodes are closed.
    pub(crate) fn finish(&mut self, t: f64) {
        let run = &self.run;
        for e in [&mut self.rejected, &mut self.fallback, &mut self.held] {
            e.step(false, t, run);
        }
    }
}
