//! The study's results on disk: the case folders `cases/<id>/` and the tables rebuilt from
//! them, summary.csv, summary.parquet (one row per case) and histories.parquet (long format,
//! one row per case and recorded instant), so that the tables always agree with the folders.
//! Every file is written atomically.

use crate::output::frame::{write_csv, write_parquet, FrameError};
use crate::output::remove_files;
use crate::shpb::run::SIGNALS_FILE;
use crate::shpb::summary::HISTORY_FILE;
use crate::shpb::{RunSummary, SummaryError, HISTORY_COLUMNS};
use crate::signal::Table;
use polars::prelude::*;
use serde_json::Value;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

/// A table column drawn from a run summary: its name (unit in the name) and the field.
pub type SummaryColumn<T> = (&'static str, fn(&RunSummary) -> T);

/// Numeric summary columns, in table order.
/// A value that does not exist (NaN, e.g. `onset_s` of a specimen never held) is null.
pub const SUMMARY_NUMBER_COLUMNS: [SummaryColumn<f64>; 13] = [
    ("dt_s", |s| s.dt_s),
    ("wall_s", |s| s.wall_s),
    ("peak_f_i_N", |s| s.peak_f_i_n),
    ("peak_f_t_N", |s| s.peak_f_t_n),
    ("peak_f_a_N", |s| s.peak_f_a_n),
    ("final_f_i_N", |s| s.final_f_i_n),
    ("final_f_t_N", |s| s.final_f_t_n),
    ("final_f_a_N", |s| s.final_f_a_n),
    ("final_height_m", |s| s.final_height_m),
    ("max_radius_m", |s| s.max_radius_m),
    ("time_reached_s", |s| s.time_reached_s),
    ("penalty_N_per_m", |s| s.penalty_n_per_m),
    ("onset_s", |s| s.onset.map_or(f64::NAN, |o| o.time_s)),
];

/// Summary columns of bar-loaded cases (`virtual_shpb` in summary.json; null for the
/// paper's prescribed velocity, or where the self-analysis failed), in table order.
pub const SUMMARY_OPTIONAL_COLUMNS: [SummaryColumn<Option<f64>>; 8] = [
    ("analysis_error_max_rel", |s| virtual_shpb(s)?.analysis_error_max_rel),
    ("analysis_error_mean_rel", |s| virtual_shpb(s)?.analysis_error_mean_rel),
    ("analysis_error_rms_Pa", |s| virtual_shpb(s)?.analysis_error_rms_pa),
    ("equilibrium_ratio_mean_abs", |s| virtual_shpb(s)?.equilibrium_ratio_mean_abs),
    ("mean_strain_rate_1_s", |s| virtual_shpb(s)?.mean_strain_rate_1_s),
    ("bar_energy_in_J", |s| Some(virtual_shpb(s)?.bar_energy_in_j)),
    ("bar_energy_out_J", |s| Some(virtual_shpb(s)?.bar_energy_out_j)),
    ("energy_balance_rel", |s| Some(virtual_shpb(s)?.energy_balance_rel)),
];

/// The bar-loaded part of a summary, if any.
fn virtual_shpb(s: &RunSummary) -> Option<&crate::shpb::summary::VirtualShpbSummary> {
    s.virtual_shpb.as_ref()
}

/// Count summary columns (integers).
pub const SUMMARY_COUNT_COLUMNS: [SummaryColumn<usize>; 2] =
    [("n_particles", |s| s.n_particles), ("n_steps", |s| s.n_steps)];

/// Status of a case whose folder has no summary.json (it never ran to the end).
pub const STATUS_MISSING: &str = "missing";
/// Status of a case whose files do not agree (see [`CaseState::Corrupt`]).
pub const STATUS_CORRUPT: &str = "corrupt";

/// One case as the tables see it.
#[derive(Clone, Debug)]
pub struct CaseRecord {
    /// The case id (folder name under cases/).
    pub case_id: String,
    /// The swept parameters: (dotted path, value).
    pub params: Vec<(String, Value)>,
    /// The case folder holding summary.json and history.csv.
    pub dir: PathBuf,
}

/// What a case folder holds, checked: a summary is only believed when its history agrees.
#[derive(Clone, Debug)]
pub enum CaseState {
    /// No summary.json: the case never finished.
    Missing,
    /// The folder's files do not agree (a truncated, deleted or overwritten history, an
    /// unreadable summary): the case is not finished, and the reason says why.
    Corrupt(Corruption),
    /// A finished case (ok or failed) whose history has the rows and end time its summary states.
    Finished(Box<RunSummary>),
}

/// Why the files of a case folder do not agree.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Corruption {
    /// summary.json cannot be read or does not parse (the reader's message).
    #[error("{0}")]
    Summary(String),
    /// A file the summary states is missing or does not parse.
    #[error("{file} is missing or does not parse")]
    Unreadable {
        /// The file's name in the case folder.
        file: &'static str,
    },
    /// A file has another number of rows than the summary states.
    #[error("{file} has {rows} rows, summary.json states {stated}")]
    Rows {
        /// The file's name in the case folder.
        file: &'static str,
        /// Its data rows.
        rows: usize,
        /// The rows summary.json states.
        stated: usize,
    },
    /// The history ends at another time than the summary states.
    #[error("{HISTORY_FILE} ends at {last:e} s, summary.json states {reached:e} s")]
    EndTime {
        /// The history's last time, s.
        last: f64,
        /// The time summary.json states the run reached, s.
        reached: f64,
    },
}

