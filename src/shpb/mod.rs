//! The SHPB model: case file, specimen between two rigid planes, forces f_i, f_t, f_a.

pub mod case;
pub mod model;
pub mod summary;

pub use case::Case;
pub use model::{ModelError, ShpbModel};
pub use summary::{HistoryRow, RunSummary, HISTORY_COLUMNS};
