//! `shpb-study calibrate --model CASE.toml TARGET.csv …`: fit hardening parameters and friction
//! through the MPM model to a measured force history or gauge record (see `calibrate --help`). Parsing, checks,
//! the progress bar and the output files; the fit is `shpb_study::calibrate::fit_model`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use shpb_study::calibrate::curve::{fit_warnings, TestConditions};
use shpb_study::calibrate::model_fit::executor::Executor;
use shpb_study::calibrate::model_fit::fd::Scheme;
use shpb_study::calibrate::model_fit::params::ModelParam;
use shpb_study::calibrate::model_fit::solve::Method;
use shpb_study::calibrate::model_fit::spec::{target_section, CampaignSpec};
use shpb_study::calibrate::model_fit::target::{Align, Signal, Target, Window};
use shpb_study::calibrate::model_fit::{check_signals, fit_campaign_on, one_shot, FitProgress};
use shpb_study::calibrate::{
    calibrate, Curve, FitOptions, ModelFit, ModelFitError, ModelFitOptions, Param,
};
use shpb_study::shpb::analysis::initial_section;
use shpb_study::shpb::Case;
use shpb_study::study::SolverRunner;

use super::calibrate_input::{curve_of, read_table, Common};
use super::fit_outputs::{print_summary, verdict_text, write_all, Layout, OUTPUTS};
use super::slurm::FitSlurmArgs;
use super::{bad, failed, CliResult};

/// The options of a model fit (all need `--model`).
#[derive(clap::Args, Debug)]
pub struct ModelArgs {
    /// Fit through the MPM model of this case file (TOML or YAML): FILE is then the TARGET.
    #[arg(long, value_name = "CASE.toml", conflicts_with = "campaign")]
    pub model: Option<PathBuf>,
    /// Fit through the model to every shot and curve of this campaign file (TOML or YAML; see
    /// the campaign section above); no FILE arguments.
    #[arg(long, value_name = "CAMPAIGN.toml")]
    pub campaign: Option<PathBuf>,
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
    /// preconditioned by the start's Jacobian); both with argmin's backtracking line search,
    /// inside every parameter's range [default: gauss-newton].
    #[arg(long)]
    pub method: Option<String>,
    /// Finite differences: forward (n+1 runs per gradient) or central (2n+1) [default: forward].
    #[arg(long)]
    pub fd: Option<String>,
    /// Finite-difference step in the fit's coordinates, > 0 and <= 0.1: relative for y0, y_inf, h,
    /// eta; 0.1 × it for friction [default: from the run's noise level].
    #[arg(long = "fd-step", value_name = "REL")]
    pub fd_step: Option<f64>,
    /// Runs at once, >= 1 and <= 1024 [default: one per core].
    #[arg(short = 'j', long = "jobs")]
    pub jobs: Option<usize>,
    /// Start the hardening parameters from the curve fit of this stress–strain curve (same
    /// format as a curve fit's FILE), or of a force history with displacement_m and f_t_N (a
    /// run's history.csv) read as the 1-wave analysis does: a homogeneous specimen, strain d/l0,
    /// stress f_t/A0 (true measures by volume constancy), A0 = V0/l0 of the case's mesh.
    /// --curve and --from-strain apply.
    #[arg(long = "start-from", requires = "model", value_name = "CURVE.csv")]
    pub start_from: Option<PathBuf>,
    /// Iteration limit, >= 1 and <= 1000.
    #[arg(long = "max-iterations", value_name = "N")]
    pub max_iterations: Option<u64>,
    /// The runs on SLURM.
    #[command(flatten)]
    pub slurm: FitSlurmArgs,
}

/// Run the model fit of `case_path` to the one target.
pub fn run(case_path: &Path, common: &Common, args: &ModelArgs) -> CliResult {
    let executor = executor(args, case_path)?;
    let (case, target, options) = load(case_path, common, args)?;
    let source = common.target.display().to_string();
    let campaign = one_shot(&case, target, &options);
    execute(common.output, &source, Layout::OneShot, |evals, observe| {
        fit_campaign_on(&campaign, &options, evals, &executor, observe)
    })
}

/// Run the campaign fit of the campaign file `path`.
pub fn run_campaign(path: &Path, fit: Option<&str>, output: &Path, args: &ModelArgs) -> CliResult {
    let executor = executor(args, path)?;
    let spec = CampaignSpec::read(path, fit).map_err(bad)?;
    spec.campaign.warnings().iter().for_each(|w| eprintln!("warning: {w}"));
    let options = spec.options(options(args, None)?);
    let source = path.display().to_string();
    execute(output, &source, Layout::Campaign, |evals, observe| {
        fit_campaign_on(&spec.campaign, &options, evals, &executor, observe)
    })
}

/// Where the runs of the fit of the file `path` are simulated: on SLURM (job arrays named
/// after the file) with --slurm, else here, -j at once.
fn executor(args: &ModelArgs, path: &Path) -> CliResult<Executor<'static>> {
    let name = path.file_stem().map_or("fit".into(), |s| s.to_string_lossy());
    Ok(match args.slurm.executor(&name)? {
        Some(slurm) => Executor::Slurm(slurm),
        None => Executor::Local { runner: &SolverRunner, jobs: args.jobs },
    })
}

