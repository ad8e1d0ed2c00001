//! Figures of merit of a 1-DOF run, per level (a stretch of constant
//! disturbance): settling time into the 5 um band (the paper's "null
//! offset" time of Fig. 3), the steady offset and the mean disturbance
//! estimate over the level's last 0.2 s (Figs 5, 7), the noise RMS of the
//! measurement and of the estimate (Section 4.2), the largest command;
//! for a level that starts with a reference step, its overshoot and its
//! settling into 2 % of the step.

/// One controller period of a 1-DOF trace (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct Sample {
    /// Time \[s\].
    pub t: f64,
    /// True displacement \[m\].
    pub q: f64,
    /// Measured displacement \[m\].
    pub y: f64,
    /// Estimated displacement \[m\].
    pub q_hat: f64,
    /// Estimated velocity \[m/s\].
    pub v_hat: f64,
    /// Estimated disturbance force \[N\].
    pub d_hat: f64,
    /// Control current command \[A\].
    pub u: f64,
    /// Current of the `+q` coil \[A\].
    pub i1: f64,
    /// Current of the `-q` coil \[A\].
    pub i2: f64,
    /// External force applied \[N\].
    pub f_ext: f64,
    /// Disturbance current applied \[A\].
    pub i_d: f64,
    /// Plant bias current \[A\].
    pub i0: f64,
}

/// A level to evaluate: `[start, end)` \[s\] of one disturbance value.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelSpec {
    /// Label, e.g. `"i_d = 0.25 A"`.
    pub label: String,
    /// Start \[s\] (the event).
    pub start: f64,
    /// End \[s\].
    pub end: f64,
    /// The disturbance force the estimate should equal \[N\], if any.
    pub d_applied: Option<f64>,
    /// Window for the noise RMS figures \[s\], if any.
    pub rms_window: Option<(f64, f64)>,
    /// A periodic disturbance whose amplitude in the displacement and the
    /// command to measure, if any.
    pub tone: Option<ToneSpec>,
    /// The reference step the level starts with, if any (its overshoot
    /// and 2 % settling are measured).
    pub step: Option<ReferenceStep>,
}

/// A step of the reference from `from` to `to` \[m\] at a level's start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceStep {
    /// The reference before the step \[m\].
    pub from: f64,
    /// The reference after it \[m\] (the level's reference).
    pub to: f64,
}

/// The settling band of a reference step: 2 % of its size.
pub const STEP_SETTLING_FRACTION: f64 = 0.02;

/// A tone to measure: its frequency and the window of the fit (long
/// windows average the sensor noise at that frequency away, as `1 /
/// sqrt(window)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToneSpec {
    /// Frequency \[Hz\].
    pub f_hz: f64,
    /// Window of the fit `[start, end)` \[s\].
    pub window: (f64, f64),
}

/// The metrics of one level (the JSON keys of `amb-rig run --json`).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct LevelMetrics {
    /// The level's label.
    pub label: String,
    /// Time from the event until the true displacement stays within 5 um of
    /// the reference \[s\]; `null` if it never does within the level.
    pub settling_time_s: Option<f64>,
    /// Mean of `q - r` over the last 0.2 s of the level \[m\].
    pub steady_offset_m: Option<f64>,
    /// Largest `|q - r|` within the level \[m\].
    pub peak_displacement_m: Option<f64>,
    /// Mean `d_hat` over the last 0.2 s \[N\].
    pub d_hat_n: Option<f64>,
    /// The disturbance applied \[N\].
    pub d_applied_n: Option<f64>,
    /// `d_hat_n / d_applied_n`.
    pub estimation_ratio: Option<f64>,
    /// Standard deviation of the measured `y` over the RMS window \[m\].
    pub rms_measured_m: Option<f64>,
    /// Standard deviation of `q_hat` over the RMS window \[m\].
    pub rms_estimated_m: Option<f64>,
    /// Largest `|u|` within the level \[A\].
    pub max_abs_u_a: Option<f64>,
    /// Mean of the coil-current split `i_c = u + i_d` over the last 0.2 s
    /// \[A\]; one electromagnet is off when `|i_c| > i0`.
    pub steady_control_current_a: Option<f64>,
    /// Amplitude of the [`LevelSpec::tone`] component of the true
    /// displacement over its window \[m\] (least squares, [`crate::tone`]).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub tone_displacement_m: Option<f64>,
    /// Amplitude of that component in the control current \[A\].
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub tone_current_a: Option<f64>,
    /// Overshoot of the level's reference step, `max (q - to) sign(to -
    /// from) / |to - from|` over the level, at least 0 \[-\] (0.1: 10 %).
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub overshoot: Option<f64>,
    /// For a level with a reference step (`Some`): the time from the step
    /// until `q` stays within 2 % of the step of `to` \[s\], `None` (JSON
    /// `null`) if it never does within the level (or the level was cut
    /// short). `None` (absent in JSON) for a level without a step.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub step_settling_time_s: Option<Option<f64>>,
    /// Why the level has no figures: its run diverged or touched down
    /// before the level ended (e.g. `"diverged at t = 0.0002 s"`); every
    /// figure is then `None`. Absent from JSON for a level that ran.
    #[cfg_attr(feature = "serde", serde(skip_serializing_if = "Option::is_none"))]
    pub ended: Option<String>,
}

