//! The work behind `amb-rig list`, `run`, `reproduce` and `analyse`: every
//! scenario comes from the registry ([`crate::registry`]).

use std::path::Path;
use std::time::Instant;

use crate::budget::{self, Budget, Deadline};
use crate::config::RigConfig;
use crate::controller::{BackendKind, ControllerKind, Runtime};
use crate::error::RigError;
use crate::output::{self, io_err};
use crate::registry::{self, Entry, Kind};

/// Writes `text` to standard output: a reader that closed the pipe ends the
/// command quietly ([`RigError::ClosedPipe`]); any other write error is an
/// output error naming stdout.
pub fn emit(text: &str) -> Result<(), RigError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| match e.kind() {
            std::io::ErrorKind::BrokenPipe => RigError::ClosedPipe,
            _ => io_err(Path::new("<stdout>"), e),
        })
}

/// One JSON object and a newline on standard output.
pub fn emit_json(v: &impl serde::Serialize) -> Result<(), RigError> {
    let mut text = serde_json::to_string(v)?;
    text.push('\n');
    emit(&text)
}

/// `amb-rig list`: name, kind and description of every scenario.
pub fn list(json: bool) -> Result<(), RigError> {
    if json {
        let v: Vec<_> = registry::entries()
            .map(|e| {
                serde_json::json!({
                    "name": e.name,
                    "kind": e.kind.name(),
                    "description": e.description,
                })
            })
            .collect();
        return emit_json(&v);
    }
    let mut text = String::new();
    for e in registry::entries() {
        text.push_str(&format!(
            "{:<16} {:<7} {}\n",
            e.name,
            e.kind.name(),
            e.description
        ));
    }
    emit(&text)
}

/// The options `amb-rig run` was given beyond the scenario name.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunOptions {
    /// `--controller`, if given.
    pub controller: Option<ControllerKind>,
    /// `--backend`, if given.
    pub backend: Option<BackendKind>,
    /// `--runtime`, if given.
    pub runtime: Option<Runtime>,
    /// `--timing`: the wall-clock figures in the JSON result.
    pub timing: bool,
    /// `--force`: write into a non-empty `--out` folder that is not an
    /// earlier amb-rig output.
    pub force: bool,
    /// The time and memory the command may take (`--time-budget`).
    pub budget: Budget,
}

/// How a command that ran simulations ended (its exit code).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Everything ran as expected (exit 0).
    Clean,
    /// It finished, but a run touched down or diverged (exit 3).
    Tripped,
}

/// `amb-rig run NAME`.
pub fn run(
    cfg: &RigConfig,
    name: &str,
    options: RunOptions,
    json: bool,
    out: Option<&Path>,
) -> Result<Verdict, RigError> {
    let entry = registry::find(name)?;
    if options.timing && !json && out.is_none() {
        return Err(RigError::Unsupported(
            "--timing adds the wall-clock figures to the JSON result: use it with --json or --out (the text summary always shows them)".into(),
        ));
    }
    if !entry.kind.takes_controller_options()
        && (options.controller.is_some() || options.backend.is_some() || options.runtime.is_some())
    {
        return Err(RigError::Unsupported(format!(
            "'{name}' ({} scenario) runs the std OF-MPC with the active-set backend; drop --controller / --backend / --runtime",
            entry.kind.name()
        )));
    }
    if matches!(
        options.runtime,
        Some(Runtime::Embedded | Runtime::EmbeddedF32)
    ) && options.backend == Some(BackendKind::Clarabel)
    {
        return Err(RigError::Unsupported(
            "--runtime embedded runs its own active set: drop --backend clarabel".into(),
        ));
    }
    if let (Kind::Paper(p), Some(_)) = (entry.kind, options.controller) {
        if (p.build)(cfg)?.runs.iter().all(|r| r.controller.is_some()) {
            return Err(RigError::Unsupported(format!(
                "'{name}' runs its own controllers (every run names one); drop --controller"
            )));
        }
    }
    let backend = options.backend.unwrap_or(BackendKind::Fast);
    budget::estimate(
        cfg,
        entry,
        options.controller.unwrap_or(cfg.controller.kind),
        backend,
    )?
    .check(&options.budget)?;
    let _deadline = Deadline::start(options.budget.seconds);
    // --out is checked before the run
    let staged = out
        .map(|dir| output::Staged::new(dir, options.force))
        .transpose()?;
    let outcome = entry.run_on(
        cfg,
        options.controller.unwrap_or(cfg.controller.kind),
        backend,
        options.runtime.unwrap_or_default(),
    )?;
    if let Some(staged) = staged {
        outcome.write(entry, staged.path(), cfg, options.timing)?;
        staged.commit()?;
    }
    if json {
        emit_json(&if options.timing {
            outcome.json_with_timing(entry)?
        } else {
            outcome.json(entry)?
        })?;
    } else {
        emit(&outcome.summary())?;
    }
    Ok(if outcome.tripped() {
        Verdict::Tripped
    } else {
        Verdict::Clean
    })
}

