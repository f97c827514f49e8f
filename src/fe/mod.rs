//! An independent finite-element referee for the compression of the specimen: a case turned
//! into an axisymmetric CalculiX (`ccx`) deck, and CalculiX's `.dat` output turned back into
//! the force on the incident surface and the barrel radius against the travel.
//!
//! The model (docs/fe-referee.md):
//! - the upper half of the specimen's cross-section, 0 ≤ r ≤ D/2, 0 ≤ y ≤ H/2, in CAX8R
//!   elements (8-node quadratic, reduced integration, which does not lock under plastic
//!   incompressibility), with the mid-plane y = 0 a symmetry plane (both platens carry the same
//!   friction) and the axis r = 0 held radially;
//! - finite strain (`NLGEOM`), `*ELASTIC` with the case's E and ν, `*PLASTIC` with the case's
//!   hardening y(α) (Eq. 10 or Johnson–Cook's A + B αⁿ) tabulated in true (Cauchy) stress
//!   against the equivalent plastic strain at [`TABLE_POINTS`] points up to
//!   α = [`TABLE_MAX_STRAIN`] (closer near α = 0, where Eq. 10's exponential and the power law
//!   bend); a case with a rate law or a thermal law is refused (the referee is quasi-static and
//!   isothermal), and a specimen mesh file is modelled as the cylinder of its real extent
//!   ([`with_mesh_extent`]);
//! - a rigid platen (one row of elements whose every node is prescribed), 2.2 specimen radii
//!   wide, so that the side may fold onto it; surface-to-surface `*CONTACT PAIR` of the
//!   specimen's top face and side (slave) against the platen (master), linear penalty
//!   `*SURFACE BEHAVIOR` of slope [`penalty_slope`], Coulomb `*FRICTION` with the case's μ and a
//!   stick slope of a tenth of the penalty slope (frictionless without the card when μ = 0);
//! - the platen displaced by half the case's travel v·t_end (the other half is the mirror
//!   image), quasi-statically: the specimen's elastic transit time H/c0 (0.8 µs for the paper's
//!   steel cylinder) is about 1/180 of the 150 µs loading and the platen speed 0.2 % of c0, so
//!   inertia changes the force by far less than the mesh does (radial inertia adds
//!   ρ R² ε̇² / 8 ≈ 30 kPa to a flow stress of 1–2 GPa); the material law is rate-independent.
//!
//! CalculiX expands an axisymmetric section into a 2° segment and reports forces for that
//! segment, so the full ring's force is [`AXISYMMETRIC_FORCE_SCALE`] = 180 times the printed
//! one; the frictionless deck reproduces the homogeneous J2 force with this factor (tested).
//!
//! The deck and its reader are physics only (no files, no processes); [`run_referee`] writes the deck into a
//! folder, runs CalculiX there and reads its output (`shpb-study fe-reference`).

use crate::shpb::Case;

mod cards;
mod check;
mod dat;
mod run;
mod section;
pub use check::{with_mesh_extent, CYLINDER_TOLERANCE};
pub use run::{run_referee, FeRunError, DECK_FILE, LOG_FILE, TABLE_FILE};
use section::{Block, AXIS_GAP};

/// The name of the deck and of CalculiX's outputs in a result folder (`fe.inp`, `fe.dat`).
pub const JOB: &str = "fe";
/// The columns of the result table, SI units in the names (`time_s` is the time at which the
/// case's s_i has travelled `displacement_m`).
pub const COLUMNS: [&str; 5] = ["time_s", "displacement_m", "strain_eng", "f_i_N", "max_radius_m"];
/// CalculiX's axisymmetric elements stand for a 2° segment: the full ring's force is 180 times
/// the force it reports.
pub const AXISYMMETRIC_FORCE_SCALE: f64 = 180.0;
/// Points of the tabulated hardening curve.
pub const TABLE_POINTS: usize = 301;
/// The largest equivalent plastic strain of the tabulated curve (the paper's 40 % compression
/// reaches about 0.5 on average and up to about 1.5 in the shear bands of a high-friction
/// specimen).
pub const TABLE_MAX_STRAIN: f64 = 3.0;
/// The default number of elements across the radius: a mesh of the mesh study
/// (docs/fe-referee.md) whose refinement changes the final force at μ = 0.35 by less than
/// 0.5 % (8 → 16: 0.1 %).
pub const DEFAULT_RADIAL_ELEMENTS: usize = 16;
/// The default grading of the mesh toward the rim (largest over smallest element): uniform,
/// the mesh of the mesh study.
pub const DEFAULT_GRADING: f64 = 1.0;
/// The default number of equal load increments.
pub const DEFAULT_INCREMENTS: usize = 100;

