//! The measured stress–strain curve to fit (compression positive, SI units): its measures and
//! conditions ([`Curve`]), read from a table (the accepted columns, the loading branch, unit
//! mistakes refused), and what a fit warns about in its tests ([`fit_warnings`]).

use crate::limits;
use crate::material::{MaterialParams, RateLaw, RateMeasure, ThermalLaw, UniaxialLoading};
use crate::output::number::readable;

use super::equilibrium::EquilibriumStart;
use super::CalibrateError;

mod read;
mod warnings;

pub use warnings::{fit_warnings, TestConditions, CELSIUS_AS_KELVIN_BELOW_K, COLD_TEST_MARGIN_K};

/// Which measures a curve is given in; the driver's matching pair is fitted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum CurveKind {
    /// True (logarithmic) strain and true (Cauchy) stress.
    #[default]
    True,
    /// Engineering strain and engineering (nominal) stress.
    Engineering,
}

impl std::str::FromStr for CurveKind {
    type Err = CalibrateError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "true" => Ok(Self::True),
            "engineering" | "eng" => Ok(Self::Engineering),
            other => Err(CalibrateError::BadOption(format!(
                "curve kind `{other}`: use `true` or `engineering`"
            ))),
        }
    }
}

/// Column of a curve table with each row's strain rate, 1/s (groups the rows into curves).
pub const STRAIN_RATE_COLUMN: &str = "strain_rate_1_s";
/// Column of a curve table with each row's test temperature at the start of the test, K
/// (groups the rows into curves). Not `temperature_K`: that is the current temperature of a
/// `curve` output, which a curve file may carry along.
pub const TEMPERATURE_COLUMN: &str = "initial_temperature_K";
/// Text column of a test campaign's combined table (`analyze DIR_OR_GLOB`): the test each row
/// belongs to; every test is one curve.
pub const TEST_COLUMN: &str = "test";
/// Fewest points a test of a campaign table must leave for the fit (after the loading branch
/// and `--from-strain`): fewer cannot show a curve's shape, and most likely mean a test that
/// failed to record or a `--from-strain` beyond it.
pub const MIN_TEST_POINTS: usize = 3;

/// A stress–strain curve with strictly increasing strain, measured at a constant strain rate
/// and an initial temperature (each optional).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Which measures `strain` and `stress` are.
    pub kind: CurveKind,
    /// Strain (true or engineering per `kind`), compression positive, increasing.
    pub strain: Vec<f64>,
    /// Stress, Pa, compression positive.
    pub stress: Vec<f64>,
    /// The constant strain rate of the test in the measure `rate_measure`, 1/s (> 0);
    /// `None`: not given (only for a rate-independent law).
    pub strain_rate: Option<f64>,
    /// Which strain `strain_rate` refers to: true for given rates, engineering for the
    /// measured rate of an `analyze` time series (bars at a constant velocity difference).
    pub rate_measure: RateMeasure,
    /// The specimen's temperature at the start of the test, K (> 0); `None`: the base
    /// material's `initial_temperature`.
    pub temperature: Option<f64>,
    /// Where the fitted part of an `analyze` output starts by default (the specimen in
    /// equilibrium); `None` for a curve read from a given strain on.
    pub equilibrium: Option<EquilibriumStart>,
}

/// Where the fitted part of a curve starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FitStart {
    /// From this strain on (`--from-strain`; 0: every point of the loading branch).
    Strain(f64),
    /// An `analyze` output (a time series with an `equilibrium_ratio` column) from where its
    /// specimen is in equilibrium (`super::equilibrium`); any other curve from its start.
    Equilibrium,
}

