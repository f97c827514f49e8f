//! Calibration through the model (`calibrate --model`): targets made by the tool
//! itself on a fast case (B0 on G1, 20 µs at 40 m/s, dt auto: about 0.5 s a run) are fitted from
//! starts 10–30 % away. Noise-free, the fit recovers the parameters within 0.5 %; with 1 % noise
//! within three of its own standard errors, friction jointly with hardening from f_i and f_a;
//! at μ = 0.25 the model fit recovers y_inf and h within 1 % where the curve fit of the analysed
//! (homogeneous-specimen) curve misses them. A fake runner checks the handling of a failed run
//! and resuming; the CLI checks outputs, a second call that runs nothing, and bad input.

use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

use shpb_study::calibrate::model_fit::FIRST_RADIUS;
use shpb_study::calibrate::model_fit::{Bound, ModelParam, Unknown};
use shpb_study::calibrate::model_fit::{Signal, Target};
use shpb_study::calibrate::{calibrate, fit_model, Curve, CurveKind, FitOptions};
use shpb_study::calibrate::{ModelFit, ModelFitOptions, Param};
use shpb_study::material::MaterialParams;
use shpb_study::output::csv;
use shpb_study::shpb::case::{AutoKeyword, AutoOr, LoadingKind};
use shpb_study::shpb::initial_section;
use shpb_study::shpb::{run_case, Case, Progress, RunSummary};
use shpb_study::signal::Table;
use shpb_study::study::{CaseRunner, SolverRunner};

use crate::common::{fake_run, lcg, scratch, shpb_study};

/// The fast case: B0 on G1, 20 µs at 40 m/s (20 % compression), dt auto, no snapshots.
fn fast_case(friction: f64) -> Case {
    let mut case = Case { name: "model-fit".into(), ..Case::default() };
    case.specimen.mesh = "B0".into();
    case.grid.preset = "G1".into();
    case.loading.velocity = 40.0;
    case.loading.end_time = 20e-6;
    case.time.dt = AutoOr::Auto(AutoKeyword::Auto);
    case.output.snapshots = 0;
    case.contact.friction = friction;
    case
}

/// The start: every hardening parameter 10–30 % away from Table 1.
fn offset_material() -> MaterialParams {
    let t1 = MaterialParams::default();
    MaterialParams {
        yield_stress: 1.2 * t1.yield_stress,
        saturation_stress: 0.87 * t1.saturation_stress,
        linear_hardening: 1.25 * t1.linear_hardening,
        hardening_exponent: 0.8 * t1.hardening_exponent,
        ..t1
    }
}

/// Run `case` into `dir` and return its history.
fn simulate(case: &Case, dir: &Path) -> Table {
    let summary = run_case(case, dir, &|_| {}).unwrap();
    assert!(summary.is_ok(), "{:?}", summary.error);
    Table::parse(&std::fs::read_to_string(dir.join("history.csv")).unwrap()).unwrap()
}

