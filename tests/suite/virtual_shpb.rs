//! The virtual SHPB (`loading.kind = "bars"`) against independent answers: the striker's pulse
//! at the incident gauge, the 1D impedance-mismatch reflection of elastic specimens, the energy
//! balance of bars and specimen, the classical 1-wave analysis of its own signals against the
//! material's homogeneous curve, the study tables and plot, case ids, and bad input (exit 2).

use polars::prelude::*;
use shpb_study::material::{uniaxial_curve, UniaxialLoading};
use shpb_study::mesh::specimen_mesh;
use shpb_study::output::atomic_write;
use shpb_study::shpb::case::{AutoKeyword, AutoOr, LoadingKind};
use shpb_study::shpb::model::{self, ShpbModel};
use shpb_study::shpb::VirtualShpbSummary;
use shpb_study::shpb::{run_case, Case, HistoryRow, Progress, RunStatus, RunSummary};
use shpb_study::signal::Table;
use shpb_study::study::{case_id, expand, run_study, CaseRunner, RunOptions, StudySpec};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use crate::common::{scratch, shpb_study};

/// A frictionless bar-loaded case on `mesh` / `grid` for `end_time` s, dt "auto".
fn bar_case(mesh: &str, grid: &str, end_time: f64) -> Case {
    let mut case = Case { name: "virtual".into(), ..Case::default() };
    case.loading.kind = LoadingKind::Bars;
    case.loading.end_time = end_time;
    case.specimen.mesh = mesh.into();
    case.grid.preset = grid.into();
    case.contact.friction = 0.0;
    case.time.dt = AutoOr::Auto(AutoKeyword::Auto);
    case.output.snapshots = 0;
    case
}

/// Run `case`, returning the model and its history row after every step.
fn run(case: &Case) -> (ShpbModel, Vec<HistoryRow>) {
    let s = &case.specimen;
    let mesh = specimen_mesh(&s.mesh, s.diameter, s.height).expect("preset mesh");
    let mut m = ShpbModel::new(case, &mesh).expect("valid case");
    let mut rows = Vec::new();
    model::run(&mut m, |m| rows.push(m.record())).expect("stable run");
    (m, rows)
}

/// Impedance ρ c A of a rod, N·s/m, written out.
fn impedance(youngs_modulus: f64, density: f64, diameter: f64) -> f64 {
    (youngs_modulus * density).sqrt() * std::f64::consts::PI * diameter * diameter / 4.0
}

fn column(table: &Table, name: &str) -> Vec<f64> {
    table.values(name).unwrap_or_else(|| panic!("column {name}")).to_vec()
}

fn read_table(path: &Path) -> Table {
    Table::parse(&std::fs::read_to_string(path).expect("readable")).expect("a table")
}

/// Where the incident gauge record crosses `level` (interpolated), first rising in magnitude
/// and last falling, before the reflected pulse arrives at `before` s.
fn half_width(time: &[f64], strain: &[f64], level: f64, before: f64) -> f64 {
    let n = time.iter().position(|&t| t >= before).unwrap_or(time.len());
    let mag: Vec<f64> = strain[..n].iter().map(|s| s.abs()).collect();
    let cross =
        |i: usize| time[i] + (level - mag[i]) / (mag[i + 1] - mag[i]) * (time[i + 1] - time[i]);
    let up = (0..n - 1).find(|&i| mag[i] < level && mag[i + 1] >= level).expect("rising edge");
    let down = (0..n - 1).rev().find(|&i| mag[i] >= level && mag[i + 1] < level).expect("fall");
    cross(down) - cross(up)
}

