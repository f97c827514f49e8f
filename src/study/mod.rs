//! Parameter studies: a study file (TOML or YAML) expands into cases that run in parallel,
//! each in its own folder, and the results are gathered into tables and plots.
//!
//! Flow: [`StudySpec::from_path`] (parse and check, before anything runs) → [`expand`] (cases
//! with stable ids) → [`run_study`] (parallel, resumable; a [`CaseRunner`] does one case) →
//! [`store`] (the case folders and summary.csv/.parquet, histories.parquet rebuilt from them),
//! [`write_study_plots`] (forces.png, Fig. 11 and 12, final_forces.png) and [`write_report`]
//! (report.html). On a cluster, [`slurm`] runs the same cases as a SLURM job array
//! ([`run_one`] per task, then [`gather`]).

mod engine;
mod expand;
mod overrides;
mod plots;
mod report;
pub mod slurm;
mod solver;
mod spec;
pub mod store;
mod sugar;
mod sweep_error;

pub use engine::{
    case_dir, gather, record, run_cases, run_one, run_study, CaseRunner, RunOptions, StudyReport,
};
pub use expand::{case_id, expand, plain, StudyCase};
pub use overrides::OverrideError;
pub use plots::{
    default_force_axis, spread_percent, write_study_plots, ANALYSIS_ERROR_PLOT, CONVERGENCE_PLOT,
    FINAL_FORCES_PLOT, FORCES_PLOT, FRICTION_PLOT, PAPER_FRICTION_SPREAD_PERCENT, STUDY_PLOTS,
};
pub use report::{write_report, REPORT_FILE};
pub use solver::SolverRunner;
pub use spec::{Axis, Overrides, PlotSpec, StudySpec, SweepMode};
pub use sweep_error::{SweepError, MAX_SWEEP_VALUES};

use std::path::PathBuf;

/// A bad study file, or a study whose results cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The study file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The study file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Syntax, unknown key or path, wrong type, empty axis, … (the message holds the line).
    #[error(transparent)]
    Parse(#[from] crate::shpb::case::CaseError),
    /// One expanded case is not valid (e.g. two overrides that conflict).
    #[error("{path}: case {index} of the expansion: {source}")]
    Case {
        /// The study file.
        path: PathBuf,
        /// 1-based position in the expansion.
        index: usize,
        /// What is wrong.
        source: OverrideError,
    },
    /// Writing a result file failed.
    #[error("{path}: {message}")]
    Output {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}
