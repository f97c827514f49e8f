//! Pulse windows given in the setup or found by cross-correlation, the 2-/3-wave stresses and
//! the equilibrium number, against synthetic records whose delays and forces are known.

use shpb_study::signal::synthetic::{gauge_signals, Loading};
use shpb_study::signal::{analyze, GaugeSignals, Setup, SignalError};

/// Known specimen law: σ = σ_s tanh(E ε / σ_s) + h ε.
fn law(strain: f64) -> f64 {
    800e6 * (184e9 * strain / 800e6).tanh() + 1.5e9 * strain
}

const LOADING: Loading = Loading { strain_rate: 2661.9, rise_time: 10e-6, duration: 120e-6 };
const DT: f64 = 0.2e-6;

fn signals(setup: &Setup) -> GaugeSignals {
    gauge_signals(setup, &LOADING, &law, (DT, 2500, 40e-6), (0.0, 7))
}

/// Worst stress error on the plateau, as a fraction of the peak stress.
fn plateau_error(setup: &Setup, raw: &GaugeSignals) -> f64 {
    let r = analyze(raw, setup).unwrap().response;
    let (lo, hi) = (LOADING.strain(LOADING.rise_time), LOADING.strain(LOADING.duration - 15e-6));
    let peak = law(LOADING.strain(LOADING.duration));
    (0..r.time.len())
        .filter(|&i| r.strain_eng[i] > lo && r.strain_eng[i] < hi)
        .map(|i| (r.stress_eng[i] - law(r.strain_eng[i])).abs() / peak)
        .fold(0.0_f64, f64::max)
}

#[test]
fn cross_correlation_finds_the_reflected_pulse_when_the_distance_is_off() {
    // Records made with d_I = 0.75 m, analysed with a setup that says 0.74 m: the delay
    // 2 d_I / c0 is then 3.9 µs (19 samples) short.
    let raw = signals(&Setup::default());
    let wrong = "[gauges]\nincident_distance = 0.74\n";
    let by_speed = Setup::from_toml(wrong).unwrap();
    let by_xcorr =
        Setup::from_toml(&format!("{wrong}[pulse]\nalign = \"cross_correlation\"\n")).unwrap();
    let c0 = Setup::default().wave_speed();
    let truth = 2.0 * 0.75 / c0;
    let delays = analyze(&raw, &by_xcorr).unwrap().delays;
    let found = delays.reflected;
    assert!((delays.transmitted - 1.5 / c0).abs() < 0.05 * DT, "{}", delays.transmitted);
    println!(
        "true delay {truth:e} s, correlated {found:e} s ({:.2} samples off)",
        (found - truth) / DT
    );
    // The equilibrium fit is exact for these records: a twentieth of a sample.
    assert!((found - truth).abs() < 0.05 * DT, "{found} vs {truth}");
    let (off, fixed) = (plateau_error(&by_speed, &raw), plateau_error(&by_xcorr, &raw));
    println!(
        "plateau stress error: wave-speed delay {:.2} %, correlated {:.3} %",
        off * 100.0,
        fixed * 100.0
    );
    // The right distance gives 1e-4 of the peak (signal_pulses), as the correlated delays do.
    assert!(fixed < 1e-4 && off > 5e-3, "{off} {fixed}");
}

#[test]
fn windows_given_in_the_setup_replace_detection_and_delays() {
    let setup = Setup::default();
    let raw = signals(&setup);
    let detected = analyze(&raw, &setup).unwrap();
    let w = detected.windows;
    // The same windows given explicitly give the same curve.
    let given = Setup::from_toml(&format!(
        "[pulse]\nincident_start = {:e}\nincident_end = {:e}\nreflected_start = {:e}\n\
         transmitted_start = {:e}\n",
        w.incident[0], w.incident[1], w.reflected[0], w.transmitted[0]
    ))
    .unwrap();
    let again = analyze(&raw, &given).unwrap();
    assert_eq!(again.window, detected.window);
    let worst = again
        .response
        .stress_eng
        .iter()
        .zip(&detected.response.stress_eng)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst < 1e-6 * 1e9, "{worst}");
    // A window starting 10 µs late cuts the strain integral's origin and still pairs the pulses.
    let late =
        Setup::from_toml(&format!("[pulse]\nincident_start = {:e}\n", w.incident[0] + 10e-6))
            .unwrap();
    let cut = analyze(&raw, &late).unwrap();
    assert_eq!(cut.window.start, detected.window.start + 50);
    assert_eq!(cut.window.end, detected.window.end);
    assert!((cut.windows.reflected[0] - w.reflected[0] - 10e-6).abs() < 1e-12);
}

