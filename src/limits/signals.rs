//! Plausibility of measured signals and curves.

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
