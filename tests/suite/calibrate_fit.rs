//! Calibration recovers known hardening parameters (Table 1) from synthetic curves of the J2
//! driver; its gradients match finite differences; bad curves give clear errors.

use shpb_study::calibrate::{
    calibrate, fit_from, CalibrateError, Curve, CurveKind, FitOptions, Objective, Param,
};
use shpb_study::material::{uniaxial_curve, MaterialParams, UniaxialLoading};
use shpb_study::signal::synthetic::Gaussian;
use shpb_study::signal::Table;

/// True strains 0.001 … 0.3 (`n` points) and the driver's true stress plus Gaussian noise (Pa).
fn synthetic(n: usize, noise: f64, kind: CurveKind) -> Curve {
    let strain: Vec<f64> = (1..=n).map(|i| 0.3 * i as f64 / n as f64).collect();
    let law = MaterialParams::default().principal_law().unwrap();
    let eng: Vec<f64> = match kind {
        CurveKind::True => strain.iter().map(|e| 1.0 - (-e).exp()).collect(),
        CurveKind::Engineering => strain.clone(),
    };
    let points = uniaxial_curve(&law, &eng, &UniaxialLoading::default()).unwrap();
    let mut rng = Gaussian::new(11);
    let stress = points
        .iter()
        .map(|p| match kind {
            CurveKind::True => p.stress_true,
            CurveKind::Engineering => p.stress_eng,
        })
        .map(|s| s + noise * rng.sample())
        .collect();
    Curve::new(kind, strain, stress).unwrap()
}

fn table1() -> Vec<f64> {
    let m = MaterialParams::default();
    Param::EQ10.iter().map(|p| p.get(&m)).collect()
}

fn max_relative_error(values: &[f64]) -> f64 {
    values.iter().zip(table1()).fold(0.0_f64, |m, (v, t)| m.max((v / t - 1.0).abs()))
}

/// A base material whose hardening is far from Table 1, so nothing is inherited by accident.
fn base() -> MaterialParams {
    MaterialParams {
        yield_stress: 400e6,
        saturation_stress: 700e6,
        linear_hardening: 300e6,
        hardening_exponent: 30.0,
        ..MaterialParams::default()
    }
}

#[test]
fn gradient_matches_finite_differences() {
    let curve = synthetic(60, 5e6, CurveKind::True);
    let start = [700e6, 900e6, 1200e6, 100.0];
    let objective =
        Objective::new(std::slice::from_ref(&curve), &base(), &Param::EQ10, &start).unwrap();
    let u = [0.1, -0.05, 0.2, 0.3];
    let (_, gradient) = objective.cost_and_gradient(&u).unwrap();
    for k in 0..4 {
        let h = 1e-6;
        let mut up = u;
        let mut down = u;
        up[k] += h;
        down[k] -= h;
        let fd = (objective.cost_and_gradient(&up).unwrap().0
            - objective.cost_and_gradient(&down).unwrap().0)
            / (2.0 * h);
        let scale = gradient.iter().fold(0.0_f64, |m, g| m.max(g.abs()));
        assert!((gradient[k] - fd).abs() < 1e-6 * scale, "k={k}: {} vs {fd}", gradient[k]);
    }
    // The Jacobian of the model stress as well, column by column (relative step 1e-6).
    let p = objective.params(&u);
    let eval = objective.evaluate(&p).unwrap();
    for k in 0..4 {
        let step = 1e-6 * p[k];
        let (mut up, mut down) = (p.clone(), p.clone());
        up[k] += step;
        down[k] -= step;
        let (su, sd) =
            (objective.evaluate(&up).unwrap().stress, objective.evaluate(&down).unwrap().stress);
        let column_scale = eval.jacobian.column(k).amax();
        for i in 0..curve.len() {
            let fd = (su[i] - sd[i]) / (2.0 * step);
            assert!((eval.jacobian[(i, k)] - fd).abs() < 1e-5 * column_scale, "i={i} k={k}");
        }
    }
}

#[test]
fn recovers_table1_from_noise_free_data() {
    let curve = synthetic(500, 0.0, CurveKind::True);
    let options = FitOptions { base: base(), ..FitOptions::default() };
    let fit = calibrate(std::slice::from_ref(&curve), &options).unwrap();
    println!(
        "noise-free: {:?} in {} iterations, rms {:.3e} Pa",
        fit.values, fit.iterations, fit.rms
    );
    // Measured: worst relative error 1.9e-8 (η), rms 0.47 Pa.
    assert!(max_relative_error(&fit.values) < 2e-7, "{:?}", fit.values);
    assert!(fit.rms < 5.0, "rms {}", fit.rms);
    // Not fitted parameters come from the base material.
    assert_eq!(fit.material.youngs_modulus, base().youngs_modulus);
}

