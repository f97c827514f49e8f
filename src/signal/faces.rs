//! A record of the three waves at the specimen's faces: a lab's processed record (the waves
//! already separated and shifted to the faces) or a bar-loaded run's history.csv
//! (`strain_incident`, `strain_reflected`, `strain_transmitted`). Strains, tension positive.
//!
//! The analysis is that of gauge records from the windows on: the setup's Savitzky–Golay
//! filter smooths the three waves, the incident pulse is detected as in a gauge record (or
//! taken from `pulse.incident_start` / `pulse.incident_end`), and the reflected and
//! transmitted pulses are cut over the same span (they are aligned already, the delays are
//! zero). A record that starts inside the pulse, or ends inside it, is its own window there.

use super::pulses::{
    sample_at, uneven_sample, Delays, FacePulses, GaugeWindows, PulseWindow, TimeUnit,
};
use super::setup::{Alignment, Dispersion, Setup};
use super::{waves, Analysis, GaugeSignals, SignalError, Table};
use crate::limits;

/// Which columns of a table hold the time and the three waves, and the time's unit.
#[derive(Clone, Debug, PartialEq)]
pub struct WaveColumns {
    /// Name of the time column (default `time_s`).
    pub time: String,
    /// Unit of the time column (default s).
    pub time_unit: TimeUnit,
    /// Name of the incident wave's column at the front face (default `incident`).
    pub incident: String,
    /// Name of the reflected wave's column at the front face (default `reflected`).
    pub reflected: String,
    /// Name of the transmitted wave's column at the back face (default `transmitted`).
    pub transmitted: String,
}

impl Default for WaveColumns {
    fn default() -> Self {
        Self {
            time: "time_s".into(),
            time_unit: TimeUnit::Seconds,
            incident: "incident".into(),
            reflected: "reflected".into(),
            transmitted: "transmitted".into(),
        }
    }
}

/// The prefix of the wave columns of a bar-loaded run's history.csv (`strain_incident`, …):
/// a default column name that the table lacks is looked for with it.
pub const HISTORY_PREFIX: &str = "strain_";

/// Steps of a wave record's time column up to this multiple of its mean step are resampled
/// linearly onto the mean step (a run's history rows fall on the solver step nearest each
/// history interval, one or two steps apart); a longer step is a gap in the record.
pub const MAX_STEP_RATIO: f64 = 2.0;

/// True if `table` is a bar-loaded run's history (its three wave columns, no gauge columns).
pub fn is_history(table: &Table) -> bool {
    let waves = ["incident", "reflected", "transmitted"];
    !table.has("incident") && waves.iter().all(|w| table.has(&format!("{HISTORY_PREFIX}{w}")))
}

/// The three waves at the specimen's faces on a uniform time base, strains, tension positive.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceWaves {
    /// Sample times, s (uniform, increasing).
    pub time: Vec<f64>,
    /// Incident wave ε_I at the front face.
    pub incident: Vec<f64>,
    /// Reflected wave ε_R at the front face.
    pub reflected: Vec<f64>,
    /// Transmitted wave ε_T at the back face.
    pub transmitted: Vec<f64>,
}

