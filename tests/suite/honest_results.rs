//! Honest results: tables never believe a folder whose files disagree, an
//! interrupted sweep leaves no stale tables, a run never mixes its outputs with an earlier
//! run's, names stay inside results/, output errors come before any work, and mesh paths are
//! resolved once with case ids that do not depend on how the study path was typed.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn shpb_study(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shpb-study"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("binary runs")
}

fn fresh(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn text(out: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr))
}

/// A study of three tiny real cases (B0 on G0, 2 µs each).
const TINY_STUDY: &str = r#"
name = "tiny"
[base]
name = "tiny"
specimen.mesh = "B0"
grid.preset = "G0"
loading.end_time = 2e-6
time.dt = "auto"
output.snapshots = 0
[sweep]
"contact.friction" = [0.0, 0.1, 0.2]
"#;

fn summary_rows(dir: &Path) -> Vec<(String, String, String)> {
    let csv = std::fs::read_to_string(dir.join("summary.csv")).expect("summary.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    // (An error cell with commas is cut at its first comma: enough for the checks here.)
    let (id, status, error) = (col("case_id"), col("status"), col("error"));
    lines
        .map(|l| {
            let cells: Vec<&str> = l.splitn(header.len(), ',').collect();
            (cells[id].to_string(), cells[status].to_string(), cells[error].to_string())
        })
        .collect()
}

#[test]
fn gather_lists_truncated_deleted_and_garbage_histories_as_corrupt() {
    let dir = fresh("honest_gather");
    std::fs::write(dir.join("tiny.toml"), TINY_STUDY).unwrap();
    let out = shpb_study(&dir, &["sweep", "tiny.toml", "-o", "out"]);
    assert!(out.status.success(), "{}", text(&out));
    let rows = summary_rows(&dir.join("out"));
    assert!(rows.iter().all(|r| r.1 == "ok"), "{rows:?}");
    let case = |i: usize| dir.join("out/cases").join(&rows[i].0).join("history.csv");
    let history = std::fs::read_to_string(case(0)).unwrap();
    let truncated: String = history.lines().take(3).map(|l| format!("{l}\n")).collect();
    std::fs::write(case(0), truncated).unwrap();
    std::fs::remove_file(case(1)).unwrap();
    std::fs::write(case(2), "this is not a history\n\u{0}\u{1}garbage").unwrap();
    let out = shpb_study(&dir, &["gather", "tiny.toml", "-o", "out"]);
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    assert!(text(&out).contains("0 ok, 3 failed or missing"), "{}", text(&out));
    let rows = summary_rows(&dir.join("out"));
    assert!(rows.iter().all(|r| r.1 == "corrupt"), "{rows:?}");
    assert!(rows[0].2.contains("history.csv has 2 rows"), "{rows:?}");
    assert!(rows[1].2.contains("missing"), "{rows:?}");
    // A resumed sweep redoes exactly the corrupt cases, and then all are ok again.
    let out = shpb_study(&dir, &["sweep", "tiny.toml", "-o", "out"]);
    assert!(text(&out).contains("3 run, 0 already done"), "{}", text(&out));
    assert!(summary_rows(&dir.join("out")).iter().all(|r| r.1 == "ok"));
}

#[test]
fn an_interrupted_sweep_of_a_changed_study_leaves_no_stale_tables() {
    let dir = fresh("honest_stale");
    std::fs::write(dir.join("tiny.toml"), TINY_STUDY).unwrap();
    let out = shpb_study(&dir, &["sweep", "tiny.toml", "-o", "out"]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(dir.join("out/summary.csv").exists());
    // The changed study: longer cases, killed while the first one runs.
    let changed = TINY_STUDY.replace("end_time = 2e-6", "end_time = 150e-6").replace("G0", "G2");
    std::fs::write(dir.join("tiny.toml"), changed).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_shpb-study"))
        .current_dir(&dir)
        .args(["sweep", "tiny.toml", "-o", "out", "-j", "1"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let cases_before = std::fs::read_dir(dir.join("out/cases")).unwrap().count();
    let started = std::time::Instant::now();
    while std::fs::read_dir(dir.join("out/cases")).unwrap().count() == cases_before {
        assert!(started.elapsed().as_secs() < 20, "the changed study never started a case");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    for name in ["summary.csv", "summary.parquet", "histories.parquet", "forces.png"] {
        assert!(!dir.join("out").join(name).exists(), "{name} of the earlier study is left");
    }
}

#[test]
fn run_replaces_its_own_earlier_outputs_and_leaves_other_files() {
    let dir = fresh("honest_run_dir");
    let case = "name = \"r\"\nspecimen.mesh = \"B0\"\ngrid.preset = \"G0\"\n\
                loading.end_time = 2e-6\ntime.dt = \"auto\"\noutput.snapshots = 0\n";
    std::fs::write(dir.join("c.toml"), case).unwrap();
    let out_dir = dir.join("out");
    std::fs::create_dir_all(&out_dir).unwrap();
    for stale in ["snapshot_0007.vtu", "specimen.pvd", "summary.json", "notes.txt"] {
        std::fs::write(out_dir.join(stale), "old").unwrap();
    }
    let out = shpb_study(&dir, &["run", "c.toml", "-o", "out"]);
    assert!(out.status.success(), "{}", text(&out));
    assert!(!out_dir.join("snapshot_0007.vtu").exists(), "an earlier run's snapshot is left");
    assert!(!out_dir.join("specimen.pvd").exists(), "an earlier run's collection is left");
    assert!(out_dir.join("notes.txt").exists(), "a file that is not an output was removed");
    let summary = std::fs::read_to_string(out_dir.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"ok\""), "{summary}");
}

#[test]
fn names_stay_inside_results_and_output_errors_come_first() {
    let dir = fresh("honest_names");
    std::fs::write(dir.join("c.toml"), "name = \"../../../x\"\n").unwrap();
    let out = shpb_study(&dir, &["run", "c.toml"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("name") && text(&out).contains("folder name"), "{}", text(&out));
    assert!(!dir.join("../../x").exists() && !dir.join("results").exists());
    // An existing file as the output folder is bad input, refused before the fit runs.
    std::fs::write(dir.join("taken"), "a file").unwrap();
    let curve = dir.join("curve.csv");
    let made = shpb_study(&dir, &["curve", "--points", "50", "-o", curve.to_str().unwrap()]);
    assert!(made.status.success(), "{}", text(&made));
    let started = std::time::Instant::now();
    let out = shpb_study(&dir, &["calibrate", "curve.csv", "--starts", "50", "-o", "taken"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("-o taken") && text(&out).contains("not a folder"));
    assert!(started.elapsed().as_secs_f64() < 5.0, "the fit ran before the output check");
    let out = shpb_study(&dir, &["curve", "-o", dir.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("is a folder"), "{}", text(&out));
}

/// studies/s.toml with `base = "base.toml"` whose base names `mesh = "meshes/m.msh"`.
fn gmsh_study_layout(root: &Path) {
    let studies = root.join("studies");
    std::fs::create_dir_all(studies.join("meshes")).unwrap();
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/two_bricks.msh");
    std::fs::copy(fixture, studies.join("meshes/m.msh")).unwrap();
    std::fs::write(
        studies.join("base.toml"),
        "name = \"g\"\nspecimen.mesh = \"meshes/m.msh\"\ngrid.preset = \"G0\"\n\
         loading.end_time = 1e-6\ntime.dt = \"auto\"\noutput.snapshots = 0\n",
    )
    .unwrap();
    std::fs::write(
        studies.join("s.toml"),
        "name = \"s\"\nbase = \"base.toml\"\n[sweep]\n\"contact.friction\" = [0.0, 0.2]\n",
    )
    .unwrap();
}

fn dry_run_ids(cwd: &Path, study: &str) -> Vec<String> {
    let out = shpb_study(cwd, &["sweep", study, "--dry-run"]);
    assert!(out.status.success(), "{study}: {}", text(&out));
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    stdout.lines().skip(1).map(|l| l.split_whitespace().next().unwrap().to_string()).collect()
}

#[test]
fn mesh_paths_resolve_once_and_ids_do_not_depend_on_how_the_study_is_typed() {
    let root = fresh("honest_paths");
    gmsh_study_layout(&root);
    let relative = dry_run_ids(&root, "studies/s.toml");
    let from_inside = dry_run_ids(&root.join("studies"), "s.toml");
    let absolute = dry_run_ids(Path::new("/"), root.join("studies/s.toml").to_str().unwrap());
    assert_eq!(relative.len(), 2);
    assert_eq!(relative, from_inside);
    assert_eq!(relative, absolute);
    // The same study in a moved folder keeps its ids (the mesh enters by its content).
    let moved = fresh("honest_paths_moved");
    std::fs::remove_dir_all(&moved).unwrap();
    std::fs::rename(&root, &moved).unwrap();
    assert_eq!(dry_run_ids(&moved, "studies/s.toml"), relative);
    // A different mesh file content changes them.
    let msh = moved.join("studies/meshes/m.msh");
    let changed = std::fs::read_to_string(&msh).unwrap().replacen("2e-3", "2.5e-3", 1);
    std::fs::write(&msh, changed).unwrap();
    assert_ne!(dry_run_ids(&moved, "studies/s.toml"), relative);
}

#[test]
fn slurm_plan_and_run_case_with_a_gmsh_mesh() {
    let root = fresh("honest_slurm_gmsh");
    gmsh_study_layout(&root);
    let out =
        shpb_study(&root, &["sweep", "studies/s.toml", "-o", "out", "--slurm", "--no-submit"]);
    assert!(out.status.success(), "{}", text(&out));
    let tsv = std::fs::read_to_string(root.join("out/slurm/cases.tsv")).unwrap();
    // A task runs from another working folder, as a cluster node would.
    let task = shpb_study(
        Path::new("/"),
        &[
            "run-case",
            root.join("studies/s.toml").to_str().unwrap(),
            "-o",
            root.join("out").to_str().unwrap(),
            "--index",
            "1",
            "--threads",
            "1",
        ],
    );
    assert!(task.status.success(), "{}", text(&task));
    let id = tsv.lines().find(|l| l.starts_with("1\t")).and_then(|l| l.split('\t').nth(1));
    let id = id.unwrap_or_else(|| panic!("no id for index 1 in\n{tsv}"));
    assert!(text(&task).contains(id), "{}", text(&task));
    let summary = std::fs::read_to_string(root.join("out/cases").join(id).join("summary.json"))
        .expect("the task's summary");
    assert!(summary.contains("m.msh"), "{summary}");
}
