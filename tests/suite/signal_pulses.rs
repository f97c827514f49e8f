//! Pulse analysis recovers a known specimen response from synthetic bar signals (1D wave forward
//! model with noise), and bad signals give clear errors.

use shpb_study::signal::synthetic::{gauge_signals, Loading};
use shpb_study::signal::{analyze, GaugeSignals, Setup, SignalError, Table, TableError};

/// Known specimen law: a smooth elastic–plastic curve σ = σ_s tanh(E ε / σ_s) + h ε.
fn law(strain: f64) -> f64 {
    800e6 * (184e9 * strain / 800e6).tanh() + 1.5e9 * strain
}

const LOADING: Loading = Loading { strain_rate: 2661.9, rise_time: 10e-6, duration: 120e-6 };
const DT: f64 = 0.2e-6;
const NOISE: f64 = 5e-6;

fn signals(noise: f64) -> GaugeSignals {
    gauge_signals(&Setup::default(), &LOADING, &law, (DT, 2500, 40e-6), (noise, 7))
}

#[test]
fn recovers_known_stress_strain_curve_from_noisy_signals() {
    let analysis = analyze(&signals(NOISE), &Setup::default()).unwrap();
    let r = &analysis.response;
    let peak = law(LOADING.strain(LOADING.duration));
    // Plateau: the strain range reached between the two ramps.
    let (lo, hi) = (LOADING.strain(LOADING.rise_time), LOADING.strain(LOADING.duration - 15e-6));
    let mut checked = 0;
    let mut worst = 0.0_f64;
    let mut square_sum = 0.0;
    let mut rate_sum = 0.0;
    for i in 0..r.time.len() {
        if r.strain_eng[i] > lo && r.strain_eng[i] < hi {
            let error = (r.stress_eng[i] - law(r.strain_eng[i])).abs() / peak;
            worst = worst.max(error);
            square_sum += error * error;
            rate_sum += r.strain_rate[i];
            checked += 1;
        }
    }
    assert!(checked > 300, "only {checked} plateau samples");
    let rate = rate_sum / checked as f64;
    let clean = analyze(&signals(0.0), &Setup::default()).unwrap().response;
    let bias = (0..clean.time.len())
        .filter(|&i| clean.strain_eng[i] > lo && clean.strain_eng[i] < hi)
        .fold(0.0_f64, |m, i| m.max((clean.stress_eng[i] - law(clean.strain_eng[i])).abs() / peak));
    let rms = (square_sum / checked as f64).sqrt();
    println!("noise-free worst {:.4} %; noisy worst {:.3} %, rms {:.3} % of peak; plateau rate {rate:.1} 1/s", bias * 100.0, worst * 100.0, rms * 100.0);
    // Without noise the recovery is exact up to smoothing/interpolation: 0.01 % of the peak.
    assert!(bias < 1e-4, "noise-free stress error {bias} of peak");
    // Noise of 5e-6 strain is ~1.1 % of the transmitted pulse; the filter leaves about half.
    assert!(worst < 0.02 && rms < 0.007, "stress error {worst} (rms {rms}) of peak");
    assert!((rate / LOADING.strain_rate - 1.0).abs() < 2e-3, "plateau rate {rate}");
    let final_strain = *r.strain_eng.last().unwrap();
    let exact = LOADING.strain(LOADING.duration);
    assert!((final_strain / exact - 1.0).abs() < 5e-3, "final strain {final_strain} vs {exact}");
    // Forces balance on the plateau (the synthetic specimen is in equilibrium by construction).
    let worst_ratio = r
        .equilibrium_ratio
        .iter()
        .zip(&r.strain_eng)
        .filter(|(_, e)| **e > lo && **e < hi)
        .fold(0.0_f64, |m, (q, _)| m.max(q.abs()));
    assert!(worst_ratio < 0.03, "equilibrium ratio up to {worst_ratio}");
}

#[test]
fn true_measures_follow_constant_volume() {
    let r = analyze(&signals(0.0), &Setup::default()).unwrap().response;
    let i = r.time.len() / 2;
    let e = r.strain_eng[i];
    assert!((r.strain_true[i] - (-(1.0 - e).ln())).abs() < 1e-15);
    assert!((r.stress_true[i] - r.stress_eng[i] * (1.0 - e)).abs() < 1e-6);
    assert!(r.strain_true[i] > e && r.stress_true[i] < r.stress_eng[i]);
}

