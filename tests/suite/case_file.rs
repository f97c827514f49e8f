//! Case files: defaults are the paper's case, bad input gives a located error, and `run`
//! writes its documented outputs.

use crate::common::scratch;
use shpb_study::mpm::ContactPoints;
use shpb_study::shpb::case::{AutoOr, Case};
use shpb_study::study::StudySpec;
use std::path::{Path, PathBuf};
use std::process::Command;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).expect("dir");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write");
    path
}

#[test]
fn empty_file_is_the_paper_case_with_face_contact_and_paper_studies_use_points() {
    let dir = scratch("empty");
    let empty = Case::from_path(&write(&dir, "empty.toml", "")).expect("empty case");
    let c = &empty;
    assert_eq!((c.specimen.mesh.as_str(), c.grid.preset.as_str()), ("B5", "G4"));
    assert_eq!(c.contact.friction, 0.1);
    assert_eq!(c.loading.velocity, 10.6476);
    assert_eq!(c.loading.end_time, 150e-6);
    assert_eq!(c.time.dt, AutoOr::Value(5e-9));
    assert_eq!(c.material.yield_stress, 625.95e6);
    // The default contact is on the face centres; studies/paper.toml (the paper) sets the points.
    assert_eq!(c.contact.points, ContactPoints::Faces);
    let paper = Case::from_path(Path::new("studies/paper.toml")).expect("paper.toml");
    assert_eq!(paper.contact.points, ContactPoints::MaterialPoints);
    let mut paper_with_default_contact = paper.clone();
    paper_with_default_contact.contact.points = ContactPoints::Faces;
    assert_eq!(paper_with_default_contact, empty);
    for study in ["friction", "mesh-convergence", "grid-convergence"] {
        let path = format!("studies/{study}.toml");
        let spec = StudySpec::from_path(Path::new(&path)).expect("study");
        assert_eq!(spec.base.contact.points, ContactPoints::MaterialPoints, "{path}");
    }
    let yaml = Case::from_path(&write(&dir, "empty.yaml", "{}\n")).expect("empty yaml");
    assert_eq!(yaml, empty);
}

#[test]
fn yaml_and_toml_give_the_same_case() {
    let dir = scratch("yaml");
    let toml = "name = \"x\"\n[contact]\nfriction = 0.3\npenalty = 1e9\n[time]\ndt = \"auto\"\n";
    let yaml = "name: x\ncontact:\n  friction: 0.3\n  penalty: 1.0e9\ntime:\n  dt: auto\n";
    let a = Case::from_path(&write(&dir, "c.toml", toml)).expect("toml");
    let b = Case::from_path(&write(&dir, "c.yaml", yaml)).expect("yaml");
    assert_eq!(a, b);
    assert_eq!(a.contact.penalty, AutoOr::Value(1e9));
    assert!(a.time.dt.value().is_none());
}

#[test]
fn unknown_key_wrong_type_and_bad_value_are_located_errors() {
    let dir = scratch("bad");
    let unknown =
        write(&dir, "unknown.toml", "name = \"x\"\n[contact]\nfriction = 0.1\nfricton = 0.2\n");
    let msg = Case::from_path(&unknown).expect_err("unknown key").to_string();
    assert!(
        msg.contains("unknown.toml") && msg.contains("line 4") && msg.contains("fricton"),
        "{msg}"
    );
    let wrong = write(&dir, "wrong.yaml", "loading:\n  velocity: fast\n");
    let msg = Case::from_path(&wrong).expect_err("wrong type").to_string();
    assert!(msg.contains("wrong.yaml") && msg.contains('2'), "{msg}");
    let bad = write(&dir, "bad.toml", "[contact]\nfriction = -0.1\n");
    let msg = Case::from_path(&bad).expect_err("bad value").to_string();
    assert!(msg.contains("contact.friction") && msg.contains(">= 0"), "{msg}");
    let nu = write(&dir, "nu.toml", "[material]\npoisson_ratio = 0.7\n");
    let msg = Case::from_path(&nu).expect_err("bad ν").to_string();
    assert!(msg.contains("material.poisson_ratio") && msg.contains("0.5"), "{msg}");
}

fn shpb_study(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shpb-study")).args(args).output().expect("binary runs")
}

#[test]
fn run_refuses_an_unstable_time_step_with_both_numbers() {
    let dir = scratch("dt");
    let case = write(&dir, "dt.toml", "[specimen]\nmesh = \"B0\"\n[time]\ndt = 1e-6\n");
    let out = shpb_study(&[
        "run",
        case.to_str().expect("utf8"),
        "-o",
        dir.join("out").to_str().expect("utf8"),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("1e-6") && err.contains("stable time step"), "{err}");
}

#[test]
fn run_writes_history_summary_snapshots_and_plot() {
    let dir = scratch("run");
    let text = "name = \"tiny\"\n[specimen]\nmesh = \"B0\"\n[grid]\npreset = \"G1\"\n\
                [loading]\nvelocity = 40.0\nend_time = 8e-6\n[time]\ndt = \"auto\"\n[output]\nsnapshots = 2\n";
    let case = write(&dir, "tiny.toml", text);
    let out_dir = dir.join("out");
    let out =
        shpb_study(&["run", case.to_str().expect("utf8"), "-o", out_dir.to_str().expect("utf8")]);
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let history = std::fs::read_to_string(out_dir.join("history.csv")).expect("history.csv");
    let header = history.lines().next().expect("header");
    assert_eq!(header, shpb_study::shpb::HISTORY_COLUMNS.join(","));
    let rows: Vec<Vec<f64>> = history
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().expect("number")).collect())
        .collect();
    assert!(rows.len() >= 80, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r.len() == shpb_study::shpb::HISTORY_COLUMNS.len()));
    assert!(rows.iter().any(|r| r[1] > 1e3), "no force on s_i");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out_dir.join("summary.json")).expect("summary"),
    )
    .expect("json");
    assert_eq!(summary["status"], "ok");
    assert_eq!(summary["n_particles"].as_u64(), Some(585));
    assert!(summary["peak_f_i_N"].as_f64().expect("peak") > 0.0);
    for f in ["snapshot_0000.vtu", "snapshot_0002.vtu", "specimen.pvd", "forces.png"] {
        assert!(out_dir.join(f).exists(), "{f} missing");
    }
    let pvd = std::fs::read_to_string(out_dir.join("specimen.pvd")).expect("pvd");
    assert_eq!(pvd.matches("<DataSet").count(), 3);
}

#[test]
fn unstable_run_names_its_reason_exits_1_and_keeps_its_outputs() {
    // The plane moves 0.86 mm per step: twice the penetration bound (the point size).
    let dir = scratch("unstable");
    let text = "[specimen]\nmesh = \"B0\"\n[grid]\npreset = \"G1\"\n[loading]\nvelocity = 1e4\n\
                end_time = 20e-6\n[time]\ndt = \"auto\"\n";
    let case = write(&dir, "fast.toml", text);
    let out_dir = dir.join("out");
    let out =
        shpb_study(&["run", case.to_str().expect("utf8"), "-o", out_dir.to_str().expect("utf8")]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("penetration"), "{err}");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out_dir.join("summary.json")).expect("summary"),
    )
    .expect("json");
    assert_eq!(summary["status"], "failed");
    assert!(summary["error"].as_str().expect("error text").contains("penetration"));
    assert!(summary["time_reached_s"].as_f64().expect("time") < 20e-6);
    assert!(
        std::fs::read_to_string(out_dir.join("history.csv")).expect("history").lines().count() > 1
    );
}
