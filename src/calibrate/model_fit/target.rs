//! The measurement a model fit matches: a table with `time_s` and one or more signals, and the
//! comparison of a run's signals with it on the target's time base.
//!
//! Signals are force histories (`f_i_N`, `f_t_N`, `f_a_N`, the columns of a run's history.csv)
//! or, for a bar-loaded case, the two gauge records (`incident`, `transmitted`, gauge strains as
//! `analyze` reads them), which a bar-loaded run writes to [`SIGNALS_FILE`] on the incident
//! gauge's time base. Every signal names the run file and column it is compared with, so the
//! comparison does not depend on which it is.
//!
//! Residuals: at each target time `t_j` inside the window and for each signal `s`,
//! `r_sj = (m_s(t_j − shift) − y_sj) / S_s`, with `m_s` the run's signal interpolated linearly
//! between its recorded instants (constant before the first and after the last), `y` the target
//! and `S_s` the largest |y_s| inside the window, so residuals are dimensionless and signals of
//! different size weigh alike. The shift is 0, or with `--align onset` the difference of the
//! onsets ([`onset`]) of the first signal in target and run.

use crate::limits;
use crate::shpb::run::SIGNALS_FILE;
use crate::shpb::summary::HISTORY_FILE;
use crate::shpb::Case;
use crate::signal::{check_gauge_strain, Table, TableError};
use std::path::PathBuf;

use super::ModelFitError;

/// Why a point of a fit gives no model to compare: its run, the run's files, or the driver of
/// a homogeneous curve.
#[derive(Debug, thiserror::Error)]
pub enum EvaluationFailure {
    /// The point's case has a value outside its range: it is not run.
    #[error("outside the model: {0}")]
    OutsideModel(crate::shpb::case::CaseError),
    /// The run's summary cannot be read.
    #[error(transparent)]
    Summary(#[from] crate::shpb::summary::SummaryError),
    /// The run stopped before its end time (its summary's reason).
    #[error("{reason}")]
    Failed {
        /// Why the run stopped.
        reason: String,
    },
    /// A run file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A run file does not parse, or lacks a column the fit compares.
    #[error("{path}: {source}")]
    Table {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        source: TableError,
    },
    /// The first fitted signal of the run never rises, so it has no onset to align.
    #[error("the run's {column} is zero throughout: no onset")]
    NoOnset {
        /// The signal's column.
        column: &'static str,
    },
    /// The uniaxial driver failed on a homogeneous curve of the campaign.
    #[error("curve {name}: {source}")]
    Curve {
        /// The curve's name.
        name: String,
        /// Why the driver failed.
        source: crate::calibrate::CalibrateError,
    },
}

/// The smallest peak of a force target over the case's yield force `yield_stress · A0`: a
/// specimen that flows carries at least about its yield force (a start 10 × too strong still
/// passes), and a column in kN under an N header reads 1000 × too small.
pub const MIN_FORCE_OF_YIELD: f64 = 0.01;

/// Fraction of its peak |value| at which a signal's onset is taken (see [`onset`]).
pub const ONSET_FRACTION: f64 = 0.05;

/// One measured quantity that the model is fitted to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Signal {
    /// Contact force on the incident surface s_i, N (compression positive).
    IncidentForce,
    /// Contact force on the transmission surface s_t, N (compression positive).
    TransmissionForce,
    /// Volume-averaged axial force of Eq. 14, N (compression positive).
    AveragedForce,
    /// Incident-bar gauge strain (tension positive), for bar-loaded cases.
    IncidentGauge,
    /// Transmitter-bar gauge strain (tension positive), for bar-loaded cases.
    TransmittedGauge,
}

impl Signal {
    /// Every signal, forces first.
    pub const ALL: [Signal; 5] = [
        Self::IncidentForce,
        Self::TransmissionForce,
        Self::AveragedForce,
        Self::IncidentGauge,
        Self::TransmittedGauge,
    ];

