//! Running one case into a folder: `history.csv`, `summary.json`, the VTU/PVD series, the
//! force plot and the picture of the deformed specimen at the end; a bar-loaded case also
//! writes its gauge records `signals.csv` (the input of `analyze`), analyses them
//! (`stress_strain.csv`, `analysis.png` with the material's homogeneous curve) and reports the
//! analysis error in its summary.
//!
//! `summary.json` is written last and atomically, so its presence marks a finished case.

use super::analysis::{analysis_panels, analysis_setup, compare, Comparison, ComparisonError};
use super::bars::{IncidentWave, PulseError};
use super::figures::{plot_forces, render_specimen, ForceAxis, ForceHistory, SPECIMEN_PICTURE};
use super::model::{self, ShpbModel};
use super::summary::{
    ContactOnset, HistoryRow, RunStatus, RunSummary, VirtualShpbSummary, BAR_HISTORY_COLUMNS,
    HISTORY_COLUMNS, HISTORY_FILE, SUMMARY_FILE,
};
use super::{Case, ModelError};
use crate::material::von_mises;
use crate::mesh::Symmetry;
use crate::output::plot::plot_panels;
use crate::output::vtu::{write_pvd, write_vtu, DataArray, VtuFormat, VtuPiece};
use crate::output::{atomic_write, csv};
use crate::signal::{analyze, Analysis, GaugeSignals, SignalError, Table, STRESS_STRAIN_COLUMNS};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The ParaView collection of a run's snapshots.
pub const PVD_FILE: &str = "specimen.pvd";
/// The force plot of a run.
pub const FORCES_PLOT: &str = "forces.png";
/// The gauge records of a bar-loaded run (`time_s, incident, transmitted`, as `analyze` reads).
pub const SIGNALS_FILE: &str = "signals.csv";
/// The analysis of those records (the columns of `analyze`).
pub const STRESS_STRAIN_FILE: &str = "stress_strain.csv";
/// Gauge signals, face forces, and the analysed against the homogeneous curve.
pub const ANALYSIS_PLOT: &str = "analysis.png";

/// The observer hears from a running case every this many steps (and once at the end).
pub const PROGRESS_EVERY_STEPS: usize = 50;

/// How far a running case is, as reported to its observer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Simulated time reached, s.
    pub time_s: f64,
    /// Steps taken.
    pub steps: usize,
    /// Steps to the end time.
    pub total_steps: usize,
}

/// Why a case could not be set up (nothing ran).
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The model could not be built: bad input.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The measured incident pulse file is unusable: bad input.
    #[error("loading.incident_pulse = {path}: {source}")]
    Pulse {
        /// The pulse file.
        path: PathBuf,
        /// What is wrong.
        source: PulseError,
    },
    /// The output folder could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// The folder inside a run's output folder where a run writes before its outputs replace the
/// ones there.
pub const STAGING_DIR: &str = ".run-in-progress";
/// The folder inside a run's output folder that keeps the outputs of a run that failed over an
/// earlier finished (ok) run, which stays in place.
pub const FAILED_RUN_DIR: &str = "failed_run";

/// Run `case`, writing its outputs into `dir`; `observe` hears the progress now and then.
///
/// Every check that can refuse the case (mesh, pulse file, model, time step, cost) runs before
/// anything in `dir` changes. The run writes into `dir`/[`STAGING_DIR`]; its outputs then
/// replace the earlier run's in `dir` (summary.json last), unless the run failed and `dir`
/// holds a finished ok run: that one stays, and the failed run's outputs go to
/// `dir`/[`FAILED_RUN_DIR`] (its error says so).
///
/// Returns the summary (status ok, or failed with the reason when the run went unstable —
/// what was computed until then is still written), or a [`SetupError`] when the case cannot
/// start.
pub fn run_case(
    case: &Case,
    dir: &Path,
    observe: &(dyn Fn(Progress) + Sync),
) -> Result<RunSummary, SetupError> {
    let clock = Instant::now();
    let mesh = crate::mesh::specimen_mesh(
        &case.specimen.mesh,
        case.specimen.diameter,
        case.specimen.height,
    )
    .map_err(ModelError::from)?;
    let measured = match &case.loading.incident_pulse {
        Some(path) => Some(read_pulse(Path::new(path))?),
        None => None,
    };
    let mut model = ShpbModel::with_incident(case, &mesh, measured)?;
    let staging = dir.join(STAGING_DIR);
    fresh_dir(&staging).map_err(io_error(&staging))?;
    let mut summary = run_model(case, &mut model, &staging, observe);
    summary.wall_s = clock.elapsed().as_secs_f64();
    let keep_earlier = !summary.is_ok() && RunSummary::read(dir).is_ok_and(|s| s.is_ok());
    if keep_earlier {
        let failed = dir.join(FAILED_RUN_DIR);
        if let Some(e) = summary.error.as_mut() {
            e.push_str(&format!(
                "; the earlier finished run in {} is kept, this run's outputs are in {}",
                dir.display(),
                failed.display()
            ));
        }
        summary.write(&staging).map_err(io_error(&staging.join(SUMMARY_FILE)))?;
        if failed.exists() {
            std::fs::remove_dir_all(&failed).map_err(io_error(&failed))?;
        }
        std::fs::rename(&staging, &failed).map_err(io_error(&failed))?;
    } else {
        summary.write(&staging).map_err(io_error(&staging.join(SUMMARY_FILE)))?;
        swap_outputs(&staging, dir).map_err(io_error(dir))?;
    }
    Ok(summary)
}

