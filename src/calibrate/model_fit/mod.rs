//! Calibration through the model (inverse identification, FEMU): fit the parameters of the
//! material's laws and the friction μ so that the MPM simulation of each shot of a campaign
//! reproduces its measured record (forces, or for bar-loaded cases the gauge signals), together
//! with the homogeneous tests (curves) of the campaign — instead of fitting curves from the
//! 1-wave analysis, which assumes a homogeneous, frictionless, inertia-free specimen.
//!
//! Flow ([`fit_campaign`]; [`fit_model`] is a campaign of one shot): each record is compared
//! on its own time base inside its window (`target`) and weighted by its noise
//! (`campaign`, `noise`); the unknowns — shared law parameters and friction, per shot a
//! friction and a trigger delay on request — live in scaled coordinates with a box
//! (`params`); every parameter point is one case per shot of the study engine, run in
//! parallel batches (or one SLURM job array per batch, `executor`) and never twice
//! (`evaluate`); gradients by finite differences with a step
//! from the run's own noise level (`fd`); Gauss–Newton or argmin's L-BFGS with a
//! backtracking line search inside the box (`solve`); standard errors and correlations from
//! the final Jacobian (`super::stats`); the verdict compares every record's residual with its
//! noise (`verdict`).

pub(crate) mod campaign;
pub(crate) mod evaluate;
pub(crate) mod executor;
pub(crate) mod fd;
pub(crate) mod gauss_newton;
pub(crate) mod noise;
pub(crate) mod one_wave;
pub(crate) mod params;
pub(crate) mod solve;
pub(crate) mod spec;
pub(crate) mod target;
pub(crate) mod verdict;

pub use campaign::{Campaign, Shot};
pub use gauss_newton::FIRST_RADIUS;
pub use params::{Bound, ModelParam, Unknown};
pub use spec::CampaignSpec;
pub use target::{Align, Signal, Target};

use std::path::Path;
use std::time::Instant;

use nalgebra::DMatrix;

use crate::limits;
use crate::shpb::bars::{gauge_record_end, RECORD_LEAD_IN};
use crate::shpb::case::LoadingKind;
use crate::shpb::run::read_pulse;
use crate::shpb::Case;
use crate::signal::TableError;
use crate::study::slurm::SlurmError;
use crate::study::{CaseRunner, StudyError};

use super::stats::Uncertainty;
use super::CalibrateError;
use campaign::Prepared;
use evaluate::{Evaluated, Evaluator, Outcome};
use executor::Executor;
use fd::{linearize, Scheme};
use params::Coordinates;
use solve::{minimise, FailedEvaluation, IterationRecord, Method, SolveOptions};
use target::Window;
use verdict::Verdict;

pub use evaluate::FitProgress;

