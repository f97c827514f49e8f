//! The documented limits on input: the physical range of every value a user gives, and the
//! largest size or count any input (file header, key, flag) may ask for.
//!
//! This module is the one place the limits live; `docs/limits.md` is generated from
//! [`markdown_tables`] (a test checks that it is up to date). Sizes are checked *before*
//! anything is allocated or looped over, so a hostile header or flag gives an error naming the
//! file/line or key, the value and the limit, never a crash or a silent hang.
//!
//! The physical ranges are wide enough for every real SHPB rig and material, from soft polymer
//! foams to tungsten, and narrow enough to catch unit mistakes (a density in g/cm³, a stress in
//! MPa where Pa is expected) and values that would make a run meaningless or endless.

use std::io::Read;
use std::path::Path;

/// The allowed range of one physical value, SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The key or flag it applies to, e.g. `material.youngs_modulus`.
    pub key: &'static str,
    /// Unit, `1` for dimensionless.
    pub unit: &'static str,
    /// Lower bound.
    pub min: f64,
    /// True if `min` itself is excluded.
    pub min_open: bool,
    /// Upper bound.
    pub max: f64,
    /// True if `max` itself is excluded.
    pub max_open: bool,
    /// Why these bounds (shown in messages and in docs/limits.md).
    pub why: &'static str,
}

impl Range {
    /// A closed range `[min, max]`.
    const fn closed(
        key: &'static str,
        unit: &'static str,
        min: f64,
        max: f64,
        why: &'static str,
    ) -> Range {
        Range { key, unit, min, min_open: false, max, max_open: false, why }
    }

    /// True if `value` is finite and inside the range.
    pub fn contains(&self, value: f64) -> bool {
        let above = if self.min_open { value > self.min } else { value >= self.min };
        let below = if self.max_open { value < self.max } else { value <= self.max };
        value.is_finite() && above && below
    }

    /// The range as a phrase, e.g. `must be >= 1e6 and <= 1e13 Pa (rubbers to diamond)`.
    pub fn allowed(&self) -> String {
        format!("must be {} ({})", self.bounds(), self.why)
    }

    /// The bounds with unit, e.g. `>= 1e6 and <= 1e13 Pa`.
    pub fn bounds(&self) -> String {
        match self.unit {
            "1" => self.bounds_without_unit(),
            unit => format!("{} {unit}", self.bounds_without_unit()),
        }
    }

    /// The bounds alone, e.g. `>= 1e6 and <= 1e13`.
    fn bounds_without_unit(&self) -> String {
        let lo = if self.min_open { ">" } else { ">=" };
        let hi = if self.max_open { "<" } else { "<=" };
        format!("{lo} {} and {hi} {}", number(self.min), number(self.max))
    }

    /// `Ok` if `value` is inside, else the phrase of [`Range::allowed`].
    pub fn check(&self, value: f64) -> Result<(), String> {
        if self.contains(value) {
            Ok(())
        } else {
            Err(self.allowed())
        }
    }
}

/// `text` as shown in a message: at most 60 characters, a longer one cut with its length.
pub fn shorten(text: &str) -> String {
    const SHOWN: usize = 60;
    match text.char_indices().nth(SHOWN) {
        Some((end, _)) => format!("{}… ({} bytes)", &text[..end], text.len()),
        None => text.to_string(),
    }
}

/// `text` with every space-separated word [`shorten`]ed (a parser's message that quotes a
/// 309-digit value).
pub fn shorten_words(text: &str) -> String {
    text.split(' ').map(shorten).collect::<Vec<_>>().join(" ")
}

/// A number as a person writes it: plain between 0.001 and 10 000, else `1e6` style.
pub fn number(v: f64) -> String {
    if v == 0.0 || (v.abs() >= 1e-3 && v.abs() < 1e4) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// An estimate to 3 significant digits, e.g. `3.21e10`, `1.03e6`, `0.5`.
pub fn approx(v: f64) -> String {
    match format!("{v:.2e}").parse::<f64>() {
        Ok(rounded) => number(rounded),
        Err(_) => number(v),
    }
}

/// The largest value one size or count from input may take.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Count {
    /// Where the count comes from (key, flag or file header).
    pub source: &'static str,
    /// The largest accepted value.
    pub max: u64,
    /// Why.
    pub why: &'static str,
}

// ---------------------------------------------------------------------------------------------
// Physical ranges of the case file (`run`, `sweep`), SI units.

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
/// extent along its axis, and see [`MAX_GRID_NODES`]).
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
/// Time between history rows (also at most `loading.end_time`, and see [`MAX_HISTORY_ROWS`]).
pub const HISTORY_INTERVAL: Range = Range::closed(
    "output.history_interval",
    "s",
    1e-12,
    1.0,
    "must also be <= loading.end_time (else the history has only its first and last row)",
);

