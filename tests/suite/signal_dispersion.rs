//! The first Pochhammer–Chree mode and the dispersion correction of `analyze`, against answers
//! found without the library's solver: Bancroft's own form of the frequency equation with Bessel
//! functions by quadrature, Rayleigh's long-wave and surface-wave limits, the group delay of a
//! tone burst, and synthetic SHPB records dispersed on their way and corrected back.

use std::f64::consts::PI;

use shpb_study::signal::synthetic::{dispersed_gauge_signals, gauge_signals, Loading};
use shpb_study::signal::{analyze, Setup};
use shpb_study::signal::{BarWaves, Shifter};

/// J_n(x) = (1/π) ∫₀^π cos(nτ − x sin τ) dτ and I_n(x) = (1/π) ∫₀^π e^{x cos τ} cos(nτ) dτ by the
/// trapezoidal rule, which converges geometrically for these periodic integrands (A&S 9.1.21,
/// 9.6.19): independent of the library's power series.
fn bessel_j(n: f64, x: f64) -> f64 {
    quadrature(|t| (n * t - x * t.sin()).cos())
}

fn bessel_i(n: f64, x: f64) -> f64 {
    quadrature(|t| (x * t.cos()).exp() * (n * t).cos())
}

fn quadrature(f: impl Fn(f64) -> f64) -> f64 {
    let m = 400;
    let h = PI / m as f64;
    let inner: f64 = (1..m).map(|i| f(i as f64 * h)).sum();
    (inner + 0.5 * (f(0.0) + f(PI))) * h / PI
}

/// z J0(z) / J1(z) for z² = `z2` (real z, or z = i s where it is s I0(s) / I1(s)).
fn bessel_ratio(z2: f64) -> f64 {
    if z2 >= 0.0 {
        let z = z2.sqrt();
        z * bessel_j(0.0, z) / bessel_j(1.0, z)
    } else {
        let s = (-z2).sqrt();
        s * bessel_i(0.0, s) / bessel_i(1.0, s)
    }
}

/// Bancroft's (1941) form of the Pochhammer frequency equation, as printed there (x = (1 + ν)
/// (c/c0)², β = (1 − 2ν)/(1 − ν), ha = π (d/Λ) √(βx − 1), ka = π (d/Λ) √(2x − 1)):
/// (x − 1)² ha J0(ha)/J1(ha) − (βx − 1)(x − ka J0(ka)/J1(ka)) = 0.
fn bancroft(nu: f64, d_over_lambda: f64, r: f64) -> f64 {
    let x = (1.0 + nu) * r * r;
    let beta = (1.0 - 2.0 * nu) / (1.0 - nu);
    let scale = (PI * d_over_lambda).powi(2);
    let jha = bessel_ratio(scale * (beta * x - 1.0));
    let jka = bessel_ratio(scale * (2.0 * x - 1.0));
    (x - 1.0).powi(2) * jha - (beta * x - 1.0) * (x - jka)
}

#[test]
fn phase_velocity_solves_bancrofts_equation() {
    // Bancroft's printed table itself (Phys. Rev. 59, 588, 1941) is not available on this
    // machine; instead each root of the library is checked in Bancroft's own form of the
    // equation, with Bessel functions by quadrature: it changes sign across the root, and is
    // small there compared with its values 1 % away (a pole of J0/J1 would be large).
    for nu in [0.25, 0.29, 0.33] {
        let waves = BarWaves::new(nu).unwrap();
        for d_over_lambda in [0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 1.0, 1.5, 2.0, 3.0] {
            let r = waves.phase_velocity_ratio(d_over_lambda);
            let f = |r: f64| bancroft(nu, d_over_lambda, r);
            let (below, above) = (f(r * (1.0 - 1e-9)), f(r * (1.0 + 1e-9)));
            let far = f(r * 0.99).abs().max(f(r * 1.01).abs());
            assert!(below.signum() != above.signum(), "ν {nu}, d/Λ {d_over_lambda}: r {r}");
            assert!(below.abs().max(above.abs()) < 1e-6 * far, "ν {nu} d/Λ {d_over_lambda}");
            println!("ν = {nu}, d/Λ = {d_over_lambda}: c/c0 = {r:.6}");
        }
    }
}

