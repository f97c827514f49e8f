//! The virtual SHPB: elastic, non-dispersive 1D bars on both sides of the specimen, a striker
//! (or a measured incident pulse) and strain gauges, coupled to the MPM specimen through the
//! contact planes s_i and s_t (`[loading] kind = "bars"`).
//!
//! Sign convention here: strains and forces compression positive, face velocities positive
//! towards −y (the incident face towards the specimen, the transmitted face away from it).
//! The gauges and history.csv report strains tension positive, as a gauge records them.
//!
//! The bars are characteristic relations, not masses. With the incident wave ε_I(t) arriving
//! at s_i, the bar end there has `v_i = c0 (ε_I − ε_R)` and `F_i = E A (ε_I + ε_R)`, so
//! `F_i = 2 E A ε_I − Z v_i` with `Z = ρ c0 A`; at s_t, `v_t = c0 ε_T` and `F_t = Z v_t`. Each
//! face is an [`ImpedanceDrive`] of the contact: the model sets its load (2 E A ε_I, or 0)
//! before each step and the contact solves the face's motion together with its force (an
//! explicit velocity from the last step's force is unstable, see [`ImpedanceDrive`]).
//!
//! Time bases. The simulation starts (t = 0) when the first sample of the incident pulse
//! reaches s_i. The gauge record is on the time base of the incident gauge: the incident pulse
//! passes it at `τ_0` (the first sample's time of a measured pulse, [`RECORD_LEAD_IN`] for the
//! striker), its reflection `2 d_I / c0` later, and the transmitted pulse passes the other gauge
//! `(d_I + d_T) / c0` after τ_0 — the delays `analyze` shifts by. The record starts
//! [`RECORD_LEAD_IN`] before τ_0 and ends when the reflected and transmitted waves of the last
//! simulated instant have passed their gauges. A case may not run so long that a wave reflected
//! from a far bar end would reach a gauge within the record ([`record_time_limit`]).

use crate::limits::MAX_GAUGE_STRAIN;
use crate::mpm::ImpedanceDrive;
use crate::signal::{GaugeSignals, Setup, Table, TableError};

/// Quiet time in the gauge record before the incident pulse reaches the incident gauge, s.
pub const RECORD_LEAD_IN: f64 = 10e-6;

/// Largest |time| of a measured pulse's first sample, s: a record's own time base (a pulse
/// lasts microseconds to milliseconds); an absolute timestamp (1.7e9 s) leaves about 1e-7 s of
/// resolution, coarser than the samples.
pub const MAX_PULSE_START: f64 = 1.0;
/// A striker whose impedance exceeds the bar's makes a staircase of pulses; for the overlap
/// check it lasts until a step falls below this fraction of the first.
const STAIRCASE_END: f64 = 0.01;

/// The incident wave ε_I at s_i (compression positive) as a function of the time since it
/// arrived.
#[derive(Clone, Debug, PartialEq)]
pub enum IncidentWave {
    /// The striker's pulse: steps of `duration` s, the first of strain `amplitude`, each next
    /// one `ratio` times the last (only the first if `ratio <= 0`), averaged over `rise_time` s.
    Striker {
        /// Strain of the first step, `v Z_s / ((Z_s + Z) c0)`.
        amplitude: f64,
        /// Duration of one step, 2 L / c_s, s.
        duration: f64,
        /// `(Z_s − Z) / (Z_s + Z)`: the next step's strain over the last's.
        ratio: f64,
        /// Rise time of the pulse shaper, s (0 = the sharp pulse).
        rise_time: f64,
    },
    /// A measured pulse: strains (compression positive) at increasing times since its first
    /// sample (s), linear between samples, zero outside them.
    Measured {
        /// Times since the first sample, s.
        time: Vec<f64>,
        /// Incident strain, compression positive.
        strain: Vec<f64>,
    },
}

impl IncidentWave {
    /// The striker of `setup` (its velocity, length and rise time, its material and diameter
    /// or the bars') on the incident bar: the 1D impact of two bars.
    pub fn striker(setup: &Setup) -> IncidentWave {
        let (z_s, z) = (setup.striker_impedance(), setup.bar_impedance());
        IncidentWave::Striker {
            amplitude: setup.striker.velocity * z_s / ((z_s + z) * setup.wave_speed()),
            duration: setup.striker_pulse_duration(),
            ratio: (z_s - z) / (z_s + z),
            rise_time: setup.striker.rise_time,
        }
    }

