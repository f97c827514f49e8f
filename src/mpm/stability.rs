//! The stable time step of the penalty springs on the grid nodes.
//!
//! A contact point's spring acts on the grid through the shape functions of the corners that
//! carry its force, so the springs load the lumped nodal masses, which hold several points'
//! mass, not the contact point's own. With `ψ_I(c)` the share of contact point c's force that
//! node I receives (`Σ_I ψ_I = 1`) and `κ_c` its stiffness, the springs' stiffness matrix is
//! `K_IJ = Σ_c κ_c ψ_I(c) ψ_J(c)`; its row sums are `Σ_c κ_c ψ_I(c)`, so by Gershgorin's theorem
//! every frequency of `M⁻¹K` is below `ω_max` with `ω_max² = max_I Σ_c κ_c ψ_I(c) / m_I`, and the
//! central-difference step of the springs alone is stable up to `2 / ω_max`.
//!
//! The same nodes also carry the material's stiffness, whose Gershgorin row sums would add to
//! the springs'. [`with_grid`] adds in their place the grid's CFL frequency `2 c_p / h` (the
//! step `h / c_p`), in squares: `Δt = 2 / √(ω_max² + (2 c_p / h)²)`. That term is the usual
//! estimate, not a bound, for MPM (the grid alone keeps a factor 0.5 on it), so the combined
//! step is a measured rule rather than a theorem: on the SHPB model
//! (studies/numerics/nodal-bound.toml) it separates what was measured, within 0.1 % of
//! dt = 5e-9 s up to 1.006 × it, +0.2 % at 1.08 ×, +4.9 % at 1.11 × and +16 % at 1.16 × it.

use super::contact::{with_surface, Contact, ContactPoints, RigidPlane, Surface};
use super::grid::{Cell, Grid};
use super::particles::Particles;
use crate::mesh::hex;
use nalgebra::Vector3;

/// The share of a plane's end area that the domain faces in contact at the start must cover
/// for [`nodal_spring_step`] to count them (below it the ends are not flat, and springs that
/// come into contact later could load other nodes).
pub const END_COVERAGE: f64 = 0.9;

/// `2 / ω_max` of the contact springs on the nodal masses (module docs), s: the springs of
/// stiffness `penalty` (N/m per material point, shared as [`ContactPoints::penalty_share`]
/// says) of the contact points on `points` of `particles` that lie within `band` (m) of one of
/// `planes` at t = 0 (those in contact at the start), on a `grid` of the solver's spacing
/// (refitted to the points; its masses are not touched). `None` (no bound: take the point
/// limit) for contact on the material points, which start half a layer away from the planes,
/// if the domain faces within `band` of a plane cover less than [`END_COVERAGE`] of
/// `end_area` (m², the specimen's cross-section: ends that are not flat), or if the points
/// leave the grid's region.
pub fn nodal_spring_step(
    particles: &Particles,
    grid: &mut Grid,
    planes: &[RigidPlane],
    (points, penalty): (ContactPoints, f64),
    (band, end_area): (f64, f64),
) -> Option<f64> {
    if points == ContactPoints::MaterialPoints || !ends_covered(particles, planes, band, end_area) {
        return None;
    }
    with_surface!(points, S => start_spring_step::<S>(particles, grid, planes, penalty, band))
}

