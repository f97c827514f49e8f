//! The SHPB rig as written in a setup file (TOML). Every field defaults to the seed's rig
//! (section 3.1): steel bars E = 210 GPa, ρ = 7850 kg/m³, d = 14 mm, l = 1.5 m; gauges at mid-bar;
//! a 4 mm × 4 mm specimen; a 6th-order Savitzky–Golay filter.
//!
//! The same tables describe the rig of a bar-loaded simulation (`[loading] kind = "bars"` in a
//! case file, see `shpb::bars`): the case file holds `[bars]`, `[gauges]`, `[striker]`, `[filter]`
//! and `[pulse]` as they are written here, so one file serves `run` and `analyze --setup`.

use serde::{Deserialize, Serialize};

use super::SignalError;
use crate::limits;

/// The whole rig: bars, gauges, specimen, filter and pulse detection.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Setup {
    /// Incident and transmitter bars (identical).
    pub bars: Bars,
    /// Strain gauges on the bars.
    pub gauges: Gauges,
    /// The specimen's initial dimensions.
    pub specimen: Specimen,
    /// Savitzky–Golay filter.
    pub filter: Filter,
    /// Pulse detection.
    pub pulse: PulseDetection,
    /// The striker that makes the incident pulse (used by bar-loaded simulations only).
    pub striker: Striker,
}

/// Elastic bars: incident and transmitter are the same steel. Written (a run's case.toml, case
/// ids) with the density it uses when neither `density` nor `wave_speed` is given.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Bars {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Mass density ρ, kg/m³; not needed when `wave_speed` is given (then E / c0²). Without
    /// either, the seed's 7850 kg/m³.
    pub density: Option<f64>,
    /// The measured bar wave speed c0, m/s (a bar-only shot); default √(E/ρ). It sets the
    /// delays, the strain rate and the virtual rig's bars, and with E the impedance
    /// Z = E A / c0.
    pub wave_speed: Option<f64>,
    /// Diameter, m.
    pub diameter: f64,
    /// Length of each bar, m (unless given per bar below).
    pub length: f64,
    /// Length of the incident bar, m; default `length`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub incident_length: Option<f64>,
    /// Length of the transmitter bar, m; default `length`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transmitted_length: Option<f64>,
    /// Poisson's ratio ν of the bars, in (0, 0.5); used by the dispersion correction
    /// (`[filter] dispersion = "bancroft"` or `"tyas_pope"`). Default 0.29 (steel, Bancroft's and Davies' tables).
    pub poisson_ratio: f64,
}

impl Default for Bars {
    fn default() -> Self {
        Self {
            youngs_modulus: 210e9,
            density: None,
            wave_speed: None,
            diameter: 14e-3,
            length: 1.5,
            incident_length: None,
            transmitted_length: None,
            poisson_ratio: 0.29,
        }
    }
}

/// Density of the seed's steel bars, kg/m³ (a `[bars]` table with neither `density` nor
/// `wave_speed`).
pub const SEED_BAR_DENSITY: f64 = 7850.0;

/// Largest |E / (ρ c0²) − 1| of a rig that gives all three before it is warned.
pub const WAVE_SPEED_MISMATCH: f64 = 0.02;

impl Serialize for Bars {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        // The seed's density is written when nothing replaces it, so that a rig without a
        // density reads and identifies as the seed's.
        let density = self.density.or(self.wave_speed.is_none().then_some(SEED_BAR_DENSITY));
        let mut s = serializer.serialize_struct("Bars", 8)?;
        s.serialize_field("youngs_modulus", &self.youngs_modulus)?;
        for (key, value) in [("density", density), ("wave_speed", self.wave_speed)] {
            match value {
                Some(v) => s.serialize_field(key, &v)?,
                None => s.skip_field(key)?,
            }
        }
        s.serialize_field("diameter", &self.diameter)?;
        s.serialize_field("length", &self.length)?;
        for (key, value) in [
            ("incident_length", self.incident_length),
            ("transmitted_length", self.transmitted_length),
        ] {
            match value {
                Some(v) => s.serialize_field(key, &v)?,
                None => s.skip_field(key)?,
            }
        }
        s.serialize_field("poisson_ratio", &self.poisson_ratio)?;
        s.end()
    }
}