impl CaseRecord {
    /// The case folder, checked: summary.json parses, history.csv (when the summary says it
    /// has rows) parses with exactly that many rows, ending at the time the summary reached,
    /// and a bar-loaded run's signals.csv parses with the rows the summary states.
    pub fn state(&self) -> CaseState {
        let summary = match RunSummary::read(&self.dir) {
            Ok(s) => s,
            Err(SummaryError::Io { source, .. }) if source.kind() == ErrorKind::NotFound => {
                return CaseState::Missing
            }
            Err(e) => return CaseState::Corrupt(Corruption::Summary(e.to_string())),
        };
        let checked = check_history(&summary, self.history().as_ref())
            .and_then(|()| check_signals(&summary, &self.dir));
        match checked {
            Ok(()) => CaseState::Finished(Box::new(summary)),
            Err(reason) => CaseState::Corrupt(reason),
        }
    }

    /// The case's summary, if the folder holds a finished case.
    pub fn summary(&self) -> Option<RunSummary> {
        match self.state() {
            CaseState::Finished(s) => Some(*s),
            _ => None,
        }
    }

    /// The case's summary if the run reached its end time.
    pub fn ok_summary(&self) -> Option<RunSummary> {
        self.summary().filter(RunSummary::is_ok)
    }

    /// The case's history.csv, if it exists and parses.
    pub fn history(&self) -> Option<Table> {
        let text = std::fs::read_to_string(self.dir.join(HISTORY_FILE)).ok()?;
        Table::parse(&text).ok()
    }
}

/// Does `history` agree with `summary` (row count and last time)?
fn check_history(summary: &RunSummary, history: Option<&Table>) -> Result<(), Corruption> {
    if summary.history_rows == 0 {
        return Ok(());
    }
    let Some(history) = history else {
        return Err(Corruption::Unreadable { file: HISTORY_FILE });
    };
    if history.len() != summary.history_rows {
        let (rows, stated) = (history.len(), summary.history_rows);
        return Err(Corruption::Rows { file: HISTORY_FILE, rows, stated });
    }
    let last = history.values("time_s").and_then(|t| t.last().copied()).unwrap_or(f64::NAN);
    let reached = summary.time_reached_s;
    if (last - reached).abs() > 1e-9 * reached.abs().max(1e-12) {
        return Err(Corruption::EndTime { last, reached });
    }
    Ok(())
}

/// Does a bar-loaded run's signals.csv (which a gauge fit reads) parse with the rows its
/// summary states (at least one where an older summary states none)?
fn check_signals(summary: &RunSummary, dir: &Path) -> Result<(), Corruption> {
    let Some(bars) = &summary.virtual_shpb else { return Ok(()) };
    let text = std::fs::read_to_string(dir.join(SIGNALS_FILE)).ok();
    let Some(signals) = text.and_then(|t| Table::parse(&t).ok()) else {
        return Err(Corruption::Unreadable { file: SIGNALS_FILE });
    };
    let stated = bars.signals_rows.unwrap_or(1);
    let rows = signals.len();
    if rows != stated && (bars.signals_rows.is_some() || rows == 0) {
        return Err(Corruption::Rows { file: SIGNALS_FILE, rows, stated });
    }
    Ok(())
}

/// The study tables in the study's output folder.
pub const TABLE_FILES: [&str; 3] = ["summary.csv", "summary.parquet", "histories.parquet"];

/// Remove the tables (and `also`, e.g. plots) from `out_dir`, so that a run that stops before
/// rebuilding them never leaves an earlier study's tables looking complete.
pub(crate) fn remove_tables(out_dir: &Path, also: &[&str]) -> std::io::Result<()> {
    remove_files(out_dir, TABLE_FILES.iter().chain(also).copied())
}

/// Rebuild summary.csv, summary.parquet and histories.parquet in `out_dir` from the case folders.
pub(crate) fn write_study_tables(out_dir: &Path, cases: &[CaseRecord]) -> Result<(), FrameError> {
    let polars_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| FrameError::Polars { path, source }
    };
    let [csv, parquet, histories] = TABLE_FILES.map(|name| out_dir.join(name));
    let mut summary = summary_frame(cases).map_err(polars_err(&csv))?;
    write_csv(&csv, &mut summary)?;
    write_parquet(&parquet, &mut summary)?;
    let histories_path = histories;
    let mut histories = histories_frame(cases).map_err(polars_err(&histories_path))?;
    write_parquet(&histories_path, &mut histories)
}

