//! Pulse detection and time alignment (section 3.2).
//!
//! The incident gauge records the incident pulse ε_I and, `2 d_I / c0` later, the reflected pulse
//! ε_R; the transmitter gauge records ε_T `(d_I + d_T) / c0` after ε_I passed the incident gauge
//! (the specimen's own transit time, ~1 µs, is neglected as in Eq. 8). Only the incident pulse is
//! detected; the other two windows follow from the gauge distances, so all three pulses are
//! shifted to the specimen faces by the same exact delays and a detection error moves only the
//! origin of the strain integral, not the pairing of stress with strain.
//!
//! Where the threshold picks wrong, the setup's `[pulse]` times replace the detected incident
//! window and the computed delays; `align = "cross_correlation"` finds the reflected pulse's
//! delay from the records themselves (for a rig whose distances or c0 are not known well).

use super::setup::{Alignment, Setup};
use super::SignalError;

/// Unit of a record's time column.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TimeUnit {
    /// Seconds.
    #[default]
    Seconds,
    /// Milliseconds, 1e-3 s.
    Milliseconds,
    /// Microseconds, 1e-6 s.
    Microseconds,
}

impl TimeUnit {
    /// The unit in s.
    pub fn seconds(self) -> f64 {
        match self {
            TimeUnit::Seconds => 1.0,
            TimeUnit::Milliseconds => 1e-3,
            TimeUnit::Microseconds => 1e-6,
        }
    }
}

/// Which columns of a table hold the time and the two gauge signals, and the time's unit.
#[derive(Clone, Debug, PartialEq)]
pub struct SignalColumns {
    /// Name of the time column (default `time_s`).
    pub time: String,
    /// Unit of the time column (default s).
    pub time_unit: TimeUnit,
    /// Name of the incident-bar gauge column (default `incident`).
    pub incident: String,
    /// Name of the transmitter-bar gauge column (default `transmitted`).
    pub transmitted: String,
}

impl Default for SignalColumns {
    fn default() -> Self {
        Self {
            time: "time_s".into(),
            time_unit: TimeUnit::Seconds,
            incident: "incident".into(),
            transmitted: "transmitted".into(),
        }
    }
}

/// Raw gauge records on a uniform time base, strains with tension positive.
#[derive(Clone, Debug, PartialEq)]
pub struct GaugeSignals {
    /// Sample times, s (uniformly spaced, increasing).
    pub time: Vec<f64>,
    /// Incident-bar gauge strain.
    pub incident: Vec<f64>,
    /// Transmitter-bar gauge strain.
    pub transmitted: Vec<f64>,
}

impl GaugeSignals {
    /// The uniform sample interval Δt, s; the time column must increase by a constant step
    /// (within 0.1 % of the median step, see `uneven_sample`), and every value must be finite.
    pub fn sample_interval(&self) -> Result<f64, SignalError> {
        let n = self.time.len();
        if self.incident.len() != n || self.transmitted.len() != n {
            return Err(SignalError::ColumnLengths);
        }
        if n < 2 {
            return Err(SignalError::TooShort { samples: n, needed: 2 });
        }
        let finite = |i: usize| [self.time[i], self.incident[i], self.transmitted[i]];
        if let Some(row) = (0..n).position(|i| finite(i).iter().any(|v| !v.is_finite())) {
            return Err(SignalError::NotFinite { row: row + 1 });
        }
        if let Some((sample, _, _)) = uneven_sample(&self.time) {
            return Err(SignalError::UnevenTime { row: sample });
        }
        Ok((self.time[n - 1] - self.time[0]) / (n - 1) as f64)
    }
}

/// Largest relative deviation of a record's time step from its median step (0.1 %): a
/// record's clock is uniform to far better, and a step off by more is a lost or late sample.
pub const UNIFORM_STEP: f64 = 1e-3;