/// `amb-rig reproduce`: every scenario of the registry into `out/<name>/`,
/// the loop analysis into `out/analysis/`, and `out/report.md`, all put in
/// place at the end ([`output::Staged`]): a reproduction that fails leaves
/// `out` as it was.
pub fn reproduce(
    cfg: &RigConfig,
    out: &Path,
    force: bool,
    budget: &Budget,
    json: bool,
) -> Result<(), RigError> {
    let start = Instant::now();
    let mut cost = budget::Estimate::default();
    for entry in registry::entries() {
        cost.terms
            .extend(budget::estimate(cfg, entry, cfg.controller.kind, BackendKind::Fast)?.terms);
    }
    cost.check(budget)?;
    let _deadline = Deadline::start(budget.seconds);
    let staged = output::Staged::new(out, force)?;
    let dir = staged.path();
    let mut outcomes: Vec<(&'static Entry, _)> = Vec::new();
    for entry in registry::entries() {
        let outcome = entry.run(cfg, cfg.controller.kind, BackendKind::Fast)?;
        outcome.write(entry, &dir.join(entry.name), cfg, false)?;
        if !json {
            emit(&format!("{}\n", outcome.summary()))?;
        }
        outcomes.push((entry, outcome));
    }
    let analysis = loop_analysis(cfg)?;
    let adir = dir.join("analysis");
    std::fs::create_dir_all(&adir).map_err(|e| io_err(&adir, e))?;
    output::bode::plot_analysis(&adir, &analysis)?;
    let analysis_text = output::analysis_summary(&analysis);
    if !json {
        emit(&analysis_text)?;
    }
    let elapsed = start.elapsed().as_secs_f64();
    let text = output::report::render(cfg, &outcomes, &analysis_text, elapsed);
    output::write_text(&dir.join("report.md"), &text)?;
    staged.commit()?;
    let path = out.join("report.md");
    if json {
        // deterministic: no wall-clock figures
        let mut results = Vec::new();
        let mut tripped = Vec::new();
        for (entry, outcome) in &outcomes {
            results.push(outcome.json(entry)?);
            if outcome.tripped() {
                tripped.push(entry.name);
            }
        }
        return emit_json(&serde_json::json!({
            "schema_version": registry::SCHEMA_VERSION,
            "out": out.display().to_string(),
            "report": path.display().to_string(),
            "tripped": tripped,
            "scenarios": results,
            "analysis": serde_json::to_value(&analysis)?,
        }));
    }
    emit(&format!(
        "\nreproduced {} scenarios in {:.1} s; report: {}\n",
        outcomes.len(),
        elapsed,
        path.display()
    ))
}

/// The loop analysis of `cfg`'s linear design on its plant
/// ([`amb_analysis::one_dof::analyse`]): the `[controller] kind`'s
/// formulation (for the nonlinear controller, its fallback's OF-MPC).
pub fn loop_analysis(cfg: &RigConfig) -> Result<amb_analysis::one_dof::AnalysisReport, RigError> {
    let design = crate::controller::design(cfg, cfg.controller.kind)?;
    Ok(amb_analysis::one_dof::analyse(&cfg.plant, &design)?)
}

/// `amb-rig analyse`.
pub fn analyse(
    cfg: &RigConfig,
    out: Option<&Path>,
    json: bool,
    force: bool,
) -> Result<(), RigError> {
    let staged = out.map(|dir| output::Staged::new(dir, force)).transpose()?;
    let a = loop_analysis(cfg)?;
    if let Some(staged) = staged {
        output::bode::plot_analysis(staged.path(), &a)?;
        let text = serde_json::to_string_pretty(&a)?;
        output::write_text(&staged.path().join("analysis.json"), &text)?;
        staged.commit()?;
    }
    if json {
        emit_json(&a)
    } else {
        emit(&output::analysis_summary(&a))
    }
}

/// `amb-rig campbell`: the finite-element rotor's whirl frequencies
/// against speed ([`amb_analysis::campbell`]), printed (or JSON) and
/// written to `out` with the Campbell diagram and the mode shapes.
pub fn campbell(
    cfg: &RigConfig,
    options: &amb_analysis::campbell::CampbellOptions,
    json: bool,
    out: Option<&Path>,
    force: bool,
) -> Result<(), RigError> {
    let staged = out.map(|dir| output::Staged::new(dir, force)).transpose()?;
    let report =
        amb_analysis::campbell::campbell(&cfg.rotor.plant.rotor, &cfg.rotor.flexible, options)?;
    if let Some(staged) = staged {
        output::campbell::write(staged.path(), &report)?;
        staged.commit()?;
    }
    if json {
        emit_json(&report)
    } else {
        emit(&amb_analysis::campbell::summary(&report))
    }
}

/// Options of `amb-rig sweep`.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Number of runs.
    pub runs: usize,
    /// Seed of the draws.
    pub seed: u64,
    /// Worker threads (0: one per core).
    pub threads: usize,
    /// Time and memory budget of the whole sweep.
    pub budget: crate::budget::Budget,
    /// Write into someone else's non-empty `--out` folder.
    pub force: bool,
}

