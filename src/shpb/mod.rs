//! The SHPB model: case file, specimen between two rigid planes, forces f_i, f_t, f_a,
//! running one case into a folder, and the run's figures; with `loading.kind = "bars"` the
//! planes are the ends of elastic bars ([`bars`]) and the run analyses its own gauge records
//! ([`analysis`]).

pub mod analysis;
pub mod bars;
pub mod case;
pub mod figures;
pub mod model;
pub mod penalty;
pub mod render;
pub mod run;
pub mod summary;
pub mod time_step;
pub mod vtu_read;
mod warnings;

pub use case::Case;
pub use model::{ModelError, ShpbModel};
pub use run::{run_case, Progress, SetupError};
pub use summary::{
    ContactOnset, HistoryRow, RunStatus, RunSummary, SpringWatch, SummaryError, HISTORY_COLUMNS,
};
