//! First-mode Pochhammer–Chree dispersion of the elastic bars and its correction (beyond the
//! paper, whose Eq. 8 shifts every pulse by d / c0).
//!
//! A harmonic wave of wavenumber k in a free cylinder of radius a travels at the phase velocity
//! c that solves the Pochhammer–Chree frequency equation (Bancroft 1941, Eq. 6; Graff, *Wave
//! Motion in Elastic Solids*, Eq. 8.2.20):
//!
//! ```text
//! (2p/a)(q² + k²) J1(pa) J1(qa) − (q² − k²)² J0(pa) J1(qa) − 4k² p q J1(pa) J0(qa) = 0,
//! p² = ω²/c_L² − k²,  q² = ω²/c_T² − k²,  ω = c k.
//! ```
//!
//! Its first (lowest) root falls from c0 = √(E/ρ) at long waves (Rayleigh–Love:
//! c/c0 ≈ 1 − ν²π²(a/Λ)²) to the Rayleigh surface-wave speed c_R at short waves. Here the
//! equation is divided by q (it is odd in q and would have the trivial root q = 0) and written
//! with the entire functions `E0(u) = Σ (−u)ᵏ/(k!)²` and `E1(u) = Σ (−u)ᵏ/(k!(k+1)!)`
//! (`J0(x) = E0(x²/4)`, `J1(x) = (x/2) E1(x²/4)`), which stay real when p² or q² turn negative
//! (then they are I0 and 2 I1(x)/x): no complex arithmetic, no branch of the square root.
//!
//! The correction (after Gong et al. 1990, Tyas & Pope 2005, Bragov et al. 2022): each Fourier
//! component of a gauge record is shifted by the phase `ω z (1/c(f) − 1/c0)` it gains or loses
//! over the distance z to the specimen face beyond the plain delay z / c0, which the alignment
//! applies as before. With `dispersion = "tyas_pope"` each component's amplitude is also scaled
//! by Tyas & Pope's M1 ([`BarWaves::amplitude_factors`]): a gauge reads the axial strain at the
//! surface, the 1D analysis wants the section's mean stress over E. M1 grows with frequency
//! and the surface strain of the first mode passes through zero (M1 → ∞, near d/Λ = 0.75 for
//! ν = 0.29), so the factor is applied up to the frequency where M1 reaches
//! [`MAX_AMPLITUDE_FACTOR`] and the components above it are removed (a low-pass there, about
//! 190 kHz for a 14 mm steel bar). The strain rate from the reflected pulse strictly wants the
//! mean particle velocity, `c ε̄ = (c/c0)(M1/M2) c0 ε_s`; the factor M1 is applied to all three
//! pulses, as Tyas & Pope do for stress.

use std::f64::consts::PI;

use realfft::num_complex::Complex;
use realfft::RealFftPlanner;

use super::pulses::GaugeSignals;
use super::setup::Setup;
use super::SignalError;

/// Largest nondimensional wavenumber k·a solved for; beyond it the first mode travels at the
/// Rayleigh speed to better than 1e-9 (and the Bessel series would approach overflow).
const MAX_KA: f64 = 300.0;

/// Largest amplitude factor M1 applied by the Tyas & Pope correction: the frequency where M1
/// first reaches it is the correction's cutoff (d/Λ ≈ 0.61 for ν = 0.29).
pub const MAX_AMPLITUDE_FACTOR: f64 = 1.7;

/// Scan step in c/c0 when bracketing the first root (the first and second modes are at least
/// 0.04 c0 apart, so a step of 0.005 cannot jump over a pair of roots).
const SCAN_STEP: f64 = 0.005;

/// Elastic wave speeds of the bar material relative to the bar speed c0, from Poisson's ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarWaves {
    /// Poisson's ratio ν of the bar, in (0, 0.5).
    pub poisson_ratio: f64,
    /// (c_L / c0)²: dilatational wave speed, `(1 − ν) / ((1 + ν)(1 − 2ν))`.
    longitudinal_sq: f64,
    /// (c_T / c0)²: shear wave speed, `1 / (2 (1 + ν))`.
    shear_sq: f64,
}

