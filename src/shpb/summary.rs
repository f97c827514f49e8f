//! What one SHPB run reports: the force history and the run summary.
//!
//! These are the contract between a run and everything downstream (the `run` outputs
//! history.csv and summary.json, the study engine's tables, plots).

use super::bars::BarFaces;
use super::case::Case;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The run's force history in its folder (columns [`HISTORY_COLUMNS`]).
pub const HISTORY_FILE: &str = "history.csv";
/// The run's summary in its folder, written last: its presence marks a finished run.
pub const SUMMARY_FILE: &str = "summary.json";

/// Column names of history.csv, in order, units in the names.
pub const HISTORY_COLUMNS: [&str; 13] = [
    "time_s",
    "f_i_N",
    "f_t_N",
    "f_a_N",
    "displacement_m",
    "height_m",
    "kinetic_energy_J",
    "max_radius_m",
    "elastic_energy_J",
    "plastic_dissipation_J",
    "contact_energy_J",
    "mean_temperature_K",
    "max_temperature_K",
];

/// The columns history.csv of a bar-loaded case has after [`HISTORY_COLUMNS`] (the fields of
/// [`BarFaces`]; strains are dimensionless, tension positive).
pub const BAR_HISTORY_COLUMNS: [&str; 7] = [
    "strain_incident",
    "strain_reflected",
    "strain_transmitted",
    "v_i_m_per_s",
    "v_t_m_per_s",
    "bar_energy_in_J",
    "bar_energy_out_J",
];

/// One recorded instant of a run; field names are the column names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct HistoryRow {
    /// Simulated time, s.
    pub time_s: f64,
    /// Contact force on the incident surface s_i, compression positive, N.
    #[serde(rename = "f_i_N")]
    pub f_i_n: f64,
    /// Contact force on the transmission surface s_t, compression positive, N.
    #[serde(rename = "f_t_N")]
    pub f_t_n: f64,
    /// Volume-averaged axial force A0 (1/V) Σ σ_yy v (Eq. 14), compression positive, N.
    #[serde(rename = "f_a_N")]
    pub f_a_n: f64,
    /// Displacement of s_i towards s_t, m.
    pub displacement_m: f64,
    /// Current distance between the planes, m.
    pub height_m: f64,
    /// Kinetic energy of the specimen, J.
    #[serde(rename = "kinetic_energy_J")]
    pub kinetic_energy_j: f64,
    /// Largest distance of a material point from the loading axis, m.
    pub max_radius_m: f64,
    /// Elastic energy stored in the specimen, Σ v0 Ψ, J.
    #[serde(rename = "elastic_energy_J")]
    pub elastic_energy_j: f64,
    /// Plastic work dissipated in the specimen so far, Σ v0 Σ_steps q Δα, J.
    #[serde(rename = "plastic_dissipation_J")]
    pub plastic_dissipation_j: f64,
    /// Elastic energy in the penalty springs of the contact, Σ |f|² / (2 κ), J.
    #[serde(rename = "contact_energy_J")]
    pub contact_energy_j: f64,
    /// Mass-weighted mean temperature of the specimen's points, K (adiabatic heating).
    #[serde(rename = "mean_temperature_K")]
    pub mean_temperature_k: f64,
    /// Highest temperature of a material point, K.
    #[serde(rename = "max_temperature_K")]
    pub max_temperature_k: f64,
    /// The bar quantities at the faces (bar-loaded cases).
    #[serde(skip)]
    pub bars: Option<BarFaces>,
}

impl HistoryRow {
    /// The values in the order of [`HISTORY_COLUMNS`], then, for a bar-loaded case, of
    /// [`BAR_HISTORY_COLUMNS`].
    pub fn values(&self) -> Vec<f64> {
        let mut values = vec![
            self.time_s,
            self.f_i_n,
            self.f_t_n,
            self.f_a_n,
            self.displacement_m,
            self.height_m,
            self.kinetic_energy_j,
            self.max_radius_m,
            self.elastic_energy_j,
            self.plastic_dissipation_j,
            self.contact_energy_j,
            self.mean_temperature_k,
            self.max_temperature_k,
        ];
        if let Some(b) = &self.bars {
            values.extend([
                b.strain_incident,
                b.strain_reflected,
                b.strain_transmitted,
                b.v_i_m_per_s,
                b.v_t_m_per_s,
                b.bar_energy_in_j,
                b.bar_energy_out_j,
            ]);
        }
        values
    }
}

