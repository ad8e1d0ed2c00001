//! `amb-rig sil`, `amb-rig plant-server` and `amb-rig rt`: the command
//! line's side of [`crate::sil`] (options, output folders, summaries).

use std::fmt::Write as _;
use std::net::SocketAddr;
use std::path::Path;

use crate::cli::{emit, emit_json, Verdict};
use crate::config::RigConfig;
use crate::controller::Runtime;
use crate::error::RigError;
use crate::output::{self, io_err};
use crate::sil::{self, LoopSettings, RtOutcome, ServerOutcome};

/// Largest design file read \[bytes\].
const MAX_DESIGN_BYTES: u64 = 16 << 20;

fn timing_text(s: &mut String, rt: &RtOutcome) {
    let st = &rt.stats;
    let r = &rt.report;
    let p = |x: &amb_rt::stats::Percentiles| {
        format!(
            "p50 {:8.1}  p99 {:8.1}  p99.9 {:8.1}  max {:8.1} us",
            x.p50, x.p99, x.p999, x.max
        )
    };
    let _ = writeln!(s, "  start jitter   {}", p(&st.start_jitter_us));
    let _ = writeln!(s, "  compute        {}", p(&st.compute_us));
    let _ = writeln!(s, "  latency        {}", p(&st.latency_us));
    let _ = writeln!(
        s,
        "  {} periods: {} deadline misses, {} stale (no fresh sample); {} log records dropped",
        st.periods, st.deadline_misses, st.stale, r.log_dropped
    );
    let l = r.link;
    let _ = writeln!(
        s,
        "  link: sent {}, received {}, lost {}, late {}, corrupted {}, malformed {}, send errors {}",
        l.sent, l.received, l.lost, l.late, l.corrupted, l.malformed, l.send_errors
    );
    let _ = writeln!(
        s,
        "  safety: {}{}, drops {}{}",
        r.final_state.name(),
        r.fault
            .map_or(String::new(), |f| format!(" ({})", f.name())),
        r.drops,
        r.frozen_at.map_or(String::new(), |t| format!(
            ", pre-fault buffer frozen at {t:.4} s"
        ))
    );
    for w in &rt.realtime.warnings {
        let _ = writeln!(s, "  warning: {w}");
    }
}

fn server_text(s: &mut String, server: &ServerOutcome) {
    let r = &server.report;
    let _ = writeln!(
        s,
        "  plant server: {} periods, {} on time, {} held (late {}, missing {}), {} corrupted, {} malformed; {}{}",
        r.periods,
        r.on_time,
        r.held,
        r.late,
        r.missing,
        r.corrupted,
        r.malformed,
        r.first_touchdown_at
            .map_or("no touchdown".into(), |t| format!("touchdown at {t:.4} s")),
        r.controller_lost_at.map_or(String::new(), |t| format!(
            "; controller lost at {t:.4} s: currents zero, landed on the backup bearing"
        ))
    );
    for w in &server.realtime.warnings {
        let _ = writeln!(s, "  warning (plant): {w}");
    }
}

fn verdict(rt: Option<&RtOutcome>, server: Option<&ServerOutcome>) -> Verdict {
    let fault = rt.is_some_and(|r| r.report.fault.is_some());
    let touchdown = server.is_some_and(|s| s.report.first_touchdown_at.is_some());
    if fault || touchdown {
        Verdict::Tripped
    } else {
        Verdict::Clean
    }
}

/// Which run of which scenario, for how long.
#[derive(Debug, Clone, Copy)]
pub struct RunPick<'a> {
    /// A 1-DOF scenario's name.
    pub scenario: &'a str,
    /// The run's label (its first when `None`).
    pub run: Option<&'a str>,
    /// Plant time \[s\] (the run's when `None`).
    pub duration: Option<f64>,
}

/// Where and how a command writes its results.
#[derive(Debug, Clone, Copy)]
pub struct Output<'a> {
    /// The output folder, if any.
    pub out: Option<&'a Path>,
    /// Write into a non-empty folder that is not an earlier output.
    pub force: bool,
    /// Print one JSON object.
    pub json: bool,
}

/// `amb-rig sil`: both sides on loopback and the in-process comparison.
pub fn sil(
    cfg: &RigConfig,
    pick: RunPick<'_>,
    settings: &LoopSettings,
    output: Output<'_>,
) -> Result<Verdict, RigError> {
    let Output { out, force, json } = output;
    let RunPick {
        scenario,
        run,
        duration,
    } = pick;
    let staged = out.map(|o| output::Staged::new(o, force)).transpose()?;
    let picked = sil::select(cfg, scenario, run, duration)?;
    let title = format!(
        "SIL {}/{}: {} s at {} s over UDP loopback",
        picked.scenario.name, picked.spec.label, picked.spec.duration, picked.cfg.controller.ts
    );
    let o = sil::sil(picked, settings)?;
    let value = sil::json(&o)?;
    if let Some(staged) = staged {
        let dir = staged.path();
        crate::io::write_text(
            &dir.join("timing.json"),
            &serde_json::to_string_pretty(&value)?,
        )?;
        output::sil::write_loop(dir, &o.rt.report, &o.rt.stats)?;
        output::sil::write_plant(dir, &o.server.samples)?;
        output::sil::write_comparison(dir, &o.server.samples, &o.simulation, &title)?;
        staged.commit()?;
    }
    let v = verdict(Some(&o.rt), Some(&o.server));
    if json {
        emit_json(&value)?;
        return Ok(v);
    }
    let mut s = format!("{title}\n");
    timing_text(&mut s, &o.rt);
    server_text(&mut s, &o.server);
    let _ = writeln!(
        s,
        "  the scenario's levels against the in-process simulation:"
    );
    for l in &o.levels {
        let _ = writeln!(
            s,
            "    {:<40} largest relative difference {:.2} %",
            l.label,
            100.0 * l.max_relative_difference
        );
    }
    emit(&s)?;
    Ok(v)
}

