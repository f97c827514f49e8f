//! The embedded MPM solver as a [`CaseRunner`].

use super::engine::{failed_summary, CaseRunner};
use crate::output::run_dir::run_case_in_dir;
use crate::shpb::{Case, RunSummary};
use std::path::Path;

/// Runs a case with the embedded SHPB solver ([`run_case_in_dir`]); a case that cannot be set
/// up (e.g. its mesh cannot be built) is recorded as failed with the reason.
pub struct SolverRunner;

impl CaseRunner for SolverRunner {
    fn run(&self, case: &Case, dir: &Path, progress: &(dyn Fn(f64) + Sync)) -> RunSummary {
        let started = std::time::Instant::now();
        run_case_in_dir(case, dir, progress)
            .unwrap_or_else(|e| failed_summary(case, &format!("setup: {e}"), started))
    }
}
