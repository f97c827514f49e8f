//! `shpb-study gather`: rebuild a study's tables and plots from its case folders.

use super::sweep::{load, out_dir};
use super::{EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK};
use clap::Args;
use shpb_study::study::gather;
use std::path::PathBuf;

/// Rebuild summary.csv, summary.parquet, histories.parquet and the plots of a study from its
/// case folders, with the same code as a local `sweep`; a case without a summary.json is listed
/// as missing.
///
/// This is the job that `sweep --slurm` runs after the array. Exit codes: 0 every case is ok,
/// 1 some case failed or is missing (or a table could not be written), 2 bad study file.
#[derive(Args, Debug)]
pub struct GatherArgs {
    /// The study file (.toml, .yaml or .yml).
    study: PathBuf,
    /// The study's output folder [default: results/<study name>].
    #[arg(short = 'o', long = "output")]
    output: Option<PathBuf>,
}

/// Run the subcommand; returns the exit code.
pub fn run(args: &GatherArgs) -> i32 {
    let (spec, cases) = match load(&args.study) {
        Ok(loaded) => loaded,
        Err(message) => {
            eprintln!("error: {message}");
            return EXIT_BAD_INPUT;
        }
    };
    let out_dir = out_dir(&spec, args.output.as_deref());
    match gather(&cases, &out_dir) {
        Ok(not_ok) => {
            println!(
                "{}: {} cases, {} ok, {not_ok} failed or missing; tables in {}",
                spec.name,
                cases.len(),
                cases.len() - not_ok,
                out_dir.display()
            );
            if not_ok > 0 {
                EXIT_FAILED
            } else {
                EXIT_OK
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_FAILED
        }
    }
}