    /// A measured incident pulse from a table with columns `time_s` (s, increasing) and
    /// `strain` (the incident gauge's strain, tension positive, so the pulse is negative).
    /// Returns the wave and the time of its first sample (s), τ_0 of the gauge record.
    pub fn measured(table: &Table) -> Result<(IncidentWave, f64), PulseError> {
        let time = table.column("time_s")?;
        let strain = table.column("strain")?;
        if time.len() < 2 {
            return Err(PulseError::TooShort { samples: time.len() });
        }
        if time[0].abs() > MAX_PULSE_START {
            return Err(PulseError::AbsoluteTime { line: table.line_of(0), time: time[0] });
        }
        if let Some(i) = (1..time.len()).find(|&i| time[i] <= time[i - 1]) {
            return Err(PulseError::TimeNotIncreasing {
                line: table.line_of(i),
                time: time[i],
                previous: time[i - 1],
            });
        }
        if let Some(i) = strain.iter().position(|s| s.abs() > MAX_GAUGE_STRAIN) {
            return Err(PulseError::Implausible { line: table.line_of(i), strain: strain[i] });
        }
        let peak =
            strain.iter().copied().fold(0.0, |m: f64, s| if s.abs() > m.abs() { s } else { m });
        if peak >= 0.0 {
            return Err(PulseError::NotCompressive { peak });
        }
        let t0 = time[0];
        let wave = IncidentWave::Measured {
            time: time.iter().map(|t| t - t0).collect(),
            strain: strain.iter().map(|s| -s).collect(),
        };
        Ok((wave, t0))
    }

    /// ε_I at `t` s after the wave's arrival (0 before), compression positive.
    pub fn strain(&self, t: f64) -> f64 {
        match self {
            IncidentWave::Striker { rise_time, .. } if *rise_time > 0.0 => {
                (self.integral(t) - self.integral(t - rise_time)) / rise_time
            }
            IncidentWave::Striker { amplitude, duration, ratio, .. } => {
                if t <= 0.0 {
                    return 0.0;
                }
                let step = (t / duration).ceil() - 1.0;
                match () {
                    _ if step == 0.0 => *amplitude,
                    _ if *ratio > 0.0 => amplitude * ratio.powf(step),
                    _ => 0.0,
                }
            }
            IncidentWave::Measured { time, strain } => interpolate(time, strain, t),
        }
    }

    /// `∫_0^t` of the sharp striker pulse (strain × s); 0 for a measured pulse.
    fn integral(&self, t: f64) -> f64 {
        let IncidentWave::Striker { amplitude: a, duration: d, ratio: r, .. } = *self else {
            return 0.0;
        };
        if t <= 0.0 {
            return 0.0;
        }
        if r <= 0.0 {
            return a * t.min(d);
        }
        let steps = (t / d).floor();
        let done = a * d * (1.0 - r.powf(steps)) / (1.0 - r);
        done + a * r.powf(steps) * (t - steps * d)
    }

    /// How long the pulse lasts at the face, s: the striker's steps until one falls below 1 %
    /// of the first, plus the rise time; a measured pulse's last sample time.
    pub fn duration(&self) -> f64 {
        match self {
            IncidentWave::Striker { duration, ratio, rise_time, .. } => {
                staircase_steps(*ratio) * duration + rise_time
            }
            IncidentWave::Measured { time, .. } => time.last().copied().unwrap_or(0.0),
        }
    }

    /// What [`IncidentWave::duration`] is made of, in words with its numbers: one step of
    /// 2 L / c_s plus the rise time for a striker no stiffer than the bars; a staircase of such
    /// steps for a heavier one; a measured pulse's last sample.
    pub fn duration_explained(&self) -> String {
        let number = crate::limits::approx;
        match self {
            IncidentWave::Striker { duration, ratio, rise_time, .. } if *ratio > 0.0 => format!(
                "a staircase of {} steps of 2 L / c_s = {} s, each {} times the strain of the last, counted until one falls below {} % of the first (the striker's impedance exceeds the bars'), plus the rise time {} s",
                staircase_steps(*ratio),
                number(*duration),
                number(*ratio),
                100.0 * STAIRCASE_END,
                number(*rise_time)
            ),
            IncidentWave::Striker { duration, rise_time, .. } => format!(
                "one step of 2 L / c_s = {} s plus the rise time {} s",
                number(*duration),
                number(*rise_time)
            ),
            IncidentWave::Measured { .. } => "the last sample time of the measured pulse".into(),
        }
    }
}

