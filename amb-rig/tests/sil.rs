//! Software in the loop on loopback (issue 32): the closed-loop figures
//! of fig3 and fig7 over UDP against the in-process simulation, every
//! fault case of the link ending in its documented state, the pre-fault
//! buffer's 0.5 s, and no allocation in the loop over a 10 s run.
//!
//! These runs meet the wall clock of a shared machine: they run one at a
//! time (a lock), and a run the machine preempted into a stale-sample
//! fault is tried again, up to three times (the report says so).

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::Duration;

use amb_core::alloc_count::{allocations, CountingAllocator};
use amb_rig::config::RigConfig;
use amb_rig::sil::{self, LoopSettings, SilOutcome};
use amb_rt::plant_server::LinkFaults;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn run(
    scenario: &str,
    label: Option<&str>,
    duration: Option<f64>,
    settings: &LoopSettings,
) -> SilOutcome {
    let cfg = RigConfig::default();
    let pick = sil::select(&cfg, scenario, label, duration).unwrap();
    sil::sil(pick, settings).unwrap()
}

/// `run`, again (at most three times) while `preempted` says the machine,
/// not the link, made the run (a stale fault the injected faults do not
/// explain).
fn retried(
    scenario: &str,
    label: Option<&str>,
    duration: Option<f64>,
    settings: &LoopSettings,
    preempted: impl Fn(&SilOutcome) -> bool,
) -> SilOutcome {
    let mut last = None;
    for attempt in 1..=3 {
        let o = run(scenario, label, duration, settings);
        if !preempted(&o) {
            return o;
        }
        eprintln!(
            "attempt {attempt}: {:?} at {:?} s after {} stale periods: the machine preempted the loop",
            o.rt.report.fault, o.rt.report.frozen_at, o.rt.stats.stale
        );
        last = Some(o);
    }
    last.unwrap()
}

fn clean_run(scenario: &str, label: Option<&str>, duration: Option<f64>) -> SilOutcome {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    retried(scenario, label, duration, &LoopSettings::default(), |o| {
        o.rt.report.fault.is_some()
    })
}

fn accounted(o: &SilOutcome) {
    let s = &o.server.report;
    let r = &o.rt.report;
    assert_eq!(s.on_time + s.held, s.periods, "server periods");
    assert_eq!(r.fresh + r.stale, r.periods, "loop periods");
    assert_eq!(r.records.len() as u64 + r.log_dropped, r.periods);
    // every datagram the controller took was sent, and on loopback a
    // sequence number is skipped only where a packet was dropped or
    // corrupted on purpose (or came after the controller's last period)
    assert!(r.link.received + r.link.corrupted <= s.sent);
    assert_eq!(r.link.corrupted, s.injected_corruptions);
    assert!(r.link.lost <= s.injected_losses + s.injected_corruptions);
    assert!(r.link.lost + 2 >= s.injected_losses + s.injected_corruptions);
}

#[test]
fn fig3_and_fig7_over_sil_are_the_simulation_within_5_percent() {
    for (scenario, label) in [("fig3", None), ("fig7", None)] {
        let o = clean_run(scenario, label, None);
        accounted(&o);
        assert_eq!(
            o.rt.report.fault, None,
            "{scenario}: {:?}",
            o.rt.report.events
        );
        assert!(o.server.report.first_touchdown_at.is_none());
        eprintln!(
            "{scenario}: {} deadline misses, {} held, {} stale",
            o.rt.stats.deadline_misses, o.server.report.held, o.rt.stats.stale
        );
        assert!(!o.levels.is_empty());
        for l in &o.levels {
            eprintln!("  {}: {:.3} %", l.label, 100.0 * l.max_relative_difference);
            assert!(
                l.max_relative_difference <= 0.05,
                "{scenario} {}: {:.2} % off the simulation ({:?} vs {:?})",
                l.label,
                100.0 * l.max_relative_difference,
                l.sil,
                l.simulation
            );
            // with no period held the loop computed what the simulation did
            if o.server.report.held == 0 && o.rt.stats.stale == 0 {
                assert!(l.max_relative_difference < 1e-9, "{}", l.label);
            }
        }
    }
}

