//! A study as a SLURM job array: one array task per expanded case (`shpb-study run-case`), then
//! a gather job (`shpb-study gather`) that runs once every task has succeeded (`afterok`). A fit
//! through the model submits each round of its runs as one job array too ([`write_round`],
//! [`submit_and_wait`]): task `i` runs `shpb-study run` on the case file in row `i`'s folder.
//!
//! Each task writes only its own case folder, so a file system shared by the nodes is all the
//! scheme needs. This module writes the plan (case list and sbatch scripts) and submits it;
//! the tasks themselves use [`super::run_one`] and [`super::gather`], the very code of the local
//! sweep, or `shpb-study run`, the very code the local engine's runner calls.

use super::expand::{plain, StudyCase};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus};

/// A plan that cannot be written or submitted.
#[derive(Debug, thiserror::Error)]
pub enum SlurmError {
    /// A flag value SLURM would reject, or that would break the script.
    #[error("{flag}: {message}")]
    BadOption {
        /// The flag, e.g. `--time`.
        flag: &'static str,
        /// What is wrong.
        message: String,
    },
    /// A path that cannot be written into an sbatch directive.
    #[error("{path}: cannot be used in an sbatch script ({reason})")]
    BadPath {
        /// The path.
        path: PathBuf,
        /// Why.
        reason: &'static str,
    },
    /// A file of the plan could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// sbatch could not be started or refused the job.
    #[error("sbatch {script}: {message}")]
    Submit {
        /// The script being submitted.
        script: PathBuf,
        /// sbatch's complaint, or why it could not run.
        message: String,
    },
}

/// The resources and throttling of the job array.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SlurmOptions {
    /// `--partition`; `None` = the cluster's default partition.
    pub partition: Option<String>,
    /// `--time` limit per task, `[D-]HH:MM:SS`; `None` = the partition's default.
    pub time: Option<String>,
    /// `--cpus-per-task`: threads inside each case.
    pub cpus_per_task: usize,
    /// At most this many tasks at once (`%K` of `--array`); `None` = no limit.
    pub array_limit: Option<usize>,
}

impl SlurmOptions {
    /// Check every value before anything is written.
    pub fn check(&self) -> Result<(), SlurmError> {
        let bad = |flag, message: &str| SlurmError::BadOption { flag, message: message.into() };
        if self.cpus_per_task == 0 {
            return Err(bad("--cpus-per-task", "must be at least 1"));
        }
        if self.array_limit == Some(0) {
            return Err(bad("--array-limit", "must be at least 1"));
        }
        if let Some(p) = &self.partition {
            let ok =
                !p.is_empty() && p.chars().all(|c| c.is_ascii_alphanumeric() || "_-.,".contains(c));
            if !ok {
                return Err(bad("--partition", &format!("'{p}' is not a partition name")));
            }
        }
        if let Some(t) = &self.time {
            if !is_time_limit(t) {
                return Err(bad("--time", &format!("'{t}' is not [D-]HH:MM:SS")));
            }
        }
        Ok(())
    }
}

/// `[D-]HH:MM:SS` (hours of any length, minutes and seconds two digits below 60).
fn is_time_limit(t: &str) -> bool {
    let hms = match t.split_once('-') {
        Some((days, rest)) if is_digits(days) => rest,
        Some(_) => return false,
        None => t,
    };
    let parts: Vec<&str> = hms.split(':').collect();
    let minutes_seconds = |p: &&str| p.len() == 2 && is_digits(p) && *p < "60";
    parts.len() == 3 && is_digits(parts[0]) && parts[1..].iter().all(minutes_seconds)
}

fn is_digits(s: &str) -> bool {
    !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit())
}

/// Everything a plan refers to, all absolute so the jobs run from anywhere.
#[derive(Clone, Debug)]
pub struct PlanInputs<'a> {
    /// The study's name (job names).
    pub name: &'a str,
    /// The study file.
    pub study: PathBuf,
    /// The study's output folder (`results/<name>`).
    pub out_dir: PathBuf,
    /// The shpb-study executable the tasks run.
    pub exe: PathBuf,
    /// The expanded cases, in array-index order.
    pub cases: &'a [StudyCase],
}