impl Bars {
    /// Mass density ρ, kg/m³: as given, else E / c0² of a given wave speed, else the seed's.
    pub fn density(&self) -> f64 {
        match (self.density, self.wave_speed) {
            (Some(rho), _) => rho,
            (None, Some(c0)) => self.youngs_modulus / (c0 * c0),
            (None, None) => SEED_BAR_DENSITY,
        }
    }

    /// Wave speed c0, m/s: as given, else √(E/ρ).
    pub fn wave_speed(&self) -> f64 {
        self.wave_speed.unwrap_or_else(|| (self.youngs_modulus / self.density()).sqrt())
    }

    /// Length of the incident bar, m.
    pub fn incident_length(&self) -> f64 {
        self.incident_length.unwrap_or(self.length)
    }

    /// Length of the transmitter bar, m.
    pub fn transmitted_length(&self) -> f64 {
        self.transmitted_length.unwrap_or(self.length)
    }
}

/// Wheatstone bridge arrangement of a gauge (only needed for voltage input).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Bridge {
    /// One active arm: ε = 4 U / (k U_ex).
    #[default]
    Quarter,
    /// Two active arms: ε = 2 U / (k U_ex).
    Half,
    /// Four active arms: ε = U / (k U_ex).
    Full,
}

/// Strain gauges: positions and, for voltage input, the bridge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Gauges {
    /// Distance of the incident-bar gauge from the specimen face, m.
    pub incident_distance: f64,
    /// Distance of the transmitter-bar gauge from the specimen face, m.
    pub transmitted_distance: f64,
    /// Gauge factor k; when given, the signal columns are bridge voltages in V (tension positive).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gauge_factor: Option<f64>,
    /// Bridge arrangement for voltage input.
    pub bridge: Bridge,
    /// Bridge excitation voltage U_ex, V (required with `gauge_factor`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub excitation: Option<f64>,
    /// Sample interval of the virtual gauges of a bar-loaded simulation, s, in [1e-9, 1e-5]
    /// (default 1e-7 s, a 10 MHz recorder); `analyze` takes the interval from the file.
    pub sample_interval: f64,
}

impl Default for Gauges {
    fn default() -> Self {
        Self {
            incident_distance: 0.75,
            transmitted_distance: 0.75,
            gauge_factor: None,
            bridge: Bridge::Quarter,
            excitation: None,
            sample_interval: 1e-7,
        }
    }
}

/// The striker: a cylinder hitting the free end of the incident bar at `velocity`. With the
/// bars' impedance it gives the rectangular pulse ε = v / (2 c0) of duration 2 L / c0; with its
/// own material or diameter the 1D impact gives ε = v Z_s / ((Z_s + Z) c0), and a striker of
/// larger impedance a staircase of such pulses (`shpb::bars`). A rise time (a pulse shaper)
/// averages the pulse over that time: ramps of `rise_time`, the impulse unchanged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Striker {
    /// Impact velocity, m/s, in (0, 100] (a steel bar yields near 50 m/s).
    pub velocity: f64,
    /// Length, m, > 0 (a step of the pulse lasts 2 L / c_striker; a striker of higher
    /// impedance than the bars makes a staircase of such steps).
    pub length: f64,
    /// Rise time of the pulse, s, in [0, 2 L / c_striker] (default 10 µs: a sharp front makes
    /// the Savitzky–Golay filter of `analyze` ring ahead of the pulse).
    pub rise_time: f64,
    /// Young's modulus, Pa; default: the bars'.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub youngs_modulus: Option<f64>,
    /// Mass density, kg/m³; default: the bars' (not needed when `wave_speed` is given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// The measured wave speed of the striker, m/s; default √(E_s/ρ_s) for a striker of its
    /// own material, else the bars' c0. It sets the pulse duration 2 L / c_s and, with E_s,
    /// the striker's impedance E_s A_s / c_s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wave_speed: Option<f64>,
    /// Diameter, m; default: the bars'.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diameter: Option<f64>,
}

