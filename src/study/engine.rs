//! Running a study: cases in parallel, each in its own folder, resumable, failures isolated.

use super::expand::StudyCase;
use super::plots::STUDY_PLOTS;
use super::report::{write_report, REPORT_FILE};
use super::store::{remove_tables, write_study_tables, CaseRecord, CaseState};
use super::{StudyError, StudySpec};
use crate::output::atomic_write;
use crate::shpb::summary::SUMMARY_FILE;
use crate::shpb::{Case, Progress, RunSummary};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Runs one case. The study engine never knows how a case is simulated; it only calls this.
pub trait CaseRunner: Sync {
    /// Run `case` with its outputs in the existing folder `dir`: write dir/history.csv (header
    /// [`crate::shpb::HISTORY_COLUMNS`]) and, last and atomically, dir/summary.json. Tell
    /// `observe` the progress now and then. Return the summary, with status ok, or failed and
    /// the reason in `error`. Runs inside a rayon pool sized for it.
    fn run(&self, case: &Case, dir: &Path, observe: &(dyn Fn(Progress) + Sync)) -> RunSummary;
}

/// How to run a study.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Cases at once; `None` = one per core. The cores are shared out: each case runs in its
    /// own rayon pool of max(1, cores / jobs) threads.
    pub jobs: Option<usize>,
    /// Redo cases that already have a summary.json.
    pub force: bool,
    /// Draw progress bars on stderr (hidden when stderr is not a terminal).
    pub progress: bool,
}

/// What a study run did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StudyReport {
    /// Cases in the study.
    pub total: usize,
    /// Cases run now.
    pub ran: usize,
    /// Cases skipped because they had finished before.
    pub skipped: usize,
    /// Cases whose summary says failed (run now or before).
    pub failed: usize,
    /// Concurrent cases used.
    pub jobs: usize,
    /// Threads inside each case.
    pub threads_per_case: usize,
}

/// The folder of a case under the study's output folder.
pub fn case_dir(out_dir: &Path, case: &StudyCase) -> PathBuf {
    out_dir.join("cases").join(&case.id)
}

/// A case is finished iff its folder holds a summary.json (the runner writes it last,
/// atomically) that its history agrees with; a corrupt folder is run again.
fn is_finished(dir: &Path) -> bool {
    let record = CaseRecord { case_id: String::new(), params: Vec::new(), dir: dir.to_path_buf() };
    matches!(record.state(), CaseState::Finished(_))
}

/// Create the folder `dir` and its parents; a file in the way (at `dir` or a parent) is named
/// in the error, not only the folder.
fn create_folder(dir: &Path) -> Result<(), StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| match crate::output::file_in_the_way(dir) {
        Some(file) => StudyError::Output {
            path: file.to_path_buf(),
            message: if file == dir {
                "is a file where a results folder goes; move or remove it".into()
            } else {
                format!(
                    "is a file in the way of the results folder {}; move or remove it",
                    dir.display()
                )
            },
        },
        None => StudyError::Output { path: dir.to_path_buf(), message: e.to_string() },
    })
}

/// Run every unfinished case of `cases` (the expansion of `spec`) into `out_dir/cases/<id>/`,
/// then rebuild the tables, the comparison plots and the report from the case folders.
pub fn run_study(
    spec: &StudySpec,
    cases: &[StudyCase],
    out_dir: &Path,
    runner: &dyn CaseRunner,
    opts: &RunOptions,
) -> Result<StudyReport, StudyError> {
    let out_err = |e: std::io::Error| StudyError::Output {
        path: out_dir.to_path_buf(),
        message: e.to_string(),
    };
    create_folder(out_dir)?;
    let also: Vec<&str> = STUDY_PLOTS.iter().copied().chain([REPORT_FILE]).collect();
    remove_tables(out_dir, &also).map_err(out_err)?;
    let report = run_cases(cases, out_dir, runner, opts)?;
    let failed = gather(spec, cases, out_dir)?;
    Ok(StudyReport { failed, ..report })
}