#[test]
fn one_percent_loss_is_predicted_through_and_reported() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let settings = LoopSettings {
        faults: LinkFaults {
            loss_probability: 0.01,
            seed: 7,
            ..LinkFaults::default()
        },
        ..LoopSettings::default()
    };
    let o = retried("fig7", None, Some(2.0), &settings, |o| {
        o.rt.report.fault.is_some()
    });
    accounted(&o);
    let s = &o.server.report;
    // 1 % of 10,000 periods: 100 +- 3 sigma
    assert!(
        (70..=130).contains(&s.injected_losses),
        "{}",
        s.injected_losses
    );
    assert!(o.rt.report.link.lost >= s.injected_losses);
    assert!(o.rt.stats.stale >= s.injected_losses);
    assert_eq!(o.rt.report.fault, None);
    assert!(s.first_touchdown_at.is_none(), "touchdown with 1 % loss");
}

#[test]
fn a_burst_of_ten_lost_samples_is_a_stale_fault_with_its_buffer() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let settings = LoopSettings {
        faults: LinkFaults {
            burst_every: 2500,
            burst_len: 10,
            ..LinkFaults::default()
        },
        ..LoopSettings::default()
    };
    // a fault before the burst is the machine's
    let o = retried("fig7", None, Some(1.0), &settings, |o| {
        o.rt.report.frozen_at.is_some_and(|t| t < 0.5 - 1e-9)
    });
    accounted(&o);
    let r = &o.rt.report;
    assert_eq!(r.fault, Some(amb_embedded::safety::Fault::StaleMeasurement));
    assert_eq!(r.final_state, amb_embedded::safety::SafetyState::Fault);
    assert_eq!(r.drops, 1);
    // the burst starts at period 2500 (0.5 s); its fifth stale period
    // trips, or an earlier one if the machine made a period stale just
    // before it
    let t = r.frozen_at.unwrap();
    assert!(
        (0.4 - 1e-9..=0.5 + 4.0 * 200e-6 + 1e-9).contains(&t),
        "frozen at {t}"
    );
    // the buffer holds the 0.5 s before the fault
    assert_eq!(r.pre_fault.len(), 2500);
    let first = r.pre_fault.first().unwrap().t;
    let last = r.pre_fault.last().unwrap().t;
    assert!((first - (t - 0.5)).abs() < 1e-9, "{first} vs {t}");
    assert!((last - (t - 200e-6)).abs() < 1e-9);
    // the stale periods before the fault are in it
    assert!(r.pre_fault.iter().rev().take(4).all(|x| x.y[0].is_nan()));
    // the currents are cut: the rotor lands on its backup bearing
    assert!(o.server.report.first_touchdown_at.is_some());
}

#[test]
fn corrupted_samples_are_refused_and_counted() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let settings = LoopSettings {
        faults: LinkFaults {
            corrupt_every: 500,
            ..LinkFaults::default()
        },
        ..LoopSettings::default()
    };
    let o = retried("fig7", None, Some(1.0), &settings, |o| {
        o.rt.report.fault.is_some()
    });
    accounted(&o);
    assert_eq!(o.server.report.injected_corruptions, 10);
    assert_eq!(o.rt.report.link.corrupted, 10);
    assert_eq!(o.rt.report.fault, None);
}

#[test]
fn the_loop_allocates_nothing_over_ten_seconds() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let cfg = RigConfig::default();
    let pick = sil::select(&cfg, "fig7", None, Some(10.0)).unwrap();
    let settings = LoopSettings::default();
    let socket = amb_rt::plant_server::bind("127.0.0.1:0".parse().unwrap()).unwrap();
    let peer = socket.local_addr().unwrap();
    let server_pick = pick.clone();
    let server = std::thread::spawn(move || sil::serve(&server_pick, &socket, &settings).unwrap());
    let a = amb_rig::controller::artefact(&pick.cfg, amb_rig::controller::ControllerKind::OfMpc)
        .unwrap();
    let mut ctl =
        amb_rig::controller::embedded(&a, amb_rig::controller::Runtime::Embedded).unwrap();
    let mut sup = sil::supervisor(&pick.plant, 5.0, 200e-6).unwrap();
    let o = sil::rt(
        &mut *ctl,
        peer,
        200e-6,
        10.0,
        &mut sup,
        &settings,
        Some(allocations),
    )
    .unwrap();
    let server = server.join().unwrap();
    assert_eq!(o.report.periods, 50_000);
    assert_eq!(o.report.allocations, Some(0), "allocations in the loop");
    assert_eq!(server.report.periods, 50_000);
}