/// The summary table: case_id, one column per swept path, status, error, warnings, counts and
/// forces.
pub(crate) fn summary_frame(cases: &[CaseRecord]) -> PolarsResult<DataFrame> {
    let states: Vec<CaseState> = cases.iter().map(CaseRecord::state).collect();
    let summaries: Vec<Option<&RunSummary>> = states
        .iter()
        .map(|s| match s {
            CaseState::Finished(s) => Some(&**s),
            _ => None,
        })
        .collect();
    let mut columns = vec![Column::new(
        "case_id".into(),
        cases.iter().map(|c| c.case_id.as_str()).collect::<Vec<_>>(),
    )];
    columns.extend(param_columns(cases));
    let status: Vec<&str> = states.iter().map(status_of).collect();
    columns.push(Column::new("status".into(), status));
    let error: Vec<Option<String>> = states.iter().map(error_of).collect();
    columns.push(Column::new("error".into(), error));
    // The run's warnings (summary.json's `warnings`), joined by "; "; null if none.
    let warnings: Vec<Option<String>> = summaries
        .iter()
        .map(|s| s.filter(|s| !s.warnings.is_empty()).map(|s| s.warnings.join("; ")))
        .collect();
    columns.push(Column::new("warnings".into(), warnings));
    for (name, field) in SUMMARY_COUNT_COLUMNS {
        let values: Vec<Option<u64>> =
            summaries.iter().map(|s| s.map(|s| field(s) as u64)).collect();
        columns.push(Column::new(name.into(), values));
    }
    for (name, field) in SUMMARY_NUMBER_COLUMNS {
        let values: Vec<Option<f64>> =
            summaries.iter().map(|s| s.map(field).filter(|v| !v.is_nan())).collect();
        columns.push(Column::new(name.into(), values));
    }
    if summaries.iter().flatten().any(|s| s.virtual_shpb.is_some()) {
        for (name, field) in SUMMARY_OPTIONAL_COLUMNS {
            let values: Vec<Option<f64>> = summaries.iter().map(|s| s.and_then(field)).collect();
            columns.push(Column::new(name.into(), values));
        }
    }
    DataFrame::new(cases.len(), columns)
}

/// The status column: ok, failed, missing or corrupt.
fn status_of(state: &CaseState) -> &'static str {
    match state {
        CaseState::Missing => STATUS_MISSING,
        CaseState::Corrupt(_) => STATUS_CORRUPT,
        CaseState::Finished(s) => s.status.as_str(),
    }
}

/// The error column: the runner's reason, or why the folder holds no finished case.
fn error_of(state: &CaseState) -> Option<String> {
    match state {
        CaseState::Missing => Some("no summary.json: the case did not finish".into()),
        CaseState::Corrupt(reason) => Some(reason.to_string()),
        CaseState::Finished(s) => s.error.clone(),
    }
}

/// One column per swept path: Float64 if every value is a number, else String.
fn param_columns(cases: &[CaseRecord]) -> Vec<Column> {
    let Some(first) = cases.first() else { return Vec::new() };
    let lookup = |c: &CaseRecord, path: &str| -> Value {
        c.params.iter().find(|(p, _)| p == path).map(|(_, v)| v.clone()).unwrap_or(Value::Null)
    };
    let paths: Vec<&str> = first.params.iter().map(|(p, _)| p.as_str()).collect();
    paths
        .into_iter()
        .map(|path| {
            let values: Vec<Value> = cases.iter().map(|c| lookup(c, path)).collect();
            if values.iter().all(|v| v.is_number() || v.is_null()) {
                let xs: Vec<Option<f64>> = values.iter().map(Value::as_f64).collect();
                Column::new(path.into(), xs)
            } else {
                let xs: Vec<Option<String>> =
                    values.iter().map(|v| (!v.is_null()).then(|| super::plain(v))).collect();
                Column::new(path.into(), xs)
            }
        })
        .collect()
}

/// The long-format history table: case_id, then the history columns (the documented
/// [`HISTORY_COLUMNS`] first, then any others a runner wrote; null where a case lacks one).
pub(crate) fn histories_frame(cases: &[CaseRecord]) -> PolarsResult<DataFrame> {
    let histories: Vec<(&str, Table)> =
        cases.iter().filter_map(|c| Some((c.case_id.as_str(), c.history()?))).collect();
    let mut names: Vec<String> = HISTORY_COLUMNS.iter().map(|s| s.to_string()).collect();
    for (_, h) in &histories {
        for name in h.headers() {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
    }
    let ids: Vec<&str> =
        histories.iter().flat_map(|(id, h)| std::iter::repeat_n(*id, h.len())).collect();
    let height = ids.len();
    let mut columns = vec![Column::new("case_id".into(), ids)];
    for name in &names {
        let values: Vec<Option<f64>> = histories
            .iter()
            .flat_map(|(_, h)| {
                let column = h.values(name);
                (0..h.len()).map(move |i| column.map(|c| c[i]))
            })
            .collect();
        columns.push(Column::new(name.as_str().into(), values));
    }
    DataFrame::new(height, columns)
}