#[test]
fn incident_gauge_shows_the_striker_pulse_amplitude_and_duration() {
    // Bars only matter here: the incident part of the record is the striker's pulse, whatever
    // the specimen does (its reflection arrives 2 d_I / c0 later). Same steel as the bars:
    // ε = v / (2 c0) for 2 L / c0; an aluminium striker of the bars' diameter: ε = v Z_s /
    // ((Z_s + Z) c0) for 2 L / c_s (the lighter striker rebounds after one pulse).
    let (e, rho, d) = (210e9_f64, 7850.0_f64, 14e-3_f64);
    let c0 = (e / rho).sqrt();
    for (striker_e, striker_rho) in [(None, None), (Some(70e9_f64), Some(2700.0_f64))] {
        let mut case = bar_case("B0", "G2", 1e-6);
        case.striker.youngs_modulus = striker_e;
        case.striker.density = striker_rho;
        let (m, _) = run(&case);
        let bars = m.bars.as_ref().expect("bar-loaded");
        let g = bars.gauge_signals();
        let (es, rs) = (striker_e.unwrap_or(e), striker_rho.unwrap_or(rho));
        let (z_s, z) = (impedance(es, rs, d), impedance(e, rho, d));
        let v = case.striker.velocity;
        let amplitude = v * z_s / ((z_s + z) * c0);
        let duration = 2.0 * case.striker.length / (es / rs).sqrt();
        let reflection = bars.record_origin + 2.0 * case.gauges.incident_distance / c0;
        let peak = g.incident.iter().fold(0.0_f64, |p, s| p.max(s.abs()));
        let width = half_width(&g.time, &g.incident, 0.5 * amplitude, reflection);
        eprintln!(
            "striker E = {es:e} Pa: amplitude {peak:.6e} vs {amplitude:.6e}, half-amplitude width {width:.6e} s vs 2L/c {duration:.6e} s"
        );
        assert!((peak - amplitude).abs() < 1e-3 * amplitude, "amplitude {peak} vs {amplitude}");
        assert!((width - duration).abs() < 1e-3 * duration, "duration {width} vs {duration}");
        // Compressive throughout until the reflection, and quiet before the pulse (the
        // record's lead-in).
        let before: Vec<f64> = g
            .time
            .iter()
            .zip(&g.incident)
            .filter(|(t, _)| **t < reflection)
            .map(|(_, s)| *s)
            .collect();
        assert!(before.iter().all(|s| *s <= 0.0), "a tensile sample before the reflection");
        assert_eq!(g.incident[0], 0.0);
    }
}

/// An elastic specimen of the bars' diameter with Poisson's ratio 0 (a true 1D rod: no
/// lateral coupling), `youngs_modulus` (Pa), `density` (kg/m³) and `height` (m), loaded by a
/// pulse rising over `rise` s, for `end` s; the history after every step.
fn elastic_rod(
    youngs_modulus: f64,
    density: f64,
    height: f64,
    rise: f64,
    end: f64,
) -> Vec<HistoryRow> {
    let mut case = bar_case("B2", "G0", end);
    case.specimen.diameter = case.bars.diameter;
    case.specimen.height = height;
    case.grid.spacing = Some([1.0e-3, 1.0e-3, 1.0e-3]);
    case.material.plasticity = false;
    case.material.poisson_ratio = 0.0;
    case.material.youngs_modulus = youngs_modulus;
    case.material.density = density;
    case.striker.rise_time = rise;
    run(&case).1
}

#[test]
fn matched_impedance_specimen_does_not_reflect_after_the_transit() {
    // The bars' own steel, 8 mm long: ρ_s c_s A_s = ρ c0 A. While the pulse rises the
    // penalty contact (a spring at each face) reflects a little of the rising part; once the
    // incident strain is constant (5 µs) and the specimen has been crossed (1.5 µs) the
    // reflected wave must vanish (measured: below 0.3 % from 10 µs).
    let rows = elastic_rod(210e9, 7850.0, 8e-3, 5e-6, 30e-6);
    let incident = rows.last().and_then(|r| r.bars).expect("bars").strain_incident.abs();
    let late: Vec<f64> = rows
        .iter()
        .filter(|r| r.time_s >= 10e-6)
        .map(|r| r.bars.expect("bars").strain_reflected.abs() / incident)
        .collect();
    let worst = late.iter().copied().fold(0.0, f64::max);
    eprintln!("matched impedance: largest |ε_R| / |ε_I| after 10 µs: {worst:.2e}");
    assert!(late.len() > 100 && worst < 0.02, "reflected {worst} of the incident wave");
}