    /// Name used by `--signal` (`f_i`, `f_t`, `f_a`, `incident`, `transmitted`).
    pub fn symbol(self) -> &'static str {
        match self {
            Self::IncidentForce => "f_i",
            Self::TransmissionForce => "f_t",
            Self::AveragedForce => "f_a",
            Self::IncidentGauge => "incident",
            Self::TransmittedGauge => "transmitted",
        }
    }

    /// Column in the target and in the run's file ([`Signal::run_file`]).
    pub fn column(self) -> &'static str {
        match self {
            Self::IncidentForce => "f_i_N",
            Self::TransmissionForce => "f_t_N",
            Self::AveragedForce => "f_a_N",
            Self::IncidentGauge => "incident",
            Self::TransmittedGauge => "transmitted",
        }
    }

    /// Unit of the signal (`N`, or `1` for a gauge strain; a case whose gauges have a gauge
    /// factor records bridge volts, and the target must be in the same).
    pub fn unit(self) -> &'static str {
        if self.is_gauge() {
            "1"
        } else {
            "N"
        }
    }

    /// True for the two bar gauges.
    pub fn is_gauge(self) -> bool {
        matches!(self, Self::IncidentGauge | Self::TransmittedGauge)
    }

    /// The file of a run folder that holds the model's signal: history.csv for the forces,
    /// `SIGNALS_FILE` for the gauges.
    pub fn run_file(self) -> &'static str {
        if self.is_gauge() {
            SIGNALS_FILE
        } else {
            HISTORY_FILE
        }
    }

    /// Parse `--signal`: a comma-separated list of `f_i`, `f_t`, `f_a`, `incident`,
    /// `transmitted`, where `gauges` stands for both gauges (no repeats, at least one).
    pub fn parse_list(list: &str) -> Result<Vec<Signal>, ModelFitError> {
        let mut signals = Vec::new();
        for name in list.split(',').map(str::trim) {
            let named: Vec<Signal> = if name == "gauges" {
                vec![Self::IncidentGauge, Self::TransmittedGauge]
            } else {
                let one = Self::ALL.into_iter().find(|s| s.symbol() == name);
                vec![one.ok_or_else(|| {
                    ModelFitError::BadOption(format!(
                        "--signal: unknown signal `{name}`: use f_i, f_t, f_a or gauges"
                    ))
                })?]
            };
            for signal in named {
                if signals.contains(&signal) {
                    return Err(ModelFitError::BadOption(format!(
                        "--signal: `{}` is listed twice",
                        signal.symbol()
                    )));
                }
                signals.push(signal);
            }
        }
        Ok(signals)
    }
}

/// A measured record: strictly increasing times and the signals on them.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Sample times, s, strictly increasing.
    pub time: Vec<f64>,
    /// The signals to fit, each with one value per time.
    pub signals: Vec<(Signal, Vec<f64>)>,
}

impl Target {
    /// The target in `table`: column `time_s` and the columns of `signals`, or, if `None`,
    /// of every signal the table has. Errors name the file line (or the columns there are).
    pub fn from_table(table: &Table, signals: Option<&[Signal]>) -> Result<Self, ModelFitError> {
        let time = table.column("time_s")?.to_vec();
        if let Some(row) = time.windows(2).position(|w| w[1] <= w[0]) {
            let line = table.line_of(row + 1);
            return Err(ModelFitError::Target(format!(
                "line {line}: time_s = {:e} does not increase (after {:e})",
                time[row + 1],
                time[row]
            )));
        }
        let chosen: Vec<Signal> = match signals {
            Some(s) => s.to_vec(),
            None => Signal::ALL.into_iter().filter(|s| table.has(s.column())).collect(),
        };
        if chosen.is_empty() {
            return Err(ModelFitError::Target(format!(
                "no signal column: a target needs time_s and any of f_i_N, f_t_N, f_a_N (or the \
                 gauges incident, transmitted); the file has: {}",
                table.headers().join(", ")
            )));
        }
        let signals = chosen
            .into_iter()
            .map(|s| Ok((s, table.column(s.column())?.to_vec())))
            .collect::<Result<Vec<_>, ModelFitError>>()?;
        Ok(Self { time, signals })
    }