/// A [`SetupError::Io`] about `path`.
fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> SetupError {
    let path = path.to_path_buf();
    move |source| SetupError::Io { path, source }
}

/// Make `dir` an empty folder (removing what an interrupted run left there).
fn fresh_dir(dir: &Path) -> std::io::Result<()> {
    if dir.exists() {
        std::fs::remove_dir_all(dir)?;
    }
    std::fs::create_dir_all(dir)
}

/// Run `model` writing into `dir`; the summary (its wall time to be set by the caller).
fn run_model(
    case: &Case,
    model: &mut ShpbModel,
    dir: &Path,
    observe: &(dyn Fn(Progress) + Sync),
) -> RunSummary {
    let mut recorder = Recorder::new(case, model, dir);
    let total_steps = model.n_steps;
    let progress =
        |m: &ShpbModel| Progress { time_s: m.solver.time, steps: m.solver.steps, total_steps };
    let result = model::run(model, |m| {
        recorder.observe(m);
        if m.solver.steps % PROGRESS_EVERY_STEPS == 0 {
            observe(progress(m));
        }
    });
    observe(progress(model));
    let mut error = result.err().map(|e| e.to_string());
    if let Err(e) = recorder.finish(model) {
        error.get_or_insert(format!("writing outputs: {e}"));
    }
    let virtual_shpb = match virtual_shpb(case, model, &recorder.history, dir, error.is_none()) {
        Ok(v) => v,
        Err(e) => {
            error.get_or_insert(format!("writing outputs: {e}"));
            None
        }
    };
    RunSummary { virtual_shpb, ..summarize(case, model, &recorder.history, error, 0.0) }
}

/// Replace the outputs of an earlier run in `dir` by those in `staging` (summary.json removed
/// first and moved in last, so that a half-swapped folder never looks finished), then remove
/// `staging`. Other files in `dir` stay.
fn swap_outputs(staging: &Path, dir: &Path) -> std::io::Result<()> {
    remove_outputs(dir)?;
    let mut names: Vec<std::ffi::OsString> =
        std::fs::read_dir(staging)?.map(|e| e.map(|e| e.file_name())).collect::<Result<_, _>>()?;
    names.sort_by_key(|n| n == SUMMARY_FILE);
    for name in &names {
        std::fs::rename(staging.join(name), dir.join(name))?;
    }
    std::fs::remove_dir(staging)
}

/// Remove what an earlier run wrote into `dir` (summary.json first, so that a half-cleaned
/// folder never looks finished), leaving any other file alone: a run never mixes its outputs
/// with an earlier run's snapshots.
fn remove_outputs(dir: &Path) -> std::io::Result<()> {
    let ours = |name: &str| {
        [
            SUMMARY_FILE,
            HISTORY_FILE,
            PVD_FILE,
            FORCES_PLOT,
            SPECIMEN_PICTURE,
            SIGNALS_FILE,
            STRESS_STRAIN_FILE,
            ANALYSIS_PLOT,
        ]
        .contains(&name)
            || [".vtu", ".png"].iter().any(|ext| snapshot_number(name, ext).is_some())
    };
    let mut names: Vec<std::ffi::OsString> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.file_name()))
        .filter(|n| n.to_str().is_some_and(ours))
        .collect();
    names.sort_by_key(|n| n != SUMMARY_FILE);
    names.iter().try_for_each(|n| std::fs::remove_file(dir.join(n)))
}

