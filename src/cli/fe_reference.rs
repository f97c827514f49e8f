//! `shpb-study fe-reference`: the finite-element referee of a case (CalculiX).

use super::{bad, failed, output_dir, CliResult};
use shpb_study::fe::{self, FeModel, FeOptions, FeRunError};
use shpb_study::mesh::specimen_mesh;
use shpb_study::shpb::case::is_mesh_preset;
use shpb_study::shpb::Case;
use std::path::{Path, PathBuf};

/// The finite-element referee of a case: an axisymmetric CalculiX model of the same compression.
///
/// Turns the case's specimen (diameter, height; for a mesh file the cylinder of its extent),
/// material (E, ν, the hardening of Eq. 10 or Johnson–Cook tabulated finely in true stress
/// against equivalent plastic strain), friction μ and travel
/// (loading.velocity × loading.end_time) into a CalculiX deck: CAX8R elements on the upper half
/// of the cross-section (mid-plane symmetry), NLGEOM, a rigid platen with surface-to-surface
/// penalty contact and Coulomb friction on the top face and the side (which may fold onto it),
/// loaded quasi-statically (the specimen's wave transit time is far below the loading time).
/// Then runs CalculiX (`ccx -i fe` in DIR) and reads the platen's reaction and the surface
/// displacements from fe.dat. The mesh and the model are described in docs/fe-referee.md
/// together with the mesh study behind the default.
///
/// Outputs in DIR: fe.inp (the deck), ccx.log (CalculiX's terminal output), fe.dat and fe.frd
/// (CalculiX's results), fe_reference.csv with the columns
///   time_s          the case time at which s_i has travelled this far (travel / velocity), s
///   displacement_m  travel of s_i towards s_t, m
///   strain_eng      travel / height
///   f_i_N           force on s_i, compression positive, N (whole ring)
///   max_radius_m    largest radius of the specimen's surface (barrel radius), m
///
/// CalculiX 2.20 (Debian/Ubuntu: apt-get install calculix-ccx) took 13 min for the default
/// mesh (16 elements across the radius, 100 increments) and 2 min for --elements 8 on this
/// project's busy 2-core machine. Only velocity-loaded cases (loading.kind = "velocity")
/// of a rate-independent, isothermal law: a case with material.rate_law or
/// material.thermal_law is refused (the referee is quasi-static and isothermal), as is a mesh
/// file that is not a cylinder of axis y.
///
/// Example: shpb-study fe-reference studies/paper.toml -o results/paper-fe
///
/// Exit codes: 0 ok, 1 CalculiX failed or stopped early (the deck and what it reached are
/// kept), 2 bad input.
#[derive(clap::Args, Debug)]
#[command(verbatim_doc_comment)]
pub struct FeReferenceArgs {
    /// Case file (.toml, .yaml or .yml).
    case: PathBuf,
    /// Output folder [default: results/<case name>-fe].
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Elements across the specimen's radius (square elements; the half height gets the same
    /// size), at least 2.
    #[arg(long, default_value_t = fe::DEFAULT_RADIAL_ELEMENTS)]
    elements: usize,
    /// Largest over smallest element size, the smallest at the rim (where the specimen's
    /// face meets its side and friction makes the solution singular), 1 = uniform, <= 100.
    #[arg(long, default_value_t = fe::DEFAULT_GRADING)]
    grading: f64,
    /// Equal load increments of the travel, at least 10.
    #[arg(long, default_value_t = fe::DEFAULT_INCREMENTS)]
    increments: usize,
    /// The CalculiX executable.
    #[arg(long, default_value = "ccx")]
    ccx: String,
}

/// The case of `path` with, for a specimen mesh file, the diameter and height of the mesh's
/// extent (bad input if it is not a cylinder of axis y).
fn referee_case(path: &Path) -> CliResult<Case> {
    let case = Case::from_path(path).map_err(bad)?;
    let s = &case.specimen;
    if is_mesh_preset(&s.mesh) {
        return Ok(case);
    }
    let mesh = specimen_mesh(&s.mesh, s.diameter, s.height)
        .map_err(|e| bad(format!("{}: specimen.mesh: {e}", path.display())))?;
    fe::with_mesh_extent(&case, &mesh).map_err(|e| bad(format!("{}: {e}", path.display())))
}

/// Run `shpb-study fe-reference`.
pub fn run(args: &FeReferenceArgs) -> CliResult {
    let case = referee_case(&args.case)?;
    let options = FeOptions {
        radial_elements: args.elements,
        increments: args.increments,
        grading: args.grading,
    };
    let model =
        FeModel::new(&case, &options).map_err(|e| bad(format!("{}: {e}", args.case.display())))?;
    let dir = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from("results").join(format!("{}-fe", case.name)));
    output_dir(&dir)?;
    let rows = fe::run_referee(&model, &dir, &args.ccx).map_err(|e| match e {
        e @ FeRunError::NoSolver { .. } => failed(e),
        e => failed(format!("{}: {e}", dir.display())),
    })?;
    if let Some(last) = rows.last() {
        println!(
            "wrote {} increments to {}: final f_i = {:.1} N at {:.4} m travel, barrel radius {:.4e} m",
            rows.len(),
            dir.join(fe::TABLE_FILE).display(),
            last.f_i,
            last.displacement_m,
            last.max_radius_m
        );
    }
    Ok(())
}