/// Why a model fit could not start or went wrong.
#[derive(Debug, thiserror::Error)]
pub enum ModelFitError {
    /// The target table is malformed (the message names the line or the columns).
    #[error(transparent)]
    Table(#[from] TableError),
    /// The target is unusable for the fit.
    #[error("{0}")]
    Target(String),
    /// An option or start value is out of range (the message names it and the range).
    #[error("{0}")]
    BadOption(String),
    /// The curve fit of `--start-from` failed.
    #[error("--start-from: {0}")]
    Curve(#[from] CalibrateError),
    /// The evaluations could not be written or read.
    #[error(transparent)]
    Study(#[from] StudyError),
    /// A round of runs could not be written or submitted to SLURM.
    #[error(transparent)]
    Slurm(#[from] SlurmError),
    /// The run at the start failed: nothing to fit from.
    #[error("the run at the start failed: {0}")]
    StartFailed(String),
    /// The signals do not depend on the parameters.
    #[error("{0}")]
    NotIdentifiable(String),
    /// A finite-difference gradient could not be formed.
    #[error("finite-difference gradient: {0}")]
    Gradient(String),
    /// The optimiser failed.
    #[error("optimiser: {0}")]
    Optimizer(String),
}

impl ModelFitError {
    /// True for user mistakes (exit code 2), false for a fit that went wrong (exit code 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            Self::Table(_) | Self::Target(_) | Self::BadOption(_) => true,
            Self::Slurm(e) => {
                matches!(e, SlurmError::BadOption { .. } | SlurmError::BadPath { .. })
            }
            Self::Curve(e) => !matches!(
                e,
                CalibrateError::NotConverged { .. }
                    | CalibrateError::Optimizer(_)
                    | CalibrateError::Driver(_)
            ),
            _ => false,
        }
    }
}

/// How to fit.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelFitOptions {
    /// The parameters shared by every shot.
    pub fit: Vec<ModelParam>,
    /// Start values of `fit` (one each); `None`: the first shot's case's values.
    pub start: Option<Vec<f64>>,
    /// Fit every shot's own friction instead of a shared one (`friction` must not be in `fit`).
    pub friction_per_shot: bool,
    /// The residual window of [`fit_model`]'s one shot; `None`: the whole target.
    pub window: Option<Window>,
    /// Time alignment of [`fit_model`]'s one shot.
    pub align: Align,
    /// The minimisation method.
    pub method: Method,
    /// Finite-difference scheme.
    pub scheme: Scheme,
    /// Finite-difference step in the coordinates (relative to the start for the law's
    /// parameters, `FRICTION_SCALE ×` it for μ); `None`: from the run's noise level.
    pub step: Option<f64>,
    /// Runs at once; `None`: one per core.
    pub jobs: Option<usize>,
    /// Iteration limit.
    pub max_iterations: u64,
}

impl Default for ModelFitOptions {
    fn default() -> Self {
        Self {
            fit: ModelParam::EQ10.to_vec(),
            start: None,
            friction_per_shot: false,
            window: None,
            align: Align::None,
            method: Method::GaussNewton,
            scheme: Scheme::Forward,
            step: None,
            jobs: None,
            max_iterations: 30,
        }
    }
}

/// One shot of a finished fit.
#[derive(Clone, Debug, PartialEq)]
pub struct ShotFit {
    /// The shot's name.
    pub name: String,
    /// Its case with the fitted values set.
    pub case: Case,
    /// The signals fitted.
    pub signals: Vec<Signal>,
    /// The record (all its times; the residuals use those inside the window).
    pub target: Target,
    /// The rows of the record inside the window.
    pub rows: std::ops::Range<usize>,
    /// The model on the record's time base at the start and at the fit.
    pub curves: (target::ModelCurves, target::ModelCurves),
}

/// The outcome of a model fit.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelFit {
    /// The unknowns and their coordinates.
    pub coordinates: Coordinates,
    /// Start values.
    pub start: Vec<f64>,
    /// Fitted values.
    pub values: Vec<f64>,
    /// Per unknown, the bound it ended on (if any): not an estimate, its standard error is
    /// not given.
    pub at_bound: Vec<Option<Bound>>,
    /// Standard errors and correlations (Gauss–Newton, from the final Jacobian; the unknowns
    /// on a bound held fixed).
    pub uncertainty: Uncertainty,
    /// Per shot.
    pub shots: Vec<ShotFit>,
    /// The campaign's curves with the model stress at the start and at the fit, Pa.
    pub curves: Vec<(campaign::CurveTest, Vec<f64>, Vec<f64>)>,
    /// Every record's residual against its noise.
    pub verdict: Verdict,
    /// Objective at the start and at the fit.
    pub objective: (f64, f64),
    /// Residual points.
    pub points: usize,
    /// The iterations.
    pub iterations: Vec<IterationRecord>,
    /// Evaluations that failed inside the line searches, with their parameters.
    pub failed: Vec<FailedEvaluation>,
    /// Why the minimisation stopped.
    pub stop: String,
    /// The method used.
    pub method: Method,
    /// Finite-difference scheme and step used.
    pub fd: (Scheme, f64),
    /// The run's noise level (RMS scaled residual between thread counts), if it was measured.
    pub noise: Option<f64>,
    /// Runs asked for and simulations run by this call.
    pub work: FitProgress,
    /// Ids of the runs read back from an earlier call instead of run.
    pub reused: Vec<String>,
}