/// The files of a written plan, in `<out_dir>/slurm/`.
#[derive(Clone, Debug)]
pub struct SlurmPlan {
    /// The folder of the plan, `<out_dir>/slurm/`.
    pub dir: PathBuf,
    /// `cases.tsv`: index, case_id, overrides.
    pub cases: PathBuf,
    /// `array.sbatch`: the job array, one task per case.
    pub array_script: PathBuf,
    /// `gather.sbatch`: rebuilds the tables once the array has succeeded.
    pub gather_script: PathBuf,
    /// `logs/`: one log file per task and one for the gather job.
    pub logs: PathBuf,
}

/// The folder of the plan under the study's output folder.
pub fn plan_dir(out_dir: &Path) -> PathBuf {
    out_dir.join("slurm")
}

/// The case list: a header line, then `index<TAB>case_id<TAB>overrides` per case, the
/// overrides as `path=value` joined by `, ` (the local sweep's label).
pub fn cases_tsv(cases: &[StudyCase]) -> String {
    let mut text = String::from("index\tcase_id\toverrides\n");
    for (i, c) in cases.iter().enumerate() {
        let overrides: Vec<String> =
            c.params.iter().map(|(p, v)| format!("{p}={}", plain(v))).collect();
        text += &format!("{i}\t{}\t{}\n", c.id, overrides.join(", "));
    }
    text
}

/// The case id at `index` in a case list written by [`cases_tsv`], if there is one.
pub fn case_id_at(tsv: &str, index: usize) -> Option<&str> {
    tsv.lines().skip(1).find_map(|line| {
        let mut fields = line.split('\t');
        let i = fields.next()?.parse::<usize>().ok()?;
        (i == index).then(|| fields.next()).flatten()
    })
}

/// The sbatch script of the job array: task `i` runs case `i` of the expansion.
pub fn array_script(p: &PlanInputs, opts: &SlurmOptions) -> Result<String, SlurmError> {
    let last = p.cases.len().saturating_sub(1);
    let limit = opts.array_limit.map_or(String::new(), |k| format!("%{k}"));
    let logs = plan_dir(&p.out_dir).join("logs");
    let mut s = header(&study_line(p), p.name, "cases");
    s += &format!("#SBATCH --array=0-{last}{limit}\n");
    s += &format!("#SBATCH --cpus-per-task={}\n", opts.cpus_per_task);
    s += &resource_lines(&p.out_dir, opts, &logs.join("case-%a.out"))?;
    s += &format!(
        "exec {} run-case {} --output {} --index \"$SLURM_ARRAY_TASK_ID\"\n",
        sh_quote(&p.exe)?,
        sh_quote(&p.study)?,
        sh_quote(&p.out_dir)?
    );
    Ok(s)
}

/// The sbatch script of the gather job (submitted with `--dependency=afterok:<array job>`).
pub fn gather_script(p: &PlanInputs, opts: &SlurmOptions) -> Result<String, SlurmError> {
    let logs = plan_dir(&p.out_dir).join("logs");
    let mut s = header(&study_line(p), p.name, "gather");
    s += "#SBATCH --cpus-per-task=1\n";
    s += &resource_lines(&p.out_dir, opts, &logs.join("gather.out"))?;
    s += &format!(
        "exec {} gather {} --output {}\n",
        sh_quote(&p.exe)?,
        sh_quote(&p.study)?,
        sh_quote(&p.out_dir)?
    );
    Ok(s)
}

/// The comment line of a study's scripts.
fn study_line(p: &PlanInputs) -> String {
    format!(
        "shpb-study study '{}': {} cases, written by `shpb-study sweep --slurm`.",
        job_name(p.name),
        p.cases.len()
    )
}

/// The shebang, the comment `line` and the job name `shpb-<name>-<part>`.
fn header(line: &str, name: &str, part: &str) -> String {
    format!("#!/bin/bash\n# {line}\n#SBATCH --job-name=shpb-{}-{part}\n", job_name(name))
}

/// The name as SLURM shows it: letters, digits, `-`, `_` and `.` only.
fn job_name(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' })
        .collect()
}

/// The directives every script shares: partition, time, log file, working folder `chdir`.
fn resource_lines(chdir: &Path, opts: &SlurmOptions, log: &Path) -> Result<String, SlurmError> {
    let mut s = String::new();
    if let Some(partition) = &opts.partition {
        s += &format!("#SBATCH --partition={partition}\n");
    }
    if let Some(time) = &opts.time {
        s += &format!("#SBATCH --time={time}\n");
    }
    s += &format!("#SBATCH --output={}\n", directive_path(log)?);
    s += &format!("#SBATCH --chdir={}\n", directive_path(chdir)?);
    s += "set -euo pipefail\n";
    Ok(s)
}

