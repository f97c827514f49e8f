//! Where the runs of a fit through the model are simulated, chosen once when the fit is set up:
//! in this process by the study engine ([`run_cases`], parallel batches), or on a SLURM cluster,
//! each round of runs as one job array whose task `i` runs `shpb-study run` on the case file of
//! run `i` ([`crate::study::slurm::write_round`]). Both leave the same folders,
//! `<dir>/cases/<id>/` with case.toml, history.csv, signals.csv and summary.json, so the
//! finished-run check, the read-back and the resume of the evaluator are the same for both.

use std::path::{Path, PathBuf};

use crate::output::atomic_write;
use crate::shpb::{Case, Progress, RunSummary};
use crate::study::slurm::{submit_and_wait, write_round, RoundInputs, SlurmError, SlurmOptions};
use crate::study::store::CaseState;
use crate::study::StudyError;
use crate::study::{case_dir, record, run_cases, run_one, CaseRunner, RunOptions, StudyCase};

use super::ModelFitError;

/// How the runs of a fit are simulated.
pub enum Executor<'a> {
    /// In this process by `runner`, at most `jobs` at once (`None`: one per core).
    Local {
        /// Runs one case.
        runner: &'a dyn CaseRunner,
        /// Runs at once.
        jobs: Option<usize>,
    },
    /// Each round as one SLURM job array.
    Slurm(SlurmExecutor),
}

/// The SLURM executor: its options and the executable its tasks run.
pub struct SlurmExecutor {
    options: SlurmOptions,
    exe: PathBuf,
    name: String,
}

impl SlurmExecutor {
    /// Runs as job arrays named after `name`, each task `exe run CASE.toml --output DIR`
    /// with `options` (checked here, before anything runs).
    pub fn new(options: SlurmOptions, exe: PathBuf, name: &str) -> Result<Self, SlurmError> {
        options.check()?;
        Ok(Self { options, exe, name: name.to_string() })
    }

    /// Run `cases` (all unfinished) into `dir/cases/<id>/` as one job array of tasks with
    /// `threads` CPUs each; the lists, scripts and logs go to `dir/slurm/`.
    fn run_round(
        &self,
        cases: &[StudyCase],
        dir: &Path,
        threads: usize,
    ) -> Result<(), ModelFitError> {
        let runs_dir = std::path::absolute(dir).map_err(|e| io_error(dir, &e))?;
        for c in cases {
            write_case_file(&c.case, &case_dir(&runs_dir, c))?;
        }
        let plan_dir = runs_dir.join("slurm");
        let round = first_free_round(&plan_dir);
        let inputs = RoundInputs {
            name: &self.name,
            round,
            plan_dir,
            runs_dir,
            exe: self.exe.clone(),
            cases,
        };
        let options = SlurmOptions { cpus_per_task: threads, ..self.options.clone() };
        let plan = write_round(&inputs, &options).map_err(ModelFitError::Slurm)?;
        submit_and_wait(&plan).map_err(ModelFitError::Slurm)?;
        Ok(())
    }
}

/// The number after the highest `round-NNNN.sbatch` in `plan_dir` (0 if none): a resumed fit
/// keeps the scripts and logs of the rounds before it.
fn first_free_round(plan_dir: &Path) -> usize {
    let rounds = std::fs::read_dir(plan_dir).into_iter().flatten().flatten().filter_map(|e| {
        let name = e.file_name().into_string().ok()?;
        name.strip_prefix("round-")?.strip_suffix(".sbatch")?.parse::<usize>().ok()
    });
    rounds.max().map_or(0, |r| r + 1)
}

/// A fresh folder `dir` with the case file of `case` (its files by absolute paths), as the
/// local engine writes it.
fn write_case_file(case: &Case, dir: &Path) -> Result<(), ModelFitError> {
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(|e| io_error(dir, &e))?;
    }
    std::fs::create_dir_all(dir).map_err(|e| io_error(dir, &e))?;
    let mut case = case.clone();
    let here = std::env::current_dir().map_err(|e| io_error(dir, &e))?;
    case.resolve_paths(&here);
    let text = toml::to_string(&case).map_err(|e| io_error(dir, &e))?;
    let path = dir.join("case.toml");
    atomic_write(&path, text.as_bytes()).map_err(|e| io_error(&path, &e))
}

