//! The `amb-rig` command line.

use std::path::PathBuf;
use std::process::ExitCode;

use amb_rig::budget::Budget;
use amb_rig::config::RigConfig;
use amb_rig::controller::{BackendKind, ControllerKind};
use amb_rig::error::RigError;
use clap::{Parser, Subcommand, ValueEnum};

#[derive(Parser)]
#[command(
    name = "amb-rig",
    version,
    about = "The paper's 1-DOF AMB rig: design, simulate, reproduce",
    after_help = "Exit codes: 0 success; 1 error (bad configuration, design failure, I/O, \
                  over the time budget); \
                  2 usage (unknown command, option or value, or a value out of its range); \
                  3 `run` finished but a run touched down or diverged (for `faults`: a \
                  survivable case did not recover; its expected touchdowns exit 0), `sweep` \
                  finished with no valid run, or `sil`, `rt` or `plant-server` ended in a \
                  safety fault or a touchdown."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Print only errors and warnings (no list of the files written).
    #[arg(short, long, global = true, conflicts_with = "verbose")]
    quiet: bool,
    /// Also print what happened during the runs, with its simulated time:
    /// rejected measurements, fallback and held inputs, design switches
    /// (touchdowns and divergences are always printed).
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
}

#[derive(Clone, Copy, ValueEnum)]
enum Backend {
    /// Exact active-set solver (allocation-free).
    Fast,
    /// clarabel interior point (reference).
    Clarabel,
}

#[derive(Clone, Copy, ValueEnum)]
enum RuntimeArg {
    /// The std controller (amb-mpc).
    Std,
    /// The exported design on the no_std run time (amb-embedded).
    Embedded,
    /// The same in single precision (the f32 run time of a
    /// single-precision FPU, e.g. a Cortex-M4F).
    EmbeddedF32,
}

#[derive(Clone, Copy, ValueEnum)]
enum ExportFormat {
    /// JSON, for outside tools (docs/design.schema.json).
    Json,
    /// Rust source: `pub static DESIGN: amb_embedded::Design<..>`.
    Rust,
    /// Rust source in single precision, for a single-precision FPU:
    /// `pub static DESIGN: amb_embedded::Design<.., f32>`.
    RustF32,
    /// The byte layout of amb_embedded::Design::from_bytes.
    Bin,
}

#[derive(Clone, Copy, ValueEnum)]
enum Controller {
    /// Offset-free MPC.
    OfMpc,
    /// Plain MPC (targets at the origin).
    Mpc,
    /// Nonlinear OF-MPC: eq (2) in the prediction, extended Kalman filter,
    /// one real-time iteration a period (std run time, active set).
    Nonlinear,
}

/// How a real-time loop waits (sil, plant-server, rt).
#[derive(clap::Args, Clone, Copy)]
struct ClockArgs {
    /// Spin on the clock for this many microseconds before each deadline
    /// (after sleeping to it): less jitter, a busy core. 0: sleep only
    /// (clock_nanosleep to the absolute deadline).
    #[arg(long, default_value = "0", value_parser = clap::value_parser!(u32).range(0..=1000))]
    spin_us: u32,
    /// Do not ask for SCHED_FIFO and mlockall (they are asked for by
    /// default, with a warning where refused).
    #[arg(long)]
    no_realtime: bool,
}

/// The controller loop's options (sil, rt).
#[derive(clap::Args, Clone, Copy)]
struct ControllerArgs {
    /// Each period's deadline after its sample's time, in microseconds.
    #[arg(long, default_value = "10", value_parser = clap::value_parser!(u32).range(0..=1000))]
    phase_us: u32,
    /// How long a period waits for its sample after its deadline, in
    /// microseconds (then it is stale: the controller predicts).
    #[arg(long, default_value = "100", value_parser = clap::value_parser!(u32).range(0..=1000))]
    sample_wait_us: u32,
    /// Start on the backup bearing: the safety layer levitates (a
    /// reference ramp from rest) instead of starting levitated.
    #[arg(long)]
    lift_off: bool,
    /// Land over the last periods of the run (a reference ramp to rest).
    #[arg(long)]
    land_at_end: bool,
}