/// The number NNNN of a file `snapshot_NNNN<ext>` (e.g. ext `.vtu`), if `name` is one.
pub fn snapshot_number(name: &str, ext: &str) -> Option<usize> {
    let n = name.strip_prefix("snapshot_")?.strip_suffix(ext)?;
    (n.len() == 4 && n.bytes().all(|b| b.is_ascii_digit())).then(|| n.parse().ok())?
}

/// Collects the history and writes snapshots while a model runs.
struct Recorder {
    dir: PathBuf,
    title: String,
    history: Vec<HistoryRow>,
    history_interval: f64,
    snapshot_steps: Vec<usize>,
    snapshots: Vec<(f64, String)>,
    vtu: VtuFormat,
    io_error: Option<std::io::Error>,
}

impl Recorder {
    fn new(case: &Case, model: &ShpbModel, dir: &Path) -> Recorder {
        let (n, k) = (model.n_steps, case.output.snapshots);
        let snapshot_steps = if k == 0 { Vec::new() } else { (0..=k).map(|j| j * n / k).collect() };
        Recorder {
            dir: dir.to_path_buf(),
            title: picture_title(case),
            history: Vec::new(),
            history_interval: case.output.history_interval,
            snapshot_steps,
            snapshots: Vec::new(),
            vtu: case.output.vtu,
            io_error: None,
        }
    }

    fn observe(&mut self, m: &ShpbModel) {
        let s = &m.solver;
        let next = self.history.len() as f64 * self.history_interval;
        if s.time >= next - 0.5 * s.dt || s.steps == m.n_steps {
            self.history.push(m.record());
        }
        if self.snapshot_steps.binary_search(&s.steps).is_ok() {
            let name = format!("snapshot_{:04}.vtu", self.snapshots.len());
            let written = write_vtu(&self.dir.join(&name), &snapshot(m), self.vtu);
            self.snapshots.push((s.time, name));
            if let Err(e) = written {
                self.io_error.get_or_insert(e);
            }
        }
    }

    /// Write history.csv, the .pvd collection, the force plot and the specimen's picture.
    fn finish(&mut self, m: &ShpbModel) -> std::io::Result<()> {
        if self.history.last().is_none_or(|r| r.time_s < m.solver.time) {
            self.history.push(m.record());
        }
        if let Some(e) = self.io_error.take() {
            return Err(e);
        }
        let mut columns = HISTORY_COLUMNS.to_vec();
        if m.bars.is_some() {
            columns.extend(BAR_HISTORY_COLUMNS);
        }
        let history = csv::rows_text(&columns, self.history.iter().map(HistoryRow::values));
        atomic_write(&self.dir.join(HISTORY_FILE), history.as_bytes())?;
        if !self.snapshots.is_empty() {
            write_pvd(&self.dir.join(PVD_FILE), &self.snapshots)?;
        }
        let history = ForceHistory::from_rows(&self.history);
        let other = |e: &dyn std::fmt::Display| std::io::Error::other(e.to_string());
        plot_forces(&self.dir.join(FORCES_PLOT), &history, ForceAxis::Time, None)
            .map_err(|e| other(&e))?;
        let title = format!("{}, t = {:.1} µs", self.title, m.solver.time * 1e6);
        render_specimen(&self.dir.join(SPECIMEN_PICTURE), &title, &snapshot(m))
            .map_err(|e| other(&e))?;
        Ok(())
    }
}

/// The title of a case's specimen pictures: its name, mesh, grid and contact mode.
pub fn picture_title(case: &Case) -> String {
    let grid = match case.grid.spacing {
        Some([dx, dy, dz]) => format!("grid {dx:e} × {dy:e} × {dz:e} m"),
        None => case.grid.preset.clone(),
    };
    let mesh = std::path::Path::new(&case.specimen.mesh)
        .file_name()
        .map_or(case.specimen.mesh.clone(), |n| n.to_string_lossy().into_owned());
    let points = case.contact.points.description();
    format!("{}: {mesh} on {grid}, μ = {}, contact on {points}", case.name, case.contact.friction)
}

/// The specimen now: each particle domain as a hexahedron with its deformed corners; for a
/// symmetric model the modelled part with its mirror images, the whole specimen.
pub fn snapshot(m: &ShpbModel) -> VtuPiece {
    with_mirror_images(part_snapshot(m), m.symmetry)
}