/// Run every unfinished case of `cases` into `out_dir/cases/<id>/` in parallel, as
/// [`run_study`] does, but build no tables or plots: the engine for callers that read the case
/// folders themselves (the model-based calibration runs its evaluations through this). A case
/// that finished before (ok or failed) is skipped unless `force`; `failed` counts the cases
/// whose folder does not hold an ok run afterwards.
pub fn run_cases(
    cases: &[StudyCase],
    out_dir: &Path,
    runner: &dyn CaseRunner,
    opts: &RunOptions,
) -> Result<StudyReport, StudyError> {
    let out_err = |path: &Path, e: &dyn std::fmt::Display| StudyError::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    create_folder(&out_dir.join("cases"))?;
    let pending: Vec<&StudyCase> =
        cases.iter().filter(|c| opts.force || !is_finished(&case_dir(out_dir, c))).collect();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = opts.jobs.unwrap_or(cores).clamp(1, pending.len().max(1));
    let threads_per_case = (cores / jobs).max(1);
    let bars = ProgressBars::new(pending.len(), opts.progress);
    let next = AtomicUsize::new(0);
    // `jobs` plain worker threads, each with its own rayon pool for the case it runs. (Running
    // the cases as jobs of an outer rayon pool would not bound them: a rayon worker waiting
    // in another pool's `install` steals further cases from its own pool.)
    let results: Vec<Result<(), StudyError>> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..jobs)
            .map(|_| {
                scope.spawn(|| {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads_per_case)
                        .build()
                        .map_err(|e| out_err(out_dir, &e))?;
                    while let Some(c) = pending.get(next.fetch_add(1, Ordering::SeqCst)) {
                        run_case(c, &case_dir(out_dir, c), runner, &pool, &bars)?;
                    }
                    Ok(())
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|p| Err(worker_panic(out_dir, &p))))
            .collect()
    });
    bars.finish();
    results.into_iter().collect::<Result<(), _>>()?;
    let failed = cases.iter().filter(|c| record(out_dir, c).ok_summary().is_none()).count();
    Ok(StudyReport {
        total: cases.len(),
        ran: pending.len(),
        skipped: cases.len() - pending.len(),
        failed,
        jobs,
        threads_per_case,
    })
}

/// The table record of case `c` of a study in `out_dir`.
pub fn record(out_dir: &Path, c: &StudyCase) -> CaseRecord {
    CaseRecord { case_id: c.id.clone(), params: c.params.clone(), dir: case_dir(out_dir, c) }
}

/// Rebuild the tables (summary.csv/.parquet, histories.parquet), the plots (drawn as `spec`'s
/// `[plots]` says) and report.html of `cases` from their folders in `out_dir`; returns how
/// many cases are not ok (failed, or missing a summary.json).
pub fn gather(spec: &StudySpec, cases: &[StudyCase], out_dir: &Path) -> Result<usize, StudyError> {
    let records: Vec<CaseRecord> = cases.iter().map(|c| record(out_dir, c)).collect();
    let out_err = |e: &dyn std::fmt::Display| StudyError::Output {
        path: out_dir.to_path_buf(),
        message: e.to_string(),
    };
    write_study_tables(out_dir, &records).map_err(|e| out_err(&e))?;
    let plots = super::plots::write_study_plots(out_dir, &records, spec.plots.force_axis)
        .map_err(|e| out_err(&e))?;
    write_report(spec, &records, out_dir, &plots).map_err(|e| out_err(&e))?;
    Ok(records.iter().filter(|r| r.ok_summary().is_none()).count())
}

/// Run the one case `c` into `out_dir/cases/<id>/` in a pool of `threads`, as [`run_study`]
/// does, unless it has finished (`force` redoes it); the tables are left alone. Returns whether
/// it ran.
pub fn run_one(
    c: &StudyCase,
    out_dir: &Path,
    runner: &dyn CaseRunner,
    threads: usize,
    force: bool,
) -> Result<bool, StudyError> {
    let dir = case_dir(out_dir, c);
    if !force && is_finished(&dir) {
        return Ok(false);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| StudyError::Output { path: out_dir.to_path_buf(), message: e.to_string() })?;
    run_case(c, &dir, runner, &pool, &ProgressBars::new(1, false))?;
    Ok(true)
}