#[test]
fn stiff_specimen_reflects_by_the_impedance_mismatch() {
    // Tungsten carbide (E = 620 GPa, ρ = 15 600 kg/m³) of the bars' diameter, 30 mm long: until
    // the wave returns from its far face (2 h / c_s = 9.5 µs) it is a half-space of impedance
    // Z_s, and the 1D interface gives ε_R = (Z_s − Z) / (Z_s + Z) ε_I, compressive like ε_I
    // (Z_s > Z). Mean over 3 … 8.5 µs (after the 1 µs rise).
    let (e_s, rho_s, h) = (620e9_f64, 15600.0_f64, 30e-3_f64);
    let rows = elastic_rod(e_s, rho_s, h, 1e-6, 12e-6);
    let (z_s, z) = (impedance(e_s, rho_s, 14e-3), impedance(210e9, 7850.0, 14e-3));
    let expected = (z_s - z) / (z_s + z);
    let ratios: Vec<f64> = rows
        .iter()
        .filter(|r| r.time_s >= 3e-6 && r.time_s <= 8.5e-6)
        .map(|r| {
            let b = r.bars.expect("bars");
            b.strain_reflected / b.strain_incident
        })
        .collect();
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    eprintln!("stiff specimen: ε_R / ε_I = {mean:.4} vs (Z_s − Z)/(Z_s + Z) = {expected:.4}");
    assert!(mean > 0.0, "the reflection of a stiffer specimen is compressive");
    assert!((mean - expected).abs() < 0.05 * expected, "{mean} vs {expected}");
}

/// The frictionless B0/G2 bar-loaded run of the seed's rig and default striker, run once into a
/// folder (run_case: history.csv, signals.csv, stress_strain.csv, summary.json) with its case
/// file beside it.
fn frictionless_run() -> &'static (PathBuf, PathBuf) {
    static RUN: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| friction_run("frictionless", 0.0))
}

/// `bar_case("B0", "G2", 150 µs)` with friction `mu`, run into a scratch folder; returns the
/// folder and the case file written there.
fn friction_run(name: &str, mu: f64) -> (PathBuf, PathBuf) {
    let dir = scratch(name);
    let mut case = bar_case("B0", "G2", 150e-6);
    case.contact.friction = mu;
    let file = dir.join("case.toml");
    std::fs::write(&file, toml::to_string(&case).expect("serializable")).expect("case file");
    let out = dir.join("run");
    let summary = run_case(&case, &out, &|_: Progress| {}).expect("runs");
    assert_eq!(summary.status, RunStatus::Ok, "{:?}", summary.error);
    (out, file)
}

#[test]
fn bars_bring_in_what_the_specimen_stores_and_dissipates() {
    // ∫ F_i v_i dt − ∫ F_t v_t dt (the incident minus the reflected and the transmitted wave
    // energies, from the face waves) against the specimen's elastic energy Σ v0 Ψ(b_e), kinetic
    // energy and plastic work Σ v0 Σ q Δα, and the energy of the penalty springs Σ |f|²/2κ,
    // at every history row past 5 % of the final input (without the springs: 1.9 % early on).
    let (dir, _) = frictionless_run();
    let h = read_table(&dir.join("history.csv"));
    let (w_in, w_out) = (column(&h, "bar_energy_in_J"), column(&h, "bar_energy_out_J"));
    let held: Vec<f64> = (0..h.len())
        .map(|i| {
            ["elastic_energy_J", "kinetic_energy_J", "plastic_dissipation_J", "contact_energy_J"]
                .iter()
                .map(|c| h.values(c).expect("energy column")[i])
                .sum()
        })
        .collect();
    let net: Vec<f64> = w_in.iter().zip(&w_out).map(|(a, b)| a - b).collect();
    let last = *net.last().expect("rows");
    let mut worst = 0.0_f64;
    for (n, s) in net.iter().zip(&held).filter(|(n, _)| **n > 0.05 * last) {
        worst = worst.max((n - s).abs() / n);
    }
    let plastic = *column(&h, "plastic_dissipation_J").last().expect("rows");
    eprintln!("energy: in − out = {last:.4} J, plastic {plastic:.4} J, worst balance {worst:.2e}");
    assert!(worst < 0.02, "energy balance off by {worst}");
    assert!(plastic > 0.5 * last, "the plastic specimen dissipates most of it ({plastic} J)");
}

/// The analysed true stress–strain curve of stress_strain.csv in `dir`.
fn analysed_curve(dir: &Path) -> (Vec<f64>, Vec<f64>) {
    let t = read_table(&dir.join("stress_strain.csv"));
    (column(&t, "strain_true"), column(&t, "stress_true_Pa"))
}

