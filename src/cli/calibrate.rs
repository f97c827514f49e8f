//! `shpb-study calibrate CURVE.csv[@RATE[@T]]... [--fit y0,y_inf,h,eta,...]
//! [--curve true|engineering] [--from-strain X] [--material BASE.toml] [-o DIR]`: fit the
//! hardening law (Eq. 10 or Johnson–Cook) and the rate and thermal factors to one or more
//! stress–strain curves through the uniaxial driver of the J2 law; with `--model CASE.toml` the
//! one file is a force history (or gauge records) and the fit runs through the MPM model (see
//! `calibrate_model`).

use std::path::{Path, PathBuf};
use std::time::Instant;

use shpb_study::calibrate::curve::fit_warnings;
use shpb_study::calibrate::equilibrium::EQUILIBRIUM_TOLERANCE;
use shpb_study::calibrate::{
    calibrate_observed, Bound, CalibrateError, Curve, CurveKind, FitOptions, FitResult, FitStart,
    Param, STRAIN_RATE_COLUMN, TEMPERATURE_COLUMN,
};
use shpb_study::export::FittedRange;
use shpb_study::material::MaterialParams;
use shpb_study::output::csv;
use shpb_study::output::number::{readable, readable_pa};
use shpb_study::output::plot::{plot_panels, Panel, Series};

use super::calibrate_input::{read_curves, Common, CurveArgs};
use super::calibrate_model::ModelArgs;
use super::{bad, failed, CliResult};