/// `amb-rig sweep`: the Monte Carlo runs of [`crate::sweep::sweep`],
/// printed as a table of percentiles (or JSON) and written to `out`;
/// [`Verdict::Tripped`] (exit 3) when no run was valid (every draw out of
/// its key's range, or every design failed): the sweep finished but
/// measured nothing.
pub fn sweep(
    cfg: &RigConfig,
    name: &str,
    options: SweepOptions,
    json: bool,
    out: Option<&Path>,
) -> Result<Verdict, RigError> {
    let entry = registry::find(name)?;
    let started = std::time::Instant::now();
    let staged = out
        .map(|dir| output::Staged::new(dir, options.force))
        .transpose()?;
    let report = crate::sweep::sweep(
        cfg,
        entry,
        options.runs,
        options.seed,
        options.threads,
        &options.budget,
    )?;
    tracing::info!(
        "{} runs of {name} in {:.1} s",
        report.runs,
        started.elapsed().as_secs_f64()
    );
    if let Some(staged) = staged {
        output::sweep::write(staged.path(), &report)?;
        staged.commit()?;
    }
    if json {
        emit_json(&serde_json::to_value(&report)?)?;
    } else {
        emit(&output::sweep::summary(&report))?;
    }
    if report.runs > 0 && report.invalid == report.runs {
        tracing::warn!(
            "no run of the sweep was valid ({} of {} invalid: see each run's reason); exit 3",
            report.invalid,
            report.runs
        );
        return Ok(Verdict::Tripped);
    }
    Ok(Verdict::Clean)
}

/// A recorded current this many times the design's bound is not one of
/// this rig (the bound is 5 A; a trace holding 1e308 A gives a finite but
/// meaningless estimate of 1e300 N).
pub const REPLAY_INPUT_FACTOR: f64 = 100.0;