fn io_error(path: &Path, e: &dyn std::fmt::Display) -> ModelFitError {
    ModelFitError::Study(StudyError::Output { path: path.to_path_buf(), message: e.to_string() })
}

/// A runner that tells `ran` after every run of `inner`.
struct Notifying<'a> {
    inner: &'a dyn CaseRunner,
    ran: &'a (dyn Fn() + Sync),
}

impl CaseRunner for Notifying<'_> {
    fn run(&self, case: &Case, dir: &Path, observe: &(dyn Fn(Progress) + Sync)) -> RunSummary {
        let summary = self.inner.run(case, dir, observe);
        (self.ran)();
        summary
    }
}

impl Executor<'_> {
    /// Threads inside each run of a batch: the local engine's share of the cores for `jobs`
    /// at once, or the tasks' CPUs.
    pub fn threads(&self) -> usize {
        match self {
            Self::Local { jobs, .. } => {
                let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
                (cores / jobs.unwrap_or(cores).max(1)).max(1)
            }
            Self::Slurm(s) => s.options.cpus_per_task,
        }
    }

    /// Run every unfinished case of `cases` into `dir/cases/<id>/` (in parallel, or as one job
    /// array), with `threads` threads each (`None`: the executor's own share); `ran` hears
    /// after every run. Returns how many had finished before and were skipped.
    pub fn run(
        &self,
        cases: &[StudyCase],
        dir: &Path,
        threads: Option<usize>,
        ran: &(dyn Fn() + Sync),
    ) -> Result<usize, ModelFitError> {
        let finished = |c: &StudyCase| matches!(record(dir, c).state(), CaseState::Finished(_));
        match self {
            Self::Local { runner, jobs } => {
                let notifying = Notifying { inner: *runner, ran };
                let Some(threads) = threads else {
                    let opts = RunOptions { jobs: *jobs, force: false, progress: false };
                    return Ok(run_cases(cases, dir, &notifying, &opts)?.skipped);
                };
                let mut skipped = 0;
                for c in cases {
                    skipped += usize::from(!run_one(c, dir, &notifying, threads, false)?);
                }
                Ok(skipped)
            }
            Self::Slurm(slurm) => {
                let pending: Vec<StudyCase> =
                    cases.iter().filter(|c| !finished(c)).cloned().collect();
                if !pending.is_empty() {
                    slurm.run_round(&pending, dir, threads.unwrap_or(self.threads()))?;
                    pending.iter().for_each(|_| ran());
                }
                Ok(cases.len() - pending.len())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::case_id;

    #[test]
    fn a_written_case_file_reads_back_as_the_same_case() {
        let dir = std::env::temp_dir().join(format!("shpb-executor-case-{}", std::process::id()));
        let mut case = Case::default();
        case.material.yield_stress = (0.1 + 0.2) * 1e9; // Pa, not a short decimal
        case.contact.friction = 1.0 / 3.0;
        write_case_file(&case, &dir).unwrap();
        let back = Case::from_path(&dir.join("case.toml")).unwrap();
        assert_eq!(case_id(&back), case_id(&case));
        assert_eq!(back.material.yield_stress.to_bits(), case.material.yield_stress.to_bits());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn rounds_continue_after_the_highest_written_one() {
        let dir = std::env::temp_dir().join(format!("shpb-executor-rounds-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(first_free_round(&dir), 0);
        std::fs::create_dir_all(&dir).unwrap();
        for name in ["round-0000.sbatch", "round-0007.sbatch", "round-0009.tsv", "x.sbatch"] {
            std::fs::write(dir.join(name), "").unwrap();
        }
        assert_eq!(first_free_round(&dir), 8);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