/// Fit the hardening law (Eq. 10 or Johnson–Cook) with its strain-rate and thermal factors to
/// one or more stress–strain curves with L-BFGS, or (with --model) fit the MPM model's
/// hardening and friction to measured forces or gauge records.
///
/// Curve fit (no --model): each FILE is a curve CSV, `strain` with `stress_Pa` or `stress_MPa`,
/// or the output of `analyze` (or of `curve`) as it is, compression positive; FILE@RATE gives
/// its true strain rate (1/s), FILE@RATE@T also its initial temperature (K). A campaign's
/// stress_strain.csv from `analyze DIR_OR_GLOB` (a `test` column) is one curve per test, each
/// at the mean of its measured engineering strain rate `strain_rate_1_s` (1/s) over the fitted
/// rows. The law is fitted
/// through its homogeneous uniaxial driver, which assumes a homogeneous, frictionless,
/// inertia-free specimen. Outputs: fit.toml ([material], and the range it was fitted over
/// in a comment line), uncertainty.toml (standard errors, at_bound), fit.csv, fit.png, and the
/// material cards fit.calculix.inp,
/// fit.abaqus.inp and fit.k (SI; see `export`).
///
/// Model fit (--model CASE.toml): one FILE, the TARGET, a CSV with
///   time_s                 sample times, s, strictly increasing (need not be uniform)
///   f_i_N, f_t_N, f_a_N    any of the forces on s_i, on s_t and the averaged force of
///                          Eq. 14, N, compression positive (a run's history.csv is a target)
/// or, for a bar-loaded case ([loading] kind = "bars", the virtual SHPB), the gauge records
///   time_s                 s, on the incident gauge's time base (the incident pulse passes
///                          it 10 µs after the record starts, or at a measured pulse's first time)
///   incident, transmitted  gauge strains, tension positive (bridge volts if the case's gauges
///                          have a gauge factor), as a run's signals.csv and `analyze` have them
/// (--signal gauges); forces and gauges are on different time bases, so not in one fit.
/// Every evaluation is the case with the fitted parameters set, simulated to its
/// loading.end_time as a case of the study engine in DIR/evals/cases/<case_id>/ (no
/// snapshots): the n+1 (forward) or 2n+1 (central) runs of a gradient run in parallel, a
/// finished run is never repeated, so a second call or one after an interruption resumes.
/// Residuals: model (interpolated linearly in its history.csv or signals.csv) minus target at the target times
/// inside --window, each signal divided by its peak |value| there; objective ½ mean(r²).
/// --align onset shifts the model so that the first time its first signal reaches 5 % of its
/// peak coincides with the target's (the moment of contact; a rule, not a fitted parameter).
/// Residuals are weighted by each record's noise (estimated from the samples before each
/// signal's onset, at least 1e-4 of its peak), so a fit that explains its records leaves RMS
/// residuals near 1 × the noise; above 3 × for any record the fit ends with a verdict naming the
/// record, the signal and the worst time window, and exit code 1 (the outputs are written).
/// Parameters: any of the case's laws (y0, y_inf, h, eta, B, n, C, D, p, m) and friction, each
/// inside the range of its case-file key (docs/limits.md; friction in [0, 2]): the optimiser
/// never evaluates outside it, and a parameter that ends on a bound is reported as such, with
/// no standard error. Coordinates p = p0 + s·u with s the start value (0.1 for friction).
/// Start: the case's values (or --material's), or the curve fit of --start-from CURVE.csv.
///
/// Campaign (--campaign CAMPAIGN.toml, TOML or YAML, paths relative to it): several shots and
/// homogeneous tests in one objective, the law and friction shared. Its tables and keys:
///   [fit]        parameters: the shared unknowns, e.g. ["y0", "C", "friction"] (--fit
///                overrides); signal: "gauges" or "f_i,f_a" [default: every signal column];
///                friction_per_shot: true fits each shot its own friction
///   [[shot]]     one per shot (at most 64): name [default: the case file's stem]; case: the
///                shot's case file (rig, striker, specimen, temperature, law, contact);
///                target: its record, as --model reads one; window: [T0, T1] in s; weight
///                (> 0); time_offset: true fits a trigger delay (within ±50 µs, in s); noise:
///                the record's noise in its unit [default: estimated]; align: as --align
///   [[curve]]    a quasi-static or other homogeneous test (at most 64): file, as a curve fit
///                reads a FILE; strain_rate (1/s) and temperature (K) [default: the file's
///                columns, or the law's]; kind: "true" or "engineering"; from_strain; weight;
///                noise (Pa) [default: estimated]
/// The shots must agree on [material] (but initial_temperature) and [contact]. Outputs as for
/// --model, with per shot shots/<name>/fit.csv and fit.png and per curve curves/<name>/.
/// Minimisation (--method): Gauss–Newton steps of the current Jacobian in a trust region
/// (default; a fit that ends with a parameter on a bound it did not start on starts again with
/// that parameter held at its start, then released, and keeps the lower end), or argmin's
/// L-BFGS preconditioned by the Gauss–Newton Hessian at the start with argmin's backtracking
/// Armijo line search. A run that goes unstable is reported with its parameters and cuts the
/// step. The verdict also compares χ² with what the records' noise makes. Finite-difference step: --fd-step, or from the
/// run's noise level ε (the start run repeated with another thread count, in
/// DIR/evals/noise/), 2√ε forward, ε^(1/3) central, at least 1e-6.
/// Outputs in DIR: fit.toml ([material] and [contact] for a case file), uncertainty.toml
/// (standard errors, at_bound, correlations and the pairs not separable, Gauss–Newton),
/// iterations.csv (iteration, parameters, objective, gradient_norm, evaluations, runs, wall_s),
/// fit.csv (time_s and per signal the target, the model at the start and at the fit), fit.png,
/// report.html (parameters, residual against noise per record, figures), and the material
/// cards fit.calculix.inp, fit.abaqus.inp, fit.k (SI; see `export`).
///
/// Examples:
///   shpb-study calibrate studies/experiment.csv
///   shpb-study analyze 'shots/*.csv' -o results/campaign && \
///   shpb-study calibrate results/campaign/stress_strain.csv --curve engineering \
///       --from-strain 0.02 --material base.toml --fit y0,C
///   shpb-study run target.toml -o target && \
///   shpb-study calibrate --model case.toml target/history.csv --signal f_i,f_a \
///       --fit y0,y_inf,h,eta,friction --window 2e-6,80e-6 -j 2 -o results/model-fit
///   shpb-study calibrate --model bar-case.toml lab/signals.csv --signal gauges \
///       --fit y_inf,h,friction --window 290e-6,340e-6 --align onset -o results/gauge-fit
///   shpb-study calibrate --campaign studies/campaign/campaign.toml -o results/campaign
///   shpb-study calibrate --campaign studies/campaign/campaign.toml -o results/campaign \
///       --slurm --time 00:30:00 --cpus-per-task 4     (each round of runs a SLURM job array)
#[derive(clap::Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct Args {
    /// Curve CSVs, fitted together: `strain` with `stress_Pa` or `stress_MPa`, or the output
    /// of `analyze` (or of `curve`) as it is; compression positive. `FILE@RATE` gives the
    /// file's constant true strain rate in 1/s (> 0), `FILE@RATE@T` also its initial
    /// temperature in K (> 0); or the file groups its rows into curves by its
    /// `strain_rate_1_s` and `initial_temperature_K` columns. An `analyze` output (a time
    /// series, `time_s`) is one test at the mean of its measured `strain_rate_1_s` over the
    /// fitted rows (`@RATE` overrides it). A campaign's combined table (`analyze DIR_OR_GLOB`'s
    /// stress_strain.csv, text `test` column) is one curve per test, each at the mean of its
    /// own measured engineering `strain_rate_1_s` over its fitted rows (its loading branch
    /// from --from-strain; no `@RATE`), from the `initial_temperature_K` of its rows if the
    /// table has that column (else the base's); a test needs at least 3 fitted points. With
    /// --model: the one TARGET.csv.
    #[arg(required_unless_present = "campaign", value_name = "CURVE.csv[@RATE[@T]]")]
    curves: Vec<String>,
    /// Parameters to fit, comma separated, from y0, y_inf, h, eta (Eq. 10), B, n (Johnson–Cook
    /// hardening), C (Johnson–Cook rate), D, p (Cowper–Symonds), m (thermal softening); the
    /// rest from the base [default: every parameter of the base material's laws]. With
    /// --model or --campaign: any of these and friction [default: y0,y_inf,h,eta, or the
    /// campaign's [fit] parameters].
    #[arg(long)]
    fit: Option<String>,
    /// Which measures the curve is in (and which pair of analyze's columns to use).
    #[arg(long = "curve", value_name = "true|engineering", default_value = "true")]
    curve_kind: String,
    /// Fit from this strain on. Default: an `analyze` output (time_s and equilibrium_ratio
    /// columns) from where its specimen is in equilibrium, the first row after the first
    /// stress peak of the rise from which |equilibrium_ratio| stays within 0.1 (the 1-wave
    /// stress then within 5 % of the faces' mean); any other curve from its first point.
    /// With --model: 0.
    #[arg(long)]
    from_strain: Option<f64>,
    /// Base material: TOML with a `[material]` table (a case file works); default Table 1.
    #[arg(long)]
    material: Option<PathBuf>,
    /// Number of starts: the data estimate plus deterministic perturbations; the best is kept.
    #[arg(long, default_value_t = 1, conflicts_with = "model")]
    starts: usize,
    /// Output directory for fit.toml, uncertainty.toml, fit.csv and fit.png (and the model fit's
    /// other files).
    #[arg(short, long, default_value = "results/calibration")]
    output: PathBuf,
    /// The model fit's options.
    #[command(flatten)]
    model: ModelArgs,
}