/// The steps of a striker's staircase of step ratio `ratio` until one falls below
/// [`STAIRCASE_END`] of the first (1 without a staircase).
fn staircase_steps(ratio: f64) -> f64 {
    if ratio > 0.0 {
        (STAIRCASE_END.ln() / ratio.ln()).ceil().max(1.0)
    } else {
        1.0
    }
}

/// Linear interpolation of samples `(x, y)` at `t` (x increasing); 0 outside them.
fn interpolate(x: &[f64], y: &[f64], t: f64) -> f64 {
    let (Some(&first), Some(&last)) = (x.first(), x.last()) else { return 0.0 };
    if !(t >= first && t <= last) {
        return 0.0;
    }
    let i = x.partition_point(|&xi| xi <= t).clamp(1, x.len() - 1);
    let f = (t - x[i - 1]) / (x[i] - x[i - 1]);
    y[i - 1] + f * (y[i] - y[i - 1])
}

/// A measured incident pulse that cannot drive the model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PulseError {
    /// The file cannot be read.
    #[error("cannot read it: {0}")]
    Unreadable(String),
    /// A column is missing or holds a value that is not finite.
    #[error(transparent)]
    Table(#[from] TableError),
    /// The first sample's time is an absolute timestamp, not a time within the record.
    #[error("line {line}: the first sample is at time_s = {time:e} s, beyond ±{} s: give times within the record (e.g. relative to its first sample), not absolute timestamps, whose rounding swallows the sample interval", MAX_PULSE_START)]
    AbsoluteTime {
        /// File line of the first sample.
        line: usize,
        /// Its time, s.
        time: f64,
    },
    /// Fewer than two samples.
    #[error("the pulse has {samples} samples; at least 2 are needed")]
    TooShort {
        /// Samples given.
        samples: usize,
    },
    /// The time column does not increase.
    #[error("line {line}: time_s = {time:e} s does not increase (the previous sample is at {previous:e} s)")]
    TimeNotIncreasing {
        /// 1-based file line.
        line: usize,
        /// Its time, s.
        time: f64,
        /// The previous sample's time, s.
        previous: f64,
    },
    /// A strain an elastic bar cannot carry.
    #[error("line {line}: strain = {strain:e} exceeds {MAX_GAUGE_STRAIN} in magnitude, beyond an elastic bar (microstrain? divide by 1e6; the column is a strain)")]
    Implausible {
        /// 1-based file line.
        line: usize,
        /// The strain.
        strain: f64,
    },
    /// The largest sample is tensile.
    #[error("the largest strain of the pulse, {peak:e}, is not compressive: gauge strains are tension positive, so an incident pulse is negative")]
    NotCompressive {
        /// The largest-magnitude strain.
        peak: f64,
    },
}

/// The quantities at the two specimen faces at one instant; strains tension positive (as a
/// gauge records them), velocities along −y (s_i towards the specimen, s_t away from it).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BarFaces {
    /// Incident wave ε_I at s_i, tension positive.
    pub strain_incident: f64,
    /// Reflected wave ε_R at s_i, tension positive.
    pub strain_reflected: f64,
    /// Transmitted wave ε_T at s_t, tension positive.
    pub strain_transmitted: f64,
    /// Velocity of s_i towards the specimen, m/s.
    pub v_i_m_per_s: f64,
    /// Velocity of s_t away from the specimen, m/s.
    pub v_t_m_per_s: f64,
    /// Work done on the specimen through s_i so far, ∫ F_i v_i dt = the incident minus the
    /// reflected wave's energy, J.
    pub bar_energy_in_j: f64,
    /// Energy carried off by the transmitted wave so far, ∫ F_t v_t dt, J.
    pub bar_energy_out_j: f64,
}

