//! What a fit warns about (not refuses) in its tests: several rates or temperatures the base
//! law cannot tell apart, a temperature that looks like °C, a test colder than Johnson–Cook
//! softening can represent.

use crate::material::{MaterialParams, RateLaw, ThermalLaw};
use crate::output::number::readable;

use super::Curve;

/// A test temperature below this looks like °C written as K, K: no SHPB or quasi-static test
/// runs colder than liquid nitrogen (77 K), and 20–30 "K" is a room temperature in °C.
pub const CELSIUS_AS_KELVIN_BELOW_K: f64 = 77.0;
/// How far below `material.reference_temperature` a test may start before a fit with
/// Johnson–Cook softening warns, K (the softening is 1 at and below T_ref: the law cannot make
/// a colder test stronger).
pub const COLD_TEST_MARGIN_K: f64 = 150.0;
/// Strain rates (temperatures) of the tests differ when the largest exceeds the smallest by
/// this factor (this many K).
const DISTINCT_RATES: f64 = 1.1;
const DISTINCT_TEMPERATURES_K: f64 = 10.0;

/// What a fit warns about in its tests: a name, the strain rate (1/s, where given) and the
/// initial temperature (K).
#[derive(Clone, Debug, PartialEq)]
pub struct TestConditions {
    /// The test, for the message.
    pub name: String,
    /// Its strain rate, 1/s.
    pub strain_rate: Option<f64>,
    /// Its initial temperature, K.
    pub temperature: f64,
}

impl Curve {
    /// This curve's conditions for [`fit_warnings`], its temperature defaulting to `base`'s
    /// `initial_temperature`.
    pub fn test_conditions(&self, name: &str, base: &MaterialParams) -> TestConditions {
        TestConditions {
            name: name.to_string(),
            strain_rate: self.strain_rate,
            temperature: self.temperature.unwrap_or(base.initial_temperature),
        }
    }
}

/// Warnings (not refusals) about tests a fit over the base law `base` takes but may misread:
/// tests at several strain rates without a rate law, or at several temperatures without a
/// thermal law (each fitted as the same test); a temperature that looks like °C written as K;
/// with thermal softening, a test more than [`COLD_TEST_MARGIN_K`] below the reference
/// temperature.
pub fn fit_warnings(tests: &[TestConditions], base: &MaterialParams) -> Vec<String> {
    let mut warnings = Vec::new();
    let spread = |values: &[f64]| {
        let min = values.iter().copied().fold(f64::INFINITY, f64::min);
        (min, values.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    };
    let rates: Vec<f64> = tests.iter().filter_map(|t| t.strain_rate).collect();
    let (slow, fast) = spread(&rates);
    if base.plasticity && base.rate_law == RateLaw::None && fast > DISTINCT_RATES * slow {
        warnings.push(format!(
            "the tests span strain rates from {} to {}, but the base material has no rate law (material.rate_law = \"none\"): they are fitted as one rate-independent law; give --material with a rate_law to fit the rate effect",
            readable(slow, "1/s"),
            readable(fast, "1/s")
        ));
    }
    let temperatures: Vec<f64> = tests.iter().map(|t| t.temperature).collect();
    let (cold, hot) = spread(&temperatures);
    let thermal = base.thermal_law == ThermalLaw::JohnsonCook;
    if base.plasticity && !thermal && hot > cold + DISTINCT_TEMPERATURES_K {
        warnings.push(format!(
            "the tests start at temperatures from {} to {}, but the base material has no thermal law (material.thermal_law = \"none\"): they are fitted as one law",
            readable(cold, "K"),
            readable(hot, "K")
        ));
    }
    for t in tests {
        if t.temperature < CELSIUS_AS_KELVIN_BELOW_K {
            warnings.push(format!(
                "{} starts at {}, colder than liquid nitrogen: °C written as K? (add 273.15)",
                t.name,
                readable(t.temperature, "K")
            ));
        } else if thermal && t.temperature < base.reference_temperature - COLD_TEST_MARGIN_K {
            warnings.push(format!(
                "{} starts at {}, {} below material.reference_temperature = {}: Johnson–Cook softening is 1 at and below it, so the law cannot make this colder test stronger; a reference_temperature at or below the coldest test fits it",
                t.name,
                readable(t.temperature, "K"),
                readable(base.reference_temperature - t.temperature, "K"),
                readable(base.reference_temperature, "K")
            ));
        }
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fits_warn_about_cold_tests_with_thermal_softening_only() {
        let test = |name: &str, t: f64| TestConditions {
            name: name.into(),
            strain_rate: Some(1e3),
            temperature: t,
        };
        let mut base =
            MaterialParams { thermal_law: ThermalLaw::JohnsonCook, ..Default::default() };
        // T_ref = 673.15 K: 293 K is 380 K below it, 600 K within the 150 K margin.
        let warnings = fit_warnings(&[test("cold", 293.0), test("warm", 600.0)], &base);
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(warnings[0].starts_with("cold starts at 293 K, 380.1 K below"), "{warnings:?}");
        base.reference_temperature = 293.0;
        assert!(fit_warnings(&[test("cold", 293.0), test("warm", 600.0)], &base).is_empty());
        // Without a thermal law the two temperatures are one law: said once.
        base.thermal_law = ThermalLaw::None;
        let warnings = fit_warnings(&[test("cold", 293.0), test("warm", 600.0)], &base);
        assert!(warnings.len() == 1 && warnings[0].contains("no thermal law"), "{warnings:?}");
    }
}
