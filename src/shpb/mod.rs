//! The SHPB model: case file, specimen between two rigid planes, forces f_i, f_t, f_a,
//! running one case into a folder, and the run's figures; with `loading.kind = "bars"` the
//! planes are the ends of elastic bars (`bars`) and the run analyses its own gauge records
//! (`analysis`).

pub(crate) mod analysis;
pub(crate) mod bars;
pub mod case;
pub(crate) mod figures;
pub mod model;
pub(crate) mod penalty;
pub(crate) mod render;
pub(crate) mod run;
pub(crate) mod summary;
pub(crate) mod time_step;
pub(crate) mod vtu_read;
mod warnings;

pub use analysis::initial_section;
pub use bars::{BarFaces, IncidentWave, PulseError, RECORD_LEAD_IN};
pub use case::Case;
pub use figures::{render_specimen, Force, ForceAxis, ForceHistory};
pub use model::{ModelError, ShpbModel};
pub use render::{render_run, RenderOptions};
pub use run::{run_case, snapshot, Progress, SetupError, FAILED_RUN_DIR, STAGING_DIR};
pub use summary::{
    ContactOnset, HistoryRow, RunStatus, RunSummary, SpringWatch, SummaryError, VirtualShpbSummary,
    BAR_HISTORY_COLUMNS, HISTORY_COLUMNS, SUMMARY_FILE,
};
pub use vtu_read::{parse_pvd, parse_vtu, read_vtu, VtuReadError};