impl ModelFit {
    /// The fitted value of the shared parameter `param`, if it was fitted.
    pub fn value_of(&self, param: ModelParam) -> Option<f64> {
        let k = self.coordinates.unknowns().iter().position(|u| *u == Unknown::Shared(param))?;
        Some(self.values[k])
    }

    /// The fitted case of the first shot (its `[material]` and `[contact]` tables are ready for
    /// a case file).
    pub fn case(&self) -> &Case {
        &self.shots[0].case
    }
}

/// Check the signals against the case: gauge signals need a bar-loaded case (the virtual
/// SHPB, `[loading] kind = "bars"`), and they are on the incident gauge's time base while the
/// forces are on the simulation's, so one target holds one kind.
pub(crate) fn check_signals(case: &Case, signals: &[Signal]) -> Result<(), ModelFitError> {
    let Some(gauge) = signals.iter().find(|s| s.is_gauge()) else { return Ok(()) };
    if case.loading.kind != LoadingKind::Bars {
        return Err(ModelFitError::BadOption(format!(
            "--signal {}: gauge signals need a bar-loaded case ([loading] kind = \"bars\", the \
             virtual SHPB); this case is loaded by a prescribed velocity: fit f_i, f_t or f_a",
            gauge.symbol()
        )));
    }
    match signals.iter().find(|s| !s.is_gauge()) {
        Some(force) => Err(ModelFitError::BadOption(format!(
            "--signal: {} and {} are on different time bases (the simulation's and the \
             incident gauge's): fit the forces or the gauges",
            force.symbol(),
            gauge.symbol()
        ))),
        None => Ok(()),
    }
}

/// The last time (s) the run of `case` records `signals` at: loading.end_time for forces, the
/// end of the gauge record (on the incident gauge's time base) for gauges.
fn record_end(case: &Case, signals: &[Signal]) -> Result<f64, ModelFitError> {
    let end = case.loading.end_time;
    if !signals.iter().any(|s| s.is_gauge()) {
        return Ok(end);
    }
    let origin = match &case.loading.incident_pulse {
        None => RECORD_LEAD_IN,
        Some(path) => {
            read_pulse(Path::new(path)).map_err(|e| ModelFitError::BadOption(e.to_string()))?.1
        }
    };
    Ok(gauge_record_end(&case.rig(), origin, end))
}

/// Check the options before anything runs.
fn check_options(options: &ModelFitOptions) -> Result<(), ModelFitError> {
    let iterations = options.max_iterations;
    if !(1..=limits::MAX_MODEL_FIT_ITERATIONS).contains(&iterations) {
        return Err(ModelFitError::BadOption(format!(
            "--max-iterations {iterations}: must be >= 1 and <= {} (docs/limits.md)",
            limits::MAX_MODEL_FIT_ITERATIONS
        )));
    }
    if let Some(jobs) = options.jobs {
        if !(1..=limits::MAX_MODEL_FIT_JOBS).contains(&jobs) {
            return Err(ModelFitError::BadOption(format!(
                "-j {jobs}: must be >= 1 and <= {} (docs/limits.md)",
                limits::MAX_MODEL_FIT_JOBS
            )));
        }
    }
    if let Some(h) = options.step {
        limits::FD_STEP.check(h).map_err(|e| {
            ModelFitError::BadOption(format!("--fd-step {}: {}", limits::number(h), e.allowed))
        })?;
    }
    if options.friction_per_shot && options.fit.contains(&ModelParam::Friction) {
        return Err(ModelFitError::BadOption(
            "friction_per_shot = true fits every shot's own friction: remove `friction` from the \
             shared parameters"
                .into(),
        ));
    }
    if let Some(start) = &options.start {
        if start.len() != options.fit.len() {
            return Err(ModelFitError::BadOption(format!(
                "{} start values for {} parameters",
                start.len(),
                options.fit.len()
            )));
        }
    }
    Ok(())
}

