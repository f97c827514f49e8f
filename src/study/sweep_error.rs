//! The error of a bad sweep axis or range sugar in a study file.

use super::OverrideError;
use serde_json::Value;

/// Most values a range may produce (guards against a step of 1e-300).
pub const MAX_SWEEP_VALUES: usize = 10_000;

/// A sweep axis that cannot be swept: its values, its range sugar, or its place among the axes.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// A path is swept twice.
    #[error("sweep axis `{path}` is given twice")]
    Twice {
        /// The dotted case path.
        path: String,
    },
    /// Axes of different lengths in zip mode.
    #[error("mode = \"zip\" needs axes of equal length, but `{first}` has {first_values} values and `{other}` has {other_values}")]
    ZipLengths {
        /// The first axis.
        first: String,
        /// Its number of values.
        first_values: usize,
        /// The first axis of another length.
        other: String,
        /// Its number of values.
        other_values: usize,
    },
    /// An axis without values.
    #[error("sweep axis `{path}` is empty: give at least one value")]
    Empty {
        /// The dotted case path.
        path: String,
    },
    /// A value of an axis that does not fit the case.
    #[error("sweep axis `{path}`, value {value}: {source}")]
    Value {
        /// The dotted case path.
        path: String,
        /// The value.
        value: Value,
        /// Why it does not fit.
        source: Box<OverrideError>,
    },
    /// An axis whose range sugar is bad.
    #[error("sweep axis `{path}`: {source}")]
    Range {
        /// The dotted case path.
        path: String,
        /// What is wrong with the range.
        source: Box<SweepError>,
    },
    /// `linspace` given with `start`, `stop` or `step`.
    #[error("`linspace` cannot be combined with start/stop/step")]
    LinspaceCombined,
    /// `linspace` is not `[first, last, n]` with n >= 1.
    #[error("linspace must be [first, last, n], got {spec}")]
    LinspaceShape {
        /// The value given.
        spec: Value,
    },
    /// `linspace` asks for more than [`MAX_SWEEP_VALUES`] values.
    #[error("linspace asks for {count} values, at most {MAX_SWEEP_VALUES}")]
    LinspaceCount {
        /// The values asked for.
        count: usize,
    },
    /// A range without one of `start`, `stop`, `step`.
    #[error("range needs `{key}` (start, stop, step)")]
    RangeKey {
        /// The missing key.
        key: &'static str,
    },
    /// A range whose step is not positive or whose stop is below its start.
    #[error("range needs step > 0 and stop >= start, got {start}, {stop}, {step}")]
    RangeOrder {
        /// The start.
        start: f64,
        /// The stop.
        stop: f64,
        /// The step.
        step: f64,
    },
    /// A range of more than [`MAX_SWEEP_VALUES`] values.
    #[error("range gives {count} values, at most {MAX_SWEEP_VALUES}")]
    RangeCount {
        /// The values the range gives.
        count: f64,
    },
    /// A bound or step that is not a finite number.
    #[error("{value} is not a finite number")]
    NotANumber {
        /// The value given.
        value: Value,
    },
}