#[test]
fn analysis_of_the_virtual_signals_recovers_the_frictionless_curve() {
    // `analyze DIR/signals.csv --setup CASE.toml` (the case file itself) reproduces the run's
    // own analysis, and its true stress follows the homogeneous uniaxial-stress J2 solution
    // within 3 % from 10 % true strain to 95 % of the largest strain (the pulse then ends).
    let (dir, case_file) = frictionless_run();
    let out = dir.with_file_name("analyze");
    let signals = dir.join("signals.csv");
    let (code, text) = shpb_study(&[
        "analyze",
        signals.to_str().expect("utf8"),
        "--setup",
        case_file.to_str().expect("utf8"),
        "-o",
        out.to_str().expect("utf8"),
    ]);
    assert_eq!(code, 0, "{text}");
    let (strain, stress) = analysed_curve(&out);
    assert_eq!((strain.clone(), stress.clone()), analysed_curve(dir), "analyze = the run's own");
    let law = Case::from_path(case_file).expect("case").material.principal_law().expect("law");
    let reached = strain.iter().copied().fold(0.0, f64::max);
    let end = strain.iter().position(|&e| e >= 0.95 * reached).expect("end");
    let mut worst = 0.0_f64;
    let mut compared = 0;
    for i in (0..end).filter(|&i| strain[i] >= 0.10) {
        let homogeneous =
            uniaxial_curve(&law, &[1.0 - (-strain[i]).exp()], &UniaxialLoading::default())
                .expect("driver")[0];
        worst = worst.max((stress[i] / homogeneous.stress_true - 1.0).abs());
        compared += 1;
    }
    eprintln!(
        "frictionless: {compared} samples from 10 % to {:.3}, worst error {worst:.4}",
        strain[end]
    );
    assert!(reached > 0.3 && compared > 200, "reached {reached}, {compared} samples");
    assert!(worst < 0.03, "analysed curve off by {worst}");
    // The summary's own comparison (from 5 %) agrees in magnitude.
    let summary = RunSummary::read(dir).expect("summary");
    let v = summary.virtual_shpb.expect("bar-loaded summary");
    assert!(v.analysis_failed.is_none(), "{:?}", v.analysis_failed);
    assert!(v.analysis_error_max_rel.expect("compared") < 0.03);
    let rate = v.mean_strain_rate_1_s.expect("rate");
    eprintln!("default striker on B0: mean strain rate {rate:.0} 1/s");
    assert!((rate - 2660.0).abs() < 0.1 * 2660.0, "default rig's strain rate {rate} 1/s");
}

#[test]
fn friction_raises_the_analysed_curve() {
    // Mean analysed true stress between 10 % and 30 % true strain for μ = 0, 0.1, 0.3.
    let runs = [frictionless_run().clone(), friction_run("mu01", 0.1), friction_run("mu03", 0.3)];
    let means: Vec<f64> = runs
        .iter()
        .map(|(dir, _)| {
            let (strain, stress) = analysed_curve(dir);
            let inside: Vec<f64> = strain
                .iter()
                .zip(&stress)
                .take_while(|(e, _)| **e <= 0.30)
                .filter(|(e, _)| **e >= 0.10)
                .map(|(_, s)| *s)
                .collect();
            inside.iter().sum::<f64>() / inside.len() as f64
        })
        .collect();
    let errors: Vec<f64> = runs
        .iter()
        .map(|(dir, _)| {
            let v = RunSummary::read(dir).expect("summary").virtual_shpb.expect("bars");
            v.analysis_error_mean_rel.expect("compared")
        })
        .collect();
    eprintln!("mean analysed stress (Pa) for μ = 0, 0.1, 0.3: {means:?}; mean errors {errors:?}");
    assert!(means[0] < means[1] && means[1] < means[2], "{means:?}");
    assert!(errors[0] < errors[1] && errors[1] < errors[2], "{errors:?}");
}

/// A runner that writes a history, gauge records and a bar-loaded summary whose analysis error is
/// `μ · height / diameter` (no solver), so that the tables and the plot can be checked.
struct FakeBars;