/// The summary of one run (summary.json); field names carry their units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// The fully resolved case that ran.
    pub case: Case,
    /// Whether the run reached its end time.
    pub status: RunStatus,
    /// Why the run failed, if it did.
    pub error: Option<String>,
    /// Number of material points computed (of the modelled part with `specimen.symmetry`).
    pub n_particles: usize,
    /// Number of CPDI vertices (8 per particle).
    pub n_cpdi_vertices: usize,
    /// Time steps taken.
    pub n_steps: usize,
    /// Rows written to history.csv.
    pub history_rows: usize,
    /// Time step, s.
    pub dt_s: f64,
    /// Stable time step estimate, s.
    pub dt_stable_s: f64,
    /// Penalty stiffness used, N/m.
    #[serde(rename = "penalty_N_per_m")]
    pub penalty_n_per_m: f64,
    /// Wall-clock time, s.
    pub wall_s: f64,
    /// Simulated time reached, s.
    pub time_reached_s: f64,
    /// Largest f_i, N.
    #[serde(rename = "peak_f_i_N")]
    pub peak_f_i_n: f64,
    /// Largest f_t, N.
    #[serde(rename = "peak_f_t_N")]
    pub peak_f_t_n: f64,
    /// Largest f_a, N.
    #[serde(rename = "peak_f_a_N")]
    pub peak_f_a_n: f64,
    /// f_i at the end, N.
    #[serde(rename = "final_f_i_N")]
    pub final_f_i_n: f64,
    /// f_t at the end, N.
    #[serde(rename = "final_f_t_N")]
    pub final_f_t_n: f64,
    /// f_a at the end, N.
    #[serde(rename = "final_f_a_N")]
    pub final_f_a_n: f64,
    /// Distance between the planes at the end, m.
    pub final_height_m: f64,
    /// Largest distance of a material point from the axis at the end, m.
    pub max_radius_m: f64,
    /// When the specimen was first touched and from when it is held between both planes
    /// ([`ContactOnset`]); `None` if it never was (or in a summary written before the field).
    #[serde(default)]
    pub onset: Option<ContactOnset>,
    /// What a bar-loaded case measured of itself (absent for the paper's prescribed velocity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub virtual_shpb: Option<VirtualShpbSummary>,
    /// The model's warnings ([`crate::shpb::ShpbModel::warnings`]); absent if none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// The lowest stable step of the contact springs in contact during the run and when
    /// ([`crate::shpb::ShpbModel::spring_step`]); absent if no spring held at a check.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spring_step: Option<SpringWatch>,
}

/// The moment of contact, by which plots align runs (the seed paper's offset, Fig. 8 and 12):
/// with the threshold 1 % of the run's peak f_i (`crate::signal::onset::ONSET_FRACTION`),
/// the first recorded time from which f_i and f_t both stay above it to the end of the run.
/// A touch and bounce before that (point contact on coarse meshes) is not the onset; its
/// start is `first_contact_s`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactOnset {
    /// First contact on both planes: from this recorded time on, f_i and f_t stay above the
    /// threshold, s.
    pub time_s: f64,
    /// Distance between the planes at `time_s`, m: the specimen's held height, the reference
    /// of the engineering strain since onset, `(height_m − h) / height_m`.
    pub height_m: f64,
    /// First recorded time with f_i above the threshold (s_i first touches the specimen), s.
    pub first_contact_s: f64,
    /// The threshold, N.
    #[serde(rename = "threshold_N")]
    pub threshold_n: f64,
}

impl ContactOnset {
    /// The onset in a history given as columns (time_s, f_i_N, f_t_N, height_m, equal
    /// lengths); `None` if the specimen is not held at the end.
    pub fn find(time_s: &[f64], f_i_n: &[f64], f_t_n: &[f64], height_m: &[f64]) -> Option<Self> {
        use crate::signal::onset::{first_above, held_from, onset_threshold};
        let threshold = onset_threshold(f_i_n);
        let k = held_from(&[f_i_n, f_t_n], threshold)?;
        let first = first_above(f_i_n, threshold).unwrap_or(k);
        Some(ContactOnset {
            time_s: *time_s.get(k)?,
            height_m: *height_m.get(k)?,
            first_contact_s: *time_s.get(first)?,
            threshold_n: threshold,
        })
    }

    /// The onset in recorded history rows.
    pub fn of_rows(rows: &[HistoryRow]) -> Option<Self> {
        let column = |f: fn(&HistoryRow) -> f64| rows.iter().map(f).collect::<Vec<f64>>();
        Self::find(
            &column(|r| r.time_s),
            &column(|r| r.f_i_n),
            &column(|r| r.f_t_n),
            &column(|r| r.height_m),
        )
    }
}