impl Default for Striker {
    fn default() -> Self {
        Self {
            velocity: 17.6,
            length: 0.33,
            rise_time: 10e-6,
            youngs_modulus: None,
            density: None,
            wave_speed: None,
            diameter: None,
        }
    }
}

/// Initial specimen dimensions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Specimen {
    /// Diameter, m.
    pub diameter: f64,
    /// Length l0 along the bar axis, m.
    pub length: f64,
}

impl Default for Specimen {
    fn default() -> Self {
        Self { diameter: 4e-3, length: 4e-3 }
    }
}

/// Savitzky–Golay filter settings and the dispersion correction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Filter {
    /// Polynomial order (6 in the paper).
    pub order: usize,
    /// Window length in samples (odd, larger than `order`).
    pub window: usize,
    /// How the pulses are carried from the gauges to the specimen faces.
    pub dispersion: Dispersion,
}

impl Default for Filter {
    fn default() -> Self {
        Self { order: 6, window: 31, dispersion: Dispersion::None }
    }
}

/// Carrying the pulses from a gauge to a specimen face.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Dispersion {
    /// A plain delay d / c0 (the paper's Eq. 8).
    #[default]
    None,
    /// Each frequency's phase after the first Pochhammer–Chree mode (Bancroft's equation) for
    /// the bars' diameter and `poisson_ratio`, then the delay d / c0.
    Bancroft,
    /// As `Bancroft`, and each frequency's amplitude scaled by Tyas & Pope's M1 (the gauge's
    /// surface strain to the section's mean stress over E), up to the frequency where M1 reaches
    /// `crate::signal::dispersion::MAX_AMPLITUDE_FACTOR`; the components above it are removed.
    #[serde(rename = "tyas_pope")]
    TyasPope,
}

/// How the reflected pulse is placed against the incident pulse.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Alignment {
    /// Delayed by the gauge round trip 2 d_I / c0.
    #[default]
    WaveSpeed,
    /// At the delay within ±10 % of 2 d_I / c0 where the reflected pulse correlates best with
    /// the (inverted) incident pulse; the transmitted pulse then at the delay within ±10 % of
    /// (d_I + d_T) / c0 where it correlates best with ε_I + ε_R.
    CrossCorrelation,
}

/// Pulse detection and windows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PulseDetection {
    /// A pulse is where the smoothed signal exceeds this fraction of its peak magnitude, in (0, 1).
    pub threshold: f64,
    /// Start of the incident window at the incident gauge, s on the record's time axis (in the
    /// record); replaces the detected start.
    pub incident_start: Option<f64>,
    /// End of the incident window at the incident gauge, s on the record's time axis (after
    /// `incident_start`, in the record); replaces the detected end.
    pub incident_end: Option<f64>,
    /// Start of the reflected window at the incident gauge, s on the record's time axis (after
    /// the incident window's end); replaces the delay 2 d_I / c0 and `align`.
    pub reflected_start: Option<f64>,
    /// Start of the transmitted window at the transmitter gauge, s on the record's time axis;
    /// replaces the delay (d_I + d_T) / c0 (or its correlation).
    pub transmitted_start: Option<f64>,
    /// How the reflected pulse is aligned when `reflected_start` is not given.
    pub align: Alignment,
}

impl Default for PulseDetection {
    fn default() -> Self {
        Self {
            threshold: 0.05,
            incident_start: None,
            incident_end: None,
            reflected_start: None,
            transmitted_start: None,
            align: Alignment::WaveSpeed,
        }
    }
}

