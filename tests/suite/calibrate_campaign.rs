//! A campaign fitted through the model (`calibrate --campaign`): three bar-loaded shots of a B0
//! specimen on G1 at strikers of 12, 17.6 and 24 m/s (a Johnson–Cook rate law, μ = 0.12), made by
//! the tool itself, with 2e-6 strain noise and a trigger delay of a few µs each, and a
//! quasi-static curve at 1e-3 1/s with 5 MPa noise drawn from the same law. The fit starts 15–30 %
//! away and must recover the law, the friction and the delays within their standard errors; a
//! record made with contact on the material points, fitted with face contact, must end with the
//! verdict that the model cannot explain it (exit 1); bad campaign files exit 2 before any run.

use std::path::Path;

use shpb_study::calibrate::curve_stress;
use shpb_study::calibrate::{Curve, CurveKind};
use shpb_study::output::csv;
use shpb_study::shpb::{run_case, Case};
use shpb_study::signal::Table;

use crate::common::{fake_run, lcg, scratch, shpb_study};

/// The truth's law and friction, and the rig's shot of striker `velocity` (m/s).
fn shot_case(velocity: f64, friction: f64, contact_points: &str) -> String {
    format!(
        "name = \"shot\"\nspecimen = {{ mesh = \"B0\" }}\ngrid = {{ preset = \"G1\" }}\n\
         contact = {{ friction = {friction}, points = \"{contact_points}\" }}\n\
         time = {{ dt = \"auto\" }}\noutput = {{ snapshots = 0 }}\n\
         [material]\nrate_law = \"johnson_cook\"\nreference_strain_rate = 1e-3\n{}\n\
         [loading]\nkind = \"bars\"\nend_time = 40e-6\n[striker]\nvelocity = {velocity}\n",
        LAW.iter().map(|(k, v)| format!("{k} = {v:e}")).collect::<Vec<_>>().join("\n")
    )
}

/// The truth: Table 1's Eq. 10 with C = 0.02.
const LAW: [(&str, f64); 5] = [
    ("yield_stress", 625.95e6),
    ("saturation_stress", 1041.398e6),
    ("linear_hardening", 1586.009e6),
    ("hardening_exponent", 150.402),
    ("rate_sensitivity", 0.02),
];
/// The start: 15–30 % away from the truth, in the order of `LAW`.
const START: [f64; 5] = [1.2, 0.85, 1.25, 0.8, 1.3];
const STRIKERS: [f64; 3] = [12.0, 17.6, 24.0];
/// The trigger delays of the three records, s.
const DELAYS: [f64; 3] = [1.5e-6, -2.0e-6, 2.5e-6];
const GAUGE_NOISE: f64 = 2e-6;

