//! Whether the fitted model explains the records: the RMS residual of every shot's signal and
//! of every curve against the record's noise level. A model that explains a record leaves a
//! residual at its noise (ratio near 1); above [`EXPLAINED_RATIO`] × the noise it does not, and
//! the check names the part of the record where it fails worst.
//!
//! A second check asks whether the residuals are the records' noise: their χ² (Σ over the
//! records of samples × ratio²) against its expectation N − p for N samples and p unknowns,
//! with spread √(2(N − p) + Σ 4 n² δ²), δ the relative error of a record's estimated noise.
//! A χ² more than [`CHI_SQUARE_SPREADS`] spreads above it means the fit leaves structure the
//! noise cannot make: a local minimum, an effect the model lacks, or noise the estimate misses
//! (a filtered record's samples are not independent) — the standard errors then understate the
//! uncertainty.

use super::campaign::{Campaign, Prepared};
use super::evaluate::Evaluated;
use super::noise::{Noise, NoiseSource};

/// An RMS residual above this multiple of a record's noise means the model cannot explain it.
pub const EXPLAINED_RATIO: f64 = 3.0;
/// A record's window is cut into this many equal parts to find where the fit is worst.
pub const PARTS: usize = 10;
/// A χ² more than this many spreads above its expectation is not the records' noise.
pub const CHI_SQUARE_SPREADS: f64 = 3.0;

/// The check of one signal of one shot, or of one curve.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordCheck {
    /// The shot's or the curve's name.
    pub record: String,
    /// The signal's symbol (`incident`, `f_i`, …), or `stress` for a curve.
    pub signal: String,
    /// Unit of `noise` and `rms` (`1` for strains, `N`, `Pa`).
    pub unit: &'static str,
    /// The record's noise level and its source.
    pub noise: Noise,
    /// RMS of model − record inside the window.
    pub rms: f64,
    /// `rms / noise`.
    pub ratio: f64,
    /// Residual samples in the window.
    pub samples: usize,
    /// Where the residual is largest: the part of the window (of [`PARTS`]) with the largest
    /// RMS, as (start, end) in the record's abscissa (s for a shot, strain for a curve).
    pub worst: (f64, f64),
}

impl RecordCheck {
    /// True if the residual is within [`EXPLAINED_RATIO`] × the noise.
    pub fn explained(&self) -> bool {
        self.ratio <= EXPLAINED_RATIO
    }
}

/// The χ² of a fit's residuals against what the records' noise makes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChiSquare {
    /// Σ over the records of samples × (RMS / noise)².
    pub value: f64,
    /// Its expectation for residuals that are the noise: samples − unknowns.
    pub expected: f64,
    /// Its standard deviation then, with the noise estimates' own errors.
    pub spread: f64,
}

impl ChiSquare {
    /// The χ² of `checks` for `unknowns` fitted parameters.
    pub fn of(checks: &[RecordCheck], unknowns: usize) -> Self {
        let samples: usize = checks.iter().map(|c| c.samples).sum();
        let value = checks.iter().map(|c| c.samples as f64 * c.ratio * c.ratio).sum();
        let expected = samples.saturating_sub(unknowns) as f64;
        let estimates: f64 = checks
            .iter()
            .map(|c| (2.0 * c.samples as f64 * c.noise.relative_error()).powi(2))
            .sum();
        Self { value, expected, spread: (2.0 * expected + estimates).sqrt() }
    }

    /// True unless χ² is more than [`CHI_SQUARE_SPREADS`] spreads above its expectation.
    pub fn consistent(&self) -> bool {
        self.value <= self.expected + CHI_SQUARE_SPREADS * self.spread
    }

    /// How many spreads χ² lies above (positive) or below its expectation.
    pub fn spreads(&self) -> f64 {
        (self.value - self.expected) / self.spread.max(f64::MIN_POSITIVE)
    }

    /// The check in a sentence.
    pub fn sentence(&self) -> String {
        let numbers = format!(
            "χ² = {:.0} against {:.0} ± {:.0} for residuals that are the noise ({:+.1} spreads)",
            self.value,
            self.expected,
            self.spread,
            self.spreads()
        );
        if self.consistent() {
            return format!("The residuals are the records' noise: {numbers}.");
        }
        format!(
            "The residuals are more than the records' noise: {numbers}. The fit leaves \
             structure the noise cannot make: a local minimum (a parameter on a bound; start \
             it elsewhere), an effect the model lacks, or noise the estimate misses (a filtered \
             record: give its `noise`); the standard errors understate the uncertainty."
        )
    }
}

/// The checks of every record of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    /// One per shot and signal, then one per curve.
    pub checks: Vec<RecordCheck>,
    /// The residuals' χ² against the noise.
    pub chi_square: ChiSquare,
}

impl Verdict {
    /// The checks of the model `fit` against `campaign`'s records, with `unknowns` fitted.
    pub fn new(campaign: &Campaign, prepared: &Prepared, fit: &Evaluated, unknowns: usize) -> Self {
        let mut checks = Vec::new();
        for ((shot, p), model) in campaign.shots.iter().zip(&prepared.shots).zip(&fit.shots) {
            let rows = p.comparison.rows();
            let time = &shot.target.time[rows.clone()];
            for (((signal, values), noise), curve) in
                shot.target.signals.iter().zip(&p.noise).zip(&model.values)
            {
                let residual: Vec<f64> = curve[rows.clone()]
                    .iter()
                    .zip(&values[rows.clone()])
                    .map(|(m, y)| m - y)
                    .collect();
                checks.push(check(
                    &shot.name,
                    signal.symbol(),
                    signal.unit(),
                    *noise,
                    time,
                    &residual,
                ));
            }
        }
        for ((test, p), stress) in campaign.curves.iter().zip(&prepared.curves).zip(&fit.curves) {
            let residual: Vec<f64> =
                stress.iter().zip(&test.curve.stress).map(|(m, y)| m - y).collect();
            checks.push(check(&test.name, "stress", "Pa", p.noise, &test.curve.strain, &residual));
        }
        let chi_square = ChiSquare::of(&checks, unknowns);
        Self { checks, chi_square }
    }

