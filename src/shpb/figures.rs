//! The figures of one run, like the seed paper's: the forces f_i, f_t, f_a over time or
//! aligned at the moment of contact (Fig. 8, with an experiment's forces overlaid), and the
//! deformed specimen coloured by von Mises stress and plastic strain (Fig. 9b, 10).
//!
//! Three abscissae ([`ForceAxis`]): the simulated time t; the time since contact on both
//! planes t − t_on (the paper's offset in Fig. 8 and 12, [`ContactOnset`]); and the
//! engineering strain since onset, (h_on − h) / h_on, with h the distance of the planes.

use super::summary::{ContactOnset, HistoryRow};
use crate::output::picture::{draw_cell_fields, CellField, Cells, FieldPicture};
use crate::output::plot::{plot_panels, LineStyle, Mark, Panel, PlotError, Series};
use crate::output::vtu::VtuPiece;
use crate::signal::onset::{held_from, onset_threshold};
use crate::signal::{Table, TableError};
use serde::{Deserialize, Serialize};

/// The picture of the deformed specimen at the end of a run.
pub const SPECIMEN_PICTURE: &str = "specimen.png";

/// What a force plot is drawn against.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceAxis {
    /// The simulated time t, µs, from the start of loading; the moment of contact is marked.
    #[default]
    Time,
    /// The time since contact on both planes, t − t_on, µs (the paper's offset, Fig. 8, 12).
    Onset,
    /// The engineering strain since onset, (h_on − h) / h_on (1).
    Strain,
}

impl ForceAxis {
    /// The names accepted in files and on the command line.
    pub const NAMES: [&'static str; 3] = ["time", "onset", "strain"];

    /// The axis called `name` (one of [`ForceAxis::NAMES`]).
    pub fn from_name(name: &str) -> Option<ForceAxis> {
        match name {
            "time" => Some(ForceAxis::Time),
            "onset" => Some(ForceAxis::Onset),
            "strain" => Some(ForceAxis::Strain),
            _ => None,
        }
    }

    /// The axis label, with its unit; it says which axis it is.
    pub fn label(self) -> &'static str {
        match self {
            ForceAxis::Time => "time t (µs)",
            ForceAxis::Onset => "time since contact on both planes, t − t_on (µs)",
            ForceAxis::Strain => "engineering strain since onset, (h_on − h) / h_on (1)",
        }
    }

    /// A short name for titles.
    pub fn short(self) -> &'static str {
        match self {
            ForceAxis::Time => "over time",
            ForceAxis::Onset => "aligned at contact",
            ForceAxis::Strain => "over strain",
        }
    }
}

/// One of the three forces of a run (compression positive, N).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Force {
    /// f_i, the contact force on the incident surface s_i.
    Incident,
    /// f_t, the contact force on the transmission surface s_t.
    Transmission,
    /// f_a, the volume-averaged axial force of Eq. 14.
    Averaged,
}

impl Force {
    /// All three, in the paper's order.
    pub const ALL: [Force; 3] = [Force::Incident, Force::Transmission, Force::Averaged];

    /// The symbol, e.g. `f_i`.
    pub fn symbol(self) -> &'static str {
        match self {
            Force::Incident => "f_i",
            Force::Transmission => "f_t",
            Force::Averaged => "f_a",
        }
    }

    /// Its value at the end of a run, N.
    pub fn final_value(self, s: &super::RunSummary) -> f64 {
        match self {
            Force::Incident => s.final_f_i_n,
            Force::Transmission => s.final_f_t_n,
            Force::Averaged => s.final_f_a_n,
        }
    }

    /// The symbol with what it is, for legends.
    pub fn legend(self) -> &'static str {
        match self {
            Force::Incident => "f_i (incident surface)",
            Force::Transmission => "f_t (transmission surface)",
            Force::Averaged => "f_a (Eq. 14)",
        }
    }
}

/// A run's force history as columns (SI units), as history.csv holds it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceHistory {
    /// Simulated time, s.
    pub time_s: Vec<f64>,
    /// f_i, N.
    pub f_i_n: Vec<f64>,
    /// f_t, N.
    pub f_t_n: Vec<f64>,
    /// f_a, N.
    pub f_a_n: Vec<f64>,
    /// Distance of the planes, m.
    pub height_m: Vec<f64>,
}

impl ForceHistory {
    /// The columns of recorded rows.
    pub fn from_rows(rows: &[HistoryRow]) -> ForceHistory {
        let column = |f: fn(&HistoryRow) -> f64| rows.iter().map(f).collect();
        ForceHistory {
            time_s: column(|r| r.time_s),
            f_i_n: column(|r| r.f_i_n),
            f_t_n: column(|r| r.f_t_n),
            f_a_n: column(|r| r.f_a_n),
            height_m: column(|r| r.height_m),
        }
    }