/// The `[material]` table of fit.toml.
#[derive(serde::Serialize, serde::Deserialize)]
struct MaterialTable {
    material: MaterialParams,
}

/// Run `calibrate`.
pub fn run(args: &Args) -> CliResult {
    if let Some(case) = &args.model.model {
        return run_model(case, args);
    }
    if let Some(campaign) = &args.model.campaign {
        return run_campaign(campaign, args);
    }
    if let Some(flag) = args.model.model_only_option() {
        return Err(bad(format!("{flag} needs --model CASE.toml or --campaign CAMPAIGN.toml")));
    }
    let (curves, options) = load(args)?;
    super::output_dir(&args.output)?;
    let _lock = super::lock_dir(&args.output)?;
    let clock = Instant::now();
    let bar = indicatif::ProgressBar::new(options.starts as u64);
    if options.starts > 1 {
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("starts {bar:30} {pos}/{len}  ETA {eta}")
        {
            bar.set_style(style);
        }
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let fit = calibrate_observed(&curves, &options, &|k| bar.set_position(k as u64));
    bar.finish_and_clear();
    let fit = fit.map_err(|e| {
        let message = format!("{}: {e}", args.curves.join(", "));
        if is_bad_input(&e) {
            bad(message)
        } else {
            failed(message)
        }
    })?;
    let seconds = clock.elapsed().as_secs_f64();
    let elastic = args.material.is_none().then(|| table1_elastic(&options.base));
    write(args, &curves, &fit, elastic.as_deref())?;
    let points = curves.iter().map(Curve::len).sum();
    if let Some(note) = &elastic {
        println!("{note}");
    }
    for (k, curve) in curves.iter().enumerate() {
        println!("{}", fitted_range(k, curve, args.from_strain));
    }
    report(&fit, curves.len(), points, seconds, &args.output);
    Ok(())
}

/// The note of a fit without --material: the elastic constants are Table 1's.
fn table1_elastic(base: &MaterialParams) -> String {
    format!(
        "no --material: the elastic constants are Table 1's (E = {}, ν = {}); give \
         --material with the specimen's own (a case file works)",
        readable_pa(base.youngs_modulus),
        readable(base.poisson_ratio, "")
    )
}

/// Which part of curve `k` was fitted, and why.
fn fitted_range(k: usize, curve: &Curve, from_strain: Option<f64>) -> String {
    let (first, last) = (curve.strain.first(), curve.strain.last());
    let (first, last) = (first.copied().unwrap_or(0.0), last.copied().unwrap_or(0.0));
    let label = curve.conditions().map_or(String::new(), |c| format!(" ({c})"));
    let why = match (from_strain, curve.equilibrium) {
        (Some(from), _) => format!("from --from-strain {from}"),
        (None, Some(at)) => format!(
            "from where the specimen is in equilibrium: |equilibrium_ratio| stays within {} \
             from there on, after {}; --from-strain sets another start",
            EQUILIBRIUM_TOLERANCE,
            at.peak_strain.map_or("the rise (it has no overshoot)".to_string(), |e| {
                format!("the first stress peak of the rise (strain {})", readable(e, ""))
            })
        ),
        (None, None) => "its loading branch from its first point".to_string(),
    };
    format!(
        "curve {k}{label}: fitted strain {} to {} ({} points), {why}",
        readable(first, ""),
        readable(last, ""),
        curve.len()
    )
}

/// `at its lower bound (0 Pa)` for a parameter on an end of its range, else `None`.
fn bound_phrase(param: Param, bound: Option<Bound>, base: &MaterialParams) -> Option<String> {
    let bound = bound?;
    let (lower, upper) = param.fit_range(base);
    let end = if bound == Bound::Lower { lower } else { upper };
    let end = match param.unit() {
        "Pa" => readable_pa(end),
        unit => readable(end, if unit == "1" { "" } else { unit }),
    };
    Some(format!("at its {} bound ({})", bound.name(), end.trim()))
}

/// User mistakes, as opposed to a fit that failed.
fn is_bad_input(e: &CalibrateError) -> bool {
    !matches!(
        e,
        CalibrateError::NotConverged { .. }
            | CalibrateError::Optimizer(_)
            | CalibrateError::Driver(_)
    )
}

/// The model fit (`--model CASE.toml`) of the one TARGET file.
fn run_model(case: &Path, args: &Args) -> CliResult {
    let [target] = args.curves.as_slice() else {
        return Err(bad(format!(
            "--model fits one TARGET file, got {}: {}",
            args.curves.len(),
            args.curves.join(", ")
        )));
    };
    let kind: CurveKind = args.curve_kind.parse().map_err(bad)?;
    let common = Common {
        target: Path::new(target),
        fit: args.fit.as_deref().unwrap_or(MODEL_FIT_DEFAULT),
        material: args.material.as_deref(),
        output: &args.output,
        curve: CurveArgs { kind, from_strain: args.from_strain.unwrap_or(0.0) },
    };
    super::calibrate_model::run(case, &common, &args.model)
}

/// The campaign fit (`--campaign CAMPAIGN.toml`): no FILE arguments, and none of the options
/// of a one-target fit (the campaign file gives them per shot).
fn run_campaign(campaign: &Path, args: &Args) -> CliResult {
    if !args.curves.is_empty() {
        return Err(bad(format!(
            "--campaign takes its records from {}; remove the FILE arguments ({})",
            campaign.display(),
            args.curves.join(", ")
        )));
    }
    if let Some(flag) = args.model.one_shot_option() {
        return Err(bad(format!(
            "{flag} applies to --model; a campaign gives it per shot in {}",
            campaign.display()
        )));
    }
    super::calibrate_model::run_campaign(campaign, args.fit.as_deref(), &args.output, &args.model)
}

/// The parameters a model fit fits unless `--fit` says otherwise.
const MODEL_FIT_DEFAULT: &str = "y0,y_inf,h,eta";

/// Read the curves and the base material, parse the options.
fn load(args: &Args) -> CliResult<(Vec<Curve>, FitOptions)> {
    let kind: CurveKind = args.curve_kind.parse().map_err(bad)?;
    let base = super::material(args.material.as_deref())?;
    let fit = match &args.fit {
        Some(list) if list.split(',').any(|p| p.trim() == "friction") => {
            return Err(bad("--fit friction needs --model: a curve fit has no friction to fit"));
        }
        Some(list) => Param::parse_list(list).map_err(bad)?,
        None => Param::of(&base).map_err(bad)?,
    };
    let start = args.from_strain.map_or(FitStart::Equilibrium, FitStart::Strain);
    let mut curves = Vec::new();
    for spec in &args.curves {
        curves.extend(read_curves(spec, kind, start)?);
    }
    let points = curves.iter().map(Curve::len).sum();
    if points <= fit.len() {
        let e = CalibrateError::TooFewPoints { points, parameters: fit.len() };
        return Err(bad(format!("{}: {e}", args.curves.join(", "))));
    }
    for curve in &curves {
        curve.loading(&base).map_err(|e| bad(format!("{}: {e}", args.curves.join(", "))))?;
    }
    let tests: Vec<_> = curves.iter().map(|c| c.test_conditions(&c.label(), &base)).collect();
    for warning in fit_warnings(&tests, &base) {
        eprintln!("warning: {warning}");
    }
    Ok((curves, FitOptions { fit, base, starts: args.starts, ..FitOptions::default() }))
}

/// Write fit.toml, uncertainty.toml, fit.csv and fit.png; fit.toml's comment names the parameters on a bound
/// and, without --material, the elastic constants' source (`elastic`).
fn write(args: &Args, curves: &[Curve], fit: &FitResult, elastic: Option<&str>) -> CliResult {
    let dir = &args.output;
    let table = MaterialTable { material: fit.material.clone() };
    let toml = toml::to_string(&table).map_err(failed)?;
    let points: usize = curves.iter().map(Curve::len).sum();
    let kind = curves.first().map_or(CurveKind::True, |c| c.kind);
    let range = FittedRange::of_curves(curves, &fit.material);
    let header = format!(
        "# Fitted by `shpb-study calibrate` to {} ({} curves, {points} points, {} curve); RMS error {:.4e} Pa.\n\
         # Paste the [material] table into a case file; `shpb-study export` writes it as a finite-element card.\n{}",
        args.curves.join(", "),
        curves.len(),
        kind_name(kind),
        fit.rms,
        range.comment()
    );
    let notes = bound_notes(fit).into_iter().chain(elastic.map(str::to_string));
    let header = notes.fold(header, |h, note| h + "# " + &note + "\n");
    super::write(&dir.join("fit.toml"), (header + &toml).as_bytes())?;
    super::write(&dir.join("uncertainty.toml"), uncertainty_toml(fit)?.as_bytes())?;
    super::export::cards_beside(dir, &fit.material, Some(&range))?;
    let strain_name = match kind {
        CurveKind::True => "strain_true",
        CurveKind::Engineering => "strain_eng",
    };
    let names = [
        "curve",
        STRAIN_RATE_COLUMN,
        TEMPERATURE_COLUMN,
        strain_name,
        "stress_measured_Pa",
        "stress_fitted_Pa",
        "residual_Pa",
    ];
    let mut rows = Vec::with_capacity(points);
    for (k, curve) in curves.iter().enumerate() {
        let temperature = curve.temperature.unwrap_or(fit.material.initial_temperature);
        for i in 0..curve.len() {
            let at = rows.len();
            rows.push([
                k as f64,
                curve.strain_rate.unwrap_or(f64::NAN),
                temperature,
                curve.strain[i],
                curve.stress[i],
                fit.fitted[at],
                fit.residuals[at],
            ]);
        }
    }
    super::write(&dir.join("fit.csv"), csv::rows_text(&names, rows).as_bytes())?;
    let plot = dir.join("fit.png");
    plot_panels(&plot, &panels(curves, fit)).map_err(|e| failed(format!("{}: {e}", plot.display())))
}

/// `true` or `engineering`.
fn kind_name(kind: CurveKind) -> &'static str {
    match kind {
        CurveKind::True => "true",
        CurveKind::Engineering => "engineering",
    }
}