/// The plant server's options (sil, plant-server).
#[derive(clap::Args, Clone, Copy)]
struct ServerArgs {
    /// Periods without a command after which the plant server takes the
    /// controller as lost (currents zero: the rotor drops onto its backup
    /// bearing).
    #[arg(long, default_value = "25", value_parser = clap::value_parser!(u32).range(1..=100000))]
    controller_timeout: u32,
    /// Probability that the plant server does not send a measurement (a
    /// lost packet), 0 to 0.5.
    #[arg(long, default_value = "0", value_parser = parse_loss)]
    loss: f64,
    /// A burst of lost measurements every this many periods.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    burst_every: Option<u64>,
    /// Measurements lost in each burst (with --burst-every; default 10).
    #[arg(long, requires = "burst_every")]
    burst_len: Option<u64>,
    /// One measurement in this many is sent with a corrupted byte (0:
    /// none).
    #[arg(long, default_value = "0")]
    corrupt_every: u64,
}

fn parse_loss(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|_| format!("'{s}' is not a number (a probability, e.g. 0.01)"))?;
    if !(0.0..=0.5).contains(&v) {
        return Err(format!(
            "the loss probability must be within 0 to 0.5, got {s}"
        ));
    }
    Ok(v)
}

fn loop_settings(
    clock: &ClockArgs,
    controller: Option<&ControllerArgs>,
    server: Option<&ServerArgs>,
) -> Result<amb_rig::sil::LoopSettings, RigError> {
    let mut s = amb_rig::sil::LoopSettings {
        wait: if clock.spin_us == 0 {
            amb_rt::clock::WaitMode::Sleep
        } else {
            amb_rt::clock::WaitMode::Hybrid {
                spin_ns: i64::from(clock.spin_us) * 1000,
            }
        },
        realtime: !clock.no_realtime,
        ..amb_rig::sil::LoopSettings::default()
    };
    if let Some(c) = controller {
        if c.phase_us + c.sample_wait_us >= 200 {
            return Err(RigError::Usage(format!(
                "--phase-us {} + --sample-wait-us {} must stay below the 200 us period",
                c.phase_us, c.sample_wait_us
            )));
        }
        s.phase_s = f64::from(c.phase_us) * 1e-6;
        s.sample_wait_s = f64::from(c.sample_wait_us) * 1e-6;
        s.start = if c.lift_off {
            amb_rt::Start::LiftOff
        } else {
            amb_rt::Start::Levitated
        };
        s.land_at_end = c.land_at_end;
    }
    if let Some(v) = server {
        let burst_every = v.burst_every.unwrap_or(0);
        let burst_len = v.burst_len.unwrap_or(10);
        if burst_every > 0 && (burst_len == 0 || burst_len >= burst_every) {
            return Err(RigError::Usage(format!(
                "--burst-len {burst_len} must be at least 1 and below --burst-every {burst_every}"
            )));
        }
        s.controller_timeout_periods = v.controller_timeout;
        s.faults = amb_rt::plant_server::LinkFaults {
            loss_probability: v.loss,
            burst_every,
            burst_len: if burst_every > 0 { burst_len } else { 0 },
            corrupt_every: v.corrupt_every,
            seed: 0x5EED,
        };
    }
    Ok(s)
}

