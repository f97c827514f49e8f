//! `sweep --slurm --no-submit`, `run-case` and the plan helpers, without a SLURM cluster.

use crate::common::scratch;
use shpb_study::study::slurm::{case_id_at, parse_job_id, SlurmOptions};
use std::path::Path;
use std::process::{Command, Output};

const EXE: &str = env!("CARGO_BIN_EXE_shpb-study");
const QUICK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/quick.toml");

fn shpb(args: &[&str]) -> Output {
    Command::new(EXE)
        .args(args)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("SLURM_CPUS_PER_TASK")
        .output()
        .expect("the shpb-study binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The case ids `sweep --dry-run` prints, in expansion order.
fn dry_run_ids() -> Vec<String> {
    let out = shpb(&["sweep", QUICK, "--dry-run"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    text(&out.stdout)
        .lines()
        .skip(1)
        .filter_map(|l| l.split_whitespace().next().map(String::from))
        .collect()
}

fn write_plan(out: &Path, extra: &[&str]) -> Output {
    let out = out.to_str().expect("UTF-8 temp path");
    let mut args = vec!["sweep", QUICK, "-o", out, "--slurm", "--no-submit"];
    args.extend_from_slice(extra);
    shpb(&args)
}

#[test]
fn no_submit_writes_the_case_list_and_both_scripts() {
    let out = scratch("plan");
    let run = write_plan(
        &out,
        &[
            "--array-limit",
            "2",
            "--cpus-per-task",
            "2",
            "--time",
            "00:30:00",
            "--partition",
            "debug",
        ],
    );
    assert!(run.status.success(), "{}", text(&run.stderr));
    let ids = dry_run_ids();
    assert_eq!(ids.len(), 4, "quick.toml sweeps two contact modes on two meshes");
    let tsv = std::fs::read_to_string(out.join("slurm/cases.tsv")).unwrap();
    for (i, id) in ids.iter().enumerate() {
        assert_eq!(case_id_at(&tsv, i), Some(id.as_str()), "index {i}");
    }
    assert_eq!(case_id_at(&tsv, 4), None);
    assert!(tsv.contains("contact.points=material_points, specimen.mesh=B1"), "{tsv}");
    let array = std::fs::read_to_string(out.join("slurm/array.sbatch")).unwrap();
    for line in [
        "#SBATCH --array=0-3%2",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --time=00:30:00",
        "#SBATCH --partition=debug",
        "--index \"$SLURM_ARRAY_TASK_ID\"",
    ] {
        assert!(array.contains(line), "missing {line} in\n{array}");
    }
    // The task runs this very executable by its absolute path.
    let exe = std::fs::canonicalize(EXE).unwrap();
    assert!(array.contains(&format!("exec '{}' run-case '{QUICK}'", exe.display())), "{array}");
    let gather = std::fs::read_to_string(out.join("slurm/gather.sbatch")).unwrap();
    assert!(gather.contains(" gather ") && !gather.contains("--array"), "{gather}");
    assert!(out.join("slurm/logs").is_dir());
    assert!(text(&run.stdout).contains("sbatch --dependency=afterok:"), "{}", text(&run.stdout));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_slurm_flags_are_bad_input() {
    let out = scratch("flags");
    for (flags, named) in [
        (vec!["--time", "90:00"], "--time"),
        (vec!["--time", "01:75:00"], "--time"),
        (vec!["--cpus-per-task", "0"], "--cpus-per-task"),
        (vec!["--array-limit", "0"], "--array-limit"),
        (vec!["--partition", "a b"], "--partition"),
    ] {
        let run = write_plan(&out, &flags);
        assert_eq!(run.status.code(), Some(2), "{flags:?}");
        assert!(text(&run.stderr).contains(named), "{flags:?}: {}", text(&run.stderr));
    }
    assert!(!out.join("slurm/array.sbatch").exists(), "nothing is written for bad flags");
    // SLURM flags need --slurm.
    let run = shpb(&["sweep", QUICK, "--dry-run", "--array-limit", "2"]);
    assert_eq!(run.status.code(), Some(2));
}

#[test]
fn run_case_needs_an_index_in_range() {
    let out = scratch("index");
    let o = out.to_str().unwrap();
    let run = shpb(&["run-case", QUICK, "-o", o]);
    assert_eq!(run.status.code(), Some(2));
    assert!(text(&run.stderr).contains("SLURM_ARRAY_TASK_ID"), "{}", text(&run.stderr));
    let run = shpb(&["run-case", QUICK, "-o", o, "--index", "4"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(
        text(&run.stderr).contains("out of range: the study has 4 cases"),
        "{}",
        text(&run.stderr)
    );
    let run = Command::new(EXE)
        .args(["run-case", QUICK, "-o", o])
        .env("SLURM_ARRAY_TASK_ID", "x1")
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(text(&run.stderr).contains("not a whole number"), "{}", text(&run.stderr));
    assert!(!out.join("cases").exists(), "no case ran");
}

#[test]
fn run_case_refuses_a_plan_the_study_no_longer_matches() {
    let out = scratch("stale");
    assert!(write_plan(&out, &[]).status.success());
    let tsv_path = out.join("slurm/cases.tsv");
    let tsv = std::fs::read_to_string(&tsv_path).unwrap();
    let first = case_id_at(&tsv, 0).unwrap().to_string();
    std::fs::write(&tsv_path, tsv.replace(&first, "0000000000000000")).unwrap();
    let run = shpb(&["run-case", QUICK, "-o", out.to_str().unwrap(), "--index", "0"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(
        text(&run.stderr).contains("the study changed since submission"),
        "{}",
        text(&run.stderr)
    );
    assert!(!out.join("cases").exists(), "no case ran");
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn job_ids_and_time_limits() {
    assert_eq!(parse_job_id("Submitted batch job 42\n"), Some(42));
    assert_eq!(parse_job_id("17\n"), Some(17));
    assert_eq!(parse_job_id("17;cluster\n"), Some(17));
    assert_eq!(parse_job_id("sbatch: error: Batch job submission failed\n"), None);
    assert_eq!(parse_job_id(""), None);
    let with_time =
        |t: &str| SlurmOptions { time: Some(t.into()), cpus_per_task: 1, ..Default::default() };
    for ok in ["00:10:00", "2-12:00:00", "100:59:59", "1:00:00"] {
        assert!(with_time(ok).check().is_ok(), "{ok}");
    }
    for bad in ["10:00", "01:00:0", "00:60:00", "x-01:00:00", "00:00:60", ""] {
        assert!(with_time(bad).check().is_err(), "{bad}");
    }
}

/// The fenced block that follows `marker` in docs/slurm.md.
fn doc_block(doc: &str, marker: &str) -> String {
    let after =
        doc.split(marker).nth(1).unwrap_or_else(|| panic!("no '{marker}' in docs/slurm.md"));
    let body = after.split("```bash\n").nth(1).expect("a bash block follows");
    body.split("```").next().unwrap_or_default().to_string()
}

#[test]
fn the_scripts_shown_in_the_docs_are_the_generated_ones() {
    use shpb_study::study::slurm::{array_script, gather_script, PlanInputs};
    use shpb_study::study::{expand, StudySpec};
    let study = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/friction.toml");
    let cases = expand(&StudySpec::from_path(Path::new(study)).unwrap()).unwrap();
    let root = Path::new("/home/alice/shpb");
    let inputs = PlanInputs {
        name: "friction",
        study: root.join("studies/friction.toml"),
        out_dir: root.join("results/friction"),
        exe: root.join("bin/shpb-study"),
        cases: &cases,
    };
    let opts = SlurmOptions {
        partition: Some("compute".into()),
        time: Some("04:00:00".into()),
        cpus_per_task: 4,
        array_limit: Some(4),
    };
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/slurm.md")).unwrap();
    assert_eq!(
        doc_block(&doc, "writes this `array.sbatch`"),
        array_script(&inputs, &opts).unwrap()
    );
    assert_eq!(doc_block(&doc, "and this `gather.sbatch`"), gather_script(&inputs, &opts).unwrap());
}