    /// The columns of a history.csv table (time_s, f_i_N, f_t_N, f_a_N, height_m).
    pub fn from_table(table: &Table) -> Result<ForceHistory, TableError> {
        let column = |name: &str| table.column(name).map(<[f64]>::to_vec);
        Ok(ForceHistory {
            time_s: column("time_s")?,
            f_i_n: column("f_i_N")?,
            f_t_n: column("f_t_N")?,
            f_a_n: column("f_a_N")?,
            height_m: column("height_m")?,
        })
    }

    /// The recorded values of `force`, N.
    pub fn force(&self, force: Force) -> &[f64] {
        match force {
            Force::Incident => &self.f_i_n,
            Force::Transmission => &self.f_t_n,
            Force::Averaged => &self.f_a_n,
        }
    }

    /// The moment of contact ([`ContactOnset::find`]).
    pub fn onset(&self) -> Option<ContactOnset> {
        ContactOnset::find(&self.time_s, &self.f_i_n, &self.f_t_n, &self.height_m)
    }

    /// The abscissa of every row drawn on `axis`: all rows on the time axis (µs), the rows
    /// from the onset on for the aligned axes (µs since onset, or the strain). `None` when an
    /// aligned axis is asked for and there is no onset. Returns (first row, values).
    pub fn abscissa(
        &self,
        axis: ForceAxis,
        onset: Option<&ContactOnset>,
    ) -> Option<(usize, Vec<f64>)> {
        if axis == ForceAxis::Time {
            return Some((0, self.time_s.iter().map(|t| t * 1e6).collect()));
        }
        let onset = onset?;
        let first = self.time_s.iter().position(|&t| t >= onset.time_s)?;
        let x = match axis {
            ForceAxis::Onset => {
                self.time_s[first..].iter().map(|t| (t - onset.time_s) * 1e6).collect()
            }
            _ => self.height_m[first..]
                .iter()
                .map(|h| (onset.height_m - h) / onset.height_m)
                .collect(),
        };
        Some((first, x))
    }

    /// `force` in kN against `axis` as a series labelled `label` (`None` as for
    /// [`ForceHistory::abscissa`]).
    pub fn series(
        &self,
        force: Force,
        axis: ForceAxis,
        onset: Option<&ContactOnset>,
        label: impl Into<String>,
    ) -> Option<Series> {
        let (first, x) = self.abscissa(axis, onset)?;
        let y = self.force(force)[first..].iter().map(|f| f * 1e-3).collect();
        Some(Series::new(label, x, y))
    }
}

/// The marks of the moment of contact on the time axis: when s_i first touched (if that was
/// earlier: the specimen bounced off before it was held) and the onset.
pub fn onset_marks(onset: &ContactOnset) -> Vec<Mark> {
    let held = Mark {
        x: onset.time_s * 1e6,
        label: format!("held between both planes, t_on = {:.1} µs", onset.time_s * 1e6),
    };
    if onset.time_s - onset.first_contact_s < 1e-7 {
        return vec![held];
    }
    let touch = Mark {
        x: onset.first_contact_s * 1e6,
        label: format!("s_i first touches, {:.1} µs (bounces off)", onset.first_contact_s * 1e6),
    };
    vec![touch, held]
}

/// An experiment's forces to overlay (e.g. `analyze`'s stress_strain.csv): every column whose
/// name ends in `_N` against `time_s`, and `strain_eng` if the file has it.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentForces {
    /// Time, s.
    pub time_s: Vec<f64>,
    /// (column name, force in N), compression positive.
    pub forces: Vec<(String, Vec<f64>)>,
    /// Engineering strain (1), if the file has a `strain_eng` column.
    pub strain: Option<Vec<f64>>,
    /// The row from which every force stays above 1 % of their largest peak: the experiment's
    /// moment of contact, which is put on the run's.
    pub onset_row: usize,
}

/// Why an experiment's forces cannot be overlaid.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A column is missing or holds a value that is not a finite number.
    #[error(transparent)]
    Table(#[from] TableError),
    /// No column ends in `_N`.
    #[error("no force column: name the forces `<name>_N`, in N (the file has: {0})")]
    NoForces(String),
    /// The forces are not held at the end of the record.
    #[error("the forces do not stay above 1 % of their peak at the end of the record, so it has no moment of contact to align")]
    NoOnset,
    /// The strain axis needs the experiment's strain.
    #[error("drawing against strain needs a `strain_eng` column (the file has: {0})")]
    NoStrain(String),
}

impl ExperimentForces {
    /// The forces of `table` (columns `time_s` and `<name>_N`, optional `strain_eng`).
    pub fn from_table(table: &Table) -> Result<ExperimentForces, CompareError> {
        let time_s = table.column("time_s")?.to_vec();
        let mut forces = Vec::new();
        for name in table.headers().iter().filter(|h| h.ends_with("_N")) {
            forces.push((name.clone(), table.column(name)?.to_vec()));
        }
        if forces.is_empty() {
            return Err(CompareError::NoForces(table.headers().join(", ")));
        }
        let strain = match table.has("strain_eng") {
            true => Some(table.column("strain_eng")?.to_vec()),
            false => None,
        };
        let columns: Vec<&[f64]> = forces.iter().map(|(_, f)| f.as_slice()).collect();
        let peak = columns.iter().map(|f| onset_threshold(f)).fold(0.0, f64::max);
        let onset_row = held_from(&columns, peak).ok_or(CompareError::NoOnset)?;
        Ok(ExperimentForces { time_s, forces, strain, onset_row })
    }