impl Setup {
    /// Parse and validate a setup from TOML text; missing fields take the seed's values.
    pub fn from_toml(text: &str) -> Result<Self, SignalError> {
        let text = limits::strip_bom(text);
        let setup: Setup = toml::from_str(text).map_err(|e| SignalError::Setup(e.to_string()))?;
        setup.validate()?;
        Ok(setup)
    }

    /// Check that every quantity lies in its physical range (the table of [`crate::limits`]),
    /// the gauges sit on their bars, and the filter is within its documented limits.
    pub fn validate(&self) -> Result<(), SignalError> {
        let ranges = [
            (&limits::BAR_YOUNGS_MODULUS, "bars.youngs_modulus", self.bars.youngs_modulus),
            (&limits::BAR_DIAMETER, "bars.diameter", self.bars.diameter),
            (&limits::BAR_LENGTH, "bars.length", self.bars.length),
            (&limits::BAR_POISSON_RATIO, "bars.poisson_ratio", self.bars.poisson_ratio),
            (&limits::GAUGE_DISTANCE, "gauges.incident_distance", self.gauges.incident_distance),
            (
                &limits::GAUGE_DISTANCE,
                "gauges.transmitted_distance",
                self.gauges.transmitted_distance,
            ),
            (&limits::SETUP_SPECIMEN_DIAMETER, "specimen.diameter", self.specimen.diameter),
            (&limits::SETUP_SPECIMEN_LENGTH, "specimen.length", self.specimen.length),
            (&limits::PULSE_THRESHOLD, "pulse.threshold", self.pulse.threshold),
        ];
        for (range, key, value) in ranges {
            if !range.contains(value) {
                return Err(SignalError::out_of_range(key, value, range));
            }
        }
        self.validate_striker()?;
        for (gauge, distance, bar, length) in [
            (
                "gauges.incident_distance",
                self.gauges.incident_distance,
                "bars.incident_length",
                self.bars.incident_length(),
            ),
            (
                "gauges.transmitted_distance",
                self.gauges.transmitted_distance,
                "bars.transmitted_length",
                self.bars.transmitted_length(),
            ),
        ] {
            if distance >= length {
                return Err(SignalError::rule(
                    &[gauge, bar],
                    format!(
                        "{gauge} = {distance} m must be shorter than the bar ({bar} = {length} m)"
                    ),
                ));
            }
        }
        let (order, window) = (self.filter.order, self.filter.window);
        if order > limits::MAX_FILTER_ORDER {
            return Err(SignalError::FilterLimit {
                key: "order",
                value: order,
                what: format!("exceeds the limit of {} (docs/limits.md)", limits::MAX_FILTER_ORDER),
            });
        }
        if window > limits::MAX_FILTER_WINDOW {
            return Err(SignalError::FilterLimit {
                key: "window",
                value: window,
                what: format!(
                    "samples exceeds the limit of {} (docs/limits.md)",
                    limits::MAX_FILTER_WINDOW
                ),
            });
        }
        if window.is_multiple_of(2) || window <= order {
            return Err(SignalError::FilterWindow { order, window });
        }
        for (range, value) in [
            (&limits::GAUGE_FACTOR, self.gauges.gauge_factor),
            (&limits::EXCITATION, self.gauges.excitation),
        ] {
            if let Some(v) = value.filter(|v| !range.contains(*v)) {
                return Err(SignalError::out_of_range(range.key, v, range));
            }
        }
        self.validate_windows()?;
        self.strain_per_volt().map(|_| ())
    }