impl BarWaves {
    /// The wave speeds for Poisson's ratio `poisson_ratio` in (0, 0.5).
    pub fn new(poisson_ratio: f64) -> Result<Self, SignalError> {
        if !(poisson_ratio > 0.0 && poisson_ratio < 0.5) {
            return Err(SignalError::rule(
                &["bars.poisson_ratio"],
                format!("bars.poisson_ratio must lie in (0, 0.5), got {poisson_ratio}"),
            ));
        }
        let nu = poisson_ratio;
        Ok(Self {
            poisson_ratio,
            longitudinal_sq: (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu)),
            shear_sq: 1.0 / (2.0 * (1.0 + nu)),
        })
    }

    /// Rayleigh surface-wave speed c_R / c0: the root η ∈ (0, 1) of Rayleigh's equation
    /// `(2 − η²)² = 4 √(1 − κ²η²) √(1 − η²)`, η = c_R / c_T, κ = c_T / c_L, by bisection.
    pub fn rayleigh_ratio(&self) -> f64 {
        let kappa_sq = self.shear_sq / self.longitudinal_sq;
        let rayleigh = |eta: f64| {
            let e2 = eta * eta;
            (2.0 - e2).powi(2) - 4.0 * ((1.0 - kappa_sq * e2) * (1.0 - e2)).sqrt()
        };
        // rayleigh(0) = 0 is trivial; the physical root lies in (0.5, 1) for ν in (0, 0.5),
        // where rayleigh(0.5) < 0 < rayleigh(1) = 1.
        let eta = bisect(rayleigh, 0.5, 1.0);
        eta * self.shear_sq.sqrt()
    }

    /// The Pochhammer–Chree frequency function (see the module doc), divided by q and made
    /// nondimensional by a⁴, at wavenumber `ka` = k·a and phase-velocity ratio `r` = c / c0.
    pub fn frequency_function(&self, ka: f64, r: f64) -> f64 {
        let xi2 = ka * ka;
        let alpha2 = xi2 * (r * r / self.longitudinal_sq - 1.0); // (p a)²
        let beta2 = xi2 * (r * r / self.shear_sq - 1.0); // (q a)²
        let (e0a, e1a) = bessel_e(alpha2 / 4.0);
        let (e0b, e1b) = bessel_e(beta2 / 4.0);
        (beta2 + xi2) * alpha2 * e1a * e1b
            - (beta2 - xi2).powi(2) * e0a * e1b
            - 4.0 * xi2 * alpha2 * e1a * e0b
    }

    /// First-mode phase velocity c / c0 at the diameter-to-wavelength ratio `d_over_lambda`
    /// (≥ 0): the table Bancroft (1941) gives for several ν.
    pub fn phase_velocity_ratio(&self, d_over_lambda: f64) -> f64 {
        let ka = PI * d_over_lambda.max(0.0);
        let rayleigh = self.rayleigh_ratio();
        if ka < 1e-3 {
            // Rayleigh–Love long-wave limit; the neglected term is O((ka)⁴) < 1e-12.
            return 1.0 - (self.poisson_ratio * ka).powi(2) / 4.0;
        }
        if ka > MAX_KA {
            return rayleigh;
        }
        lowest_root(|r| self.frequency_function(ka, r), None, rayleigh)
    }

    /// First-mode c / c0 at each nondimensional angular frequency `omega_a_c0` = ω a / c0 (given
    /// in increasing order, ≥ 0): for each, k a = (ω a / c0) / (c / c0) is solved together with
    /// c, starting from the previous frequency's root (the first mode's c falls monotonically).
    pub fn ratios_at_frequencies(&self, omega_a_c0: &[f64]) -> Vec<f64> {
        let rayleigh = self.rayleigh_ratio();
        let mut previous = 1.0;
        omega_a_c0
            .iter()
            .map(|&w| {
                if w < 1e-3 {
                    return 1.0 - (self.poisson_ratio * w).powi(2) / 4.0;
                }
                if w / rayleigh > MAX_KA {
                    return rayleigh;
                }
                // For fixed ω a / c0 the function of r is H(w / r, r); its first root is the mode.
                let f = |r: f64| self.frequency_function(w / r, r);
                previous = lowest_root(f, Some(previous), rayleigh);
                previous
            })
            .collect()
    }
}