impl FaceWaves {
    /// Take the named `columns` from a table (a name is matched exactly, else ignoring case
    /// and, for a default name, with `HISTORY_PREFIX`), the time converted to s. A time base
    /// whose steps vary (within `MAX_STEP_RATIO` of the mean) is resampled linearly onto the
    /// mean step; a gap, a step back or a strain beyond [`limits::MAX_GAUGE_STRAIN`] is
    /// refused naming its file line.
    pub fn from_columns(table: &Table, columns: &WaveColumns) -> Result<Self, SignalError> {
        let defaults = WaveColumns::default();
        let time_name = column_name(table, &columns.time, &defaults.time);
        let to_s = columns.time_unit.seconds();
        let time: Vec<f64> = table.column(&time_name)?.iter().map(|t| t * to_s).collect();
        if time.len() < 2 {
            return Err(SignalError::TooShort { samples: time.len(), needed: 2 });
        }
        let mut waves = Vec::with_capacity(3);
        for (wave, given, default) in [
            ("incident", &columns.incident, &defaults.incident),
            ("reflected", &columns.reflected, &defaults.reflected),
            ("transmitted", &columns.transmitted, &defaults.transmitted),
        ] {
            let values = table.column(&column_name(table, given, default))?;
            check_strain(wave, values, &time)?;
            waves.push(values);
        }
        let step = check_steps(table, &time_name, &time)?;
        let uniform: Vec<f64> = match uneven_sample(&time) {
            None => time.clone(),
            Some(_) => {
                let n = ((time[time.len() - 1] - time[0]) / step * (1.0 + 1e-12)).floor();
                (0..=n as usize).map(|k| time[0] + k as f64 * step).collect()
            }
        };
        let resampled = |v: &[f64]| uniform.iter().map(|&t| interpolate(&time, v, t)).collect();
        Ok(Self {
            incident: resampled(waves[0]),
            reflected: resampled(waves[1]),
            transmitted: resampled(waves[2]),
            time: uniform,
        })
    }
}

/// The table's column for `given`: itself, else the header equal to it ignoring ASCII case and
/// surrounding blanks, else (for a default name) the history's `strain_` column; `given` if
/// none is found (the lookup then names the missing column).
fn column_name(table: &Table, given: &str, default: &str) -> String {
    let wanted = given.trim();
    let found = table
        .headers()
        .iter()
        .find(|h| h.as_str() == wanted)
        .or_else(|| table.headers().iter().find(|h| h.trim().eq_ignore_ascii_case(wanted)));
    match found {
        Some(name) => name.clone(),
        None if given == default && table.has(&format!("{HISTORY_PREFIX}{default}")) => {
            format!("{HISTORY_PREFIX}{default}")
        }
        None => given.to_string(),
    }
}

/// Refuse a strain beyond [`limits::MAX_GAUGE_STRAIN`]: elastic bars never get there.
fn check_strain(wave: &'static str, values: &[f64], time: &[f64]) -> Result<(), SignalError> {
    let limit = limits::MAX_GAUGE_STRAIN;
    match values.iter().position(|v| v.abs() > limit) {
        Some(i) => Err(SignalError::ImplausibleStrain {
            column: wave,
            row: i + 1,
            time: time[i],
            value: values[i],
            limit,
            hint: "microstrain? divide the column by 1e6 (the waves are strains, tension positive)",
        }),
        None => Ok(()),
    }
}

/// The mean step of `time` (s), or the error at the first step that does not advance or
/// exceeds [`MAX_STEP_RATIO`] times it.
fn check_steps(table: &Table, column: &str, time: &[f64]) -> Result<f64, SignalError> {
    let mean = (time[time.len() - 1] - time[0]) / (time.len() - 1) as f64;
    let bad = time.windows(2).position(|w| {
        let step = w[1] - w[0];
        !(step > 0.0 && step <= MAX_STEP_RATIO * mean)
    });
    match bad {
        None if mean > 0.0 && mean.is_finite() => Ok(mean),
        found => {
            let i = found.map_or(1, |i| i + 1);
            Err(SignalError::TimeGap {
                column: column.to_string(),
                line: table.line_of(i),
                previous_line: table.line_of(i - 1),
                time: time[i],
                step: time[i] - time[i - 1],
                expected: mean,
            })
        }
    }
}

/// Linear interpolation of `(x, y)` (x increasing) at `t` inside `x`.
fn interpolate(x: &[f64], y: &[f64], t: f64) -> f64 {
    let i = x.partition_point(|&xi| xi <= t).clamp(1, x.len() - 1);
    let f = ((t - x[i - 1]) / (x[i] - x[i - 1])).clamp(0.0, 1.0);
    y[i - 1] + f * (y[i] - y[i - 1])
}