/// [`nodal_spring_step`] of the contact points of `S` once the ends are found flat.
fn start_spring_step<S: Surface>(
    particles: &Particles,
    grid: &mut Grid,
    planes: &[RigidPlane],
    penalty: f64,
    band: f64,
) -> Option<f64> {
    let [lo, hi] = particles.corner_bounds();
    grid.fit(lo, hi).ok()?;
    let n_nodes = grid.nodes.len();
    let (mut mass, mut stiffness) = (vec![0.0; n_nodes], vec![0.0; n_nodes]);
    let add = |x: &Vector3<f64>, to: &mut [f64], amount: f64| {
        let st = grid.stencil(x);
        for n in 0..8 {
            to[st.nodes[n]] += amount * st.weights[n];
        }
    };
    let kappa = penalty * S::PENALTY_SHARE;
    for p in 0..particles.len() {
        let (corners, dom, m) = (particles.corners(p), &particles.domain[p], particles.mass[p]);
        for a in 0..8 {
            add(&corners[a], &mut mass, m * dom.weights[a]);
        }
        let near = |x: &Vector3<f64>| planes.iter().any(|plane| plane.gap(x, 0.0) < band);
        let xc = S::positions(&particles.x[p], &corners);
        for slot in (0..S::PER_DOMAIN).filter(|&slot| near(&xc[slot])) {
            S::carriers(slot, &dom.weights, |a, share| {
                add(&corners[a], &mut stiffness, kappa * share);
            });
        }
    }
    let omega2 = mass
        .iter()
        .zip(&stiffness)
        .filter(|(m, _)| **m > 0.0)
        .map(|(m, k)| k / m)
        .fold(0.0, f64::max);
    Some(2.0 / omega2.sqrt())
}

/// `2 / ω_max` of the springs in contact now ([`Contact::springs`]) on the nodal masses of the
/// last particle-to-grid, s: `grid` as that step left it, with the cells of every point's
/// domain corners there (`corner_cells`) and `rows` a scratch buffer. `None` if no spring
/// holds. A face's spring reaches the nodes through its 4 corners (a quarter each), a
/// material point's through all 8 with the domain's corner weights.
///
/// [`nodal_spring_step`] takes the springs of the start; this one follows the run (the rim
/// folding onto a plane brings springs onto other nodes). Its `ω_max²` is the smaller of two
/// Gershgorin bounds, both valid: the rows of `M⁻¹K` (the start's, module docs) and the rows
/// of the symmetric `M^-½ K M^-½`, `Σ_J K_IJ / √(m_I m_J)` (each the largest over the nodes;
/// the smaller of the two is taken). The first alone is fooled by a
/// node that a spring's corner touches with a share ε and nothing else (an end that crossed a
/// grid plane by round-off): its row is `κ ε / (m_c ε)`, a contact point's own frequency,
/// while its true share of the spectrum vanishes with ε, as the second row does (`√ε`).
pub fn spring_step_now(
    grid: &Grid,
    corner_cells: &[[Cell; 8]],
    particles: &Particles,
    contact: &Contact,
    rows: &mut Vec<[f64; 2]>,
) -> Option<f64> {
    rows.clear();
    rows.resize(grid.nodes.len(), [0.0; 2]);
    with_surface!(contact.points, S => spring_rows::<S>(grid, corner_cells, particles, contact, rows));
    // With mirror planes, a spring's image acts on the images of the nodes it reaches beyond
    // a plane (whose masses are their images', Grid::set_mirror).
    for ghost in 0..rows.len() {
        if let Some((image, _)) = grid.mirror_image(ghost) {
            let row = rows[ghost];
            rows[image][0] += row[0];
            rows[image][1] += row[1];
        }
    }
    // Each bound is the largest of its rows; the smaller bound holds.
    let (mut plain, mut symmetric) = (0.0_f64, 0.0_f64);
    for (node, row) in grid.nodes.iter().zip(rows.iter()).filter(|(n, _)| n.mass > 0.0) {
        plain = plain.max(row[0] / node.mass);
        symmetric = symmetric.max(row[1] / node.mass.sqrt());
    }
    let omega2 = plain.min(symmetric);
    (omega2 > 0.0).then(|| 2.0 / omega2.sqrt())
}