/// Check every shot before anything runs: its signals, the laws' parameters and the record's
/// time span against the case's end time; and that the shots agree on what they share.
fn check_campaign(campaign: &Campaign, options: &ModelFitOptions) -> Result<(), ModelFitError> {
    let Some(first) = campaign.shots.first() else {
        return Err(ModelFitError::BadOption("a campaign needs at least one [[shot]]".into()));
    };
    for shot in &campaign.shots {
        let named = |e: ModelFitError| match e {
            ModelFitError::BadOption(m) => {
                ModelFitError::BadOption(format!("shot {}: {m}", shot.name))
            }
            other => other,
        };
        check_shot(shot, options).map_err(named)?;
        if let Some(key) = disagreement(&first.case, &shot.case) {
            return Err(ModelFitError::BadOption(format!(
                "shot {}: `{key}` differs from shot {}'s: the shots share the law and the \
                 contact (they may differ in loading, rig, specimen size and temperature)",
                shot.name, first.name
            )));
        }
    }
    Ok(())
}

/// Check one shot: signals, parameters, window.
fn check_shot(shot: &Shot, options: &ModelFitOptions) -> Result<(), ModelFitError> {
    let base = &shot.case;
    check_signals(base, &shot.target.signal_list())?;
    let laws = super::Param::of(&base.material).map_err(ModelFitError::Curve)?;
    for param in &options.fit {
        if let ModelParam::Law(p) = param {
            if !base.material.plasticity {
                return Err(ModelFitError::BadOption(
                    "--fit: the case's material has plasticity = false: no hardening law to fit"
                        .into(),
                ));
            }
            if !laws.contains(p) {
                return Err(ModelFitError::BadOption(format!(
                    "--fit: `{}` ({}) is not a parameter of the case's material: it needs {}",
                    p.symbol(),
                    p.case_name(),
                    p.requires()
                )));
            }
        }
    }
    let last = shot
        .window
        .map_or(f64::INFINITY, |w| w.end_s)
        .min(shot.target.time.last().copied().unwrap_or(0.0));
    let end = record_end(base, &shot.target.signal_list())?;
    if last > end * (1.0 + 1e-9) {
        let what = if shot.target.signals.iter().any(|(s, _)| s.is_gauge()) {
            "the end of the case's gauge record (loading.end_time plus the waves' transit to the gauges)"
        } else {
            "the case's loading.end_time"
        };
        return Err(ModelFitError::BadOption(format!(
            "the residual window reaches t = {last:e} s, beyond {what} = {end:e} s: give \
             --window T0,T1 inside it or a longer case"
        )));
    }
    Ok(())
}

/// The first key of `[material]` (but its initial temperature) or `[contact]` in which `other`
/// differs from `first`.
fn disagreement(first: &Case, other: &Case) -> Option<String> {
    let mut material = other.material.clone();
    material.initial_temperature = first.material.initial_temperature;
    let tables = [
        ("material", serde_json::to_value(&first.material), serde_json::to_value(&material)),
        ("contact", serde_json::to_value(&first.contact), serde_json::to_value(&other.contact)),
    ];
    for (table, a, b) in tables {
        let (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) = (a, b) else {
            continue;
        };
        let keys = a.keys().chain(b.keys());
        if let Some(key) = keys.into_iter().find(|k| a.get(*k) != b.get(*k)) {
            return Some(format!("{table}.{key}"));
        }
    }
    None
}