#[test]
fn recovers_table1_from_an_engineering_curve() {
    let curve = synthetic(200, 0.0, CurveKind::Engineering);
    let fit = calibrate(
        std::slice::from_ref(&curve),
        &FitOptions { base: base(), ..FitOptions::default() },
    )
    .unwrap();
    println!("engineering curve: worst relative error {:.3e}", max_relative_error(&fit.values));
    assert!(max_relative_error(&fit.values) < 1e-3, "{:?}", fit.values);
}

#[test]
fn multi_start_keeps_the_best_and_is_deterministic() {
    let curve = synthetic(200, 5e6, CurveKind::True);
    let options = FitOptions { base: base(), starts: 5, ..FitOptions::default() };
    let (a, b) = (
        calibrate(std::slice::from_ref(&curve), &options).unwrap(),
        calibrate(std::slice::from_ref(&curve), &options).unwrap(),
    );
    assert_eq!(a, b);
    let single =
        calibrate(std::slice::from_ref(&curve), &FitOptions { starts: 1, ..options }).unwrap();
    assert!(a.rms <= single.rms * (1.0 + 1e-9), "{} vs {}", a.rms, single.rms);
    assert!(max_relative_error(&a.values) < 0.05, "{:?}", a.values);
}

#[test]
fn far_starts_converge() {
    let curve = synthetic(300, 0.0, CurveKind::True);
    for start in [
        [300e6, 3000e6, 100e6, 20.0],
        [1500e6, 500e6, 5000e6, 50.0],
        [200e6, 400e6, 5e9, 500.0],
        [1200e6, 3000e6, 200e6, 20.0],
        [100e6, 100e6, 1e6, 5.0],
    ] {
        let fit =
            fit_from(std::slice::from_ref(&curve), &base(), &Param::EQ10, &start, 1000).unwrap();
        println!("start {start:?}: {:?} in {} iterations", fit.values, fit.iterations);
        // Measured: worst relative error 3.2e-8 (the first start), the others 6e-11 to 1.2e-8.
        assert!(max_relative_error(&fit.values) < 3e-7, "from {start:?}: {:?}", fit.values);
    }
    // A start at the edge of the admissible region (initial softening η (y0 − y_inf) − h close
    // to 3μ, where the driver's return has no solution) ends in an error, never a wrong answer.
    let trapped = fit_from(
        std::slice::from_ref(&curve),
        &base(),
        &Param::EQ10,
        &[2000e6, 3000e6, 10e6, 1000.0],
        1000,
    );
    assert!(matches!(trapped, Err(CalibrateError::NotConverged { .. })), "{trapped:?}");
}

#[test]
fn noisy_data_within_stated_tolerance() {
    // Noise 5 MPa (≈0.4 % of the flow stress), 500 points.
    let curve = synthetic(500, 5e6, CurveKind::True);
    let fit = calibrate(
        std::slice::from_ref(&curve),
        &FitOptions { base: base(), ..FitOptions::default() },
    )
    .unwrap();
    let truth = table1();
    println!("noisy: {:?} ± {:?}, rms {:.3e} Pa", fit.values, fit.std_errors, fit.rms);
    for (k, t) in truth.iter().enumerate() {
        let (value, se) = (fit.values[k], fit.std_errors[k].unwrap());
        // Within 4 standard errors of the truth, and the errors themselves small.
        assert!((value - t).abs() < 4.0 * se, "{:?}: {value} ± {se}", Param::EQ10[k]);
        assert!(se / t < 0.05, "{:?}: se {se}", Param::EQ10[k]);
    }
    assert!((fit.rms / 5e6 - 1.0).abs() < 0.1, "rms {} vs noise 5 MPa", fit.rms);
}

#[test]
fn fits_a_subset_keeping_the_rest_from_the_base() {
    let curve = synthetic(100, 0.0, CurveKind::True);
    let fixed = MaterialParams {
        yield_stress: 400e6,
        linear_hardening: 300e6,
        ..MaterialParams::default()
    };
    let fit = [Param::YieldStress, Param::LinearHardening];
    let options = FitOptions { base: fixed, fit: fit.to_vec(), ..FitOptions::default() };
    let result = calibrate(std::slice::from_ref(&curve), &options).unwrap();
    println!("subset: {:?}", result.values);
    assert!((result.values[0] / 625.95e6 - 1.0).abs() < 1e-3, "{:?}", result.values);
    assert!((result.values[1] / 1586.009e6 - 1.0).abs() < 1e-3, "{:?}", result.values);
    assert_eq!(result.material.hardening_exponent, 150.402);
}

