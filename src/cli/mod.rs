//! Subcommands, one file each. Exit codes: 0 ok, 1 a run failed, 2 bad input.

mod curve;
mod run;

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
    // The help text is the doc comment of `CurveArgs`.
    Curve(curve::CurveArgs),
    Run(run::RunArgs),
}

/// Run the chosen subcommand and return the process exit code.
pub fn dispatch(cli: Cli) -> i32 {
    match cli.command {
        Command::Curve(args) => curve::run(&args),
        Command::Run(args) => run::run(&args),
    }
}

/// Exit code: success.
pub const EXIT_OK: i32 = 0;
/// Exit code: a run failed (went unstable).
pub const EXIT_FAILED: i32 = 1;
/// Exit code: bad input (file, value or flag).
pub const EXIT_BAD_INPUT: i32 = 2;

/// A progress bar over simulated time `end` (s), counted in ns.
pub fn progress_bar(end: f64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new((end * 1e9) as u64);
    let style = indicatif::ProgressStyle::with_template(
        "{bar:40} {msg} simulated {pos}/{len} ns  [{elapsed_precise} elapsed, ETA {eta}]",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}