/// A path in an `#SBATCH` line: double-quoted, so no `"` and no line break in it.
fn directive_path(path: &Path) -> Result<String, SlurmError> {
    let text = utf8(path)?;
    if text.contains(['"', '\n', '\r']) {
        return Err(SlurmError::BadPath { path: path.into(), reason: "a quote or line break" });
    }
    Ok(format!("\"{text}\""))
}

/// A path as one shell word (single-quoted).
fn sh_quote(path: &Path) -> Result<String, SlurmError> {
    Ok(format!("'{}'", utf8(path)?.replace('\'', r"'\''")))
}

fn utf8(path: &Path) -> Result<&str, SlurmError> {
    path.to_str().ok_or(SlurmError::BadPath { path: path.into(), reason: "not UTF-8" })
}

/// Write the plan into `<out_dir>/slurm/` (case list, both scripts, the log folder).
pub fn write_plan(p: &PlanInputs, opts: &SlurmOptions) -> Result<SlurmPlan, SlurmError> {
    opts.check()?;
    let dir = plan_dir(&p.out_dir);
    let plan = SlurmPlan {
        dir: dir.clone(),
        cases: dir.join("cases.tsv"),
        array_script: dir.join("array.sbatch"),
        gather_script: dir.join("gather.sbatch"),
        logs: dir.join("logs"),
    };
    let files = [
        (&plan.cases, cases_tsv(p.cases)),
        (&plan.array_script, array_script(p, opts)?),
        (&plan.gather_script, gather_script(p, opts)?),
    ];
    write_files(&plan.logs, files)?;
    Ok(plan)
}

/// Create the folder `logs` (and its parents), then write each file atomically.
fn write_files<const N: usize>(
    logs: &Path,
    files: [(&PathBuf, String); N],
) -> Result<(), SlurmError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SlurmError::Io { path, source }
    };
    std::fs::create_dir_all(logs).map_err(io(logs))?;
    for (path, text) in files {
        crate::output::atomic_write(path, text.as_bytes()).map_err(io(path))?;
    }
    Ok(())
}

/// The ids of a submitted plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SubmittedJobs {
    /// The job array.
    pub array: u64,
    /// The gather job, which waits for the array (`afterok`).
    pub gather: u64,
}

/// Submit the array, then the gather job depending on it.
pub fn submit(plan: &SlurmPlan) -> Result<SubmittedJobs, SlurmError> {
    let array = sbatch(&plan.array_script, &[])?;
    let dependency = format!("--dependency=afterok:{array}");
    let gather = sbatch(&plan.gather_script, &[&dependency])?;
    Ok(SubmittedJobs { array, gather })
}

/// Run `sbatch --parsable [extra] script` and return the job id.
fn sbatch(script: &Path, extra: &[&str]) -> Result<u64, SlurmError> {
    let (job, status) = sbatch_status(script, extra)?;
    match status.success() {
        true => Ok(job),
        false => Err(SlurmError::Submit { script: script.into(), message: status.to_string() }),
    }
}

/// Run `sbatch --parsable [extra] script`: the job id and sbatch's exit status (with `--wait`,
/// the highest exit code of the job's tasks); an error if sbatch did not start or submitted
/// nothing.
fn sbatch_status(script: &Path, extra: &[&str]) -> Result<(u64, ExitStatus), SlurmError> {
    let err = |message: String| SlurmError::Submit { script: script.into(), message };
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(extra)
        .arg(script)
        .output()
        .map_err(|e| err(format!("cannot run sbatch: {e}")))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    match parse_job_id(&stdout) {
        Some(job) => Ok((job, out.status)),
        None if !out.status.success() => {
            let stderr = String::from_utf8_lossy(&out.stderr);
            Err(err(format!("{} ({})", stderr.trim(), out.status)))
        }
        None => Err(err(format!("no job id in its output '{}'", stdout.trim()))),
    }
}

/// The job id in sbatch's answer: `--parsable` prints `N` or `N;cluster`, plain sbatch prints
/// `Submitted batch job N`.
pub fn parse_job_id(stdout: &str) -> Option<u64> {
    let line = stdout.lines().map(str::trim).rfind(|l| !l.is_empty())?;
    let word = line.rsplit(' ').next()?;
    word.split(';').next()?.parse().ok()
}

