//! The integration tests as one crate: one test binary links the library (and polars) once
//! instead of once per file. Run one file's tests with `cargo test --release --test suite
//! <module>::`, e.g. `signal_pulses::`.

// Shared helpers: structured brick meshes with distorted interiors, a pseudo-random sequence,
// bisection.
mod common;

// Material laws: the J2 update, the uniaxial driver, the cost probe and `shpb-study curve`;
// the rate and thermal extension against the paper's law and independent answers.
mod material_bench;
mod material_cli;
mod material_j2;
mod material_uniaxial;
mod rate_law_limits;
mod rate_law_uniaxial;

// Meshes: the O-grid cylinder and presets, Gmsh import, `shpb-study mesh`.
mod mesh_cli;
mod mesh_cylinder;
mod mesh_gmsh;

// MPM core and contact: patch test, conservation, wave speed, vibration, the plane reaction.
mod contact_law;
mod mpm_core;

// The SHPB model: case files and `run`, compression against independent answers, symmetric
// models against the whole, `bench`.
mod bench_cli;
mod case_file;
mod fe_referee;
mod shpb_compression;
mod shpb_symmetry;
mod virtual_shpb;

// Figures: force plots aligned at contact, the deformed specimen as a picture, `render`, the
// study report and Fig. 11/12, each from small real runs and decoded back.
mod figures_cli;
mod shpb_figures;
mod study_report;

// Signal analysis: pulses from synthetic bar signals, smoothing, dispersion, windows, shipped
// data, `analyze` (one record or a campaign).
mod signal_campaign;
mod signal_cli;
mod signal_dispersion;
mod signal_pulses;
mod signal_studies;
mod signal_windows;

// Calibration: parameter recovery from synthetic curves and `shpb-study calibrate`; through the
// MPM model from the tool's own force histories (`calibrate --model`).
mod calibrate_campaign;
mod calibrate_cli;
mod calibrate_fit;
mod calibrate_model;

// Export: material cards of CalculiX, Abaqus and LS-DYNA, read back by CalculiX and an
// independent keyword parser.
mod export_cards;

// Hostile runs: refused runs keep finished results, truncated gauge records, short curves, and
// the replayed corpus of tests/hostile/.
mod hostile_runs;

// Output: VTU/PVD files and plots.
mod output_plot;
mod output_vtu;
mod output_vtu_binary;
mod output_vtu_read;

// Studies: expansion, bad study files, orchestration, sweeps with the solver, SLURM (sweeps and
// fits through the model), honest results (corrupt folders, stale tables, output checks, mesh
// paths and case ids), and a corpus of hostile inputs across every command (exit 2, no panic,
// under 10 s, a located message).
mod honest_results;
mod hostile_inputs;
mod slurm_array;
mod slurm_fit;
mod slurm_script;
mod study_errors;
mod study_expand;
mod study_run;
mod study_solver;

// Documentation: docs/case-file.md against the case file's keys, defaults and ranges, the
// `--help` texts against it, and the tutorial's commands run as written.
mod docs;
