//! `shpb-study calibrate --model CASE.toml TARGET.csv …`: fit hardening parameters and friction
//! through the MPM model to a measured force history or gauge record (see `calibrate --help`). Parsing, checks,
//! the progress bar and the output files; the fit is `shpb_study::calibrate::fit_model`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use shpb_study::calibrate::model_fit::params::ModelParam;
use shpb_study::calibrate::model_fit::target::{Align, Signal, Target, Window};
use shpb_study::calibrate::model_fit::{check_signals, FitProgress};
use shpb_study::calibrate::{
    calibrate, fit_model, Curve, FitOptions, ModelFit, ModelFitOptions, Param,
};
use shpb_study::material::MaterialParams;
use shpb_study::output::csv;
use shpb_study::output::plot::{plot_panels, Panel, Series};
use shpb_study::shpb::analysis::initial_section;
use shpb_study::shpb::case::ContactSpec;
use shpb_study::shpb::Case;
use shpb_study::study::SolverRunner;

use super::calibrate::{curve_of, read_table, Common};
use super::{bad, failed, CliResult};

/// The options of a model fit (all need `--model`).
#[derive(clap::Args, Debug)]
pub struct ModelArgs {
    /// Fit through the MPM model of this case file (TOML or YAML): FILE is then the TARGET.
    #[arg(long, value_name = "CASE.toml")]
    pub model: Option<PathBuf>,
    /// Signals to fit, comma separated: f_i, f_t, f_a, or gauges (incident and transmitted,
    /// for a bar-loaded case) [default: every signal column of the target].
    #[arg(long, requires = "model", value_name = "f_i,f_a|gauges")]
    pub signal: Option<String>,
    /// Residual window T0,T1 in s (0 <= T0 < T1) [default: the whole target].
    #[arg(long, requires = "model", value_name = "T0,T1")]
    pub window: Option<String>,
    /// Time alignment: `onset` shifts the model so that its onset (first 5 % of the peak of the
    /// first signal) coincides with the target's [default: none].
    #[arg(long, requires = "model", value_name = "onset")]
    pub align: Option<String>,
    /// Minimisation: gauss-newton (steps of the current Jacobian) or lbfgs (argmin's L-BFGS,
    /// preconditioned by the start's Jacobian); both with argmin's backtracking line search.
    #[arg(long, requires = "model", default_value = "gauss-newton")]
    pub method: String,
    /// Finite differences: forward (n+1 runs per gradient) or central (2n+1).
    #[arg(long, requires = "model", default_value = "forward")]
    pub fd: String,
    /// Finite-difference step in the fit's coordinates, > 0 and <= 0.1: relative for y0, y_inf, h,
    /// eta; 0.1 × it for friction [default: from the run's noise level].
    #[arg(long = "fd-step", requires = "model", value_name = "REL")]
    pub fd_step: Option<f64>,
    /// Runs at once, >= 1 and <= 1024 [default: one per core].
    #[arg(short = 'j', long = "jobs", requires = "model")]
    pub jobs: Option<usize>,
    /// Start the hardening parameters from the curve fit of this stress–strain curve (same
    /// format as a curve fit's FILE), or of a force history with displacement_m and f_t_N (a
    /// run's history.csv) read as the 1-wave analysis does: a homogeneous specimen, strain d/l0,
    /// stress f_t/A0 (true measures by volume constancy), A0 = V0/l0 of the case's mesh.
    /// --curve and --from-strain apply.
    #[arg(long = "start-from", requires = "model", value_name = "CURVE.csv")]
    pub start_from: Option<PathBuf>,
    /// Iteration limit, >= 1 and <= 1000.
    #[arg(long = "max-iterations", requires = "model", default_value_t = 30)]
    pub max_iterations: u64,
}

/// fit.toml: the fitted case's `[material]` and `[contact]` tables.
#[derive(serde::Serialize)]
struct FitTables<'a> {
    material: &'a MaterialParams,
    contact: &'a ContactSpec,
}

/// uncertainty.toml: standard errors and correlations.
#[derive(serde::Serialize)]
struct UncertaintyTable {
    parameters: Vec<String>,
    units: Vec<String>,
    start: Vec<f64>,
    value: Vec<f64>,
    std_error: Vec<f64>,
    correlation: Vec<Vec<f64>>,
}