#[derive(Subcommand)]
enum Command {
    /// Print the design of the configuration (the one every scenario
    /// runs): settings, discrete model, Riccati P and LQ gain K (eq 18),
    /// rank of eq (12), Kalman gains L and M.
    Design {
        /// Configuration file (TOML); missing keys take the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Controller sample time in seconds, overriding controller.ts
        /// (e.g. 0.001 for the paper's Tables 2-3).
        #[arg(long, value_parser = parse_ts, allow_hyphen_values = true)]
        ts: Option<f64>,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Write the configuration's design as a deployable artefact: JSON,
    /// Rust const data for a firmware crate, or bytes for amb-embedded.
    Export {
        /// Configuration file (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        /// File format.
        #[arg(long, value_enum, default_value = "json")]
        format: ExportFormat,
        /// The file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Print the default configuration as TOML, each key with its unit
    /// and valid range.
    Config,
    /// List the scenarios: name, kind, description.
    List {
        /// Print one JSON array instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Run one scenario (`amb-rig list` describes them).
    Run {
        /// Scenario name.
        #[arg(value_parser = clap::builder::PossibleValuesParser::new(amb_rig::registry::names()))]
        name: String,
        /// Configuration file (TOML); missing keys take the defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// MPC backend of the paper scenarios (default: fast); refused by
        /// the others, which use the active set.
        #[arg(long, value_enum)]
        backend: Option<Backend>,
        /// Controller of the paper scenarios (default: of-mpc; fig5 runs
        /// both); refused by the others.
        #[arg(long, value_enum)]
        controller: Option<Controller>,
        /// Run the controller on the std run time (default) or as the
        /// exported design on the no_std run time of amb-embedded (paper
        /// scenarios; active set, N = 12).
        #[arg(long, value_enum)]
        runtime: Option<RuntimeArg>,
        /// Seed of the sensor noise (plant.sensor.seed and
        /// rotor.plant.sensor.seed), overriding the configuration.
        #[arg(long)]
        seed: Option<u64>,
        /// Print one JSON object with the metrics.
        #[arg(long)]
        json: bool,
        /// Add the wall-clock figures (controller period times, real-time
        /// factor) to the JSON result; without it the result is the same on
        /// every run.
        #[arg(long)]
        timing: bool,
        /// Write the trace CSV, result.json and plots here (a new or empty
        /// folder, or an earlier amb-rig output, which is emptied first).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write into a non-empty --out folder that is not an earlier
        /// amb-rig output.
        #[arg(long, requires = "out")]
        force: bool,
        /// Longest the command may take, in seconds: a run estimated to
        /// take longer is refused before it starts, one that does is
        /// stopped.
        #[arg(long, value_parser = parse_budget, default_value = "600", allow_hyphen_values = true)]
        time_budget: f64,
    },
    /// Frequency-domain analysis of the designed loop: sensitivity peak and
    /// zone, margins, Bode plots, a simulated sine injection.
    Analyse {
        /// Configuration file (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Write the Bode and sensitivity plots and analysis.json here (a
        /// new or empty folder, or an earlier amb-rig output).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
        /// Write into a non-empty --out folder that is not an earlier
        /// amb-rig output.
        #[arg(long, requires = "out")]
        force: bool,
    },
    /// The finite-element rotor ([rotor.flexible] on [rotor.plant.rotor])
    /// on isotropic spring bearings: whirl frequencies against speed, the
    /// critical speeds (forward modes on the 1x line) and the mode shapes.
    Campbell {
        /// Configuration file (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Stiffness of each bearing, x and y [N/m] (0 to 1e11).
        #[arg(long, default_value_t = 2e6)]
        bearing_stiffness: f64,
        /// Speeds [rpm], ascending, comma-separated (default: 0 to
        /// rotor.runup_speed_rpm every 1000 rpm).
        #[arg(long, value_delimiter = ',')]
        speeds_rpm: Option<Vec<f64>>,
        /// Whirl modes per speed (the lowest, non-zero).
        #[arg(long, default_value_t = 8)]
        modes: usize,
        /// Print one JSON object (keys speeds_rpm, frequencies_hz, modes
        /// with their shapes, critical_speeds).
        #[arg(long)]
        json: bool,
        /// Write campbell.json, campbell.png/.svg and mode_shapes.png/.svg
        /// here (a new or empty folder, or an earlier amb-rig output).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write into a non-empty --out folder that is not an earlier
        /// amb-rig output.
        #[arg(long, requires = "out")]
        force: bool,
    },
    /// Monte Carlo: run a scenario --runs times, each on the configuration
    /// with values drawn from the [sweep] section's distributions, e.g.
    /// `"plant.params.mass" = { distribution = "normal", percent = 5.0 }`
    /// (normal: sigma; uniform: half-width; `percent` of the configured
    /// value or `absolute` in the key's unit); percentiles of settling
    /// time, offset, peak, estimation ratio, and the touchdown count.
    Sweep {
        /// Scenario name.
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(amb_rig::registry::names()))]
        scenario: String,
        /// Number of runs.
        #[arg(long)]
        runs: usize,
        /// Seed of the draws (and, through them, of each run's sensor
        /// noise); the result is the same for a seed whatever --threads.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Worker threads (0: one per core; at most 4 per core, a larger
        /// count is refused with the bound).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Configuration file (TOML) with the [sweep] section.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Print one JSON object: parameters, percentiles, every run.
        #[arg(long)]
        json: bool,
        /// Write sweep.json, runs.csv and the histograms here (a new or
        /// empty folder, or an earlier amb-rig output).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write into a non-empty --out folder that is not an earlier
        /// amb-rig output.
        #[arg(long, requires = "out")]
        force: bool,
        /// Longest the command may take, in seconds (see `run --help`).
        #[arg(long, value_parser = parse_budget, default_value = "600", allow_hyphen_values = true)]
        time_budget: f64,
    },
    /// Identify k_i and k_q (and the moving mass, where a known force
    /// f_ext_n varies) from closed-loop data with an excitation on the
    /// control current (`amb-rig run ident --out DIR` records such a
    /// trace): columns t_s, y_m and i1_a, i2_a (or u_a [+ i_d_a]).
    Identify {
        /// The trace (CSV with a header row).
        #[arg(long)]
        data: PathBuf,
        /// Configuration file (TOML): its controller.ts must be the trace's
        /// period; its mass is used when the data cannot give one.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Print one JSON object (keys as in the configuration, each with a
        /// `_ci95` half-width).
        #[arg(long)]
        json: bool,
    },
    /// Run the design's Kalman filter over a recorded trace (CSV with
    /// columns t_s [s], y_m [m], u_a [A], one row per controller period):
    /// the state and disturbance estimates, and the load.
    Replay {
        /// The trace (CSV with a header row; other columns are ignored).
        #[arg(long)]
        data: PathBuf,
        /// Configuration file (TOML) of the design to replay.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Write replay.csv, replay.png/.svg and result.json here (a new or
        /// empty folder, or an earlier amb-rig output).
        #[arg(long)]
        out: PathBuf,
        /// Write into a non-empty --out folder that is not an earlier
        /// amb-rig output.
        #[arg(long)]
        force: bool,
        /// Print the summary as one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Certify the iteration count of the embedded box QP (the exported
    /// design's active set) over a region of its parameters: every
    /// working-set path on polyhedra of [q_hat, v_hat, d_hat, r], checked
    /// against the run time at random parameters and on the region's
    /// edges.
    Certify {
        /// Configuration file (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Ranges replacing the default region's, e.g.
        /// `q_hat=-4e-4:4e-4,v_hat=-0.1:0.1,d_hat=-20:20,r=-2e-4:2e-4`
        /// (defaults: 90 % of the clearance, 0.2 m/s, k_i u_max, half the
        /// clearance; always with the input target within its bounds).
        #[arg(long)]
        region: Option<String>,
        /// The two parameters over which certify.png maps the count, the
        /// others at the region's centre (default: q_hat,v_hat; needs
        /// --out).
        #[arg(long)]
        plot_axes: Option<String>,
        /// Random parameters to check on the run time (0: none).
        #[arg(long, default_value = "100000", value_parser = clap::value_parser!(u64).range(0..=100_000_000))]
        validate: u64,
        /// Longest the certification may take, in seconds.
        #[arg(long, value_parser = parse_budget, default_value = "600", allow_hyphen_values = true)]
        time_budget: f64,
        /// Write certificate.json, pieces.csv and certify.png here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write into a non-empty --out folder that is not an earlier
        /// amb-rig output.
        #[arg(long)]
        force: bool,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Software in the loop on this machine: the plant server and the
    /// real-time loop (the exported design on amb-embedded, the safety
    /// layer) in two threads over UDP loopback, then the same run in
    /// process; prints the timing, every packet's fate and the scenario's
    /// levels against the simulation.
    Sil {
        /// A 1-DOF scenario (fig3, fig4, fig7, ...).
        #[arg(long, default_value = "fig7")]
        scenario: String,
        /// The scenario's run, by label (default: its first).
        #[arg(long)]
        run: Option<String>,
        /// Seconds of plant time (default: the run's).
        #[arg(long, allow_hyphen_values = true)]
        duration: Option<f64>,
        /// Configuration file (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        #[command(flatten)]
        clock: ClockArgs,
        #[command(flatten)]
        control: ControllerArgs,
        #[command(flatten)]
        server: ServerArgs,
        /// Write timing.json, periods.csv, plant.csv, pre_fault.csv,
        /// timing.png and sil.png here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write into a non-empty --out folder that is not an earlier
        /// amb-rig output.
        #[arg(long)]
        force: bool,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Run a 1-DOF scenario's plant behind a UDP socket, paced by the wall
    /// clock, for `amb-rig rt` (or any controller speaking
    /// docs/sil-packet.md).
    PlantServer {
        /// A 1-DOF scenario.
        #[arg(long)]
        scenario: String,
        /// The scenario's run, by label (default: its first).
        #[arg(long)]
        run: Option<String>,
        /// Where to listen, e.g. 127.0.0.1:5005.
        #[arg(long)]
        listen: std::net::SocketAddr,
        /// Seconds of plant time (default: the run's).
        #[arg(long, allow_hyphen_values = true)]
        duration: Option<f64>,
        /// Configuration file (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        #[command(flatten)]
        clock: ClockArgs,
        #[command(flatten)]
        server: ServerArgs,
        /// The plant starts at rest on its backup bearing (for `rt
        /// --lift-off`).
        #[arg(long)]
        start_landed: bool,
        /// Write server.json and plant.csv here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write into a non-empty --out folder that is not an earlier
        /// amb-rig output.
        #[arg(long)]
        force: bool,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Run an exported design on the real-time loop against a plant server.
    Rt {
        /// The plant server's address, e.g. 127.0.0.1:5005.
        #[arg(long)]
        connect: std::net::SocketAddr,
        /// The design (JSON of `amb-rig export --format json`).
        #[arg(long)]
        design: PathBuf,
        /// Seconds to run.
        #[arg(long, allow_hyphen_values = true)]
        duration: f64,
        /// Configuration file (TOML): the rig's clearance for the safety
        /// layer.
        #[arg(long)]
        config: Option<PathBuf>,
        #[command(flatten)]
        clock: ClockArgs,
        #[command(flatten)]
        control: ControllerArgs,
        /// Write timing.json, periods.csv, pre_fault.csv and timing.png
        /// here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write into a non-empty --out folder that is not an earlier
        /// amb-rig output.
        #[arg(long)]
        force: bool,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Run every scenario and write DIR/report.md with plots and the
    /// comparison with the paper.
    Reproduce {
        /// Output directory (a new or empty folder, or an earlier amb-rig
        /// output, which is emptied first).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Configuration file (TOML).
        #[arg(long)]
        config: Option<PathBuf>,
        /// Write into a non-empty folder that is not an earlier amb-rig
        /// output.
        #[arg(long)]
        force: bool,
        /// Longest the command may take, in seconds (see `run --help`).
        #[arg(long, value_parser = parse_budget, default_value = "600", allow_hyphen_values = true)]
        time_budget: f64,
        /// Seed of the sensor noise (see `run --help`).
        #[arg(long)]
        seed: Option<u64>,
        /// Print one JSON object: every scenario's result and the loop
        /// analysis (the files are written as without it).
        #[arg(long)]
        json: bool,
    },
}

fn with_seed(mut cfg: RigConfig, seed: Option<u64>) -> RigConfig {
    if let Some(s) = seed {
        cfg.plant.sensor.seed = s;
        cfg.rotor.plant.sensor.seed = s;
    }
    cfg
}

fn parse_budget(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|_| format!("'{s}' is not a number (seconds, e.g. 600)"))?;
    if !(v.is_finite() && v > 0.0 && v <= 30.0 * 86400.0) {
        return Err(format!(
            "the time budget must be > 0 s and at most 30 days (2592000 s), got {s}"
        ));
    }
    Ok(v)
}

fn parse_ts(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|_| format!("'{s}' is not a number (seconds, e.g. 0.0002)"))?;
    let max = amb_rig::config::MAX_TS;
    if !(v.is_finite() && v > 0.0 && v <= max) {
        return Err(format!(
            "the sample time must be > 0 s and at most {max} s, got {s}"
        ));
    }
    Ok(v)
}

/// Largest configuration file read \[bytes\].
const MAX_CONFIG_BYTES: u64 = 1 << 20;

fn load(path: &Option<PathBuf>) -> Result<RigConfig, RigError> {
    match path {
        None => Ok(RigConfig::default()),
        Some(p) => {
            let input = |source| RigError::Input {
                path: p.clone(),
                source,
            };
            let meta = std::fs::metadata(p).map_err(input)?;
            if !meta.is_file() {
                return Err(input(std::io::Error::other(
                    "not a regular file (a configuration is a TOML file)",
                )));
            }
            if meta.len() > MAX_CONFIG_BYTES {
                return Err(input(std::io::Error::other(format!(
                    "{} bytes: a configuration is at most 1 MiB",
                    meta.len()
                ))));
            }
            // bounded by what is read: a /proc file reports 0 bytes
            let mut text = String::new();
            std::io::Read::read_to_string(
                &mut std::io::Read::take(
                    std::fs::File::open(p).map_err(input)?,
                    MAX_CONFIG_BYTES + 1,
                ),
                &mut text,
            )
            .map_err(input)?;
            if text.len() as u64 > MAX_CONFIG_BYTES {
                return Err(input(std::io::Error::other(
                    "more than 1 MiB read: a configuration is at most 1 MiB",
                )));
            }
            Ok(RigConfig::from_toml(&text)?)
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let level = match (cli.quiet, cli.verbose) {
        (true, _) => tracing::Level::WARN,
        (false, 0) => tracing::Level::INFO,
        (false, _) => tracing::Level::DEBUG,
    };
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_max_level(level)
        .without_time()
        .with_target(false)
        .with_level(false)
        .with_ansi(false)
        .init();
    let mut tripped = false;
    let result = match cli.command {
        Command::Design { config, ts, json } => {
            load(&config).and_then(|cfg| design(&cfg, ts, json))
        }
        Command::Export {
            config,
            format,
            out,
        } => load(&config).and_then(|cfg| {
            let format = match format {
                ExportFormat::Json => amb_rig::export::Format::Json,
                ExportFormat::Rust => amb_rig::export::Format::Rust,
                ExportFormat::RustF32 => amb_rig::export::Format::RustF32,
                ExportFormat::Bin => amb_rig::export::Format::Bin,
            };
            amb_rig::export::export(&cfg, format, &out)?;
            tracing::info!("wrote {}", out.display());
            Ok(())
        }),
        Command::Config => amb_rig::cli::emit(&RigConfig::default().to_commented_toml()),
        Command::Identify { data, config, json } => {
            load(&config).and_then(|cfg| amb_rig::cli::identify(&cfg, &data, json))
        }
        Command::Replay {
            data,
            config,
            out,
            force,
            json,
        } => load(&config).and_then(|cfg| amb_rig::cli::replay(&cfg, &data, &out, force, json)),
        Command::Sweep {
            scenario,
            runs,
            seed,
            threads,
            config,
            json,
            out,
            force,
            time_budget,
        } => load(&config).and_then(|cfg| {
            let budget = Budget {
                seconds: time_budget,
                ..Budget::default()
            };
            // a thread count beyond the bound is a usage error
            amb_study::Study::threads(threads).map_err(|e| RigError::Usage(e.to_string()))?;
            amb_rig::cli::sweep(
                &cfg,
                &scenario,
                amb_rig::cli::SweepOptions {
                    runs,
                    seed,
                    threads,
                    budget,
                    force,
                },
                json,
                out.as_deref(),
            )
            .map(|v| {
                tripped = v == amb_rig::cli::Verdict::Tripped;
            })
        }),
        Command::List { json } => amb_rig::cli::list(json),
        Command::Run {
            name,
            config,
            backend,
            controller,
            runtime,
            seed,
            json,
            timing,
            out,
            force,
            time_budget,
        } => load(&config).map(|c| with_seed(c, seed)).and_then(|cfg| {
            let options = amb_rig::cli::RunOptions {
                runtime: runtime.map(|r| match r {
                    RuntimeArg::Std => amb_rig::controller::Runtime::Std,
                    RuntimeArg::Embedded => amb_rig::controller::Runtime::Embedded,
                    RuntimeArg::EmbeddedF32 => amb_rig::controller::Runtime::EmbeddedF32,
                }),
                timing,
                force,
                budget: Budget {
                    seconds: time_budget,
                    ..Budget::default()
                },
                backend: backend.map(|b| match b {
                    Backend::Fast => BackendKind::Fast,
                    Backend::Clarabel => BackendKind::Clarabel,
                }),
                controller: controller.map(|c| match c {
                    Controller::OfMpc => ControllerKind::OfMpc,
                    Controller::Mpc => ControllerKind::Mpc,
                    Controller::Nonlinear => ControllerKind::Nonlinear,
                }),
            };
            amb_rig::cli::run(&cfg, &name, options, json, out.as_deref()).map(|v| {
                tripped = v == amb_rig::cli::Verdict::Tripped;
            })
        }),
        Command::Campbell {
            config,
            bearing_stiffness,
            speeds_rpm,
            modes,
            json,
            out,
            force,
        } => load(&config).and_then(|cfg| {
            let options = amb_analysis::campbell::CampbellOptions {
                bearing_stiffness,
                speeds_rpm: speeds_rpm.unwrap_or_else(|| {
                    amb_analysis::campbell::CampbellOptions::default_speeds(
                        cfg.rotor.runup_speed_rpm,
                    )
                }),
                modes,
            };
            // the flags' ranges are usage errors
            options
                .validate()
                .map_err(|e| RigError::Usage(e.to_string()))?;
            amb_rig::cli::campbell(&cfg, &options, json, out.as_deref(), force)
        }),
        Command::Analyse {
            config,
            out,
            json,
            force,
        } => load(&config).and_then(|cfg| amb_rig::cli::analyse(&cfg, out.as_deref(), json, force)),
        Command::Certify {
            config,
            region,
            plot_axes,
            validate,
            time_budget,
            out,
            force,
            json,
        } => load(&config).and_then(|cfg| {
            amb_rig::cli::certify(
                &cfg,
                region.as_deref(),
                plot_axes.as_deref(),
                validate,
                time_budget,
                out.as_deref(),
                force,
                json,
            )
        }),
        Command::Sil {
            scenario,
            run,
            duration,
            config,
            clock,
            control,
            server,
            out,
            force,
            json,
        } => load(&config).and_then(|cfg| {
            amb_rig::sil_commands::sil(
                &cfg,
                amb_rig::sil_commands::RunPick {
                    scenario: &scenario,
                    run: run.as_deref(),
                    duration,
                },
                &loop_settings(&clock, Some(&control), Some(&server))?,
                amb_rig::sil_commands::Output {
                    out: out.as_deref(),
                    force,
                    json,
                },
            )
            .map(|v| tripped = v == amb_rig::cli::Verdict::Tripped)
        }),
        Command::PlantServer {
            scenario,
            run,
            listen,
            duration,
            config,
            clock,
            server,
            start_landed,
            out,
            force,
            json,
        } => load(&config).and_then(|cfg| {
            let mut settings = loop_settings(&clock, None, Some(&server))?;
            settings.plant_starts_landed = start_landed;
            amb_rig::sil_commands::plant_server(
                &cfg,
                amb_rig::sil_commands::RunPick {
                    scenario: &scenario,
                    run: run.as_deref(),
                    duration,
                },
                listen,
                &settings,
                amb_rig::sil_commands::Output {
                    out: out.as_deref(),
                    force,
                    json,
                },
            )
            .map(|v| tripped = v == amb_rig::cli::Verdict::Tripped)
        }),
        Command::Rt {
            connect,
            design,
            duration,
            config,
            clock,
            control,
            out,
            force,
            json,
        } => load(&config).and_then(|cfg| {
            amb_rig::sil_commands::rt(
                &cfg,
                connect,
                &design,
                duration,
                &loop_settings(&clock, Some(&control), None)?,
                amb_rig::sil_commands::Output {
                    out: out.as_deref(),
                    force,
                    json,
                },
            )
            .map(|v| tripped = v == amb_rig::cli::Verdict::Tripped)
        }),
        Command::Reproduce {
            out,
            config,
            force,
            time_budget,
            seed,
            json,
        } => load(&config).map(|c| with_seed(c, seed)).and_then(|cfg| {
            let budget = Budget {
                seconds: time_budget,
                ..Budget::default()
            };
            amb_rig::cli::reproduce(&cfg, &out, force, &budget, json)
        }),
    };
    match result {
        Ok(()) if tripped => ExitCode::from(3),
        Ok(()) => ExitCode::SUCCESS,
        // the reader of our output went away: nothing to report
        Err(RigError::ClosedPipe) => ExitCode::SUCCESS,
        Err(e @ RigError::Usage(_)) => {
            eprintln!("error: {e}\n\nFor more information, try '--help'.");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn design(cfg: &RigConfig, ts: Option<f64>, json: bool) -> Result<(), RigError> {
    use amb_rig::output::tables::{is_paper_config, Tables};
    let ts = ts.unwrap_or(cfg.controller.ts);
    // --ts goes through the configuration's checks (a multiple of the
    // plant period), as controller.ts in a file does
    let mut checked = cfg.clone();
    checked.controller.ts = ts;
    checked.validate()?;
    if json {
        return amb_rig::cli::emit_json(&amb_rig::output::tables::design_json(cfg, ts)?);
    }
    let report = amb_rig::design::compute(cfg, ts)?;
    // the paper's Tables 2-3 are at 1 ms; beside them when this is the
    // paper's configuration at that rate
    let paper = (is_paper_config(cfg) && ts == 1e-3)
        .then(|| Tables::compute(cfg))
        .transpose()?;
    let mut text = amb_rig::design::render_table(&report);
    match &paper {
        Some(t) => {
            text.push_str("\nThe paper's Tables 2-3 beside this design:\n\n");
            text.push_str(&t.markdown());
        }
        None if is_paper_config(cfg) => text.push_str(
            "\nThe paper's Tables 2-3 hold at Ts = 1 ms: `amb-rig design --ts 0.001` prints them beside the design.\n",
        ),
        None => {}
    }
    amb_rig::cli::emit(&text)
}