impl CaseRunner for FakeBars {
    fn run(&self, case: &Case, dir: &Path, _: &(dyn Fn(Progress) + Sync)) -> RunSummary {
        let header = shpb_study::shpb::HISTORY_COLUMNS.join(",");
        let row = vec!["0"; shpb_study::shpb::HISTORY_COLUMNS.len()].join(",");
        std::fs::write(dir.join("history.csv"), format!("{header}\n{row}\n")).expect("history");
        let signals = "time_s,incident,transmitted\n0,0,0\n";
        std::fs::write(dir.join("signals.csv"), signals).expect("signals");
        let error = case.contact.friction * case.specimen.height / case.specimen.diameter;
        let summary = RunSummary {
            status: RunStatus::Ok,
            error: None,
            history_rows: 1,
            time_reached_s: 0.0,
            virtual_shpb: Some(VirtualShpbSummary {
                analysis_error_mean_rel: Some(error),
                analysis_error_max_rel: Some(2.0 * error),
                signals_rows: Some(1),
                ..VirtualShpbSummary::default()
            }),
            ..RunSummary::failed(case, "", 0.0)
        };
        atomic_write(&dir.join("summary.json"), &serde_json::to_vec(&summary).expect("json"))
            .expect("summary");
        summary
    }
}

#[test]
fn study_tables_and_plot_carry_the_analysis_error() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/studies/analysis-error.toml");
    let text = std::fs::read_to_string(path).expect("shipped study");
    let dir = scratch("study");
    let spec = StudySpec::from_text(&text, &dir.join("analysis-error.toml")).expect("study");
    let cases = expand(&spec).expect("cases");
    let frictions: Vec<f64> = cases.iter().map(|c| c.case.contact.friction).collect();
    assert!(frictions.contains(&0.0) && frictions.contains(&0.35));
    let heights: Vec<f64> = cases.iter().map(|c| c.case.specimen.height / 4e-3).collect();
    for slenderness in [0.5, 1.0, 1.5] {
        assert!(heights.iter().any(|h| (h - slenderness).abs() < 1e-12), "h/d = {slenderness}");
    }
    assert!(cases.iter().all(|c| c.case.loading.kind == LoadingKind::Bars));
    let out = dir.join("results");
    let opts = RunOptions { jobs: Some(2), force: false, progress: false };
    run_study(&spec, &cases, &out, &FakeBars, &opts).expect("study runs");
    let file = std::fs::File::open(out.join("summary.parquet")).expect("summary.parquet");
    let table = ParquetReader::new(file).finish().expect("parquet");
    let number = |name: &str| -> Vec<f64> {
        let c = table.column(name).unwrap_or_else(|_| panic!("column {name}"));
        c.f64().expect("f64").iter().map(|v| v.expect("value")).collect()
    };
    let (mu, h) = (number("contact.friction"), number("specimen.height"));
    let error = number("analysis_error_mean_rel");
    assert_eq!(error.len(), 24);
    for i in 0..error.len() {
        assert!((error[i] - mu[i] * h[i] / 4e-3).abs() < 1e-12, "row {i}");
    }
    let png = std::fs::read(out.join("analysis_error.png")).expect("analysis_error.png");
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn case_ids_of_velocity_cases_ignore_the_rig_and_bar_cases_depend_on_it() {
    let velocity = Case::default();
    let mut other_rig = velocity.clone();
    other_rig.bars.length = 2.0;
    other_rig.striker.velocity = 5.0;
    assert_eq!(case_id(&velocity), case_id(&other_rig));
    let bars = Case {
        loading: shpb_study::shpb::case::LoadingSpec {
            kind: LoadingKind::Bars,
            ..velocity.loading.clone()
        },
        ..velocity.clone()
    };
    let mut longer = bars.clone();
    longer.bars.length = 2.0;
    assert_ne!(case_id(&velocity), case_id(&bars));
    assert_ne!(case_id(&bars), case_id(&longer));
    // A measured pulse enters by its content, not its path.
    let dir = scratch("ids");
    let pulse = "time_s,strain\n0,0\n1e-6,-1e-3\n2e-6,0\n";
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    std::fs::write(&a, pulse).expect("a");
    std::fs::write(&b, pulse).expect("b");
    let with = |p: &Path| {
        let mut c = bars.clone();
        c.loading.incident_pulse = Some(p.to_string_lossy().into_owned());
        case_id(&c)
    };
    assert_eq!(with(&a), with(&b));
    std::fs::write(&b, pulse.replace("-1e-3", "-2e-3")).expect("b");
    assert_ne!(with(&a), with(&b));
}