/// Run the model fit of `case_path`.
pub fn run(case_path: &Path, common: &Common, args: &ModelArgs) -> CliResult {
    let (case, target, options) = load(case_path, common, args)?;
    super::output_dir(common.output)?;
    remove_outputs(common.output)?;
    let bar = evaluation_bar();
    let observe = |p: FitProgress| {
        bar.set_length(p.evaluations as u64);
        bar.set_position(p.done as u64);
        bar.set_message(format!("{} runs, objective {:.4e}", p.runs, p.best_objective));
    };
    let clock = Instant::now();
    let evals = common.output.join("evals");
    let fit = fit_model(&case, target, &options, &evals, &SolverRunner, &observe);
    bar.finish_and_clear();
    let fit = fit.map_err(|e| {
        let message = format!("{}: {e}", common.target.display());
        if e.is_bad_input() {
            bad(message)
        } else {
            failed(message)
        }
    })?;
    write(common, &fit)?;
    report(&fit, clock.elapsed().as_secs_f64(), common.output);
    Ok(())
}

/// The files a model fit writes into its output folder (evals/ aside).
const OUTPUTS: [&str; 5] = ["fit.toml", "uncertainty.toml", "iterations.csv", "fit.csv", "fit.png"];

/// Remove an earlier fit's outputs, so that a fit that stops early never leaves them looking
/// like its own (the evaluations in evals/ stay: they are reused).
fn remove_outputs(dir: &Path) -> CliResult {
    shpb_study::output::remove_files(dir, OUTPUTS).map_err(|e| {
        failed(format!("cannot remove an earlier fit's outputs in {}: {e}", dir.display()))
    })
}

/// Read and check everything before any run: the case, the target, the options, the start.
fn load(
    case_path: &Path,
    common: &Common,
    args: &ModelArgs,
) -> CliResult<(Case, Target, ModelFitOptions)> {
    let mut case = Case::from_path(case_path).map_err(bad)?;
    if let Some(material) = common.material {
        case.material = super::material(Some(material))?;
    }
    let fit = ModelParam::parse_list(common.fit).map_err(bad)?;
    let signals = args.signal.as_deref().map(Signal::parse_list).transpose().map_err(bad)?;
    check_signals(&case, signals.as_deref().unwrap_or_default()).map_err(bad)?;
    let name = common.target.display();
    let table = read_table(common.target)?;
    let target =
        Target::from_table(&table, signals.as_deref()).map_err(|e| bad(format!("{name}: {e}")))?;
    let options = ModelFitOptions {
        start: start(&case, &fit, common, args)?,
        fit,
        window: args.window.as_deref().map(str::parse::<Window>).transpose().map_err(bad)?,
        align: args.align.as_deref().map_or(Ok(Align::None), str::parse).map_err(bad)?,
        method: args.method.parse().map_err(bad)?,
        scheme: args.fd.parse().map_err(bad)?,
        step: args.fd_step,
        jobs: args.jobs,
        max_iterations: args.max_iterations,
    };
    Ok((case, target, options))
}

/// Start values: the case's, with the hardening ones from the curve fit of --start-from.
fn start(
    case: &Case,
    fit: &[ModelParam],
    common: &Common,
    args: &ModelArgs,
) -> CliResult<Option<Vec<f64>>> {
    let Some(path) = &args.start_from else { return Ok(None) };
    let hardening: Vec<Param> = fit
        .iter()
        .filter_map(|p| match p {
            ModelParam::Hardening(h) => Some(*h),
            ModelParam::Friction => None,
        })
        .collect();
    if hardening.is_empty() {
        return Err(bad(
            "--start-from gives start values of hardening parameters, but --fit has none",
        ));
    }
    let curve = start_curve(case, path, common)?;
    let options =
        FitOptions { fit: hardening, base: case.material.clone(), ..FitOptions::default() };
    let curve_fit = calibrate(std::slice::from_ref(&curve), &options).map_err(|e| {
        let message = format!("--start-from {}: {e}", path.display());
        if matches!(e, shpb_study::calibrate::CalibrateError::NotConverged { .. }) {
            failed(message)
        } else {
            bad(message)
        }
    })?;
    let mut start_case = case.clone();
    start_case.material = curve_fit.material;
    println!("start from the curve fit of {}:", path.display());
    for p in fit {
        println!("  {:<8} = {:.6e} {}", p.symbol(), p.get(&start_case), p.unit());
    }
    Ok(Some(fit.iter().map(|p| p.get(&start_case)).collect()))
}

/// The curve of `--start-from`: a stress–strain curve, or the homogeneous-specimen curve of a
/// force history (a table with `displacement_m`).
fn start_curve(case: &Case, path: &Path, common: &Common) -> CliResult<Curve> {
    let table = read_table(path)?;
    if !table.has("displacement_m") {
        return curve_of(&table, path, common.curve);
    }
    let section = initial_section(case).map_err(bad)?;
    let how = common.curve;
    Curve::from_forces(&table, "f_t_N", how.kind, section, how.from_strain)
        .map_err(|e| bad(format!("{}: {e}", path.display())))
}

