//! Re-drawing a run folder's figures from its files (`shpb-study render DIR`): the picture of
//! every snapshot (snapshot_NNNN.vtu → snapshot_NNNN.png, the last also as specimen.png) and
//! the force plot from history.csv, against any [`ForceAxis`] and with an experiment overlaid.

use super::figures::{
    plot_forces, render_specimen, ExperimentForces, FigureError, ForceAxis, ForceHistory,
    SPECIMEN_PICTURE,
};
use super::run::{picture_title, snapshot_number, FORCES_PLOT, PVD_FILE};
use super::summary::{RunSummary, HISTORY_FILE};
use super::vtu_read::{parse_pvd, read_vtu, VtuReadError};
use crate::limits;
use crate::output::plot::PlotError;
use crate::signal::{Table, TableError};
use std::path::{Path, PathBuf};

/// What to draw.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// The force plot's abscissa.
    pub axis: ForceAxis,
    /// An experiment's forces to overlay.
    pub experiment: Option<ExperimentForces>,
}

/// What was drawn.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rendered {
    /// The pictures written, in time order.
    pub pictures: Vec<PathBuf>,
    /// Whether forces.png was drawn (the folder has a history.csv).
    pub forces: bool,
}

/// Why a folder's figures could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The folder holds neither a history.csv nor snapshots.
    #[error("{0}: not a run folder (no {HISTORY_FILE} and no snapshot_NNNN.vtu)")]
    NotARunFolder(PathBuf),
    /// A file of the folder cannot be read.
    #[error("{path}: {message}")]
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A snapshot cannot be read.
    #[error(transparent)]
    Snapshot(#[from] VtuReadError),
    /// The force plot cannot be drawn (the experiment does not fit, or writing failed).
    #[error("{path}: {source}")]
    Forces {
        /// The plot file.
        path: PathBuf,
        /// The cause.
        source: FigureError,
    },
    /// A picture cannot be drawn or written.
    #[error("{path}: {source}")]
    Picture {
        /// The picture file.
        path: PathBuf,
        /// The cause.
        source: PlotError,
    },
}

impl RenderError {
    /// True if the folder's files (or the experiment) are at fault, not the writing.
    pub fn is_bad_input(&self) -> bool {
        match self {
            RenderError::Forces { source, .. } => matches!(source, FigureError::Compare(_)),
            RenderError::Picture { .. } => false,
            _ => true,
        }
    }
}

/// Draw the figures of the run folder `dir` as `opts` says.
pub fn render_run(dir: &Path, opts: &RenderOptions) -> Result<Rendered, RenderError> {
    let snapshots = snapshots(dir)?;
    let history_path = dir.join(HISTORY_FILE);
    if snapshots.is_empty() && !history_path.is_file() {
        return Err(RenderError::NotARunFolder(dir.to_path_buf()));
    }
    let summary = RunSummary::read(dir).ok();
    let title =
        summary.as_ref().map_or_else(|| dir.display().to_string(), |s| picture_title(&s.case));
    let mut rendered = Rendered::default();
    for (k, (time, vtu)) in snapshots.iter().enumerate() {
        let piece = read_vtu(vtu)?;
        let title = match time {
            Some(t) => format!("{title}, t = {:.1} µs", t * 1e6),
            None => title.clone(),
        };
        let mut targets = vec![vtu.with_extension("png")];
        if k + 1 == snapshots.len() {
            targets.push(dir.join(SPECIMEN_PICTURE));
        }
        for path in targets {
            render_specimen(&path, &title, &piece)
                .map_err(|source| RenderError::Picture { path: path.clone(), source })?;
            rendered.pictures.push(path);
        }
    }
    rendered.forces = render_forces(dir, opts)?;
    Ok(rendered)
}

/// Draw forces.png of the run folder `dir` from its history.csv as `opts` says; false if the
/// folder has no history.csv.
pub fn render_forces(dir: &Path, opts: &RenderOptions) -> Result<bool, RenderError> {
    let history_path = dir.join(HISTORY_FILE);
    if !history_path.is_file() {
        return Ok(false);
    }
    let history = read_history(&history_path)?;
    let path = dir.join(FORCES_PLOT);
    plot_forces(&path, &history, opts.axis, opts.experiment.as_ref())
        .map_err(|source| RenderError::Forces { path, source })?;
    Ok(true)
}

/// A history.csv as force columns.
fn read_history(path: &Path) -> Result<ForceHistory, RenderError> {
    let input = |message: String| RenderError::Input { path: path.to_path_buf(), message };
    let text =
        limits::read_text(path, limits::MAX_TABLE_FILE_BYTES).map_err(|e| input(e.to_string()))?;
    let table = Table::parse(&text).map_err(|e: TableError| input(e.to_string()))?;
    ForceHistory::from_table(&table).map_err(|e| input(e.to_string()))
}

/// The snapshots of `dir` in order: (time from specimen.pvd if listed there, file).
fn snapshots(dir: &Path) -> Result<Vec<(Option<f64>, PathBuf)>, RenderError> {
    let input =
        |path: &Path, message: String| RenderError::Input { path: path.to_path_buf(), message };
    let entries = std::fs::read_dir(dir).map_err(|e| input(dir, e.to_string()))?;
    let mut files: Vec<(usize, PathBuf)> = entries
        .filter_map(|e| {
            let path = e.ok()?.path();
            let number = snapshot_number(path.file_name()?.to_str()?, ".vtu")?;
            Some((number, path))
        })
        .collect();
    files.sort();
    let pvd = dir.join(PVD_FILE);
    let times = if pvd.is_file() {
        let text = limits::read_text(&pvd, limits::MAX_CONFIG_FILE_BYTES)
            .map_err(|e| input(&pvd, e.to_string()))?;
        parse_pvd(&text).map_err(|m| input(&pvd, m))?
    } else {
        Vec::new()
    };
    let time_of = |path: &Path| {
        let name = path.file_name()?.to_str()?;
        times.iter().find(|(_, f)| f == name).map(|(t, _)| *t)
    };
    Ok(files.into_iter().map(|(_, path)| (time_of(&path), path)).collect())
}