/// A normal deviate (Box–Muller on the fixed sequence of `lcg`).
fn gaussian(seed: &mut u64) -> f64 {
    let (a, b) = (lcg(seed).max(1e-300), lcg(seed));
    (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
}

/// Run the case file `text` into `dir` and write its gauge record `delay` late with noise as
/// `target`.
fn record(text: &str, dir: &Path, delay: f64, seed: u64, target: &Path) {
    let path = dir.join("truth.toml");
    std::fs::write(&path, text).unwrap();
    let case = Case::from_path(&path).unwrap();
    let summary = run_case(&case, dir, &|_| {}).unwrap();
    assert!(summary.is_ok(), "{:?}", summary.error);
    let table = Table::parse(&std::fs::read_to_string(dir.join("signals.csv")).unwrap()).unwrap();
    let mut seed = seed;
    let time: Vec<f64> = table.column("time_s").unwrap().iter().map(|t| t + delay).collect();
    let mut noisy = |name: &str| -> Vec<f64> {
        table.column(name).unwrap().iter().map(|v| v + GAUGE_NOISE * gaussian(&mut seed)).collect()
    };
    let (incident, transmitted) = (noisy("incident"), noisy("transmitted"));
    let columns: [&[f64]; 3] = [&time, &incident, &transmitted];
    std::fs::write(target, csv::columns_text(&["time_s", "incident", "transmitted"], &columns))
        .unwrap();
}

/// The quasi-static curve of the truth's law at 1e-3 1/s with 5 MPa noise, as strain and
/// stress_MPa.
fn quasi_static(truth: &Case, path: &Path) {
    let strain: Vec<f64> = (1..=80).map(|k| 0.002 * k as f64).collect();
    let curve = Curve::new(CurveKind::True, strain.clone(), vec![1.0; strain.len()])
        .and_then(|c| c.at(Some(1e-3), None))
        .unwrap();
    let stress = curve_stress(&truth.material, &curve).unwrap();
    let mut seed = 99;
    let mpa: Vec<f64> = stress.iter().map(|s| s * 1e-6 + 5.0 * gaussian(&mut seed)).collect();
    std::fs::write(path, csv::columns_text(&["strain", "stress_MPa"], &[&strain, &mpa])).unwrap();
}

/// The start's case file of a shot: the truth's with the law START away and μ = 0.08.
fn start_case(velocity: f64) -> String {
    let mut text = shot_case(velocity, 0.08, "faces");
    for ((key, value), factor) in LAW.iter().zip(START) {
        text =
            text.replace(&format!("{key} = {value:e}"), &format!("{key} = {:e}", value * factor));
    }
    text
}

/// The window of every record: from the reflected wave's arrival at the incident gauge to the
/// end of the simulated time, 3 µs inside each end so that a delay of up to 3 µs keeps it in.
fn window(case: &Case) -> [f64; 2] {
    let rig = case.rig();
    let transit = 2.0 * rig.gauges.incident_distance / rig.wave_speed();
    [10e-6 + transit + 3e-6, 10e-6 + transit + case.loading.end_time - 3e-6]
}

#[derive(serde::Deserialize)]
struct UncertaintyToml {
    names: Vec<String>,
    value: Vec<f64>,
    std_error: Vec<f64>,
    at_bound: Vec<String>,
}

#[test]
fn a_campaign_of_three_shots_and_a_curve_recovers_the_rate_law_friction_and_delays() {
    let dir = scratch("three");
    let mut shots = String::new();
    let mut truth = None;
    for (k, (&v, &delay)) in STRIKERS.iter().zip(&DELAYS).enumerate() {
        let target = dir.join(format!("shot{k}.csv"));
        let run = dir.join(format!("truth{k}"));
        std::fs::create_dir_all(&run).unwrap();
        record(&shot_case(v, 0.12, "faces"), &run, delay, 7 + k as u64, &target);
        let case = Case::from_path(&run.join("truth.toml")).unwrap();
        std::fs::write(dir.join(format!("start{k}.toml")), start_case(v)).unwrap();
        let [t0, t1] = window(&case);
        shots.push_str(&format!(
            "[[shot]]\nname = \"v{k}\"\ncase = \"start{k}.toml\"\ntarget = \"shot{k}.csv\"\n\
             window = [{t0:e}, {t1:e}]\ntime_offset = true\n"
        ));
        truth = Some(case);
    }
    let truth = truth.unwrap();
    quasi_static(&truth, &dir.join("quasi-static.csv"));
    let campaign = format!(
        "[fit]\nparameters = [\"y0\", \"y_inf\", \"h\", \"eta\", \"C\", \"friction\"]\n\
         signal = \"gauges\"\n{shots}[[curve]]\nfile = \"quasi-static.csv\"\nstrain_rate = 1e-3\n"
    );
    let file = dir.join("campaign.toml");
    std::fs::write(&file, campaign).unwrap();
    let out = dir.join("fit");
    let args =
        ["calibrate", "--campaign", file.to_str().unwrap(), "-j", "2", "-o", out.to_str().unwrap()];
    let (code, text) = shpb_study(&args);
    println!("{text}");
    assert_eq!(code, 0, "{text}");
    // Residuals that are the records' noise: χ² within 3 spreads of N − p (measured −0.7).
    assert!(text.contains("The residuals are the records' noise"), "{text}");
    let u: UncertaintyToml =
        toml::from_str(&std::fs::read_to_string(out.join("uncertainty.toml")).unwrap()).unwrap();
    let mut exact: Vec<(String, f64)> = ["y0", "y_inf", "h", "eta", "C"]
        .iter()
        .zip(LAW)
        .map(|(n, (_, v))| (n.to_string(), v))
        .collect();
    exact.push(("friction".into(), 0.12));
    exact.extend(DELAYS.iter().enumerate().map(|(k, d)| (format!("time_offset@v{k}"), *d)));
    // Measured (2 cores, -j 2): y0 −0.19 %, y_inf −0.06 %, h +0.71 %, eta +0.88 %, C +0.54 %,
    // μ −0.0041, delays within 2.8 ns, every one within 2.74 standard errors. The bounds of y0,
    // y_inf and eta are about 10 × those errors; h, C, μ and the delays keep tighter bounds.
    let tolerance = |name: &str| match name {
        "y0" => 0.02,
        "y_inf" => 0.006,
        "h" => 0.03,
        "eta" => 0.09,
        "C" => 0.03,
        "friction" => 0.013 / 0.12,
        _ => 30e-9 / 1.5e-6,
    };
    for (name, truth) in &exact {
        let k = u.names.iter().position(|n| n == name).unwrap();
        let (value, se) = (u.value[k], u.std_error[k]);
        let z = (value - truth) / se;
        println!("{name}: {value:.6e} ± {se:.3e}, truth {truth:.6e}, z = {z:+.2}");
        assert!(u.at_bound[k].is_empty(), "{name} on a bound");
        assert!(z.abs() < 3.0, "{name}: {value} ± {se}, truth {truth}");
        let scale = if name.starts_with("time_offset") { 1.5e-6 } else { truth.abs() };
        assert!((value - truth).abs() < tolerance(name) * scale, "{name}: {value} vs {truth}");
    }
    for k in 0..3 {
        assert!(out.join(format!("shots/v{k}/fit.png")).is_file());
    }
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(report.contains("explains every record"), "{report}");
    // A second call (or one after an interruption) reads every finished run back.
    let (code, again) = shpb_study(&args);
    assert_eq!(code, 0, "{again}");
    assert!(again.contains(" 0 simulated") && again.contains("reused"), "{again}");
}

#[test]
fn a_point_contact_record_fitted_with_face_contact_ends_with_the_verdict_and_exit_1() {
    // The record of the 17.6 m/s shot made with the paper's contact on the material points
    // (10–14 % more f_i than face contact), fitted with face contact: no law explains it.
    let dir = scratch("mismatch");
    let run = dir.join("truth");
    std::fs::create_dir_all(&run).unwrap();
    record(&shot_case(17.6, 0.12, "material_points"), &run, 0.0, 3, &dir.join("shot.csv"));
    let case = Case::from_path(&run.join("truth.toml")).unwrap();
    std::fs::write(dir.join("start.toml"), start_case(17.6)).unwrap();
    let [t0, t1] = window(&case);
    let campaign = format!(
        "[fit]\nparameters = [\"h\", \"friction\"]\nsignal = \"gauges\"\n[[shot]]\n\
         case = \"start.toml\"\ntarget = \"shot.csv\"\nwindow = [{t0:e}, {t1:e}]\n"
    );
    let file = dir.join("campaign.toml");
    std::fs::write(&file, campaign).unwrap();
    let out = dir.join("fit");
    // Three iterations suffice to show it: unfitted, the residual is 100 × the noise (measured
    // 95–109 × after 18 iterations with y_inf fitted too).
    let file = file.to_str().unwrap();
    let args =
        ["calibrate", "--campaign", file, "--max-iterations", "3", "-o", out.to_str().unwrap()];
    let (code, text) = shpb_study(&args);
    println!("{text}");
    assert_eq!(code, 1, "{text}");
    assert!(text.contains("cannot explain the records") && text.contains("worst start"), "{text}");
    assert!(text.contains("contact.points"), "{text}");
    let fit = std::fs::read_to_string(out.join("fit.toml")).unwrap();
    assert!(fit.contains("VERDICT"), "{fit}");
    assert!(out.join("report.html").is_file() && out.join("shots/start/fit.png").is_file());
}

#[test]
fn bad_campaign_files_exit_2_naming_the_key_before_anything_runs() {
    let dir = scratch("bad");
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path.to_str().unwrap().to_string()
    };
    write("case.toml", "[specimen]\nmesh = \"B0\"\n[loading]\nend_time = 20e-6\n");
    write(
        "other.toml",
        "[specimen]\nmesh = \"B0\"\n[material]\nyield_stress = 7e8\n[loading]\nend_time = 20e-6\n",
    );
    write("target.csv", "time_s,f_i_N\n0,0\n5e-6,1e4\n1e-5,2e4\n1.5e-5,3e4\n2e-5,4e4\n");
    write("one.csv", "strain,stress_MPa\n0.01,700\n");
    let shot = "[[shot]]\ncase = \"case.toml\"\ntarget = \"target.csv\"\n";
    let out = dir.join("out");
    let cases: Vec<(String, &str)> = vec![
        (format!("{shot}colour = 1\n"), "unknown field `colour`"),
        ("[fit]\nparameters = [\"y0\"]\n".into(), "no [[shot]]"),
        (format!("{shot}weight = -1\n"), "shot[1].weight = -1: must be > 0"),
        (format!("{shot}noise = 0\n"), "shot[1].noise = 0"),
        (format!("{shot}window = [3e-5, 1e-5]\n"), "shot[1].window"),
        (shot.replace("case.toml", "missing.toml"), "shot[1].case"),
        (shot.replace("target.csv", "missing.csv"), "shot[1].target"),
        (format!("{shot}{shot}"), "two records are named \"case\""),
        (format!("{shot}name = \"a/b\"\n"), "shot[1].name"),
        (format!("[fit]\nparameters = [\"y0\", \"mu\"]\n{shot}"), "unknown parameter `mu`"),
        (
            format!("[fit]\nparameters = [\"C\"]\n{shot}"),
            "`C` (rate_sensitivity) is not a parameter",
        ),
        (
            format!("[fit]\nparameters = [\"y0\", \"friction\"]\nfriction_per_shot = true\n{shot}"),
            "remove `friction`",
        ),
        (
            format!(
                "{shot}[[shot]]\nname = \"b\"\ncase = \"other.toml\"\ntarget = \"target.csv\"\n"
            ),
            "`material.yield_stress` differs",
        ),
        (format!("{shot}[[curve]]\nfile = \"one.csv\"\n"), "curve[1].file: 1 points"),
        (format!("{shot}[[curve]]\nfile = \"target.csv\"\nkind = \"nominal\"\n"), "curve[1].kind"),
    ];
    for (k, (text, expected)) in cases.iter().enumerate() {
        let file = write(&format!("campaign{k}.toml"), text);
        let (code, said) =
            shpb_study(&["calibrate", "--campaign", &file, "-o", out.to_str().unwrap()]);
        assert_eq!(code, 2, "{text}: {said}");
        assert!(said.contains(expected), "{text}: expected `{expected}` in: {said}");
        assert!(!out.join("evals").exists(), "{text} ran something");
    }
    let file = write("ok.toml", shot);
    for (extra, expected) in [
        (vec!["extra.csv"], "remove the FILE arguments"),
        (vec!["--window", "0,1e-5"], "--window applies to --model"),
        (vec!["--model", "case.toml"], "cannot be used with"),
    ] {
        let mut args = vec!["calibrate", "--campaign", file.as_str(), "-o", out.to_str().unwrap()];
        args.extend(extra);
        let (code, said) = shpb_study(&args);
        assert_eq!(code, 2, "{args:?}: {said}");
        assert!(said.contains(expected), "{args:?}: expected `{expected}` in: {said}");
    }
}