/// A bar over evaluations (its length grows as the fit asks for more) with runs and objective.
fn evaluation_bar() -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(0);
    let style = indicatif::ProgressStyle::with_template(
        "{bar:30} {pos}/{len} evaluations, {msg}  [{elapsed_precise}]",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// Write fit.toml, uncertainty.toml, iterations.csv, fit.csv and fit.png.
fn write(common: &Common, fit: &ModelFit) -> CliResult {
    let dir = common.output;
    let tables = FitTables { material: &fit.case.material, contact: &fit.case.contact };
    let toml_text = toml::to_string(&tables).map_err(failed)?;
    let header = format!(
        "# Fitted by `shpb-study calibrate --model` to {} ({} of {}; {} residual points); \
         objective {:.4e} (start {:.4e}).\n# Paste the [material] and [contact] tables into a case \
         file; uncertainty.toml holds the standard errors.\n",
        common.target.display(),
        fit.params.iter().map(|p| p.symbol()).collect::<Vec<_>>().join(", "),
        fit.signals.iter().map(|s| s.symbol()).collect::<Vec<_>>().join(", "),
        fit.points,
        fit.objective.1,
        fit.objective.0
    );
    super::write(&dir.join("fit.toml"), (header + &toml_text).as_bytes())?;
    super::export::cards_beside(dir, &fit.case.material, None)?;
    super::write(&dir.join("uncertainty.toml"), uncertainty_toml(fit)?.as_bytes())?;
    super::write(&dir.join("iterations.csv"), iterations_csv(fit).as_bytes())?;
    super::write(&dir.join("fit.csv"), fit_csv(fit).as_bytes())?;
    let plot = dir.join("fit.png");
    plot_panels(&plot, &panels(fit)).map_err(|e| failed(format!("{}: {e}", plot.display())))
}

/// uncertainty.toml: per parameter its unit, start, value and standard error (NaN if JᵀJ is
/// singular), and the correlation matrix (NaN if it is not defined).
fn uncertainty_toml(fit: &ModelFit) -> CliResult<String> {
    let n = fit.params.len();
    let u = &fit.uncertainty;
    let correlation = (0..n)
        .map(|i| (0..n).map(|j| u.correlation.as_ref().map_or(f64::NAN, |c| c[(i, j)])).collect())
        .collect();
    let table = UncertaintyTable {
        parameters: fit.params.iter().map(|p| p.case_path()).collect(),
        units: fit.params.iter().map(|p| p.unit().to_string()).collect(),
        start: fit.start.clone(),
        value: fit.values.clone(),
        std_error: u.std_errors.iter().map(|s| s.unwrap_or(f64::NAN)).collect(),
        correlation,
    };
    let header = "# Gauss–Newton standard errors sqrt(diag(s² (JᵀJ)⁻¹)), s² = Σr²/(N − n), and \
                  correlations, from the finite-difference Jacobian J of the scaled residuals at \
                  the fit. |correlation| > 0.95: not separately identifiable from these signals.\n";
    Ok(header.to_string() + &toml::to_string(&table).map_err(failed)?)
}

/// iterations.csv: iteration, parameters, objective, gradient norm, evaluations, runs, wall time.
fn iterations_csv(fit: &ModelFit) -> String {
    let columns: Vec<String> = fit.params.iter().map(|p| p.column()).collect();
    let mut names: Vec<&str> = vec!["iteration"];
    names.extend(columns.iter().map(String::as_str));
    names.extend(["objective", "gradient_norm", "evaluations", "runs", "wall_s"]);
    let rows = fit.iterations.iter().map(|it| {
        let mut row = vec![it.iteration as f64];
        row.extend(&it.values);
        row.extend([
            it.objective,
            it.gradient_norm,
            it.evaluations as f64,
            it.runs as f64,
            it.wall_s,
        ]);
        row
    });
    csv::rows_text(&names, rows)
}

/// Column name of `signal` in `role` (target, start, fit), with the signal's unit.
fn fit_column(signal: Signal, role: &str) -> String {
    match signal.unit() {
        "N" => format!("{}_{role}_N", signal.symbol()),
        _ => format!("{}_{role}", signal.symbol()),
    }
}

/// fit.csv: time_s, then per signal the target, the model at the start and at the fit.
fn fit_csv(fit: &ModelFit) -> String {
    let mut names = vec!["time_s".to_string()];
    let mut columns: Vec<&[f64]> = vec![&fit.target.time];
    for (k, (signal, values)) in fit.target.signals.iter().enumerate() {
        names.extend(["target", "start", "fit"].map(|role| fit_column(*signal, role)));
        columns.extend([values.as_slice(), &fit.curves.0.values[k], &fit.curves.1.values[k]]);
    }
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    csv::columns_text(&names, &columns)
}

/// One panel per signal (target, start, fit) and one of the residuals at the fit, in % of each
/// signal's peak.
fn panels(fit: &ModelFit) -> Vec<Panel> {
    let t_us: Vec<f64> = fit.target.time.iter().map(|t| t * 1e6).collect();
    let series = |label: &str, y: Vec<f64>| Series::new(label, t_us.clone(), y);
    let mut panels: Vec<Panel> = Vec::new();
    let mut residuals = Vec::new();
    for (k, (signal, target)) in fit.target.signals.iter().enumerate() {
        let (factor, unit) = scale(*signal);
        let scaled = |v: &[f64]| v.iter().map(|x| x * factor).collect::<Vec<f64>>();
        let name = signal.symbol();
        panels.push(Panel {
            title: format!("{name}: target and model"),
            x_label: "time t (µs)".into(),
            y_label: format!("{name} ({unit})"),
            series: vec![
                series("target", scaled(target)),
                series("model at the start", scaled(&fit.curves.0.values[k])),
                series("model at the fit", scaled(&fit.curves.1.values[k])),
            ],
            ..Panel::default()
        });
        let peak = target.iter().fold(0.0_f64, |m, y| m.max(y.abs())).max(f64::MIN_POSITIVE);
        let model = &fit.curves.1.values[k];
        let r = model.iter().zip(target).map(|(m, y)| 100.0 * (m - y) / peak).collect();
        residuals.push(series(name, r));
    }
    panels.push(Panel {
        title: "Residual (model at the fit − target) / peak |target|".into(),
        x_label: "time t (µs)".into(),
        y_label: "residual (%)".into(),
        series: residuals,
        ..Panel::default()
    });
    panels
}

/// Plot factor and unit of a signal: kN for forces, the strain as it is for gauges.
fn scale(signal: Signal) -> (f64, &'static str) {
    if signal.unit() == "N" {
        (1e-3, "kN")
    } else {
        (1.0, "1")
    }
}

/// Print the parameters with standard errors, the correlations, identifiability, the work done
/// and why the fit stopped.
fn report(fit: &ModelFit, seconds: f64, dir: &Path) {
    let signals: Vec<&str> = fit.signals.iter().map(|s| s.symbol()).collect();
    println!(
        "fitted {} parameters to {} ({} residual points):",
        fit.params.len(),
        signals.join(", "),
        fit.points
    );
    for (k, p) in fit.params.iter().enumerate() {
        let se = fit.uncertainty.std_errors[k]
            .map_or("n/a (not identifiable)".to_string(), |s| format!("{s:.4e}"));
        println!(
            "  {:<8} {:<28} = {:.6e} ± {se} {}  (start {:.6e})",
            p.symbol(),
            p.case_path(),
            fit.values[k],
            p.unit(),
            fit.start[k]
        );
    }
    if let Some(c) = &fit.uncertainty.correlation {
        println!("correlation:");
        for (i, p) in fit.params.iter().enumerate() {
            let row: Vec<String> = (0..c.ncols()).map(|j| format!("{:+.3}", c[(i, j)])).collect();
            println!("  {:<8} {}", p.symbol(), row.join(" "));
        }
    }
    for (i, j, c) in fit.uncertainty.unidentifiable_pairs() {
        println!(
            "  {} and {} are not separately identifiable from {} (correlation {c:+.3})",
            fit.params[i].symbol(),
            fit.params[j].symbol(),
            signals.join(", ")
        );
    }
    let (scheme, step) = fit.fd;
    let noise =
        fit.noise.map_or("given by --fd-step".to_string(), |e| format!("noise level {e:.2e}"));
    println!(
        "{}; finite differences: {} with step {step:.2e} ({noise})",
        fit.method.name(),
        scheme.name()
    );
    for f in &fit.failed {
        let values: Vec<String> = f.values.iter().map(|v| format!("{v:.6e}")).collect();
        println!("  failed evaluation at ({}): {}", values.join(", "), f.reason);
    }
    let iterations = fit.iterations.len().saturating_sub(1);
    println!(
        "objective {:.4e} (start {:.4e}); {iterations} iterations, {} evaluations, {} runs, {seconds:.1} s",
        fit.objective.1, fit.objective.0, fit.work.evaluations, fit.work.runs
    );
    println!("stopped: {}", fit.stop);
    println!("wrote {} in {} (runs in evals/)", OUTPUTS.join(", "), dir.display());
}