#[test]
fn a_measured_incident_pulse_drives_the_bars() {
    // The striker's own pulse written as a measured record (tension positive, on its own time
    // base) gives the same face waves as the striker.
    let dir = scratch("measured");
    let case = bar_case("B0", "G2", 20e-6);
    let (striker, striker_rows) = run(&case);
    let g = striker.bars.as_ref().expect("bars").gauge_signals();
    let mut text = String::from("time_s,strain\n");
    for (t, s) in g.time.iter().zip(&g.incident).take_while(|(t, _)| **t < 160e-6) {
        text += &format!("{:e},{:e}\n", t + 1e-3, s);
    }
    std::fs::write(dir.join("pulse.csv"), text).expect("pulse");
    let mut measured = case.clone();
    measured.loading.incident_pulse = Some("pulse.csv".into());
    measured.resolve_paths(&dir);
    let summary = run_case(&measured, &dir.join("run"), &|_: Progress| {}).expect("runs");
    assert_eq!(summary.status, RunStatus::Ok, "{:?}", summary.error);
    let h = read_table(&dir.join("run").join("history.csv"));
    // The record starts 10 µs before the first sample (a quiet lead-in of the pulse file):
    // the measured run's face time lags the striker's by that lead-in.
    let (t, e_r) = (column(&h, "time_s"), column(&h, "strain_reflected"));
    let lag = shpb_study::shpb::RECORD_LEAD_IN;
    let at = |rows: &[HistoryRow], time: f64| {
        let r =
            rows.iter().min_by(|a, b| (a.time_s - time).abs().total_cmp(&(b.time_s - time).abs()));
        r.and_then(|r| r.bars).expect("bars").strain_reflected
    };
    let i = t.iter().position(|&x| x >= 19e-6).expect("row at 19 µs");
    let expected = at(&striker_rows, t[i] - lag);
    assert!((e_r[i] - expected).abs() < 0.02 * expected.abs(), "{} vs {expected}", e_r[i]);
    let signals = read_table(&dir.join("run").join("signals.csv"));
    let start = column(&signals, "time_s")[0];
    assert!((start - (1e-3 - lag)).abs() < 1e-15, "the pulse file's time base: starts at {start}");
}

/// Write `text` as a case file in a scratch folder; run it; it must exit with 2. Returns the
/// message.
fn refused(name: &str, text: &str, files: &[(&str, &str)]) -> String {
    let dir = scratch(name);
    for (file, content) in files {
        std::fs::write(dir.join(file), content).expect("file");
    }
    let case = dir.join("case.toml");
    std::fs::write(&case, text).expect("case");
    let out = dir.join("out");
    let (code, message) =
        shpb_study(&["run", case.to_str().expect("utf8"), "-o", out.to_str().expect("utf8")]);
    assert_eq!(code, 2, "{name}: {message}");
    message
}

const BARS: &str =
    "[specimen]\nmesh = \"B0\"\n[grid]\npreset = \"G2\"\n[loading]\nkind = \"bars\"\n";

#[test]
fn bad_rig_values_exit_2_naming_key_value_range_and_line() {
    let cases: [(&str, String, &[&str]); 11] = [
        (
            "kind",
            "[loading]\nkind = \"springs\"\n".into(),
            &["springs", "velocity", "bars", "line 2"],
        ),
        (
            "vel",
            format!("{BARS}[striker]\nvelocity = -3.0\n"),
            &["striker.velocity", "-3", "<= 100", "line 8"],
        ),
        (
            "vel-high",
            format!("{BARS}[striker]\nvelocity = 500.0\n"),
            &["striker.velocity", "500", "line 8"],
        ),
        (
            "length",
            format!("{BARS}[striker]\nlength = 0.9\n"),
            &["striker.length", "round trip", "line 8"],
        ),
        (
            "rise",
            format!("{BARS}[striker]\nrise_time = 5e-3\n"),
            &["striker.rise_time", "pulse duration", "line 8"],
        ),
        (
            "density",
            format!("{BARS}[striker]\ndensity = 0.0\n"),
            &["striker.density", ">= 100", "line 8"],
        ),
        (
            "bar",
            format!("{BARS}[bars]\nincident_length = 0.5\n"),
            &["gauges.incident_distance", "bars.incident_length = 0.5", "line 8"],
        ),
        (
            "sample",
            format!("{BARS}[gauges]\nsample_interval = 0.0\n"),
            &["gauges.sample_interval", "1e-9", "line 8"],
        ),
        (
            "end",
            format!("{BARS}end_time = 400e-6\n"),
            &["loading.end_time", "4e-4", "2.9", "impact end", "line 7"],
        ),
        (
            "wide",
            format!("{BARS}[specimen]\ndiameter = 20e-3\n")
                .replace("[specimen]\nmesh = \"B0\"\n", ""),
            &["specimen.diameter", "bars.diameter"],
        ),
        (
            "pulse-kind",
            "[specimen]\nmesh = \"B0\"\n[loading]\nincident_pulse = \"p.csv\"\n".into(),
            &["loading.incident_pulse", "kind = \"bars\""],
        ),
    ];
    for (name, text, expected) in &cases {
        let message = refused(name, text, &[("p.csv", "time_s,strain\n0,0\n1e-6,-1e-3\n")]);
        for e in *expected {
            assert!(message.contains(e), "{name}: `{e}` not in {message}");
        }
    }
}