/// Analyse the waves at the faces: smoothed by the setup's filter, the incident window
/// detected (or given), the three pulses cut over it, Eq. 8. The setup's gauges and the
/// settings that carry or place pulses between gauges and faces (`filter.dispersion`,
/// `pulse.reflected_start`, `pulse.transmitted_start`, `pulse.align`) do not apply and are
/// refused.
pub fn analyze_faces(record: &FaceWaves, setup: &Setup) -> Result<Analysis, SignalError> {
    setup.validate()?;
    check_face_setup(setup)?;
    let n = record.time.len();
    if n < 2 {
        return Err(SignalError::TooShort { samples: n, needed: 2 });
    }
    let dt = (record.time[n - 1] - record.time[0]) / (n - 1) as f64;
    let filter = super::record_filter(setup, n)?;
    let incident = filter.smooth(&record.incident)?;
    let reflected = filter.smooth(&record.reflected)?;
    let transmitted = filter.smooth(&record.transmitted)?;
    let window = face_window(&incident, (record.time[0], dt), setup)?;
    let span = window.start..window.end;
    let faces = FacePulses {
        dt,
        incident: incident[span.clone()].to_vec(),
        reflected: reflected[span.clone()].to_vec(),
        transmitted: transmitted[span].to_vec(),
    };
    let response = waves::analyze_waves(&faces, setup);
    let delays = Delays { reflected: 0.0, transmitted: 0.0 };
    let windows = GaugeWindows::new((record.time[0], dt), window, delays);
    let smoothed = GaugeSignals { time: record.time.clone(), incident, transmitted };
    Ok(Analysis { smoothed, window, delays, windows, response })
}

/// Refuse the settings that place pulses between the gauges and the faces.
fn check_face_setup(setup: &Setup) -> Result<(), SignalError> {
    let p = &setup.pulse;
    let refused = [
        (setup.filter.dispersion != Dispersion::None, "filter.dispersion"),
        (p.reflected_start.is_some(), "pulse.reflected_start"),
        (p.transmitted_start.is_some(), "pulse.transmitted_start"),
        (p.align == Alignment::CrossCorrelation, "pulse.align"),
    ];
    match refused.iter().find(|(set, _)| *set) {
        Some((_, key)) => Err(SignalError::rule(
            &[key],
            format!(
                "{key} places pulses between the gauges and the specimen; the waves of a record \
                 at the faces are there already: leave it out of the setup"
            ),
        )),
        None => Ok(()),
    }
}

/// The incident window of the smoothed incident wave: where it exceeds `pulse.threshold` of
/// its peak, widened by one filter half-window each side within the record (a record that
/// starts or ends inside the pulse is the window there); `pulse.incident_start` /
/// `pulse.incident_end` replace the ends where given.
fn face_window(
    incident: &[f64],
    (time0, dt): (f64, f64),
    setup: &Setup,
) -> Result<PulseWindow, SignalError> {
    let no_pulse = |reason: String| SignalError::NoPulse { reason };
    let peak = incident.iter().fold(0.0_f64, |m, s| m.max(s.abs()));
    if !(peak.is_finite() && peak > 0.0) {
        return Err(no_pulse("the incident wave is zero or not finite".into()));
    }
    let level = setup.pulse.threshold * peak;
    let first = incident.iter().position(|s| s.abs() > level).unwrap_or(0);
    if incident[first] > 0.0 {
        return Err(no_pulse("the incident wave's first pulse is tensile, not compressive".into()));
    }
    let margin = setup.filter.window / 2;
    let last =
        incident[first..].iter().position(|s| -s <= level).map_or(incident.len(), |i| first + i);
    let n = incident.len();
    let index = |key, t| sample_at(key, t, (time0, dt), n);
    let p = &setup.pulse;
    let start = p
        .incident_start
        .map_or(Ok(first.saturating_sub(margin)), |t| index("incident_start", t))?;
    let end = p.incident_end.map_or(Ok((last + margin).min(n)), |t| index("incident_end", t))?;
    if end <= start + 1 {
        return Err(no_pulse(format!(
            "the incident window ({:e} s to {:e} s) holds fewer than two samples",
            time0 + start as f64 * dt,
            time0 + end as f64 * dt
        )));
    }
    Ok(PulseWindow { start, end })
}
