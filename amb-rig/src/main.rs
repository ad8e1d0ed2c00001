//! The `amb-rig` command line.

use std::process::ExitCode;

use amb_rig::design::DesignReport;
use amb_rig::reference::{ReferenceDesign, PAPER_TS};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "amb-rig",
    version,
    about = "The paper's 1-DOF AMB rig: design, simulate, reproduce"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print the design of the reference configuration: discrete model,
    /// Riccati P and LQ gain K (eq 18), rank of eq (12), Kalman gain L.
    Design {
        /// Controller sample time \[s\] (default: the paper's 5 kHz).
        #[arg(long, default_value_t = PAPER_TS, value_parser = parse_ts, allow_negative_numbers = true)]
        ts: f64,
        /// Print one JSON object instead of a table.
        #[arg(long)]
        json: bool,
    },
}

fn parse_ts(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .parse()
        .map_err(|_| format!("'{s}' is not a number (seconds, e.g. 0.0002)"))?;
    if !(v.is_finite() && v > 0.0) {
        return Err(format!("the sample time must be finite and > 0 s, got {v}"));
    }
    Ok(v)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Design { ts, json } => {
            let design = ReferenceDesign {
                ts,
                ..ReferenceDesign::default()
            };
            match DesignReport::compute(&design) {
                Ok(report) => {
                    if json {
                        match serde_json::to_string(&report) {
                            Ok(s) => println!("{s}"),
                            Err(e) => {
                                eprintln!("error: cannot serialise the report: {e}");
                                return ExitCode::FAILURE;
                            }
                        }
                    } else {
                        print!("{}", amb_rig::design::render_table(&report));
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
    }
}