impl Curve {
    /// A curve from its columns; the strain must increase strictly and be below the
    /// material's limit (engineering strain < 1), and some stress must be positive. At most
    /// [`limits::MAX_CURVE_POINTS`] points.
    pub fn new(
        kind: CurveKind,
        strain: Vec<f64>,
        stress: Vec<f64>,
    ) -> Result<Self, CalibrateError> {
        if strain.len() != stress.len() {
            return Err(CalibrateError::BadCurve("strain and stress differ in length".into()));
        }
        if strain.len() > limits::MAX_CURVE_POINTS {
            return Err(CalibrateError::BadCurve(format!(
                "{} points exceed the limit of {} (docs/limits.md); thin the curve out",
                strain.len(),
                limits::MAX_CURVE_POINTS
            )));
        }
        let values = strain.iter().chain(&stress);
        if values.clone().any(|v| !v.is_finite()) {
            return Err(CalibrateError::BadCurve("a strain or stress is not finite".into()));
        }
        if let Some(row) = strain.windows(2).position(|w| w[1] <= w[0]) {
            let point = row + 2;
            return Err(CalibrateError::BadCurve(format!(
                "strain does not increase at point {point}"
            )));
        }
        if !stress.iter().any(|s| *s > 0.0) {
            return Err(CalibrateError::BadCurve(
                "no positive stress: the curve must be given compression positive".into(),
            ));
        }
        if kind == CurveKind::Engineering && strain.iter().any(|e| *e >= 1.0) {
            return Err(CalibrateError::BadCurve("engineering strain must stay below 1".into()));
        }
        Ok(Self {
            kind,
            strain,
            stress,
            strain_rate: None,
            rate_measure: RateMeasure::True,
            temperature: None,
            equilibrium: None,
        })
    }

    /// The same curve measured at the strain rate `strain_rate` (1/s, in
    /// [`limits::CURVE_STRAIN_RATE`]) and the initial temperature `temperature` (K, in
    /// [`limits::INITIAL_TEMPERATURE`]), where given.
    pub fn at(
        self,
        strain_rate: Option<f64>,
        temperature: Option<f64>,
    ) -> Result<Self, CalibrateError> {
        let conditions = [
            (strain_rate, "strain rate", &limits::CURVE_STRAIN_RATE),
            (temperature, "temperature", &limits::INITIAL_TEMPERATURE),
        ];
        for (value, what, range) in conditions {
            let Some(v) = value else { continue };
            let allowed = if !(v.is_finite() && v > 0.0) {
                "must be finite and > 0".to_string()
            } else if !range.contains(v) {
                range.allowed()
            } else {
                continue;
            };
            return Err(CalibrateError::BadCurve(format!(
                "{what} {} {}: {allowed}",
                limits::number(v),
                range.unit
            )));
        }
        Ok(Self { strain_rate, temperature, ..self })
    }

    /// How the uniaxial driver loads this curve for the base material `base`: its strain rate
    /// and its temperature (or the base's `initial_temperature`). Bad input if the base's
    /// rate law needs a rate the curve lacks, or if the curve starts at or above the base's
    /// melting temperature with thermal softening.
    pub fn loading(&self, base: &MaterialParams) -> Result<UniaxialLoading, CalibrateError> {
        let temperature = self.temperature.unwrap_or(base.initial_temperature);
        if base.rate_law != RateLaw::None && self.strain_rate.is_none() {
            return Err(CalibrateError::BadCurve(format!(
                "{} has no strain rate, which the base material's rate_law needs: give FILE@RATE or a `{STRAIN_RATE_COLUMN}` column",
                self.label()
            )));
        }
        if base.thermal_law == ThermalLaw::JohnsonCook && temperature >= base.melting_temperature {
            return Err(CalibrateError::BadCurve(format!(
                "{} starts at {temperature} K, at or above melting_temperature = {} K",
                self.label(),
                base.melting_temperature
            )));
        }
        Ok(UniaxialLoading {
            strain_rate: self.strain_rate,
            rate_measure: self.rate_measure,
            initial_temperature: temperature,
        })
    }

    /// `the curve at 1 000 1/s and 673.2 K` (as far as given), for messages.
    pub fn label(&self) -> String {
        match self.conditions() {
            Some(conditions) => format!("the curve at {conditions}"),
            None => "the curve".to_string(),
        }
    }

    /// `1 000 1/s and 673.2 K` (as far as given; 4 significant digits), for plots; `None`
    /// without either.
    pub fn conditions(&self) -> Option<String> {
        let rate = self.strain_rate.map(|r| readable(r, "1/s"));
        let temperature = self.temperature.map(|t| readable(t, "K"));
        match (rate, temperature) {
            (Some(r), Some(t)) => Some(format!("{r} and {t}")),
            (r, t) => r.or(t),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.strain.len()
    }

    /// True if the curve has no points.
    pub fn is_empty(&self) -> bool {
        self.strain.is_empty()
    }

    /// The engineering strains at which the uniaxial driver is evaluated.
    pub fn strains_eng(&self) -> Vec<f64> {
        match self.kind {
            CurveKind::Engineering => self.strain.clone(),
            CurveKind::True => self.strain.iter().map(|e| 1.0 - (-e).exp()).collect(),
        }
    }
}