/// Add the rows of [`spring_step_now`] of every spring in contact, with the contact points of
/// `S`, to `rows` (zero, one per node): row I gains `κ ψ_I(c)` and `κ ψ_I(c) s_c`.
fn spring_rows<S: Surface>(
    grid: &Grid,
    corner_cells: &[[Cell; 8]],
    particles: &Particles,
    contact: &Contact,
    rows: &mut [[f64; 2]],
) {
    let kappa = contact.law.penalty * S::PENALTY_SHARE;
    let mass = |node: usize| grid.nodes[node].mass;
    let mut reach = [(0, 0.0); 64];
    for (p, slot) in contact.springs() {
        let weights = &particles.domain[p].weights;
        let reach = spring_reach::<S>(grid, &corner_cells[p], weights, slot, &mut reach);
        // s_c = Σ_J ψ_J(c) / √m_J (over the nodes it reaches: a stencil's zero weight may sit
        // on a node without mass), then row I gains κ ψ_I(c) and κ ψ_I(c) s_c.
        let s_c: f64 =
            reach.iter().filter(|(_, psi)| *psi > 0.0).map(|&(n, psi)| psi / mass(n).sqrt()).sum();
        for &(node, psi) in reach {
            rows[node][0] += kappa * psi;
            rows[node][1] += kappa * psi * s_c;
        }
    }
}

/// The nodes contact point `slot` of a point reaches, with its shares `ψ_I(c)`, written into
/// `out` (a node may come more than once): through the stencils (`cells`) of the corners that
/// carry it ([`Surface::carriers`]: one corner, a face's 4 corners a quarter each, or a
/// material point's 8 with the domain's corner `weights`).
fn spring_reach<'a, S: Surface>(
    grid: &Grid,
    cells: &[Cell; 8],
    weights: &[f64; 8],
    slot: usize,
    out: &'a mut [(usize, f64); 64],
) -> &'a [(usize, f64)] {
    let mut len = 0;
    S::carriers(slot, weights, |a, share| {
        let st = grid.cell_stencil(&cells[a]);
        for n in 0..8 {
            out[len] = (st.nodes[n], share * st.weights[n]);
            len += 1;
        }
    });
    &out[..len]
}

/// True if, for every plane, the domain faces whose centre lies within `band` (m) of it at
/// t = 0 cover at least [`END_COVERAGE`] of `end_area` (m²).
fn ends_covered(particles: &Particles, planes: &[RigidPlane], band: f64, end_area: f64) -> bool {
    let mut covered = vec![0.0; planes.len()];
    for p in 0..particles.len() {
        let corners = particles.corners(p);
        for face in &hex::FACES {
            let centre = hex::face_centre(&corners, face);
            for (plane, area) in planes.iter().zip(covered.iter_mut()) {
                if plane.gap(&centre, 0.0) < band {
                    *area += quad_area(&face.map(|a| corners[a]));
                }
            }
        }
    }
    covered.iter().all(|area| *area >= END_COVERAGE * end_area)
}

/// Area of a flat quadrilateral with corners `x` in any order (m²): half the cross product of
/// its diagonals, the largest of the three pairings of its corners.
fn quad_area(x: &[Vector3<f64>; 4]) -> f64 {
    let cross = |a: usize, b: usize, c: usize, d: usize| (x[b] - x[a]).cross(&(x[d] - x[c])).norm();
    0.5 * cross(0, 2, 1, 3).max(cross(0, 3, 1, 2)).max(cross(0, 1, 2, 3))
}

/// The stable step of springs whose own step is `springs` (s) on nodes that also carry a
/// material whose grid CFL step is `grid` (s): `2/√((2/springs)² + (2/grid)²)` (module docs).
pub fn with_grid(springs: f64, grid: f64) -> f64 {
    1.0 / (springs.powi(-2) + grid.powi(-2)).sqrt()
}

/// The bound against the exact stable step of the same springs on the same lumped masses.
#[cfg(test)]
mod tests {
    use super::nodal_spring_step;
    use crate::material::NeoHooke;
    use crate::mesh::{box_mesh, hex};
    use crate::mpm::{Contact, ContactPoints, Grid, Particles, PenaltyLaw, RigidPlane, Solver};
    use nalgebra::{DMatrix, DVector, Unit, Vector3};

    /// The planes at the bottom and top of `particles` (normals into the material).
    fn end_planes(particles: &Particles) -> Vec<RigidPlane> {
        let [lo, hi] = particles.corner_bounds();
        [(lo.y, 1.0), (hi.y, -1.0)]
            .map(|(y, ny)| RigidPlane {
                origin0: Vector3::new(0.0, y, 0.0),
                normal: Unit::new_normalize(Vector3::new(0.0, ny, 0.0)),
                velocity: Vector3::zeros(),
            })
            .to_vec()
    }