    /// Check the optional keys (the bars' density and wave speed, the striker, the bars'
    /// lengths) and the virtual gauges' sample interval (bar-loaded simulations) against their
    /// ranges (the table of [`crate::limits`]); the rise time also against the striker's pulse.
    fn validate_striker(&self) -> Result<(), SignalError> {
        let (s, g) = (&self.striker, &self.gauges);
        let given = |range, value: Option<f64>| value.map(|v| (range, v));
        let ranges = [
            Some((&limits::STRIKER_VELOCITY, s.velocity)),
            Some((&limits::STRIKER_LENGTH, s.length)),
            Some((&limits::RISE_TIME, s.rise_time)),
            given(&limits::STRIKER_YOUNGS_MODULUS, s.youngs_modulus),
            given(&limits::STRIKER_DENSITY, s.density),
            given(&limits::STRIKER_WAVE_SPEED, s.wave_speed),
            given(&limits::BAR_DENSITY, self.bars.density),
            given(&limits::BAR_WAVE_SPEED, self.bars.wave_speed),
            given(&limits::STRIKER_DIAMETER, s.diameter),
            given(&limits::BAR_INCIDENT_LENGTH, self.bars.incident_length),
            given(&limits::BAR_TRANSMITTED_LENGTH, self.bars.transmitted_length),
            Some((&limits::SAMPLE_INTERVAL, g.sample_interval)),
        ];
        for (range, value) in ranges.into_iter().flatten() {
            if !range.contains(value) {
                return Err(SignalError::out_of_range(range.key, value, range));
            }
        }
        let duration = self.striker_pulse_duration();
        if s.rise_time > duration {
            return Err(SignalError::SetupValue {
                key: "striker.rise_time".into(),
                value: limits::number(s.rise_time),
                allowed: format!(
                    "must be <= the striker's pulse duration 2 L / c = {} s",
                    limits::approx(duration)
                ),
            });
        }
        Ok(())
    }

    /// The explicit window times are finite, the incident end after its start, and a given
    /// reflected start is not combined with `align = "cross_correlation"`.
    fn validate_windows(&self) -> Result<(), SignalError> {
        let p = &self.pulse;
        let times = [
            ("pulse.incident_start", p.incident_start),
            ("pulse.incident_end", p.incident_end),
            ("pulse.reflected_start", p.reflected_start),
            ("pulse.transmitted_start", p.transmitted_start),
        ];
        if let Some((key, Some(value))) =
            times.iter().find(|(_, v)| v.is_some_and(|t| !t.is_finite()))
        {
            return Err(SignalError::rule(
                &[key],
                format!("{key} must be a finite time in s, got {value}"),
            ));
        }
        if let (Some(start), Some(end)) = (p.incident_start, p.incident_end) {
            if end <= start {
                return Err(SignalError::rule(
                    &["pulse.incident_end", "pulse.incident_start"],
                    format!(
                        "pulse.incident_end = {end} s must be after pulse.incident_start = {start} s"
                    ),
                ));
            }
        }
        if p.reflected_start.is_some() && p.align == Alignment::CrossCorrelation {
            return Err(SignalError::rule(
                &["pulse.reflected_start", "pulse.align"],
                "pulse.reflected_start and pulse.align = \"cross_correlation\" both place the \
                 reflected window: give one"
                    .to_string(),
            ));
        }
        Ok(())
    }

    /// Wave speed of the striker, m/s: its measured `wave_speed`, else √(E_s/ρ_s) for a
    /// striker with its own modulus or density (the other from the bars), else the bars' c0.
    pub fn striker_wave_speed(&self) -> f64 {
        let s = &self.striker;
        match (s.wave_speed, s.youngs_modulus, s.density) {
            (Some(c), _, _) => c,
            (None, None, None) => self.wave_speed(),
            (None, e, rho) => {
                let e = e.unwrap_or(self.bars.youngs_modulus);
                (e / rho.unwrap_or_else(|| self.bars.density())).sqrt()
            }
        }
    }

    /// Duration of the striker's rectangular pulse 2 L / c_s, s.
    pub fn striker_pulse_duration(&self) -> f64 {
        2.0 * self.striker.length / self.striker_wave_speed()
    }