/// A bar-loaded case's analysis of its own gauge signals against the material's homogeneous
/// curve (see `shpb::analysis`), and its energy balance at the end; field names carry units.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct VirtualShpbSummary {
    /// Why the signals could not be analysed or compared, if so (the fields below are then
    /// absent).
    pub analysis_failed: Option<String>,
    /// Largest |σ_analysed / σ_homogeneous − 1| over the plastic range.
    pub analysis_error_max_rel: Option<f64>,
    /// Mean σ_analysed / σ_homogeneous − 1 over the plastic range (positive: read too strong).
    pub analysis_error_mean_rel: Option<f64>,
    /// Root mean square of σ_analysed − σ_homogeneous over the plastic range, Pa.
    #[serde(rename = "analysis_error_rms_Pa")]
    pub analysis_error_rms_pa: Option<f64>,
    /// Mean |2 (F_front − F_back) / (F_front + F_back)| over the plastic range.
    pub equilibrium_ratio_mean_abs: Option<f64>,
    /// Mean analysed engineering strain rate over the plastic range, 1/s.
    pub mean_strain_rate_1_s: Option<f64>,
    /// The plastic range compared: from this true strain …
    pub compared_from_strain: Option<f64>,
    /// … to this one.
    pub compared_to_strain: Option<f64>,
    /// Work done on the specimen through s_i (incident minus reflected wave energy), J.
    #[serde(rename = "bar_energy_in_J")]
    pub bar_energy_in_j: f64,
    /// Energy carried off by the transmitted wave, J.
    #[serde(rename = "bar_energy_out_J")]
    pub bar_energy_out_j: f64,
    /// (in − out − elastic − kinetic − plastic − contact energy) / (in − out) at the end (the
    /// dissipation of friction, not tracked, is part of it).
    pub energy_balance_rel: f64,
    /// Rows of signals.csv (samples per gauge record), to check the file against.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signals_rows: Option<usize>,
}

/// How a run ended (`"ok"` or `"failed"` in summary.json).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunStatus {
    /// The run reached its end time.
    Ok,
    /// The run went unstable or could not start; `error` says why.
    Failed,
}

impl RunStatus {
    /// `"ok"` or `"failed"`, as in summary.json.
    pub fn as_str(self) -> &'static str {
        match self {
            RunStatus::Ok => "ok",
            RunStatus::Failed => "failed",
        }
    }
}

/// A summary.json that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum SummaryError {
    /// The file is missing or unreadable.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The file is not a run summary.
    #[error("{path}: not a run summary: {source}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: serde_json::Error,
    },
}

impl RunSummary {
    /// The summary of a run that failed before it produced one itself: status failed,
    /// `error`, the wall time, and zero counts and forces.
    pub fn failed(case: &Case, error: &str, wall_s: f64) -> RunSummary {
        RunSummary {
            case: case.clone(),
            status: RunStatus::Failed,
            error: Some(error.to_string()),
            n_particles: 0,
            n_cpdi_vertices: 0,
            n_steps: 0,
            history_rows: 0,
            dt_s: 0.0,
            dt_stable_s: 0.0,
            penalty_n_per_m: 0.0,
            wall_s,
            time_reached_s: 0.0,
            peak_f_i_n: 0.0,
            peak_f_t_n: 0.0,
            peak_f_a_n: 0.0,
            final_f_i_n: 0.0,
            final_f_t_n: 0.0,
            final_f_a_n: 0.0,
            final_height_m: 0.0,
            max_radius_m: 0.0,
            onset: None,
            virtual_shpb: None,
            warnings: Vec::new(),
            spring_step: None,
        }
    }

    /// True if the run reached its end time.
    pub fn is_ok(&self) -> bool {
        self.status == RunStatus::Ok
    }

    /// Read `dir`/summary.json.
    pub fn read(dir: &Path) -> Result<RunSummary, SummaryError> {
        let path = dir.join(SUMMARY_FILE);
        let text = std::fs::read_to_string(&path)
            .map_err(|source| SummaryError::Io { path: path.clone(), source })?;
        serde_json::from_str(&text).map_err(|source| SummaryError::Parse { path, source })
    }

    /// Write `dir`/summary.json atomically (last, so that it marks a finished run).
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let json = serde_json::to_vec_pretty(self).map_err(std::io::Error::other)?;
        crate::output::atomic_write(&dir.join(SUMMARY_FILE), &json)
    }
}

/// The contact springs' stable step as the run went: at every check of the model (every
/// `SPRING_CHECK_STEPS` steps), the Gershgorin bound of the springs in contact then on the nodal
/// masses then with the grid's term; the lowest is kept. The automatic step is chosen on the
/// springs of the start; a run whose step exceeds this one later (springs on lighter nodes, the
/// rim folding onto a plane) is warned.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpringWatch {
    /// The lowest stable step found, s.
    pub lowest_s: f64,
    /// The simulated time it was found at, s.
    pub at_s: f64,
}