/// Run `fit` with a progress bar into `output/evals`, write the outputs and report; exit code 1
/// (the outputs written) when the model does not explain the records.
fn execute(
    output: &Path,
    source: &str,
    layout: Layout,
    fit: impl FnOnce(&Path, &(dyn Fn(FitProgress) + Sync)) -> Result<ModelFit, ModelFitError>,
) -> CliResult {
    super::output_dir(output)?;
    let _lock = super::lock_dir(output)?;
    remove_outputs(output)?;
    let bar = evaluation_bar();
    let observe = |p: FitProgress| {
        bar.set_length(p.evaluations as u64);
        bar.set_position(p.done as u64);
        bar.set_message(format!("{} simulated, objective {:.4e}", p.runs, p.best_objective));
    };
    let clock = Instant::now();
    let result = fit(&output.join("evals"), &observe);
    bar.finish_and_clear();
    let fit = result.map_err(|e| {
        let message = format!("{source}: {e}");
        if e.is_bad_input() {
            bad(message)
        } else {
            failed(message)
        }
    })?;
    write_all(output, &fit, source, layout)?;
    print_summary(&fit, clock.elapsed().as_secs_f64(), output, layout);
    if fit.verdict.explains() {
        Ok(())
    } else {
        Err(failed(format!("{source}: {}", verdict_text(&fit))))
    }
}

/// Remove an earlier fit's outputs, so that a fit that stops early never leaves them looking
/// like its own (the evaluations in evals/ stay: they are reused).
fn remove_outputs(dir: &Path) -> CliResult {
    let removed = shpb_study::output::remove_files(dir, OUTPUTS)
        .and_then(|()| remove_folder(&dir.join("shots")))
        .and_then(|()| remove_folder(&dir.join("curves")));
    removed.map_err(|e| {
        failed(format!("cannot remove an earlier fit's outputs in {}: {e}", dir.display()))
    })
}

/// Remove `dir` if it exists.
fn remove_folder(dir: &Path) -> std::io::Result<()> {
    match std::fs::remove_dir_all(dir) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

/// The options every fit through the model takes from the command line (`fit`: the shared
/// parameters, if known here).
fn options(args: &ModelArgs, fit: Option<Vec<ModelParam>>) -> CliResult<ModelFitOptions> {
    Ok(ModelFitOptions {
        fit: fit.unwrap_or_else(|| ModelParam::EQ10.to_vec()),
        window: args.window.as_deref().map(str::parse::<Window>).transpose().map_err(bad)?,
        align: args.align.as_deref().map_or(Ok(Align::None), str::parse).map_err(bad)?,
        method: args.method.as_deref().map_or(Ok(Method::GaussNewton), str::parse).map_err(bad)?,
        scheme: args.fd.as_deref().map_or(Ok(Scheme::Forward), str::parse).map_err(bad)?,
        step: args.fd_step,
        jobs: args.jobs,
        max_iterations: args.max_iterations.unwrap_or(ModelFitOptions::default().max_iterations),
        ..ModelFitOptions::default()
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
    let target = Target::from_table(&table, signals.as_deref())
        .and_then(|t| t.check_units(&case, target_section(&case)?).map(|()| t))
        .map_err(|e| bad(format!("{name}: {e}")))?;
    let start = start(&case, &fit, common, args)?;
    let test = TestConditions {
        name: format!("the case `{}`", case.name),
        strain_rate: None,
        temperature: case.material.initial_temperature,
    };
    fit_warnings(&[test], &case.material).iter().for_each(|w| eprintln!("warning: {w}"));
    let options = ModelFitOptions { start, ..options(args, Some(fit))? };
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
            ModelParam::Law(h) => Some(*h),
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

impl ModelArgs {
    /// Each option only a fit through the model takes: whether it was given, its flag, and
    /// whether only the fit of one target (`--model`) takes it.
    fn given(&self) -> [(bool, &'static str, bool); 10] {
        [
            (self.signal.is_some(), "--signal", true),
            (self.window.is_some(), "--window", true),
            (self.align.is_some(), "--align", true),
            (self.start_from.is_some(), "--start-from", true),
            (self.method.is_some(), "--method", false),
            (self.fd.is_some(), "--fd", false),
            (self.fd_step.is_some(), "--fd-step", false),
            (self.jobs.is_some(), "-j", false),
            (self.max_iterations.is_some(), "--max-iterations", false),
            (self.slurm.enabled(), "--slurm", false),
        ]
    }

    /// The first option given that only a fit through the model takes, if any.
    pub fn model_only_option(&self) -> Option<&'static str> {
        self.given().into_iter().find_map(|(given, flag, _)| given.then_some(flag))
    }

    /// The first option given that only the fit of one target (`--model`) takes, if any.
    pub fn one_shot_option(&self) -> Option<&'static str> {
        self.given().into_iter().find_map(|(given, flag, one)| (given && one).then_some(flag))
    }
}