    /// Refuse a target in other units than the model's: a gauge record beyond an elastic
    /// bar's strain (microstrain, volts; the check of `analyze`, [`check_gauge_strain`], in
    /// bridge volts when `case`'s gauges have a gauge factor) and a force whose peak stays
    /// below `MIN_FORCE_OF_YIELD` of `case`'s yield force on the initial section `area0`
    /// (m², as a run builds the specimen: kN under an N header).
    pub fn check_units(&self, case: &Case, area0: f64) -> Result<(), ModelFitError> {
        let refused = |e: crate::signal::SignalError| ModelFitError::Target(e.to_string());
        let per_volt = case.rig().strain_per_volt().map_err(refused)?;
        let yield_force = case.material.yield_stress * area0;
        for (signal, values) in &self.signals {
            if signal.is_gauge() {
                let scale = per_volt.unwrap_or(1.0);
                check_gauge_strain(signal.column(), &self.time, values, scale, per_volt.is_some())
                    .map_err(refused)?;
                continue;
            }
            let peak = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if peak > 0.0 && peak < MIN_FORCE_OF_YIELD * yield_force {
                return Err(ModelFitError::Target(format!(
                    "column `{}` peaks at {} N, below {} % of the case's yield force {} N (material.yield_stress = {} Pa on the specimen's {} m² section): kN under an N header? multiply the column by 1e3",
                    signal.column(),
                    limits::approx(peak),
                    100.0 * MIN_FORCE_OF_YIELD,
                    limits::approx(yield_force),
                    limits::approx(case.material.yield_stress),
                    limits::approx(area0)
                )));
            }
        }
        Ok(())
    }

    /// The fitted signals, in order.
    pub fn signal_list(&self) -> Vec<Signal> {
        self.signals.iter().map(|(s, _)| *s).collect()
    }
}

/// The part of the time base whose residuals count, `[start_s, end_s]`, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// First time, s.
    pub start_s: f64,
    /// Last time, s.
    pub end_s: f64,
}

impl std::str::FromStr for Window {
    type Err = ModelFitError;
    /// `T0,T1` in s with `0 <= T0 < T1`, both finite.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = |why: &str| {
            ModelFitError::BadOption(format!(
                "--window {text}: {why} (give T0,T1 in s with 0 <= T0 < T1)"
            ))
        };
        let (a, b) = text.split_once(',').ok_or_else(|| bad("needs two values"))?;
        let parse = |v: &str| v.trim().parse::<f64>().map_err(|_| bad("not a number"));
        let (start_s, end_s) = (parse(a)?, parse(b)?);
        if !(start_s.is_finite() && end_s.is_finite() && start_s >= 0.0 && end_s > start_s) {
            return Err(bad("out of range"));
        }
        Ok(Self { start_s, end_s })
    }
}

/// A run's signals as recorded (each with its own time column).
#[derive(Clone, Debug, PartialEq)]
pub struct RunSignals {
    /// Per fitted signal: the recorded times, s, and values.
    pub records: Vec<(Vec<f64>, Vec<f64>)>,
}

impl RunSignals {
    /// Read the fitted `signals` from the run folder `dir` (history.csv, or the gauge file).
    pub fn read(dir: &std::path::Path, signals: &[Signal]) -> Result<Self, EvaluationFailure> {
        let mut tables: Vec<(&str, Table)> = Vec::new();
        let mut records = Vec::with_capacity(signals.len());
        for signal in signals {
            let file = signal.run_file();
            let index = match tables.iter().position(|(f, _)| *f == file) {
                Some(index) => index,
                None => {
                    let path = dir.join(file);
                    let text = std::fs::read_to_string(&path)
                        .map_err(|source| EvaluationFailure::Io { path: path.clone(), source })?;
                    let table = Table::parse(&text)
                        .map_err(|source| EvaluationFailure::Table { path, source })?;
                    tables.push((file, table));
                    tables.len() - 1
                }
            };
            let table = &tables[index].1;
            let column = |name: &str| {
                table.column(name).map(<[f64]>::to_vec).map_err(|source| EvaluationFailure::Table {
                    path: PathBuf::from(file),
                    source,
                })
            };
            records.push((column("time_s")?, column(signal.column())?));
        }
        Ok(Self { records })
    }
}

