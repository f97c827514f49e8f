//! `shpb-study calibrate` end to end on the shipped example curve, and its bad-input exits.

use std::process::Command;

use crate::common::scratch;
use shpb_study::material::MaterialParams;
use shpb_study::signal::Table;

/// Write `text` to `dir/name`; its path as a string.
fn write_in(dir: &std::path::Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

fn calibrate(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_shpb-study")).arg("calibrate").args(args).output();
    let out = out.unwrap();
    let text =
        String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    (out.status.code().unwrap_or(-1), text)
}

#[derive(serde::Deserialize)]
struct FitToml {
    material: MaterialParams,
}

#[test]
fn fits_the_example_curve_and_writes_a_usable_material_table() {
    let dir = scratch("ok");
    let curve = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/experiment.csv");
    let (code, text) = calibrate(&[curve, "-o", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    assert!(
        text.contains("yield_stress") && text.contains("RMS error") && text.contains("iterations")
    );
    let fit: FitToml =
        toml::from_str(&std::fs::read_to_string(dir.join("fit.toml")).unwrap()).unwrap();
    fit.material.validate().unwrap();
    // experiment.csv is Table 1 plus 5 MPa noise: within 1 % (y0, y_inf, h) and 3 % (η).
    let table1 = MaterialParams::default();
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(rel(fit.material.yield_stress, table1.yield_stress) < 0.01);
    assert!(rel(fit.material.saturation_stress, table1.saturation_stress) < 0.01);
    assert!(rel(fit.material.linear_hardening, table1.linear_hardening) < 0.01);
    assert!(rel(fit.material.hardening_exponent, table1.hardening_exponent) < 0.03);
    let table = Table::parse(&std::fs::read_to_string(dir.join("fit.csv")).unwrap()).unwrap();
    let residual = table.column("residual_Pa").unwrap();
    let fitted = table.column("stress_fitted_Pa").unwrap();
    let measured = table.column("stress_measured_Pa").unwrap();
    assert_eq!(table.len(), 500);
    assert!((0..500)
        .all(|i| (fitted[i] - measured[i] - residual[i]).abs() < 1e-6 * measured[i].abs() + 1.0));
    assert!(dir.join("fit.png").exists());
}

#[test]
fn bad_curves_exit_with_2_and_say_why() {
    let dir = scratch("bad");
    let write = |name: &str, text: &str| write_in(&dir, name, text);
    let cases = [
        (write("cols.csv", "eps,sigma\n0.1,1\n"), "missing column `strain or strain_true`"),
        (write("cell.csv", "strain,stress_MPa\n0.01,600\n0.02,six\n"), "line 3"),
        (
            write("few.csv", "strain,stress_MPa\n0.01,600\n0.02,650\n"),
            "2 points cannot determine 4",
        ),
        (
            write("order.csv", "strain,stress_MPa\n0.01,600\n0.03,650\n0.02,660\n"),
            "line 4: strain does not increase",
        ),
    ];
    for (path, expected) in &cases {
        let (code, text) = calibrate(&[path.as_str(), "-o", dir.to_str().unwrap()]);
        assert_eq!(code, 2, "{path}: {text}");
        assert!(text.contains(expected), "{path}: {text}");
    }
    let good = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/experiment.csv");
    let (code, text) = calibrate(&[good, "--fit", "y0,k"]);
    assert_eq!(code, 2);
    assert!(text.contains("unknown parameter `k`"), "{text}");
    let (code, text) = calibrate(&[good, "--curve", "plastic"]);
    assert_eq!(code, 2);
    assert!(text.contains("curve kind"), "{text}");
    let base = write("base.toml", "[material]\nyield_stress = -1.0\n");
    let (code, text) = calibrate(&[good, "--material", &base]);
    assert_eq!(code, 2);
    assert!(text.contains("yield_stress"), "{text}");
}

#[test]
fn fits_rate_and_thermal_factors_to_the_shipped_multi_rate_curves() {
    // studies/multi-rate.csv: four curves (1e-3, 1e2, 1e4 1/s at 293.15 K; 2661.9 1/s at
    // 673.15 K) of studies/multi-rate.toml's law (C = 0.02, m = 1.03) plus 5 MPa noise. Fit C and
    // m from a base whose C and m are wrong (the hardening is Table 1, the truth).
    let dir = scratch("multi");
    let base = dir.join("base.toml");
    let law =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/studies/multi-rate.toml"))
            .unwrap()
            .replace("rate_sensitivity = 0.02 ", "rate_sensitivity = 0.05 ")
            .replace("thermal_softening_exponent = 1.03", "thermal_softening_exponent = 0.6");
    std::fs::write(&base, law).unwrap();
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/multi-rate.csv");
    let args =
        [data, "--material", base.to_str().unwrap(), "--fit", "C,m", "-o", dir.to_str().unwrap()];
    let (code, text) = calibrate(&args);
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("4 curves, 600 points"), "{text}");
    let fit: FitToml =
        toml::from_str(&std::fs::read_to_string(dir.join("fit.toml")).unwrap()).unwrap();
    println!("{text}");
    // 600 points with 5 MPa noise: C within 2 %, m within 2 % of the truth.
    assert!((fit.material.rate_sensitivity / 0.02 - 1.0).abs() < 0.02, "{text}");
    assert!((fit.material.thermal_softening_exponent / 1.03 - 1.0).abs() < 0.02, "{text}");
    let table = Table::parse(&std::fs::read_to_string(dir.join("fit.csv")).unwrap()).unwrap();
    assert_eq!(table.len(), 600);
    let rates = table.column("strain_rate_1_s").unwrap();
    assert_eq!((rates[0], rates[599]), (1e-3, 2661.9));
    assert_eq!(table.column("initial_temperature_K").unwrap()[599], 673.15);
}

#[test]
fn curves_at_rates_given_after_at_signs_recover_the_rate_sensitivity() {
    // Two noise-free `curve` outputs of the Johnson–Cook law (C = 0.014 above 1 1/s) at 1 and
    // 1e4 1/s, given as FILE@RATE@T; only C is fitted, from a base with C = 0.05.
    let dir = scratch("at");
    let law = dir.join("law.toml");
    std::fs::write(&law, "[material]\nrate_law = \"johnson_cook\"\nreference_strain_rate = 1.0\n")
        .unwrap();
    let mut files = Vec::new();
    for rate in ["1", "1e4"] {
        let out = dir.join(format!("curve_{rate}.csv"));
        let status = Command::new(env!("CARGO_BIN_EXE_shpb-study"))
            .args([
                "curve",
                "--material",
                law.to_str().unwrap(),
                "--strain-rate",
                rate,
                "--to",
                "0.2",
            ])
            .args(["--points", "41", "-o", out.to_str().unwrap()])
            .status()
            .unwrap();
        assert!(status.success());
        files.push(format!("{}@{rate}@673.15", out.display()));
    }
    let base = dir.join("base.toml");
    std::fs::write(&base, "[material]\nrate_law = \"johnson_cook\"\nreference_strain_rate = 1.0\nrate_sensitivity = 0.05\n").unwrap();
    let out = dir.join("fit");
    let mut args: Vec<&str> = files.iter().map(String::as_str).collect();
    args.extend(["--material", base.to_str().unwrap(), "--fit", "C", "-o", out.to_str().unwrap()]);
    let (code, text) = calibrate(&args);
    assert_eq!(code, 0, "{text}");
    let fit: FitToml =
        toml::from_str(&std::fs::read_to_string(out.join("fit.toml")).unwrap()).unwrap();
    assert!((fit.material.rate_sensitivity / 0.014 - 1.0).abs() < 1e-4, "{text}");
}

#[test]
fn bad_rates_and_temperatures_exit_with_2_and_say_why() {
    let dir = scratch("bad_rate");
    let write = |name: &str, text: &str| write_in(&dir, name, text);
    let plain = write(
        "plain.csv",
        "strain,stress_MPa\n0.01,600\n0.02,650\n0.03,660\n0.04,670\n0.05,680\n0.06,690\n",
    );
    let rated = write(
        "rated.csv",
        "strain,stress_MPa,strain_rate_1_s\n0.01,600,1e3\n0.02,650,1e3\n0.03,660,0\n0.04,670,1e3\n0.05,680,1e3\n",
    );
    let jc = write("jc.toml", "[material]\nrate_law = \"johnson_cook\"\n");
    let eq10 = write("eq10.toml", "[material]\nyield_stress = 6e8\n");
    let at = |suffix: &str| format!("{plain}{suffix}");
    let cases: Vec<(Vec<String>, &str)> = vec![
        (vec![at("@fast")], "`fast` after `@` is not a number"),
        (vec![at("@1e3@300@4")], "too many `@`"),
        (vec![at("@-1")], "strain rate -1 1/s: must be finite and > 0"),
        (vec![at("@1e3@0")], "temperature 0 K: must be finite and > 0"),
        (vec![format!("{rated}@1e3")], "has a `strain_rate_1_s` column"),
        (vec![rated.clone()], "line 4: `strain_rate_1_s` = 0 must be > 0"),
        (vec![plain.clone(), "--material".into(), jc.clone()], "has no strain rate"),
        (
            vec![at("@1e3"), "--material".into(), eq10.clone(), "--fit".into(), "C".into()],
            "rate_law = \"johnson_cook\"",
        ),
        (vec![at("@1e3"), "--fit".into(), "y0,Q".into()], "unknown parameter `Q`"),
        (
            vec![
                at("@1e3@3000"),
                "--material".into(),
                write("hot.toml", "[material]\nthermal_law = \"johnson_cook\"\n"),
            ],
            "at or above melting_temperature",
        ),
    ];
    for (args, expected) in cases {
        let out = dir.join("out");
        let mut all: Vec<&str> = args.iter().map(String::as_str).collect();
        all.extend(["-o", out.to_str().unwrap()]);
        let (code, text) = calibrate(&all);
        assert_eq!(code, 2, "{args:?}: {text}");
        assert!(text.contains(expected), "{args:?}: {text}");
    }
}

/// The engineering stress (Pa) of `law` driven at the constant engineering strain rate `rate`
/// (1/s) from Table 1's temperature, as a function of the engineering strain, interpolated
/// linearly between driver points 1e-4 apart (up to 0.45).
fn driven_curve(law: &MaterialParams, rate: f64) -> impl Fn(f64) -> f64 {
    use shpb_study::material::{uniaxial_curve, RateMeasure, UniaxialLoading};
    let strains: Vec<f64> = (0..=4500).map(|k| k as f64 * 1e-4).collect();
    let loading = UniaxialLoading {
        strain_rate: Some(rate),
        rate_measure: RateMeasure::Engineering,
        initial_temperature: law.initial_temperature,
    };
    let points = uniaxial_curve(&law.principal_law().unwrap(), &strains, &loading).unwrap();
    let stress: Vec<f64> = points.iter().map(|p| p.stress_eng).collect();
    move |e: f64| {
        let x = (e / 1e-4).clamp(0.0, 4499.0);
        let k = x.floor() as usize;
        stress[k] + (x - k as f64) * (stress[k + 1] - stress[k])
    }
}

#[test]
fn an_analyze_campaign_table_is_one_curve_per_test_at_its_measured_rate() {
    // Three synthetic shots (plateau rates 1000, 2000 and 3500 1/s, 10 µs ramps, 100 µs) of a
    // specimen that follows the Johnson–Cook-rate law (Table 1 hardening, C = 0.05 above
    // 100 1/s) at its plateau rate, analysed as a campaign; the combined stress_strain.csv goes
    // to calibrate as it is. C and y0 are fitted from a base with C = 0.02.
    let dir = scratch("campaign");
    let shots = dir.join("shots");
    std::fs::create_dir_all(&shots).unwrap();
    let truth = MaterialParams {
        rate_law: shpb_study::material::RateLaw::JohnsonCook,
        rate_sensitivity: 0.05,
        reference_strain_rate: 100.0,
        ..MaterialParams::default()
    };
    use shpb_study::signal::synthetic::{gauge_signals, Loading};
    for (k, rate) in [1000.0, 2000.0, 3500.0].into_iter().enumerate() {
        let loading = Loading { strain_rate: rate, rise_time: 10e-6, duration: 100e-6 };
        let timing = (0.2e-6, 2500, 40e-6);
        let setup = shpb_study::signal::Setup::default();
        let s =
            gauge_signals(&setup, &loading, &driven_curve(&truth, rate), timing, (2e-7, k as u64));
        let mut text = String::from("time_s,incident,transmitted\n");
        for i in 0..s.time.len() {
            text += &format!("{:e},{:e},{:e}\n", s.time[i], s.incident[i], s.transmitted[i]);
        }
        write_in(&shots, &format!("shot_{k}.csv"), &text);
    }
    let analysed = dir.join("analysed");
    let (code, text) =
        super::signal_cli::analyze(&[shots.to_str().unwrap(), "-o", analysed.to_str().unwrap()]);
    assert_eq!(code, 0, "{text}");
    let base = write_in(
        &dir,
        "base.toml",
        "[material]\nrate_law = \"johnson_cook\"\nrate_sensitivity = 0.02\nreference_strain_rate = 100.0\n",
    );
    let table = analysed.join("stress_strain.csv");
    let out = dir.join("fit");
    let (code, text) = calibrate(&[
        table.to_str().unwrap(),
        "--curve",
        "engineering",
        "--from-strain",
        "0.02",
        "--material",
        &base,
        "--fit",
        "y0,C",
        "-o",
        out.to_str().unwrap(),
    ]);
    println!("{text}");
    assert_eq!(code, 0, "{text}");
    assert!(text.contains("to 3 curves"), "{text}");
    let fit: FitToml =
        toml::from_str(&std::fs::read_to_string(out.join("fit.toml")).unwrap()).unwrap();
    let (c, y0) = (fit.material.rate_sensitivity, fit.material.yield_stress);
    println!("C = {c} (truth 0.05), y0 = {y0:e} Pa (truth {:e} Pa)", truth.yield_stress);
    // Each test's rate is its measured mean over the fitted rows: the plateau rate within the
    // analysis' error (the rows past 0.02 strain are on the plateau but for the start of the
    // last ramp). The fit's RMS error is about 0.03 % of the ~1 GPa stresses (2e-7 strain
    // noise, the 1-wave analysis); an error of that size that differed between the rates would
    // move C by 3e-4 / (C ln 3.5 / R) ≈ 0.6 %: C within 1 %, y0 within 0.2 %.
    assert!((c / 0.05 - 1.0).abs() < 0.01, "C = {c}");
    assert!((y0 / truth.yield_stress - 1.0).abs() < 2e-3, "y0 = {y0}");
    let fitted = Table::parse(&std::fs::read_to_string(out.join("fit.csv")).unwrap()).unwrap();
    let rates = fitted.column("strain_rate_1_s").unwrap();
    let (first, last) = (rates[0], rates[rates.len() - 1]);
    assert!(
        (first / 1000.0 - 1.0).abs() < 0.01 && (last / 3500.0 - 1.0).abs() < 0.01,
        "{first} {last}"
    );
}

#[test]
fn bad_campaign_tables_exit_with_2_and_name_the_test() {
    let dir = scratch("bad_campaign");
    let header =
        "test,time_s,strain_rate_1_s,strain_eng,stress_eng_Pa,strain_true,stress_true_Pa\n";
    let rows = |test: &str, n: usize| -> String {
        (0..n)
            .map(|i| {
                let e = 0.01 * (i + 1) as f64;
                format!(
                    "{test},{:e},1000,{e},{},{},{}\n",
                    i as f64 * 1e-5,
                    5e8 + 1e9 * e,
                    -(-e).ln_1p(),
                    (5e8 + 1e9 * e) * (1.0 - e)
                )
            })
            .collect()
    };
    let cases = [
        (
            "short.csv",
            format!("{header}{}{}", rows("a", 10), rows("b", 2)),
            "test `b` (first line 12): 2 points",
        ),
        ("empty.csv", format!("{header}{}", rows("", 3)), "line 2: empty `test` cell"),
        (
            "missing.csv",
            format!("test,time_s,strain_eng\n{}", "a,0,0.01\n"),
            "test `a` (first line 2): missing column",
        ),
    ];
    for (name, text, expected) in cases {
        let file = write_in(&dir, name, &text);
        let (code, out) = calibrate(&[&file, "-o", dir.join("out").to_str().unwrap()]);
        assert_eq!(code, 2, "{name}: {out}");
        assert!(out.contains(name) && out.contains(expected), "{name}: {out}");
    }
    let file = write_in(&dir, "good.csv", &format!("{header}{}", rows("a", 10)));
    let (code, out) =
        calibrate(&[&format!("{file}@1000"), "-o", dir.join("out").to_str().unwrap()]);
    assert_eq!(code, 2, "{out}");
    assert!(out.contains("campaign table") && out.contains("@"), "{out}");
}

/// A hardening specimen: Table 1's law with the saturation stress above the yield stress.
fn hardening() -> MaterialParams {
    MaterialParams { saturation_stress: 8e8, ..MaterialParams::default() }
}

/// An `analyze` output of [`hardening`] at 2 000 1/s whose first strains are the
/// non-equilibrium rise: there the back face lags, the 1-wave stress is the true one times
/// 1 − R/2 with R = 0.8 (1 − ε/0.03) falling to 0 at 3 %; the equilibrium ratio column is that R
/// plus a ±0.02 wobble (the 2-wave front force is the noisier one). Rows every 1e-4 of
/// engineering strain up to 0.3.
fn rise_record() -> String {
    let law = driven_curve(&hardening(), 2000.0);
    let mut text =
        String::from("time_s,strain_rate_1_s,strain_eng,stress_eng_Pa,equilibrium_ratio\n");
    for k in 0..=3000 {
        let e = k as f64 * 1e-4;
        let lag = (0.8 * (1.0 - e / 0.03)).max(0.0);
        let ratio = lag + 0.02 * (300.0 * e).sin();
        let stress = law(e) * (1.0 - 0.5 * lag);
        text += &format!("{:e},2000,{e:e},{stress:e},{ratio:e}\n", e / 2000.0);
    }
    text
}

#[test]
fn an_analyze_output_is_fitted_from_its_equilibrium_by_default() {
    // The fit starts at the first row after which |R| stays within 0.1: 0.8 (1 − ε/0.03) = 0.1
    // at ε = 0.02625, moved by at most 0.02 / 0.8 × 0.03 = 7.5e-4 by the wobble (the rise has
    // no overshoot). Its law then follows the true curve beyond 3 % (the rows up to 3 % still
    // lag by up to 2 %, inside the tolerance); fitted from 0 it reads the rise as hardening
    // from zero and misses the true curve there.
    let dir = scratch("equilibrium");
    let record = write_in(&dir, "stress_strain.csv", &rise_record());
    let truth = driven_curve(&hardening(), 2000.0);
    let fit_of = |extra: &[&str], name: &str| {
        let out = dir.join(name);
        let mut args = vec![record.as_str(), "--curve", "engineering", "-o", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let (code, text) = calibrate(&args);
        assert_eq!(code, 0, "{text}");
        let fitted = Table::parse(&std::fs::read_to_string(out.join("fit.csv")).unwrap()).unwrap();
        let (strain, stress) =
            (fitted.column("strain_eng").unwrap(), fitted.column("stress_fitted_Pa").unwrap());
        let first = strain[0];
        let worst = strain
            .iter()
            .zip(stress)
            .filter(|(e, _)| **e >= 0.03)
            .fold(0.0_f64, |m, (e, s)| m.max((s / truth(*e) - 1.0).abs()));
        (text, first, worst)
    };
    let (text, first, worst) = fit_of(&[], "default");
    println!("{text}");
    assert!(text.contains("from where the specimen is in equilibrium"), "{text}");
    assert!((0.02625 - 7.5e-4..=0.02625 + 7.5e-4).contains(&first), "first fitted strain {first}");
    assert!(text.contains(&format!("fitted strain {first} to 0.3")), "{text}");
    assert_eq!(text.matches("Table 1's (E = 184 GPa, ν = 0.25)").count(), 1, "{text}");
    let (text, from_zero, worst_whole) = fit_of(&["--from-strain", "0"], "whole");
    assert!(text.contains("from --from-strain 0") && from_zero == 0.0, "{text}");
    println!("fitted law vs the true curve beyond 3 %: {worst:.2e} from the equilibrium, {worst_whole:.2e} from 0");
    // Measured: 9.7e-3 from the equilibrium (the lagging rows up to 3 % pull the law's start),
    // 4.1e-2 from 0.
    assert!(worst < 0.02, "from the equilibrium: {worst}");
    assert!(worst_whole > 3.0 * worst, "from 0: {worst_whole}");
}

#[test]
fn a_parameter_on_its_bound_is_named_and_not_quoted_with_an_error() {
    // A perfectly plastic curve (y_inf = y0 = 600 MPa, h = 0) fitted for y0 and h: h goes to
    // its lower bound 0. The summary and fit.toml say so; y0 is an estimate with its error.
    let truth = MaterialParams {
        yield_stress: 6e8,
        saturation_stress: 6e8,
        linear_hardening: 0.0,
        ..MaterialParams::default()
    };
    let law = driven_curve(&truth, 1.0);
    let mut text = String::from("strain,stress_Pa\n");
    for k in 1..=300 {
        let e = k as f64 * 1e-3;
        text += &format!("{e:e},{:e}\n", law(e));
    }
    let dir = scratch("bound");
    let curve = write_in(&dir, "plastic.csv", &text);
    let base = write_in(
        &dir,
        "base.toml",
        "[material]\nyield_stress = 5e8\nsaturation_stress = 6e8\nlinear_hardening = 1e9\n",
    );
    let out = dir.join("fit");
    let (code, text) = calibrate(&[
        &curve,
        "--curve",
        "engineering",
        "--material",
        &base,
        "--fit",
        "y0,h",
        "-o",
        out.to_str().unwrap(),
    ]);
    println!("{text}");
    assert_eq!(code, 0, "{text}");
    let line = |symbol: &str| {
        text.lines().find(|l| l.trim_start().starts_with(symbol)).unwrap_or("").to_string()
    };
    assert!(
        line("h ").contains("at its lower bound (0 Pa)") && !line("h ").contains('±'),
        "{text}"
    );
    assert!(line("y0 ").contains('±') && !line("y0 ").contains("bound"), "{text}");
    assert!(!text.contains("Table 1's"), "a --material fit names no Table 1 constants: {text}");
    let toml = std::fs::read_to_string(out.join("fit.toml")).unwrap();
    assert!(toml.contains("# h (linear_hardening) is at its lower bound (0 Pa)"), "{toml}");
    let fit: FitToml = toml::from_str(&toml).unwrap();
    assert!((fit.material.yield_stress / 6e8 - 1.0).abs() < 1e-3, "{}", fit.material.yield_stress);
    let u = std::fs::read_to_string(out.join("uncertainty.toml")).unwrap();
    let u: toml::Table = toml::from_str(&u).unwrap();
    assert_eq!(u["at_bound"].as_array().unwrap()[1].as_str(), Some("lower"), "{u}");
    assert_eq!(u["at_bound"].as_array().unwrap()[0].as_str(), Some(""), "{u}");
    assert!(u["std_error"].as_array().unwrap()[1].as_float().unwrap().is_nan(), "{u}");
}