    /// `2/√λ_max` of `K v = λ M v` with the lumped masses and the springs' stiffness matrix
    /// assembled in full (one row of ψ per contact point and direction) and solved densely.
    fn exact_step(
        particles: &Particles,
        grid: &mut Grid,
        planes: &[RigidPlane],
        kappa: f64,
    ) -> f64 {
        let [lo, hi] = particles.corner_bounds();
        grid.fit(lo, hi).expect("inside");
        let n = grid.nodes.len();
        let mut mass: DVector<f64> = DVector::zeros(n);
        let mut stiffness: DMatrix<f64> = DMatrix::zeros(n, n);
        for p in 0..particles.len() {
            let corners = particles.corners(p);
            for a in 0..8 {
                let st = grid.stencil(&corners[a]);
                for k in 0..8 {
                    mass[st.nodes[k]] +=
                        particles.mass[p] * particles.domain[p].weights[a] * st.weights[k];
                }
            }
            for face in &hex::FACES {
                let centre = face.iter().map(|&a| corners[a]).sum::<Vector3<f64>>() * 0.25;
                if planes.iter().all(|plane| plane.gap(&centre, 0.0) > 1e-9) {
                    continue;
                }
                let mut psi: DVector<f64> = DVector::zeros(n);
                for &a in face {
                    let st = grid.stencil(&corners[a]);
                    for k in 0..8 {
                        psi[st.nodes[k]] += 0.25 * st.weights[k];
                    }
                }
                stiffness += &psi * psi.transpose() * kappa;
            }
        }
        // M^{-1/2} K M^{-1/2} on the nodes with mass.
        let inv_sqrt = mass.map(|m: f64| if m > 0.0 { 1.0 / m.sqrt() } else { 0.0 });
        let scaled: DMatrix<f64> =
            DMatrix::from_fn(n, n, |i, j| stiffness[(i, j)] * inv_sqrt[i] * inv_sqrt[j]);
        let lambda = scaled.symmetric_eigenvalues().max();
        2.0 / lambda.sqrt()
    }

    #[test]
    fn running_bound_is_safe_and_close_on_the_springs_in_contact_and_ignores_empty_nodes() {
        let material = NeoHooke::from_young(200e9, 0.3, 7800.0);
        let kappa = 4e7;
        // (spacing, distortion, shift of the points off the cells, tolerance below the exact
        // step, whether the start's bound is fooled): aligned, where the bound is exact; 1.6 ×
        // larger cells; and cells twice the domains, aligned but 1e-12 m below, so that the
        // ends' corners reach the node layer beyond them with a share of 1e-9 and it holds
        // nothing else (the start's bound drops to about the point limit there).
        let cases = [
            (0.5e-3, 0.0, 0.0, 1e-9, false),
            (0.8e-3, 0.1, 0.37 * 0.8e-3, 0.25, false),
            (1.0e-3, 0.0, -1e-12, 0.25, true),
        ];
        for (spacing, distortion, shift, tight, fooled) in cases {
            let mesh = box_mesh([4, 3, 4], [2e-3, 1.5e-3, 2e-3], distortion);
            let mut particles = Particles::from_mesh(&mesh, &material).expect("mesh");
            particles.x.iter_mut().for_each(|x| *x += Vector3::repeat(shift));
            // Both planes 1 nm inside the ends, at rest: every end face holds a spring.
            let mut planes = end_planes(&particles);
            planes.iter_mut().for_each(|p| p.origin0 += p.normal.into_inner() * 1e-9);
            let limits = [Vector3::repeat(-1.0), Vector3::repeat(1.0)];
            let mut grid = Grid::new(Vector3::repeat(spacing), limits);
            let springs = (ContactPoints::Faces, kappa);
            let ends = (2e-9, 2e-3 * 2e-3);
            let start =
                nodal_spring_step(&particles, &mut grid, &planes, springs, ends).expect("faces");
            let exact = exact_step(&particles, &mut grid, &planes, kappa);
            let n = particles.len();
            let law = PenaltyLaw { penalty: kappa, friction: 0.1 };
            let mut solver = Solver::new(particles, grid, Box::new(material), 1e-12);
            assert_eq!(solver.spring_step_now(), None, "before the first step");
            solver.contact = Some(Contact::new(planes, law, ContactPoints::Faces, 1e-3, n));
            solver.step().expect("stable");
            // A step of 1e-12 s moves nothing: the same springs on the same masses.
            let now = solver.spring_step_now().expect("springs in contact");
            eprintln!("spacing {spacing:e}, shift {shift:e}: start {start:e} s, now {now:e} s, exact {exact:e} s");
            assert!(now <= exact * (1.0 + 1e-9), "{now:e} s above exact {exact:e} s");
            assert!(now >= exact * (1.0 - tight), "{now:e} s vs exact {exact:e} s");
            assert!(now >= start * (1.0 - 1e-9), "{now:e} s below the start's {start:e} s");
            // Where the empty layer fools the start's rows, the symmetric rows see through it
            // (measured: 1.043 × the start's bound, 0.79 of the exact step).
            assert_eq!(now > 1.02 * start, fooled, "now {now:e} s, start {start:e} s");
        }
    }

