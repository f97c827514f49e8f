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
//! This file is physics only (no files, no processes); [`run_referee`] writes the deck into a
//! folder, runs CalculiX there and reads its output (`shpb-study fe-reference`).

use crate::material::{RateLaw, ThermalLaw};
use crate::mesh::HexMesh;
use crate::shpb::case::LoadingKind;
use crate::shpb::Case;

mod run;
pub use run::{run_referee, FeRunError, DECK_FILE, LOG_FILE, TABLE_FILE};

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
#[allow(non_snake_case)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeRow {
    /// The case time at this travel, s (travel / velocity).
    pub time_s: f64,
    /// Travel of s_i towards s_t, m.
    pub displacement_m: f64,
    /// Engineering strain travel / H.
    pub strain_eng: f64,
    /// Force on the incident surface, compression positive, N (the whole ring).
    pub f_i_N: f64,
    /// Largest distance of a surface node from the axis, m (the barrel radius).
    pub max_radius_m: f64,
}

impl FeRow {
    /// The values in the order of [`COLUMNS`].
    pub fn values(&self) -> [f64; 5] {
        [self.time_s, self.displacement_m, self.strain_eng, self.f_i_N, self.max_radius_m]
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

/// The equivalent plastic strains of the tabulated hardening curve: 0 to
/// [`TABLE_MAX_STRAIN`], quadratically spaced (fine where Eq. 10's exponential and the power
/// law bend).
fn table_strains() -> impl Iterator<Item = f64> {
    let last = (TABLE_POINTS - 1) as f64;
    (0..TABLE_POINTS).map(move |k| TABLE_MAX_STRAIN * (k as f64 / last).powi(2))
}

/// The structured node grid of one block of 8-node quadrilaterals: `(2 nx + 1) × (2 ny + 1)`
/// positions without the element centres, numbered row by row from `first`.
struct Block {
    first: usize,
    nx: usize,
    ny: usize,
    origin: [f64; 2],
    size: [f64; 2],
    /// Largest over smallest element size along x and y, the smallest at the far (+) end.
    grading: [f64; 2],
}

/// Inner radius of the section over the specimen's radius. CalculiX's surface-to-surface
/// contact does not act on a slave face that touches the axis: with the section starting at
/// r = 0 the nodes of the first face sank into the platen (77 µm at μ = 0.2, 150 µs), unloaded.
/// Starting at r = R/200 with u_r = 0 there (a pin of 0.0025 % of the face's area) keeps the
/// whole face in contact; f_i changed by +0.12 % at μ = 0.2.
const AXIS_GAP: f64 = 5e-3;

/// The fraction of a block's length at element boundary `k` of `n`, the element sizes
/// shrinking geometrically to `1 / grading` of the first at the far end.
fn graded(k: usize, n: usize, grading: f64) -> f64 {
    if n < 2 || grading == 1.0 {
        return k as f64 / n as f64;
    }
    let q = grading.powf(-1.0 / (n - 1) as f64);
    (1.0 - q.powi(k as i32)) / (1.0 - q.powi(n as i32))
}

impl Block {
    /// Whether grid position (i, j) holds a node (element centres do not).
    fn has(i: usize, j: usize) -> bool {
        !(i % 2 == 1 && j % 2 == 1)
    }

    /// The node number at grid position (i, j).
    fn node(&self, i: usize, j: usize) -> usize {
        let full = 2 * self.nx + 1;
        // Rows below j: even rows hold `full` nodes, odd rows `nx + 1`.
        let below = (j / 2) * (full + self.nx + 1) + (j % 2) * full;
        let within = if j % 2 == 1 { i / 2 } else { i };
        self.first + below + within
    }

    /// The number after the block's last node.
    fn end(&self) -> usize {
        self.node(2 * self.nx, 2 * self.ny) + 1
    }

    /// The coordinates of grid position (i, j): element corners graded, mid-side nodes
    /// halfway between them.
    fn position(&self, i: usize, j: usize) -> [f64; 2] {
        let along = |d: usize, i: usize, n: usize| {
            let at = |k: usize| graded(k, n, self.grading[d]);
            let fraction =
                if i.is_multiple_of(2) { at(i / 2) } else { 0.5 * (at(i / 2) + at(i / 2 + 1)) };
            self.origin[d] + self.size[d] * fraction
        };
        [along(0, i, self.nx), along(1, j, self.ny)]
    }

    /// `*NODE` lines of the block.
    fn node_lines(&self, out: &mut String) {
        for j in 0..=2 * self.ny {
            for i in (0..=2 * self.nx).filter(|&i| Self::has(i, j)) {
                let [x, y] = self.position(i, j);
                out.push_str(&format!("{},{x:.12e},{y:.12e}\n", self.node(i, j)));
            }
        }
    }

    /// The 8 nodes of element (ex, ey) in CalculiX order: corners counter-clockwise from the
    /// lower left, then the mid-sides bottom, right, top, left (faces S1 bottom, S2 right,
    /// S3 top, S4 left).
    fn element(&self, ex: usize, ey: usize) -> [usize; 8] {
        let (i, j) = (2 * ex, 2 * ey);
        let n = |a: usize, b: usize| self.node(i + a, j + b);
        [n(0, 0), n(2, 0), n(2, 2), n(0, 2), n(1, 0), n(2, 1), n(1, 2), n(0, 1)]
    }
}

/// Comma-separated lines of at most 8 numbers (CalculiX reads 16 per line for sets).
fn set_lines(out: &mut String, items: impl IntoIterator<Item = usize>) {
    let items: Vec<String> = items.into_iter().map(|n| n.to_string()).collect();
    for chunk in items.chunks(8) {
        out.push_str(&chunk.join(","));
        out.push('\n');
    }
}

impl FeModel {
    /// The deck of a velocity-loaded `case` (already validated) on the mesh of `options`.
    pub fn new(case: &Case, options: &FeOptions) -> Result<FeModel, FeError> {
        check_options(case, options)?;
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
        let (top, side) = element_lines(&mut deck, &specimen, &platen);
        surfaces_and_sets(&mut deck, &specimen, &platen, &top, &side);
        material_lines(&mut deck, case)?;
        contact_lines(&mut deck, case);
        step_lines(&mut deck, travel / 2.0, options.increments);
        let surface_radius = surface_nodes(&specimen)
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

    /// The rows of CalculiX's `.dat` output of this deck, one per converged increment, from
    /// the unloaded state on.
    pub fn parse_dat(&self, dat: &str) -> Result<Vec<FeRow>, FeError> {
        let mut rows = vec![FeRow {
            time_s: 0.0,
            displacement_m: 0.0,
            strain_eng: 0.0,
            f_i_N: 0.0,
            max_radius_m: self.surface_radius.iter().map(|&(_, r)| r).fold(0.0, f64::max),
        }];
        let radius_of: std::collections::HashMap<usize, f64> =
            self.surface_radius.iter().copied().collect();
        let mut lines = dat.lines().enumerate();
        while let Some((n, line)) = lines.next() {
            if !line.contains("total force (fx,fy,fz) for set PLATEN") {
                continue;
            }
            let values = next_numbers(&mut lines, n)?;
            let fy = *values.get(1).ok_or_else(|| bad_line(n + 1, "no y force"))?;
            let (n_u, header) = lines.next().ok_or_else(|| bad_line(n + 1, "ends"))?;
            let header = if header.trim().is_empty() {
                lines.next().ok_or_else(|| bad_line(n_u + 1, "ends"))?
            } else {
                (n_u, header)
            };
            if !header.1.contains("displacements (vx,vy,vz) for set SURFACE") {
                return Err(bad_line(header.0 + 1, "expected the SURFACE displacements"));
            }
            let max_radius = self.max_radius(&mut lines, &radius_of)?;
            let fraction = step_time(line, n)?;
            let half_travel = fraction * self.half_travel;
            rows.push(FeRow {
                time_s: 2.0 * half_travel / self.velocity,
                displacement_m: 2.0 * half_travel,
                strain_eng: half_travel / self.half_height,
                f_i_N: -fy * AXISYMMETRIC_FORCE_SCALE,
                max_radius_m: max_radius,
            });
        }
        if rows.len() == 1 {
            return Err(FeError::Output("no converged increment (no PLATEN force)".into()));
        }
        Ok(rows)
    }

    /// The largest r0 + u_r over the displacement lines that follow (until a blank line after
    /// the first value line).
    fn max_radius<'a>(
        &self,
        lines: &mut impl Iterator<Item = (usize, &'a str)>,
        radius_of: &std::collections::HashMap<usize, f64>,
    ) -> Result<f64, FeError> {
        let mut max = 0.0_f64;
        let mut seen = 0;
        for (n, line) in lines.by_ref() {
            let parts: Vec<&str> = line.split_whitespace().collect();
            if parts.is_empty() {
                if seen > 0 {
                    break;
                }
                continue;
            }
            let node = parts[0].parse::<usize>().map_err(|_| bad_line(n + 1, "no node"))?;
            let ur = parts.get(1).and_then(|v| parse_fortran(v));
            let (Some(r0), Some(ur)) = (radius_of.get(&node), ur) else {
                return Err(bad_line(n + 1, "not a SURFACE node displacement"));
            };
            max = max.max(r0 + ur);
            seen += 1;
        }
        if seen == radius_of.len() {
            Ok(max)
        } else {
            Err(FeError::Output(format!(
                "{seen} SURFACE displacements in a block, expected {}",
                radius_of.len()
            )))
        }
    }
}

/// The options and the case within what the referee models.
fn check_options(case: &Case, options: &FeOptions) -> Result<(), FeError> {
    check_law(case)?;
    if case.loading.kind != LoadingKind::Velocity {
        return Err(FeError::Unsupported(
            "loading.kind = \"bars\": the referee models the paper's loading only (s_i at loading.velocity, s_t fixed)".into(),
        ));
    }
    let max = crate::limits::MAX_FE_RADIAL_ELEMENTS;
    if options.radial_elements < 2 || options.radial_elements > max {
        return Err(FeError::Unsupported(format!(
            "--elements {} must be >= 2 and <= {max}",
            options.radial_elements
        )));
    }
    let range = &crate::limits::FE_GRADING;
    if !range.contains(options.grading) {
        return Err(FeError::Unsupported(format!(
            "--grading {}: {}",
            options.grading,
            range.allowed()
        )));
    }
    let max = crate::limits::MAX_FE_INCREMENTS;
    if options.increments < 10 || options.increments > max {
        return Err(FeError::Unsupported(format!(
            "--increments {} must be >= 10 and <= {max}",
            options.increments
        )));
    }
    Ok(())
}

/// Refuse a law the quasi-static, isothermal referee cannot represent: a strain-rate factor
/// (its load increments carry no physical time, and `*PLASTIC` is rate-independent) and
/// thermal softening (no heat equation: the adiabatic heating the case's law softens with is
/// not modelled).
fn check_law(case: &Case) -> Result<(), FeError> {
    let m = &case.material;
    if m.plasticity && m.rate_law != RateLaw::None {
        return Err(FeError::Unsupported(format!(
            "material.rate_law = \"{}\": the referee is quasi-static (its load increments have no physical time, its *PLASTIC table no rate), so it cannot represent a strain-rate law; refer the rate-independent law (remove material.rate_law) or compare at one rate yourself",
            law_name(&m.rate_law)
        )));
    }
    if m.plasticity && m.thermal_law != ThermalLaw::None {
        return Err(FeError::Unsupported(format!(
            "material.thermal_law = \"{}\": the referee is isothermal (no adiabatic heating), so it cannot represent thermal softening; refer the law without it (remove material.thermal_law)",
            law_name(&m.thermal_law)
        )));
    }
    Ok(())
}

/// The case-file name of a law key's value (`johnson_cook`).
fn law_name<T: serde::Serialize>(law: &T) -> String {
    serde_json::to_value(law).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
}

/// Largest relative difference of a specimen mesh's x and z extents, and of its volume from
/// that of the cylinder of its extent, that the axisymmetric referee accepts as a cylinder of
/// axis y (a faceted hexahedral cylinder of 8 segments on the circle has 90 % of it).
pub const CYLINDER_TOLERANCE: f64 = 0.12;

/// `case` with `specimen.diameter` and `specimen.height` set to the extent of its specimen
/// mesh `mesh` (a mesh file): the referee models the specimen the case runs. Refused unless the
/// mesh is a cylinder of axis y: equal x and z extents and the volume of that cylinder, within
/// [`CYLINDER_TOLERANCE`].
pub fn with_mesh_extent(case: &Case, mesh: &HexMesh) -> Result<Case, FeError> {
    let not = |why: String| {
        FeError::Unsupported(format!(
            "specimen.mesh = {:?}: {why}; the axisymmetric referee models a cylinder of axis y",
            crate::limits::shorten(&case.specimen.mesh)
        ))
    };
    let (lo, hi) = mesh.bounding_box().ok_or_else(|| not("the mesh has no nodes".into()))?;
    let extent = hi - lo;
    let diameter = 0.5 * (extent.x + extent.z);
    let number = crate::limits::number;
    if (extent.x - extent.z).abs() > CYLINDER_TOLERANCE * diameter {
        return Err(not(format!(
            "it spans {} m along x and {} m along z",
            number(extent.x),
            number(extent.z)
        )));
    }
    let cylinder = std::f64::consts::PI * diameter * diameter / 4.0 * extent.y;
    let volume = mesh.volume();
    if (volume / cylinder - 1.0).abs() > CYLINDER_TOLERANCE {
        return Err(not(format!(
            "its volume {} m³ is {} of the cylinder of its extent ({} m across, {} m high)",
            crate::limits::approx(volume),
            crate::limits::approx(volume / cylinder),
            number(diameter),
            number(extent.y)
        )));
    }
    let mut real = case.clone();
    real.specimen.diameter = diameter;
    real.specimen.height = extent.y;
    Ok(real)
}

/// The grid positions of the specimen's side (r = R) and top face (y = H/2), corner once.
fn surface_nodes(specimen: &Block) -> Vec<(usize, usize)> {
    let side = (0..=2 * specimen.ny).map(|j| (2 * specimen.nx, j));
    let top = (0..2 * specimen.nx).map(|i| (i, 2 * specimen.ny));
    side.chain(top).collect()
}

/// `*ELEMENT` blocks; returns the specimen's top-row and outer-column elements.
fn element_lines(out: &mut String, specimen: &Block, platen: &Block) -> (Vec<usize>, Vec<usize>) {
    let (mut top, mut side) = (Vec::new(), Vec::new());
    let mut number = 0;
    out.push_str("*ELEMENT,TYPE=CAX8R,ELSET=SPECIMEN\n");
    for ey in 0..specimen.ny {
        for ex in 0..specimen.nx {
            number += 1;
            push_element(out, number, &specimen.element(ex, ey));
            if ey + 1 == specimen.ny {
                top.push(number);
            }
            if ex + 1 == specimen.nx {
                side.push(number);
            }
        }
    }
    out.push_str("*ELEMENT,TYPE=CAX8R,ELSET=PLATENS\n");
    for ex in 0..platen.nx {
        number += 1;
        push_element(out, number, &platen.element(ex, 0));
    }
    (top, side)
}

/// One element line.
fn push_element(out: &mut String, number: usize, nodes: &[usize; 8]) {
    let nodes: Vec<String> = nodes.iter().map(|n| n.to_string()).collect();
    out.push_str(&format!("{number},{}\n", nodes.join(",")));
}

/// The contact surfaces and the node sets of boundary conditions and output.
fn surfaces_and_sets(
    out: &mut String,
    specimen: &Block,
    platen: &Block,
    top: &[usize],
    side: &[usize],
) {
    out.push_str("*SURFACE,NAME=SLAVE,TYPE=ELEMENT\n");
    top.iter().for_each(|e| out.push_str(&format!("{e},S3\n")));
    side.iter().for_each(|e| out.push_str(&format!("{e},S2\n")));
    out.push_str("*SURFACE,NAME=MASTER,TYPE=ELEMENT\n");
    let first_platen = specimen.nx * specimen.ny + 1;
    (0..platen.nx).for_each(|k| out.push_str(&format!("{},S1\n", first_platen + k)));
    out.push_str("*NSET,NSET=AXIS\n");
    set_lines(out, (0..=2 * specimen.ny).map(|j| specimen.node(0, j)));
    out.push_str("*NSET,NSET=MIDPLANE\n");
    set_lines(out, (0..=2 * specimen.nx).map(|i| specimen.node(i, 0)));
    out.push_str("*NSET,NSET=PLATEN\n");
    set_lines(out, platen.first..platen.end());
    out.push_str("*NSET,NSET=SURFACE\n");
    set_lines(out, surface_nodes(specimen).into_iter().map(|(i, j)| specimen.node(i, j)));
}

/// The specimen's material (E, ν, the hardening y(α) tabulated) and the platen's (never
/// strained: all its nodes are prescribed).
fn material_lines(out: &mut String, case: &Case) -> Result<(), FeError> {
    let m = &case.material;
    out.push_str("*MATERIAL,NAME=SPECIMEN\n*ELASTIC\n");
    out.push_str(&format!("{:.9e},{}\n", m.youngs_modulus, m.poisson_ratio));
    let law = m.principal_law().map_err(|e| FeError::Unsupported(e.to_string()))?;
    if let Some(hardening) = law.hardening {
        out.push_str("*PLASTIC\n");
        for a in table_strains() {
            let y = hardening.yield_stress(a);
            out.push_str(&format!("{y:.9e},{a:.9e}\n"));
        }
    }
    out.push_str("*MATERIAL,NAME=PLATEN\n*ELASTIC\n");
    out.push_str(&format!("{:.9e},0.25\n", 100.0 * m.youngs_modulus));
    out.push_str("*SOLID SECTION,ELSET=SPECIMEN,MATERIAL=SPECIMEN\n");
    out.push_str("*SOLID SECTION,ELSET=PLATENS,MATERIAL=PLATEN\n");
    Ok(())
}

/// Penalty contact with Coulomb friction (μ of the case, stick slope a tenth of the penalty
/// slope: the elastic slip before sliding, μ p / slope, stays below 1e-4 of the diameter).
fn contact_lines(out: &mut String, case: &Case) {
    let slope = penalty_slope(case);
    out.push_str("*SURFACE INTERACTION,NAME=PLATEN_CONTACT\n");
    out.push_str(&format!("*SURFACE BEHAVIOR,PRESSURE-OVERCLOSURE=LINEAR\n{slope:.6e}\n"));
    let mu = case.contact.friction;
    if mu > 0.0 {
        out.push_str(&format!("*FRICTION\n{mu},{:.6e}\n", slope / 10.0));
    }
    out.push_str("*CONTACT PAIR,INTERACTION=PLATEN_CONTACT,TYPE=SURFACE TO SURFACE\n");
    out.push_str("SLAVE,MASTER\n");
}

/// Symmetry and rigid-platen conditions, the quasi-static step and its printed output.
fn step_lines(out: &mut String, half_travel: f64, increments: usize) {
    out.push_str("*BOUNDARY\nAXIS,1,1,0.\nMIDPLANE,2,2,0.\nPLATEN,1,1,0.\n");
    let dt = 1.0 / increments as f64;
    out.push_str("*STEP,NLGEOM,INC=100000\n*STATIC\n");
    out.push_str(&format!("{dt:e},1.0,1e-6,{dt:e}\n"));
    out.push_str(&format!("*BOUNDARY\nPLATEN,2,2,{:.12e}\n", -half_travel));
    out.push_str("*NODE PRINT,NSET=PLATEN,TOTALS=ONLY\nRF\n");
    out.push_str("*NODE PRINT,NSET=SURFACE\nU\n*END STEP\n");
}

/// The step time at the end of a `.dat` block header (`... and time  0.1000000E+00`).
fn step_time(line: &str, n: usize) -> Result<f64, FeError> {
    line.split_whitespace()
        .last()
        .and_then(parse_fortran)
        .ok_or_else(|| bad_line(n + 1, "no step time at the end of the line"))
}

/// The numbers of the next non-blank line.
fn next_numbers<'a>(
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    after: usize,
) -> Result<Vec<f64>, FeError> {
    for (n, line) in lines.by_ref() {
        if line.trim().is_empty() {
            continue;
        }
        return line
            .split_whitespace()
            .map(|v| parse_fortran(v).ok_or_else(|| bad_line(n + 1, "not a number")))
            .collect();
    }
    Err(bad_line(after + 1, "the file ends before the values"))
}

/// A Fortran-printed number (`-1.234E+02`, also `-1.234-102` for exponents of three digits).
fn parse_fortran(v: &str) -> Option<f64> {
    if let Ok(x) = v.parse::<f64>() {
        return Some(x);
    }
    let cut = v.rfind(['+', '-']).filter(|&i| i > 0)?;
    let (mantissa, exponent) = v.split_at(cut);
    Some(mantissa.parse::<f64>().ok()? * 10f64.powi(exponent.parse::<i32>().ok()?))
}

/// An output error at line `n` (1-based).
fn bad_line(n: usize, what: &str) -> FeError {
    FeError::Output(format!("line {n}: {what}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_numbers_every_node_once_and_elements_close() {
        let b = Block {
            first: 1,
            nx: 3,
            ny: 2,
            origin: [0.0, 0.0],
            size: [1.0, 1.0],
            grading: [1.0; 2],
        };
        let mut seen = Vec::new();
        for j in 0..=4 {
            for i in (0..=6).filter(|&i| Block::has(i, j)) {
                seen.push(b.node(i, j));
            }
        }
        let expected: Vec<usize> = (1..b.end()).collect();
        assert_eq!(seen, expected);
        // Element (1, 1): its corner 3 is the corner 1 of element (2, 2)'s lower-left
        // neighbour pattern, i.e. position (4, 4).
        assert_eq!(b.element(1, 1)[2], b.node(4, 4));
        assert_eq!(b.element(0, 0)[4], b.node(1, 0));
    }

    #[test]
    fn graded_sizes_shrink_by_the_grading_and_fill_the_length() {
        let n = 5;
        let size = |k: usize| graded(k + 1, n, 4.0) - graded(k, n, 4.0);
        assert!((graded(n, n, 4.0) - 1.0).abs() < 1e-15);
        assert!((size(0) / size(n - 1) - 4.0).abs() < 1e-12);
        assert_eq!(graded(2, 4, 1.0), 0.5);
    }

    #[test]
    fn fortran_numbers_with_three_digit_exponents_parse() {
        assert_eq!(parse_fortran("-1.5E+02"), Some(-150.0));
        assert_eq!(parse_fortran("2.0-102"), Some(2.0e-102));
        assert_eq!(parse_fortran("x"), None);
    }

    #[test]
    fn a_bar_loaded_case_and_a_tiny_mesh_are_refused_with_the_value() {
        let mut case = Case::default();
        let few = FeOptions { radial_elements: 1, ..FeOptions::default() };
        let e = FeModel::new(&case, &few).expect_err("one element");
        assert!(e.to_string().contains("--elements 1"), "{e}");
        case.loading.kind = LoadingKind::Bars;
        let e = FeModel::new(&case, &FeOptions::default()).expect_err("bars");
        assert!(e.to_string().contains("loading.kind"), "{e}");
    }
}
