//! studies/quick.toml as a job array on a real SLURM (`bash .ci/slurm.sh up` starts a one-node
//! one): the gathered tables must equal those of a local sweep run with the same threads per case
//! (the solver is deterministic for a given thread count). In CI (CI=true) a SLURM that cannot be
//! reached fails the test; elsewhere the test is skipped with the reason printed.

use crate::common::scratch;
use polars::prelude::*;
use shpb_study::study::{CONVERGENCE_PLOT, FORCES_PLOT, REPORT_FILE};
use std::path::Path;
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const EXE: &str = env!("CARGO_BIN_EXE_shpb-study");
const QUICK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/quick.toml");
/// The bound on the array and gather jobs together (quick.toml takes well under a minute).
const JOB_TIMEOUT: Duration = Duration::from_secs(300);

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn shpb(args: &[&str]) -> Output {
    let out = Command::new(EXE).args(args).output().expect("the shpb-study binary runs");
    assert!(
        out.status.success(),
        "shpb-study {args:?}:\n{}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    out
}

/// The number after `word` in `text`, e.g. the job id after "array job".
fn number_after(text: &str, word: &str) -> u64 {
    let rest = text.split(word).nth(1).unwrap_or_else(|| panic!("no '{word}' in:\n{text}"));
    let digits: String = rest.trim_start().chars().take_while(char::is_ascii_digit).collect();
    digits.parse().unwrap_or_else(|_| panic!("no number after '{word}' in:\n{text}"))
}

/// One line of squeue for the job, empty once it has left the queue.
fn squeue(job: u64) -> String {
    let out =
        Command::new("squeue").args(["-h", "-j", &job.to_string(), "-o", "%i %T %r"]).output();
    out.map(|o| text(&o.stdout)).unwrap_or_default().trim().to_string()
}

/// Wait until the gather job has left the queue; on a timeout or a dependency that can never be
/// met (a task failed), cancel both jobs and fail with the task logs.
fn wait_for(array: u64, gather: u64, logs: &Path) {
    let started = Instant::now();
    loop {
        let state = squeue(gather);
        if state.is_empty() {
            return;
        }
        let hopeless = state.contains("DependencyNeverSatisfied");
        if hopeless || started.elapsed() > JOB_TIMEOUT {
            let _ = Command::new("scancel").args([array.to_string(), gather.to_string()]).status();
            let mut report = String::new();
            for entry in std::fs::read_dir(logs).into_iter().flatten().flatten() {
                let log = std::fs::read_to_string(entry.path()).unwrap_or_default();
                report += &format!("--- {}\n{log}\n", entry.path().display());
            }
            panic!("gather job {gather}: '{state}' after {:?}\n{report}", started.elapsed());
        }
        std::thread::sleep(Duration::from_millis(500));
    }
}

fn read_parquet(path: &Path) -> DataFrame {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    ParquetReader::new(file).finish().unwrap()
}

/// The summary without the wall time (the one column that is not a result).
fn summary_without_wall(dir: &Path) -> DataFrame {
    read_parquet(&dir.join("summary.parquet")).drop("wall_s").unwrap()
}

#[test]
fn quick_study_on_a_slurm_array_equals_the_local_sweep() {
    if !crate::common::slurm_available() {
        return;
    }
    let (local, slurm) = (scratch("local"), scratch("slurm"));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get()).to_string();
    let swept = shpb(&["sweep", QUICK, "-o", local.to_str().unwrap(), "-j", &cores]);
    // Each array task gets as many CPUs (threads) as a case of the local sweep had.
    let threads = number_after(&text(&swept.stdout), "at once x").to_string();
    let submitted = shpb(&[
        "sweep",
        QUICK,
        "-o",
        slurm.to_str().unwrap(),
        "--slurm",
        "--cpus-per-task",
        &threads,
        "--time",
        "00:10:00",
        "--array-limit",
        "2",
    ]);
    let said = text(&submitted.stdout);
    let (array, gather) = (number_after(&said, "array job"), number_after(&said, "gather job"));
    wait_for(array, gather, &slurm.join("slurm/logs"));

    let expected = summary_without_wall(&local);
    let got = summary_without_wall(&slurm);
    assert_eq!(got.height(), 4, "one row per case of quick.toml");
    let status = got.column("status").unwrap().str().unwrap();
    assert!(status.iter().all(|s| s == Some("ok")), "{got}");
    let steps = got.column("n_steps").unwrap().cast(&DataType::Float64).unwrap();
    assert!(steps.f64().unwrap().iter().all(|n| n.unwrap_or(0.0) > 0.0), "{got}");
    assert!(got.equals_missing(&expected), "SLURM:\n{got}\nlocal:\n{expected}");
    let histories = read_parquet(&slurm.join("histories.parquet"));
    assert!(histories.height() > 4 * 100, "{histories}");
    assert!(histories.equals_missing(&read_parquet(&local.join("histories.parquet"))));
    // The gather job drew the study plots and the report as a local sweep does.
    for plot in [FORCES_PLOT, CONVERGENCE_PLOT, REPORT_FILE] {
        assert!(slurm.join(plot).is_file() && local.join(plot).is_file(), "{plot}");
    }
    // Each task logged into its own file, and the gather job into its own.
    for log in ["case-0.out", "case-1.out", "case-2.out", "case-3.out", "gather.out"] {
        assert!(slurm.join("slurm/logs").join(log).is_file(), "{log}");
    }
    let _ = std::fs::remove_dir_all(&local);
    let _ = std::fs::remove_dir_all(&slurm);
}