#[test]
fn bad_incident_pulse_files_exit_2_naming_file_and_line() {
    let long: String = (0..4000).map(|k| format!("{:e},-1e-3\n", k as f64 * 1e-7)).collect();
    let cases: [(&str, String, &[&str]); 6] = [
        ("missing", String::new(), &["missing.csv", "cannot read"]),
        ("cell", "time_s,strain\n0,0\n1e-7,abc\n".into(), &["pulse.csv", "line 3", "abc"]),
        (
            "time",
            "time_s,strain\n0,0\n1e-7,-1e-3\n1e-7,0\n".into(),
            &["line 4", "does not increase"],
        ),
        ("micro", "time_s,strain\n0,0\n1e-7,-1700\n2e-7,0\n".into(), &["line 3", "microstrain"]),
        ("tensile", "time_s,strain\n0,0\n1e-7,1e-3\n2e-7,0\n".into(), &["not compressive"]),
        ("long", format!("time_s,strain\n{long}"), &["lasts", "round trip"]),
    ];
    for (name, pulse, expected) in &cases {
        let file = if *name == "missing" { "missing.csv" } else { "pulse.csv" };
        let text = format!("{BARS}incident_pulse = \"{file}\"\n");
        let files: &[(&str, &str)] = if *name == "missing" { &[] } else { &[("pulse.csv", pulse)] };
        let message = refused(name, &text, files);
        for e in *expected {
            assert!(message.contains(e), "{name}: `{e}` not in {message}");
        }
    }
}

#[test]
fn analyze_refuses_a_bad_case_file_as_setup_with_2() {
    let dir = scratch("analyze_bad");
    let case = dir.join("case.toml");
    std::fs::write(&case, format!("{BARS}[striker]\nvelocity = -1.0\n")).expect("case");
    let signals = dir.join("signals.csv");
    std::fs::write(&signals, "time_s,incident,transmitted\n0,0,0\n1e-7,0,0\n").expect("signals");
    let (code, message) = shpb_study(&[
        "analyze",
        signals.to_str().expect("utf8"),
        "--setup",
        case.to_str().expect("utf8"),
        "-o",
        dir.join("out").to_str().expect("utf8"),
    ]);
    assert_eq!(code, 2, "{message}");
    assert!(message.contains("striker.velocity") && message.contains("line 8"), "{message}");
}

#[test]
fn bench_times_the_bar_loaded_step() {
    let args = ["bench", "--mesh", "B0", "--grid", "G2", "--steps", "3", "--warmup-time", "2e-7"];
    let (code, out) = shpb_study(&[&args[..], &["--bars"]].concat());
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("loaded by bars") && out.contains("throughput: "), "{out}");
}

