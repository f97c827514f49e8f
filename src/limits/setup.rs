//! Physical ranges of the rig in an `analyze --setup` file (and of the rig tables of a case
//! file), SI units.

use super::{Range, SPECIMEN_DIAMETER, SPECIMEN_HEIGHT};

/// Bar Young's modulus.
pub const BAR_YOUNGS_MODULUS: Range = Range::closed(
    "bars.youngs_modulus",
    "Pa",
    1e8,
    1e13,
    "polymer bars (~3 GPa) to tungsten carbide (~7e11 Pa)",
);
/// Bar density.
pub const BAR_DENSITY: Range = Range::closed(
    "bars.density",
    "kg/m³",
    100.0,
    3e4,
    "the same range as material.density; g/cm³ is 1000 × too small",
);
/// Measured bar wave speed c0 (replaces √(E/ρ)).
pub const BAR_WAVE_SPEED: Range = Range::closed(
    "bars.wave_speed",
    "m/s",
    100.0,
    2e4,
    "soft polymer bars (~1000 m/s) to beryllium (12 900 m/s); km/s is 1000 × too small",
);
/// Bar diameter.
pub const BAR_DIAMETER: Range = Range::closed(
    "bars.diameter",
    "m",
    1e-4,
    1.0,
    "miniature bars to the largest rigs; mm is 1000 × too large",
);
/// Bar length.
pub const BAR_LENGTH: Range =
    Range::closed("bars.length", "m", 1e-2, 100.0, "a few cm to the longest rigs");
/// Length of the incident bar, when it differs from `bars.length`.
pub const BAR_INCIDENT_LENGTH: Range = Range { key: "bars.incident_length", ..BAR_LENGTH };
/// Length of the transmitter bar, when it differs from `bars.length`.
pub const BAR_TRANSMITTED_LENGTH: Range = Range { key: "bars.transmitted_length", ..BAR_LENGTH };
/// Impact velocity of the striker (bar-loaded runs).
pub const STRIKER_VELOCITY: Range = Range {
    key: "striker.velocity",
    unit: "m/s",
    min: 0.0,
    min_open: true,
    max: 100.0,
    max_open: false,
    why: "a steel bar yields near 50 m/s (stress ρ c0 v / 2)",
};
/// Length of the striker (its pulse must also be shorter than the incident gauge's round trip).
pub const STRIKER_LENGTH: Range = Range::closed(
    "striker.length",
    "m",
    1e-3,
    100.0,
    "a few mm to the longest rigs; its pulse (2 L / c, or a staircase of such steps for a striker of higher impedance than the bars) must also end before its reflection reaches the incident gauge",
);
/// Rise time of the incident pulse (also at most the striker's pulse 2 L / c).
pub const RISE_TIME: Range = Range::closed(
    "striker.rise_time",
    "s",
    0.0,
    1e-2,
    "none to a very soft pulse shaper, and at most the striker's pulse 2 L / c",
);
/// Young's modulus of a striker of its own material.
pub const STRIKER_YOUNGS_MODULUS: Range =
    Range { key: "striker.youngs_modulus", ..BAR_YOUNGS_MODULUS };
/// Density of a striker of its own material.
pub const STRIKER_DENSITY: Range = Range { key: "striker.density", ..BAR_DENSITY };
/// Measured wave speed of the striker.
pub const STRIKER_WAVE_SPEED: Range = Range { key: "striker.wave_speed", ..BAR_WAVE_SPEED };
/// Diameter of a striker of its own diameter.
pub const STRIKER_DIAMETER: Range = Range { key: "striker.diameter", ..BAR_DIAMETER };
/// Sample interval of the virtual gauges of a bar-loaded run.
pub const SAMPLE_INTERVAL: Range =
    Range::closed("gauges.sample_interval", "s", 1e-9, 1e-5, "a 1 GHz to a 100 kHz recorder");
/// Specimen diameter in a setup file.
pub const SETUP_SPECIMEN_DIAMETER: Range = Range { key: "specimen.diameter", ..SPECIMEN_DIAMETER };
/// Specimen length in a setup file.
pub const SETUP_SPECIMEN_LENGTH: Range = Range { key: "specimen.length", ..SPECIMEN_HEIGHT };
/// Gauge factor k of a strain gauge.
pub const GAUGE_FACTOR: Range = Range {
    key: "gauges.gauge_factor",
    unit: "1",
    min: 0.0,
    min_open: true,
    max: 1000.0,
    max_open: false,
    why: "foil gauges ~2, semiconductor gauges up to ~200",
};
/// Bridge excitation voltage.
pub const EXCITATION: Range = Range {
    key: "gauges.excitation",
    unit: "V",
    min: 0.0,
    min_open: true,
    max: 1000.0,
    max_open: false,
    why: "bridges run at 1–30 V",
};

/// Distance of a gauge from the specimen face (also shorter than `bars.length`).
pub const GAUGE_DISTANCE: Range = Range {
    key: "gauges.incident_distance, gauges.transmitted_distance",
    unit: "m",
    min: 0.0,
    min_open: true,
    max: 100.0,
    max_open: false,
    why: "a gauge sits on its bar, so it must also be shorter than bars.length",
};
/// Poisson's ratio of the bars (for the dispersion correction).
pub const BAR_POISSON_RATIO: Range = Range {
    key: "bars.poisson_ratio",
    unit: "1",
    min: 0.0,
    min_open: true,
    max: 0.5,
    max_open: true,
    why: "an isotropic elastic bar: steel ~0.29, aluminium ~0.33, PMMA ~0.35",
};
/// Pulse detection threshold, a fraction of the peak.
pub const PULSE_THRESHOLD: Range = Range {
    key: "pulse.threshold",
    unit: "1",
    min: 0.0,
    min_open: true,
    max: 1.0,
    max_open: true,
    why: "a fraction of the signal's peak magnitude",
};

/// The physical ranges of an `analyze --setup` file (and of the rig tables of a case file),
/// in the order of docs/limits.md.
pub const SETUP_RANGES: [Range; 22] = [
    BAR_YOUNGS_MODULUS,
    BAR_DENSITY,
    BAR_WAVE_SPEED,
    BAR_DIAMETER,
    BAR_LENGTH,
    BAR_INCIDENT_LENGTH,
    BAR_TRANSMITTED_LENGTH,
    BAR_POISSON_RATIO,
    SETUP_SPECIMEN_DIAMETER,
    SETUP_SPECIMEN_LENGTH,
    GAUGE_FACTOR,
    EXCITATION,
    GAUGE_DISTANCE,
    PULSE_THRESHOLD,
    STRIKER_VELOCITY,
    STRIKER_LENGTH,
    RISE_TIME,
    STRIKER_YOUNGS_MODULUS,
    STRIKER_DENSITY,
    STRIKER_WAVE_SPEED,
    STRIKER_DIAMETER,
    SAMPLE_INTERVAL,
];