impl LevelMetrics {
    /// The level's figures withdrawn: only the label, the disturbance
    /// applied and `reason` (see [`LevelMetrics::ended`]).
    pub fn withdrawn(&self, reason: String) -> Self {
        Self {
            label: self.label.clone(),
            settling_time_s: None,
            steady_offset_m: None,
            peak_displacement_m: None,
            d_hat_n: None,
            d_applied_n: self.d_applied_n,
            estimation_ratio: None,
            rms_measured_m: None,
            rms_estimated_m: None,
            max_abs_u_a: None,
            steady_control_current_a: None,
            tone_displacement_m: None,
            tone_current_a: None,
            overshoot: None,
            step_settling_time_s: self.step_settling_time_s.map(|_| None),
            ended: Some(reason),
        }
    }
}

/// Settling band \[m\].
pub const SETTLING_BAND: f64 = 5e-6;
/// Length of the steady window at the end of a level \[s\].
pub const STEADY_WINDOW: f64 = 0.2;

fn mean(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x;
        n += 1;
    }
    (n > 0).then(|| s / n as f64)
}

fn std_dev(v: &[f64]) -> Option<f64> {
    let m = mean(v.iter().copied())?;
    mean(v.iter().map(|x| (x - m) * (x - m))).map(f64::sqrt)
}

fn tone(samples: &[Sample], spec: Option<ToneSpec>, value: impl Fn(&Sample) -> f64) -> Option<f64> {
    let spec = spec?;
    let (a, b) = spec.window;
    let w: Vec<&Sample> = samples.iter().filter(|s| s.t >= a && s.t < b).collect();
    let t: Vec<f64> = w.iter().map(|s| s.t).collect();
    let x: Vec<f64> = w.iter().map(|s| value(s)).collect();
    crate::tone::amplitude(&t, &x, spec.f_hz)
}

/// Evaluates `level` on `samples` with reference `r` \[m\]. Levels cut short
/// by a touchdown give what their samples allow.
pub fn evaluate(samples: &[Sample], level: &LevelSpec, r: f64) -> LevelMetrics {
    let inside: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.t >= level.start - 1e-12 && s.t < level.end - 1e-12)
        .collect();
    let steady_from = level.end - STEADY_WINDOW;
    let steady: Vec<&Sample> = inside
        .iter()
        .copied()
        .filter(|s| s.t >= steady_from)
        .collect();
    let dt = if samples.len() >= 2 {
        samples[1].t - samples[0].t
    } else {
        0.0
    };
    // a level cut short (touchdown) has no settling time
    let complete = inside
        .last()
        .is_some_and(|s| s.t >= level.end - 1.5 * dt - 1e-12);
    let settled_within = |band: f64| {
        if !complete {
            return None;
        }
        match inside.iter().rposition(|s| (s.q - r).abs() > band) {
            None => Some(0.0),
            Some(i) if i + 1 < inside.len() => Some(inside[i + 1].t - level.start),
            Some(_) => None,
        }
    };
    let settling_time_s = settled_within(SETTLING_BAND);
    let (overshoot, step_settling_time_s) = match level.step {
        Some(step) if step.to != step.from => {
            let size = step.to - step.from;
            let worst = inside
                .iter()
                .map(|s| (s.q - step.to) * size.signum() / size.abs())
                .fold(0.0_f64, f64::max);
            (
                (!inside.is_empty()).then_some(worst),
                Some(settled_within(STEP_SETTLING_FRACTION * size.abs())),
            )
        }
        _ => (None, None),
    };
    let d_hat_n = mean(steady.iter().map(|s| s.d_hat));
    let (rms_measured_m, rms_estimated_m) = match level.rms_window {
        Some((a, b)) => {
            let w: Vec<&Sample> = samples.iter().filter(|s| s.t >= a && s.t < b).collect();
            let y: Vec<f64> = w.iter().map(|s| s.y).collect();
            let qh: Vec<f64> = w.iter().map(|s| s.q_hat).collect();
            (std_dev(&y), std_dev(&qh))
        }
        None => (None, None),
    };
    LevelMetrics {
        label: level.label.clone(),
        settling_time_s,
        steady_offset_m: mean(steady.iter().map(|s| s.q - r)),
        peak_displacement_m: inside.iter().map(|s| (s.q - r).abs()).reduce(f64::max),
        d_hat_n,
        d_applied_n: level.d_applied,
        estimation_ratio: match (d_hat_n, level.d_applied) {
            (Some(d), Some(a)) if a != 0.0 => Some(d / a),
            _ => None,
        },
        rms_measured_m,
        rms_estimated_m,
        max_abs_u_a: inside.iter().map(|s| s.u.abs()).reduce(f64::max),
        steady_control_current_a: mean(steady.iter().map(|s| s.u + s.i_d)),
        tone_displacement_m: tone(samples, level.tone, |s| s.q),
        tone_current_a: tone(samples, level.tone, |s| s.u),
        overshoot,
        step_settling_time_s,
        ended: None,
    }
}