// ---------------------------------------------------------------------------------------------
// Physical ranges of the rig in an `analyze --setup` file.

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

// ---------------------------------------------------------------------------------------------
// Plausibility of measured signals and curves.

/// Largest gauge strain magnitude on an elastic bar (after the voltage conversion).
pub const MAX_GAUGE_STRAIN: f64 = 0.1;
/// Largest strain magnitude of a stress–strain curve to calibrate.
pub const MAX_CURVE_STRAIN: f64 = 2.0;
/// Largest value of a `stress_MPa` column, MPa (1e5 MPa = 100 GPa).
pub const MAX_STRESS_MPA: f64 = 1e5;
/// The peak of a curve's stress column in Pa must reach this, Pa (10 kPa).
pub const MIN_PEAK_STRESS_PA: f64 = 1e4;

/// The signal and curve plausibility checks, for docs/limits.md: (column, rule, why).
pub const SIGNAL_CHECKS: [(&str, &str, &str); 7] = [
    (
        "analyze: `incident`, `transmitted` (as strain)",
        "magnitude <= 0.1",
        "bars stay elastic (< 0.01); larger values are microstrain (divide by 1e6) or volts without gauges.gauge_factor",
    ),
    (
        "run: `strain` of `loading.incident_pulse`",
        "magnitude <= 0.1; time_s increasing; the largest sample negative",
        "the same bar strains as analyze reads (tension positive), so an incident pulse is compressive",
    ),
    (
        "calibrate: strain columns",
        "magnitude <= 2",
        "a true strain of 2 is 86 % compression; larger values are percent (divide by 100)",
    ),
    (
        "calibrate: `stress_MPa`",
        "values <= 1e5 MPa",
        "100 GPa is far beyond any flow stress; larger values are Pa under an MPa header",
    ),
    (
        "calibrate: `stress_Pa`, `stress_true_Pa`, `stress_eng_Pa`",
        "peak >= 1e4 Pa",
        "no SHPB specimen flows below 10 kPa; smaller peaks are MPa under a Pa header",
    ),
    (
        "calibrate --model, --campaign: targets `incident`, `transmitted`",
        "magnitude <= 0.1 (as strain, or bridge volts times the case's strain per volt)",
        "the check of analyze: bars stay elastic; larger values are microstrain or volts",
    ),
    (
        "calibrate --model, --campaign: targets `f_i_N`, `f_t_N`, `f_a_N`",
        "peak >= 1 % of material.yield_stress × the specimen's section",
        "a specimen that flows carries about its yield force; a column in kN reads 1000 × too small",
    ),
];

// ---------------------------------------------------------------------------------------------
// Sizes and counts from input.