/// The first sample of `time` (index ≥ 1) whose step from its predecessor does not advance or
/// deviates from the record's step (the median step, so that one gap does not shift the
/// reference) by more than 0.1 %, with that step and the expected one. `None` for a uniform
/// record (and for fewer than 2 samples).
pub fn uneven_sample(time: &[f64]) -> Option<(usize, f64, f64)> {
    let mut steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    if steps.is_empty() {
        return None;
    }
    let middle = steps.len() / 2;
    let median = *steps.select_nth_unstable_by(middle, f64::total_cmp).1;
    let expected = if median > 0.0 && median.is_finite() { median } else { f64::NAN };
    time.windows(2).enumerate().find_map(|(i, w)| {
        let step = w[1] - w[0];
        let within = (step - expected).abs() <= UNIFORM_STEP * expected;
        let bad = step.is_nan() || step <= 0.0 || !within;
        bad.then_some((i + 1, step, expected))
    })
}

/// Where the incident pulse lies in the incident gauge record (sample indices, end exclusive).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PulseWindow {
    /// First sample of the pulse (including a margin of one filter half-window).
    pub start: usize,
    /// One past the last sample of the pulse (including the same margin).
    pub end: usize,
}

/// Find the compressive incident pulse in the smoothed incident gauge signal: the first sample
/// whose magnitude exceeds `threshold` × peak, widened to where the signal falls back below it, plus
/// `margin` samples on each side (the smoothing spreads a pulse front over about a half-window).
pub fn detect_incident(
    smoothed: &[f64],
    threshold: f64,
    margin: usize,
) -> Result<PulseWindow, SignalError> {
    let no_pulse = |reason: &str| SignalError::NoPulse { reason: reason.to_string() };
    let peak = smoothed.iter().fold(0.0_f64, |m, s| m.max(s.abs()));
    if !(peak.is_finite() && peak > 0.0) {
        return Err(no_pulse("the incident gauge signal is zero or not finite"));
    }
    let level = threshold * peak;
    let first = smoothed.iter().position(|s| s.abs() > level).unwrap_or(0);
    if smoothed[first] > 0.0 {
        return Err(no_pulse("the first pulse on the incident gauge is tensile, not compressive"));
    }
    let start = first.saturating_sub(margin);
    if start == 0 {
        return Err(no_pulse(
            "the incident pulse starts at the first samples: no quiet lead-in before it",
        ));
    }
    let below = smoothed[first..].iter().position(|s| -s <= level).map(|i| first + i);
    let last =
        below.ok_or_else(|| no_pulse("the incident pulse does not end within the record"))?;
    Ok(PulseWindow { start, end: (last + margin).min(smoothed.len()) })
}

/// Half-width of the cross-correlation search around 2 d_I / c0, as a fraction of it.
pub const CORRELATION_RANGE: f64 = 0.1;

/// The incident window: detected by [`detect_incident`] (margin one filter half-window), with
/// its start and end replaced by the setup's `pulse.incident_start` / `pulse.incident_end` where
/// given (both given: nothing is detected). `time0` is the time of the record's first sample, s.
pub fn incident_window(
    smoothed: &[f64],
    (time0, dt): (f64, f64),
    setup: &Setup,
) -> Result<PulseWindow, SignalError> {
    let p = &setup.pulse;
    let index = |key, t| sample_at(key, t, (time0, dt), smoothed.len());
    let detected = match (p.incident_start, p.incident_end) {
        (Some(_), Some(_)) => None,
        _ => Some(detect_incident(smoothed, p.threshold, setup.filter.window / 2)?),
    };
    let start = match p.incident_start {
        Some(t) => index("incident_start", t)?,
        None => detected.map_or(0, |w| w.start),
    };
    let end = match p.incident_end {
        Some(t) => index("incident_end", t)?,
        None => detected.map_or(0, |w| w.end),
    };
    if end <= start + 1 {
        return Err(SignalError::NoPulse {
            reason: format!(
                "the incident window ({:e} s to {:e} s) holds fewer than two samples",
                time0 + start as f64 * dt,
                time0 + end as f64 * dt
            ),
        });
    }
    Ok(PulseWindow { start, end })
}

