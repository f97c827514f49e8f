//! shpb-study: an explicit 3D material point method (CPDI1, USL, leapfrog) for the
//! Split-Hopkinson-Pressure-Bar experiment after Maassen et al. (Comp. Part. Mech. 2021),
//! with finite J2 plasticity, rigid-plane penalty contact, parameter studies and calibration.
//!
//! Units are SI throughout: m, s, kg, Pa, N.
//!
//! # What a user calls
//! The items re-exported here are the whole workflow; each module below holds the rest of
//! its layer (options, errors, column names, result types).
//! - One case: [`Case`] (read with [`Case::from_path`] or built in code) → [`run_case`] into a
//!   folder ([`RunSummary`], history.csv with [`HISTORY_COLUMNS`]); or step the model yourself
//!   with [`ShpbModel`] and [`shpb::model::run`].
//! - A study: [`StudySpec`] → [`expand`] → [`run_study`] with [`SolverRunner`].
//! - Bar signals: [`GaugeSignals`] and a [`Setup`] → [`analyze`] (Eq. 8).
//! - Calibration: [`Curve`]s → [`calibrate()`] (the hardening law, Eq. 10); measured forces →
//!   [`fit_model`] / [`fit_campaign`] (the law and friction through the model).
//! - The material law alone: [`MaterialParams`] → [`uniaxial_curve`]; as a finite-element
//!   card: [`export()`]; the finite-element referee: [`run_referee`].
//!
//! # Modules, in layers (a module uses only those below it)
//! - [`study`]: parameter studies (study files, expansion into cases with stable ids, parallel
//!   resumable runs, the result store and plots, SLURM arrays).
//! - [`calibrate`](mod@calibrate): the fit of the hardening law to curves via the uniaxial
//!   driver and L-BFGS; [`calibrate::model_fit`]: the fit of hardening and friction through the
//!   model to measured records, whose evaluations are cases of the study engine.
//! - [`export`](mod@export): the law as material cards of CalculiX, Abaqus and LS-DYNA (text
//!   only).
//! - [`fe`]: the finite-element referee: a case as an axisymmetric CalculiX deck, and
//!   CalculiX's printed output read back into f_i and the barrel radius.
//! - [`shpb`]: the case file ([`shpb::case`]), the model (specimen between two rigid planes or
//!   elastic bars, forces f_i, f_t, f_a of Eq. 14; [`shpb::model`]), running one case into a
//!   folder, its summary, figures and snapshots.
//! - [`output`]: writers only: atomic files, CSV text ([`output::csv`]), ParaView snapshots
//!   ([`output::vtu`]), plots ([`output::plot`]) and pictures ([`output::picture`]).
//! - [`mpm`]: the solver core: background grid, CPDI1 particle domains, one USL time step
//!   (Table 3), rigid-plane contact (section 2.1). Never touches files or terminals.
//! - [`material`], [`mesh`], [`signal`]: one point's constitutive law (Neo-Hooke Eq. 12, finite
//!   J2 plasticity Eq. 9–13) and its uniaxial driver; specimen meshes (presets B0–B6, Gmsh;
//!   [`mesh::hex`]: the element geometry) and grid presets G0–G5; bar-signal analysis (numeric
//!   CSV reader, Savitzky–Golay, dispersion, Eq. 8; [`signal::synthetic`]: gauge signals of a
//!   known specimen response).
//! - [`limits`]: the documented range of every input value and the limit of every size from
//!   input (one table, from which docs/limits.md is generated).
//!
//! Inside each layer the files are crate-private modules; a layer re-exports what a user of
//! that layer needs. The command-line program is [`command_line`] (docs/architecture.md, "The
//! public API").
#![warn(missing_docs)]

// The command-line front end names this library by its crate name, as a program using it would.
extern crate self as shpb_study;

pub mod calibrate;
// The command-line front end: its doc comments are the `--help` texts, whose indented examples
// are study files, not Rust, so rustdoc's collection of doctests leaves it out.
#[cfg(not(doctest))]
mod cli;
pub mod export;
pub mod fe;
pub mod limits;
pub mod material;
pub mod mesh;
pub mod mpm;
pub mod output;
pub mod shpb;
pub mod signal;
pub mod study;

pub use calibrate::{calibrate, fit_campaign, fit_model, Curve, CurveKind, FitOptions};
pub use export::export;
pub use fe::run_referee;
pub use material::{uniaxial_curve, MaterialParams, UniaxialLoading};
pub use shpb::{run_case, Case, RunSummary, ShpbModel, HISTORY_COLUMNS};
pub use signal::{analyze, GaugeSignals, Setup};
pub use study::{expand, run_study, SolverRunner, StudySpec};

/// The program `shpb-study` (its `main` is this call): parses the process's arguments, runs
/// the subcommand, prints a failure as `error: …` on standard error, and returns the exit code:
/// 0 done, 1 a run failed, 2 bad input.
#[cfg(not(doctest))]
pub fn command_line() -> std::process::ExitCode {
    use clap::Parser;
    let args = cli::Cli::parse();
    match cli::dispatch(args) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(e.exit_code())
        }
    }
}