/// The unknowns of the fit and their start values: the shared parameters, then per shot its
/// friction (if per shot) and its trigger delay (if asked for).
fn unknowns(campaign: &Campaign, options: &ModelFitOptions) -> (Vec<Unknown>, Vec<f64>) {
    let first = &campaign.shots[0].case;
    let mut unknowns: Vec<Unknown> = options.fit.iter().map(|&p| Unknown::Shared(p)).collect();
    let mut start =
        options.start.clone().unwrap_or_else(|| options.fit.iter().map(|p| p.get(first)).collect());
    for (k, shot) in campaign.shots.iter().enumerate() {
        if options.friction_per_shot {
            unknowns.push(Unknown::ShotFriction(k));
            start.push(shot.case.contact.friction);
        }
        if shot.time_offset {
            unknowns.push(Unknown::TimeOffset(k));
            start.push(0.0);
        }
    }
    (unknowns, start)
}

/// Fit `options.fit` of `base` to the one `target`, running the evaluations by `runner` into
/// `dir` (`dir/cases/<id>/`, the noise run in `dir/noise/`): a campaign of one shot.
pub fn fit_model(
    base: &Case,
    target: Target,
    options: &ModelFitOptions,
    dir: &Path,
    runner: &dyn CaseRunner,
    observe: &(dyn Fn(FitProgress) + Sync),
) -> Result<ModelFit, ModelFitError> {
    fit_campaign(&one_shot(base, target, options), options, dir, runner, observe)
}

/// The campaign of the one shot `base` with its record `target`, in `options.window`, aligned
/// by `options.align`.
pub(crate) fn one_shot(base: &Case, target: Target, options: &ModelFitOptions) -> Campaign {
    let shot = Shot {
        name: base.name.clone(),
        case: base.clone(),
        target,
        window: options.window,
        align: options.align,
        weight: 1.0,
        time_offset: false,
        noise: None,
    };
    Campaign { shots: vec![shot], curves: Vec::new() }
}

/// Fit `options.fit` (and the per-shot unknowns) to every record of `campaign`, running the
/// evaluations by `runner` in this process, `options.jobs` at once, into `dir`
/// (`dir/cases/<id>/`, the noise run in `dir/noise/`); `observe` hears after every finished run.
pub fn fit_campaign(
    campaign: &Campaign,
    options: &ModelFitOptions,
    dir: &Path,
    runner: &dyn CaseRunner,
    observe: &(dyn Fn(FitProgress) + Sync),
) -> Result<ModelFit, ModelFitError> {
    let executor = Executor::Local { runner, jobs: options.jobs };
    fit_campaign_on(campaign, options, dir, &executor, observe)
}

/// [`fit_campaign`] with its runs simulated by `executor` (in this process, or on SLURM).
pub fn fit_campaign_on(
    campaign: &Campaign,
    options: &ModelFitOptions,
    dir: &Path,
    executor: &Executor,
    observe: &(dyn Fn(FitProgress) + Sync),
) -> Result<ModelFit, ModelFitError> {
    let started = Instant::now();
    check_options(options)?;
    check_campaign(campaign, options)?;
    let (unknowns, start) = unknowns(campaign, options);
    let names: Vec<String> = campaign.shots.iter().map(|s| s.name.clone()).collect();
    let coordinates = Coordinates::new(&unknowns, &start, &names)?;
    let n = coordinates.len();
    let prepared = Prepared::new(campaign, n)?;
    let eval = Evaluator::new(campaign, prepared, coordinates, dir, executor, observe);
    let u0 = vec![0.0; n];
    let at_start = evaluated_at(&eval, &u0, ModelFitError::StartFailed)?;
    let (noise, step) = match options.step {
        Some(h) => (None, h),
        None => {
            let noise = eval.noise(&u0)?;
            (Some(noise), options.scheme.step_for_noise(noise))
        }
    };
    let solve = SolveOptions {
        method: options.method,
        scheme: options.scheme,
        step,
        max_iterations: options.max_iterations,
    };
    let first = linearize(&eval, &u0, options.scheme, step)?;
    let objective_start = first.cost;
    let solution = minimise(&eval, first, &solve, started)?;
    let last = if solution.last.u == solution.u {
        solution.last.clone()
    } else {
        linearize(&eval, &solution.u, options.scheme, step)?
    };
    let at_fit = evaluated_at(&eval, &solution.u, ModelFitError::Optimizer)?;
    let coordinates = eval.coordinates();
    let at_bound: Vec<Option<Bound>> =
        (0..n).map(|k| coordinates.bound_of(k, &solution.u)).collect();
    let uncertainty = uncertainty_of_free(coordinates, &last, &at_bound);
    let shots = shot_fits(&eval, &solution.u, &at_start, &at_fit);
    let curves = campaign
        .curves
        .iter()
        .zip(at_start.curves.iter().zip(&at_fit.curves))
        .map(|(c, (a, b))| (c.clone(), a.clone(), b.clone()))
        .collect();
    Ok(ModelFit {
        coordinates: coordinates.clone(),
        start,
        values: coordinates.values(&solution.u),
        at_bound,
        uncertainty,
        shots,
        curves,
        verdict: Verdict::new(eval.campaign(), eval.prepared(), &at_fit, eval.coordinates().len()),
        objective: (objective_start, solution.cost),
        points: eval.prepared().len(eval.campaign()),
        iterations: solution.iterations,
        failed: solution.failed,
        stop: solution.stop,
        method: options.method,
        fd: (options.scheme, step),
        noise,
        work: eval.progress(),
        reused: eval.reused(),
    })
}