impl BarWaves {
    /// The amplitude factors of Tyas & Pope (2005) for the first mode at wavenumber `ka` = k·a
    /// and its phase-velocity ratio `r` = c / c0 (a root of the frequency equation):
    /// `(M1, M2)` with M1 = σ̄ / (E ε_s), the mean axial stress over the section against E times
    /// the axial strain at the surface (where a gauge sits), and M2 = σ̄ / (E ε̄), against the
    /// mean axial strain. Both are 1 for long waves. From the first-mode fields (Graff,
    /// section 8.2, potentials `A J0(pr)` and `B J1(qr)` with σ_rz(a) = 0 fixing B/A):
    ///
    /// ```text
    /// ε_zz(r) ∝ J0(pr) + 2 p q J1(pa) J0(qr) / ((k² − q²) J1(qa)),
    /// σ_zz(r) = λ Δ + 2 μ ε_zz,  Δ ∝ −(ω/c_L)² J0(pr) / (−k²)
    /// ```
    ///
    /// averaged over the section with ∫ J0(pr) 2r dr / a² = 2 J1(pa)/(pa), in the real functions
    /// E0, E1 of `bessel_e`.
    pub fn amplitude_factors(&self, ka: f64, r: f64) -> (f64, f64) {
        if ka < 1e-3 {
            return (1.0, 1.0); // the long-wave limit, to O((ka)²) < 1e-6
        }
        let fields = self.fields(ka, r);
        (fields.mean_stress / fields.surface_strain, fields.mean_stress / fields.mean_strain)
    }

    /// The first-mode fields at the surface and averaged over the section, per unit `−k² A`,
    /// in units of E for the stresses (a = 1).
    fn fields(&self, ka: f64, r: f64) -> ModeFields {
        let nu = self.poisson_ratio;
        let (lambda, mu) = (nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), 1.0 / (2.0 * (1.0 + nu)));
        let k2 = ka * ka;
        let p2 = k2 * (r * r / self.longitudinal_sq - 1.0);
        let q2 = k2 * (r * r / self.shear_sq - 1.0);
        let (e0p, e1p) = bessel_e(p2 / 4.0);
        let (e0q, e1q) = bessel_e(q2 / 4.0);
        // 2 p q J1(pa) J0(qa) / ((k² − q²) J1(qa)) = 2 p² E1(P) E0(Q) / ((k² − q²) E1(Q)).
        let shear_part = 2.0 * p2 * e1p / (k2 - q2);
        let surface_strain = e0p + shear_part * e0q / e1q;
        let mean_strain = e1p + shear_part;
        // λ Δ with Δ = −(ω/c_L)² Φ, per −k²: λ (r² / (c_L/c0)²) times the mean of J0(pr).
        let dilatation = r * r / self.longitudinal_sq;
        let mean_stress = lambda * dilatation * e1p + 2.0 * mu * mean_strain;
        ModeFields { surface_strain, mean_strain, mean_stress }
    }
}

/// First-mode fields (see [`BarWaves::amplitude_factors`]).
struct ModeFields {
    /// Axial strain at the surface r = a.
    surface_strain: f64,
    /// Axial strain averaged over the section.
    mean_strain: f64,
    /// Axial stress averaged over the section, in units of E.
    mean_stress: f64,
}

impl BarWaves {
    /// The largest excess group slowness `c0/c_g − 1` of the first mode for ω a / c0 up to
    /// `up_to`, from k a on a grid of 1024 frequencies (finite differences).
    pub fn max_group_slowness(&self, up_to: f64) -> f64 {
        let grid: Vec<f64> = (0..=1024).map(|i| up_to * i as f64 / 1024.0).collect();
        let ka: Vec<f64> =
            self.ratios_at_frequencies(&grid).iter().zip(&grid).map(|(r, w)| w / r).collect();
        let step = up_to / 1024.0;
        ka.windows(2).map(|k| (k[1] - k[0]) / step - 1.0).fold(0.0, f64::max)
    }
}

/// The first-mode root r = c/c0 of `f`: with a hint `below` (the root at a slightly lower
/// frequency, which no other mode's root at this frequency lies under), scan down from it in
/// steps of [`SCAN_STEP`] to the first sign change and bisect; without a hint, or if that finds
/// nothing above 0.9 c_R/c0 (`rayleigh` = c_R/c0), scan upward from there: the first sign change
/// is the first mode (at a fixed wavenumber, higher modes have roots below c0 too).
fn lowest_root(f: impl Fn(f64) -> f64, below: Option<f64>, rayleigh: f64) -> f64 {
    let floor = 0.9 * rayleigh;
    if let Some(below) = below {
        let mut hi = (below * (1.0 + 1e-12)).min(1.0);
        let mut f_hi = f(hi);
        while hi > floor {
            let lo = (hi - SCAN_STEP).max(floor);
            let f_lo = f(lo);
            if f_lo == 0.0 || f_lo.signum() != f_hi.signum() {
                return bisect(&f, lo, hi);
            }
            (hi, f_hi) = (lo, f_lo);
        }
    }
    let mut lo = floor;
    let mut f_lo = f(lo);
    while lo < 1.0 {
        let hi = (lo + SCAN_STEP).min(1.0);
        let f_hi = f(hi);
        if f_hi == 0.0 || f_hi.signum() != f_lo.signum() {
            return bisect(&f, lo, hi);
        }
        (lo, f_lo) = (hi, f_hi);
    }
    1.0
}