/// `amb-rig plant-server`.
pub fn plant_server(
    cfg: &RigConfig,
    pick: RunPick<'_>,
    listen: SocketAddr,
    settings: &LoopSettings,
    output: Output<'_>,
) -> Result<Verdict, RigError> {
    let Output { out, force, json } = output;
    let staged = out.map(|o| output::Staged::new(o, force)).transpose()?;
    let picked = sil::select(cfg, pick.scenario, pick.run, pick.duration)?;
    let socket = amb_rt::plant_server::bind(listen)
        .map_err(|e| RigError::Unsupported(format!("plant server on {listen}: {e}")))?;
    tracing::info!(
        "plant server: {}/{} for {} s, listening on {}",
        picked.scenario.name,
        picked.spec.label,
        picked.spec.duration,
        socket.local_addr().map_or(listen, |a| a)
    );
    let o = sil::serve(&picked, &socket, settings)?;
    let value = serde_json::json!({
        "scenario": picked.scenario.name,
        "run": picked.spec.label,
        "server": serde_json::to_value(o.report)?,
        "realtime": serde_json::to_value(&o.realtime)?,
    });
    if let Some(staged) = staged {
        let dir = staged.path();
        crate::io::write_text(
            &dir.join("server.json"),
            &serde_json::to_string_pretty(&value)?,
        )?;
        output::sil::write_plant(dir, &o.samples)?;
        staged.commit()?;
    }
    let v = verdict(None, Some(&o));
    if json {
        emit_json(&value)?;
        return Ok(v);
    }
    let mut s = String::new();
    server_text(&mut s, &o);
    emit(&s)?;
    Ok(v)
}

/// Reads the design artefact (JSON of `amb-rig export`) at `path`.
pub fn read_design(path: &Path) -> Result<amb_mpc::DesignArtefact, RigError> {
    let input = |source| RigError::Input {
        path: path.to_path_buf(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(input)?;
    if !meta.is_file() || meta.len() > MAX_DESIGN_BYTES {
        return Err(input(std::io::Error::other(
            "not a regular file of at most 16 MiB (a design is the JSON of amb-rig export)",
        )));
    }
    let text = std::fs::read_to_string(path).map_err(|e| io_err(path, e))?;
    serde_json::from_str(&text).map_err(|e| {
        input(std::io::Error::other(format!(
            "not a design artefact (amb-rig export --format json): {e}"
        )))
    })
}

/// `amb-rig rt`.
pub fn rt(
    cfg: &RigConfig,
    connect: SocketAddr,
    design: &Path,
    duration: f64,
    settings: &LoopSettings,
    output: Output<'_>,
) -> Result<Verdict, RigError> {
    let Output { out, force, json } = output;
    sil::check_duration(duration)?;
    let staged = out.map(|o| output::Staged::new(o, force)).transpose()?;
    let a = read_design(design)?;
    let mut ctl = crate::controller::embedded(&a, Runtime::Embedded)?;
    let ts = a.ts_s;
    let u_max = a
        .u_max
        .iter()
        .chain(&a.u_min)
        .fold(0.0, |m: f64, &v| m.max(v.abs()));
    let mut sup = sil::supervisor(&cfg.one_dof_config(), u_max, ts)?;
    let o = sil::rt(&mut *ctl, connect, ts, duration, &mut sup, settings, None)?;
    let value = serde_json::json!({
        "ts_s": ts,
        "duration_s": duration,
        "timing": serde_json::to_value(&o.stats)?,
        "link": serde_json::to_value(o.report.link)?,
        "realtime": serde_json::to_value(&o.realtime)?,
        "safety": sil::safety_json(&o.report),
        "log_dropped": o.report.log_dropped,
    });
    if let Some(staged) = staged {
        let dir = staged.path();
        crate::io::write_text(
            &dir.join("timing.json"),
            &serde_json::to_string_pretty(&value)?,
        )?;
        output::sil::write_loop(dir, &o.report, &o.stats)?;
        staged.commit()?;
    }
    let v = verdict(Some(&o), None);
    if json {
        emit_json(&value)?;
        return Ok(v);
    }
    let mut s = format!("real-time loop against {connect}: {duration} s at {ts} s\n");
    timing_text(&mut s, &o);
    emit(&s)?;
    Ok(v)
}