#[test]
fn the_runs_face_waves_give_the_curve_of_its_gauge_records() {
    // history.csv holds the three waves at the faces (strain_incident, strain_reflected,
    // strain_transmitted), signals.csv the same waves at the gauges; `analyze history.csv`
    // recognises the first without options and must give the curve the run's own analysis
    // of its gauge records gives, at every strain from 2 % to 95 % of the largest.
    let (dir, case_file) = frictionless_run();
    let out = dir.with_file_name("analyze-waves");
    let history = dir.join("history.csv");
    let (code, text) = shpb_study(&[
        "analyze",
        history.to_str().expect("utf8"),
        "--setup",
        case_file.to_str().expect("utf8"),
        "-o",
        out.to_str().expect("utf8"),
    ]);
    assert_eq!(code, 0, "{text}");
    let curve = |dir: &Path| {
        let t = read_table(&dir.join("stress_strain.csv"));
        (column(&t, "strain_eng"), column(&t, "stress_eng_Pa"))
    };
    let (gauge_strain, gauge_stress) = curve(dir);
    let (wave_strain, wave_stress) = curve(&out);
    let reached = gauge_strain.iter().copied().fold(0.0, f64::max);
    let wave_reached = wave_strain.iter().copied().fold(0.0, f64::max);
    let end = wave_strain.iter().position(|&e| e >= 0.95 * reached).expect("end");
    let (mut worst, mut compared) = (0.0_f64, 0);
    for (e, s) in
        gauge_strain.iter().zip(&gauge_stress).filter(|(e, _)| **e >= 0.02 && **e <= 0.95 * reached)
    {
        let k = wave_strain[..end].partition_point(|w| w < e).clamp(1, end - 1);
        let f = (e - wave_strain[k - 1]) / (wave_strain[k] - wave_strain[k - 1]);
        let at = wave_stress[k - 1] + f * (wave_stress[k] - wave_stress[k - 1]);
        worst = worst.max((at / s - 1.0).abs());
        compared += 1;
    }
    eprintln!(
        "face waves vs gauges: {compared} points, worst stress difference {worst:.2e}, final strain {wave_reached:.5} vs {reached:.5}"
    );
    // Measured: 1.0e-5 in stress, the final strains equal to 5 digits (0.1 % is the mark).
    assert!(compared > 500, "{compared} points compared");
    assert!(worst < 1e-4, "the face waves' curve differs by {worst}");
    assert!(
        (wave_reached / reached - 1.0).abs() < 1e-4,
        "final strain {wave_reached} vs {reached}"
    );
}

#[test]
fn the_virtual_rig_runs_with_a_measured_wave_speed() {
    // Bars given by E and the measured c0 (no density), the striker of the bars' material: its
    // pulse at the incident gauge is ε = v / (2 c0) for 2 L / c0 (equal impedances E A / c0).
    // With a density that disagrees (E / (ρ c0²) = 1.04) the run warns and keeps c0.
    let (e, c0) = (200e9_f64, 4953.0_f64);
    let mut case = bar_case("B0", "G2", 1e-6);
    case.bars.youngs_modulus = e;
    case.bars.wave_speed = Some(c0);
    case.bars.density = None;
    let (m, _) = run(&case);
    assert!(m.warnings.iter().all(|w| !w.contains("wave_speed")), "{:?}", m.warnings);
    let bars = m.bars.as_ref().expect("bar-loaded");
    let g = bars.gauge_signals();
    let amplitude = case.striker.velocity / (2.0 * c0);
    let duration = 2.0 * case.striker.length / c0;
    let reflection = bars.record_origin + 2.0 * case.gauges.incident_distance / c0;
    let peak = g.incident.iter().fold(0.0_f64, |p, s| p.max(s.abs()));
    let width = half_width(&g.time, &g.incident, 0.5 * amplitude, reflection);
    eprintln!("measured c0: amplitude {peak:.6e} vs {amplitude:.6e}, width {width:.6e} s vs {duration:.6e} s");
    let (da, dw) = ((peak / amplitude - 1.0).abs(), (width / duration - 1.0).abs());
    eprintln!("measured c0: relative errors amplitude {da:.1e}, duration {dw:.1e}");
    // Measured: 4e-16 and 2e-16 (the pulse is the 1D impact's, exactly).
    assert!(da < 1e-12 && dw < 1e-12, "amplitude {peak} vs {amplitude}, {width} s vs {duration} s");
    case.bars.density = Some(7850.0);
    let (m, _) = run(&case);
    assert!(
        m.warnings.iter().any(|w| w.contains("bars.wave_speed = 4953 m/s")),
        "{:?}",
        m.warnings
    );
    assert_eq!(m.bars.as_ref().expect("bars").setup.wave_speed(), c0);
}