#[test]
fn first_mode_runs_from_c0_to_the_rayleigh_speed() {
    for nu in [0.25, 0.29, 0.33] {
        let waves = BarWaves::new(nu).unwrap();
        // Long waves: Rayleigh's correction 1 − c/c0 = ν² π² (d/Λ)² / 4 (Love, Mathematical
        // Theory of Elasticity, §278), with the next term O((d/Λ)⁴).
        for x in [0.005, 0.01, 0.02] {
            let deficit = 1.0 - waves.phase_velocity_ratio(x);
            let rayleigh_love = (nu * PI * x).powi(2) / 4.0;
            assert!((deficit / rayleigh_love - 1.0).abs() < 40.0 * x * x, "ν {nu} d/Λ {x}");
        }
        // Short waves: the Rayleigh surface wave. Viktorov's approximation c_R / c_T = (0.862
        // + 1.14 ν) / (1 + ν) (within 0.5 % for these ν), c_T / c0 = 1 / √(2 (1 + ν)).
        let viktorov = (0.862 + 1.14 * nu) / (1.0 + nu) / (2.0 * (1.0 + nu)).sqrt();
        let rayleigh = waves.rayleigh_ratio();
        assert!((rayleigh / viktorov - 1.0).abs() < 5e-3, "ν {nu}: {rayleigh} vs {viktorov}");
        // At short waves the mode approaches c_R as a surface wave on a curved face: c − c_R
        // falls like 1 / (ka) (here from below, after a shallow minimum near d/Λ ≈ 5).
        let excess = |x: f64| (waves.phase_velocity_ratio(x) - rayleigh) * PI * x;
        let (e30, e90) = (excess(30.0), excess(90.0));
        println!(
            "ν {nu}: c_R/c0 {rayleigh:.6}, (c − c_R)/c0 · ka at d/Λ 30: {e30:.5}, 90: {e90:.5}"
        );
        assert!(e30.abs() < 0.1 && (e90 / e30 - 1.0).abs() < 0.05, "ν {nu}: {e30} {e90}");
        // From c0 down to c_R one continuous branch (the first mode), falling monotonically
        // while above c_R.
        let curve: Vec<f64> =
            (0..=300).map(|i| waves.phase_velocity_ratio(0.01 * i as f64)).collect();
        for w in curve.windows(2) {
            assert!((w[1] - w[0]).abs() < 0.01, "ν {nu}: {w:?}");
            assert!(w[1] < w[0] || w[1] < rayleigh, "ν {nu}: {w:?}");
        }
        assert!(curve.iter().all(|r| *r > 0.99 * rayleigh));
    }
    // ν = 0.29: c_R / c0 = 0.5764, the short-wave asymptote of Follansbee & Frantz's fit to the
    // first mode (J. Eng. Mater. Technol. 105, 61, 1983).
    let rayleigh = BarWaves::new(0.29).unwrap().rayleigh_ratio();
    assert!((rayleigh - 0.5764).abs() < 2e-4, "{rayleigh}");
}

/// A pulse with half-cosine ramps of `rise` s, `length` s long, starting at `start` s.
fn pulse(t: f64, start: f64, rise: f64, length: f64) -> f64 {
    let loading = Loading { strain_rate: 1.0, rise_time: rise, duration: length };
    loading.envelope(t - start)
}

