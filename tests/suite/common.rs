//! Test helpers: small structured brick meshes, optionally with distorted interior nodes; a
//! bisection root finder for the independent solutions; an empty folder per test; whether a
//! SLURM is reachable.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// An empty folder for one test's files: `target/tmp/<test file>/<name>` (CARGO_TARGET_TMPDIR
/// and the stem of the calling test file, so names need only be unique within a file), emptied
/// of whatever an earlier run left there.
#[track_caller]
pub fn scratch(name: &str) -> PathBuf {
    let caller = Path::new(std::panic::Location::caller().file());
    let file = caller.file_stem().and_then(|s| s.to_str()).unwrap_or("suite");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(file).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir)
        .unwrap_or_else(|e| panic!("cannot create the scratch folder {}: {e}", dir.display()));
    dir
}

/// The structured, optionally distorted box meshes of the library (shared with its CPDI unit
/// tests, so both check the same bricks).
pub use shpb_study::mesh::box_mesh;

/// Uniform pseudo-random number in [0, 1) (a fixed linear congruential sequence).
pub fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// Root of an increasing function `f` on `[lo, hi]` by bisection to round-off.
pub fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A deformed, stressed, partly plastic specimen: the snapshot of `mesh` on `grid` after
/// `steps` steps of a fast (40 m/s) compression with the automatic time step.
pub fn compressed_snapshot(
    mesh: &str,
    grid: &str,
    steps: usize,
) -> shpb_study::output::vtu::VtuPiece {
    use shpb_study::shpb::case::{AutoKeyword, AutoOr};
    let mut case = shpb_study::shpb::Case::default();
    case.specimen.mesh = mesh.into();
    case.grid.preset = grid.into();
    case.loading.velocity = 40.0;
    case.time.dt = AutoOr::Auto(AutoKeyword::Auto);
    let mesh = shpb_study::mesh::specimen_mesh(mesh, 4e-3, 4e-3).unwrap();
    let mut model = shpb_study::shpb::ShpbModel::new(&case, &mesh).unwrap();
    for _ in 0..steps {
        model.solver.step().unwrap();
    }
    shpb_study::shpb::snapshot(&model)
}

/// Run the shpb-study binary with `args`: its exit code and its stdout followed by its stderr.
pub fn shpb_study(args: &[&str]) -> (i32, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shpb-study"))
        .args(args)
        .output()
        .expect("the binary runs");
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.code().unwrap_or(-1), text)
}

/// Whether SLURM can be used here (`bash .ci/slurm.sh up` starts a one-node one). If it cannot:
/// in CI (CI=true) the test fails; elsewhere it prints the reason and the caller skips the test.
pub fn slurm_available() -> bool {
    let Some(reason) = slurm_unreachable() else { return true };
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("CI needs SLURM for this test and {reason}; .ci/run starts it with `bash .ci/slurm.sh up`");
    }
    eprintln!("skipped: {reason} (start a one-node SLURM with `bash .ci/slurm.sh up`)");
    false
}

/// Why SLURM cannot be used here, if it cannot.
fn slurm_unreachable() -> Option<String> {
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    match std::process::Command::new("sinfo").args(["-h", "-o", "%T"]).output() {
        Err(e) => Some(format!("sinfo cannot run: {e}")),
        Ok(o) if !o.status.success() => Some(format!("sinfo failed: {}", text(&o.stderr).trim())),
        Ok(o) if !text(&o.stdout).contains("idle") && !text(&o.stdout).contains("mixed") => {
            Some(format!("no usable node (sinfo says '{}')", text(&o.stdout).trim()))
        }
        Ok(_) => None,
    }
}

/// What a fake simulation writes into `dir` for `case`: a history of 21 rows up to the case's
/// end time with f_i = f_t = f_a = `force` · t / T, and a summary, ok unless `error` says why it
/// failed (as an unstable MPM run reports).
pub fn fake_run(
    case: &shpb_study::shpb::Case,
    dir: &std::path::Path,
    force: f64,
    error: Option<&str>,
) -> shpb_study::shpb::RunSummary {
    use shpb_study::output::csv;
    use shpb_study::shpb::{RunStatus, RunSummary, HISTORY_COLUMNS};
    let end = case.loading.end_time;
    let rows = (0..=20).map(|k| {
        let f = force * k as f64 / 20.0;
        let mut row = [0.0; HISTORY_COLUMNS.len()];
        row[..4].copy_from_slice(&[end * k as f64 / 20.0, f, f, f]);
        row
    });
    std::fs::write(dir.join("history.csv"), csv::rows_text(&HISTORY_COLUMNS, rows)).unwrap();
    let mut summary = RunSummary::failed(case, error.unwrap_or(""), 0.0);
    if error.is_none() {
        (summary.status, summary.error) = (RunStatus::Ok, None);
    }
    (summary.history_rows, summary.time_reached_s) = (21, end);
    summary.write(dir).unwrap();
    summary
}