    /// True if every record is explained.
    pub fn explains(&self) -> bool {
        self.checks.iter().all(RecordCheck::explained)
    }

    /// The checks of the records the model does not explain, worst first.
    pub fn failures(&self) -> Vec<&RecordCheck> {
        let mut failed: Vec<&RecordCheck> = self.checks.iter().filter(|c| !c.explained()).collect();
        failed.sort_by(|a, b| b.ratio.total_cmp(&a.ratio));
        failed
    }

    /// True if some noise level was the floor (a noise-free record: the ratio then measures
    /// the misfit against [`super::noise::NOISE_FLOOR`] of the peak, not against a
    /// measurement's noise).
    pub fn any_floor(&self) -> bool {
        self.checks.iter().any(|c| c.noise.source == NoiseSource::Floor)
    }
}

/// The check of one record with abscissa `x` and residuals `residual` (same length).
fn check(
    record: &str,
    signal: &str,
    unit: &'static str,
    noise: Noise,
    x: &[f64],
    residual: &[f64],
) -> RecordCheck {
    let total = rms(residual);
    let n = residual.len();
    let part = n.div_ceil(PARTS).max(1);
    let worst = (0..n)
        .step_by(part)
        .map(|start| start..(start + part).min(n))
        .max_by(|a, b| rms(&residual[a.clone()]).total_cmp(&rms(&residual[b.clone()])))
        .map_or((0.0, 0.0), |r| (x[r.start], x[r.end - 1]));
    RecordCheck {
        record: record.to_string(),
        signal: signal.to_string(),
        unit,
        noise,
        rms: total,
        ratio: total / noise.sigma,
        samples: n,
        worst,
    }
}

/// Root mean square (0 for no values).
fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_worst_part_and_the_ratio_follow_their_definitions() {
        // Residual 1 everywhere but 5 on x in [0.6, 0.69]: RMS² = (90·1 + 10·25) / 100 = 3.4.
        let x: Vec<f64> = (0..100).map(|i| i as f64 / 100.0).collect();
        let r: Vec<f64> = (0..100).map(|i| if (60..70).contains(&i) { 5.0 } else { 1.0 }).collect();
        let noise = Noise { sigma: 0.5, source: NoiseSource::Given, samples: 0 };
        let c = check("shot", "incident", "1", noise, &x, &r);
        assert!((c.rms - 3.4_f64.sqrt()).abs() < 1e-12);
        assert!((c.ratio - 2.0 * 3.4_f64.sqrt()).abs() < 1e-12);
        assert_eq!(c.worst, (0.6, 0.69));
        assert!(!c.explained());
    }

    #[test]
    fn white_residuals_at_their_noise_pass_the_chi_square_and_a_fifth_more_fails() {
        // Two records of 2 000 Gaussian samples, σ given: χ² is within 3 spreads of N − p for
        // the noise itself (measured −0.6) and 1.21 N, +8 spreads of √(2 (N − p)) = 89, for
        // residuals 1.1 × as wide (measured +8.0).
        let mut rng = crate::signal::synthetic::Gaussian::new(3);
        let x: Vec<f64> = (0..2000).map(|i| i as f64).collect();
        let noise = Noise { sigma: 1.0, source: NoiseSource::Given, samples: 0 };
        let record = |width: f64, rng: &mut crate::signal::synthetic::Gaussian| {
            let r: Vec<f64> = (0..2000).map(|_| width * rng.sample()).collect();
            check("shot", "incident", "1", noise, &x, &r)
        };
        let white = [record(1.0, &mut rng), record(1.0, &mut rng)];
        let chi = ChiSquare::of(&white, 5);
        assert!(chi.consistent() && chi.spreads().abs() < 3.0, "{chi:?}");
        assert!((chi.spread - (2.0 * 3995.0_f64).sqrt()).abs() < 1e-9);
        let wide = [record(1.1, &mut rng), record(1.1, &mut rng)];
        let chi = ChiSquare::of(&wide, 5);
        assert!(!chi.consistent(), "{chi:?}");
    }

    #[test]
    fn an_estimated_noise_widens_the_spread_by_its_own_error() {
        // One record of 1 000 samples whose noise came from 400 baseline samples:
        // δ = 1.4/20 = 0.07, spread² = 2 (1000 − 1) + (2 · 1000 · 0.07)².
        let x: Vec<f64> = (0..1000).map(|i| i as f64).collect();
        let noise = Noise { sigma: 1.0, source: NoiseSource::Baseline, samples: 400 };
        let c = check("shot", "incident", "1", noise, &x, &vec![1.0; 1000]);
        let chi = ChiSquare::of(&[c], 1);
        let expected = (2.0 * 999.0 + (2000.0 * 0.07_f64).powi(2)).sqrt();
        assert!((chi.spread / expected - 1.0).abs() < 1e-12, "{chi:?}");
        assert_eq!((chi.value, chi.expected), (1000.0, 999.0));
    }
}