/// Refuses a trace whose `u_a` exceeds [`REPLAY_INPUT_FACTOR`] times the
/// design's current bound, naming the first such row (non-finite ones are
/// the estimator's to reject, and counted).
fn check_replayed_inputs(
    cfg: &RigConfig,
    data: &Path,
    trace: &amb_ident::Trace,
) -> Result<(), RigError> {
    let bound = cfg.controller.u_max;
    let limit = REPLAY_INPUT_FACTOR * bound;
    let Some(u) = &trace.u else { return Ok(()) };
    if let Some((k, v)) = u
        .iter()
        .enumerate()
        .find(|(_, v)| v.is_finite() && v.abs() > limit)
    {
        return Err(RigError::Unsupported(format!(
            "{}: u_a = {v:e} A at row {} is beyond {REPLAY_INPUT_FACTOR} times the design's current bound ({bound} A): not a current of this rig",
            data.display(),
            k + 2
        )));
    }
    Ok(())
}

/// `amb-rig replay`: the design's estimator over the trace at `data`,
/// written to `out` ([`amb_ident::replay()`]); prints the summary (JSON with
/// `json`).
pub fn replay(
    cfg: &RigConfig,
    data: &Path,
    out: &Path,
    force: bool,
    json: bool,
) -> Result<(), RigError> {
    let staged = output::Staged::new(out, force)?;
    let trace = crate::data::read_trace(data, &["u_a"])?;
    check_replayed_inputs(cfg, data, &trace)?;
    let mut kalman = crate::controller::design(cfg, ControllerKind::OfMpc)?.kalman;
    let replayed = amb_ident::replay(&mut kalman, cfg.controller.ts, &trace)
        .map_err(|e| crate::data::trace_err(data, e))?;
    output::replay::write(staged.path(), &trace, &replayed)?;
    staged.commit()?;
    let s = &replayed.summary;
    if json {
        emit_json(&serde_json::to_value(s)?)
    } else {
        emit(&format!(
            "replayed {} rows at Ts = {} s: load estimate {:.4} N (mean d_hat over the last 0.2 s), final d_hat {:.4} N; measurements rejected: {} non-finite, {} out of range; inputs rejected: {}",
            s.rows,
            s.ts_s,
            s.load_estimate_n,
            s.d_hat_final_n,
            s.measurements_non_finite,
            s.measurements_out_of_range,
            s.inputs_rejected
        ))
    }
}

/// `amb-rig identify`: [`amb_ident::identify()`] on the trace at `data`
/// with the configuration's plant and sample time.
pub fn identify(cfg: &RigConfig, data: &Path, json: bool) -> Result<(), RigError> {
    let trace = crate::data::read_trace(data, &[])?;
    let r = amb_ident::identify(&trace, &cfg.plant, cfg.controller.ts)
        .map_err(|e| crate::data::trace_err(data, e))?;
    if json {
        return emit_json(&serde_json::to_value(&r)?);
    }
    let rel = |v: f64, c: f64| 100.0 * (v / c - 1.0);
    let mut text = format!(
        "identified from {} rows (control current from {}; state-variable filters at {} Hz):\n\
         \x20 force_current_factor = {:.4} +- {:.4} N/A   (configured {}, {:+.2} %)\n\
         \x20 negative_stiffness   = {:.1} +- {:.1} N/m   (configured {}, {:+.2} %)\n",
        r.rows_used,
        r.current_from,
        r.filter_hz,
        r.force_current_factor,
        r.force_current_factor_ci95,
        r.configured.force_current_factor,
        rel(r.force_current_factor, r.configured.force_current_factor),
        r.negative_stiffness,
        r.negative_stiffness_ci95,
        r.configured.negative_stiffness,
        rel(r.negative_stiffness, r.configured.negative_stiffness),
    );
    text.push_str(&match r.mass_ci95 {
        Some(ci) => format!(
            "  mass                 = {:.4} +- {:.4} kg    (configured {}, {:+.2} %)\n",
            r.mass,
            ci,
            r.configured.mass,
            rel(r.mass, r.configured.mass)
        ),
        None => format!(
            "  mass                 = {} kg (the configuration's: no known force varies in the data)\n",
            r.mass
        ),
    });
    text.push_str(&format!(
        "  (95 % intervals from ten blocks; relative residual {:.3}; condition number {:.1e})",
        r.relative_residual, r.condition_number
    ));
    emit(&text)
}