#[test]
fn a_dispersed_pulse_is_corrected_back_within_1_percent() {
    let setup = Setup::default();
    let waves = BarWaves::new(setup.bars.poisson_ratio).unwrap();
    // 800 µs: the slowest energy (the group-velocity minimum, ≈ 0.45 c0) of the dispersed
    // pulse stays in the record, so the round trip loses nothing at its end.
    let (dt, n) = (0.2e-6, 4000);
    let bar = (setup.bars.diameter / 2.0, setup.wave_speed());
    let mut shifter = Shifter::new(&waves, bar, (n, dt), 1.0, false);
    let original: Vec<f64> = (0..n).map(|i| pulse(i as f64 * dt, 50e-6, 3e-6, 100e-6)).collect();
    let dispersed = shifter.shift(&original, 1.0).unwrap();
    let back = shifter.shift(&dispersed, -1.0).unwrap();
    let worst =
        |a: &[f64], b: &[f64]| a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    let (spread, residue) = (worst(&dispersed, &original), worst(&back, &original));
    println!("1 m of dispersion changes the pulse by {spread:.3} of its peak; corrected back {residue:.2e}");
    // The 3 µs ramps disperse visibly over 1 m of a 14 mm bar (Pochhammer–Chree ringing)...
    assert!(spread > 0.05, "{spread}");
    // ...and the correction undoes it (asserted 1 % of the peak).
    assert!(residue < 0.01, "{residue}");
    // The front spreads like an Airy function over τ = (3 z ν² a² / (4 c0³))^(1/3) (Love's
    // long-wave dispersion k = ω/c0 (1 + ν² a² ω² / (4 c0²)), z = 1 m: τ ≈ 2.8 µs) around the
    // plain arrival and is quiet more than 4 τ ahead of it.
    let (a, c0, nu) = (bar.0, bar.1, setup.bars.poisson_ratio);
    let tau = (3.0 * nu * nu * a * a / (4.0 * c0.powi(3))).cbrt();
    let quiet = ((50e-6 - 4.0 * tau) / dt) as usize;
    let early = dispersed[..quiet].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let at_front = dispersed[((50e-6 - tau) / dt) as usize].abs();
    println!(
        "Airy scale τ = {tau:e} s: |pulse| {early:.1e} beyond 4 τ ahead, {at_front:.3} at τ ahead"
    );
    assert!(early < 1e-3 && at_front > 10.0 * early, "precursor {early}, front {at_front}");
    // The ringing trails the front: the dispersed pulse overshoots after its rise.
    let plateau_max = dispersed.iter().copied().fold(f64::MIN, f64::max);
    assert!(plateau_max > 1.02, "{plateau_max}");
}

#[test]
fn a_tone_burst_travels_at_the_group_velocity() {
    // Energy of a narrow-band burst travels at c_g = dω/dk. From the library's phase velocity,
    // ω a / c0 = ka · c/c0; c_g by central difference. The shift's energy centroid must move by
    // z (1/c_g − 1/c0) beyond the plain delay z / c0.
    let setup = Setup::default();
    let waves = BarWaves::new(0.29).unwrap();
    let (a, c0) = (setup.bars.diameter / 2.0, setup.wave_speed());
    let (dt, n) = (0.1e-6, 16000);
    let f0 = 0.15 * c0 / a; // f a / c0 = 0.15
    let omega_of = |ka: f64| ka * waves.phase_velocity_ratio(ka / PI);
    // ka of the carrier: invert ω a / c0 = 2π f0 a / c0 by bisection.
    let target = 2.0 * PI * f0 * a / c0;
    let (mut lo, mut hi) = (0.0, 2.0 * target);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if omega_of(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let h = 1e-4;
    let group = (omega_of(lo + h) - omega_of(lo - h)) / (2.0 * h); // c_g / c0
                                                                   // A long burst (Gaussian envelope, σ ≈ 47 µs) has a narrow band around f0, over which the
                                                                   // group delay barely changes.
    let (t0, width) = (800e-6, 200e-6);
    let burst: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 * dt - t0;
            (-(t / width * 3.0).powi(2)).exp() * (2.0 * PI * f0 * t).sin()
        })
        .collect();
    let centroid = |x: &[f64]| {
        let e: f64 = x.iter().map(|v| v * v).sum();
        x.iter().enumerate().map(|(i, v)| i as f64 * dt * v * v).sum::<f64>() / e
    };
    let z = 0.5;
    let mut shifter = Shifter::new(&waves, (a, c0), (n, dt), z, false);
    let moved = centroid(&shifter.shift(&burst, z).unwrap()) - centroid(&burst);
    let expected = z * (1.0 / group - 1.0) / c0;
    println!("c_g/c0 = {group:.4}: group delay {moved:e} s, expected {expected:e} s");
    assert!((moved / expected - 1.0).abs() < 0.03, "{moved} vs {expected}");
}

/// Known specimen law: σ = σ_s tanh(E ε / σ_s) + h ε.
fn law(strain: f64) -> f64 {
    800e6 * (184e9 * strain / 800e6).tanh() + 1.5e9 * strain
}