/// The first time `|value|` reaches [`ONSET_FRACTION`] of its largest |value|, interpolated
/// linearly between the two samples around it (the moment of first contact, as the paper aligns
/// curves in its Fig. 8 and 12); `None` for a signal that is zero throughout.
pub fn onset(time: &[f64], values: &[f64]) -> Option<f64> {
    let peak = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    if !(peak > 0.0 && peak.is_finite()) {
        return None;
    }
    let level = ONSET_FRACTION * peak;
    let i = values.iter().position(|v| v.abs() >= level)?;
    if i == 0 {
        return Some(time[0]);
    }
    let (a, b) = (values[i - 1].abs(), values[i].abs());
    Some(time[i - 1] + (time[i] - time[i - 1]) * (level - a) / (b - a))
}

/// `values` at time `t`, interpolated linearly in `time` (increasing); the first or last value
/// outside the recorded span.
pub fn interpolate(time: &[f64], values: &[f64], t: f64) -> f64 {
    let i = time.partition_point(|&x| x <= t);
    if i == 0 {
        return values.first().copied().unwrap_or(0.0);
    }
    if i == time.len() {
        return values.last().copied().unwrap_or(0.0);
    }
    let (t0, t1) = (time[i - 1], time[i]);
    values[i - 1] + (values[i] - values[i - 1]) * (t - t0) / (t1 - t0)
}

/// How model and target are put on one time axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Align {
    /// The model's time is the target's time.
    #[default]
    None,
    /// Shift the model so that its onset coincides with the target's (`onset`).
    Onset,
}

impl std::str::FromStr for Align {
    type Err = ModelFitError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "onset" => Ok(Self::Onset),
            "none" => Ok(Self::None),
            other => {
                Err(ModelFitError::BadOption(format!("--align {other}: use `onset` (or `none`)")))
            }
        }
    }
}

/// The model on the target's time base: one value per target time and signal.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelCurves {
    /// Time shift applied to the model, s (target time = model time + shift).
    pub shift_s: f64,
    /// Per fitted signal, the model at every target time.
    pub values: Vec<Vec<f64>>,
}

/// The target prepared for residuals: the window's rows, the scales and the target onset.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    target: Target,
    rows: std::ops::Range<usize>,
    scales: Vec<f64>,
    target_onset: Option<f64>,
}

impl Comparison {
    /// Prepare `target` for residuals inside `window` (default: the whole record), aligned per
    /// `align`. The window must hold more points than `parameters`, and every signal must be
    /// nonzero in it.
    pub fn new(
        target: Target,
        window: Option<Window>,
        align: Align,
        parameters: usize,
    ) -> Result<Self, ModelFitError> {
        let t = &target.time;
        let (start, end) =
            window.map_or((f64::NEG_INFINITY, f64::INFINITY), |w| (w.start_s, w.end_s));
        let rows = t.partition_point(|&x| x < start)..t.partition_point(|&x| x <= end);
        if rows.len() <= parameters {
            return Err(ModelFitError::Target(format!(
                "{} target times inside the window cannot determine {parameters} parameters \
                 (need more points than parameters)",
                rows.len()
            )));
        }
        let mut scales = Vec::with_capacity(target.signals.len());
        for (signal, values) in &target.signals {
            let peak = values[rows.clone()].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            if peak <= 0.0 {
                return Err(ModelFitError::Target(format!(
                    "{} is zero everywhere inside the window",
                    signal.column()
                )));
            }
            scales.push(peak);
        }
        let target_onset = match align {
            Align::None => None,
            Align::Onset => {
                let (signal, values) = &target.signals[0];
                Some(onset(t, values).ok_or_else(|| {
                    ModelFitError::Target(format!("{} has no onset to align", signal.column()))
                })?)
            }
        };
        Ok(Self { target, rows, scales, target_onset })
    }

    /// The target.
    pub fn target(&self) -> &Target {
        &self.target
    }

