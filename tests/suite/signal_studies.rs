//! The shipped example data (`cargo run --release --example make_studies`) carries the Table 1
//! law: analysing studies/signals.csv recovers the driver's engineering curve, and the
//! analysed curve can be calibrated as it is.

use shpb_study::calibrate::{calibrate, Curve, CurveKind, FitOptions, FitStart};
use shpb_study::material::{uniaxial_curve, MaterialParams, UniaxialLoading};
use shpb_study::signal::{analyze, GaugeSignals, Setup, Table};

fn read(name: &str) -> Table {
    let path = format!("{}/studies/{name}", env!("CARGO_MANIFEST_DIR"));
    Table::parse(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn signals_csv_gives_the_table1_curve() {
    let raw = GaugeSignals::from_table(&read("signals.csv")).unwrap();
    let r = analyze(&raw, &Setup::default()).unwrap().response;
    let law = MaterialParams::default().principal_law().unwrap();
    // Plateau of the 150 µs pulse (after the 10 µs ramp, before the last one).
    let rows: Vec<usize> =
        (0..r.time.len()).filter(|&i| r.strain_eng[i] > 0.03 && r.strain_eng[i] < 0.33).collect();
    let strains: Vec<f64> = rows.iter().map(|&i| r.strain_eng[i]).collect();
    let model = uniaxial_curve(&law, &strains, &UniaxialLoading::default()).unwrap();
    let worst = rows
        .iter()
        .zip(&model)
        .map(|(&i, m)| (r.stress_eng[i] / m.stress_eng - 1.0).abs())
        .fold(0.0_f64, f64::max);
    // Noise of 5e-6 strain is ≈ 1 % of the transmitted pulse; the filter halves it.
    assert!(rows.len() > 500 && worst < 0.02, "{} rows, worst {worst}", rows.len());
}

#[test]
fn analysed_curve_calibrates_as_it_is() {
    let raw = GaugeSignals::from_table(&read("signals.csv")).unwrap();
    let r = analyze(&raw, &Setup::default()).unwrap().response;
    let mut text = String::from("time_s,strain_true,stress_true_Pa\n");
    for i in 0..r.time.len() {
        text += &format!("{},{},{}\n", r.time[i], r.strain_true[i], r.stress_true[i]);
    }
    let table = Table::parse(&text).unwrap();
    let curve = Curve::from_table(&table, CurveKind::True, 0.0).unwrap();
    let fit = calibrate(std::slice::from_ref(&curve), &FitOptions::default()).unwrap();
    let truth = MaterialParams::default();
    // The analysed curve includes the smoothed elastic rise; y_inf and h are well determined.
    assert!((fit.material.saturation_stress / truth.saturation_stress - 1.0).abs() < 0.01);
    assert!((fit.material.linear_hardening / truth.linear_hardening - 1.0).abs() < 0.02);
    println!("from signals: {:?}, rms {:.3e}", fit.values, fit.rms);
}

#[test]
fn analyze_output_is_one_test_at_its_measured_rate() {
    // The stress_strain.csv `analyze` writes, as it is: its strain_rate_1_s column is the
    // measured (engineering) rate along the record, not a curve label. signals.csv was made at
    // a constant engineering rate of 2661.9 1/s between 10 µs ramps (docs/signals.md).
    let raw = GaugeSignals::from_table(&read("signals.csv")).unwrap();
    let r = analyze(&raw, &Setup::default()).unwrap().response;
    let columns = r.columns();
    let mut text = shpb_study::signal::STRESS_STRAIN_COLUMNS.join(",") + "\n";
    for i in 0..r.time.len() {
        let row: Vec<String> = columns.iter().map(|c| c[i].to_string()).collect();
        text += &(row.join(",") + "\n");
    }
    let table = Table::parse(&text).unwrap();
    let curves = Curve::curves_from_table(&table, CurveKind::True, FitStart::Strain(0.05)).unwrap();
    assert_eq!(curves.len(), 1);
    let rate = curves[0].strain_rate.expect("the measured rate");
    assert!((rate / 2661.9 - 1.0).abs() < 0.03, "mean measured rate {rate} 1/s");
    assert_eq!(curves[0].rate_measure, shpb_study::material::RateMeasure::Engineering);
}