/// One round of the runs of a fit through the model, as one job array.
#[derive(Clone, Debug)]
pub struct RoundInputs<'a> {
    /// The fit's name (job names).
    pub name: &'a str,
    /// The round's number (file names).
    pub round: usize,
    /// The folder of the rounds' lists, scripts and logs.
    pub plan_dir: PathBuf,
    /// The runs' folder: case `id` runs in `<runs_dir>/cases/<id>/`, whose `case.toml` is
    /// written.
    pub runs_dir: PathBuf,
    /// The shpb-study executable the tasks run.
    pub exe: PathBuf,
    /// The cases of the round, in array-index order.
    pub cases: &'a [StudyCase],
}

/// The files of a written round, in its `plan_dir`.
#[derive(Clone, Debug)]
pub struct RoundPlan {
    /// `round-NNNN.tsv`: index, case_id, overrides.
    pub cases: PathBuf,
    /// `round-NNNN.sbatch`: the job array, one task per case.
    pub script: PathBuf,
    /// `logs/`: `round-NNNN-<i>.out` per task.
    pub logs: PathBuf,
}

/// The sbatch script of a round: task `i` runs `shpb-study run` on the case of row `i` of the
/// round's list in its own folder, with `RAYON_NUM_THREADS` = its CPUs.
pub fn round_script(
    p: &RoundInputs,
    opts: &SlurmOptions,
    list: &Path,
) -> Result<String, SlurmError> {
    let last = p.cases.len().saturating_sub(1);
    let limit = opts.array_limit.map_or(String::new(), |k| format!("%{k}"));
    let part = format!("round-{:04}", p.round);
    let line = format!(
        "shpb-study fit '{}': round {}, {} runs, written by `shpb-study calibrate --slurm`.",
        job_name(p.name),
        p.round,
        p.cases.len()
    );
    let cases = sh_quote(&p.runs_dir.join("cases"))?;
    let mut s = header(&line, p.name, &part);
    s += &format!("#SBATCH --array=0-{last}{limit}\n");
    s += &format!("#SBATCH --cpus-per-task={}\n", opts.cpus_per_task);
    s += &resource_lines(
        &p.runs_dir,
        opts,
        &p.plan_dir.join("logs").join(format!("{part}-%a.out")),
    )?;
    s += &format!(
        "id=$(awk -F'\\t' -v i=\"$SLURM_ARRAY_TASK_ID\" 'NR > 1 && $1 == i {{ print $2 }}' {})\n",
        sh_quote(list)?
    );
    s += "[ -n \"$id\" ] || { echo \"no case at index $SLURM_ARRAY_TASK_ID\" >&2; exit 2; }\n";
    s += &format!("export RAYON_NUM_THREADS={}\n", opts.cpus_per_task);
    s += &format!(
        "exec {} run {cases}/\"$id\"/case.toml --output {cases}/\"$id\"\n",
        sh_quote(&p.exe)?
    );
    Ok(s)
}

/// Write the round's list and script into its `plan_dir` (the case files are the caller's).
pub fn write_round(p: &RoundInputs, opts: &SlurmOptions) -> Result<RoundPlan, SlurmError> {
    opts.check()?;
    let stem = format!("round-{:04}", p.round);
    let plan = RoundPlan {
        cases: p.plan_dir.join(format!("{stem}.tsv")),
        script: p.plan_dir.join(format!("{stem}.sbatch")),
        logs: p.plan_dir.join("logs"),
    };
    let script = round_script(p, opts, &plan.cases)?;
    write_files(&plan.logs, [(&plan.cases, cases_tsv(p.cases)), (&plan.script, script)])?;
    Ok(plan)
}

/// A job array that has ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EndedJob {
    /// Its id.
    pub job: u64,
    /// Whether every task exited 0.
    pub all_ok: bool,
}

/// Submit the round's array and wait until every task has ended (`sbatch --wait`). A task that
/// failed is no error here: its case folder says what happened.
pub fn submit_and_wait(plan: &RoundPlan) -> Result<EndedJob, SlurmError> {
    let (job, status) = sbatch_status(&plan.script, &["--wait"])?;
    Ok(EndedJob { job, all_ok: status.success() })
}