/// Measured against fitted curves, and the residuals.
fn panels(curves: &[Curve], fit: &FitResult) -> [Panel; 2] {
    let mpa = |v: &[f64]| v.iter().map(|s| s * 1e-6).collect::<Vec<f64>>();
    let kind = curves.first().map_or(CurveKind::True, |c| c.kind);
    let x_label = match kind {
        CurveKind::True => "true strain (1)",
        CurveKind::Engineering => "engineering strain (1)",
    };
    let (mut stress, mut residual) = (Vec::new(), Vec::new());
    let mut at = 0;
    for curve in curves {
        let range = at..at + curve.len();
        at = range.end;
        let label = curve.conditions().map_or(String::new(), |c| format!(" ({c})"));
        let series = |name: &str, y: &[f64]| {
            Series::new(format!("{name}{label}"), curve.strain.clone(), mpa(y))
        };
        stress.push(series("measured", &curve.stress));
        stress.push(series("fitted", &fit.fitted[range.clone()]));
        residual.push(series("residual", &fit.residuals[range]));
    }
    [
        Panel {
            title: "Measured and fitted stress (J2 uniaxial driver)".into(),
            x_label: x_label.into(),
            y_label: "stress (MPa)".into(),
            series: stress,
            ..Panel::default()
        },
        Panel {
            title: "Residual fitted − measured".into(),
            x_label: x_label.into(),
            y_label: "residual (MPa)".into(),
            series: residual,
            ..Panel::default()
        },
    ]
}