/// Most snapshots per run (`output.snapshots`).
pub const MAX_SNAPSHOTS: usize = 10_000;
/// Most history rows per run (`loading.end_time / output.history_interval`).
pub const MAX_HISTORY_ROWS: usize = 1_000_000;
/// Most time steps per run (`loading.end_time / dt`).
pub const MAX_STEPS: f64 = 1e7;
/// Most material-point steps per run (steps × material points).
pub const MAX_POINT_STEPS: f64 = 1e11;
/// Most samples per gauge record of a bar-loaded run (record span / `gauges.sample_interval`).
pub const MAX_RECORD_SAMPLES: f64 = 5e7;
/// Most active background-grid nodes estimated for a run (64 bytes each, one array per thread
/// plus one).
pub const MAX_GRID_NODES: f64 = 2e7;
/// How much wider than the specimen the grid's active block is estimated (room for the
/// specimen to barrel), in x and z.
pub const GRID_LATERAL_GROWTH: f64 = 2.0;
/// Most nodes a Gmsh file may declare.
pub const MAX_MESH_NODES: usize = 10_000_000;
/// Most elements a Gmsh file may declare (and most elements of a cylinder mesh).
pub const MAX_MESH_ELEMENTS: usize = 10_000_000;
/// Largest mesh file, bytes (2 GiB).
pub const MAX_MESH_FILE_BYTES: u64 = 2 << 30;
/// Largest signal or curve table, bytes (1 GiB).
pub const MAX_TABLE_FILE_BYTES: u64 = 1 << 30;
/// Largest measured incident pulse file (`loading.incident_pulse`), bytes.
pub const MAX_PULSE_FILE_BYTES: u64 = 64 << 20;
/// Largest case, study, setup or material file, bytes (16 MiB).
pub const MAX_CONFIG_FILE_BYTES: u64 = 16 << 20;
/// Largest snapshot .vtu that `render` reads, bytes (1 GiB).
pub const MAX_SNAPSHOT_FILE_BYTES: u64 = 1 << 30;
/// Longest Savitzky–Golay window, samples (`[filter] window`).
pub const MAX_FILTER_WINDOW: usize = 1001;
/// Highest Savitzky–Golay polynomial order (`[filter] order`).
pub const MAX_FILTER_ORDER: usize = 12;
/// Most points of a uniaxial curve (`curve --points`).
pub const MAX_CURVE_POINTS: usize = 1_000_000;
/// Most starts of a calibration (`calibrate --starts`).
pub const MAX_STARTS: usize = 1000;
/// Most strain rates, and most temperatures, of one `export` (each a table of the card).
pub const MAX_EXPORT_VALUES: usize = 100;
/// Most curve points × starts of a calibration (each start evaluates the driver at every
/// point, for tens to hundreds of iterations).
pub const MAX_FIT_WORK: usize = 10_000_000;
/// Most L-BFGS iterations per start of a calibration.
pub const MAX_ITERATIONS: u64 = 100_000;
/// The grading of the finite-element referee's mesh (`fe-reference --grading`).
pub const FE_GRADING: Range = Range::closed(
    "fe-reference --grading",
    "1",
    1.0,
    100.0,
    "largest over smallest element: 1 is uniform; beyond 100 the elements near the axis are long slivers",
);
/// Most elements across the specimen's radius of the finite-element referee
/// (`fe-reference --elements`).
pub const MAX_FE_RADIAL_ELEMENTS: usize = 256;
/// Most load increments of the finite-element referee (`fe-reference --increments`).
pub const MAX_FE_INCREMENTS: usize = 100_000;
/// Most iterations of a model fit (`calibrate --model --max-iterations`): each runs n + 1 or
/// 2n + 1 simulations.
pub const MAX_MODEL_FIT_ITERATIONS: u64 = 1000;
/// Most runs at once of a model fit (`calibrate --model -j`).
pub const MAX_MODEL_FIT_JOBS: usize = MAX_THREADS;
/// Most cases a study may expand to (product of the axis lengths plus the extra cases).
pub const MAX_STUDY_CASES: usize = 100_000;
/// At most this many worker threads (`bench --threads`, `run-case --threads`): far beyond
/// any node's cores; more only spends memory on thread stacks.
pub const MAX_THREADS: usize = 1024;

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

/// The ranges of the finite-element referee's flags (`fe-reference`).
pub const FE_RANGES: [Range; 1] = [FE_GRADING];

