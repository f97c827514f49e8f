//! `shpb-study run`: one SHPB case.

use super::{bad, failed, output_dir, progress_bar, CliResult};
use clap::Args;
use shpb_study::shpb::run::FAILED_RUN_DIR;
use shpb_study::shpb::summary::SUMMARY_FILE;
use shpb_study::shpb::{run_case, Case, Progress, SetupError};
use std::path::PathBuf;
use std::time::Instant;

/// Run one SHPB simulation from a case file.
///
/// The case file (TOML, or YAML with the same keys) describes the specimen, grid, material,
/// loading, contact, time step and output; every key is optional and defaults to the seed
/// paper's reference case (B5 on G4, μ = 0.1, v = 10.6476 m/s, 150 µs, dt = 5e-9 s) with contact
/// on the centres of the domains' faces ([contact] points = "faces": the planes act on the
/// specimen's surface, f_i = σA, within 1 % of the finite-element referee with and without
/// friction); points = "corners" puts it on the CPDI corners (too stiff once friction barrels the
/// rim) and points = "material_points" is the paper's contact of the domain centroids, which
/// studies/paper.toml sets. [specimen] symmetry = "quarter" (or "half") computes a quarter of
/// the specimen on mirror planes through its axis: the whole specimen's forces to round-off
/// with a quarter of the points, about 5 × faster (meshes B1, B2, B3, B5, B6).
/// docs/case-file.md lists every key with its unit, default and allowed range;
/// studies/paper.toml is a case file that sets every key.
///
/// Outputs in DIR: history.csv (time_s, f_i_N, f_t_N, f_a_N, displacement_m, height_m,
/// kinetic_energy_J, max_radius_m, elastic_energy_J, plastic_dissipation_J, contact_energy_J,
/// mean_temperature_K, max_temperature_K: the specimen's mass-weighted mean and highest
/// temperature under adiabatic heating), summary.json (resolved inputs, counts, dt, wall time,
/// peak and final forces, the moment of contact `onset`, `spring_step`: the lowest stable step
/// of the contact springs in contact during the run, checked every 10 steps, `lowest_s` and
/// when, `at_s`, and `warnings`, e.g. material points larger than 1.3 × the grid spacing, which
/// the grid does not resolve, or a step beyond that lowest one; printed at the end too),
/// snapshot_NNNN.vtu + specimen.pvd
/// (open in ParaView; a cell field temperature_K), forces.png (f_i, f_t, f_a like Fig. 8; the
/// moment of contact marked) and specimen.png (the deformed specimen at the end: mid-plane
/// section and outer surface by von Mises stress and plastic strain, like Fig. 9b/10;
/// `shpb-study render DIR` draws every snapshot so).
///
/// With [loading] kind = "bars" (a virtual SHPB: elastic bars, striker, gauges; see
/// studies/virtual-shpb.toml) also signals.csv (time_s, incident, transmitted: the gauge
/// strains, tension positive, as `analyze` reads them; `analyze DIR/signals.csv --setup CASE`
/// accepts the case file), stress_strain.csv and analysis.png (the run's own 1-wave analysis
/// against the material's homogeneous curve), history.csv columns strain_incident,
/// strain_reflected, strain_transmitted (at the faces, tension positive), v_i_m_per_s,
/// v_t_m_per_s, bar_energy_in_J, bar_energy_out_J, and in summary.json `virtual_shpb` with
/// analysis_error_max_rel, analysis_error_mean_rel, analysis_error_rms_Pa,
/// equilibrium_ratio_mean_abs, mean_strain_rate_1_s and the energy balance.
///
/// Every check that can refuse the case runs before DIR changes, and the run writes beside the
/// earlier outputs (DIR/.run-in-progress) until it ends: they are replaced then, or, when the
/// run failed and DIR holds a finished ok run, kept, with the failed run's outputs in
/// DIR/failed_run.
///
/// Exit codes: 0 ok, 1 the run went unstable (outputs until then are kept), 2 bad input.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Case file (.toml, .yaml or .yml).
    case: PathBuf,
    /// Output folder [default: results/<case name>].
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[command(flatten)]
    forces: super::render::ForcePlotArgs,
}

/// Run the case and report.
pub fn run(args: &RunArgs) -> CliResult {
    let case = Case::from_path(&args.case).map_err(bad)?;
    let plot = args.forces.options()?;
    let dir = args.output.clone().unwrap_or_else(|| PathBuf::from("results").join(&case.name));
    output_dir(&dir)?;
    let bar = progress_bar(case.loading.end_time);
    let clock = Instant::now();
    let result = run_case(&case, &dir, &|p: Progress| {
        let rate = p.steps as f64 / clock.elapsed().as_secs_f64().max(1e-9);
        bar.set_message(format!("{rate:.0} steps/s"));
        bar.set_position((p.time_s * 1e9) as u64);
    });
    bar.finish_and_clear();
    let s = result.map_err(|e| match e {
        SetupError::Model(e) => bad(format!("{}: {e}", args.case.display())),
        e @ SetupError::Pulse { .. } => bad(format!("{}: {e}", args.case.display())),
        e => failed(e),
    })?;
    println!(
        "{} material points, {} steps of dt = {:.3e} s (stable limit {:.3e} s), {:.1} s wall",
        s.n_particles, s.n_steps, s.dt_s, s.dt_stable_s, s.wall_s
    );
    println!(
        "final forces: f_i = {:.4e} N, f_t = {:.4e} N, f_a = {:.4e} N; height {:.4e} m, max radius {:.4e} m",
        s.final_f_i_n, s.final_f_t_n, s.final_f_a_n, s.final_height_m, s.max_radius_m
    );
    if let Some(w) = s.spring_step {
        println!(
            "contact springs' stable step: lowest {:.3e} s at t = {:.3e} s (dt = {:.2} × it)",
            w.lowest_s,
            w.at_s,
            s.dt_s / w.lowest_s
        );
    }
    for w in &s.warnings {
        eprintln!("warning: {w}");
    }
    if let Some(e) = s.virtual_shpb.as_ref().and_then(|v| v.analysis_failed.as_ref()) {
        eprintln!("warning: the run's own analysis of its gauge records failed: {e}");
    }
    let kept = !s.is_ok() && dir.join(FAILED_RUN_DIR).join(SUMMARY_FILE).is_file();
    let outputs = if kept { dir.join(FAILED_RUN_DIR) } else { dir.clone() };
    if args.forces.is_custom() {
        super::render::redraw_forces(&outputs, &plot)?;
    }
    println!("outputs in {}", outputs.display());
    match s.error {
        Some(e) => Err(failed(format!("run unstable: {e}"))),
        None => Ok(()),
    }
}