/// The evaluation at `u` (run, or read back), or why it failed as the error `failed` makes of
/// the reason.
fn evaluated_at(
    eval: &Evaluator,
    u: &[f64],
    failed: fn(String) -> ModelFitError,
) -> Result<Evaluated, ModelFitError> {
    let outcome = eval.evaluate(&[u.to_vec()]).map_err(|e| failed(e.to_string()))?;
    match outcome[0].as_ref() {
        Outcome::Ok(e) => Ok(e.clone()),
        Outcome::Failed(why) => Err(failed(why.clone())),
    }
}

/// The shots of the fit: fitted cases, records and models at the start and at the fit.
fn shot_fits(eval: &Evaluator, u: &[f64], start: &Evaluated, fit: &Evaluated) -> Vec<ShotFit> {
    let campaign = eval.campaign();
    (0..campaign.shots.len())
        .map(|k| {
            let shot = &campaign.shots[k];
            ShotFit {
                name: shot.name.clone(),
                case: eval.case(k, u),
                signals: shot.target.signal_list(),
                target: shot.target.clone(),
                rows: eval.prepared().shots[k].comparison.rows(),
                curves: (start.shots[k].clone(), fit.shots[k].clone()),
            }
        })
        .collect()
}

/// Standard errors and correlations of the unknowns not on a bound (those on a bound are held
/// fixed: no standard error, no correlation), from the Jacobian of `lin` in the unknowns'
/// units (`∂r/∂p = ∂r/∂u / (dp/du)`).
fn uncertainty_of_free(
    coordinates: &Coordinates,
    lin: &fd::Linearization,
    at_bound: &[Option<Bound>],
) -> Uncertainty {
    let free: Vec<usize> = (0..at_bound.len()).filter(|&k| at_bound[k].is_none()).collect();
    let n = at_bound.len();
    let mut j = lin.jacobian.select_columns(free.iter());
    for (c, &k) in free.iter().enumerate() {
        let factor = coordinates.derivative(k);
        j.column_mut(c).iter_mut().for_each(|x| *x /= factor);
    }
    let reduced = Uncertainty::gauss_newton(&j, &lin.residuals);
    let mut std_errors = vec![None; n];
    for (c, &k) in free.iter().enumerate() {
        std_errors[k] = reduced.std_errors[c];
    }
    let correlation = reduced.correlation.map(|r| {
        let mut full = DMatrix::from_element(n, n, f64::NAN);
        for (a, &i) in free.iter().enumerate() {
            for (b, &k) in free.iter().enumerate() {
                full[(i, k)] = r[(a, b)];
            }
        }
        full
    });
    Uncertainty { std_errors, correlation }
}
