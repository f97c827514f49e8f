//! The `--slurm` flags of `shpb-study sweep`: the study as a SLURM job array plus a gather job.

use super::{EXIT_BAD_INPUT, EXIT_FAILED, EXIT_OK};
use clap::Args;
use shpb_study::study::slurm::{submit, write_plan, PlanInputs, SlurmOptions, SlurmPlan};
use shpb_study::study::{StudyCase, StudySpec};
use std::path::Path;

/// Flags of `sweep` for running the study on a SLURM cluster.
#[derive(Args, Debug)]
pub struct SlurmArgs {
    /// Run on SLURM: write results/<name>/slurm/ (cases.tsv, array.sbatch, gather.sbatch) and
    /// submit a job array, one task per case, plus a gather job that runs after it (afterok).
    #[arg(long, conflicts_with_all = ["force", "jobs"])]
    slurm: bool,
    /// SLURM partition [default: the cluster's default].
    #[arg(long, requires = "slurm")]
    partition: Option<String>,
    /// Time limit of each task, [D-]HH:MM:SS [default: the partition's].
    #[arg(long, requires = "slurm", value_name = "HH:MM:SS")]
    time: Option<String>,
    /// CPUs (threads) per task.
    #[arg(long, requires = "slurm", default_value_t = 1)]
    cpus_per_task: usize,
    /// At most K tasks at once [default: no limit].
    #[arg(long, requires = "slurm", value_name = "K")]
    array_limit: Option<usize>,
    /// Write the scripts but do not submit them.
    #[arg(long, requires = "slurm")]
    no_submit: bool,
}

impl SlurmArgs {
    /// True if `--slurm` was given.
    pub fn enabled(&self) -> bool {
        self.slurm
    }
}

/// Write the plan for `cases` into `out_dir/slurm/`, submit it unless `--no-submit`, print the
/// job ids (or the commands to submit by hand); returns the exit code.
pub fn sweep_on_slurm(
    study: &Path,
    spec: &StudySpec,
    cases: &[StudyCase],
    out_dir: &Path,
    args: &SlurmArgs,
) -> i32 {
    let opts = SlurmOptions {
        partition: args.partition.clone(),
        time: args.time.clone(),
        cpus_per_task: args.cpus_per_task,
        array_limit: args.array_limit,
    };
    let inputs = match plan_inputs(study, spec, cases, out_dir) {
        Ok(p) => p,
        Err(message) => {
            eprintln!("error: {message}");
            return EXIT_BAD_INPUT;
        }
    };
    let plan = match write_plan(&inputs, &opts) {
        Ok(plan) => plan,
        Err(e) => {
            eprintln!("error: {e}");
            return EXIT_BAD_INPUT;
        }
    };
    println!("{}: {} cases; SLURM scripts in {}", spec.name, cases.len(), plan.dir.display());
    if args.no_submit {
        print_by_hand(&plan);
        return EXIT_OK;
    }
    match submit(&plan) {
        Ok(jobs) => {
            println!(
                "submitted array job {} ({} tasks) and gather job {} (afterok:{})",
                jobs.array,
                cases.len(),
                jobs.gather,
                jobs.array
            );
            println!("results in {} once job {} has run", inputs.out_dir.display(), jobs.gather);
            EXIT_OK
        }
        Err(e) => {
            eprintln!("error: {e}");
            EXIT_FAILED
        }
    }
}

/// Absolute paths of the study, output folder and this executable, for jobs run elsewhere.
fn plan_inputs<'a>(
    study: &Path,
    spec: &'a StudySpec,
    cases: &'a [StudyCase],
    out_dir: &Path,
) -> Result<PlanInputs<'a>, String> {
    let absolute = |p: &Path| std::path::absolute(p).map_err(|e| format!("{}: {e}", p.display()));
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate this executable: {e}"))?;
    Ok(PlanInputs {
        name: &spec.name,
        study: absolute(study)?,
        out_dir: absolute(out_dir)?,
        exe,
        cases,
    })
}

fn print_by_hand(plan: &SlurmPlan) {
    println!("not submitted; to submit by hand:");
    println!("  array=$(sbatch --parsable {})", plan.array_script.display());
    println!("  sbatch --dependency=afterok:${{array%%;*}} {}", plan.gather_script.display());
}
