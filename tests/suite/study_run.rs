//! Orchestration of a study with a small fake runner (the engine never knows how a case is
//! simulated): resume after a kill, failure isolation, and the tables read back with polars.

use crate::common::scratch;
use polars::prelude::*;
use shpb_study::output::atomic_write;
use shpb_study::shpb::{Case, Progress, RunStatus, RunSummary, HISTORY_COLUMNS};
use shpb_study::study::{expand, run_study, CaseRunner, RunOptions, StudyCase, StudySpec};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// 3 frictions x 2 meshes, plus one extra case whose dt the fake runner calls unstable.
const STUDY: &str = r#"
name = "fake"
[base.loading]
end_time = 2e-6
[base.output]
history_interval = 1e-7
[sweep]
"contact.friction" = [0.0, 0.1, 0.3]
"specimen.mesh" = ["B0", "B1"]
[[cases]]
"time.dt" = 1e-6
"#;

/// Stable limit the fake runner claims, s.
const FAKE_DT_LIMIT: f64 = 1e-7;
/// The warning the fake runner gives its B0 cases (to follow it into the tables).
const FAKE_WARNING: &str = "a fake warning; with a semicolon";

/// Writes a plausible history (f = (1 + μ)·E·A0·ε with ε = v·t/h, 21 rows) and summary; fails
/// cases with dt above [`FAKE_DT_LIMIT`]; optionally aborts the process at call number `abort_at`.
struct FakeRunner {
    calls: AtomicUsize,
    abort_at: Option<usize>,
}

impl FakeRunner {
    fn new(abort_at: Option<usize>) -> Self {
        FakeRunner { calls: AtomicUsize::new(0), abort_at }
    }
}

impl CaseRunner for FakeRunner {
    fn run(&self, case: &Case, dir: &Path, progress: &(dyn Fn(Progress) + Sync)) -> RunSummary {
        let call = self.calls.fetch_add(1, Ordering::SeqCst) + 1;
        let area = std::f64::consts::PI * case.specimen.diameter.powi(2) / 4.0;
        let n = (case.loading.end_time / case.output.history_interval).round() as usize;
        let mut csv = std::fs::File::create(dir.join("history.csv")).unwrap();
        writeln!(csv, "{}", HISTORY_COLUMNS.join(",")).unwrap();
        let mut peak = 0.0_f64;
        let mut last = 0.0;
        for k in 0..=n {
            let t = k as f64 * case.output.history_interval;
            let strain = case.loading.velocity * t / case.specimen.height;
            let f = (1.0 + case.contact.friction) * case.material.youngs_modulus * area * strain;
            let height = strain * case.specimen.height;
            let row = [t, f, f, f, height, 0.0, 0.0, 2e-3, 0.0, 0.0, 0.0, 673.15, 673.15];
            let cells: Vec<String> = row.iter().map(|x| x.to_string()).collect();
            writeln!(csv, "{}", cells.join(",")).unwrap();
            csv.flush().unwrap();
            progress(Progress { time_s: t, steps: k, total_steps: n });
            if self.abort_at == Some(call) && k == n / 2 {
                std::process::abort(); // a kill in the middle of a case
            }
            peak = peak.max(f);
            last = f;
        }
        let dt = case.time.dt.value().unwrap_or(FAKE_DT_LIMIT / 2.0);
        let error = (dt > FAKE_DT_LIMIT)
            .then(|| format!("dt = {dt:e} s is above the stable limit {FAKE_DT_LIMIT:e} s"));
        let summary = RunSummary {
            case: case.clone(),
            status: if error.is_some() { RunStatus::Failed } else { RunStatus::Ok },
            error,
            n_particles: if case.specimen.mesh == "B0" { 80 } else { 160 },
            n_cpdi_vertices: 0,
            n_steps: n,
            history_rows: n + 1,
            dt_s: dt,
            dt_stable_s: FAKE_DT_LIMIT,
            penalty_n_per_m: 1e9,
            wall_s: 1e-3 * n as f64,
            time_reached_s: case.loading.end_time,
            peak_f_i_n: peak,
            peak_f_t_n: peak,
            peak_f_a_n: peak,
            final_f_i_n: last,
            final_f_t_n: last,
            final_f_a_n: last,
            final_height_m: case.specimen.height - case.loading.velocity * case.loading.end_time,
            max_radius_m: 2e-3,
            onset: None,
            virtual_shpb: None,
            spring_step: None,
            warnings: if case.specimen.mesh == "B0" { vec![FAKE_WARNING.into()] } else { vec![] },
        };
        atomic_write(&dir.join("summary.json"), &serde_json::to_vec(&summary).unwrap()).unwrap();
        summary
    }
}

fn study_spec() -> StudySpec {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"));
    StudySpec::from_text(STUDY, &dir.join("fake.toml")).unwrap()
}

fn study_cases() -> Vec<StudyCase> {
    expand(&study_spec()).unwrap()
}