/// Every size and count limit, in the order of docs/limits.md.
pub const COUNTS: [Count; 26] = [
    Count { source: "output.snapshots", max: MAX_SNAPSHOTS as u64, why: "one .vtu file each" },
    Count {
        source: "loading.end_time / output.history_interval (history rows)",
        max: MAX_HISTORY_ROWS as u64,
        why: "history.csv stays below ~100 MB",
    },
    Count {
        source: "loading.end_time / dt (time steps)",
        max: MAX_STEPS as u64,
        why: "checked before the run; the paper's case takes 30 000 steps",
    },
    Count {
        source: "time steps × material points",
        max: MAX_POINT_STEPS as u64,
        why: "about 16 h on 2 cores at 1.7 M point-steps/s; the paper's finest case takes 1e9",
    },
    Count {
        source: "gauge record samples of a bar-loaded run (record span / gauges.sample_interval)",
        max: MAX_RECORD_SAMPLES as u64,
        why: "checked before the run: 3 columns of 8 bytes, 1.2 GB at the limit; studies/virtual-shpb.toml records 4 500",
    },
    Count {
        source: "grid nodes: specimen box (x and z doubled for barrelling) / grid.spacing",
        max: MAX_GRID_NODES as u64,
        why: "64 bytes per node per thread: 1.3 GB per copy at the limit",
    },
    Count {
        source: "Gmsh `$Nodes` header and blocks",
        max: MAX_MESH_NODES as u64,
        why: "and never more than the rest of the file can hold",
    },
    Count {
        source: "Gmsh `$Elements` header and blocks; cylinder mesh elements",
        max: MAX_MESH_ELEMENTS as u64,
        why: "and never more than the rest of the file can hold",
    },
    Count {
        source: "mesh file size, bytes",
        max: MAX_MESH_FILE_BYTES,
        why: "2 GiB holds the largest mesh allowed above",
    },
    Count {
        source: "signal or curve CSV size, bytes",
        max: MAX_TABLE_FILE_BYTES,
        why: "1 GiB: tens of millions of samples",
    },
    Count {
        source: "measured incident pulse (loading.incident_pulse) size, bytes",
        max: MAX_PULSE_FILE_BYTES,
        why: "64 MiB: about 2 M samples; 1 ms at 10 MHz is 10 000",
    },
    Count {
        source: "case, study, setup or material file size, bytes",
        max: MAX_CONFIG_FILE_BYTES,
        why: "16 MiB: hand-written files are kilobytes",
    },
    Count {
        source: "snapshot .vtu size for `render`, bytes",
        max: MAX_SNAPSHOT_FILE_BYTES,
        why: "1 GiB: a B6 snapshot is about 37 MB as ASCII",
    },
    Count {
        source: "[filter] window (samples; odd, > order, <= the record length)",
        max: MAX_FILTER_WINDOW as u64,
        why: "the filter holds a window × window matrix",
    },
    Count {
        source: "[filter] order",
        max: MAX_FILTER_ORDER as u64,
        why: "higher orders are ill-conditioned and do not smooth",
    },
    Count {
        source: "curve --points",
        max: MAX_CURVE_POINTS as u64,
        why: "the curve is exact at any spacing; more points add nothing",
    },
    Count {
        source: "fe-reference --elements (across the radius; at least 2)",
        max: MAX_FE_RADIAL_ELEMENTS as u64,
        why: "65 000 quadratic elements on the half section; the default mesh has 16",
    },
    Count {
        source: "fe-reference --increments (at least 10)",
        max: MAX_FE_INCREMENTS as u64,
        why: "CalculiX prints every increment into the .dat file",
    },
    Count { source: "calibrate --starts", max: MAX_STARTS as u64, why: "each start is a full fit" },
    Count {
        source: "export --rates, --temperatures (values each)",
        max: MAX_EXPORT_VALUES as u64,
        why: "each value adds a table to the card; a test programme has 3–10",
    },
    Count {
        source: "calibrate: curve points × starts",
        max: MAX_FIT_WORK as u64,
        why: "every start evaluates the driver at every point, many times",
    },
    Count {
        source: "L-BFGS iterations per start",
        max: MAX_ITERATIONS,
        why: "a fit converges in tens to hundreds",
    },
    Count {
        source: "calibrate --model --max-iterations",
        max: MAX_MODEL_FIT_ITERATIONS,
        why: "each iteration runs n + 1 (2n + 1 central) simulations; fits take 3–20",
    },
    Count {
        source: "calibrate --model -j (runs at once)",
        max: MAX_MODEL_FIT_JOBS as u64,
        why: "as --threads: more only spends memory",
    },
    Count {
        source: "cases of a study (axis lengths multiplied, plus extra cases)",
        max: MAX_STUDY_CASES as u64,
        why: "checked before expanding",
    },
    Count {
        source: "values of one range axis (linspace, start/stop/step)",
        max: 10_000,
        why: "see src/study/sugar.rs",
    },
];

/// The markdown tables of docs/limits.md: physical ranges of the case and the setup file, the
/// plausibility checks of signals and curves, then sizes and counts.
pub fn markdown_tables() -> String {
    let mut text = String::new();
    for (title, ranges) in [
        ("Case file (`run`, `sweep`; the specimen range also holds for `mesh --diameter/--height`)", &CASE_RANGES[..]),
        ("Setup file (`analyze --setup`)", &SETUP_RANGES[..]),
        ("Finite-element referee (`fe-reference`)", &FE_RANGES[..]),
        ("Options (`calibrate --model`, `export`, `curve`)", &OPTION_RANGES[..]),
    ] {
        text += &format!("#### {title}\n\n| key | unit | allowed range | why |\n| --- | --- | --- | --- |\n");
        for r in ranges {
            let bounds = r.bounds_without_unit();
            text += &format!("| `{}` | {} | {} | {} |\n", r.key, r.unit, bounds, r.why);
        }
        text += "\n";
    }
    text += "#### Signals (`analyze`) and curves (`calibrate`)\n\n";
    text += "| column | rule | why |\n| --- | --- | --- |\n";
    for (column, rule, why) in SIGNAL_CHECKS {
        text += &format!("| {column} | {rule} | {why} |\n");
    }
    text += "\n#### Sizes and counts\n\n| size or count | at most | why |\n| --- | --- | --- |\n";
    for c in &COUNTS {
        text += &format!("| {} | {} | {} |\n", c.source, group_digits(c.max), c.why);
    }
    text
}