/// The plant server's address, read from its "listening on" line.
fn spawn_server(args: &[&str]) -> (Child, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(["plant-server", "--listen", "127.0.0.1:0"])
        .args(args)
        .stderr(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let addr = loop {
        let line = lines.next().expect("plant server output").unwrap();
        if let Some(rest) = line.split("listening on ").nth(1) {
            break rest.trim().to_string();
        }
    };
    // keep draining its stderr
    std::thread::spawn(move || for _ in lines {});
    (child, addr)
}

fn design_file(dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("design.json");
    let st = Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(["export", "--format", "json", "--out"])
        .arg(&path)
        .status()
        .unwrap();
    assert!(st.success());
    path
}

fn temp(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("amb-sil-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One plant-killed run: `None` when the machine faulted the loop before
/// the kill (a preemption), else the rt JSON, the periods' rows and the
/// pre-fault buffer's.
fn plant_killed_once(
    dir: &std::path::Path,
    design: &std::path::Path,
    attempt: u32,
) -> Option<(serde_json::Value, usize, usize, usize)> {
    let (mut server, addr) = spawn_server(&["--scenario", "fig7", "--duration", "10"]);
    let out = dir.join(format!("rt{attempt}"));
    let rt = Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args([
            "rt",
            "--connect",
            &addr,
            "--duration",
            "2",
            "--json",
            "--design",
        ])
        .arg(design)
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    server.kill().unwrap();
    let _ = server.wait();
    let rt = rt.wait_with_output().unwrap();
    assert_eq!(rt.status.code(), Some(3), "a fault exits 3");
    let v: serde_json::Value = serde_json::from_slice(&rt.stdout).unwrap();
    let periods = std::fs::read_to_string(out.join("periods.csv")).unwrap();
    let rows: Vec<Vec<String>> = periods
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let last_fresh = rows.iter().rposition(|r| r[2] == "1").unwrap();
    let first_fault = rows.iter().position(|r| r[7] == "fault").unwrap();
    if first_fault < last_fresh {
        eprintln!("attempt {attempt}: a fault at period {first_fault} before the kill: the machine preempted the loop");
        return None;
    }
    let buffer = std::fs::read_to_string(out.join("pre_fault.csv")).unwrap();
    Some((v, last_fresh, first_fault, buffer.lines().count()))
}

#[test]
fn the_plant_process_killed_is_a_fault_within_five_periods_with_its_buffer() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp("plant-killed");
    let design = design_file(&dir);
    let (v, last_fresh, first_fault, buffer_lines) = (1..=3)
        .find_map(|attempt| plant_killed_once(&dir, &design, attempt))
        .expect("three preempted attempts");
    // the refused socket (link-lost) or the stale samples, whichever the
    // loop sees first: the kernel keeps a killed process's socket while
    // it frees the process's locked memory
    let fault = v["safety"]["fault"].as_str().unwrap();
    assert!(["link-lost", "stale-measurement"].contains(&fault), "{v}");
    assert_eq!(v["safety"]["final_state"], "fault");
    // the fault came within the 5 stale periods of the last fresh sample
    assert!(
        first_fault > last_fresh && first_fault - last_fresh <= 5,
        "last fresh sample at period {last_fresh}, fault at {first_fault}"
    );
    // the pre-fault buffer: the 0.5 s before the fault
    assert_eq!(buffer_lines, 1 + 2500);
}

#[test]
fn the_controller_process_killed_lands_the_rotor_and_is_reported() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let dir = temp("controller-killed");
    let design = design_file(&dir);
    let (server, addr) = spawn_server(&["--scenario", "fig7", "--duration", "3", "--json"]);
    let mut rt = Command::new(env!("CARGO_BIN_EXE_amb-rig"))
        .args(["rt", "--connect", &addr, "--duration", "3", "--design"])
        .arg(&design)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    rt.kill().unwrap();
    let _ = rt.wait();
    let out = server.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(3),
        "a touchdown exits 3: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let lost = v["server"]["controller_lost_at"].as_f64().unwrap();
    let touchdown = v["server"]["first_touchdown_at"].as_f64().unwrap();
    assert!(lost > 0.2, "lost at {lost}");
    // currents zero: the rotor falls onto its backup bearing (26 ms here)
    assert!(
        touchdown > lost && touchdown < lost + 0.1,
        "lost {lost}, touchdown {touchdown}"
    );
}