/// The bars of a bar-loaded model: the rig, the incident wave, and the face history.
#[derive(Clone, Debug)]
pub struct BarLoading {
    /// The rig (bars, gauges, striker) as in a setup file.
    pub setup: Setup,
    /// The incident wave at s_i.
    pub incident: IncidentWave,
    /// Time at which the incident pulse passes the incident gauge on the record's time base, s.
    pub record_origin: f64,
    /// The face quantities now.
    pub now: BarFaces,
    /// Simulated times of the face history, s.
    time: Vec<f64>,
    /// ε_R at s_i (compression positive) at those times.
    reflected: Vec<f64>,
    /// ε_T at s_t (compression positive) at those times.
    transmitted: Vec<f64>,
}

impl BarLoading {
    /// The bars of `setup` driven by `incident`, whose first sample passes the incident gauge at
    /// `record_origin` s; room for `steps` steps of history.
    pub fn new(setup: &Setup, incident: IncidentWave, record_origin: f64, steps: usize) -> Self {
        let history = |v: f64| {
            let mut h = Vec::with_capacity(steps + 1);
            h.push(v);
            h
        };
        BarLoading {
            setup: setup.clone(),
            incident,
            record_origin,
            now: BarFaces::default(),
            time: history(0.0),
            reflected: history(0.0),
            transmitted: history(0.0),
        }
    }

    /// Force of the incident bar on s_i at rest, `2 E A ε_I(t)`, N (the drive's load).
    pub fn incident_load(&self, t: f64) -> f64 {
        2.0 * self.axial_stiffness() * self.incident.strain(t)
    }

    /// E A of a bar, N.
    pub fn axial_stiffness(&self) -> f64 {
        self.setup.bars.youngs_modulus * self.setup.bar_area()
    }

    /// A drive at rest for s_i (loaded by the incident wave at `t`) or for s_t (unloaded).
    pub fn drive(&self, incident: bool, t: f64) -> ImpedanceDrive {
        let load = if incident { self.incident_load(t) } else { 0.0 };
        ImpedanceDrive::new(load, self.setup.bar_impedance())
    }

    /// Record the faces after a step of `dt` (s) that ended at `t` (s), from the drives of s_i
    /// and s_t (velocities along their normals, into the specimen).
    pub fn observe(
        &mut self,
        t: f64,
        dt: f64,
        incident: &ImpedanceDrive,
        transmitted: &ImpedanceDrive,
    ) {
        let c0 = self.setup.wave_speed();
        let e_i = self.incident.strain(t);
        let (v_i, v_t) = (incident.velocity, -transmitted.velocity);
        let (e_r, e_t) = (e_i - v_i / c0, v_t / c0);
        self.time.push(t);
        self.reflected.push(e_r);
        self.transmitted.push(e_t);
        let now = &mut self.now;
        *now = BarFaces {
            strain_incident: -e_i,
            strain_reflected: -e_r,
            strain_transmitted: -e_t,
            v_i_m_per_s: v_i,
            v_t_m_per_s: v_t,
            bar_energy_in_j: now.bar_energy_in_j + incident.force * v_i * dt,
            bar_energy_out_j: now.bar_energy_out_j + transmitted.force * v_t * dt,
        };
    }

    /// The two gauge records (tension positive strains, or bridge volts when the gauges have a
    /// gauge factor) on the incident gauge's time base, sampled every `gauges.sample_interval`
    /// from [`RECORD_LEAD_IN`] before the incident pulse until the waves of the last simulated
    /// instant have passed both gauges.
    pub fn gauge_signals(&self) -> GaugeSignals {
        let s = &self.setup;
        let c0 = s.wave_speed();
        let (d_i, d_t) = (s.gauges.incident_distance, s.gauges.transmitted_distance);
        let (delay_r, delay_t) = (2.0 * d_i / c0, (d_i + d_t) / c0);
        let t_end = self.time.last().copied().unwrap_or(0.0);
        let (span, dt) = record_span(s, self.record_origin, t_end);
        let start = self.record_origin - RECORD_LEAD_IN;
        let samples = record_samples(span, dt) as usize;
        let volts = s.strain_per_volt().ok().flatten().map_or(1.0, f64::recip);
        let time: Vec<f64> = (0..samples).map(|k| start + k as f64 * dt).collect();
        let face = |tau: f64| tau - self.record_origin;
        let incident = time
            .iter()
            .map(|&tau| {
                let reflected = interpolate(&self.time, &self.reflected, face(tau) - delay_r);
                -(self.incident.strain(face(tau)) + reflected) * volts
            })
            .collect();
        let transmitted = time
            .iter()
            .map(|&tau| -interpolate(&self.time, &self.transmitted, face(tau) - delay_t) * volts)
            .collect();
        GaugeSignals { time, incident, transmitted }
    }
}