#[test]
fn bad_windows_are_refused_with_the_key_and_the_range() {
    let raw = signals(&Setup::default());
    let outside = Setup::from_toml("[pulse]\nincident_start = 1.0\n").unwrap();
    let err = analyze(&raw, &outside).unwrap_err();
    assert!(matches!(err, SignalError::WindowOutside { key: "incident_start", .. }), "{err}");
    assert!(err.to_string().contains("outside the record (0e0 s to 4.998e-4 s)"), "{err}");
    let reversed = Setup::from_toml("[pulse]\nincident_start = 2e-5\nincident_end = 1e-5\n");
    assert!(reversed.unwrap_err().to_string().contains("must be after pulse.incident_start"));
    let both = Setup::from_toml("[pulse]\nreflected_start = 3e-4\nalign = \"cross_correlation\"\n");
    assert!(both.unwrap_err().to_string().contains("give one"));
    let early = Setup::from_toml("[pulse]\nreflected_start = 1e-4\n").unwrap();
    assert!(matches!(analyze(&raw, &early), Err(SignalError::Overlap { .. })));
    let transmitted = Setup::from_toml("[pulse]\ntransmitted_start = 1e-6\n").unwrap();
    let err = analyze(&raw, &transmitted).unwrap_err();
    assert!(err.to_string().contains("before the incident window"), "{err}");
    assert!(Setup::from_toml("[pulse]\nalign = \"guess\"\n").is_err());
    assert!(Setup::from_toml("[pulse]\nincident_start = nan\n").is_err());
}

#[test]
fn two_and_three_wave_stresses_and_the_equilibrium_number() {
    let setup = Setup::default();
    let balanced = analyze(&signals(&setup), &setup).unwrap();
    let r = &balanced.response;
    let plateau = r.plateau();
    assert!(plateau.len() > 400, "{}", plateau.len());
    let peak = law(LOADING.strain(LOADING.duration));
    let worst =
        |a: &[f64], b: &[f64]| plateau.iter().fold(0.0_f64, |m, &i| m.max((a[i] - b[i]).abs()));
    println!(
        "plateau: |σ2 − σ1| {:.2e}, |σ3 − σ1| {:.2e} of the peak, |rate3 − rate1| {:.2e} 1/s",
        worst(&r.stress_2wave, &r.stress_eng) / peak,
        worst(&r.stress_3wave, &r.stress_eng) / peak,
        worst(&r.strain_rate_3wave, &r.strain_rate)
    );
    for &i in &plateau {
        // In equilibrium (by construction) the three stresses and the two rates agree, up to
        // the smoothing of the ramps' curvature in ε_I + ε_R (observed 1.8e-4 of the peak).
        assert!((r.stress_2wave[i] - r.stress_eng[i]).abs() < 5e-4 * peak);
        assert!((r.stress_3wave[i] - r.stress_eng[i]).abs() < 5e-4 * peak);
        assert!((r.strain_rate_3wave[i] / r.strain_rate[i] - 1.0).abs() < 1e-3);
    }
    let balanced_rms = r.equilibrium_rms();
    assert!(balanced_rms < 1e-3, "{balanced_rms}");
    // A transmitted gauge reading 10 % low: F_back = 0.9 F_front, so the ratio is
    // 2 (1 − 0.9) / 1.9 = 0.10526 on the whole plateau, σ_2wave = σ_1wave / 0.9 and σ_3wave =
    // σ_1wave (1 + 1/0.9) / 2.
    let mut low = signals(&setup);
    low.transmitted.iter_mut().for_each(|e| *e *= 0.9);
    let r = analyze(&low, &setup).unwrap().response;
    let expected = 2.0 * 0.1 / 1.9;
    assert!((r.equilibrium_rms() - expected).abs() < 1e-3, "{}", r.equilibrium_rms());
    for &i in &r.plateau() {
        assert!((r.stress_2wave[i] * 0.9 / r.stress_eng[i] - 1.0).abs() < 1e-3);
        assert!((r.stress_3wave[i] / r.stress_eng[i] - (1.0 + 1.0 / 0.9) / 2.0).abs() < 1e-3);
    }
    // The plateau's mean strain rate against the known loading at the same face times (the face
    // time base starts at the window, 40 µs is the pulse's arrival at the gauge).
    let summary = balanced.summary();
    let r = &balanced.response;
    let origin = balanced.windows.incident[0] - 40e-6;
    let known = plateau.iter().map(|&i| LOADING.rate(r.time[i] + origin)).sum::<f64>()
        / plateau.len() as f64;
    assert!((summary.strain_rate_plateau / known - 1.0).abs() < 1e-3, "{known}");
}

