//! Whether the fitted model explains the records: the RMS residual of every shot's signal and
//! of every curve against the record's noise level. A model that explains a record leaves a
//! residual at its noise (ratio near 1); above [`EXPLAINED_RATIO`] × the noise it does not, and
//! the check names the part of the record where it fails worst.

use super::campaign::{Campaign, Noise, Prepared};
use super::evaluate::Evaluated;
use super::noise::NoiseSource;

/// An RMS residual above this multiple of a record's noise means the model cannot explain it.
pub const EXPLAINED_RATIO: f64 = 3.0;
/// A record's window is cut into this many equal parts to find where the fit is worst.
pub const PARTS: usize = 10;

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

/// The checks of every record of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    /// One per shot and signal, then one per curve.
    pub checks: Vec<RecordCheck>,
}

impl Verdict {
    /// The checks of the model `fit` against `campaign`'s records.
    pub fn new(campaign: &Campaign, prepared: &Prepared, fit: &Evaluated) -> Self {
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
        Self { checks }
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
        let noise = Noise { sigma: 0.5, source: NoiseSource::Given };
        let c = check("shot", "incident", "1", noise, &x, &r);
        assert!((c.rms - 3.4_f64.sqrt()).abs() < 1e-12);
        assert!((c.ratio - 2.0 * 3.4_f64.sqrt()).abs() < 1e-12);
        assert_eq!(c.worst, (0.6, 0.69));
        assert!(!c.explained());
    }
}