/// The sample nearest time `t` (s) of a record of `samples` samples from `time0` at interval
/// `dt`; the setup's `pulse.<key>` lies outside the record otherwise.
pub fn sample_at(
    key: &'static str,
    t: f64,
    (time0, dt): (f64, f64),
    samples: usize,
) -> Result<usize, SignalError> {
    let last = time0 + samples.saturating_sub(1) as f64 * dt;
    if !(t >= time0 && t <= last) {
        return Err(SignalError::WindowOutside { key, value: t, first: time0, last });
    }
    Ok(((t - time0) / dt).round() as usize)
}

/// Delays of the reflected and transmitted windows after the incident window's start, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Delays {
    /// Reflected window at the incident gauge after the incident window, s.
    pub reflected: f64,
    /// Transmitted window at the transmitter gauge after the incident window, s.
    pub transmitted: f64,
}

/// The delays of the reflected and transmitted windows: from the setup's `reflected_start` /
/// `transmitted_start` where given, else 2 d_I / c0 and (d_I + d_T) / c0, or with
/// `align = "cross_correlation"` both from the records (see `correlated_delays`).
pub fn delays(
    (incident_gauge, transmitted_gauge): (&[f64], &[f64]),
    (time0, dt): (f64, f64),
    window: PulseWindow,
    setup: &Setup,
) -> Result<Delays, SignalError> {
    let c0 = setup.wave_speed();
    let (d_i, d_t) = (setup.gauges.incident_distance, setup.gauges.transmitted_distance);
    let t_incident = time0 + window.start as f64 * dt;
    let nominal = Delays { reflected: 2.0 * d_i / c0, transmitted: (d_i + d_t) / c0 };
    let p = &setup.pulse;
    let mut delays = match (p.align, p.reflected_start) {
        (Alignment::CrossCorrelation, None) => correlated_delays(
            (incident_gauge, transmitted_gauge),
            (window, dt),
            (nominal.reflected, nominal.transmitted),
        )?,
        _ => nominal,
    };
    if let Some(t) = p.reflected_start {
        delays.reflected = t - t_incident;
    }
    if let Some(t) = p.transmitted_start {
        if t < t_incident {
            return Err(SignalError::rule(
                &["pulse.transmitted_start"],
                format!(
                    "pulse.transmitted_start = {t:e} s is before the incident window's start \
                     ({t_incident:e} s)"
                ),
            ));
        }
        delays.transmitted = t - t_incident;
    }
    Ok(delays)
}

/// The delay (s) within ±[`CORRELATION_RANGE`] of `nominal` at which `record`, read from sample
/// `start` on, best matches `reference`: the lag where `Σ reference(i) record(start + i + lag)`
/// peaks, refined between samples by the parabola through the peak and its neighbours. `what`
/// names the pulse for the error when the peak lies on the edge of the range.
pub fn correlate(
    reference: &[f64],
    record: &[f64],
    (start, dt): (usize, f64),
    nominal: f64,
    what: &str,
) -> Result<f64, SignalError> {
    let end = start + reference.len();
    let lo = ((1.0 - CORRELATION_RANGE) * nominal / dt).ceil() as usize;
    let hi = (((1.0 + CORRELATION_RANGE) * nominal / dt).floor() as usize)
        .min(record.len().saturating_sub(end));
    if hi < lo + 2 {
        let needed = (end as f64 * dt) + (1.0 + CORRELATION_RANGE) * nominal;
        return Err(SignalError::RecordTooShort { needed });
    }
    let correlation = |lag: usize| -> f64 {
        reference.iter().zip(&record[start + lag..end + lag]).map(|(a, b)| a * b).sum::<f64>()
    };
    let values: Vec<f64> = (lo..=hi).map(correlation).collect();
    let best = (0..values.len()).fold(0, |b, i| if values[i] > values[b] { i } else { b });
    if best == 0 || best + 1 == values.len() || values[best] <= 0.0 {
        return Err(SignalError::NoPulse {
            reason: format!(
                "no {what} pulse correlates within ±{:.0} % of its nominal delay {nominal:e} s",
                CORRELATION_RANGE * 100.0
            ),
        });
    }
    let (a, b, c) = (values[best - 1], values[best], values[best + 1]);
    let offset = 0.5 * (a - c) / (a - 2.0 * b + c);
    Ok((lo + best) as f64 * dt + offset * dt)
}