/// One line per parameter on a bound: what it means and what to do.
fn bound_notes(fit: &FitResult) -> Vec<String> {
    let base = &fit.material;
    fit.fit
        .iter()
        .zip(&fit.bounds)
        .filter_map(|(param, bound)| {
            let phrase = bound_phrase(*param, *bound, base)?;
            Some(format!(
                "{} ({}) is {phrase}: not an estimate (no standard error); the law cannot \
                 separate it from these data: fix it (leave it out of --fit, its value from \
                 --material) or add a test that can",
                param.symbol(),
                param.case_name()
            ))
        })
        .collect()
}

/// uncertainty.toml of a curve fit.
#[derive(serde::Serialize)]
struct CurveUncertainty {
    parameters: Vec<String>,
    names: Vec<String>,
    units: Vec<String>,
    value: Vec<f64>,
    std_error: Vec<f64>,
    at_bound: Vec<String>,
}

/// uncertainty.toml: per parameter its key, unit, value, standard error (NaN on a bound or
/// where JᵀJ is singular) and the bound it sits on ("" if none).
fn uncertainty_toml(fit: &FitResult) -> CliResult<String> {
    let on_bound = |k: usize| fit.bounds.get(k).copied().flatten();
    let table = CurveUncertainty {
        parameters: fit.fit.iter().map(|p| format!("material.{}", p.case_name())).collect(),
        names: fit.fit.iter().map(|p| p.symbol().to_string()).collect(),
        units: fit.fit.iter().map(|p| p.unit().to_string()).collect(),
        value: fit.values.clone(),
        std_error: (0..fit.fit.len())
            .map(|k| match on_bound(k) {
                Some(_) => f64::NAN,
                None => fit.std_errors[k].unwrap_or(f64::NAN),
            })
            .collect(),
        at_bound: (0..fit.fit.len())
            .map(|k| on_bound(k).map_or("", Bound::name).to_string())
            .collect(),
    };
    let header = "# Standard errors sqrt(diag(s² (JᵀJ)⁻¹)), s² = Σr²/(N − n), of the curve fit; a \
                  parameter on a bound (at_bound) is not an estimate and has none.\n";
    Ok(header.to_string() + &toml::to_string(&table).map_err(failed)?)
}

