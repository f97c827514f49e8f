//! SHPB signal analysis (section 3.2, Eq. 8): from the two bar gauges to the specimen's
//! stress–strain curve.
//!
//! Pipeline: `savgol` smoothing → optional `dispersion` correction (first Pochhammer–Chree
//! mode) → `pulses` windows (detected, given, or by cross-correlation) and alignment at the
//! specimen faces → `waves` 1-wave stress and strain (Eq. 8), 2-/3-wave stresses, the strain
//! rate and the equilibrium check, summarised per record by [`Analysis::summary`];
//! `onset` finds where a load is held (to align force records in time).
//! Sign convention: gauge strains tension positive, results compression positive.

pub(crate) mod dispersion;
pub(crate) mod faces;
pub(crate) mod onset;
pub(crate) mod pulses;
pub(crate) mod savgol;
pub(crate) mod setup;
pub mod synthetic;
pub(crate) mod table;
pub(crate) mod thresholds;
pub(crate) mod waves;

pub use dispersion::{BarWaves, Shifter};
pub use setup::Dispersion;

pub use faces::{analyze_faces, FaceWaves, WaveColumns};
use pulses::FaceRecords;
pub use pulses::{
    Delays, FacePulses, GaugeSignals, GaugeWindows, PulseWindow, SignalColumns, TimeUnit,
};
pub use savgol::SavitzkyGolay;
pub use setup::Setup;
pub use table::{Delimiter, Table, TableError};
pub use waves::{SpecimenResponse, STRESS_STRAIN_COLUMNS};

use crate::limits;

