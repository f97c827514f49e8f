//! Hostile runs: a refused run over a finished one leaves it in place; a case folder whose
//! gauge records are truncated does not count as finished; curves too short to fit are named;
//! and the hostile corpus in tests/hostile/ (case, campaign and material files with the command
//! they are given and the substrings their refusal must contain) is replayed: every entry exits
//! 2 in seconds, without a panic and without echoing its input in full.

use super::common::shpb_study;
use shpb_study::shpb::{Case, RunSummary};
use shpb_study::shpb::{RunStatus, VirtualShpbSummary, SUMMARY_FILE};
use shpb_study::study::store::{CaseRecord, CaseState, Corruption};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Longest a hostile input may take to be refused.
const TIMEOUT: Duration = Duration::from_secs(20);

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shpb_hostile_runs_{}_{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// A small fast case (B0 on G1, 2 µs) with the lines of `extra` added to its sections.
fn small_case(extra: &[(&str, &str)]) -> String {
    let mut text = String::from("name = \"keep\"\n");
    for section in ["specimen", "grid", "loading", "time"] {
        text += &format!("[{section}]\n");
        match section {
            "specimen" => text += "mesh = \"B0\"\n",
            "grid" => text += "preset = \"G1\"\n",
            "loading" => text += "end_time = 2e-6\n",
            _ => {}
        }
        for (_, line) in extra.iter().filter(|(s, _)| *s == section) {
            text += line;
            text += "\n";
        }
    }
    text
}

/// A refused case: what it is, its lines (section, line), a substring of its message.
type Refused = (&'static str, &'static [(&'static str, &'static str)], &'static str);

fn bytes(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_refused_run_over_a_finished_one_leaves_its_results() {
    let dir = scratch("keep");
    let (case, out) = (dir.join("case.toml"), dir.join("out"));
    let run = || {
        let args = ["run", case.to_str().unwrap(), "-o", out.to_str().unwrap()];
        shpb_study(&args)
    };
    std::fs::write(&case, small_case(&[])).unwrap();
    let (code, text) = run();
    assert_eq!(code, 0, "{text}");
    let kept: Vec<(&str, Vec<u8>)> = ["summary.json", "history.csv", "forces.png", "specimen.png"]
        .into_iter()
        .map(|name| (name, bytes(&out.join(name))))
        .collect();
    std::fs::write(dir.join("flat.csv"), "time_s,strain\n0,0\n1e-6,0\n").unwrap();
    let refused: [Refused; 5] = [
        ("a missing mesh file", &[("specimen", "mesh = \"missing.msh\"")], "missing.msh"),
        ("dt above the stable limit", &[("time", "dt = 1e-6")], "exceeds the stable time step"),
        ("a symmetry the mesh lacks", &[("specimen", "symmetry = \"half\"")], "symmetry"),
        (
            "a pulse file that is not there",
            &[("loading", "kind = \"bars\""), ("loading", "incident_pulse = \"nothing.csv\"")],
            "nothing.csv",
        ),
        (
            "a pulse without compression",
            &[("loading", "kind = \"bars\""), ("loading", "incident_pulse = \"flat.csv\"")],
            "flat.csv",
        ),
    ];
    for (what, lines, expect) in refused {
        std::fs::write(&case, small_case(lines)).unwrap();
        let (code, text) = run();
        assert_eq!(code, 2, "{what}: {text}");
        assert!(text.contains(expect), "{what}: {text}");
        for (name, before) in &kept {
            assert!(bytes(&out.join(name)) == *before, "{what}: {name} changed");
        }
        assert!(!out.join(".run-in-progress").exists(), "{what}: staging folder left");
    }
    // A good run then replaces the results (a different end time: a different history).
    std::fs::write(&case, small_case(&[]).replace("end_time = 2e-6", "end_time = 1e-6")).unwrap();
    let (code, text) = run();
    assert_eq!(code, 0, "{text}");
    let summary = RunSummary::read(&out).expect("summary");
    assert!((summary.time_reached_s - 1e-6).abs() < 1e-12, "{}", summary.time_reached_s);
    assert!(!out.join(".run-in-progress").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A finished ok bar-loaded summary stating `rows` rows of signals.csv, without history rows.
fn bar_summary(rows: usize) -> RunSummary {
    let mut s = RunSummary::failed(&Case::default(), "", 0.0);
    s.status = RunStatus::Ok;
    s.error = None;
    s.history_rows = 0;
    s.virtual_shpb = Some(VirtualShpbSummary { signals_rows: Some(rows), ..Default::default() });
    s
}

fn signals(rows: usize) -> String {
    let mut text = String::from("time_s,incident,transmitted\n");
    for k in 0..rows {
        text += &format!("{:e},0,0\n", k as f64 * 1e-7);
    }
    text
}

#[test]
fn a_case_whose_gauge_records_are_truncated_is_not_finished() {
    let dir = scratch("signals");
    let record = CaseRecord { case_id: "c".into(), params: Vec::new(), dir: dir.clone() };
    bar_summary(40).write(&dir).unwrap();
    assert!(matches!(
        record.state(),
        CaseState::Corrupt(Corruption::Unreadable { file: "signals.csv" })
    ));
    std::fs::write(dir.join("signals.csv"), signals(40)).unwrap();
    assert!(matches!(record.state(), CaseState::Finished(_)));
    // Cut after 17 whole lines, and in the middle of a line.
    let text = signals(40);
    let cut = text.match_indices('\n').nth(17).map(|(i, _)| i + 1).unwrap();
    for end in [cut, cut + 4] {
        std::fs::write(dir.join("signals.csv"), &text[..end]).unwrap();
        match record.state() {
            CaseState::Corrupt(Corruption::Rows { file, rows, stated }) => {
                assert_eq!((file, stated), ("signals.csv", 40));
                assert!(rows < 40, "{rows} rows left of 40");
            }
            CaseState::Corrupt(Corruption::Unreadable { file }) => assert_eq!(file, "signals.csv"),
            other => panic!("truncated at byte {end}: {other:?}"),
        }
    }
    assert!(dir.join(SUMMARY_FILE).is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn curves_too_short_to_fit_are_refused_by_name_and_two_points_fit() {
    let dir = scratch("short");
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let a = write("one_a.csv", "strain,stress_MPa\n0.01,600\n");
    let b = write("one_b.csv", "strain,stress_MPa\n0.02,650\n");
    let two = write("two.csv", "strain,stress_MPa\n0.01,600\n0.02,650\n");
    let jc = write("jc.toml", "[material]\nrate_law = \"johnson_cook\"\n");
    let out = dir.join("fit");
    let out = out.to_str().unwrap();
    let (at_a, at_b) = (format!("{a}@1e3"), format!("{b}@1"));
    let args = ["calibrate", &at_a, &at_b, "--material", &jc, "--fit", "C", "-o", out];
    let (code, text) = shpb_study(&args);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("one_a.csv") && text.contains("1 point"), "{text}");
    // Two points and one parameter: the start estimate has no tail to fit, the fit runs.
    let (code, text) = shpb_study(&["calibrate", &two, "--fit", "y0", "-o", out]);
    assert_eq!(code, 0, "{text}");
    assert!(!text.contains("panicked"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The `# expect: …` lines of a corpus entry.
fn expectations(text: &str) -> Vec<String> {
    text.lines().filter_map(|l| l.strip_prefix("# expect: ")).map(str::to_string).collect()
}

/// The command line of a corpus entry: its `# args: …` line, default `run {case} -o {out}`,
/// with `{case}` the entry, `{out}` a fresh folder and `data/…` a file of the corpus.
fn entry_args(text: &str, entry: &Path, out: &Path, corpus: &Path) -> Vec<String> {
    let line = text.lines().find_map(|l| l.strip_prefix("# args: "));
    line.unwrap_or("run {case} -o {out}")
        .split_whitespace()
        .map(|word| match word.strip_prefix("{out}") {
            Some(rest) => format!("{}{rest}", out.display()),
            None if word == "{case}" => entry.display().to_string(),
            None if word.starts_with("data/") => corpus.join(word).display().to_string(),
            None => word.to_string(),
        })
        .collect()
}

/// Longest message a refused corpus entry may print (no input echoed in full).
const MAX_MESSAGE: usize = 4000;

#[test]
fn the_hostile_corpus_is_refused_with_its_reasons() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/hostile");
    let mut entries: Vec<PathBuf> = std::fs::read_dir(&corpus)
        .expect("tests/hostile")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    entries.sort();
    assert!(entries.len() >= 3, "{entries:?}");
    let dir = scratch("corpus");
    let mut failures = Vec::new();
    for entry in &entries {
        let text = std::fs::read_to_string(entry).unwrap();
        let expect = expectations(&text);
        let name = entry.file_name().unwrap().to_string_lossy().into_owned();
        let out = dir.join(&name);
        let args = entry_args(&text, entry, &out, &corpus);
        let clock = Instant::now();
        let (code, output) = shpb_study(&args.iter().map(String::as_str).collect::<Vec<_>>());
        let took = clock.elapsed();
        let missing: Vec<&String> =
            expect.iter().filter(|e| !output.contains(e.as_str())).collect();
        let long = output.len() > MAX_MESSAGE;
        if code != 2 || !missing.is_empty() || expect.is_empty() || took > TIMEOUT || long {
            failures
                .push(format!("{name}: exit {code} in {took:?}, missing {missing:?}:\n{output}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_second_writer_of_a_results_folder_is_refused_and_a_dead_ones_lock_taken_over() {
    use shpb_study::output::LOCK_FILE;
    let dir = scratch("lock");
    let curve = dir.join("curve.csv");
    let mut text = String::from("strain,stress_MPa\n");
    for k in 1..=20 {
        let strain = 0.01 * k as f64;
        text += &format!("{strain},{}\n", 600.0 + 800.0 * strain);
    }
    std::fs::write(&curve, text).unwrap();
    let out = dir.join("fit");
    std::fs::create_dir_all(&out).unwrap();
    let args = ["calibrate", curve.to_str().unwrap(), "--fit", "y0", "-o", out.to_str().unwrap()];
    // This test process is alive and is not the child: it holds the folder.
    let me = std::process::id();
    std::fs::write(out.join(LOCK_FILE), format!("{me}\n")).unwrap();
    let (code, text) = shpb_study(&args);
    assert_eq!(code, 1, "{text}");
    assert!(text.contains(&format!("process {me}")) && text.contains(LOCK_FILE), "{text}");
    assert!(!out.join("fit.toml").exists(), "{text}");
    // A lock of a process that does not run (beyond the kernel's pid_max) is taken over.
    std::fs::write(out.join(LOCK_FILE), "4999999\n").unwrap();
    let (code, text) = shpb_study(&args);
    assert_eq!(code, 0, "{text}");
    assert!(out.join("fit.toml").is_file() && !out.join(LOCK_FILE).exists(), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn friction_zero_and_negative_zero_are_one_case() {
    let mut case = Case::default();
    case.contact.friction = 0.0;
    let positive = shpb_study::study::case_id(&case);
    case.contact.friction = -0.0;
    assert_eq!(shpb_study::study::case_id(&case), positive);
    case.contact.friction = 0.1;
    assert_ne!(shpb_study::study::case_id(&case), positive);
}

#[test]
fn a_30_kb_value_is_not_echoed_in_full() {
    let dir = scratch("long");
    let case = dir.join("case.toml");
    let long = "a".repeat(30_000);
    std::fs::write(&case, format!("name = \"x\"\n[time]\ndt = \"{long}\"\n")).unwrap();
    let out = dir.join("out");
    let (code, text) = shpb_study(&["run", case.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 2, "{text}");
    assert!(text.len() < 1_000 && text.contains("line 3") && text.contains("bytes)"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_that_fails_after_its_checks_keeps_the_finished_one_and_files_its_own_aside() {
    use shpb_study::shpb::FAILED_RUN_DIR;
    let dir = scratch("failed");
    let (case, out) = (dir.join("case.toml"), dir.join("out"));
    let run = || shpb_study(&["run", case.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    std::fs::write(&case, small_case(&[])).unwrap();
    let (code, text) = run();
    assert_eq!(code, 0, "{text}");
    let kept: Vec<(&str, Vec<u8>)> = ["summary.json", "history.csv", "forces.png"]
        .into_iter()
        .map(|name| (name, bytes(&out.join(name))))
        .collect();
    // 10 km/s passes every check (the velocity range ends there) and goes unstable within
    // 0.1 µs: a platen penetrates the specimen beyond its bound.
    std::fs::write(&case, small_case(&[("loading", "velocity = 1e4")])).unwrap();
    let (code, text) = run();
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("unstable"), "{text}");
    for (name, before) in &kept {
        assert!(bytes(&out.join(name)) == *before, "{name} changed");
    }
    assert_eq!(RunSummary::read(&out).expect("the finished summary").status, RunStatus::Ok);
    let failed = RunSummary::read(&out.join(FAILED_RUN_DIR)).expect("the failed run's summary");
    assert_eq!(failed.status, RunStatus::Failed);
    assert!(
        failed.error.as_deref().is_some_and(|e| e.contains("penetration")),
        "{:?}",
        failed.error
    );
    assert!(!out.join(".run-in-progress").exists(), "staging folder left");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_file_in_the_way_of_a_results_folder_is_named() {
    let dir = scratch("in_the_way");
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        "name = \"way\"\n[base]\nname = \"way\"\nspecimen = { mesh = \"B0\" }\n\
         grid = { preset = \"G1\" }\nloading = { end_time = 1e-7 }\n\
         [sweep]\n\"contact.friction\" = [0.1]\n",
    )
    .unwrap();
    let out = dir.join("results");
    std::fs::create_dir_all(&out).unwrap();
    let cases = out.join("cases");
    std::fs::write(&cases, "not a folder").unwrap();
    let (code, text) = shpb_study(&["sweep", study.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_ne!(code, 0, "{text}");
    assert!(text.contains(&format!("{}: is a file", cases.display())), "{text}");
    // Below a file: the file is named, not only the folder asked for.
    let below = dir.join("plain").join("sub");
    std::fs::write(dir.join("plain"), "a file").unwrap();
    let (code, text) =
        shpb_study(&["sweep", study.to_str().unwrap(), "-o", below.to_str().unwrap()]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains(&format!("the file {} is in the way", dir.join("plain").display())));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fits_warn_about_rates_without_a_rate_law_and_temperatures_in_celsius() {
    let dir = scratch("warn");
    let mut curve = String::from("strain,stress_MPa\n");
    for k in 1..=20 {
        let strain = 0.01 * k as f64;
        curve += &format!("{strain},{}\n", 600.0 + 800.0 * strain);
    }
    let path = dir.join("curve.csv");
    std::fs::write(&path, curve).unwrap();
    let (slow, fast) = (format!("{}@1e-3", path.display()), format!("{}@1e3@25", path.display()));
    let out = dir.join("fit");
    let args = ["calibrate", &slow, &fast, "--fit", "y0", "-o", out.to_str().unwrap()];
    let (code, text) = shpb_study(&args);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("warning: the tests span strain rates from 0.001 1/s to 1 000 1/s"));
    assert!(text.contains("no rate law"), "{text}");
    assert!(text.contains("starts at 25 K") && text.contains("°C written as K"), "{text}");
    // One curve at the base's own temperature: nothing to warn about.
    let one = ["calibrate", &slow, "--fit", "y0", "-o", out.to_str().unwrap()];
    let (code, text) = shpb_study(&one);
    assert_eq!(code, 0, "{text}");
    assert!(!text.contains("warning"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