#[test]
fn a_measured_wave_speed_alone_sets_the_windows_without_a_density() {
    // A rig described by E and its measured c0 (no density), and records made with that c0:
    // the reflected window opens 2 d_I / c0 after the incident one and the transmitted one
    // (d_I + d_T) / c0 after it, exactly, and the curve is recovered as on the seed's rig. The
    // c0 that E and the seed's density give (5 047 m/s) would shift the reflected window by
    // 2 d_I (1/c0 − 1/√(E/ρ)) = 5.6 µs, the error the curve then shows.
    let (e, c0) = (200e9, 4953.0);
    let text = format!("[bars]\nyoungs_modulus = {e:e}\nwave_speed = {c0}\n");
    let setup = Setup::from_toml(&text).unwrap();
    assert_eq!(setup.bars.density, None);
    assert!(setup.warnings().is_empty(), "{:?}", setup.warnings());
    let area = std::f64::consts::PI * 14e-3 * 14e-3 / 4.0;
    assert!((setup.bar_impedance() / (e * area / c0) - 1.0).abs() < 1e-15);
    let raw = signals(&setup);
    let a = analyze(&raw, &setup).unwrap();
    let (d_i, d_t) = (setup.gauges.incident_distance, setup.gauges.transmitted_distance);
    let w = &a.windows;
    let (reflected, transmitted) =
        (w.reflected[0] - w.incident[0], w.transmitted[0] - w.incident[0]);
    println!(
        "delays {reflected:e} s, {transmitted:e} s vs {:e} s, {:e} s",
        2.0 * d_i / c0,
        (d_i + d_t) / c0
    );
    assert!((reflected - 2.0 * d_i / c0).abs() < 1e-12, "reflected window at {reflected} s");
    assert!((transmitted - (d_i + d_t) / c0).abs() < 1e-12, "transmitted at {transmitted} s");
    // The noise-free recovery holds as on the seed's rig (measured: 1.8e-5 of the peak, against
    // 6.0e-3 with the density's c0).
    let error = plateau_error(&setup, &raw);
    let seed_density = Setup::from_toml(&format!("[bars]\nyoungs_modulus = {e:e}\n")).unwrap();
    let shifted = plateau_error(&seed_density, &raw);
    println!("plateau stress error: with c0 {error:.2e}, with √(E/ρ) {shifted:.2e} of the peak");
    assert!(error < 2e-4, "with the measured c0: {error}");
    assert!(shifted > 10.0 * error, "the density's c0 shifts the windows: {shifted}");
}

#[test]
fn wave_speed_against_modulus_and_density_and_its_range() {
    // E = 200 GPa, ρ = 8000 kg/m³: √(E/ρ) = 5 000 m/s. A measured 4 953 m/s is 1 % off in c0,
    // 1.9 % in E / (ρ c0²): accepted quietly; 4 850 m/s (6.3 %) is warned, naming the keys.
    let rig = |c0: f64| {
        Setup::from_toml(&format!(
            "[bars]\nyoungs_modulus = 200e9\ndensity = 8000.0\nwave_speed = {c0}\n"
        ))
        .unwrap()
    };
    assert!(rig(4953.0).warnings().is_empty());
    let warned = rig(4850.0).warnings();
    assert_eq!(warned.len(), 1);
    assert!(
        warned[0].contains("bars.wave_speed = 4850") && warned[0].contains("5000 m/s"),
        "{warned:?}"
    );
    assert_eq!(rig(4850.0).wave_speed(), 4850.0, "c0 is used for the timing");
    // The striker's own measured wave speed sets its pulse 2 L / c_s.
    let striker = Setup::from_toml("[striker]\nlength = 0.46\nwave_speed = 4600.0\n").unwrap();
    assert!((striker.striker_pulse_duration() - 2.0 * 0.46 / 4600.0).abs() < 1e-18);
    for (text, key) in [
        ("[bars]\nwave_speed = 4.953\n", "bars.wave_speed = 4.953"),
        ("[striker]\nwave_speed = -1.0\n", "striker.wave_speed = -1"),
    ] {
        let err = Setup::from_toml(text).unwrap_err().to_string();
        assert!(err.contains(key) && err.contains(">= 100 and <= 2e4 m/s"), "{err}");
    }
}
