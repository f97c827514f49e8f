//! Subcommands, one file each. Exit codes: 0 ok, 1 a run failed, 2 bad input.

mod sweep;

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
    /// Run a parameter study (a TOML or YAML study file); see `sweep --help`.
    Sweep(sweep::SweepArgs),
}

/// Run the chosen subcommand and return the process exit code.
pub fn dispatch(cli: Cli) -> i32 {
    match cli.command {
        Command::Sweep(args) => sweep::sweep(&args, &sweep::SolverRunner),
    }
}