/// `10000000` as `10 000 000`.
fn group_digits(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(' ');
        }
        out.push(c);
    }
    out
}

/// Estimated active grid nodes for a specimen box of `extent` (m) on `spacing` (m): the box
/// with x and z widened by [`GRID_LATERAL_GROWTH`], plus one node layer each side.
pub fn grid_nodes_estimate(extent: [f64; 3], spacing: [f64; 3]) -> f64 {
    let growth = [GRID_LATERAL_GROWTH, 1.0, GRID_LATERAL_GROWTH];
    (0..3).map(|d| (extent[d] * growth[d] / spacing[d]).floor() + 2.0).product()
}

/// Read a text file of at most `max_bytes` bytes (invalid UTF-8 is replaced, a leading UTF-8
/// byte-order mark is dropped). A larger file, or a stream that does not end (`/dev/zero`),
/// is refused after reading `max_bytes + 1` bytes, with a message naming the limit.
pub fn read_text(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    let bytes = read_bytes(path, max_bytes)?;
    let text = match String::from_utf8(bytes) {
        Ok(text) => text,
        Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
    };
    Ok(strip_bom(&text).to_string())
}

/// Read a file of at most `max_bytes` bytes; a larger file, or a stream that does not end, is
/// refused as [`read_text`] refuses it.
pub fn read_bytes(path: &Path, max_bytes: u64) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let too_large = || {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("file is larger than the limit of {} bytes", group_digits(max_bytes)),
        )
    };
    if file.metadata().is_ok_and(|m| m.is_file() && m.len() > max_bytes) {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    file.take(max_bytes + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large());
    }
    Ok(bytes)
}

/// `text` without a leading UTF-8 byte-order mark.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_include_the_paper_values_and_exclude_unit_mistakes() {
        assert!(YOUNGS_MODULUS.contains(184e9) && !YOUNGS_MODULUS.contains(184.0));
        assert!(DENSITY.contains(7850.0) && !DENSITY.contains(7.85));
        assert!(YIELD_STRESS.contains(625.95e6) && !YIELD_STRESS.contains(625.95));
        assert!(SPECIMEN_HEIGHT.contains(4e-3) && !SPECIMEN_HEIGHT.contains(4.0 * 1000.0));
        assert!(POISSON_RATIO.contains(0.0) && !POISSON_RATIO.contains(0.5));
        assert!(!FRICTION.contains(f64::NAN) && !FRICTION.contains(f64::INFINITY));
        assert!(SAFETY.contains(1.0) && !SAFETY.contains(0.0));
    }

    #[test]
    fn messages_name_bounds_and_unit() {
        assert_eq!(YOUNGS_MODULUS.bounds(), ">= 1e6 and <= 1e13 Pa");
        assert_eq!(POISSON_RATIO.bounds(), ">= 0 and < 0.5");
        assert_eq!(FRICTION.bounds(), ">= 0 and <= 2");
        assert!(DENSITY.allowed().contains("g/cm³"));
        assert_eq!(group_digits(10_000_000), "10 000 000");
        assert_eq!(number(0.5), "0.5");
        assert_eq!(number(3e4), "3e4");
        assert_eq!(approx(3.2064040008e10), "3.21e10");
        assert_eq!(approx(0.123456), "0.123");
    }

    #[test]
    fn grid_estimate_of_the_paper_case_is_small_and_of_a_fine_grid_huge() {
        let paper = grid_nodes_estimate([4e-3; 3], [4e-4; 3]);
        assert_eq!(paper, 22.0 * 12.0 * 22.0);
        assert!(grid_nodes_estimate([4e-3; 3], [1e-7; 3]) > 1e14);
    }

    #[test]
    fn docs_limits_md_holds_the_current_tables() {
        let path = format!("{}/docs/limits.md", env!("CARGO_MANIFEST_DIR"));
        let doc = std::fs::read_to_string(&path).expect("documentation file");
        assert!(
            doc.contains(&markdown_tables()),
            "docs/limits.md is out of date; paste limits::markdown_tables() into it:\n{}",
            markdown_tables()
        );
    }

    #[test]
    fn read_text_refuses_oversized_files_and_drops_a_bom() {
        let path = std::env::temp_dir().join(format!("limits_read_{}.txt", std::process::id()));
        std::fs::write(&path, "\u{feff}a,b\r\n1,2\r\n").expect("write");
        assert_eq!(read_text(&path, 100).expect("read"), "a,b\r\n1,2\r\n");
        let err = read_text(&path, 5).expect_err("too large");
        assert!(err.to_string().contains("limit of 5 bytes"), "{err}");
        let _ = std::fs::remove_file(&path);
    }
}