/// The root of `f` between `lo` and `hi` (where it changes sign), to round-off.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let mut f_lo = f(lo);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let f_mid = f(mid);
        if f_mid == 0.0 {
            return mid;
        }
        if f_mid.signum() == f_lo.signum() {
            (lo, f_lo) = (mid, f_mid);
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `(E0(u), E1(u))` with `E0(u) = Σ (−u)ᵏ/(k!)²`, `E1(u) = Σ (−u)ᵏ/(k!(k+1)!)`: J0(x) and
/// 2 J1(x)/x at u = x²/4 ≥ 0, I0(x) and 2 I1(x)/x at u = −x²/4 < 0. For u > 25 (x > 10, where the
/// alternating series would lose digits) the Bessel functions come from `libm` (musl's j0/j1);
/// otherwise the series is summed until its terms no longer change the sums.
pub fn bessel_e(u: f64) -> (f64, f64) {
    if u > 25.0 {
        let x = 2.0 * u.sqrt();
        return (libm::j0(x), 2.0 * libm::j1(x) / x);
    }
    let (mut term0, mut term1) = (1.0_f64, 1.0_f64);
    let (mut sum0, mut sum1) = (1.0_f64, 1.0_f64);
    for k in 1..2000 {
        let k = k as f64;
        term0 *= -u / (k * k);
        term1 *= -u / (k * (k + 1.0));
        let (next0, next1) = (sum0 + term0, sum1 + term1);
        if next0 == sum0 && next1 == sum1 && k > u.abs().sqrt() {
            break;
        }
        (sum0, sum1) = (next0, next1);
    }
    (sum0, sum1)
}

/// A dispersion shift for records of one length and sample interval: the phase factor of
/// every FFT bin over a distance of 1 m, and the FFT plans.
pub struct Shifter {
    samples: usize,
    padded: usize,
    /// Residual slowness `(1/c(f) − 1/c0)` of each bin, s/m (≥ 0).
    slowness: Vec<f64>,
    /// Angular frequency of each bin, rad/s.
    omega: Vec<f64>,
    /// Amplitude factor of each bin (Tyas & Pope's M1 up to the cutoff, 0 above), if the
    /// amplitude is corrected.
    gain: Option<Vec<f64>>,
    planner: RealFftPlanner<f64>,
}

impl Shifter {
    /// A shifter for records of `samples` samples at interval `dt` (s) on a bar of radius
    /// `radius` (m) and speed `c0` (m/s) with wave speeds `waves`, for distances up to
    /// `max_distance` (m): the record is zero-padded so that the largest residual group delay
    /// `max_distance (1/c_g − 1/c0)` up to the Nyquist frequency does not wrap around (energy
    /// travels at the group velocity c_g, whose minimum lies below the Rayleigh speed). With
    /// `amplitude`, every shift also scales each component by M1 (the Tyas & Pope correction).
    pub fn new(
        waves: &BarWaves,
        (radius, c0): (f64, f64),
        (samples, dt): (usize, f64),
        max_distance: f64,
        amplitude: bool,
    ) -> Self {
        let nyquist = PI * radius / (c0 * dt); // ω a / c0 at the Nyquist frequency
        let max_delay = max_distance * waves.max_group_slowness(nyquist) / c0;
        let padded = (samples + (max_delay / dt).ceil() as usize + 2).next_power_of_two();
        let bins = padded / 2 + 1;
        let omega: Vec<f64> =
            (0..bins).map(|j| 2.0 * PI * j as f64 / (padded as f64 * dt)).collect();
        let nondimensional: Vec<f64> = omega.iter().map(|w| w * radius / c0).collect();
        let ratios = waves.ratios_at_frequencies(&nondimensional);
        let slowness = ratios.iter().map(|r| (1.0 / r - 1.0) / c0).collect();
        let gain = amplitude.then(|| amplitude_gains(waves, &nondimensional, &ratios));
        Self { samples, padded, slowness, omega, gain, planner: RealFftPlanner::new() }
    }

    /// `signal` carried `distance` m along the bar in its direction of travel beyond the plain
    /// delay `distance / c0` (positive: the slower high frequencies lag more, the pulse
    /// disperses; negative: the dispersion of that distance is undone). Same length as `signal`.
    pub fn shift(&mut self, signal: &[f64], distance: f64) -> Result<Vec<f64>, SignalError> {
        if signal.len() != self.samples {
            return Err(SignalError::ColumnLengths);
        }
        let forward = self.planner.plan_fft_forward(self.padded);
        let inverse = self.planner.plan_fft_inverse(self.padded);
        let mut buffer = vec![0.0; self.padded];
        buffer[..self.samples].copy_from_slice(signal);
        let mut spectrum = forward.make_output_vec();
        let fft_failed = |e: realfft::FftError| SignalError::Fft(e.to_string());
        forward.process(&mut buffer, &mut spectrum).map_err(fft_failed)?;
        for (j, ((x, w), s)) in spectrum.iter_mut().zip(&self.omega).zip(&self.slowness).enumerate()
        {
            let gain = self.gain.as_ref().map_or(1.0, |g| g[j]);
            *x *= Complex::from_polar(gain, -w * distance * s);
        }
        // The zero and Nyquist bins of a real signal are real.
        spectrum[0].im = 0.0;
        if let Some(last) = spectrum.last_mut() {
            last.im = 0.0;
        }
        inverse.process(&mut spectrum, &mut buffer).map_err(fft_failed)?;
        let scale = 1.0 / self.padded as f64;
        Ok(buffer[..self.samples].iter().map(|v| v * scale).collect())
    }
}

/// Tyas & Pope's M1 at each nondimensional frequency `omega_a_c0` (increasing) with its phase
/// velocity ratio, up to the first where it reaches [`MAX_AMPLITUDE_FACTOR`]; 0 from there on.
fn amplitude_gains(waves: &BarWaves, omega_a_c0: &[f64], ratios: &[f64]) -> Vec<f64> {
    let mut below_cutoff = true;
    omega_a_c0
        .iter()
        .zip(ratios)
        .map(|(w, r)| {
            let m1 = waves.amplitude_factors(w / r, *r).0;
            below_cutoff &= m1.is_finite() && (0.0..MAX_AMPLITUDE_FACTOR).contains(&m1);
            if below_cutoff {
                m1
            } else {
                0.0
            }
        })
        .collect()
}

/// The smoothed gauge records carried to the specimen faces beyond the plain delays d / c0:
/// `[incident, reflected, transmitted]` = the incident record forward over d_I (for the
/// incident pulse), the incident record back over d_I (for the reflected pulse) and the
/// transmitted record back over d_T, for the setup's bar diameter and Poisson's ratio; with
/// `amplitude`, each scaled by M1 (Tyas & Pope) from surface strain to mean stress over E.
pub fn to_faces(
    smoothed: &GaugeSignals,
    dt: f64,
    setup: &Setup,
    amplitude: bool,
) -> Result<[Vec<f64>; 3], SignalError> {
    let waves = BarWaves::new(setup.bars.poisson_ratio)?;
    let (d_i, d_t) = (setup.gauges.incident_distance, setup.gauges.transmitted_distance);
    let bar = (setup.bars.diameter / 2.0, setup.wave_speed());
    let samples = (smoothed.incident.len(), dt);
    let mut shifter = Shifter::new(&waves, bar, samples, d_i.max(d_t), amplitude);
    Ok([
        shifter.shift(&smoothed.incident, d_i)?,
        shifter.shift(&smoothed.incident, -d_i)?,
        shifter.shift(&smoothed.transmitted, -d_t)?,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bessel functions against Abramowitz & Stegun, Table 9.1 (J0, J1) and Table 9.8
    /// (e^{-x} I0, e^{-x} I1), 10 digits.
    #[test]
    fn bessel_series_match_abramowitz_stegun() {
        let j = |x: f64| {
            let (e0, e1) = bessel_e(x * x / 4.0);
            (e0, e1 * x / 2.0)
        };
        let i = |x: f64| {
            let (e0, e1) = bessel_e(-x * x / 4.0);
            (e0, e1 * x / 2.0)
        };
        for (x, j0, j1) in [
            (1.0, 0.7651976866, 0.4400505857),
            (5.0, -0.1775967713, -0.3275791376),
            (10.0, -0.2459357645, 0.0434727462),
            (12.0, 0.0476893108, -0.2234471045),
        ] {
            let (a, b) = j(x);
            assert!((a - j0).abs() < 2e-10 && (b - j1).abs() < 2e-10, "J at {x}: {a} {b}");
        }
        for (x, i0, i1) in [(1.0, 0.4657596077, 0.2079104154), (5.0, 0.1835408126, 0.1639722669)] {
            let (a, b) = i(x);
            let s = (-x).exp();
            assert!((a * s - i0).abs() < 2e-10 && (b * s - i1).abs() < 2e-10, "I at {x}");
        }
    }

    #[test]
    fn long_waves_travel_at_c0_and_the_function_vanishes_there() {
        let waves = BarWaves::new(0.29).unwrap();
        assert!((waves.phase_velocity_ratio(0.0) - 1.0).abs() < 1e-15);
        // Leading order of the frequency function at c = c0 vanishes identically (A(B−3) =
        // (B−1)² with A = −2ν²/(1−ν), B = 1 + 2ν), so H(ka, 1) = O((ka)⁶)
        // while a 1 % lower speed leaves O((ka)⁴).
        let (at_c0, below) =
            (waves.frequency_function(1e-2, 1.0), waves.frequency_function(1e-2, 0.99));
        assert!(at_c0.abs() < 1e-3 * below.abs(), "{at_c0} vs {below}");
    }

    /// The first-mode fields against two exact statements: the averaged axial equation of
    /// motion ρ ǖ = ∂σ̄/∂z (the side is traction free) gives σ̄ = ρ c² ε̄, i.e. M2 = (c/c0)² at
    /// every frequency; and the radial traction σ_rr vanishes at the surface only at a root of
    /// the frequency equation (σ_rz(a) = 0 fixed the shear potential).
    #[test]
    fn mode_fields_obey_the_averaged_momentum_balance_and_free_surface() {
        for nu in [0.2, 0.29, 0.35] {
            let waves = BarWaves::new(nu).unwrap();
            let (lambda, mu) = (nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), 1.0 / (2.0 * (1.0 + nu)));
            let radial_stress = |ka: f64, r: f64| {
                let k2 = ka * ka;
                let p2 = k2 * (r * r / waves.longitudinal_sq - 1.0);
                let q2 = k2 * (r * r / waves.shear_sq - 1.0);
                let (e0p, e1p) = bessel_e(p2 / 4.0);
                let (e0q, e1q) = bessel_e(q2 / 4.0);
                let du_dr = -p2 * e0p
                    + 0.5 * p2 * e1p
                    + k2 * p2 * e1p * (2.0 * e0q / e1q - 1.0) / (k2 - q2);
                -lambda * k2 * r * r / waves.longitudinal_sq * e0p + 2.0 * mu * du_dr
            };
            for d_over_lambda in [0.05, 0.2, 0.4, 0.6, 1.0, 1.5] {
                let ka = PI * d_over_lambda;
                let r = waves.phase_velocity_ratio(d_over_lambda);
                let (_, m2) = waves.amplitude_factors(ka, r);
                assert!(
                    (m2 - r * r).abs() < 1e-9,
                    "ν {nu} d/Λ {d_over_lambda}: M2 {m2} vs {}",
                    r * r
                );
                let scale = mu * ka * ka;
                let at_root = radial_stress(ka, r).abs() / scale;
                let off_root = radial_stress(ka, r * 0.99).abs() / scale;
                assert!(at_root < 1e-8 && off_root > 1e3 * at_root, "{at_root} {off_root}");
            }
        }
    }

    /// M1 → 1 for long waves (uniform strain over the section) and grows with frequency (the
    /// surface strains less than the section's mean stress says, Tyas & Pope 2005, Fig. 3), to
    /// the cutoff of the correction near d/Λ = 0.61 for ν = 0.29.
    #[test]
    fn surface_strain_factor_is_one_for_long_waves_and_grows() {
        let waves = BarWaves::new(0.29).unwrap();
        let m1 = |d: f64| waves.amplitude_factors(PI * d, waves.phase_velocity_ratio(d)).0;
        assert!((m1(0.01) - 1.0).abs() < 1e-4, "{}", m1(0.01));
        let values: Vec<f64> = (1..=12).map(|i| m1(0.05 * i as f64)).collect();
        assert!(values.windows(2).all(|w| w[1] > w[0]), "{values:?}");
        assert!(m1(0.6) < MAX_AMPLITUDE_FACTOR && m1(0.62) > MAX_AMPLITUDE_FACTOR);
    }

    #[test]
    fn rejects_poisson_ratios_outside_the_open_interval() {
        for nu in [0.0, 0.5, -0.1, f64::NAN] {
            assert!(BarWaves::new(nu).is_err(), "{nu}");
        }
    }
}