/// The span (s) of the gauge records of a run simulated to `t_end` whose incident pulse passes
/// the incident gauge at `record_origin`, from [`RECORD_LEAD_IN`] before it to
/// [`gauge_record_end`], and their sampling interval (s).
pub fn record_span(setup: &Setup, record_origin: f64, t_end: f64) -> (f64, f64) {
    let start = record_origin - RECORD_LEAD_IN;
    (gauge_record_end(setup, record_origin, t_end) - start, setup.gauges.sample_interval)
}

/// Samples in a record of `span` s sampled every `interval` s (both ends included).
pub fn record_samples(span: f64, interval: f64) -> f64 {
    (span / interval * (1.0 + 1e-12)).floor() + 1.0
}

/// When the gauge record of a run simulated to `t_end` (s) ends on the incident gauge's time
/// base (s), the incident pulse passing that gauge at `record_origin` (s): once the reflected
/// and transmitted waves of the last instant have passed their gauges, `min(2 d_I, d_I + d_T)
/// / c0` after it.
pub fn gauge_record_end(setup: &Setup, record_origin: f64, t_end: f64) -> f64 {
    let (d_i, d_t) = (setup.gauges.incident_distance, setup.gauges.transmitted_distance);
    record_origin + t_end + (2.0 * d_i).min(d_i + d_t) / setup.wave_speed()
}

/// The longest simulated time (s) whose gauge record stays free of waves reflected from the
/// far bar ends, with the bar and gauge that limit it: the record ends `min(2 d_I, d_I + d_T)
/// / c0` after the last instant (when its reflected and transmitted waves have passed the
/// gauges), and the reflected wave, back from the incident bar's impact end, passes the
/// incident gauge `2 L_I / c0` after the incident pulse did; the transmitted wave, back from
/// the transmitter bar's far end, passes its gauge `(d_I + 2 L_T − d_T) / c0` after it.
pub fn record_time_limit(setup: &Setup) -> (f64, &'static str) {
    let c0 = setup.wave_speed();
    let (d_i, d_t) = (setup.gauges.incident_distance, setup.gauges.transmitted_distance);
    let tail = (2.0 * d_i).min(d_i + d_t);
    let incident = (2.0 * setup.bars.incident_length() - tail) / c0;
    let transmitted = (d_i + 2.0 * setup.bars.transmitted_length() - d_t - tail) / c0;
    if incident <= transmitted {
        (incident, "the reflected wave, back from the incident bar's impact end (bars.incident_length), reaches the incident gauge")
    } else {
        (transmitted, "the transmitted wave, back from the transmitter bar's far end (bars.transmitted_length), reaches the transmitter gauge")
    }
}

/// The incident wave and τ_0 of `setup`'s striker (no measured pulse).
pub fn striker_wave(setup: &Setup) -> (IncidentWave, f64) {
    (IncidentWave::striker(setup), RECORD_LEAD_IN)
}

/// The striker pulse and the gauge delays against the formulas they come from.
#[cfg(test)]
mod tests {
    use super::*;

    fn sharp(ratio: f64) -> IncidentWave {
        IncidentWave::Striker { amplitude: 1e-3, duration: 50e-6, ratio, rise_time: 0.0 }
    }