#[test]
fn analyze_with_bancroft_recovers_the_curve_from_dispersed_records() {
    let loading = Loading { strain_rate: 2500.0, rise_time: 4e-6, duration: 120e-6 };
    // 1 ms records with 300 µs lead-in: the incident pulse, un-dispersed at its gauge, rings
    // up to 250 µs ahead of its front, and the dispersed reflected and transmitted pulses trail
    // up to 250 µs behind theirs (0.75 m at the group-velocity minimum ≈ 0.37 c0).
    let timing = (0.2e-6, 5000, 300e-6);
    // The incident pulse at the gauge is the face pulse with its dispersion over d_I undone,
    // which rings ahead of its front; the window is given rather than detected.
    let window = "[pulse]\nincident_start = 295e-6\nincident_end = 425e-6\n";
    let plain_setup = Setup::from_toml(window).unwrap();
    let bancroft =
        Setup::from_toml(&format!("{window}[filter]\ndispersion = \"bancroft\"\n")).unwrap();
    let dispersed = dispersed_gauge_signals(&bancroft, &loading, &law, timing, (0.0, 1)).unwrap();
    let plain = gauge_signals(&bancroft, &loading, &law, timing, (0.0, 1));
    let error = |setup: &Setup, raw| {
        let r = analyze(raw, setup).unwrap().response;
        let (lo, hi) = (loading.strain(10e-6), loading.strain(loading.duration - 15e-6));
        let peak = law(loading.strain(loading.duration));
        (0..r.time.len())
            .filter(|&i| r.strain_eng[i] > lo && r.strain_eng[i] < hi)
            .map(|i| (r.stress_eng[i] - law(r.strain_eng[i])).abs() / peak)
            .fold(0.0_f64, f64::max)
    };
    let uncorrected = error(&plain_setup, &dispersed);
    let corrected = error(&bancroft, &dispersed);
    let undispersed = error(&plain_setup, &plain);
    println!(
        "stress error on the plateau: dispersed records without correction {:.3} %, with \
         bancroft {:.1e} %, undispersed records {:.1e} %",
        uncorrected * 100.0,
        corrected * 100.0,
        undispersed * 100.0
    );
    assert!(corrected < 2e-3, "corrected {corrected}");
    assert!(uncorrected > 3.0 * corrected, "uncorrected {uncorrected} vs {corrected}");
}

/// The Tyas & Pope amplitude correction scales a narrow-band burst by M1 at its carrier (the
/// factor itself is checked against the momentum balance and the free surface in the unit
/// tests) and leaves the low-frequency content of a slow pulse as the phase-only correction does.
#[test]
fn the_amplitude_correction_scales_each_frequency_by_m1() {
    let setup = Setup::default();
    let waves = BarWaves::new(0.29).unwrap();
    let (a, c0) = (setup.bars.diameter / 2.0, setup.wave_speed());
    let (dt, n, z) = (0.1e-6, 16000, 0.5);
    let carrier_d_over_lambda = 0.4;
    let r = waves.phase_velocity_ratio(carrier_d_over_lambda);
    // f = c / Λ = (c/c0) c0 (d/Λ) / d.
    let f0 = r * c0 * carrier_d_over_lambda / (2.0 * a);
    let burst: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 * dt - 800e-6;
            (-(t / 200e-6 * 3.0).powi(2)).exp() * (2.0 * PI * f0 * t).sin()
        })
        .collect();
    let energy = |x: &[f64]| x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut phase_only = Shifter::new(&waves, (a, c0), (n, dt), z, false);
    let mut corrected = Shifter::new(&waves, (a, c0), (n, dt), z, true);
    let ratio = energy(&corrected.shift(&burst, -z).unwrap())
        / energy(&phase_only.shift(&burst, -z).unwrap());
    let m1 = waves.amplitude_factors(PI * carrier_d_over_lambda, r).0;
    println!("burst at d/Λ = 0.4: amplitude ratio {ratio:.5}, M1 = {m1:.5}");
    assert!(m1 > 1.05 && (ratio / m1 - 1.0).abs() < 2e-3, "{ratio} vs {m1}");
    // A 20 µs ramp: its content lies below d/Λ ≈ 0.05, where M1 − 1 < 1e-3.
    let slow: Vec<f64> = (0..n).map(|i| pulse(i as f64 * dt, 300e-6, 20e-6, 200e-6)).collect();
    let (x, y) = (corrected.shift(&slow, -z).unwrap(), phase_only.shift(&slow, -z).unwrap());
    let worst = x.iter().zip(&y).fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()));
    assert!(worst < 2e-3, "{worst}");
    let keyed = Setup::from_toml("[filter]\ndispersion = \"tyas_pope\"\n").unwrap();
    assert_eq!(keyed.filter.dispersion, shpb_study::signal::Dispersion::TyasPope);
}