/// Why a signal analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SignalError {
    /// The setup file is malformed: TOML syntax, an unknown key or a wrong type (the parser's
    /// message, with its line).
    #[error("setup: {0}")]
    Setup(String),
    /// A setup value outside its allowed range.
    #[error("setup: {key} = {value}: {allowed}")]
    SetupValue {
        /// Dotted key, e.g. `striker.velocity`.
        key: String,
        /// The value as given.
        value: String,
        /// The allowed range and why, e.g. `must be > 0 and <= 100 m/s (…)`.
        allowed: String,
    },
    /// Setup values that do not fit together or with the record: a gauge beyond its bar's
    /// end, a window that ends before it starts, two keys that place the same window.
    #[error("setup: {message}")]
    SetupRule {
        /// The dotted keys the rule names, the refused one first.
        keys: Vec<String>,
        /// The rule and the values that break it.
        message: String,
    },
    /// The filter window is even or not longer than the polynomial order.
    #[error("filter window of {window} samples must be odd and longer than the order {order}")]
    FilterWindow {
        /// Polynomial order.
        order: usize,
        /// Window length in samples.
        window: usize,
    },
    /// A signal has fewer samples than the operation needs.
    #[error("the signal has {samples} samples, at least {needed} are needed")]
    TooShort {
        /// Samples given.
        samples: usize,
        /// Samples needed.
        needed: usize,
    },
    /// A record of the waves at the faces has a gap or a step back in its time column.
    #[error("line {line}: {column} = {time:e} s is {step:e} s after the previous sample (line {previous_line}): a step back, or more than twice the record's mean step {expected:e} s; the waves need an increasing time base without gaps (uneven steps up to twice the mean are resampled onto it)")]
    TimeGap {
        /// The time column's name.
        column: String,
        /// 1-based file line of the offending sample.
        line: usize,
        /// 1-based file line of the sample before it.
        previous_line: usize,
        /// The sample's time, s.
        time: f64,
        /// Its step from the previous sample, s.
        step: f64,
        /// The record's mean step, s.
        expected: f64,
    },
    /// The time, incident and transmitted records differ in length.
    #[error("the time, incident and transmitted records differ in length")]
    ColumnLengths,
    /// A sample is NaN or infinite.
    #[error("data row {row} holds a value that is not finite")]
    NotFinite {
        /// 1-based data row.
        row: usize,
    },
    /// The time column does not advance by a constant positive step.
    #[error("time column is not uniformly increasing: the step from data row {row} to data row {} deviates from the record's step by more than 0.1 % (or does not advance)", .row + 1)]
    UnevenTime {
        /// 1-based data row of the last sample before the deviating step.
        row: usize,
    },
    /// The time column of a table does not advance by a constant positive step.
    #[error("line {line}: time_s = {time:e} s is {step:e} s after the previous sample (line {previous_line}), but the record's step is {expected:e} s; the time base must be uniform (within 0.1 %) and increasing")]
    UnevenTimeAt {
        /// 1-based file line of the offending sample.
        line: usize,
        /// 1-based file line of the sample before it.
        previous_line: usize,
        /// The sample's time, s.
        time: f64,
        /// Its step from the previous sample, s.
        step: f64,
        /// The record's (median) step, s.
        expected: f64,
    },
    /// A gauge strain too large for an elastic bar: most likely a unit mistake.
    #[error("data row {row} (time_s = {time:e} s): {column} gauge strain {value:e} exceeds {limit} in magnitude, but bars stay elastic (below about 0.01): {hint}")]
    ImplausibleStrain {
        /// `incident`, `reflected` or `transmitted`.
        column: &'static str,
        /// 1-based data row.
        row: usize,
        /// Its time, s.
        time: f64,
        /// The strain (after the voltage conversion, if any).
        value: f64,
        /// The limit, [`crate::limits::MAX_GAUGE_STRAIN`].
        limit: f64,
        /// The likely mistake.
        hint: &'static str,
    },
    /// A filter setting beyond its documented limit or the record.
    #[error("filter.{key} = {value} {what}")]
    FilterLimit {
        /// `window` or `order`.
        key: &'static str,
        /// The setting.
        value: usize,
        /// What it exceeds, with the limit.
        what: String,
    },
    /// No usable incident pulse was found.
    #[error("no detectable pulse: {reason}")]
    NoPulse {
        /// What was wrong.
        reason: String,
    },
    /// The incident pulse is longer than the delay of its reflection (the gauge round trip
    /// 2 d_I / c0, or the given or correlated delay), so the two overlap at the gauge.
    #[error(
        "incident pulse ({duration:e} s) is longer than the delay of the reflected pulse \
         ({travel:e} s; 2 d_I / c0 unless given or correlated): incident and reflected pulses \
         overlap at the gauge"
    )]
    Overlap {
        /// Incident window duration, s.
        duration: f64,
        /// Delay of the reflected window, s.
        travel: f64,
    },
    /// A window time of the setup lies outside the record.
    #[error("pulse.{key} = {value:e} s lies outside the record ({first:e} s to {last:e} s)")]
    WindowOutside {
        /// The `[pulse]` key.
        key: &'static str,
        /// The given time, s.
        value: f64,
        /// Time of the record's first sample, s.
        first: f64,
        /// Time of the record's last sample, s.
        last: f64,
    },
    /// The record ends before the reflected or transmitted pulse has passed the gauge.
    #[error("the record ends before the reflected/transmitted pulses (needs {needed:e} s)")]
    RecordTooShort {
        /// Record length needed, s.
        needed: f64,
    },
    /// A column of the input table is missing or malformed.
    #[error(transparent)]
    Table(#[from] TableError),
    /// The Fourier transform of the dispersion correction refused its buffers.
    #[error("FFT: {0}")]
    Fft(String),
}

impl SignalError {
    /// The setup value `value` of `key` outside its `range` (the range's own key or another
    /// that shares it).
    pub fn out_of_range(key: &str, value: f64, range: &limits::Range) -> Self {
        Self::SetupValue { key: key.into(), value: limits::number(value), allowed: range.allowed() }
    }

    /// The setup rule `message` broken by the values of `keys` (the refused one first).
    pub fn rule(keys: &[&str], message: String) -> Self {
        Self::SetupRule { keys: keys.iter().map(|k| k.to_string()).collect(), message }
    }
}