    /// The experiment's series (kN, dashed) on `axis`, its moment of contact put on the
    /// run's `onset` (time axis: shifted to t_on; aligned: from 0; strain: its own strain).
    pub fn series(
        &self,
        axis: ForceAxis,
        onset: Option<&ContactOnset>,
    ) -> Result<Vec<Series>, CompareError> {
        let t_on = self.time_s[self.onset_row];
        let x: Vec<f64> = match axis {
            ForceAxis::Time => {
                let shift = onset.map_or(0.0, |o| o.time_s) - t_on;
                self.time_s.iter().map(|t| (t + shift) * 1e6).collect()
            }
            ForceAxis::Onset => self.time_s.iter().map(|t| (t - t_on) * 1e6).collect(),
            ForceAxis::Strain => match &self.strain {
                Some(e) => e.clone(),
                None => return Err(CompareError::NoStrain(self.column_names())),
            },
        };
        let first = if axis == ForceAxis::Time { 0 } else { self.onset_row };
        Ok(self
            .forces
            .iter()
            .enumerate()
            .map(|(k, (name, f))| Series {
                label: format!("experiment {name}"),
                x: x[first..].to_vec(),
                y: f[first..].iter().map(|v| v * 1e-3).collect(),
                style: LineStyle::Dashed,
                colour: Some(3 + k),
            })
            .collect())
    }

    fn column_names(&self) -> String {
        let mut names = vec!["time_s".to_string()];
        names.extend(self.forces.iter().map(|(n, _)| n.clone()));
        names.join(", ")
    }
}

/// Fig. 8: f_i, f_t and f_a of one run against `axis` (the moment of contact marked on the
/// time axis), with an experiment's forces overlaid (dashed) when given.
pub fn force_panel(
    history: &ForceHistory,
    axis: ForceAxis,
    experiment: Option<&ExperimentForces>,
) -> Result<Panel, CompareError> {
    let onset = history.onset();
    let mut series: Vec<Series> = Force::ALL
        .iter()
        .filter_map(|&f| history.series(f, axis, onset.as_ref(), f.legend()))
        .collect();
    if let Some(e) = experiment {
        series.extend(e.series(axis, onset.as_ref())?);
    }
    let marks = match (axis, &onset) {
        (ForceAxis::Time, Some(o)) => onset_marks(o),
        _ => Vec::new(),
    };
    let notes = match (axis, &onset) {
        (ForceAxis::Time, _) => Vec::new(),
        (_, Some(o)) => vec![format!(
            "aligned at t_on = {:.1} µs, h_on = {:.3} mm",
            o.time_s * 1e6,
            o.height_m * 1e3
        )],
        (_, None) => vec!["never held between both planes: nothing to align".into()],
    };
    Ok(Panel {
        title: format!("SHPB forces {} (compression positive)", axis.short()),
        x_label: axis.label().into(),
        y_label: "force (kN)".into(),
        series,
        marks,
        notes,
        ..Panel::default()
    })
}

/// Why a run's force plot was not drawn.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The experiment cannot be overlaid.
    #[error("--compare: {0}")]
    Compare(#[from] CompareError),
    /// Drawing or writing failed.
    #[error(transparent)]
    Plot(#[from] PlotError),
}

/// Draw [`force_panel`] into `path`.
pub fn plot_forces(
    path: &std::path::Path,
    history: &ForceHistory,
    axis: ForceAxis,
    experiment: Option<&ExperimentForces>,
) -> Result<(), FigureError> {
    Ok(plot_panels(path, &[force_panel(history, axis, experiment)?])?)
}

/// Fig. 9b/10: the deformed specimen of a snapshot (its cells, `von_mises_Pa` and
/// `plastic_strain`) as the mid-plane section through the axis (z = 0) and the outer surface
/// seen from +z, in MPa and 1, into the PNG at `path`. A field the snapshot lacks is skipped.
pub fn render_specimen(
    path: &std::path::Path,
    title: &str,
    piece: &VtuPiece,
) -> Result<FieldPicture, PlotError> {
    let field = |array: &str, name: &str, unit: &str, scale: f64| {
        let a = piece.cell_data.iter().find(|a| a.name == array && a.components == 1)?;
        let values = a.values.iter().map(|v| v * scale).collect();
        Some(CellField { name: name.into(), unit: unit.into(), values })
    };
    let fields: Vec<CellField> = [
        field("von_mises_Pa", "von Mises stress", "MPa", 1e-6),
        field("plastic_strain", "plastic strain α", "1", 1.0),
    ]
    .into_iter()
    .flatten()
    .collect();
    let cells = Cells { points: &piece.points, cells: &piece.cells };
    draw_cell_fields(path, title, cells, &fields, 0.0)
}
