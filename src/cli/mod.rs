//! Subcommands, one file each, each returning a [`CliResult`]; `main` maps a [`CliError`] to
//! the exit code in one place: 0 ok, 1 a run failed, 2 bad input.

mod analyze;
mod bench;
mod calibrate;
mod calibrate_input;
mod calibrate_model;
mod curve;
mod export;
mod fe_reference;
mod fit_outputs;
mod gather;
mod mesh;
mod render;
mod run;
mod run_case;
mod slurm;
mod sweep;

use clap::{Parser, Subcommand};

/// Simulate, sweep and calibrate Split-Hopkinson-Pressure-Bar experiments with an explicit
/// 3D material point method (CPDI1, finite J2 plasticity, rigid-plane contact).
///
/// The model is that of Maassen et al., Comp. Part. Mech. 2021 (doi 10.1007/s40571-021-00399-w):
/// a 4 mm × 4 mm cylinder of material points between two rigid planes, the incident surface
/// moving at 10.6476 m/s, contact forces f_i, f_t and the averaged force f_a (Eq. 14); or, with
/// [loading] kind = "bars", a virtual SHPB: elastic bars, striker and strain gauges coupled to
/// the specimen, whose gauge records `analyze` reads.
///
/// Typical workflow:
///   shpb-study run studies/paper.toml            one case -> results/paper/
///   shpb-study sweep studies/friction.toml       a parameter study, in parallel
///   shpb-study sweep studies/friction.toml --slurm   the same as a SLURM job array
///   shpb-study render results/paper              re-draw a run's pictures and force plot
///   shpb-study analyze studies/signals.csv       bar signals -> stress-strain curve
///   shpb-study calibrate studies/experiment.csv  fit the hardening law (L-BFGS)
///   shpb-study calibrate --model case.toml forces.csv   ... through the MPM model
///   shpb-study curve -o curve.csv                the material law's uniaxial curve
///   shpb-study export fit.toml --format abaqus -o steel.inp   the law as an FE material card
///   shpb-study mesh B5 -o b5.vtu                 inspect a specimen mesh in ParaView
///   shpb-study fe-reference studies/paper.toml   the CalculiX finite-element referee
///   shpb-study bench                             solver throughput
///
/// All quantities are SI: m, s, kg, Pa, N; every output column names its unit.
/// Exit codes: 0 ok, 1 a run failed, 2 bad input.
#[derive(Parser, Debug)]
#[command(name = "shpb-study", version, about, long_about, verbatim_doc_comment)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    // The help text is the doc comment of `BenchArgs`.
    Bench(bench::BenchArgs),
    // The help text is the doc comment of `CurveArgs`.
    Curve(curve::CurveArgs),
    Run(run::RunArgs),
    /// Bar gauge signals to 1-/2-/3-wave stress–strain curves (Savitzky–Golay, Eq. 8; optional
    /// Pochhammer–Chree dispersion correction); a folder or glob of records is a test campaign.
    Analyze(analyze::Args),
    // The help text is the doc comment of `calibrate::Args`.
    Calibrate(Box<calibrate::Args>),
    /// Build a specimen mesh (presets B0–B6 of Table 2) or read a Gmsh .msh file and report its
    /// material points, CPDI vertices, volume and bounding box; `-o mesh.vtu` writes it.
    ///
    /// Every hexahedral element becomes one material point whose CPDI1 particle domain is the
    /// element's trilinear brick with its 8 corner vertices (Table 2 counts 8 vertices per point).
    /// The presets B0–B6 are O-grid cylinders (a bulged central block of n × n cells and 4 outer
    /// blocks of n × m cells, L layers), axis y, faces at y = 0 and y = height, centred at
    /// x = z = 0; their element counts match Table 2 within 3 % (B3 exactly). The volume is
    /// compared with π r² h: the mesh boundary is the 4n-gon inscribed in the circle, so the
    /// mesh is slightly smaller (by about (2π/4n)²/6).
    ///
    /// Examples:
    ///   shpb-study mesh B5
    ///   shpb-study mesh B0 --diameter 0.006 --height 0.003 -o b0.vtu
    ///   shpb-study mesh my_specimen.msh -o specimen.vtu
    #[command(verbatim_doc_comment)]
    Mesh(mesh::MeshArgs),
    // The help text is the doc comment of `ExportArgs`.
    Export(export::ExportArgs),
    // The help text is the doc comment of `FeReferenceArgs`.
    FeReference(fe_reference::FeReferenceArgs),
    // The help text is the doc comment of `SweepArgs`.
    Sweep(sweep::SweepArgs),
    RunCase(run_case::RunCaseArgs),
    Gather(gather::GatherArgs),
    // The help text is the doc comment of `RenderArgs`.
    Render(render::RenderArgs),
}