/// `part` with its mirror images about the planes of `symmetry` appended, one copy per
/// combination of planes: points, vectors and tensors mirrored (scalars kept), and each
/// copy mirrored by an odd number of planes with its corners in the order that keeps the
/// hexahedra right-handed.
fn with_mirror_images(part: VtuPiece, symmetry: Symmetry) -> VtuPiece {
    if symmetry.is_none() {
        return part;
    }
    let axes = symmetry.mirror_axes();
    let mut whole = part.clone();
    for planes in (1..8usize).filter(|r| (0..3).all(|d| r >> d & 1 == 0 || axes[d])) {
        let sign: [f64; 3] = std::array::from_fn(|d| if planes >> d & 1 == 1 { -1.0 } else { 1.0 });
        let offset = whole.points.len();
        whole.points.extend(part.points.iter().map(|x| std::array::from_fn(|d| sign[d] * x[d])));
        // ξ → −ξ: corners 0↔1, 2↔3, 4↔5, 6↔7 (VTK_HEXAHEDRON) after an odd number of planes.
        let order = if planes.count_ones() % 2 == 1 {
            [1, 0, 3, 2, 5, 4, 7, 6]
        } else {
            [0, 1, 2, 3, 4, 5, 6, 7]
        };
        whole.cells.extend(part.cells.iter().map(|c| order.map(|a| c[a] + offset)));
        for (array, image) in whole.cell_data.iter_mut().zip(&part.cell_data) {
            array.values.extend(mirrored(image, &sign));
        }
        for (array, image) in whole.point_data.iter_mut().zip(&part.point_data) {
            array.values.extend(mirrored(image, &sign));
        }
    }
    whole
}

/// The values of `array` mirrored by `sign` (±1 per axis): vector components times their
/// axis' sign, tensor components times both, scalars as they are.
fn mirrored<'a>(array: &'a DataArray, sign: &'a [f64; 3]) -> impl Iterator<Item = f64> + 'a {
    let components = array.components;
    array.values.iter().enumerate().map(move |(k, v)| match components {
        3 => v * sign[k % 3],
        9 => v * sign[k % 9 / 3] * sign[k % 3],
        _ => *v,
    })
}

/// The modelled material points now: each particle domain as a hexahedron with its deformed
/// corners.
fn part_snapshot(m: &ShpbModel) -> VtuPiece {
    let p = &m.solver.particles;
    let n = p.len();
    let mut points = Vec::with_capacity(8 * n);
    for i in 0..n {
        points.extend(p.corners(i).iter().map(|c| [c.x, c.y, c.z]));
    }
    let tensors: Vec<[[f64; 3]; 3]> = p.stress.iter().map(|s| (*s).into()).collect();
    let velocity: Vec<[f64; 3]> = p.v.iter().map(|v| [v.x, v.y, v.z]).collect();
    VtuPiece {
        points,
        cells: (0..n).map(|i| std::array::from_fn(|a| 8 * i + a)).collect(),
        cell_data: vec![
            DataArray::tensor("stress_Pa", &tensors),
            DataArray::scalar("von_mises_Pa", p.stress.iter().map(von_mises).collect()),
            DataArray::scalar("plastic_strain", p.state.iter().map(|s| s.alpha).collect()),
            DataArray::scalar("temperature_K", p.state.iter().map(|s| s.temperature).collect()),
            DataArray::vector("velocity_m_per_s", &velocity),
            DataArray::scalar("J", p.def_grad.iter().map(|f| f.determinant()).collect()),
        ],
        point_data: Vec::new(),
    }
}

/// Read a measured incident pulse (`time_s, strain`) for [`ShpbModel::with_incident`]: the
/// wave and the time of its first sample (s).
pub fn read_pulse(path: &Path) -> Result<(IncidentWave, f64), SetupError> {
    let pulse = |source: PulseError| SetupError::Pulse { path: path.to_path_buf(), source };
    let text = crate::limits::read_text(path, crate::limits::MAX_PULSE_FILE_BYTES)
        .map_err(|e| pulse(PulseError::Unreadable(e.to_string())))?;
    let table = Table::parse(&text).map_err(|e| pulse(PulseError::Table(e)))?;
    IncidentWave::measured(&table).map_err(pulse)
}

