//! `shpb-study sweep`: expand a study file, run its cases in parallel, write tables and plots.

use super::{bad, failed, CliResult};
use clap::Args;
use shpb_study::study::{expand, run_study, CaseRunner, RunOptions, StudyCase, StudySpec};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Run a parameter study: every combination of the swept values, in parallel, resumable.
///
/// A study file (TOML, or YAML with the same keys, chosen by extension) names a base case and
/// sweep axes over dotted case paths:
///
///     name = "friction"                 # results go to results/friction/
///     base = "paper.toml"               # a case file, relative to this file;
///                                       # or an inline [base] table in the case schema
///     [sweep]
///     mode = "product"                  # every combination (default), or "zip"
///     "contact.friction" = [0.05, 0.1, 0.2]
///     "specimen.mesh" = ["B0", "B1"]
///     "loading.end_time" = { linspace = [20e-6, 40e-6, 3] }   # first, last, count
///     "output.snapshots" = { start = 0, stop = 4, step = 2 }  # 0, 2, 4
///     [[cases]]                         # optional extra cases: overrides of the base
///     "contact.friction" = 0.5
///     [plots]                           # optional
///     force_axis = "onset"              # forces.png against "time" (µs), "onset" (µs since
///                                       # contact on both planes) or "strain" (engineering
///                                       # strain since onset); default: "onset" if the study
///                                       # sweeps the mesh, the grid or contact.points, else "time"
///
/// The same in YAML:  sweep: { contact.friction: [0.05, 0.1, 0.2] }   cases: [ { contact.friction: 0.5 } ]
/// Unquoted TOML dotted keys (contact.friction = [...]) and nested tables mean the same paths.
///
/// Every path and value is checked against the case schema before anything runs; an unknown
/// path, wrong type, empty axis or zip axes of unequal length is an error with file and line
/// (exit code 2). Units are SI: m, s, kg, Pa, N (friction dimensionless).
///
/// Outputs in results/<name>/ (or -o DIR):
///   report.html           one self-contained page (open it from disk): the study file, the
///                         summary table, every plot, each case's deformed specimen and forces
///   cases/<case_id>/      each case's run outputs (history.csv, summary.json, forces.png,
///                         specimen.png, ...) and case.toml
///   summary.csv/.parquet  one row per case: case_id, each swept path, status, error,
///                         warnings (the run's, joined by "; "; empty if none), n_particles,
///                         n_steps, dt_s, wall_s, peak_/final_ f_i_N f_t_N f_a_N,
///                         final_height_m, max_radius_m, penalty_N_per_m, onset_s (the moment
///                         of contact on both planes, empty if never held); with bar-loaded
///                         cases also analysis_error_max_rel, analysis_error_mean_rel,
///                         analysis_error_rms_Pa, equilibrium_ratio_mean_abs,
///                         mean_strain_rate_1_s, bar_energy_in_J, bar_energy_out_J,
///                         energy_balance_rel
///   histories.parquet     long format: case_id, time_s, f_i_N, f_t_N, f_a_N, ...
///   forces.png            f_i and f_a of every case against [plots] force_axis, labelled by
///                         the swept values
///   fig12_convergence.png (studies sweeping specimen.mesh or grid.*) Fig. 12: f_i and f_a
///                         aligned at contact, the change of the final force from the previous
///                         refinement in the legend, one pair of panels per other swept value
///   fig11_friction.png    (studies sweeping only contact.friction) Fig. 11: final f_i and f_a
///                         against μ, the band between the extremes, the spread printed
///   final_forces.png      final f_i, f_t, f_a against the swept parameter (one-axis studies)
///   analysis_error.png    bar-loaded cases: the 1-wave analysis error against the first swept
///                         parameter, one line per value of the others
///
/// case_id is a hash of the fully resolved case. Re-running skips finished cases (those with a
/// summary.json, failed ones included; --force, or deleting a case folder, redoes them), so an
/// interrupted study resumes where it stopped. A failed case is recorded with its reason and
/// the others go on (exit code 1 if any failed). A case counts as finished when its
/// summary.json agrees with its history.csv and, bar-loaded, its signals.csv.
///
/// While a study runs, results/<name>/.shpb-study.lock holds its process id: a second sweep (or
/// calibrate) into the same folder exits 1 naming that process; a lock left by a process that
/// no longer runs is taken over.
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct SweepArgs {
    /// The study file (.toml, .yaml or .yml).
    study: PathBuf,
    /// Cases run at once (default: one per core); the cores are shared between the cases.
    #[arg(short = 'j', long = "jobs")]
    jobs: Option<usize>,
    /// Output folder (default: results/<study name>).
    #[arg(short = 'o', long = "output")]
    output: Option<PathBuf>,
    /// Print the expanded cases with their ids and run nothing.
    #[arg(long)]
    dry_run: bool,
    /// Redo cases that have already finished.
    #[arg(long)]
    force: bool,
    #[command(flatten)]
    slurm: super::slurm::SlurmArgs,
}

/// Run the subcommand with `runner` doing each case.
pub fn sweep(args: &SweepArgs, runner: &dyn CaseRunner) -> CliResult {
    let (spec, cases) = load(&args.study)?;
    if args.dry_run {
        print_cases(&spec, &cases);
        return Ok(());
    }
    let out_dir = out_dir(&spec, args.output.as_deref());
    super::output_dir(&out_dir)?;
    if args.slurm.enabled() {
        return super::slurm::sweep_on_slurm(&args.study, &spec, &cases, &out_dir, &args.slurm);
    }
    let _lock = super::lock_dir(&out_dir)?;
    let opts = RunOptions { jobs: args.jobs, force: args.force, progress: true };
    let report = run_study(&spec, &cases, &out_dir, runner, &opts).map_err(failed)?;
    let _ = writeln!(
        std::io::stdout(),
        "{}: {} cases ({} run, {} already done), {} failed; {} at once x {} threads; results in {}",
        spec.name,
        report.total,
        report.ran,
        report.skipped,
        report.failed,
        report.jobs,
        report.threads_per_case,
        out_dir.display()
    );
    if report.failed > 0 {
        let n = report.failed;
        return Err(failed(format!("{n} of {} cases failed (see summary.csv)", report.total)));
    }
    Ok(())
}

/// The study's output folder: `output` if given, else results/<study name>.
pub(super) fn out_dir(spec: &StudySpec, output: Option<&Path>) -> PathBuf {
    output.map_or_else(|| Path::new("results").join(&spec.name), Path::to_path_buf)
}

/// Parse, check and expand a study file.
pub(super) fn load(path: &Path) -> CliResult<(StudySpec, Vec<StudyCase>)> {
    let spec = StudySpec::from_path(path).map_err(bad)?;
    // Expansion is linear but a large study takes seconds: a spinner on a terminal.
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.set_message(format!("expanding study {}", spec.name));
    spinner.enable_steady_tick(std::time::Duration::from_millis(120));
    let cases = expand(&spec);
    spinner.finish_and_clear();
    Ok((spec, cases.map_err(bad)?))
}

/// Print the expanded cases; a closed stdout (e.g. `| head`) just ends the listing.
fn print_cases(spec: &StudySpec, cases: &[StudyCase]) {
    let mode = format!("{:?}", spec.mode).to_lowercase();
    let mut out = std::io::stdout().lock();
    let head = writeln!(
        out,
        "study {}: {} cases ({mode} of {} axes)",
        spec.name,
        cases.len(),
        spec.axes.len()
    );
    let _ =
        head.and_then(|_| cases.iter().try_for_each(|c| writeln!(out, "{}  {}", c.id, c.label())));
}