    #[test]
    fn striker_pulse_is_the_1d_impact_of_two_bars() {
        // Same bar and striker: ε = v / (2 c0) for 2 L / c0, nothing after.
        let setup = Setup::default();
        let c0 = (210e9_f64 / 7850.0).sqrt();
        let IncidentWave::Striker { amplitude, duration, ratio, .. } =
            IncidentWave::striker(&setup)
        else {
            unreachable!()
        };
        assert!((amplitude - setup.striker.velocity / (2.0 * c0)).abs() < 1e-15);
        assert!((duration - 2.0 * setup.striker.length / c0).abs() < 1e-15);
        assert!(ratio.abs() < 1e-15);
        // A heavier striker: steps of ratio (Z_s − Z)/(Z_s + Z); the impulse is the striker's
        // momentum ρ_s A_s L v (= E A ∫ε dt / c0).
        let wave = sharp(0.5);
        assert_eq!(wave.strain(25e-6), 1e-3);
        assert!((wave.strain(75e-6) - 0.5e-3).abs() < 1e-18);
        assert!((wave.strain(125e-6) - 0.25e-3).abs() < 1e-18);
        assert!((wave.integral(1.0) - 1e-3 * 50e-6 / 0.5).abs() < 1e-15);
        // A lighter striker separates after one step.
        assert_eq!(sharp(-0.3).strain(75e-6), 0.0);
        assert_eq!(sharp(-0.3).strain(0.0), 0.0);
    }

    #[test]
    fn rise_time_gives_ramps_and_keeps_the_impulse() {
        let wave = IncidentWave::Striker {
            amplitude: 2e-3,
            duration: 40e-6,
            ratio: 0.0,
            rise_time: 10e-6,
        };
        // Linear ramp over the rise time, plateau, linear fall ending at duration + rise.
        assert!((wave.strain(5e-6) - 1e-3).abs() < 1e-15);
        assert!((wave.strain(20e-6) - 2e-3).abs() < 1e-15);
        assert!((wave.strain(45e-6) - 1e-3).abs() < 1e-15);
        assert_eq!(wave.strain(51e-6), 0.0);
        let n = 10_000;
        let h = 60e-6 / n as f64;
        let impulse: f64 = (0..n).map(|k| wave.strain((k as f64 + 0.5) * h) * h).sum();
        assert!((impulse - 2e-3 * 40e-6).abs() < 1e-6 * 8e-8, "impulse {impulse}");
    }

    #[test]
    fn gauges_see_the_face_waves_after_their_transit_times() {
        // A sharp pulse (no rise time): the same strain everywhere on its plateau.
        let mut setup = Setup::default();
        setup.striker.rise_time = 0.0;
        let c0 = setup.wave_speed();
        let (wave, t0) = striker_wave(&setup);
        let mut bars = BarLoading::new(&setup, wave.clone(), t0, 10);
        // A face history with ε_R = 0.5 ε_I and ε_T = 0.25 ε_I up to 20 µs.
        let z = setup.bar_impedance();
        let dt = 1e-7;
        for k in 1..=200 {
            let t = k as f64 * dt;
            let e_i = wave.strain(t);
            let incident =
                ImpedanceDrive { velocity: c0 * 0.5 * e_i, ..ImpedanceDrive::new(0.0, z) };
            let transmitted = ImpedanceDrive { velocity: -c0 * 0.25 * e_i, ..incident };
            bars.observe(t, dt, &incident, &transmitted);
        }
        let g = bars.gauge_signals();
        let at = |v: &[f64], tau: f64| v[(tau / setup.gauges.sample_interval).round() as usize];
        let amp = wave.strain(1e-6);
        // The incident pulse at τ_0 + 10 µs; its reflection 2 d_I / c0 later; the transmitted
        // pulse (d_I + d_T) / c0 later at the other gauge (all tension positive).
        assert!((at(&g.incident, t0 + 10e-6) + amp).abs() < 1e-12);
        let tau_r = t0 + 2.0 * 0.75 / c0 + 10e-6;
        assert!((at(&g.incident, tau_r) + 0.5 * amp).abs() < 1e-9 * amp);
        let tau_t = t0 + 1.5 / c0 + 10e-6;
        assert!((at(&g.transmitted, tau_t) + 0.25 * amp).abs() < 1e-9 * amp);
        assert_eq!(at(&g.transmitted, t0 + 10e-6), 0.0);
        // The record ends when the last instant's waves have passed the gauges.
        let end = g.time.last().copied().unwrap_or(0.0);
        assert!((end - (t0 + 20e-6 + 1.5 / c0)).abs() <= setup.gauges.sample_interval);
        // The far-end limit of the seed's rig: 2 (l − d) / c0.
        let (limit, _) = record_time_limit(&setup);
        assert!((limit - 2.0 * 0.75 / c0).abs() < 1e-15);
    }
}
