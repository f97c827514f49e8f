//! Physical ranges of command-line options (`calibrate --model`, `export`, `curve`,
//! `fe-reference`).

use super::{Range, CURVE_STRAIN_RATE};

/// The grading of the finite-element referee's mesh (`fe-reference --grading`).
pub const FE_GRADING: Range = Range::closed(
    "fe-reference --grading",
    "1",
    1.0,
    100.0,
    "largest over smallest element: 1 is uniform; beyond 100 the elements near the axis are long slivers",
);

/// Finite-difference step of a model fit (`calibrate --model --fd-step`) in its coordinates:
/// relative for the hardening parameters, 0.1 × it for μ.
pub const FD_STEP: Range = Range {
    key: "calibrate --model --fd-step",
    unit: "1",
    min: 0.0,
    min_open: true,
    max: 0.1,
    max_open: false,
    why: "a relative step; beyond 10 % a difference no longer measures the slope",
};

/// The largest equivalent plastic strain of an exported hardening table
/// (`export --max-plastic-strain`).
pub const EXPORT_MAX_PLASTIC_STRAIN: Range = Range {
    key: "export --max-plastic-strain",
    unit: "1",
    min: 0.0,
    min_open: true,
    max: 10.0,
    max_open: false,
    why: "a table needs a plastic range; beyond 10 no test has strained a metal",
};

/// An equivalent plastic strain rate an exported card is tabulated at (`export --rates`).
pub const EXPORT_STRAIN_RATE: Range =
    Range::closed("export --rates", "1/s", 0.0, 1e8, "quasi-static to plate impact");

/// A temperature an exported card is tabulated at (`export --temperatures`); it must also be
/// below the material's melting temperature.
pub const EXPORT_TEMPERATURE: Range = Range {
    key: "export --temperatures",
    unit: "K",
    min: 0.0,
    min_open: true,
    max: 1e4,
    max_open: false,
    why: "above absolute zero, below the melting temperature of every metal",
};

/// The ranges of command-line options, in the order of docs/limits.md.
pub const OPTION_RANGES: [Range; 5] =
    [FD_STEP, EXPORT_MAX_PLASTIC_STRAIN, EXPORT_STRAIN_RATE, EXPORT_TEMPERATURE, CURVE_STRAIN_RATE];

/// The ranges of the finite-element referee's flags (`fe-reference`).
pub const FE_RANGES: [Range; 1] = [FE_GRADING];
