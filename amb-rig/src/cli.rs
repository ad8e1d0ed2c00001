//! The work behind `amb-rig run` and `amb-rig reproduce`.

use std::path::Path;
use std::time::Instant;

use crate::config::RigConfig;
use crate::controller::{BackendKind, ControllerKind};
use crate::error::RigError;
use crate::output;
use crate::scenario;
use crate::simulate::simulate;

fn io_err(path: &Path, e: impl std::fmt::Display) -> RigError {
    RigError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// `amb-rig run NAME`.
pub fn run(
    cfg: &RigConfig,
    name: &str,
    kind: ControllerKind,
    backend: BackendKind,
    json: bool,
    out: Option<&Path>,
) -> Result<(), RigError> {
    if name == "faults" {
        let r = crate::faults::run_all(cfg)?;
        if json {
            println!(
                "{}",
                serde_json::to_string(&r).map_err(|e| io_err(Path::new("stdout"), e))?
            );
        } else {
            print!("{}", crate::faults::table(&r));
        }
        return Ok(());
    }
    if name.starts_with("rotor-") {
        if kind != ControllerKind::OfMpc || backend != BackendKind::Fast {
            return Err(RigError::Unsupported(
                "the rotor scenarios run the OF-MPC with the active-set backend, both architectures; drop --controller / --backend".into(),
            ));
        }
        let (report, runs) = crate::rotor::scenario::run_scenario(cfg, name)?;
        if let Some(dir) = out {
            crate::rotor::output::write_rotor_scenario(dir, &report, &runs)?;
        }
        if json {
            println!(
                "{}",
                serde_json::to_string(&report).map_err(|e| io_err(Path::new("stdout"), e))?
            );
        } else {
            print!("{}", crate::rotor::scenario::summary(&report));
        }
        return Ok(());
    }
    if name == "tables" {
        let t = output::tables::Tables::compute(cfg)?;
        if json {
            println!(
                "{}",
                serde_json::to_string(&t).map_err(|e| io_err(Path::new("stdout"), e))?
            );
        } else {
            print!("{}", t.markdown());
        }
        return Ok(());
    }
    let sc = scenario::build(name, cfg)?;
    let (report, runs) = simulate(cfg, &sc, kind, backend)?;
    if let Some(dir) = out {
        output::write_scenario(dir, cfg, &report, &runs)?;
    }
    if json {
        println!(
            "{}",
            serde_json::to_string(&report).map_err(|e| io_err(Path::new("stdout"), e))?
        );
    } else {
        print!("{}", output::summary(&sc, &report));
    }
    Ok(())
}

/// `amb-rig reproduce`.
pub fn reproduce(cfg: &RigConfig, out: &Path) -> Result<(), RigError> {
    let start = Instant::now();
    std::fs::create_dir_all(out).map_err(|e| io_err(out, e))?;
    let mut results = Vec::new();
    for (name, _) in scenario::SCENARIOS {
        let sc = scenario::build(name, cfg)?;
        let (report, runs) = simulate(cfg, &sc, ControllerKind::OfMpc, BackendKind::Fast)?;
        output::write_scenario(&out.join(name), cfg, &report, &runs)?;
        print!("{}", output::summary(&sc, &report));
        results.push((sc, report, runs));
    }
    let tables = output::tables::Tables::compute(cfg)?;
    let analysis = crate::analysis::analyse(cfg)?;
    let adir = out.join("analysis");
    std::fs::create_dir_all(&adir).map_err(|e| io_err(&adir, e))?;
    output::plot::plot_analysis(&adir, &analysis)?;
    print!("\n{}", output::analysis_summary(&analysis));
    let rdir = out.join("rotor");
    let mut rotor_reports = Vec::new();
    for name in crate::rotor::scenario::names() {
        let (report, runs) = crate::rotor::scenario::run_scenario(cfg, name)?;
        crate::rotor::output::write_rotor_scenario(&rdir.join(name), &report, &runs)?;
        print!("\n{}", crate::rotor::scenario::summary(&report));
        rotor_reports.push(report);
    }
    let elapsed = start.elapsed().as_secs_f64();
    let path = out.join("report.md");
    let mut text = output::report::render(cfg, &results, &tables, elapsed);
    text.push_str(&format!(
        "\n## Loop analysis (unconstrained OF-MPC as an LTI compensator)\n\n![sensitivity](analysis/sensitivity.png)\n\n```text\n{}```\n",
        output::analysis_summary(&analysis)
    ));
    text.push_str(&crate::rotor::scenario::markdown(&rotor_reports, "rotor"));
    std::fs::write(&path, text).map_err(|e| io_err(&path, e))?;
    println!(
        "\nreproduced {} scenarios ({} of the paper, {} of the 4-DOF rotor) in {:.1} s; report: {}",
        results.len() + rotor_reports.len(),
        results.len(),
        rotor_reports.len(),
        elapsed,
        path.display()
    );
    Ok(())
}

/// `amb-rig analyse`.
pub fn analyse(cfg: &RigConfig, out: Option<&Path>, json: bool) -> Result<(), RigError> {
    let a = crate::analysis::analyse(cfg)?;
    if let Some(dir) = out {
        std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
        output::plot::plot_analysis(dir, &a)?;
        let path = dir.join("analysis.json");
        let text = serde_json::to_string_pretty(&a).map_err(|e| io_err(&path, e))?;
        std::fs::write(&path, text).map_err(|e| io_err(&path, e))?;
    }
    if json {
        println!(
            "{}",
            serde_json::to_string(&a).map_err(|e| io_err(Path::new("stdout"), e))?
        );
    } else {
        print!("{}", output::analysis_summary(&a));
    }
    Ok(())
}