    /// Target times inside the window, s.
    pub fn window_times(&self) -> &[f64] {
        &self.target.time[self.rows.clone()]
    }

    /// Number of residuals (window times × signals).
    pub fn len(&self) -> usize {
        self.rows.len() * self.target.signals.len()
    }

    /// True if there are no residuals (never, for a constructed comparison).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The rows of the target inside the window.
    pub fn rows(&self) -> std::ops::Range<usize> {
        self.rows.clone()
    }

    /// The model on the target's time base, shifted per the alignment and then by `delay`
    /// (s; the record's trigger delay: the model is compared `delay` later).
    pub fn model(&self, run: &RunSignals, delay: f64) -> Result<ModelCurves, EvaluationFailure> {
        let onset_shift = match self.target_onset {
            None => 0.0,
            Some(t_target) => {
                let (time, values) = &run.records[0];
                let t_model = onset(time, values).ok_or(EvaluationFailure::NoOnset {
                    column: self.target.signals[0].0.column(),
                })?;
                t_target - t_model
            }
        };
        let shift_s = onset_shift + delay;
        let values = run
            .records
            .iter()
            .map(|(time, values)| {
                self.target.time.iter().map(|&t| interpolate(time, values, t - shift_s)).collect()
            })
            .collect();
        Ok(ModelCurves { shift_s, values })
    }

    /// Residuals `√weight · (model − target) / σ_s` inside the window, signal by signal, with
    /// `sigmas` the noise level of each signal.
    pub fn weighted_residuals(&self, model: &ModelCurves, sigmas: &[f64], weight: f64) -> Vec<f64> {
        let root = weight.sqrt();
        let mut r = Vec::with_capacity(self.len());
        for (((_, target), curve), sigma) in
            self.target.signals.iter().zip(&model.values).zip(sigmas)
        {
            let rows = self.rows.clone();
            let factor = root / sigma;
            r.extend(curve[rows.clone()].iter().zip(&target[rows]).map(|(m, y)| factor * (m - y)));
        }
        r
    }

