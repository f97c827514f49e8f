//! Physical ranges of the case file (`run`, `sweep`), SI units.

use super::Range;

/// Young's modulus E of the specimen material.
pub const YOUNGS_MODULUS: Range = Range::closed(
    "material.youngs_modulus",
    "Pa",
    1e6,
    1e13,
    "soft elastomers (~1 MPa) to diamond (1.2e12 Pa); a value in GPa or MPa is far below 1e6",
);
/// Poisson's ratio ν.
pub const POISSON_RATIO: Range = Range {
    key: "material.poisson_ratio",
    unit: "1",
    min: 0.0,
    min_open: false,
    max: 0.5,
    max_open: true,
    why: "cork (0) to rubber (just below 0.5); 0.5 is incompressible, which an explicit solver cannot step",
};
/// Mass density ρ.
pub const DENSITY: Range = Range::closed(
    "material.density",
    "kg/m³",
    100.0,
    3e4,
    "polymer foams (~100) to osmium (22 600); a value in g/cm³ is 1000 × too small",
);
/// Initial yield stress y0 (also below E, see [`crate::material::MaterialParams::validate`]).
pub const YIELD_STRESS: Range = Range::closed(
    "material.yield_stress",
    "Pa",
    1e3,
    1e11,
    "soft foams (kPa) to the ideal strength of metals, and below youngs_modulus; a value in MPa is 1e6 × too small",
);
/// Saturation stress y_inf of the exponential hardening.
pub const SATURATION_STRESS: Range = Range::closed(
    "material.saturation_stress",
    "Pa",
    1e3,
    1e11,
    "the same range as the yield stress, and below youngs_modulus",
);
/// Linear hardening modulus h.
pub const LINEAR_HARDENING: Range = Range::closed(
    "material.linear_hardening",
    "Pa",
    0.0,
    1e12,
    "none (0) to the order of the stiffest elastic moduli",
);
/// Exponential hardening exponent η.
pub const HARDENING_EXPONENT: Range = Range::closed(
    "material.hardening_exponent",
    "1",
    0.0,
    1e5,
    "1e5 saturates within a plastic strain of 1e-5, already a sharp corner",
);
/// Johnson–Cook hardening modulus B (`hardening = "johnson_cook"`).
pub const POWER_LAW_MODULUS: Range = Range::closed(
    "material.power_law_modulus",
    "Pa",
    0.0,
    1e11,
    "none (0) to the order of the ideal strength; a value in MPa is 1e6 × too small",
);
/// Johnson–Cook hardening exponent n.
pub const POWER_LAW_EXPONENT: Range = Range::closed(
    "material.power_law_exponent",
    "1",
    0.01,
    1.0,
    "the power law hardens with a falling slope for 0 < n <= 1 (metals 0.05 to 0.6); below 0.01 its slope at yield is beyond what the return map resolves",
);
/// Johnson–Cook rate sensitivity C.
pub const RATE_SENSITIVITY: Range = Range::closed(
    "material.rate_sensitivity",
    "1",
    0.0,
    1.0,
    "rate-independent (0) to far beyond metals (0.001 to 0.1) and polymers (~0.1)",
);
/// Johnson–Cook reference strain rate α̇0.
pub const REFERENCE_STRAIN_RATE: Range = Range::closed(
    "material.reference_strain_rate",
    "1/s",
    1e-8,
    1e8,
    "creep (1e-8 1/s) to plate impact (1e8 1/s)",
);
/// The strain rate of the uniaxial driver (`curve --strain-rate`).
pub const CURVE_STRAIN_RATE: Range = Range::closed(
    "curve --strain-rate",
    "1/s",
    1e-8,
    1e8,
    "creep (1e-8 1/s) to plate impact (1e8 1/s), as material.reference_strain_rate",
);
/// Cowper–Symonds rate D.
pub const COWPER_SYMONDS_RATE: Range = Range::closed(
    "material.cowper_symonds_rate",
    "1/s",
    1e-8,
    1e300,
    "the published D of metals lie between 1 and 1e8 1/s; a huge D is the rate-independent limit",
);
/// Cowper–Symonds exponent p.
pub const COWPER_SYMONDS_EXPONENT: Range = Range::closed(
    "material.cowper_symonds_exponent",
    "1",
    0.1,
    100.0,
    "the published p of metals lie between 1 and 15",
);
/// Johnson–Cook thermal softening exponent m.
pub const THERMAL_SOFTENING_EXPONENT: Range = Range::closed(
    "material.thermal_softening_exponent",
    "1",
    0.01,
    10.0,
    "the published m of metals lie between 0.5 and 2; below 0.01 the material has no strength above T_ref",
);
/// Johnson–Cook reference temperature T_ref.
pub const REFERENCE_TEMPERATURE: Range = Range::closed(
    "material.reference_temperature",
    "K",
    1.0,
    5000.0,
    "liquid helium to above the melting point of tungsten (3695 K); a value in °C below 1 is a unit mistake",
);
/// Melting temperature T_melt (also above T_ref and the initial temperature).
pub const MELTING_TEMPERATURE: Range = Range::closed(
    "material.melting_temperature",
    "K",
    1.0,
    5000.0,
    "the same range as the reference temperature, and above it and initial_temperature",
);
/// Temperature of the virgin specimen.
pub const INITIAL_TEMPERATURE: Range = Range::closed(
    "material.initial_temperature",
    "K",
    1.0,
    5000.0,
    "the same range as the reference temperature, and below melting_temperature",
);
/// Specific heat c_p (adiabatic heating).
pub const SPECIFIC_HEAT: Range = Range::closed(
    "material.specific_heat",
    "J/(kg K)",
    10.0,
    2e4,
    "lead and tungsten (~130) to water and hydrogen-rich polymers; a value in J/(g K) is 1000 × too small",
);
/// Taylor–Quinney coefficient β, the share of plastic work that heats the point.
pub const TAYLOR_QUINNEY: Range = Range::closed(
    "material.taylor_quinney",
    "1",
    0.0,
    1.0,
    "a share of the plastic work (metals 0.8 to 1)",
);
/// Specimen diameter (also `mesh --diameter` and a mesh file's extent across the axis).
pub const SPECIMEN_DIAMETER: Range = Range::closed(
    "specimen.diameter",
    "m",
    1e-5,
    1.0,
    "10 µm micro-specimens to 1 m (also a mesh file's extent across the axis); a value in mm is 1000 × too large",
);
/// Specimen height along the loading axis (also `mesh --height` and a mesh file's extent).
pub const SPECIMEN_HEIGHT: Range = Range::closed(
    "specimen.height",
    "m",
    1e-5,
    1.0,
    "10 µm micro-specimens to 1 m (also a mesh file's extent along y); a value in mm is 1000 × too large",
);
/// Each background-grid spacing `grid.spacing = [dx, dy, dz]` (and at most the specimen's
/// extent along its axis, and see [`MAX_GRID_NODES`](super::MAX_GRID_NODES)).
pub const GRID_SPACING: Range = Range::closed(
    "grid.spacing",
    "m",
    1e-6,
    1.0,
    "a grid cell must be larger than 1 µm and may not exceed the specimen (checked per axis)",
);
/// Speed of the incident surface.
pub const LOADING_VELOCITY: Range = Range::closed(
    "loading.velocity",
    "m/s",
    1e-3,
    1e4,
    "slow dynamic tests to hypervelocity impact; SHPB strikers run at 1–100 m/s",
);
/// Simulated time.
pub const END_TIME: Range = Range::closed(
    "loading.end_time",
    "s",
    1e-9,
    1.0,
    "SHPB events last microseconds to milliseconds; the step count is limited separately",
);
/// Coulomb friction coefficient μ.
pub const FRICTION: Range = Range::closed(
    "contact.friction",
    "1",
    0.0,
    2.0,
    "frictionless to adhesive contact; measured dry friction of metals stays below ~1.5",
);
/// An explicit penalty stiffness κ per material point (and see [`PENALTY_FACTOR`]).
pub const PENALTY: Range = Range::closed(
    "contact.penalty",
    "N/m",
    1e-3,
    1e16,
    "per material point; \"auto\" = (λ + 2μ) · point size, e.g. 4e7 N/m for the paper's case",
);
/// An explicit penalty relative to the automatic one, (λ + 2μ) · point size.
pub const PENALTY_FACTOR: Range = Range::closed(
    "contact.penalty / auto penalty",
    "1",
    1e-4,
    1e4,
    "softer lets the planes sink into the specimen, stiffer only shrinks the stable time step",
);
/// An explicit time step (also at most the stable limit and `loading.end_time`).
pub const TIME_STEP: Range = Range::closed(
    "time.dt",
    "s",
    1e-15,
    1e-3,
    "explicit steps of real specimens are 1e-12..1e-6 s; must also be <= loading.end_time",
);
/// Safety factor on the stable time step for `dt = "auto"`.
pub const SAFETY: Range = Range {
    key: "time.safety",
    unit: "1",
    min: 0.0,
    min_open: true,
    max: 1.0,
    max_open: false,
    why: "a fraction of the stable time step",
};
/// Time between history rows (also at most `loading.end_time`, and see [`MAX_HISTORY_ROWS`](super::MAX_HISTORY_ROWS)).
pub const HISTORY_INTERVAL: Range = Range::closed(
    "output.history_interval",
    "s",
    1e-12,
    1.0,
    "must also be <= loading.end_time (else the history has only its first and last row)",
);

/// The physical ranges of the case file, in the order of docs/limits.md.
pub const CASE_RANGES: [Range; 30] = [
    YOUNGS_MODULUS,
    POISSON_RATIO,
    DENSITY,
    YIELD_STRESS,
    SATURATION_STRESS,
    LINEAR_HARDENING,
    HARDENING_EXPONENT,
    POWER_LAW_MODULUS,
    POWER_LAW_EXPONENT,
    RATE_SENSITIVITY,
    REFERENCE_STRAIN_RATE,
    COWPER_SYMONDS_RATE,
    COWPER_SYMONDS_EXPONENT,
    THERMAL_SOFTENING_EXPONENT,
    REFERENCE_TEMPERATURE,
    MELTING_TEMPERATURE,
    INITIAL_TEMPERATURE,
    SPECIFIC_HEAT,
    TAYLOR_QUINNEY,
    SPECIMEN_DIAMETER,
    SPECIMEN_HEIGHT,
    GRID_SPACING,
    LOADING_VELOCITY,
    END_TIME,
    FRICTION,
    PENALTY,
    PENALTY_FACTOR,
    TIME_STEP,
    SAFETY,
    HISTORY_INTERVAL,
];
