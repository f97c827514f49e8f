//! The `--slurm` flags of `shpb-study sweep` (the study as a SLURM job array plus a gather job)
//! and of `shpb-study calibrate --model/--campaign` (each round of the fit's runs as a job array).

use super::{bad, failed, CliResult};
use clap::Args;
use shpb_study::calibrate::model_fit::executor::SlurmExecutor;
use shpb_study::study::slurm::{submit, write_plan, PlanInputs, SlurmOptions, SlurmPlan};
use shpb_study::study::{StudyCase, StudySpec};
use std::path::Path;

/// The resources of every task (each flag needs `--slurm`).
#[derive(Args, Debug)]
pub struct SlurmResources {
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
}

impl SlurmResources {
    /// The options of the job arrays (checked where they are used).
    fn options(&self) -> SlurmOptions {
        SlurmOptions {
            partition: self.partition.clone(),
            time: self.time.clone(),
            cpus_per_task: self.cpus_per_task,
            array_limit: self.array_limit,
        }
    }
}

/// Flags of `sweep` for running the study on a SLURM cluster.
#[derive(Args, Debug)]
pub struct SlurmArgs {
    /// Run on SLURM: write results/<name>/slurm/ (cases.tsv, array.sbatch, gather.sbatch) and
    /// submit a job array, one task per case, plus a gather job that runs after it (afterok).
    #[arg(long, conflicts_with_all = ["force", "jobs"])]
    slurm: bool,
    #[command(flatten)]
    resources: SlurmResources,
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

/// Flags of a fit through the model for running its runs on a SLURM cluster.
#[derive(Args, Debug)]
pub struct FitSlurmArgs {
    /// Run on SLURM: each round of the fit's runs (those of one gradient, of one line-search
    /// step) is one job array, one task per run (`shpb-study run` on its case file in
    /// DIR/evals/cases/<case_id>/), submitted with `sbatch --wait`; the fit goes on when the
    /// array has ended. Round lists, scripts and logs in DIR/evals/slurm/. Not with -j.
    #[arg(long, conflicts_with = "jobs")]
    slurm: bool,
    #[command(flatten)]
    resources: SlurmResources,
}

impl FitSlurmArgs {
    /// True if `--slurm` was given.
    pub fn enabled(&self) -> bool {
        self.slurm
    }

    /// The executor of a fit named `name` on SLURM, its options checked (bad input), if
    /// `--slurm` was given.
    pub fn executor(&self, name: &str) -> CliResult<Option<SlurmExecutor>> {
        if !self.slurm {
            return Ok(None);
        }
        let exe = std::env::current_exe()
            .map_err(|e| failed(format!("cannot locate this executable: {e}")))?;
        SlurmExecutor::new(self.resources.options(), exe, name).map(Some).map_err(bad)
    }
}

/// Write the plan for `cases` into `out_dir/slurm/`, submit it unless `--no-submit`, print the
/// job ids (or the commands to submit by hand).
pub fn sweep_on_slurm(
    study: &Path,
    spec: &StudySpec,
    cases: &[StudyCase],
    out_dir: &Path,
    args: &SlurmArgs,
) -> CliResult {
    let opts = args.resources.options();
    let inputs = plan_inputs(study, spec, cases, out_dir)?;
    let plan = write_plan(&inputs, &opts).map_err(bad)?;
    println!("{}: {} cases; SLURM scripts in {}", spec.name, cases.len(), plan.dir.display());
    if args.no_submit {
        print_by_hand(&plan);
        return Ok(());
    }
    let jobs = submit(&plan).map_err(failed)?;
    println!(
        "submitted array job {} ({} tasks) and gather job {} (afterok:{})",
        jobs.array,
        cases.len(),
        jobs.gather,
        jobs.array
    );
    println!("results in {} once job {} has run", inputs.out_dir.display(), jobs.gather);
    Ok(())
}

fn plan_inputs<'a>(
    study: &Path,
    spec: &'a StudySpec,
    cases: &'a [StudyCase],
    out_dir: &Path,
) -> CliResult<PlanInputs<'a>> {
    let absolute =
        |p: &Path| std::path::absolute(p).map_err(|e| bad(format!("{}: {e}", p.display())));
    let exe = std::env::current_exe()
        .map_err(|e| failed(format!("cannot locate this executable: {e}")))?;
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