/// A fake simulation: f_i = 1e3 N · v · (1 + μ) · t / T with v the case's loading velocity, 21
/// rows, counting its runs.
struct LinearInFriction {
    calls: std::sync::atomic::AtomicUsize,
}

impl shpb_study::study::CaseRunner for LinearInFriction {
    fn run(
        &self,
        case: &Case,
        dir: &Path,
        _: &(dyn Fn(shpb_study::shpb::Progress) + Sync),
    ) -> shpb_study::shpb::RunSummary {
        self.calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        let force = 1e3 * case.loading.velocity * (1.0 + case.contact.friction);
        fake_run(case, dir, force, None)
    }
}

#[test]
fn each_shot_gets_its_own_friction_and_a_delay_costs_no_run() {
    use shpb_study::calibrate::model_fit::{Align, Signal, Target};
    use shpb_study::calibrate::model_fit::{Campaign, Shot};
    use shpb_study::calibrate::{fit_campaign, ModelFitOptions};
    // Two shots at 10 and 20 m/s with μ = 0.1 and 0.3, the second record 1 µs late; both start
    // at μ = 0.2. The fake's force is linear in μ and in time, so Gauss–Newton lands on both
    // frictions and the delay in its first step.
    let dir = scratch("per_shot");
    let shot = |name: &str, velocity: f64, mu: f64, delay: f64| {
        let mut case = Case { name: name.into(), ..Case::default() };
        (case.loading.velocity, case.loading.end_time) = (velocity, 20e-6);
        case.contact.friction = 0.2;
        let time: Vec<f64> = (0..=40).map(|k| 20e-6 * k as f64 / 40.0).collect();
        let force = time
            .iter()
            .map(|t| 1e3 * velocity * (1.0 + mu) * ((t - delay) / 20e-6).max(0.0))
            .collect();
        let target = Target { time, signals: vec![(Signal::IncidentForce, force)] };
        let window = Some("2e-6,19e-6".parse().unwrap());
        Shot {
            name: name.into(),
            case,
            target,
            window,
            align: Align::None,
            weight: 1.0,
            time_offset: delay > 0.0,
            noise: Some(1.0),
        }
    };
    let campaign = Campaign {
        shots: vec![shot("a", 10.0, 0.1, 0.0), shot("b", 20.0, 0.3, 1e-6)],
        curves: Vec::new(),
    };
    let options = ModelFitOptions {
        fit: Vec::new(),
        friction_per_shot: true,
        step: Some(1e-6),
        ..Default::default()
    };
    let runner = LinearInFriction { calls: std::sync::atomic::AtomicUsize::new(0) };
    let fit = fit_campaign(&campaign, &options, &dir, &runner, &|_| {}).unwrap();
    let names: Vec<String> = (0..fit.coordinates.len()).map(|k| fit.coordinates.name(k)).collect();
    assert_eq!(names, ["friction@a", "friction@b", "time_offset@b"]);
    // Forward differences of a linear model are exact up to round-off (measured 3e-13 for
    // μ, 1.3e-11 of a microsecond for the delay).
    for (value, truth) in fit.values.iter().zip([0.1, 0.3, 1e-6]) {
        let scale = if truth < 1e-3 { 1e-6 } else { 1.0 };
        assert!((value - truth).abs() < 1e-10 * scale, "{names:?}: {:?}", fit.values);
    }
    assert_eq!(fit.shots[1].case.contact.friction, fit.values[1]);
    // Each Jacobian: the centre's two runs and one per friction; the delay re-reads the centre.
    for iteration in &fit.iterations[1..] {
        assert!(iteration.runs <= 4, "{:?}", fit.iterations);
    }
    assert_eq!(fit.work.runs, runner.calls.load(std::sync::atomic::Ordering::SeqCst));
}