fn read_parquet(path: &Path) -> DataFrame {
    ParquetReader::new(std::fs::File::open(path).unwrap()).finish().unwrap()
}

fn opts(jobs: usize) -> RunOptions {
    RunOptions { jobs: Some(jobs), force: false, progress: false }
}

#[test]
fn a_failing_case_is_recorded_and_the_others_succeed() {
    let out = scratch("study_run_failure");
    let cases = study_cases();
    assert_eq!(cases.len(), 7);
    let report = run_study(&study_spec(), &cases, &out, &FakeRunner::new(None), &opts(2)).unwrap();
    assert_eq!((report.total, report.ran, report.failed), (7, 7, 1));
    let summary = read_parquet(&out.join("summary.parquet"));
    let status: Vec<Option<&str>> =
        summary.column("status").unwrap().str().unwrap().iter().collect();
    assert_eq!(status.iter().filter(|s| **s == Some("ok")).count(), 6);
    assert_eq!(status[6], Some("failed"));
    let error = summary.column("error").unwrap().str().unwrap().get(6).unwrap().to_string();
    assert!(error.contains("stable limit"), "{error}");
    assert_eq!(summary.column("error").unwrap().null_count(), 6);
}

#[test]
fn a_panicking_runner_fails_only_its_case() {
    struct Panicky(FakeRunner);
    impl CaseRunner for Panicky {
        fn run(&self, case: &Case, dir: &Path, progress: &(dyn Fn(Progress) + Sync)) -> RunSummary {
            if case.contact.friction == 0.3 && case.specimen.mesh == "B1" {
                panic!("boom in the solver");
            }
            self.0.run(case, dir, progress)
        }
    }
    let out = scratch("study_run_panic");
    let cases = study_cases();
    let report =
        run_study(&study_spec(), &cases, &out, &Panicky(FakeRunner::new(None)), &opts(2)).unwrap();
    assert_eq!((report.ran, report.failed), (7, 2));
    let text = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(
        text.lines().filter(|l| l.contains("the runner panicked: boom in the solver")).count(),
        1
    );
}

#[test]
fn tables_read_back_with_the_documented_columns_and_types() {
    let out = scratch("study_run_tables");
    let cases = study_cases();
    run_study(&study_spec(), &cases, &out, &FakeRunner::new(None), &opts(2)).unwrap();
    let summary = read_parquet(&out.join("summary.parquet"));
    let expect = [
        ("case_id", DataType::String),
        ("contact.friction", DataType::Float64),
        ("specimen.mesh", DataType::String),
        ("time.dt", DataType::Float64),
        ("status", DataType::String),
        ("error", DataType::String),
        ("warnings", DataType::String),
        ("n_particles", DataType::UInt64),
        ("n_steps", DataType::UInt64),
        ("dt_s", DataType::Float64),
        ("wall_s", DataType::Float64),
        ("peak_f_i_N", DataType::Float64),
        ("peak_f_t_N", DataType::Float64),
        ("peak_f_a_N", DataType::Float64),
        ("final_f_i_N", DataType::Float64),
        ("final_f_t_N", DataType::Float64),
        ("final_f_a_N", DataType::Float64),
        ("final_height_m", DataType::Float64),
        ("max_radius_m", DataType::Float64),
    ];
    for (name, dtype) in &expect {
        let col = summary.column(name).unwrap_or_else(|_| panic!("summary has no column {name}"));
        assert_eq!(col.dtype(), dtype, "summary column {name}");
    }
    assert_eq!(summary.height(), 7);
    // The runs' warnings reach the table (the fake runner warns on B0), null elsewhere.
    let meshes = summary.column("specimen.mesh").unwrap().str().unwrap().clone();
    let warnings = summary.column("warnings").unwrap().str().unwrap().clone();
    for (mesh, warning) in meshes.iter().zip(warnings.iter()) {
        assert_eq!(warning, (mesh == Some("B0")).then_some(FAKE_WARNING), "{mesh:?}");
    }
    let ids: Vec<&str> =
        summary.column("case_id").unwrap().str().unwrap().iter().flatten().collect();
    assert_eq!(ids, cases.iter().map(|c| c.id.as_str()).collect::<Vec<_>>());

    let histories = read_parquet(&out.join("histories.parquet"));
    assert_eq!(histories.column("case_id").unwrap().dtype(), &DataType::String);
    for name in HISTORY_COLUMNS {
        assert_eq!(histories.column(name).unwrap().dtype(), &DataType::Float64, "history {name}");
    }
    assert_eq!(histories.height(), 7 * 21, "21 rows of 0..2 µs every 0.1 µs for each case");
    // The long table carries each case's own history: its largest f_i is the summary's peak.
    let f_i = histories.column("f_i_N").unwrap().f64().unwrap();
    let hist_ids = histories.column("case_id").unwrap().str().unwrap();
    let peaks = summary.column("peak_f_i_N").unwrap().f64().unwrap();
    for (id, peak) in ids.iter().zip(peaks.iter().flatten()) {
        let max = hist_ids
            .iter()
            .zip(f_i.iter())
            .filter(|(h, _)| h == &Some(*id))
            .filter_map(|(_, f)| f)
            .fold(f64::MIN, f64::max);
        assert_eq!(max, peak, "case {id}");
    }
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(csv.lines().count(), 8, "header and one row per case");
    assert!(csv.starts_with("case_id,contact.friction,specimen.mesh,time.dt,status,error,"));
    for c in &cases {
        let case_toml =
            std::fs::read_to_string(out.join("cases").join(&c.id).join("case.toml")).unwrap();
        let back: Case = toml::from_str(&case_toml).unwrap();
        assert_eq!(back, c.case, "case.toml holds the resolved case");
    }
}