/// The mesh and load stepping of the referee.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeOptions {
    /// Elements across the specimen's radius; the axial count follows for square elements.
    pub radial_elements: usize,
    /// Equal increments of the platen travel (CalculiX may cut them when contact changes).
    pub increments: usize,
    /// Largest over smallest element size, the smallest at the rim (r = R, y = H/2), where
    /// friction makes the solution singular; 1 is a uniform mesh.
    pub grading: f64,
}

impl Default for FeOptions {
    fn default() -> Self {
        Self {
            radial_elements: DEFAULT_RADIAL_ELEMENTS,
            increments: DEFAULT_INCREMENTS,
            grading: DEFAULT_GRADING,
        }
    }
}

/// Why no deck could be made or no result read.
#[derive(Debug, thiserror::Error)]
pub enum FeError {
    /// The case or an option cannot be modelled.
    #[error("{0}")]
    Unsupported(String),
    /// The `.dat` file does not hold what the deck asks CalculiX to print.
    #[error("{JOB}.dat: {0}")]
    Output(String),
}

/// One load increment of the referee, in the units of [`COLUMNS`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeRow {
    /// The case time at this travel, s (travel / velocity).
    pub time_s: f64,
    /// Travel of s_i towards s_t, m.
    pub displacement_m: f64,
    /// Engineering strain travel / H.
    pub strain_eng: f64,
    /// Force on the incident surface, compression positive, N (the whole ring).
    pub f_i: f64,
    /// Largest distance of a surface node from the axis, m (the barrel radius).
    pub max_radius_m: f64,
}

impl FeRow {
    /// The values in the order of [`COLUMNS`].
    pub fn values(&self) -> [f64; 5] {
        [self.time_s, self.displacement_m, self.strain_eng, self.f_i, self.max_radius_m]
    }
}

/// A CalculiX deck of a case, with what is needed to read its output back.
#[derive(Clone, Debug)]
pub struct FeModel {
    deck: String,
    /// Initial radius of every node of the specimen's top face and side, by node number.
    surface_radius: Vec<(usize, f64)>,
    /// Half the specimen height, m (the modelled half).
    half_height: f64,
    /// Half the travel, m: the platen's displacement in the deck.
    half_travel: f64,
    /// Speed of s_i, m/s.
    velocity: f64,
}

/// The linear pressure–overclosure slope, N/m³: 250 E / D (1.15e16 N/m³ for the paper's
/// specimen), so that a contact pressure of the order of the flow stress overlaps the surfaces
/// by about 1e-5 of the diameter, far below the travel.
pub fn penalty_slope(case: &Case) -> f64 {
    250.0 * case.material.youngs_modulus / case.specimen.diameter
}

impl FeModel {
    /// The deck of a velocity-loaded `case` (already validated) on the mesh of `options`.
    pub fn new(case: &Case, options: &FeOptions) -> Result<FeModel, FeError> {
        check::check_options(case, options)?;
        let radius = case.specimen.diameter / 2.0;
        let half_height = case.specimen.height / 2.0;
        let nr = options.radial_elements;
        let ny = ((nr as f64 * half_height / radius).round() as usize).max(1);
        let inner = AXIS_GAP * radius;
        let specimen = Block {
            first: 1,
            nx: nr,
            ny,
            origin: [inner, 0.0],
            size: [radius - inner, half_height],
            grading: [options.grading; 2],
        };
        let thickness = half_height / ny as f64;
        let platen = Block {
            first: specimen.end(),
            nx: 2 * nr,
            ny: 1,
            origin: [0.0, half_height],
            size: [2.2 * radius, thickness],
            grading: [1.0; 2],
        };
        let travel = case.loading.velocity * case.loading.end_time;
        let mut deck = String::from("*HEADING\n");
        deck += &format!(
            "shpb-study fe-reference: {} (half section, mu = {}, travel {} m)\n*NODE\n",
            case.name, case.contact.friction, travel
        );
        specimen.node_lines(&mut deck);
        platen.node_lines(&mut deck);
        let (top, side) = section::element_lines(&mut deck, &specimen, &platen);
        section::surfaces_and_sets(&mut deck, &specimen, &platen, &top, &side);
        cards::material_lines(&mut deck, case)?;
        cards::contact_lines(&mut deck, case);
        cards::step_lines(&mut deck, travel / 2.0, options.increments);
        let surface_radius = section::surface_nodes(&specimen)
            .into_iter()
            .map(|(i, j)| (specimen.node(i, j), specimen.position(i, j)[0]))
            .collect();
        Ok(FeModel {
            deck,
            surface_radius,
            half_height,
            half_travel: travel / 2.0,
            velocity: case.loading.velocity,
        })
    }

    /// The deck (`fe.inp`).
    pub fn deck(&self) -> &str {
        &self.deck
    }

    /// The travel of s_i the deck applies (velocity × end time), m.
    pub fn travel(&self) -> f64 {
        2.0 * self.half_travel
    }
}
