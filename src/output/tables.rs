//! Study tables: summary.csv, summary.parquet (one row per case) and histories.parquet (long
//! format, one row per case and recorded instant), rebuilt from the case folders so that they
//! always agree with them. Every file is written atomically.

use super::atomic_write;
use crate::shpb::HISTORY_COLUMNS;
use polars::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Numeric summary columns taken from each case's summary.json, in table order.
pub const SUMMARY_NUMBER_COLUMNS: [&str; 12] = [
    "dt_s",
    "wall_s",
    "peak_f_i_N",
    "peak_f_t_N",
    "peak_f_a_N",
    "final_f_i_N",
    "final_f_t_N",
    "final_f_a_N",
    "final_height_m",
    "max_radius_m",
    "time_reached_s",
    "penalty_N_per_m",
];

/// Count summary columns (integers) taken from each case's summary.json.
pub const SUMMARY_COUNT_COLUMNS: [&str; 2] = ["n_particles", "n_steps"];

/// Status of a case whose folder has no summary.json (it never ran to the end).
pub const STATUS_MISSING: &str = "missing";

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

/// A table could not be built or written.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// Building or encoding the table failed.
    #[error("{path}: {source}")]
    Polars {
        /// The file being written.
        path: PathBuf,
        /// The cause.
        source: PolarsError,
    },
    /// Writing the file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// Rebuild summary.csv, summary.parquet and histories.parquet in `out_dir` from the case folders.
pub fn write_study_tables(out_dir: &Path, cases: &[CaseRecord]) -> Result<(), TableError> {
    let polars_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| TableError::Polars { path, source }
    };
    let summary_csv = out_dir.join("summary.csv");
    let mut summary = summary_frame(cases).map_err(polars_err(&summary_csv))?;
    write_csv(&summary_csv, &mut summary)?;
    write_parquet(&out_dir.join("summary.parquet"), &mut summary)?;
    let histories_path = out_dir.join("histories.parquet");
    let mut histories = histories_frame(cases).map_err(polars_err(&histories_path))?;
    write_parquet(&histories_path, &mut histories)
}

/// The summary table: case_id, one column per swept path, status, error, counts and forces.
pub fn summary_frame(cases: &[CaseRecord]) -> PolarsResult<DataFrame> {
    let summaries: Vec<Option<Value>> = cases.iter().map(|c| read_summary(&c.dir)).collect();
    let mut columns = vec![Column::new(
        "case_id".into(),
        cases.iter().map(|c| c.case_id.as_str()).collect::<Vec<_>>(),
    )];
    columns.extend(param_columns(cases));
    let status: Vec<&str> = summaries
        .iter()
        .map(|s| s.as_ref().and_then(|s| s["status"].as_str()).unwrap_or(STATUS_MISSING))
        .collect();
    columns.push(Column::new("status".into(), status));
    let error: Vec<Option<String>> = summaries.iter().map(summary_error).collect();
    columns.push(Column::new("error".into(), error));
    for name in SUMMARY_COUNT_COLUMNS {
        let values: Vec<Option<u64>> =
            summaries.iter().map(|s| s.as_ref().and_then(|s| s[name].as_u64())).collect();
        columns.push(Column::new(name.into(), values));
    }
    for name in SUMMARY_NUMBER_COLUMNS {
        let values: Vec<Option<f64>> =
            summaries.iter().map(|s| s.as_ref().and_then(|s| s[name].as_f64())).collect();
        columns.push(Column::new(name.into(), values));
    }
    DataFrame::new(cases.len(), columns)
}

/// The error text of a case: the runner's, or why there is no summary.
fn summary_error(summary: &Option<Value>) -> Option<String> {
    match summary {
        Some(s) => s["error"].as_str().map(str::to_string),
        None => Some("no summary.json: the case did not finish".into()),
    }
}

/// summary.json of a case folder, if it exists and parses.
pub fn read_summary(dir: &Path) -> Option<Value> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    serde_json::from_str(&text).ok()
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
                    values.iter().map(|v| (!v.is_null()).then(|| crate::study::plain(v))).collect();
                Column::new(path.into(), xs)
            }
        })
        .collect()
}

/// A case's force history as read from its history.csv.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    /// Column names (units in the names).
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<f64>>,
}

impl History {
    /// The column called `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.header.iter().position(|h| h == name)?;
        Some(self.rows.iter().map(|r| r[j]).collect())
    }
}

/// A case's history.csv: its header and the rows that parse completely (a run killed while
/// writing may leave a partial last line, which is skipped).
pub fn read_history(path: &Path) -> Option<History> {
    let text = std::fs::read_to_string(path).ok()?;
    let mut lines = text.lines();
    let header: Vec<String> = lines.next()?.split(',').map(|h| h.trim().to_string()).collect();
    let rows = lines
        .filter_map(|line| {
            let row: Option<Vec<f64>> =
                line.split(',').map(|x| x.trim().parse::<f64>().ok()).collect();
            row.filter(|r| r.len() == header.len())
        })
        .collect();
    Some(History { header, rows })
}

/// The long-format history table: case_id, then the history columns (the documented
/// [`HISTORY_COLUMNS`] first, then any others a runner wrote; null where a case lacks one).
pub fn histories_frame(cases: &[CaseRecord]) -> PolarsResult<DataFrame> {
    let histories: Vec<(&str, History)> = cases
        .iter()
        .filter_map(|c| Some((c.case_id.as_str(), read_history(&c.dir.join("history.csv"))?)))
        .collect();
    let mut names: Vec<String> = HISTORY_COLUMNS.iter().map(|s| s.to_string()).collect();
    for (_, h) in &histories {
        for h in &h.header {
            if !names.contains(h) {
                names.push(h.clone());
            }
        }
    }
    let ids: Vec<&str> =
        histories.iter().flat_map(|(id, h)| std::iter::repeat_n(*id, h.rows.len())).collect();
    let height = ids.len();
    let mut columns = vec![Column::new("case_id".into(), ids)];
    for name in &names {
        let values: Vec<Option<f64>> = histories
            .iter()
            .flat_map(|(_, h)| {
                let col = h.header.iter().position(|x| x == name);
                h.rows.iter().map(move |r| col.map(|j| r[j]))
            })
            .collect();
        columns.push(Column::new(name.as_str().into(), values));
    }
    DataFrame::new(height, columns)
}

/// Write `df` as CSV (header, comma separated) atomically.
pub fn write_csv(path: &Path, df: &mut DataFrame) -> Result<(), TableError> {
    let mut bytes = Vec::new();
    CsvWriter::new(&mut bytes)
        .finish(df)
        .map_err(|source| TableError::Polars { path: path.to_path_buf(), source })?;
    atomic_write(path, &bytes).map_err(|source| TableError::Io { path: path.to_path_buf(), source })
}

/// Write `df` as Parquet atomically.
pub fn write_parquet(path: &Path, df: &mut DataFrame) -> Result<(), TableError> {
    let mut bytes = Vec::new();
    ParquetWriter::new(&mut bytes)
        .finish(df)
        .map_err(|source| TableError::Polars { path: path.to_path_buf(), source })?;
    atomic_write(path, &bytes).map_err(|source| TableError::Io { path: path.to_path_buf(), source })
}