/// Print the parameters with standard errors (or their bound), the RMS error, iterations and
/// time.
fn report(fit: &FitResult, curves: usize, points: usize, seconds: f64, dir: &Path) {
    println!("fitted {} parameters to {curves} curves, {points} points:", fit.fit.len());
    for (k, param) in fit.fit.iter().enumerate() {
        let se = match (bound_phrase(*param, fit.bounds[k], &fit.material), fit.std_errors[k]) {
            (Some(phrase), _) => phrase,
            (None, Some(s)) => format!("± {s:.4e}"),
            (None, None) => "± n/a (not identifiable)".to_string(),
        };
        println!(
            "  {:<6} {:<26} = {:.6e} {} {se}",
            param.symbol(),
            param.case_name(),
            fit.values[k],
            param.unit()
        );
    }
    for note in bound_notes(fit) {
        println!("{note}");
    }
    let start: Vec<String> = fit.start.iter().map(|s| format!("{s:.4e}")).collect();
    println!("start of the best run (from the data): {}", start.join(", "));
    println!(
        "RMS error {:.4e} Pa, {} L-BFGS iterations, {:.3} s",
        fit.rms, fit.iterations, seconds
    );
    println!("wrote {}/fit.toml, fit.csv, fit.png and the material cards", dir.display());
}
