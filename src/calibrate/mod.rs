//! Calibration of the J2 hardening law (Eq. 10) to a measured stress–strain curve (section 3.3,
//! Fig. 5d): least squares against the homogeneous uniaxial driver of the law the solver runs,
//! minimised with argmin's L-BFGS using exact gradients from dual numbers; an `analyze` output
//! is fitted from where its specimen is in equilibrium (`equilibrium`), and a parameter that
//! ends on its range's end is named ([`stats::bound_state`]).

pub(crate) mod curve;
pub(crate) mod equilibrium;
pub(crate) mod fit;
pub mod model_fit;
pub(crate) mod objective;
pub(crate) mod stats;
pub(crate) mod stopping;

pub use curve::{
    fit_warnings, Curve, CurveKind, FitStart, TestConditions, CELSIUS_AS_KELVIN_BELOW_K,
    COLD_TEST_MARGIN_K, MIN_TEST_POINTS, STRAIN_RATE_COLUMN, TEMPERATURE_COLUMN, TEST_COLUMN,
};
pub use fit::{calibrate, calibrate_observed, fit_from, start_estimate, FitOptions, FitResult};
pub use model_fit::{fit_campaign, fit_model, ModelFit, ModelFitError, ModelFitOptions};
pub use objective::{curve_stress, ModelEvaluation, Objective, Param, MAX_FIT_PARAMETERS};
pub use stats::{bound_state, bound_state_scaled, Bound, Uncertainty};

use crate::material::{MaterialError, ParamError};
use crate::signal::TableError;

/// Why a calibration failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CalibrateError {
    /// The curve file is malformed.
    #[error(transparent)]
    Table(#[from] TableError),
    /// The strain column does not increase.
    #[error("line {line}: strain does not increase (a curve needs strictly increasing strain)")]
    NotIncreasing {
        /// 1-based file line of the first offending row.
        line: usize,
    },
    /// The curve is unusable for another reason.
    #[error("curve: {0}")]
    BadCurve(String),
    /// Fewer data points than fitted parameters (plus one).
    #[error("{points} points cannot determine {parameters} parameters (need more points than parameters)")]
    TooFewPoints {
        /// Points left after filtering.
        points: usize,
        /// Parameters to fit.
        parameters: usize,
    },
    /// An option (fit list, curve kind, start) is invalid.
    #[error("{0}")]
    BadOption(String),
    /// The base or fitted material is out of range.
    #[error(transparent)]
    Material(#[from] ParamError),
    /// The uniaxial driver failed.
    #[error("uniaxial driver: {0}")]
    Driver(#[from] MaterialError),
    /// L-BFGS stopped before reaching a stationary point.
    #[error("fit did not converge after {iterations} iterations ({reason})")]
    NotConverged {
        /// Iterations spent.
        iterations: u64,
        /// Why the optimiser stopped.
        reason: String,
    },
    /// The optimiser failed.
    #[error("optimiser: {0}")]
    Optimizer(String),
}