/// Run one case in a fresh folder and its own pool; a panic in the runner is recorded as a
/// failed case. Errors are only those of the file system around the run.
fn run_case(
    c: &StudyCase,
    dir: &Path,
    runner: &dyn CaseRunner,
    pool: &rayon::ThreadPool,
    bars: &ProgressBars,
) -> Result<(), StudyError> {
    let io =
        |e: std::io::Error| StudyError::Output { path: dir.to_path_buf(), message: e.to_string() };
    if dir.is_dir() {
        std::fs::remove_dir_all(dir).map_err(io)?;
    }
    create_folder(dir)?;
    let case_toml = toml::to_string(&c.case).unwrap_or_default();
    atomic_write(&dir.join("case.toml"), case_toml.as_bytes()).map_err(io)?;
    let bar = bars.start(c);
    let observe =
        |p: Progress| bar.set_position(progress_permille(p.time_s, c.case.loading.end_time));
    let started = Instant::now();
    let summary = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        pool.install(|| runner.run(&c.case, dir, &observe))
    }))
    .unwrap_or_else(|panic| {
        let error = format!("the runner panicked: {}", panic_text(&panic));
        RunSummary::failed(&c.case, &error, started.elapsed().as_secs_f64())
    });
    if !dir.join(SUMMARY_FILE).is_file() {
        summary.write(dir).map_err(io)?;
    }
    bars.done(bar);
    Ok(())
}

fn progress_permille(t: f64, end: f64) -> u64 {
    (1000.0 * t / end).clamp(0.0, 1000.0).round() as u64
}

/// A worker thread died outside a case (a bug in the engine, not in a runner).
fn worker_panic(out_dir: &Path, panic: &Box<dyn std::any::Any + Send>) -> StudyError {
    let message = format!("a study worker died: {}", panic_text(panic));
    StudyError::Output { path: out_dir.to_path_buf(), message }
}

fn panic_text(panic: &Box<dyn std::any::Any + Send>) -> String {
    panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// The study bar (cases done of total, ETA) and one line per running case (simulated time).
struct ProgressBars {
    multi: MultiProgress,
    study: ProgressBar,
}

impl ProgressBars {
    fn new(total: usize, visible: bool) -> ProgressBars {
        let target =
            if visible { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
        let multi = MultiProgress::with_draw_target(target);
        let study = multi.add(ProgressBar::new(total as u64));
        if let Ok(style) = study_style() {
            study.set_style(style);
        }
        ProgressBars { multi, study }
    }

    /// A line for a case starting now: its id, swept values and simulated time.
    fn start(&self, c: &StudyCase) -> ProgressBar {
        let bar = self.multi.add(ProgressBar::new(1000));
        if let Ok(style) = case_style(c.case.loading.end_time) {
            bar.set_style(style);
        }
        bar.set_prefix(format!("{} {}", &c.id, c.label()));
        bar
    }

    fn done(&self, bar: ProgressBar) {
        bar.finish_and_clear();
        self.multi.remove(&bar);
        self.study.inc(1);
    }

    fn finish(&self) {
        self.study.finish();
    }
}

/// Style of the study bar: cases done of total, elapsed, ETA.
fn study_style() -> Result<ProgressStyle, indicatif::style::TemplateError> {
    ProgressStyle::with_template(
        "study {bar:30.cyan/blue} {pos}/{len} cases  elapsed {elapsed}  ETA {eta}",
    )
}

/// Style of a case line; its position is the simulated time in thousandths of `end_time` (s).
fn case_style(end_time: f64) -> Result<ProgressStyle, indicatif::style::TemplateError> {
    let end_us = end_time * 1e6;
    let template = format!("  {{prefix}} {{bar:20}} t = {{sim}} of {end_us:.1} µs");
    let sim = move |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
        let _ = write!(w, "{:.1}", s.pos() as f64 / 1000.0 * end_us);
    };
    Ok(ProgressStyle::with_template(&template)?.with_key("sim", sim))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_templates_parse_and_time_maps_to_thousandths() {
        assert!(study_style().is_ok());
        assert!(case_style(20e-6).is_ok());
        assert_eq!(progress_permille(5e-6, 20e-6), 250);
        assert_eq!(progress_permille(30e-6, 20e-6), 1000);
    }
}
