//! What one SHPB run reports: the force history and the run summary.
//!
//! These are the contract between a run and everything downstream (the `run` outputs
//! history.csv and summary.json, the study engine's tables, plots).

use super::case::Case;
use serde::{Deserialize, Serialize};

/// Column names of history.csv, in order, units in the names.
pub const HISTORY_COLUMNS: [&str; 8] = [
    "time_s",
    "f_i_N",
    "f_t_N",
    "f_a_N",
    "displacement_m",
    "height_m",
    "kinetic_energy_J",
    "max_radius_m",
];

/// One recorded instant of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// Simulated time, s.
    pub time_s: f64,
    /// Contact force on the incident surface s_i, compression positive, N.
    pub f_i_n: f64,
    /// Contact force on the transmission surface s_t, compression positive, N.
    pub f_t_n: f64,
    /// Volume-averaged axial force A0 (1/V) Σ σ_yy v (Eq. 14), compression positive, N.
    pub f_a_n: f64,
    /// Displacement of s_i towards s_t, m.
    pub displacement_m: f64,
    /// Current distance between the planes, m.
    pub height_m: f64,
    /// Kinetic energy of the specimen, J.
    pub kinetic_energy_j: f64,
    /// Largest distance of a material point from the loading axis, m.
    pub max_radius_m: f64,
}

impl HistoryRow {
    /// The values in the order of [`HISTORY_COLUMNS`].
    pub fn values(&self) -> [f64; 8] {
        [
            self.time_s,
            self.f_i_n,
            self.f_t_n,
            self.f_a_n,
            self.displacement_m,
            self.height_m,
            self.kinetic_energy_j,
            self.max_radius_m,
        ]
    }
}

/// The summary of one run (summary.json); field names carry their units.
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// The fully resolved case that ran.
    pub case: Case,
    /// `"ok"` or `"failed"`.
    pub status: String,
    /// Why the run failed, if it did.
    pub error: Option<String>,
    /// Number of material points.
    pub n_particles: usize,
    /// Number of CPDI vertices (8 per particle).
    pub n_cpdi_vertices: usize,
    /// Time steps taken.
    pub n_steps: usize,
    /// Time step, s.
    pub dt_s: f64,
    /// Stable time step estimate, s.
    pub dt_stable_s: f64,
    /// Penalty stiffness used, N/m.
    pub penalty_N_per_m: f64,
    /// Wall-clock time, s.
    pub wall_s: f64,
    /// Simulated time reached, s.
    pub time_reached_s: f64,
    /// Largest f_i, N.
    pub peak_f_i_N: f64,
    /// Largest f_t, N.
    pub peak_f_t_N: f64,
    /// Largest f_a, N.
    pub peak_f_a_N: f64,
    /// f_i at the end, N.
    pub final_f_i_N: f64,
    /// f_t at the end, N.
    pub final_f_t_N: f64,
    /// f_a at the end, N.
    pub final_f_a_N: f64,
    /// Distance between the planes at the end, m.
    pub final_height_m: f64,
    /// Largest distance of a material point from the axis at the end, m.
    pub max_radius_m: f64,
}