/// A bar-loaded run's own measurements: write signals.csv and, if the run reached its end
/// (`ok`), analyse it as `analyze` does (stress_strain.csv, analysis.png) and compare with the
/// material's homogeneous curve. `None` for a velocity-loaded run; errors are the file
/// system's (an analysis that fails is reported in the summary).
fn virtual_shpb(
    case: &Case,
    m: &ShpbModel,
    history: &[HistoryRow],
    dir: &Path,
    ok: bool,
) -> std::io::Result<Option<VirtualShpbSummary>> {
    let Some(bars) = &m.bars else { return Ok(None) };
    let signals = bars.gauge_signals();
    let columns: [&[f64]; 3] = [&signals.time, &signals.incident, &signals.transmitted];
    let text = csv::columns_text(&["time_s", "incident", "transmitted"], &columns);
    atomic_write(&dir.join(SIGNALS_FILE), text.as_bytes())?;
    let last = history.last().copied().unwrap_or_default();
    let (energy_in, energy_out) = (bars.now.bar_energy_in_j, bars.now.bar_energy_out_j);
    let net = energy_in - energy_out;
    let held = last.elastic_energy_j
        + last.kinetic_energy_j
        + last.plastic_dissipation_j
        + last.contact_energy_j;
    let mut summary = VirtualShpbSummary {
        bar_energy_in_j: energy_in,
        bar_energy_out_j: energy_out,
        energy_balance_rel: (net - held) / net,
        signals_rows: Some(signals.time.len()),
        ..VirtualShpbSummary::default()
    };
    if !ok {
        summary.analysis_failed = Some("the run did not reach its end time".into());
        return Ok(Some(summary));
    }
    match self_analysis(case, m, &signals) {
        Ok((analysis, comparison)) => {
            let response = &analysis.response;
            let text = csv::columns_text(&STRESS_STRAIN_COLUMNS, &response.columns());
            atomic_write(&dir.join(STRESS_STRAIN_FILE), text.as_bytes())?;
            let panels = analysis_panels(&analysis, comparison.as_ref().ok());
            plot_panels(&dir.join(ANALYSIS_PLOT), &panels)
                .map_err(|e| std::io::Error::other(e.to_string()))?;
            match comparison {
                Ok(c) => summary = compared(summary, &c),
                Err(e) => summary.analysis_failed = Some(e.to_string()),
            }
        }
        Err(e) => summary.analysis_failed = Some(format!("analysis of {SIGNALS_FILE}: {e}")),
    }
    Ok(Some(summary))
}

/// The analysis of `signals` with the case's rig and the model's specimen, and its comparison
/// with the material's homogeneous curve.
fn self_analysis(
    case: &Case,
    m: &ShpbModel,
    signals: &GaugeSignals,
) -> Result<(Analysis, Result<Comparison, ComparisonError>), SignalError> {
    let setup = analysis_setup(case, m.area0 * m.height0, m.height0);
    let analysis = analyze(signals, &setup)?;
    let comparison = case
        .material
        .principal_law()
        .map_err(ComparisonError::from)
        .and_then(|law| compare(&analysis.response, &law, case.material.initial_temperature));
    Ok((analysis, comparison))
}

/// `summary` with the numbers of `c`.
fn compared(summary: VirtualShpbSummary, c: &Comparison) -> VirtualShpbSummary {
    VirtualShpbSummary {
        analysis_error_max_rel: Some(c.max_rel),
        analysis_error_mean_rel: Some(c.mean_rel),
        analysis_error_rms_pa: Some(c.rms_pa),
        equilibrium_ratio_mean_abs: Some(c.equilibrium_mean_abs),
        mean_strain_rate_1_s: Some(c.mean_strain_rate),
        compared_from_strain: Some(c.from_strain),
        compared_to_strain: Some(c.to_strain),
        ..summary
    }
}

fn summarize(
    case: &Case,
    m: &ShpbModel,
    history: &[HistoryRow],
    error: Option<String>,
    wall_s: f64,
) -> RunSummary {
    let peak = |f: fn(&HistoryRow) -> f64| history.iter().map(f).fold(0.0, f64::max);
    let last = history.last().copied().unwrap_or_default();
    let s = &m.solver;
    RunSummary {
        case: case.clone(),
        status: if error.is_none() { RunStatus::Ok } else { RunStatus::Failed },
        error,
        n_particles: s.particles.len(),
        n_cpdi_vertices: 8 * s.particles.len(),
        n_steps: s.steps,
        history_rows: history.len(),
        dt_s: s.dt,
        dt_stable_s: m.stable_dt.limit(),
        penalty_n_per_m: s.contact.as_ref().map_or(0.0, |c| c.law.penalty),
        wall_s,
        time_reached_s: s.time,
        peak_f_i_n: peak(|r| r.f_i_n),
        peak_f_t_n: peak(|r| r.f_t_n),
        peak_f_a_n: peak(|r| r.f_a_n),
        final_f_i_n: last.f_i_n,
        final_f_t_n: last.f_t_n,
        final_f_a_n: last.f_a_n,
        final_height_m: last.height_m,
        max_radius_m: last.max_radius_m,
        onset: ContactOnset::of_rows(history),
        virtual_shpb: None,
        warnings: m.warnings.clone(),
        spring_step: m.spring_step,
    }
}