    /// Impedance of the striker E_s A_s / c_s (= ρ_s c_s A_s), N·s/m.
    pub fn striker_impedance(&self) -> f64 {
        let s = &self.striker;
        let area = circle_area(s.diameter.unwrap_or(self.bars.diameter));
        s.youngs_modulus.unwrap_or(self.bars.youngs_modulus) * area / self.striker_wave_speed()
    }

    /// Impedance of a bar Z = E A / c0 (= ρ c0 A), N·s/m.
    pub fn bar_impedance(&self) -> f64 {
        self.bars.youngs_modulus * self.bar_area() / self.wave_speed()
    }

    /// Bar wave speed c0 (Eq. 8), m/s: the measured `bars.wave_speed`, else √(E/ρ).
    pub fn wave_speed(&self) -> f64 {
        self.bars.wave_speed()
    }

    /// What the rig gives that does not agree: a bar or striker whose E, ρ and c0 are all
    /// given with E / (ρ c0²) more than `WAVE_SPEED_MISMATCH` from 1 (c0 is used for the
    /// timing, E for the stress and the impedance E A / c0).
    pub fn warnings(&self) -> Vec<String> {
        let (b, s) = (&self.bars, &self.striker);
        let striker_modulus = s.youngs_modulus.unwrap_or(b.youngs_modulus);
        [
            ("bars", b.youngs_modulus, b.density, b.wave_speed),
            ("striker", striker_modulus, s.density, s.wave_speed),
        ]
        .into_iter()
        .filter_map(|(table, e, rho, c0)| wave_speed_mismatch(table, e, rho?, c0?))
        .collect()
    }

    /// Bar cross-section A, m².
    pub fn bar_area(&self) -> f64 {
        circle_area(self.bars.diameter)
    }

    /// Initial specimen cross-section A0, m².
    pub fn specimen_area(&self) -> f64 {
        circle_area(self.specimen.diameter)
    }

    /// Strain per volt of bridge output, or `None` if the signals are strains already.
    pub fn strain_per_volt(&self) -> Result<Option<f64>, SignalError> {
        let g = &self.gauges;
        match (g.gauge_factor, g.excitation) {
            (None, None) => Ok(None),
            (Some(k), Some(u)) if k.is_finite() && k > 0.0 && u.is_finite() && u > 0.0 => {
                let arms = match g.bridge {
                    Bridge::Quarter => 4.0,
                    Bridge::Half => 2.0,
                    Bridge::Full => 1.0,
                };
                Ok(Some(arms / (k * u)))
            }
            _ => Err(SignalError::rule(
                &["gauges.gauge_factor", "gauges.excitation"],
                "voltage input needs both gauges.gauge_factor and gauges.excitation, positive"
                    .to_string(),
            )),
        }
    }
}

/// The warning for `[table]` with E (Pa), ρ (kg/m³) and c0 (m/s) all given, if E / (ρ c0²)
/// differs from 1 by more than [`WAVE_SPEED_MISMATCH`].
fn wave_speed_mismatch(table: &str, e: f64, rho: f64, c0: f64) -> Option<String> {
    let ratio = e / (rho * c0 * c0);
    ((ratio - 1.0).abs() > WAVE_SPEED_MISMATCH).then(|| {
        format!(
            "{table}.wave_speed = {} m/s, but {table}.youngs_modulus and {table}.density give \
             √(E/ρ) = {} m/s (E / (ρ c0²) = {}, more than {} % from 1): the timing uses \
             wave_speed, the stress and the impedance E A / c0 use youngs_modulus; check the \
             density, or leave it out",
            limits::number(c0),
            limits::approx((e / rho).sqrt()),
            limits::approx(ratio),
            WAVE_SPEED_MISMATCH * 100.0
        )
    })
}

fn circle_area(diameter: f64) -> f64 {
    std::f64::consts::PI * diameter * diameter / 4.0
}