    #[test]
    fn nodal_bound_is_a_safe_and_close_estimate_of_the_exact_spring_step() {
        let material = NeoHooke::from_young(200e9, 0.3, 7800.0);
        let kappa = 4e7;
        // Domains of 0.5 mm: on cells as large (aligned: the bound is exact), and on cells
        // 1.6 × and 2.3 × larger, shifted off the domains (each node carries several points).
        for (spacing, distortion, tight) in
            [(0.5e-3, 0.0, 1e-9), (0.8e-3, 0.1, 0.25), (1.15e-3, 0.1, 0.25)]
        {
            let mesh = box_mesh([4, 3, 4], [2e-3, 1.5e-3, 2e-3], distortion);
            let mut particles = Particles::from_mesh(&mesh, &material).expect("mesh");
            let shift = Vector3::repeat(if spacing > 0.5e-3 { 0.37 * spacing } else { 0.0 });
            particles.x.iter_mut().for_each(|x| *x += shift);
            let planes = end_planes(&particles);
            let mut grid =
                Grid::new(Vector3::repeat(spacing), [Vector3::repeat(-1.0), Vector3::repeat(1.0)]);
            let springs = (ContactPoints::Faces, kappa);
            let ends = (1e-9, 2e-3 * 2e-3);
            let bound =
                nodal_spring_step(&particles, &mut grid, &planes, springs, ends).expect("faces");
            let exact = exact_step(&particles, &mut grid, &planes, kappa);
            // Gershgorin: never above the exact step; and not far below it (measured: equal on
            // the aligned cells, 0.79 and 0.84 of it on the larger ones).
            assert!(bound <= exact * (1.0 + 1e-12), "{spacing}: {bound:e} s > exact {exact:e} s");
            assert!(bound >= exact * (1.0 - tight), "{spacing}: {bound:e} s vs exact {exact:e} s");
            // The lightest contact point on its own spring: 2√(m/2κ), never above the nodal step.
            let m_min = particles.mass.iter().copied().fold(f64::INFINITY, f64::min);
            let point = ContactPoints::Faces.penalty_time_step(m_min, kappa);
            assert!(point <= bound * (1.0 + 1e-12), "{spacing}: point {point:e} s vs {bound:e} s");
            eprintln!(
                "spacing {spacing:e} m: point {point:e} s, nodal {bound:e} s, exact {exact:e} s"
            );
            // Ends not covered by faces in contact (none within the band, or a cross-section
            // larger than the faces'), or contact on the material points: no bound.
            for no_contact in [(-1.0, ends.1), (1e-9, 1.2 * ends.1)] {
                assert_eq!(
                    nodal_spring_step(&particles, &mut grid, &planes, springs, no_contact),
                    None
                );
            }
            let on_points = (ContactPoints::MaterialPoints, kappa);
            assert_eq!(nodal_spring_step(&particles, &mut grid, &planes, on_points, ends), None);
        }
    }
}