/// A normal deviate (Box–Muller on the fixed sequence of `lcg`).
fn gaussian(seed: &mut u64) -> f64 {
    let (a, b) = (lcg(seed).max(1e-300), lcg(seed));
    (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
}

/// The target of `history`'s `signals`, each with Gaussian noise of `noise` × its peak.
fn target(history: &Table, signals: &[Signal], noise: f64) -> Target {
    let mut seed = 2024;
    let mut target = Target::from_table(history, Some(signals)).unwrap();
    for (_, values) in &mut target.signals {
        let peak = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        values.iter_mut().for_each(|v| *v += noise * peak * gaussian(&mut seed));
    }
    target
}

fn fit(case: &Case, target: Target, fit: &[ModelParam], dir: &Path) -> ModelFit {
    let options = ModelFitOptions { fit: fit.to_vec(), jobs: Some(2), ..Default::default() };
    fit_model(case, target, &options, &dir.join("evals"), &SolverRunner, &|_| {}).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

const HARDENING: [ModelParam; 4] = [
    ModelParam::Law(Param::YieldStress),
    ModelParam::Law(Param::SaturationStress),
    ModelParam::Law(Param::LinearHardening),
    ModelParam::Law(Param::HardeningExponent),
];

/// Every fitted parameter of `result` within 3 of its standard errors of `truth`'s value, and
/// each standard error below `bound(parameter)` of the value.
fn assert_within_errors(result: &ModelFit, truth: &Case, bound: impl Fn(ModelParam) -> f64) {
    for (k, unknown) in result.coordinates.unknowns().iter().enumerate() {
        let Unknown::Shared(p) = unknown else { continue };
        let (value, exact) = (result.values[k], p.get(truth));
        let se = result.uncertainty.std_errors[k].unwrap();
        let z = (value - exact) / se;
        println!("{}: {value:.6e} ± {se:.3e}, truth {exact:.6e}, z = {z:+.2}", p.symbol());
        assert!(z.abs() < 3.0, "{}: {value} ± {se}, truth {exact}", p.symbol());
        assert!(se < bound(*p) * exact, "{}: standard error {se} of {exact}", p.symbol());
    }
}

#[test]
fn friction_and_hardening_are_recovered_jointly_from_noisy_forces_within_their_errors() {
    let dir = scratch("noisy");
    let truth = fast_case(0.25);
    let history = simulate(&truth, &dir.join("target"));
    let target = target(&history, &[Signal::IncidentForce, Signal::AveragedForce], 0.01);
    let mut start = fast_case(0.1);
    start.material = offset_material();
    let all: Vec<ModelParam> = HARDENING.iter().copied().chain([ModelParam::Friction]).collect();
    let result = fit(&start, target, &all, &dir);
    // σ_μ measured 0.011 (time.safety 0.5) and 0.013 (safety auto): at most 10 % of μ.
    assert_within_errors(&result, &truth, |p| if p == ModelParam::Friction { 0.1 } else { 0.05 });
    println!(
        "{} iterations, {} runs, stopped: {}",
        result.iterations.len() - 1,
        result.work.runs,
        result.stop
    );
    assert!(result.stop.contains("converged"), "{}", result.stop);
}

#[test]
fn at_mu_0_25_the_model_fit_recovers_what_the_curve_fit_of_the_analysed_curve_misses() {
    let dir = scratch("mu025");
    let truth = fast_case(0.25);
    let history = simulate(&truth, &dir.join("target"));
    let table1 = MaterialParams::default();
    // The curve the 1-wave analysis makes of f_t: homogeneous, frictionless specimen.
    let section = initial_section(&truth).unwrap();
    let curve = Curve::from_forces(&history, "f_t_N", CurveKind::True, section, 0.03).unwrap();
    let fitted = [Param::SaturationStress, Param::LinearHardening];
    let options = FitOptions { fit: fitted.to_vec(), base: table1.clone(), ..Default::default() };
    let by_curve = calibrate(std::slice::from_ref(&curve), &options).unwrap().material;
    let miss_y_inf = by_curve.saturation_stress / table1.saturation_stress - 1.0;
    let miss_h = by_curve.linear_hardening / table1.linear_hardening - 1.0;
    // The model fit from the curve fit's values, friction known.
    let mut start = truth.clone();
    start.material = by_curve;
    let target = target(&history, &[Signal::IncidentForce], 0.0);
    let params = fitted.map(ModelParam::Law);
    let by_model = fit(&start, target, &params, &dir).case().material.clone();
    let err_y_inf = by_model.saturation_stress / table1.saturation_stress - 1.0;
    let err_h = by_model.linear_hardening / table1.linear_hardening - 1.0;
    println!("curve fit misses y_inf by {miss_y_inf:+.4}, h by {miss_h:+.4}");
    println!("model fit misses y_inf by {err_y_inf:+.2e}, h by {err_h:+.2e}");
    assert!(miss_y_inf.abs() > 0.02 || miss_h.abs() > 0.02, "{miss_y_inf} {miss_h}");
    // Measured: the model fit misses y_inf by 1.9e-8 and h by 8.4e-8.
    assert!(err_y_inf.abs() < 1e-6 && err_h.abs() < 1e-6, "{err_y_inf} {err_h}");
}

/// The fast bar-loaded case (the virtual SHPB): B0 on G1 between the seed's steel bars, hit by
/// the default striker (17.6 m/s, about 2700 1/s in the specimen), 50 µs, dt auto.
fn bar_case(friction: f64) -> Case {
    let mut case = fast_case(friction);
    case.loading.kind = LoadingKind::Bars;
    case.loading.end_time = 50e-6;
    case
}

/// When the reflected and transmitted waves of the first and the last simulated instant pass
/// their gauges on the record's time base: the incident pulse passes the incident gauge at
/// 10 µs, and both waves take 2 · 0.75 m / c0 more (c0 = √(E/ρ) of the bars).
fn gauge_window(case: &Case) -> (f64, f64) {
    let rig = case.rig();
    let transit = 2.0 * rig.gauges.incident_distance / rig.wave_speed();
    (10e-6 + transit, 10e-6 + transit + case.loading.end_time)
}

/// The start of the gauge fits: y_inf 13 % low, h 25 % high, μ = 0.1 for 0.25.
fn gauge_start() -> Case {
    let mut start = bar_case(0.1);
    let t1 = MaterialParams::default();
    start.material.saturation_stress = 0.87 * t1.saturation_stress;
    start.material.linear_hardening = 1.25 * t1.linear_hardening;
    start
}

const GAUGE_FIT: [ModelParam; 3] = [
    ModelParam::Law(Param::SaturationStress),
    ModelParam::Law(Param::LinearHardening),
    ModelParam::Friction,
];

/// The gauge record of a bar-loaded run of `case` into `dir`.
fn gauge_record(case: &Case, dir: &Path) -> Table {
    simulate(case, dir);
    Table::parse(&std::fs::read_to_string(dir.join("signals.csv")).unwrap()).unwrap()
}

#[test]
fn friction_and_hardening_are_recovered_from_noisy_gauge_records_within_their_errors() {
    let dir = scratch("gauges_noisy");
    let truth = bar_case(0.25);
    let record = gauge_record(&truth, &dir.join("target"));
    let signals = [Signal::IncidentGauge, Signal::TransmittedGauge];
    let target = target(&record, &signals, 0.01);
    let (t0, t1) = gauge_window(&truth);
    let options = ModelFitOptions {
        fit: GAUGE_FIT.to_vec(),
        window: Some(format!("{t0},{t1}").parse().unwrap()),
        jobs: Some(2),
        ..Default::default()
    };
    let evals = dir.join("evals");
    let result = fit_model(&gauge_start(), target, &options, &evals, &SolverRunner, &|_| {});
    let result = result.unwrap();
    // The gauges see μ only through the reflected and transmitted waves, less sharply than f_i
    // and f_a do (measured: σ_μ = 0.033–0.035 here against 0.011–0.013 from the forces).
    assert_within_errors(&result, &truth, |p| if p == ModelParam::Friction { 0.2 } else { 0.05 });
    println!("correlations: {:?}", result.uncertainty.correlation);
    let iterations = result.iterations.len() - 1;
    println!("{iterations} iterations, {} runs, stopped: {}", result.work.runs, result.stop);
    // With y_inf and μ correlated −0.98 the last Gauss–Newton step may find no decrease the
    // noisy data can tell: the fit then stops at a point the statistics above accept.
    let stop = &result.stop;
    assert!(stop.contains("converged") || stop.contains("no sufficient decrease"), "{stop}");
}

#[test]
fn cli_fits_gauge_records_shifted_in_time_with_align_onset_noise_free() {
    // The target is the truth's record 2.5 µs late (a trigger delay): --align onset takes the
    // shift from the incident pulse, and the fit recovers y_inf, h and μ within 0.5 %.
    let dir = scratch("gauges_cli");
    let truth = bar_case(0.25);
    let record = gauge_record(&truth, &dir.join("target"));
    let delay = 2.5e-6;
    let time: Vec<f64> = record.column("time_s").unwrap().iter().map(|t| t + delay).collect();
    let columns: [&[f64]; 3] =
        [&time, record.column("incident").unwrap(), record.column("transmitted").unwrap()];
    let target = dir.join("shifted.csv");
    std::fs::write(&target, csv::columns_text(&["time_s", "incident", "transmitted"], &columns))
        .unwrap();
    let case_file = dir.join("start.toml");
    std::fs::write(&case_file, toml::to_string(&gauge_start()).unwrap()).unwrap();
    let (t0, t1) = gauge_window(&truth);
    let window = format!("{},{t1}", t0 + delay);
    let out = dir.join("fit");
    let options = ["--signal", "gauges", "--fit", "y_inf,h,friction", "--window", &window];
    let args = model_fit_args(&case_file, &target, &out, &[&options[..], &["--align", "onset"]]);
    let (code, text) = shpb_study(&args.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(code, 0, "{text}");
    println!("{text}");
    let fitted: FitToml =
        toml::from_str(&std::fs::read_to_string(out.join("fit.toml")).unwrap()).unwrap();
    let t1 = MaterialParams::default();
    // Measured (to the 7 digits the report prints): y_inf within 5e-7, h within 6.3e-7, μ within
    // 2.8e-6 (0.2500007).
    for p in [Param::SaturationStress, Param::LinearHardening] {
        assert!(rel(p.get(&fitted.material), p.get(&t1)) < 1e-5, "{}: {text}", p.symbol());
    }
    assert!((fitted.contact.friction - 0.25).abs() < 3e-5 * 0.25, "{text}");
    let fit_csv = Table::parse(&std::fs::read_to_string(out.join("fit.csv")).unwrap()).unwrap();
    for column in ["incident_target", "incident_fit", "transmitted_start", "transmitted_fit"] {
        assert!(fit_csv.has(column), "fit.csv lacks {column}");
    }
}

/// A fake simulation: f_i = f_t = f_a = 1e4 N · (y_inf / 1e9 Pa)² · t / T, 21 rows; a run with
/// y_inf between 0.62e9 and 0.68e9 Pa fails ("unstable"), like an MPM run that blows up.
struct Quadratic {
    calls: AtomicUsize,
}

impl CaseRunner for Quadratic {
    fn run(&self, case: &Case, dir: &Path, _: &(dyn Fn(Progress) + Sync)) -> RunSummary {
        self.calls.fetch_add(1, Ordering::SeqCst);
        let y = case.material.saturation_stress / 1e9;
        let unstable = (0.62..0.68).contains(&y);
        fake_run(case, dir, 1e4 * y * y, unstable.then_some("unstable: the fake blew up"))
    }
}

#[test]
fn a_failed_run_shrinks_the_trust_region_is_reported_and_a_repeated_fit_runs_nothing() {
    let dir = scratch("fake");
    let mut case = fast_case(0.1);
    case.material.saturation_stress = 0.5e9;
    let time: Vec<f64> = (0..=20).map(|k| 20e-6 * k as f64 / 20.0).collect();
    let force: Vec<f64> = (0..=20).map(|k| 1e4 * k as f64 / 20.0).collect();
    let target = Target { time, signals: vec![(Signal::IncidentForce, force)] };
    let options = ModelFitOptions {
        fit: vec![ModelParam::Law(Param::SaturationStress)],
        ..Default::default()
    };
    let runner = Quadratic { calls: AtomicUsize::new(0) };
    let evals = dir.join("evals");
    let first = fit_model(&case, target.clone(), &options, &evals, &runner, &|_| {}).unwrap();
    // In u = y_inf / 0.5e9 − 1 the residual is ((1 + u)²/4 − 1)·t/T: the Gauss–Newton step
    // from 0 is 1.5, cut to the first trust region FIRST_RADIUS = 0.3 (y_inf = 0.65e9, which
    // fails), then to a quarter of it, 0.075 (y_inf = 0.5375e9), which is accepted; the cuts
    // are exact, whatever the finite-difference Jacobian's error.
    assert_eq!(FIRST_RADIUS, 0.3);
    assert_eq!(first.failed.len(), 1, "{:?}", first.failed);
    assert!(rel(first.failed[0].values[0], 0.65e9) < 1e-12);
    assert!(first.failed[0].reason.contains("the fake blew up"));
    assert!(rel(first.iterations[1].values[0], 0.5375e9) < 1e-12);
    assert_eq!(first.fd.1, 1e-6);
    // The fit stops when a step would lower χ² by less than 0.1 of the residuals' variance,
    // which on this zero-residual fake shrinks with them; it lands 2.2e-7 from y_inf = 1e9.
    assert!(rel(first.values[0], 1e9) < 2e-6, "{}", first.values[0]);
    let calls = runner.calls.load(Ordering::SeqCst);
    assert_eq!(first.work.runs, calls);
    assert!(first.iterations.len() >= 3 && first.stop.contains("converged"), "{}", first.stop);
    // The same fit again: every evaluation is found finished in evals/, nothing runs.
    let again = fit_model(&case, target, &options, &evals, &runner, &|_| {}).unwrap();
    assert_eq!(runner.calls.load(Ordering::SeqCst), calls);
    assert_eq!((again.work.runs, again.values.clone()), (0, first.values.clone()));
}

/// `calibrate --model CASE TARGET -j 2 -o OUT` and the `options`.
fn model_fit_args(case: &Path, target: &Path, out: &Path, options: &[&[&str]]) -> Vec<String> {
    let paths = [case, target].map(|p| p.to_str().unwrap().to_string());
    let mut args = vec!["calibrate".to_string(), "--model".into()];
    args.extend(paths);
    args.extend(options.iter().flat_map(|o| o.iter().map(|a| a.to_string())));
    args.extend(["-j", "2", "-o", out.to_str().unwrap()].map(String::from));
    args
}

#[derive(serde::Deserialize)]
struct FitToml {
    material: MaterialParams,
    contact: shpb_study::shpb::case::ContactSpec,
}

fn case_folders(evals: &Path) -> usize {
    std::fs::read_dir(evals.join("cases")).map_or(0, |d| d.count())
}

#[test]
fn cli_recovers_hardening_noise_free_writes_its_outputs_and_a_second_call_runs_nothing() {
    let dir = scratch("cli");
    let truth = fast_case(0.1);
    simulate(&truth, &dir.join("target"));
    let mut start = truth.clone();
    start.material = offset_material();
    let case_file = dir.join("start.toml");
    std::fs::write(&case_file, toml::to_string(&start).unwrap()).unwrap();
    let out = dir.join("fit");
    let target = dir.join("target/history.csv");
    let args = model_fit_args(&case_file, &target, &out, &[&["--signal", "f_i"]]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, text) = shpb_study(&args);
    assert_eq!(code, 0, "{text}");
    let fitted: FitToml =
        toml::from_str(&std::fs::read_to_string(out.join("fit.toml")).unwrap()).unwrap();
    let t1 = MaterialParams::default();
    for p in Param::ALL {
        println!("{}: relative error {:.3e}", p.symbol(), rel(p.get(&fitted.material), p.get(&t1)));
        assert!(rel(p.get(&fitted.material), p.get(&t1)) < 0.005, "{}: {text}", p.symbol());
    }
    assert_eq!(fitted.contact, truth.contact);
    let fit_csv = Table::parse(&std::fs::read_to_string(out.join("fit.csv")).unwrap()).unwrap();
    let history = simulate(&truth, &dir.join("again"));
    assert_eq!(fit_csv.column("f_i_target_N").unwrap(), history.column("f_i_N").unwrap());
    let peak = history.column("f_i_N").unwrap().iter().fold(0.0_f64, |m, f| m.max(*f));
    let worst = fit_csv
        .column("f_i_fit_N")
        .unwrap()
        .iter()
        .zip(history.column("f_i_N").unwrap())
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    println!("f_i fit against the target: worst {:.3e} of the peak", worst / peak);
    assert!(worst < 1e-3 * peak, "fit differs from the target by {worst} N of {peak} N");
    let iterations =
        Table::parse(&std::fs::read_to_string(out.join("iterations.csv")).unwrap()).unwrap();
    for column in [
        "iteration",
        "yield_stress_Pa",
        "hardening_exponent",
        "objective",
        "gradient_norm",
        "runs",
        "wall_s",
    ] {
        assert!(iterations.has(column), "iterations.csv lacks {column}");
    }
    let objective = iterations.column("objective").unwrap();
    assert!(objective.last().unwrap() < &(1e-6 * objective[0]), "{objective:?}");
    assert!(std::fs::read_to_string(out.join("uncertainty.toml")).unwrap().contains("correlation"));
    assert!(out.join("fit.png").is_file());
    let folders = case_folders(&out.join("evals"));
    let (code, again) = shpb_study(&args);
    assert_eq!(code, 0, "{again}");
    assert!(again.contains(" 0 simulated"), "{again}");
    assert!(again.contains("reused"), "{again}");
    assert_eq!(case_folders(&out.join("evals")), folders);
}

#[test]
fn bad_model_fit_input_exits_2_and_says_why_before_anything_runs() {
    let dir = scratch("bad");
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    let case = write("case.toml", "[specimen]\nmesh = \"B0\"\n[loading]\nend_time = 20e-6\n");
    let target =
        write("target.csv", "time_s,f_i_N\n0,0\n5e-6,1e4\n1e-5,2e4\n1.5e-5,3e4\n2e-5,4e4\n");
    let long = write("long.csv", "time_s,f_i_N\n0,0\n1e-5,1e4\n2e-5,2e4\n3e-5,3e4\n4e-5,4e4\n");
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let model = |extra: &[&str], file: &str| -> Vec<String> {
        let mut args = vec!["calibrate", "--model", case.as_str(), file, "-o", o];
        args.extend(extra);
        args.iter().map(|s| s.to_string()).collect()
    };
    let bars = write(
        "bars.toml",
        "[specimen]\nmesh = \"B0\"\n[loading]\nkind = \"bars\"\nend_time = 20e-6\n",
    );
    let gauges =
        write("gauges.csv", "time_s,incident,transmitted\n0,0,0\n1e-4,-1e-3,0\n1e-3,1e-4,1e-4\n");
    let on_bars = |extra: &[&str], file: &str| -> Vec<String> {
        let mut args = vec!["calibrate", "--model", bars.as_str(), file, "-o", o];
        args.extend(extra);
        args.iter().map(|s| s.to_string()).collect()
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        (model(&["--signal", "f_x"], &target), "unknown signal `f_x`"),
        (model(&[long.as_str()], &target), "--model fits one TARGET file, got 2"),
        (on_bars(&["--signal", "f_i,gauges"], &gauges), "different time bases"),
        (on_bars(&[], &gauges), "beyond the end of the case's gauge record"),
        (model(&["--signal", "f_a"], &target), "missing column `f_a_N`"),
        (model(&["--signal", "gauges"], &target), "bar-loaded case"),
        (model(&["--signal", "f_i,gauges"], &target), "bar-loaded case"),
        (model(&["--window", "3e-5,1e-5"], &target), "--window 3e-5,1e-5"),
        (model(&[], &long), "beyond the case's loading.end_time"),
        (model(&["--window", "1e-5,1.2e-5"], &target), "1 target times inside the window"),
        (model(&["--align", "peak"], &target), "--align peak"),
        (model(&["--fd", "backward"], &target), "--fd backward"),
        (model(&["--fd-step", "0"], &target), "--fd-step 0: must be > 0 and <= 0.1"),
        (model(&["--fd-step", "0.5"], &target), "--fd-step 0.5"),
        (model(&["--method", "newton"], &target), "--method newton"),
        (model(&["-j", "0"], &target), "-j 0: must be >= 1"),
        (model(&["-j", "5000"], &target), "-j 5000: must be >= 1 and <= 1024"),
        (model(&["--max-iterations", "0"], &target), "--max-iterations 0"),
        (model(&["--max-iterations", "5000"], &target), "<= 1000"),
        (model(&["--fit", "y0,mu"], &target), "unknown parameter `mu`"),
        (model(&["--fit", "friction", "--start-from", &target], &target), "--fit has none"),
        (model(&[], &write("time.csv", "time_s,f_i_N\n0,0\n2e-6,1\n1e-6,2\n")), "line 4"),
        (model(&[], &write("cols.csv", "t,force\n0,0\n1e-6,1\n")), "missing column `time_s`"),
        (model(&[], &write("nosig.csv", "time_s,x\n0,0\n1e-6,1\n")), "no signal column"),
        (model(&[], &write("cell.csv", "time_s,f_i_N\n0,0\n1e-6,one\n")), "line 3"),
        (
            model(&[], &write("zero.csv", "time_s,f_i_N\n0,0\n1e-6,0\n2e-6,0\n3e-6,0\n4e-6,0\n")),
            "zero everywhere",
        ),
        (model(&["--fit", "y0,C"], &target), "`C` (rate_sensitivity) is not a parameter"),
        (vec!["calibrate".into(), target.clone(), "--signal".into(), "f_i".into()], "--model"),
        (
            vec!["calibrate".into(), target.clone(), "--fit".into(), "friction".into()],
            "--fit friction needs --model",
        ),
    ];
    for (args, expected) in &cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, text) = shpb_study(&args);
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(text.contains(expected), "{args:?}: expected `{expected}` in: {text}");
        assert!(!out.join("evals").exists(), "{args:?} ran something");
    }
}

/// A fake simulation whose force is 1e4 N · (1 + 10 (μ − 0.12)(μ + 0.05)) · t / T: its misfit
/// against μ = 0.12 has a second minimum on the bound μ = 0 behind a ridge at μ = 0.035.
struct Ridge;

impl CaseRunner for Ridge {
    fn run(&self, case: &Case, dir: &Path, _: &(dyn Fn(Progress) + Sync)) -> RunSummary {
        let mu = case.contact.friction;
        fake_run(case, dir, 1e4 * (1.0 + 10.0 * (mu - 0.12) * (mu + 0.05)), None)
    }
}

#[test]
fn a_fit_that_ends_on_a_bound_it_did_not_start_on_starts_again_and_says_so() {
    let dir = scratch("ridge");
    let case = fast_case(0.03);
    let time: Vec<f64> = (0..=20).map(|k| 20e-6 * k as f64 / 20.0).collect();
    let force: Vec<f64> = (0..=20).map(|k| 1e4 * k as f64 / 20.0).collect();
    let target = Target { time, signals: vec![(Signal::IncidentForce, force)] };
    let options = ModelFitOptions { fit: vec![ModelParam::Friction], ..Default::default() };
    let fit = fit_model(&case, target, &options, &dir.join("evals"), &Ridge, &|_| {}).unwrap();
    // From μ = 0.03 (left of the ridge) the Gauss–Newton step −r/r' = −0.72 is cut to the box:
    // μ = 0 exactly, where the gradient pushes against the bound. The second start holds μ at
    // 0.03, has nothing else to fit, releases it and takes the same path: the same end, from
    // finished runs.
    assert_eq!(fit.iterations[1].values[0], 0.0);
    assert_eq!((fit.values[0], fit.at_bound[0]), (0.0, Some(Bound::Lower)));
    assert!(fit.stop.contains("friction ended on a bound it did not start on"), "{}", fit.stop);
    assert!(fit.stop.contains("second start held it at its start"), "{}", fit.stop);
    assert!(fit.iterations.len() >= 4, "{:?}", fit.iterations);
    assert!(!fit.verdict.chi_square.consistent(), "{:?}", fit.verdict.chi_square);
}