/// Run the chosen subcommand.
pub fn dispatch(cli: Cli) -> CliResult {
    match cli.command {
        Command::Bench(args) => bench::run(&args),
        Command::Curve(args) => curve::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Analyze(args) => analyze::run(&args),
        Command::Calibrate(args) => calibrate::run(&args),
        Command::Mesh(args) => mesh::run(&args),
        Command::Export(args) => export::run(&args),
        Command::FeReference(args) => fe_reference::run(&args),
        Command::Sweep(args) => sweep::sweep(&args, &shpb_study::study::SolverRunner),
        Command::RunCase(args) => run_case::run(&args),
        Command::Gather(args) => gather::run(&args),
        Command::Render(args) => render::run(&args),
    }
}

/// Why a command did not succeed; it decides the exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: a file, value or flag (exit code 2). Nothing ran.
    #[error("{0}")]
    BadInput(String),
    /// The work failed: a run went unstable, a case failed, a file could not be written (exit
    /// code 1). What was computed until then is kept.
    #[error("{0}")]
    Failed(String),
}

impl CliError {
    /// The process exit code: 2 for bad input, 1 for a failure.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::BadInput(_) => 2,
            CliError::Failed(_) => 1,
        }
    }
}

/// What a subcommand returns.
pub type CliResult<T = ()> = Result<T, CliError>;

/// Bad input, with `message`.
pub fn bad(message: impl std::fmt::Display) -> CliError {
    CliError::BadInput(message.to_string())
}

/// A failure, with `message`.
pub fn failed(message: impl std::fmt::Display) -> CliError {
    CliError::Failed(message.to_string())
}

/// The `[material]` table of a case file (TOML or YAML; a file with only that table is a case
/// file too), or the Table 1 defaults without a file. The one loader of `curve --material` and
/// `calibrate --material`.
pub fn material(path: Option<&std::path::Path>) -> CliResult<shpb_study::material::MaterialParams> {
    match path {
        Some(path) => Ok(shpb_study::shpb::Case::from_path(path).map_err(bad)?.material),
        None => Ok(Default::default()),
    }
}

/// Check, before any work, that `dir` can take the outputs: not an existing file, and a
/// folder that can be created and written to. Bad input otherwise (exit code 2).
pub fn output_dir(dir: &std::path::Path) -> CliResult {
    let shown = dir.display();
    if dir.exists() && !dir.is_dir() {
        return Err(bad(format!("-o {shown}: exists and is not a folder")));
    }
    std::fs::create_dir_all(dir).map_err(|e| match shpb_study::output::file_in_the_way(dir) {
        Some(file) => bad(format!("-o {shown}: the file {} is in the way", file.display())),
        None => bad(format!("-o {shown}: cannot create it: {e}")),
    })?;
    let probe = dir.join(format!(".shpb-study-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|e| bad(format!("-o {shown}: cannot write there: {e}")))
}

/// Lock the results folder `dir` for this process (see [`shpb_study::output::lock`]): a second
/// writer fails with the holder's process id.
pub fn lock_dir(dir: &std::path::Path) -> CliResult<shpb_study::output::lock::FolderLock> {
    shpb_study::output::lock::FolderLock::acquire(dir).map_err(failed)
}

/// Check, before any work, that `path` can be written as an output file: not a folder, in a
/// folder that can be created and written to.
pub fn output_file(path: &std::path::Path) -> CliResult {
    if path.is_dir() {
        return Err(bad(format!("-o {}: is a folder; give a file name", path.display())));
    }
    let dir =
        path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    output_dir(dir)
}

/// The text of the file at `path` (at most `limits::MAX_TABLE_FILE_BYTES`), or bad input
/// naming it.
pub fn read(path: &std::path::Path) -> CliResult<String> {
    use shpb_study::limits::{read_text, MAX_TABLE_FILE_BYTES};
    read_text(path, MAX_TABLE_FILE_BYTES)
        .map_err(|e| bad(format!("cannot read {}: {e}", path.display())))
}

/// Write `bytes` to `path` atomically, or a failure naming it.
pub fn write(path: &std::path::Path, bytes: &[u8]) -> CliResult {
    shpb_study::output::atomic_write(path, bytes)
        .map_err(|e| failed(format!("cannot write {}: {e}", path.display())))
}

/// A progress bar over simulated time `end` (s), counted in ns.
pub fn progress_bar(end: f64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new((end * 1e9) as u64);
    let style = indicatif::ProgressStyle::with_template(
        "{bar:40} simulated {pos}/{len} ns, {msg}  [{elapsed_precise} elapsed, ETA {eta}]",
    )
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}