#[test]
fn voltage_input_through_the_bridge_gives_the_same_curve() {
    let strains = signals(NOISE);
    let setup_v: Setup =
        Setup::from_toml("[gauges]\ngauge_factor = 2.1\nexcitation = 10.0\nbridge = \"half\"\n")
            .unwrap();
    let volts_per_strain = 2.1 * 10.0 / 2.0;
    let volts = GaugeSignals {
        time: strains.time.clone(),
        incident: strains.incident.iter().map(|e| e * volts_per_strain).collect(),
        transmitted: strains.transmitted.iter().map(|e| e * volts_per_strain).collect(),
    };
    let a = analyze(&strains, &Setup::default()).unwrap().response;
    let b = analyze(&volts, &setup_v).unwrap().response;
    let last = a.stress_eng.len() - 1;
    assert_eq!(a.stress_eng.len(), b.stress_eng.len());
    assert!((a.stress_eng[last / 2] / b.stress_eng[last / 2] - 1.0).abs() < 1e-9);
    assert!((a.strain_eng[last] / b.strain_eng[last] - 1.0).abs() < 1e-9);
}

fn no_pulse(raw: &GaugeSignals) -> bool {
    matches!(analyze(raw, &Setup::default()), Err(SignalError::NoPulse { .. }))
}

#[test]
fn signals_without_a_detectable_pulse_are_rejected() {
    let quiet = signals(0.0);
    let zero = GaugeSignals { incident: vec![0.0; 2500], transmitted: vec![0.0; 2500], ..quiet };
    assert!(no_pulse(&zero));
    let noise_only = gauge_signals(
        &Setup::default(),
        &Loading { strain_rate: 0.0, ..LOADING },
        &|_| 0.0,
        (DT, 2500, 40e-6),
        (NOISE, 3),
    );
    assert!(no_pulse(&noise_only));
    let mut tensile = signals(0.0);
    tensile.incident.iter_mut().for_each(|e| *e = -*e);
    assert!(no_pulse(&tensile));
}

#[test]
fn overlapping_pulses_short_records_and_uneven_time_are_rejected() {
    let raw = signals(0.0);
    let near = Setup::from_toml("[gauges]\nincident_distance = 0.2\n").unwrap();
    assert!(matches!(analyze(&raw, &near), Err(SignalError::Overlap { .. })));
    let cut = GaugeSignals {
        time: raw.time[..1800].to_vec(),
        incident: raw.incident[..1800].to_vec(),
        transmitted: raw.transmitted[..1800].to_vec(),
    };
    assert!(matches!(analyze(&cut, &Setup::default()), Err(SignalError::RecordTooShort { .. })));
    let mut ragged = raw.clone();
    ragged.transmitted.pop();
    assert_eq!(analyze(&ragged, &Setup::default()), Err(SignalError::ColumnLengths));
    let mut broken = raw.clone();
    broken.transmitted[7] = f64::NAN;
    assert_eq!(analyze(&broken, &Setup::default()), Err(SignalError::NotFinite { row: 8 }));
    let mut uneven = raw;
    uneven.time[100] += 0.5 * DT;
    let err = analyze(&uneven, &Setup::default()).unwrap_err();
    assert_eq!(err, SignalError::UnevenTime { row: 100 });
}

#[test]
fn bad_setups_and_tables_give_clear_errors() {
    assert_eq!(
        Setup::from_toml("[bars]\ndensity = -1.0\n"),
        Err(SignalError::SetupValue {
            key: "bars.density".into(),
            value: "-1".into(),
            allowed: shpb_study::limits::BAR_DENSITY.allowed(),
        })
    );
    assert!(matches!(Setup::from_toml("[bars]\ncolour = 1\n"), Err(SignalError::Setup(_))));
    assert!(matches!(
        Setup::from_toml("[filter]\nwindow = 30\n"),
        Err(SignalError::FilterWindow { .. })
    ));
    let Err(SignalError::SetupRule { keys, .. }) =
        Setup::from_toml("[gauges]\ngauge_factor = 2.0\n")
    else {
        panic!("a gauge factor without an excitation is refused by the voltage rule");
    };
    assert_eq!(keys, ["gauges.gauge_factor", "gauges.excitation"]);
    let Err(SignalError::SetupRule { keys, .. }) =
        Setup::from_toml("[bars]\nlength = 0.5\n[gauges]\nincident_distance = 0.6\n")
    else {
        panic!("a gauge beyond its bar's end is refused");
    };
    assert_eq!(keys, ["gauges.incident_distance", "bars.incident_length"]);
    let missing = Table::parse("time_s,incident\n0,0\n").unwrap();
    let err = GaugeSignals::from_table(&missing).unwrap_err();
    assert!(err.to_string().contains("missing column `transmitted`"), "{err}");
    let text = "# comment\ntime_s,incident,transmitted\n0,0,0\n1e-7,abc,0\n";
    assert_eq!(
        Table::parse(text).unwrap_err(),
        TableError::NotNumeric { line: 4, column: "incident".into(), cell: "abc".into() }
    );
    assert!(matches!(Table::parse("a,b\n1,2,3\n"), Err(TableError::Ragged { line: 2, .. })));
}