/// The result of [`analyze`]: the smoothed gauge strains, the windows and the response.
#[derive(Clone, Debug, PartialEq)]
pub struct Analysis {
    /// Gauge strains after unit conversion and smoothing (tension positive).
    pub smoothed: GaugeSignals,
    /// The incident pulse in the incident gauge record (sample indices).
    pub window: PulseWindow,
    /// Delays of the reflected and transmitted windows after the incident window, s.
    pub delays: Delays,
    /// The three windows on the records' time axes, s.
    pub windows: GaugeWindows,
    /// The specimen response (compression positive).
    pub response: SpecimenResponse,
}

/// One record's analysis in a few numbers (a row of the summary table of a test campaign).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// The three windows on the records' time axes, s.
    pub windows: GaugeWindows,
    /// RMS of the equilibrium ratio over the loaded plateau ([`SpecimenResponse::equilibrium_rms`]).
    pub equilibrium_rms: f64,
    /// Mean 1-wave strain rate over the loaded plateau, 1/s.
    pub strain_rate_plateau: f64,
    /// Engineering strain at the end of the window.
    pub strain_final: f64,
    /// Largest 1-wave engineering stress, Pa.
    pub stress_peak: f64,
}

impl Analysis {
    /// The record's summary: windows, equilibrium, plateau strain rate, final strain, peak stress.
    pub fn summary(&self) -> Summary {
        let r = &self.response;
        let plateau = r.plateau();
        let rate = plateau.iter().map(|&i| r.strain_rate[i]).sum::<f64>() / plateau.len() as f64;
        Summary {
            windows: self.windows,
            equilibrium_rms: r.equilibrium_rms(),
            strain_rate_plateau: rate,
            strain_final: r.strain_eng.last().copied().unwrap_or(f64::NAN),
            stress_peak: r.stress_eng.iter().copied().fold(f64::NAN, f64::max),
        }
    }
}

impl GaugeSignals {
    /// Take columns `time_s`, `incident`, `transmitted` from a table; the time base must be
    /// uniform and increasing (the error names the file line of the first bad sample).
    pub fn from_table(table: &Table) -> Result<Self, SignalError> {
        Self::from_columns(table, &SignalColumns::default())
    }

    /// Take the named `columns` from a table, the time column converted to s; the time base
    /// must be uniform and increasing (the error names the file line of the first bad sample).
    pub fn from_columns(table: &Table, columns: &SignalColumns) -> Result<Self, SignalError> {
        let to_s = columns.time_unit.seconds();
        let time: Vec<f64> = table.column(&columns.time)?.iter().map(|t| t * to_s).collect();
        if let Some((sample, step, expected)) = pulses::uneven_sample(&time) {
            return Err(SignalError::UnevenTimeAt {
                line: table.line_of(sample),
                previous_line: table.line_of(sample - 1),
                time: time[sample],
                step,
                expected,
            });
        }
        Ok(Self {
            time,
            incident: table.column(&columns.incident)?.to_vec(),
            transmitted: table.column(&columns.transmitted)?.to_vec(),
        })
    }

    /// Refuse a strain (after scaling by `scale`) beyond [`limits::MAX_GAUGE_STRAIN`]
    /// ([`check_gauge_strain`]).
    fn check_magnitude(&self, scale: f64, volts: bool) -> Result<(), SignalError> {
        for (column, values) in [("incident", &self.incident), ("transmitted", &self.transmitted)] {
            check_gauge_strain(column, &self.time, values, scale, volts)?;
        }
        Ok(())
    }
}

