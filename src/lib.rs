//! shpb-study: an explicit 3D material point method (CPDI1, USL, leapfrog) for the
//! Split-Hopkinson-Pressure-Bar experiment after Maassen et al. (Comp. Part. Mech. 2021),
//! with finite J2 plasticity, rigid-plane penalty contact, parameter studies and calibration.
//!
//! Units are SI throughout: m, s, kg, Pa, N.
//!
//! Module map, in layers (a module uses only those below it):
//! - [`study`]: parameter studies (study files, expansion into cases with stable ids, parallel
//!   resumable runs, the result store and plots, SLURM arrays).
//! - [`calibrate`]: the fit of the hardening law (Eq. 10) to a curve via the uniaxial driver and
//!   L-BFGS; and the fit of hardening and friction through the model to measured forces
//!   ([`calibrate::model_fit`]), whose evaluations are cases of the study engine.
//! - [`export`]: the law as material cards of CalculiX, Abaqus and LS-DYNA (text only), in
//!   the unit systems finite-element users run.
//! - [`fe`]: the finite-element referee: a case as an axisymmetric CalculiX deck, and
//!   CalculiX's printed output read back into f_i and the barrel radius (no files, no processes).
//! - [`shpb`]: the SHPB case file and model (specimen between two rigid planes, forces f_i, f_t,
//!   f_a of Eq. 14; or between elastic bars, the virtual SHPB of [`shpb::bars`], which analyses
//!   its own gauge signals, [`shpb::analysis`]) and running one case into a folder
//!   ([`shpb::run_case`]).
//! - [`output`]: writers only: atomic files, CSV text, tables (CSV, Parquet), ParaView
//!   (.vtu/.pvd) snapshots, plots.
//! - [`mpm`]: the solver core: background grid, CPDI1 particle domains, one USL time step
//!   (Table 3), rigid-plane contact (section 2.1). Never touches files or terminals.
//! - [`material`], [`mesh`], [`signal`]: one point's constitutive law (Neo-Hooke Eq. 12, finite
//!   J2 plasticity Eq. 9–13) and its uniaxial driver; specimen meshes (presets B0–B6, Gmsh) and
//!   grid presets G0–G5; bar-signal analysis (numeric CSV reader, Savitzky–Golay, Eq. 8).
//! - [`limits`]: the documented range of every input value and the limit of every size from
//!   input (one table, from which docs/limits.md is generated).
#![warn(missing_docs)]

pub mod calibrate;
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