/// The Gauss–Newton refinement of the two delays ends at a step below this, samples.
const SHIFT_RESOLUTION: f64 = 1e-6;

/// Delays by cross-correlation: the reflected pulse against the inverted incident pulse
/// (tensile where the incident is compressive), the transmitted pulse against ε_I + ε_R; then
/// both together by Gauss–Newton on the equilibrium residual Σ (ε_I + ε_R − ε_T)², which
/// vanishes at the true delays when the specimen is in equilibrium (Eq. 8's premise), whereas
/// the first correlation is biased by the shapes' difference (about a sample on a hardening
/// specimen).
fn correlated_delays(
    (incident_gauge, transmitted_gauge): (&[f64], &[f64]),
    (window, dt): (PulseWindow, f64),
    (nominal_r, nominal_t): (f64, f64),
) -> Result<Delays, SignalError> {
    let incident = &incident_gauge[window.start..window.end];
    let start = (window.start, dt);
    let inverted: Vec<f64> = incident.iter().map(|e| -e).collect();
    let reflected = correlate(&inverted, incident_gauge, start, nominal_r, "reflected")?;
    let shift = |delay: f64| window.start as f64 + delay / dt;
    let reflected_pulse =
        (0..incident.len()).map(|i| interpolate(incident_gauge, shift(reflected) + i as f64));
    let sum: Vec<f64> = incident.iter().zip(reflected_pulse).map(|(i, r)| i + r).collect();
    let transmitted = correlate(&sum, transmitted_gauge, start, nominal_t, "transmitted")?;
    // Gauss–Newton in the two shifts (samples), each step bounded by one sample and the
    // shifts kept where the windows fit.
    let (mut x_r, mut x_t) = (shift(reflected), shift(transmitted));
    let fits =
        |x: f64, record: &[f64]| x >= 1.0 && x + incident.len() as f64 + 1.0 < record.len() as f64;
    for _ in 0..8 {
        let (mut a, mut b, mut c, mut g_r, mut g_t) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (i, e_i) in incident.iter().enumerate() {
            let (p_r, p_t) = (x_r + i as f64, x_t + i as f64);
            let residual =
                e_i + interpolate(incident_gauge, p_r) - interpolate(transmitted_gauge, p_t);
            let slope_r =
                interpolate(incident_gauge, p_r + 0.5) - interpolate(incident_gauge, p_r - 0.5);
            let slope_t = -(interpolate(transmitted_gauge, p_t + 0.5)
                - interpolate(transmitted_gauge, p_t - 0.5));
            (a, b, c) = (a + slope_r * slope_r, b + slope_r * slope_t, c + slope_t * slope_t);
            (g_r, g_t) = (g_r + slope_r * residual, g_t + slope_t * residual);
        }
        let det = a * c - b * b;
        if !det.is_normal() {
            break;
        }
        let step_r = (-(c * g_r - b * g_t) / det).clamp(-1.0, 1.0);
        let step_t = (-(a * g_t - b * g_r) / det).clamp(-1.0, 1.0);
        if !(fits(x_r + step_r, incident_gauge) && fits(x_t + step_t, transmitted_gauge)) {
            break;
        }
        (x_r, x_t) = (x_r + step_r, x_t + step_t);
        if step_r.abs().max(step_t.abs()) < SHIFT_RESOLUTION {
            break;
        }
    }
    let delay = |x: f64| (x - window.start as f64) * dt;
    Ok(Delays { reflected: delay(x_r), transmitted: delay(x_t) })
}

/// The three windows on the records' time axes (s): where each pulse was cut at its gauge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaugeWindows {
    /// Incident pulse at the incident gauge, `[start, end]`, s.
    pub incident: [f64; 2],
    /// Reflected pulse at the incident gauge, `[start, end]`, s.
    pub reflected: [f64; 2],
    /// Transmitted pulse at the transmitter gauge, `[start, end]`, s.
    pub transmitted: [f64; 2],
}

