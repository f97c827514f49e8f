//! The range of plastic strain, strain rate and temperature a law was fitted over: computed
//! from the curves of a fit, written into fit.toml as one comment line, read back from it.

use crate::calibrate::Curve;
use crate::material::{uniaxial_curve, MaterialParams};

/// The start of the comment line of fit.toml that holds the range.
pub const RANGE_COMMENT: &str = "# fitted range:";

/// What a law was fitted over.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FittedRange {
    /// The largest equivalent plastic strain the fitted curves reach (their smallest is 0).
    pub plastic_strain: Option<f64>,
    /// The distinct strain rates of the curves, ascending, 1/s.
    pub strain_rates: Vec<f64>,
    /// The distinct initial temperatures of the curves, ascending, K.
    pub temperatures: Vec<f64>,
}

/// `values` sorted, without repeats.
fn distinct(mut values: Vec<f64>) -> Vec<f64> {
    values.retain(|v| v.is_finite());
    values.sort_by(f64::total_cmp);
    values.dedup();
    values
}

/// A list of numbers as written in the comment.
fn listed(values: &[f64]) -> String {
    values.iter().map(|v| format!("{v}")).collect::<Vec<_>>().join(", ")
}

impl FittedRange {
    /// The range of `curves` fitted with `material`: the plastic strain the fitted law reaches
    /// at each curve's last strain (through the uniaxial driver), the curves' rates and
    /// temperatures.
    pub fn of_curves(curves: &[Curve], material: &MaterialParams) -> FittedRange {
        let law = material.principal_law().ok();
        let reached = |curve: &Curve| {
            let last = *curve.strains_eng().last()?;
            let loading = curve.loading(material).ok()?;
            let points = uniaxial_curve(law.as_ref()?, &[last], &loading).ok()?;
            points.last().map(|p| p.plastic_strain)
        };
        let plastic_strain = curves
            .iter()
            .filter_map(reached)
            .fold(None, |m: Option<f64>, a| Some(m.map_or(a, |m| m.max(a))));
        FittedRange {
            plastic_strain,
            strain_rates: distinct(curves.iter().filter_map(|c| c.strain_rate).collect()),
            temperatures: distinct(
                curves
                    .iter()
                    .map(|c| c.temperature.unwrap_or(material.initial_temperature))
                    .collect(),
            ),
        }
    }

    /// The range as a sentence for a card's header.
    pub fn describe(&self) -> String {
        let strain =
            self.plastic_strain.map_or("not recorded".to_string(), |a| format!("0 to {a:.4}"));
        let list = |v: &[f64], unit: &str| {
            if v.is_empty() {
                "not recorded".to_string()
            } else {
                format!("{} {unit}", listed(v))
            }
        };
        format!(
            "plastic strain {strain}; strain rates {}; temperatures {}",
            list(&self.strain_rates, "1/s"),
            list(&self.temperatures, "K")
        )
    }

    /// The comment line of fit.toml (with its newline).
    pub fn comment(&self) -> String {
        let mut parts = Vec::new();
        if let Some(a) = self.plastic_strain {
            parts.push(format!("plastic_strain 0 to {a}"));
        }
        if !self.strain_rates.is_empty() {
            parts.push(format!("strain_rate_1_s {}", listed(&self.strain_rates)));
        }
        if !self.temperatures.is_empty() {
            parts.push(format!("temperature_K {}", listed(&self.temperatures)));
        }
        format!("{RANGE_COMMENT} {}\n", parts.join("; "))
    }

    /// The range in the comment line of a fit.toml's `text`; `Ok(None)` without one, an
    /// error naming the line if it cannot be read.
    pub fn from_comment(text: &str) -> Result<Option<FittedRange>, RangeCommentError> {
        let Some((n, line)) =
            text.lines().enumerate().find(|(_, l)| l.trim_start().starts_with(RANGE_COMMENT))
        else {
            return Ok(None);
        };
        let bad = |problem| RangeCommentError { line: n + 1, text: line.trim().into(), problem };
        let numbers = |list: &str| -> Result<Vec<f64>, RangeCommentError> {
            list.split(',')
                .map(|v| {
                    let v = v.trim();
                    v.parse::<f64>().map_err(|_| bad(RangeProblem::NotANumber(v.into())))
                })
                .collect()
        };
        let mut range = FittedRange::default();
        let body = line.trim_start()[RANGE_COMMENT.len()..].trim();
        for part in body.split(';').map(str::trim).filter(|p| !p.is_empty()) {
            let (key, value) = part.split_once(' ').ok_or_else(|| bad(RangeProblem::NoValues))?;
            match key {
                "plastic_strain" => {
                    let max = value
                        .trim()
                        .strip_prefix("0 to ")
                        .ok_or_else(|| bad(RangeProblem::PlasticStrainForm))?;
                    range.plastic_strain = numbers(max)?.first().copied();
                }
                "strain_rate_1_s" => range.strain_rates = distinct(numbers(value)?),
                "temperature_K" => range.temperatures = distinct(numbers(value)?),
                other => return Err(bad(RangeProblem::UnknownPart(other.into()))),
            }
        }
        Ok(Some(range))
    }
}

/// A fitted-range comment line that cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {problem} in `{text}`")]
pub struct RangeCommentError {
    /// 1-based line of the comment.
    pub line: usize,
    /// The comment line, trimmed.
    pub text: String,
    /// What is wrong with it.
    pub problem: RangeProblem,
}

/// What is wrong with a fitted-range comment.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RangeProblem {
    /// A value that is not a number.
    #[error("`{0}` is not a number")]
    NotANumber(String),
    /// A part with a name and no values.
    #[error("a part without values")]
    NoValues,
    /// A plastic-strain part not of the form `0 to MAX`.
    #[error("expected `plastic_strain 0 to MAX`")]
    PlasticStrainForm,
    /// A part of another name.
    #[error("unknown part `{0}`")]
    UnknownPart(String),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_comment_reads_back_as_written() {
        let range = FittedRange {
            plastic_strain: Some(0.3512),
            strain_rates: vec![1000.0, 2661.9],
            temperatures: vec![293.15],
        };
        let text = format!("# header\n{}[material]\n", range.comment());
        assert_eq!(FittedRange::from_comment(&text), Ok(Some(range)));
        assert_eq!(FittedRange::from_comment("[material]\n"), Ok(None));
        let e = FittedRange::from_comment("x\n# fitted range: strain_rate_1_s 1e3, fast\n");
        let e = e.expect_err("`fast` is not a number");
        assert_eq!((e.line, e.problem), (2, RangeProblem::NotANumber("fast".into())));
    }
}