#[test]
fn bad_curves_give_clear_errors() {
    let few = Curve::new(CurveKind::True, vec![0.01, 0.02, 0.03], vec![1e8, 2e8, 3e8]).unwrap();
    let err = calibrate(std::slice::from_ref(&few), &FitOptions::default()).unwrap_err();
    assert_eq!(err, CalibrateError::TooFewPoints { points: 3, parameters: 4 });
    let table = Table::parse("strain,stress_MPa\n0.01,600\n0.02,650\n0.02,660\n").unwrap();
    let err = Curve::from_table(&table, CurveKind::True, 0.0).unwrap_err();
    assert_eq!(err, CalibrateError::NotIncreasing { line: 4 });
    let table = Table::parse("strain,stress_GPa\n0.01,0.6\n").unwrap();
    let err = Curve::from_table(&table, CurveKind::True, 0.0).unwrap_err();
    assert!(err.to_string().contains("missing column `stress_Pa or stress_MPa`"), "{err}");
    assert!(Param::parse_list("y0,k").unwrap_err().to_string().contains("unknown parameter `k`"));
    assert!(Param::parse_list("y0,y0").is_err());
    assert!("plastic".parse::<CurveKind>().is_err());
    let tensile = Curve::new(CurveKind::True, vec![0.01, 0.02], vec![-1e8, -2e8]).unwrap_err();
    assert!(tensile.to_string().contains("compression positive"), "{tensile}");
    let mpa = Table::parse("strain,stress_MPa\n0.01,600\n0.02,650\n").unwrap();
    assert_eq!(Curve::from_table(&mpa, CurveKind::True, 0.015).unwrap().stress, vec![650e6]);
}

/// The law of studies/multi-rate.toml (Table 1 hardening at 1e-3 1/s and 293.15 K, JC rate
/// factor C = 0.02, JC softening m = 1.03).
fn multi_rate_truth() -> MaterialParams {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/multi-rate.toml");
    shpb_study::shpb::Case::from_path(std::path::Path::new(path)).unwrap().material
}

/// The driver's true curves of `truth` at 100 true strains 0.003 … 0.3 for each (rate 1/s,
/// temperature K) of the shipped data set, plus Gaussian noise (Pa).
fn multi_rate_curves(truth: &MaterialParams, noise: f64) -> Vec<Curve> {
    let law = truth.principal_law().unwrap();
    let strain: Vec<f64> = (1..=100).map(|i| 0.3 * i as f64 / 100.0).collect();
    let eng: Vec<f64> = strain.iter().map(|e| 1.0 - (-e).exp()).collect();
    let mut rng = Gaussian::new(5);
    [(1e-3, 293.15), (1e2, 293.15), (1e4, 293.15), (2661.9, 673.15)]
        .into_iter()
        .map(|(rate, temperature)| {
            let loading = UniaxialLoading {
                strain_rate: Some(rate),
                initial_temperature: temperature,
                ..UniaxialLoading::default()
            };
            let points = uniaxial_curve(&law, &eng, &loading).unwrap();
            let stress = points.iter().map(|p| p.stress_true + noise * rng.sample()).collect();
            let curve = Curve::new(CurveKind::True, strain.clone(), stress).unwrap();
            curve.at(Some(rate), Some(temperature)).unwrap()
        })
        .collect()
}

#[test]
fn recovers_rate_and_thermal_parameters_from_multi_rate_curves() {
    let truth = multi_rate_truth();
    let curves = multi_rate_curves(&truth, 0.0);
    // Same laws, every fitted value far from the truth: hardening of base(), C = 0.05, m = 0.5.
    let start = MaterialParams {
        rate_sensitivity: 0.05,
        thermal_softening_exponent: 0.5,
        ..MaterialParams { ..truth.clone() }
    };
    let start = MaterialParams {
        yield_stress: 400e6,
        saturation_stress: 700e6,
        linear_hardening: 300e6,
        hardening_exponent: 30.0,
        ..start
    };
    let fit = calibrate(&curves, &FitOptions { base: start, ..FitOptions::default() }).unwrap();
    let names: Vec<&str> = fit.fit.iter().map(|p| p.symbol()).collect();
    println!(
        "multi-rate, noise-free: {names:?} = {:?} in {} iterations, rms {:.3e} Pa",
        fit.values, fit.iterations, fit.rms
    );
    assert_eq!(names, ["y0", "y_inf", "h", "eta", "C", "m"]);
    // Measured: worst relative error 4.6e-8 (y0), rms 2.9 Pa.
    for (param, value) in fit.fit.iter().zip(&fit.values) {
        let expected = param.get(&truth);
        assert!((value / expected - 1.0).abs() < 5e-7, "{}: {value} vs {expected}", param.symbol());
    }
    assert!(fit.rms < 30.0, "rms {}", fit.rms);
}