impl GaugeWindows {
    /// The windows of an incident `window` (samples of a record starting at `time0`, interval
    /// `dt`) and its `delays`.
    pub fn new((time0, dt): (f64, f64), window: PulseWindow, delays: Delays) -> Self {
        let incident = [time0 + window.start as f64 * dt, time0 + window.end as f64 * dt];
        let after = |delay: f64| [incident[0] + delay, incident[1] + delay];
        Self {
            incident,
            reflected: after(delays.reflected),
            transmitted: after(delays.transmitted),
        }
    }
}

/// The records the three pulses are cut from, on one time base: the incident and reflected
/// pulses from the incident gauge (two records when a dispersion correction carries each its own
/// way), the transmitted pulse from the transmitter gauge.
#[derive(Clone, Copy, Debug)]
pub struct FaceRecords<'a> {
    /// Record holding the incident pulse.
    pub incident: &'a [f64],
    /// Record holding the reflected pulse.
    pub reflected: &'a [f64],
    /// Record holding the transmitted pulse.
    pub transmitted: &'a [f64],
}

/// The three pulses at the specimen faces on a common time base starting at the incident pulse's
/// arrival, tension positive.
#[derive(Clone, Debug, PartialEq)]
pub struct FacePulses {
    /// Sample interval Δt, s.
    pub dt: f64,
    /// Incident pulse ε_I at the front face.
    pub incident: Vec<f64>,
    /// Reflected pulse ε_R at the front face.
    pub reflected: Vec<f64>,
    /// Transmitted pulse ε_T at the back face.
    pub transmitted: Vec<f64>,
}

/// Cut the three pulses from the smoothed `records` (sample interval `dt`): the incident over
/// its `window`, the reflected and transmitted over the same span after their `delays`. The
/// reflected window must start after the incident window ends, and every window must fit in
/// the record.
pub fn align(
    records: &FaceRecords,
    dt: f64,
    window: PulseWindow,
    delays: Delays,
) -> Result<FacePulses, SignalError> {
    let duration = (window.end - window.start) as f64 * dt;
    if duration > delays.reflected {
        return Err(SignalError::Overlap { duration, travel: delays.reflected });
    }
    let record = (records.incident.len() - 1) as f64 * dt;
    let t_start = window.start as f64 * dt;
    let needed = t_start + delays.reflected.max(delays.transmitted) + duration;
    if needed > record {
        return Err(SignalError::RecordTooShort { needed });
    }
    let samples = window.end - window.start;
    let shifted = |signal: &[f64], delay: f64| -> Vec<f64> {
        (0..samples).map(|i| interpolate(signal, (t_start + delay) / dt + i as f64)).collect()
    };
    Ok(FacePulses {
        dt,
        incident: shifted(records.incident, 0.0),
        reflected: shifted(records.reflected, delays.reflected),
        transmitted: shifted(records.transmitted, delays.transmitted),
    })
}

/// Linear interpolation of `signal` at fractional sample position `x` (inside the record).
fn interpolate(signal: &[f64], x: f64) -> f64 {
    let i = (x.floor() as usize).min(signal.len() - 2);
    let f = x - i as f64;
    signal[i] * (1.0 - f) + signal[i + 1] * f
}

#[cfg(test)]
mod tests {
    use super::uneven_sample;

    #[test]
    fn the_offending_sample_is_found_even_after_a_large_gap() {
        let mut time: Vec<f64> = (0..100).map(|i| i as f64 * 1e-7).collect();
        assert_eq!(uneven_sample(&time), None);
        time[40] += 0.5e-7; // sample 40 is late
        assert_eq!(uneven_sample(&time).map(|u| u.0), Some(40));
        let mut gap: Vec<f64> = (0..100).map(|i| i as f64 * 1e-7).collect();
        gap[70..].iter_mut().for_each(|t| *t += 1.0); // a one-second gap before sample 70
        assert_eq!(uneven_sample(&gap).map(|u| u.0), Some(70));
        let back = [0.0, 1.0, 2.0, 1.5, 4.0];
        assert_eq!(uneven_sample(&back).map(|u| u.0), Some(3));
    }
}