    /// Scaled residuals `(model − target) / S_s` inside the window, signal by signal.
    pub fn residuals(&self, model: &ModelCurves) -> Vec<f64> {
        let mut r = Vec::with_capacity(self.len());
        for (((_, target), curve), scale) in
            self.target.signals.iter().zip(&model.values).zip(&self.scales)
        {
            let rows = self.rows.clone();
            r.extend(curve[rows.clone()].iter().zip(&target[rows]).map(|(m, y)| (m - y) / scale));
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn onset_and_interpolation_follow_their_definitions() {
        // A ramp f = 1e4 (t − 2e-6) after 2 µs: 5 % of the peak 1e4·8e-6 is reached at
        // t = 2e-6 + 0.05 · 8e-6 = 2.4e-6 s, between samples.
        let time: Vec<f64> = (0..=10).map(|k| k as f64 * 1e-6).collect();
        let f: Vec<f64> = time.iter().map(|t| 1e4 * (t - 2e-6).max(0.0)).collect();
        let t_on = onset(&time, &f).unwrap();
        assert!((t_on - 2.4e-6).abs() < 1e-18, "{t_on}");
        assert_eq!(interpolate(&time, &f, 4.5e-6), 1e4 * 2.5e-6);
        assert_eq!(interpolate(&time, &f, -1.0), 0.0);
        assert_eq!(interpolate(&time, &f, 1.0), f[10]);
        assert_eq!(onset(&time, &[0.0; 11]), None);
    }

    #[test]
    fn residuals_are_scaled_per_signal_inside_the_window_and_shifted_by_onsets() {
        let time: Vec<f64> = (0..=20).map(|k| k as f64 * 1e-6).collect();
        // Ramps of 5 µs to a plateau, so that target and run have the same peak.
        let ramp = |delay: f64, slope: f64| -> Vec<f64> {
            time.iter().map(|t| slope * (t - delay).clamp(0.0, 5e-6)).collect()
        };
        let target = Target {
            time: time.clone(),
            signals: vec![
                (Signal::IncidentForce, ramp(3e-6, 1e9)),
                (Signal::AveragedForce, ramp(3e-6, 2e9)),
            ],
        };
        let window = "4.5e-6,15.5e-6".parse::<Window>().unwrap();
        let c = Comparison::new(target, Some(window), Align::Onset, 2).unwrap();
        assert_eq!(c.window_times().len(), 11);
        assert_eq!(c.len(), 22);
        // The run is the target 1 µs earlier and 10 % larger in the second signal: the onsets
        // (5 % of the same peak, 0.25 µs into each ramp) differ by 1 µs, and after that shift
        // only the 10 % remains, i.e. 0.1 · y / S at each point.
        let run = RunSignals {
            records: vec![(time.clone(), ramp(2e-6, 1e9)), (time.clone(), ramp(2e-6, 2.2e9))],
        };
        let model = c.model(&run, 0.0).unwrap();
        assert!((model.shift_s - 1e-6).abs() < 1e-18, "{}", model.shift_s);
        let r = c.residuals(&model);
        let scale = 2e9 * 5e-6;
        for (j, t) in c.window_times().iter().enumerate() {
            assert!(r[j].abs() < 1e-12, "{j}: {}", r[j]);
            let expected = 0.1 * 2e9 * (t - 3e-6).clamp(0.0, 5e-6) / scale;
            assert!((r[11 + j] - expected).abs() < 1e-12, "{j}: {} vs {expected}", r[11 + j]);
        }
    }

    /// A run without onset and a run file without the fitted column are told by their fields.
    #[test]
    fn a_run_that_cannot_be_compared_names_the_column_or_the_file() {
        let time: Vec<f64> = (0..=10).map(|k| k as f64 * 1e-6).collect();
        let target =
            Target { time: time.clone(), signals: vec![(Signal::IncidentForce, time.clone())] };
        let c = Comparison::new(target, None, Align::Onset, 1).unwrap();
        let flat = RunSignals { records: vec![(time.clone(), vec![0.0; time.len()])] };
        assert!(matches!(c.model(&flat, 0.0), Err(EvaluationFailure::NoOnset { column: "f_i_N" })));
        let dir = std::env::temp_dir().join(format!("shpb-run-signals-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(HISTORY_FILE), "time_s,f_t_N\n0,0\n").unwrap();
        match RunSignals::read(&dir, &[Signal::IncidentForce]) {
            Err(EvaluationFailure::Table {
                path,
                source: TableError::MissingColumn { wanted, .. },
            }) => {
                assert_eq!((path, wanted.as_str()), (PathBuf::from(HISTORY_FILE), "f_i_N"));
            }
            other => panic!("expected the missing column, got {other:?}"),
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn bad_lists_windows_and_targets_say_why() {
        assert_eq!(
            Signal::parse_list("f_a,gauges").unwrap(),
            vec![Signal::AveragedForce, Signal::IncidentGauge, Signal::TransmittedGauge]
        );
        assert!(Signal::parse_list("f_x").unwrap_err().to_string().contains("unknown signal"));
        assert!(Signal::parse_list("f_i,f_i").unwrap_err().to_string().contains("twice"));
        for bad in ["1e-6", "2e-6,1e-6", "-1e-6,1e-6", "a,b", "0,inf"] {
            let e = bad.parse::<Window>().unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains("0 <= T0 < T1"), "{bad}: {e}");
        }
        let table = Table::parse("time_s,f_i_N\n0,0\n1e-6,5\n1e-6,6\n").unwrap();
        let e = Target::from_table(&table, None).unwrap_err().to_string();
        assert!(e.contains("line 4") && e.contains("does not increase"), "{e}");
        let table = Table::parse("time_s,force\n0,0\n1e-6,5\n").unwrap();
        let e = Target::from_table(&table, None).unwrap_err().to_string();
        assert!(e.contains("no signal column") && e.contains("time_s, force"), "{e}");
        let e = Target::from_table(&table, Some(&[Signal::AveragedForce])).unwrap_err();
        assert!(e.to_string().contains("missing column `f_a_N`"), "{e}");
    }
}