/// Refuse a gauge record `values` of `column` at times `time` (s) whose strain (the values
/// times `scale`, the strain per volt for bridge volts, else 1) exceeds
/// [`limits::MAX_GAUGE_STRAIN`] in magnitude: an elastic bar never gets there, so the column is
/// in other units (microstrain, volts without a gauge factor); the error names the row and
/// the likely mistake. The check of `analyze` and of a model fit's gauge targets.
pub fn check_gauge_strain(
    column: &'static str,
    time: &[f64],
    values: &[f64],
    scale: f64,
    volts: bool,
) -> Result<(), SignalError> {
    let limit = limits::MAX_GAUGE_STRAIN;
    let Some(i) = values.iter().position(|v| (v * scale).is_nan() || (v * scale).abs() > limit)
    else {
        return Ok(());
    };
    let hint = if volts {
        "check gauges.gauge_factor, gauges.excitation and gauges.bridge (the columns are read as bridge volts)"
    } else if (values[i] * 1e-6).abs() <= limit {
        "microstrain? divide the column by 1e6 (the columns are strains, tension positive)"
    } else {
        "volts? give gauges.gauge_factor and gauges.excitation in the setup (the columns are read as strains)"
    };
    Err(SignalError::ImplausibleStrain {
        column,
        row: i + 1,
        time: time.get(i).copied().unwrap_or(f64::NAN),
        value: values[i] * scale,
        limit,
        hint,
    })
}

/// Analyse raw gauge records (strains, or bridge voltages if the setup has a gauge factor).
pub fn analyze(raw: &GaugeSignals, setup: &Setup) -> Result<Analysis, SignalError> {
    setup.validate()?;
    let dt = raw.sample_interval()?;
    let time = (raw.time[0], dt);
    let smoothed = smooth(raw, setup)?;
    let window = pulses::incident_window(&smoothed.incident, time, setup)?;
    let gauges = (&smoothed.incident[..], &smoothed.transmitted[..]);
    let delays = pulses::delays(gauges, time, window, setup)?;
    let faces = match setup.filter.dispersion {
        setup::Dispersion::None => {
            let (incident, transmitted) = (&smoothed.incident, &smoothed.transmitted);
            let records = FaceRecords { incident, reflected: incident, transmitted };
            pulses::align(&records, dt, window, delays)?
        }
        correction @ (setup::Dispersion::Bancroft | setup::Dispersion::TyasPope) => {
            let amplitude = correction == setup::Dispersion::TyasPope;
            let [incident, reflected, transmitted] =
                dispersion::to_faces(&smoothed, dt, setup, amplitude)?;
            let records = FaceRecords {
                incident: &incident,
                reflected: &reflected,
                transmitted: &transmitted,
            };
            pulses::align(&records, dt, window, delays)?
        }
    };
    let response = waves::analyze_waves(&faces, setup);
    let windows = GaugeWindows::new(time, window, delays);
    Ok(Analysis { smoothed, window, delays, windows, response })
}

/// The setup's Savitzky–Golay filter for a record of `samples` samples: its window no longer
/// than the record.
fn record_filter(setup: &Setup, samples: usize) -> Result<SavitzkyGolay, SignalError> {
    if setup.filter.window > samples {
        return Err(SignalError::FilterLimit {
            key: "window",
            value: setup.filter.window,
            what: format!("samples is longer than the record ({samples} samples)"),
        });
    }
    SavitzkyGolay::new(setup.filter.order, setup.filter.window / 2)
}

/// The gauge records in strain (bridge voltages converted), Savitzky–Golay smoothed.
/// The magnitudes (strain, not µstrain or volts) and the filter window against the record are
/// checked first.
fn smooth(raw: &GaugeSignals, setup: &Setup) -> Result<GaugeSignals, SignalError> {
    let volts = setup.strain_per_volt()?;
    let scale = volts.unwrap_or(1.0);
    raw.check_magnitude(scale, volts.is_some())?;
    let filter = record_filter(setup, raw.time.len())?;
    let smooth = |s: &[f64]| -> Result<Vec<f64>, SignalError> {
        filter.smooth(&s.iter().map(|v| v * scale).collect::<Vec<_>>())
    };
    Ok(GaugeSignals {
        time: raw.time.clone(),
        incident: smooth(&raw.incident)?,
        transmitted: smooth(&raw.transmitted)?,
    })
}
