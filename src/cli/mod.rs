//! Subcommands, one file each. Exit codes: 0 ok, 1 a run failed, 2 bad input.

mod analyze;
mod curve;

use clap::{Parser, Subcommand};

/// Simulate, sweep and calibrate Split-Hopkinson-Pressure-Bar experiments with an explicit
/// 3D material point method (CPDI1, finite J2 plasticity, rigid-plane contact).
///
/// All quantities are SI: m, s, kg, Pa, N.
#[derive(Parser, Debug)]
#[command(name = "shpb-study", version, about, long_about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Bar gauge signals to a stress–strain curve (Savitzky–Golay, Eq. 8).
    Analyze(analyze::Args),
    // The help text is the doc comment of `CurveArgs`.
    Curve(curve::CurveArgs),
}

/// Run the chosen subcommand and return the process exit code.
pub fn dispatch(cli: Cli) -> i32 {
    match cli.command {
        Command::Analyze(args) => analyze::run(&args),
        Command::Curve(args) => curve::run(&args),
    }
}