/// `amb-rig certify`: the certificate of the configuration's design over
/// `region` (the default region of the configuration with `--region`'s
/// ranges), checked at `validate` seeded random parameters and on the
/// region's edges.
#[allow(clippy::too_many_arguments)]
pub fn certify(
    cfg: &RigConfig,
    region: Option<&str>,
    axes: Option<&str>,
    validate: u64,
    time_limit_s: f64,
    out: Option<&Path>,
    force: bool,
    json: bool,
) -> Result<(), RigError> {
    let names = ["q_hat", "v_hat", "d_hat", "r"];
    let (x, y) = match axes {
        None => (0, 1),
        Some(text) => {
            let pick = |n: &str| {
                names.iter().position(|&m| m == n.trim()).ok_or_else(|| {
                    RigError::Usage(format!(
                        "--plot-axes: '{n}' is not a parameter ({})",
                        names.join(", ")
                    ))
                })
            };
            match text.split_once(',') {
                Some((a, b)) if pick(a)? != pick(b)? => (pick(a)?, pick(b)?),
                _ => {
                    return Err(RigError::Usage(format!(
                        "--plot-axes {text}: two different parameters X,Y ({})",
                        names.join(", ")
                    )))
                }
            }
        }
    };
    if axes.is_some() && out.is_none() {
        return Err(RigError::Usage(
            "--plot-axes chooses the axes of certify.png: it needs --out".into(),
        ));
    }
    let staged = out.map(|o| output::Staged::new(o, force)).transpose()?;
    let region =
        crate::certify::parse_region(region.unwrap_or(""), crate::certify::default_region(cfg))?;
    let cert = crate::certify::run(cfg, &region, time_limit_s)?;
    let validation = (validate > 0)
        .then(|| crate::certify::validate(&cert, validate, 50, cfg.plant.sensor.seed))
        .transpose()?;
    let report = crate::certify::report(&cert, validation);
    if let Some(staged) = staged {
        output::certify::write(staged.path(), &cert, &report, x, y)?;
        staged.commit()?;
    }
    if json {
        return emit_json(&serde_json::to_value(&report)?);
    }
    let mut s = format!(
        "certified over {} pieces in {:.1} s ({} branches, {} LPs): at most {} iterations of the box QP (cap {}){}\n",
        report.pieces,
        report.seconds,
        report.nodes,
        report.lps,
        report.max_iterations,
        report.iteration_cap,
        if report.exact {
            ", exact: the pieces partition the region"
        } else {
            ", a proven bound: some pieces overlap where a partial step had two candidate blockers"
        }
    );
    for (k, name) in report.region.names.iter().enumerate() {
        s.push_str(&format!(
            "  {name:<12} [{:.4e}, {:.4e}]   worst at {:.4e}\n",
            report.region.lower[k], report.region.upper[k], report.worst_parameter[k]
        ));
    }
    s.push_str("  and the input target within its bounds\n");
    s.push_str(&format!(
        "  pieces per iteration count: {:?}\n",
        report.histogram
    ));
    if let Some(v) = report.validation {
        s.push_str(&format!(
            "  checked on the embedded BoxQp at {} random parameters and {} on the region's edges: worst {}, above the bound {}, one-piece mismatches {}, over-covered {}, in no piece {}; {} at the worst parameter; in f32: worst {}, above the bound {} (above their piece's count: {})\n",
            v.random, v.boundary, v.worst_sampled, v.above_bound, v.single_piece_mismatch, v.over_covered, v.in_no_piece, v.at_worst_parameter, v.worst_sampled_f32, v.above_bound_f32, v.above_piece_f32
        ));
    }
    emit(&s)
}