/// Environment variables of the child process in the kill test.
const CHILD_OUT: &str = "SHPB_STUDY_TEST_CHILD_OUT";
const CHILD_ABORT_AT: &str = "SHPB_STUDY_TEST_CHILD_ABORT_AT";

#[test]
fn resume_after_a_kill_matches_an_uninterrupted_run() {
    if let (Ok(out), Ok(at)) = (std::env::var(CHILD_OUT), std::env::var(CHILD_ABORT_AT)) {
        // Child: run with one job and abort the process in the middle of case `at`.
        let runner = FakeRunner::new(Some(at.parse().unwrap()));
        let _ = run_study(&study_spec(), &study_cases(), Path::new(&out), &runner, &opts(1));
        unreachable!("the fake runner aborts the process");
    }
    let cases = study_cases();
    let reference = scratch("study_run_reference");
    run_study(&study_spec(), &cases, &reference, &FakeRunner::new(None), &opts(2)).unwrap();

    let killed = scratch("study_run_killed");
    // The child runs only this test, by its name in the suite crate (module path included).
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["study_run::resume_after_a_kill_matches_an_uninterrupted_run", "--exact"])
        .arg("--nocapture")
        .env(CHILD_OUT, &killed)
        .env(CHILD_ABORT_AT, "4")
        .output()
        .unwrap()
        .status;
    assert!(!status.success(), "the child was killed");
    let finished: Vec<&StudyCase> = cases
        .iter()
        .filter(|c| killed.join("cases").join(&c.id).join("summary.json").exists())
        .collect();
    assert_eq!(finished.len(), 3, "three cases finished before the kill");
    assert!(!killed.join("summary.parquet").exists(), "no tables from the killed run");
    // A finished case's folder is deleted by hand too: it is redone.
    std::fs::remove_dir_all(killed.join("cases").join(&finished[0].id)).unwrap();

    let runner = FakeRunner::new(None);
    let report = run_study(&study_spec(), &cases, &killed, &runner, &opts(2)).unwrap();
    assert_eq!((report.ran, report.skipped), (5, 2));
    assert_eq!(runner.calls.load(Ordering::SeqCst), 5);
    let a = read_parquet(&reference.join("summary.parquet"));
    let b = read_parquet(&killed.join("summary.parquet"));
    assert_eq!(b.height(), cases.len(), "one row per case");
    assert!(a.equals_missing(&b), "same numbers as the uninterrupted run:\n{a}\n{b}");
    let ha = read_parquet(&reference.join("histories.parquet"));
    let hb = read_parquet(&killed.join("histories.parquet"));
    assert!(ha.equals_missing(&hb), "same histories");
    // Nothing half-written is left: no temporary files anywhere.
    let leftovers =
        walk(&killed).into_iter().filter(|p| p.to_string_lossy().contains(".tmp")).count();
    assert_eq!(leftovers, 0);

    // A second run does nothing and rebuilds the same tables; --force redoes all.
    let again =
        run_study(&study_spec(), &cases, &killed, &FakeRunner::new(None), &opts(2)).unwrap();
    assert_eq!((again.ran, again.skipped), (0, 7));
    let forced = RunOptions { force: true, ..opts(2) };
    assert_eq!(
        run_study(&study_spec(), &cases, &killed, &FakeRunner::new(None), &forced).unwrap().ran,
        7
    );
}

fn walk(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() {
            out.extend(walk(&p));
        }
        out.push(p);
    }
    out
}

#[test]
fn a_one_axis_study_plots_the_final_forces_against_its_axis() {
    let text = "name = \"one\"\n[base.loading]\nend_time = 2e-6\n[sweep]\n\"specimen.mesh\" = [\"B0\", \"B1\", \"B2\"]\n";
    let spec =
        StudySpec::from_text(text, &PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("one.toml"))
            .unwrap();
    let out = scratch("study_run_one_axis");
    run_study(&spec, &expand(&spec).unwrap(), &out, &FakeRunner::new(None), &opts(2)).unwrap();
    for plot in ["forces.png", "final_forces.png"] {
        let bytes = std::fs::read(out.join(plot)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{plot} is a PNG");
    }
}
