//! `shpb-study render DIR`: re-draw a run folder's pictures and force plot from its files.

use super::{bad, failed, CliResult};
use clap::Args;
use shpb_study::shpb::figures::{ExperimentForces, ForceAxis};
use shpb_study::shpb::render::{render_forces, render_run, RenderError, RenderOptions};
use shpb_study::signal::Table;
use std::path::{Path, PathBuf};

/// Draw the figures of a run folder (of `run`, or a study's cases/<id>/) from its files.
///
/// Every snapshot_NNNN.vtu (binary or ASCII) becomes snapshot_NNNN.png: the deformed specimen
/// as the mid-plane section through its axis (z = 0) and its outer surface seen from +z,
/// cells filled by von Mises stress (MPa) and plastic strain α (1), each with a colour bar
/// from the field's minimum to its maximum (the paper's Fig. 9b/10). The last snapshot is
/// also written as specimen.png (which `run` draws at the end time by itself). history.csv
/// becomes forces.png (f_i, f_t, f_a; Fig. 8) against --force-axis, with an experiment's
/// forces overlaid by --compare.
///
/// Exit codes: 0 ok, 1 a file could not be written, 2 bad input (not a run folder, an
/// unreadable snapshot or history, a --compare file that does not fit).
#[derive(Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct RenderArgs {
    /// The run folder.
    dir: PathBuf,
    #[command(flatten)]
    forces: ForcePlotArgs,
}

/// How a run's force plot is drawn (`run` and `render`).
#[derive(Args, Debug, Default)]
pub struct ForcePlotArgs {
    /// What forces.png draws the forces against: time (t in µs, the moment of contact
    /// marked), onset (t − t_on in µs, aligned at contact on both planes: both f_i and f_t
    /// above 1 % of the peak f_i from then on) or strain (engineering strain since onset,
    /// (h_on − h) / h_on, h the distance of the planes).
    #[arg(long, value_name = "AXIS", value_parser = parse_axis, default_value = "time")]
    pub force_axis: ForceAxis,
    /// Overlay an experiment's forces (dashed, like Fig. 8): a CSV with time_s (s) and force
    /// columns named <name>_N (N, compression positive), e.g. `analyze`'s stress_strain.csv;
    /// its moment of contact (all its forces above 1 % of their peak from then on) is put on
    /// the run's. For --force-axis strain it needs a strain_eng column (1).
    #[arg(long, value_name = "FORCES.csv")]
    pub compare: Option<PathBuf>,
}

fn parse_axis(name: &str) -> CliResult<ForceAxis> {
    ForceAxis::from_name(name).ok_or_else(|| {
        bad(format!("`{name}` is not a force axis; allowed: {}", ForceAxis::NAMES.join(", ")))
    })
}

impl ForcePlotArgs {
    /// The options, the --compare file read and checked (bad input otherwise).
    pub fn options(&self) -> CliResult<RenderOptions> {
        let experiment = match &self.compare {
            Some(path) => Some(experiment(path, self.force_axis)?),
            None => None,
        };
        Ok(RenderOptions { axis: self.force_axis, experiment })
    }

    /// True if the plot differs from the one `run` draws by itself.
    pub fn is_custom(&self) -> bool {
        self.compare.is_some() || self.force_axis != ForceAxis::Time
    }
}

/// The experiment's forces in `path`, checked for drawing against `axis`.
fn experiment(path: &Path, axis: ForceAxis) -> CliResult<ExperimentForces> {
    let refused = |e: &dyn std::fmt::Display| bad(format!("--compare {}: {e}", path.display()));
    let max = shpb_study::limits::MAX_TABLE_FILE_BYTES;
    let text = shpb_study::limits::read_text(path, max).map_err(|e| refused(&e))?;
    let table = Table::parse(&text).map_err(|e| refused(&e))?;
    let forces = ExperimentForces::from_table(&table).map_err(|e| refused(&e))?;
    forces.series(axis, None).map_err(|e| refused(&e))?;
    Ok(forces)
}

/// Run the subcommand.
pub fn run(args: &RenderArgs) -> CliResult {
    let opts = args.forces.options()?;
    if !args.dir.is_dir() {
        return Err(bad(format!("{}: not a folder", args.dir.display())));
    }
    draw(&args.dir, &opts)
}

/// Bad input or a failure, as the error says.
fn judged(e: RenderError) -> super::CliError {
    if e.is_bad_input() {
        bad(&e)
    } else {
        failed(&e)
    }
}

/// Re-draw the run folder's forces.png as `opts` says (after `run`).
pub fn redraw_forces(dir: &Path, opts: &RenderOptions) -> CliResult {
    render_forces(dir, opts).map_err(judged)?;
    Ok(())
}

/// Draw the folder's figures and say what was written.
fn draw(dir: &Path, opts: &RenderOptions) -> CliResult {
    let rendered = render_run(dir, opts).map_err(judged)?;
    for p in &rendered.pictures {
        println!("wrote {}", p.display());
    }
    if rendered.forces {
        println!("wrote {}", dir.join(shpb_study::shpb::run::FORCES_PLOT).display());
    }
    Ok(())
}
