//! The noise of a measured record, for weighting its residuals and for the verdict.
//!
//! The estimator is the median absolute deviation of the second differences,
//! `σ = 1.4826 · MAD(d) / √6` with `d_i = y_{i+1} − 2 y_i + y_{i−1}`: for white noise of standard
//! deviation σ, `d` has standard deviation `√6 σ`, and 1.4826 turns a MAD into a standard
//! deviation for Gaussian noise. Second differences remove an offset and a slope, so a gauge's
//! bias or drift does not count as noise, and the median ignores the few samples where the
//! signal itself bends.
//!
//! Where the record has a baseline — at least [`MIN_BASELINE_SAMPLES`] samples before the
//! signal first reaches [`super::target::ONSET_FRACTION`] of its peak — the estimate is taken
//! there; otherwise over the whole record, where a smooth signal adds its curvature
//! (`y'' Δt²`, small when the record is densely sampled). Either way it is at least
//! [`NOISE_FLOOR`] × the peak, so a noise-free record still has a finite scale.

use super::target::ONSET_FRACTION;

/// Fewest pre-onset samples that count as a baseline.
pub const MIN_BASELINE_SAMPLES: usize = 16;
/// Smallest noise an estimate gives, as a fraction of the record's peak |value|: the
/// resolution of a 14-bit digitiser spanning the peak (1/16 384 = 6e-5), rounded up. No measured
/// record resolves less, and a record made by a model is judged at that resolution too.
pub const NOISE_FLOOR: f64 = 1e-4;

/// Relative standard error of an estimate from `m` samples, times `√m`: measured by simulation
/// (4 000 records of white Gaussian noise each at 100, 400 and 1 600 samples: 1.39–1.41), between
/// a MAD's 1.17 for independent samples and the 1.63 the second differences' correlation
/// (−2/3 at lag 1, 1/6 at lag 2) would give if it carried over to their absolute values whole.
pub const ESTIMATE_ERROR: f64 = 1.4;

/// A record's noise level, in its unit, and where it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noise {
    /// Standard deviation, in the record's unit.
    pub sigma: f64,
    /// Where it came from.
    pub source: NoiseSource,
    /// Samples of the record the estimate used (0 if given or the floor).
    pub samples: usize,
}

impl Noise {
    /// Relative standard error of `sigma`: 0 if given or the floor, else
    /// [`ESTIMATE_ERROR`] / √samples.
    pub fn relative_error(&self) -> f64 {
        match self.source {
            NoiseSource::Given | NoiseSource::Floor => 0.0,
            NoiseSource::Baseline | NoiseSource::Record => {
                ESTIMATE_ERROR / (self.samples.max(1) as f64).sqrt()
            }
        }
    }
}

/// Where a record's noise level came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseSource {
    /// Given in the campaign file (`noise`).
    Given,
    /// Estimated from the samples before the signal's onset.
    Baseline,
    /// Estimated from the whole record (no baseline).
    Record,
    /// The floor ([`NOISE_FLOOR`] × peak): the record looked noise-free.
    Floor,
}

impl NoiseSource {
    /// `given`, `baseline`, `record` or `floor`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Given => "given",
            Self::Baseline => "baseline",
            Self::Record => "record",
            Self::Floor => "floor",
        }
    }
}

/// The noise level of `values` (one record, in its unit), where it came from and how many
/// samples it used.
pub fn estimate(values: &[f64]) -> Noise {
    let peak = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let onset = values.iter().position(|v| v.abs() >= ONSET_FRACTION * peak).unwrap_or(0);
    let (used, source) = if onset >= MIN_BASELINE_SAMPLES {
        (&values[..onset], NoiseSource::Baseline)
    } else {
        (values, NoiseSource::Record)
    };
    let sigma = mad_of_second_differences(used);
    let floor = NOISE_FLOOR * peak;
    if sigma > floor {
        Noise { sigma, source, samples: used.len() }
    } else {
        Noise { sigma: floor.max(f64::MIN_POSITIVE), source: NoiseSource::Floor, samples: 0 }
    }
}

/// `1.4826 · MAD(d) / √6` of the second differences `d` of `values` (0 for fewer than 3).
fn mad_of_second_differences(values: &[f64]) -> f64 {
    let mut d: Vec<f64> = values.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect();
    if d.is_empty() {
        return 0.0;
    }
    let centre = median(&mut d);
    let mut deviations: Vec<f64> = d.iter().map(|x| (x - centre).abs()).collect();
    1.4826 * median(&mut deviations) / 6f64.sqrt()
}

/// The median of `x` (reordered in place); `x` is not empty.
fn median(x: &mut [f64]) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len();
    if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::signal::synthetic::Gaussian;

    #[test]
    fn white_noise_on_a_pulse_with_an_offset_is_measured_on_its_baseline() {
        // 400 baseline samples with an offset, then a smooth pulse of height 1e-3; σ = 2e-6.
        let mut rng = Gaussian::new(7);
        let values: Vec<f64> = (0..2000)
            .map(|i| {
                let t = i as f64 / 2000.0;
                let pulse = if i < 400 { 0.0 } else { 1e-3 * (std::f64::consts::PI * t).sin() };
                3e-5 + pulse + 2e-6 * rng.sample()
            })
            .collect();
        let Noise { sigma, source, .. } = estimate(&values);
        assert_eq!(source, NoiseSource::Baseline);
        // 400 samples: the MAD's standard error is about 0.05 σ; measured 1.6 %.
        assert!((sigma / 2e-6 - 1.0).abs() < 0.15, "{sigma}");
    }

    #[test]
    fn a_record_without_baseline_is_measured_whole_and_a_clean_one_hits_the_floor() {
        let mut rng = Gaussian::new(11);
        let ramp: Vec<f64> = (0..1000).map(|i| 1.0 + i as f64 * 1e-3).collect();
        let noisy: Vec<f64> = ramp.iter().map(|v| v + 1e-3 * rng.sample()).collect();
        let Noise { sigma, source, .. } = estimate(&noisy);
        assert_eq!(source, NoiseSource::Record);
        assert!((sigma / 1e-3 - 1.0).abs() < 0.15, "{sigma}");
        let Noise { sigma, source, .. } = estimate(&ramp);
        assert_eq!(source, NoiseSource::Floor);
        assert_eq!(sigma, NOISE_FLOOR * ramp[999]);
    }

    #[test]
    fn the_estimate_s_spread_over_white_records_is_its_stated_error() {
        // 4 000 records of 400 samples: the spread of σ's estimate is ESTIMATE_ERROR / 20, which
        // 4 000 trials measure to about 1.5 % (seeds of the same simulation in numpy scatter
        // 1.5 %); measured +3.2 % (tolerance 10 %) and a mean 1.2e-3 off.
        let mut rng = Gaussian::new(5);
        let estimates: Vec<f64> = (0..4000)
            .map(|_| {
                let values: Vec<f64> = (0..400).map(|_| rng.sample()).collect();
                mad_of_second_differences(&values)
            })
            .collect();
        let mean = estimates.iter().sum::<f64>() / 4000.0;
        let var = estimates.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / 3999.0;
        let noise = Noise { sigma: mean, source: NoiseSource::Baseline, samples: 400 };
        assert!((var.sqrt() / mean / noise.relative_error() - 1.0).abs() < 0.1, "{var}");
        assert!((mean - 1.0).abs() < 0.01, "{mean}");
    }
}
