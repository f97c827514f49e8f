//! Penalty contact of material points against moving rigid planes with Coulomb friction
//! (section 2.1, after Ding & Schroeder, "Penalty Force for Coupling Materials with Coulomb
//! Friction").
//!
//! A point that penetrates a plane gets an attachment point `x_A` at its closest point on the
//! plane. The attachment moves with the plane; the penalty force is `f = κ (x_A − x_p)`. When the
//! trial force leaves the Coulomb cone, `|f_t| > μ f_n`, the attachment is relaxed onto the cone:
//! `x_A = x_C + μ |g| t`, with `t` the tangential direction of the trial force, so the force lies
//! exactly on the cone. The pair is released as soon as the point is no longer behind the plane.
//!
//! [`Contact`] holds the planes, the law and the attachment of every (point, plane) pair, and
//! applies the forces of one step ([`Contact::apply`]); [`ContactPoints`] says whether the
//! material points, their CPDI corners or their domains' face centres come into contact, and is
//! the one place that shares
//! the penalty among a domain's corners (for the force and for the stable time step alike).
//!
//! A plane either moves as prescribed ([`RigidPlane::origin`]) or, with an [`ImpedanceDrive`],
//! as the end of a load path of impedance Z (an elastic bar): its velocity follows from its own
//! contact force, solved together with the penalty forces in every step ([`impedance_step`]).

use super::particles::Particles;
use crate::mesh::hex;
use nalgebra::{Unit, Vector3};
use rayon::prelude::*;

/// A rigid plane with prescribed translation `origin(t) = origin0 + velocity · t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidPlane {
    /// A point of the plane at t = 0, m.
    pub origin0: Vector3<f64>,
    /// Unit normal pointing out of the rigid body, into the side where material may be.
    pub normal: Unit<Vector3<f64>>,
    /// Velocity of the plane, m/s.
    pub velocity: Vector3<f64>,
}

impl RigidPlane {
    /// A point of the plane at time `t` (s), m.
    pub fn origin(&self, t: f64) -> Vector3<f64> {
        self.origin0 + self.velocity * t
    }

    /// Signed distance of `x` from the plane at time `t`, m; negative means penetration.
    pub fn gap(&self, x: &Vector3<f64>, t: f64) -> f64 {
        (x - self.origin(t)).dot(&self.normal)
    }
}

/// The contact law's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PenaltyLaw {
    /// Penalty stiffness κ, N/m.
    pub penalty: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
}

impl PenaltyLaw {
    /// The penalty force on a point at `x` (N) against `plane` at time `t`, updating the pair's
    /// attachment (stored relative to the plane's origin, so it moves with the plane).
    /// Returns zero and releases the pair when the point is not behind the plane.
    pub fn force(
        &self,
        plane: &RigidPlane,
        t: f64,
        x: &Vector3<f64>,
        attachment: &mut Option<Vector3<f64>>,
    ) -> Vector3<f64> {
        self.force_at(&plane.origin(t), &plane.normal.into_inner(), x, attachment)
    }

    /// [`PenaltyLaw::force`] against the plane through `origin` (m) with unit normal `n`.
    pub fn force_at(
        &self,
        origin: &Vector3<f64>,
        n: &Vector3<f64>,
        x: &Vector3<f64>,
        attachment: &mut Option<Vector3<f64>>,
    ) -> Vector3<f64> {
        let gap = (x - origin).dot(n);
        if gap >= 0.0 {
            *attachment = None;
            return Vector3::zeros();
        }
        let closest = x - n * gap;
        let x_a = attachment.map_or(closest, |rel| origin + rel);
        let trial = (x_a - x) * self.penalty;
        let f_n = trial.dot(n);
        let f_t = trial - n * f_n;
        let slip = f_t.norm();
        let x_a = if slip > self.friction * f_n {
            // Relax the attachment onto the Coulomb cone.
            let t_dir = if slip > 0.0 { f_t / slip } else { Vector3::zeros() };
            closest + t_dir * (self.friction * -gap)
        } else {
            x_a
        };
        *attachment = Some(x_a - origin);
        (x_a - x) * self.penalty
    }
}

/// Where the rigid planes look for penetration (case key `contact.points`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactPoints {
    /// The material points (domain centroids), as in the seed paper; the penalty force acts on
    /// the point and reaches the grid through its CPDI shape functions.
    MaterialPoints,
    /// The 8 CPDI corners of each domain; each corner's force acts at the corner (through the
    /// grid shape functions there) with a quarter of the point's penalty stiffness, so a domain
    /// face in contact has the point's stiffness. A tilted face presses with its leading
    /// corners only, so the planes resist the rotation of the domains at the rim.
    Corners,
    /// The centres of the 6 faces of each domain (the default): a face in contact has the
    /// point's stiffness at its centre, and its force is shared equally by its 4 corners. The
    /// planes act on the specimen's surface as with corners, but a face may tilt about its
    /// centre without loading one corner, as the surface of the continuum may.
    #[default]
    Faces,
}

impl ContactPoints {
    /// Contact points per material point: 1, 8 or 6.
    pub fn per_domain(self) -> usize {
        match self {
            ContactPoints::MaterialPoints => 1,
            ContactPoints::Corners => 8,
            ContactPoints::Faces => 6,
        }
    }

    /// The share of a material point's penalty stiffness that one contact point carries: 1 for
    /// a point or a face, a quarter per corner (the four corners of a face make the point's
    /// stiffness).
    pub fn penalty_share(self) -> f64 {
        match self {
            ContactPoints::MaterialPoints | ContactPoints::Faces => 1.0,
            ContactPoints::Corners => 0.25,
        }
    }

    /// The share of a material point's mass that moves with one contact point: all of it, an
    /// eighth per corner, or half per face (its 4 corners).
    pub fn mass_share(self) -> f64 {
        match self {
            ContactPoints::MaterialPoints => 1.0,
            ContactPoints::Corners => 0.125,
            ContactPoints::Faces => 0.5,
        }
    }

    /// Stable time step of one contact point of a material point of mass `point_mass` (kg) on
    /// its penalty spring, `2 sqrt(m_c / κ_c)` with the shares above, s (the same for corners
    /// and faces: `2 sqrt(m / 2κ)`).
    pub fn penalty_time_step(self, point_mass: f64, penalty: f64) -> f64 {
        2.0 * (self.mass_share() * point_mass / (self.penalty_share() * penalty)).sqrt()
    }
}

/// A contact point went deeper into a plane than the bound allows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TooDeep {
    /// Index of the material point.
    pub particle: usize,
    /// Penetration depth, m.
    pub depth: f64,
    /// Allowed depth, m.
    pub bound: f64,
}

/// A plane at the end of a load path of impedance Z, e.g. the face of an elastic bar: its
/// motion along its normal follows from its own normal contact force F_c through
/// `F_c = load − Z v`, with v the plane's velocity along its normal (into the material) and
/// `load` the force of the load path at rest (set before each step).
///
/// The relation is solved together with the penalty forces every step ([`impedance_step`]):
/// with the points held where they are, F_c(u) of the plane moved by u = v Δt is a sum of
/// penalty springs, piecewise linear and increasing in u, and the load path's force decreases
/// in u, so there is one root. The explicit alternative, the velocity from the last step's
/// force, is unstable for a stiff contact: a step changes F_c by K v Δt with K the stiffness of
/// all springs in contact, which feeds back as a velocity change K Δt / Z times the force
/// error, and hundreds of penalty springs on a steel bar's face make K Δt / Z ≫ 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpedanceDrive {
    /// Force of the load path on the plane at rest (v = 0), along −normal, N; set before each
    /// step (for a bar with incoming wave ε_I: 2 E A ε_I).
    pub load: f64,
    /// Impedance Z of the load path, N·s/m (ρ c0 A for a bar), > 0.
    pub impedance: f64,
    /// Displacement of the plane along its normal since the start, m.
    pub displacement: f64,
    /// Velocity along the normal in the last step, m/s.
    pub velocity: f64,
    /// Normal contact force of the last step, `load − Z v`, N (compression positive).
    pub force: f64,
}

impl ImpedanceDrive {
    /// A plane at rest, loaded by `load` (N), on a load path of impedance `impedance` (N·s/m).
    pub fn new(load: f64, impedance: f64) -> Self {
        ImpedanceDrive { load, impedance, displacement: 0.0, velocity: 0.0, force: 0.0 }
    }

    /// Largest displacement along the normal in one step of `dt` (s), m: the plane moves
    /// farthest with no contact force, `u = load Δt / Z` (F_c ≥ 0).
    fn reach(&self, dt: f64) -> f64 {
        self.load * dt / self.impedance
    }
}

/// The displacement u (m) of an impedance-driven plane over one step of `dt` (s): the root of
/// `κ Σ_a max(0, u − g_a) = load − Z u / Δt`, with `gaps` g_a the gaps (m) of the contact points
/// within reach at the start of the step, `stiffness` κ each (N/m), `load` (N) and `impedance`
/// Z (N·s/m) of the load path.
///
/// Newton from `guess` (the last step's u): the left side is convex and piecewise linear in u,
/// so after at most one step the iterates approach the root from above, each on a piece with
/// fewer springs, and the root is exact (to round-off) once the piece holds it: at most
/// `gaps.len() + 2` iterations, usually two.
pub fn impedance_step(
    gaps: &[f64],
    stiffness: f64,
    load: f64,
    impedance: f64,
    dt: f64,
    guess: f64,
) -> f64 {
    let damping = impedance / dt;
    let mut u = guess.min(load / damping);
    for _ in 0..gaps.len() + 3 {
        let (count, sum) = gaps
            .iter()
            .filter(|&&g| g < u)
            .fold((0.0, 0.0), |(count, sum), &g| (count + 1.0, sum + g));
        let next = (load + stiffness * sum) / (stiffness * count + damping);
        if next == u {
            break;
        }
        u = next;
    }
    u
}

/// Rigid planes with their contact law and per-pair attachment state.
#[derive(Clone, Debug)]
pub struct Contact {
    /// The planes.
    pub planes: Vec<RigidPlane>,
    /// Penalty stiffness (per material point) and friction.
    pub law: PenaltyLaw,
    /// Which points of a domain come into contact.
    pub points: ContactPoints,
    /// Deepest penetration tolerated before the run is declared unstable, m.
    pub max_penetration: f64,
    /// Per plane: `None` for the prescribed motion of [`RigidPlane::origin`], or its drive.
    drives: Vec<Option<ImpedanceDrive>>,
    /// Attachment of pair (point p, plane k, contact point a) at `(p * planes + k) * nc + a`
    /// (nc = 1 or 8 contact points per material point), relative to the plane.
    attachments: Vec<Option<Vector3<f64>>>,
    /// Force each plane exerts on each contact point this step, same layout, N.
    pair_forces: Vec<Vector3<f64>>,
    /// Gap of each pair with a driven plane at the start of the step, same layout, m.
    pair_gaps: Vec<f64>,
    /// Per material point: what the last pass found of its pairs.
    flags: Vec<PointFlags>,
    /// Per plane: the gaps within reach of its drive this step (scratch of the solve), m.
    reach_gaps: Vec<Vec<f64>>,
    /// Per plane: its origin this step, m.
    origins: Vec<Vector3<f64>>,
    /// Per plane: `None` if prescribed, else the reach of its drive this step, m.
    reach: Vec<Option<f64>>,
}

/// What one contact pass needs of the contact, shared by its two passes over the points.
struct PassContext<'a> {
    planes: &'a [RigidPlane],
    origins: &'a [Vector3<f64>],
    /// Per plane: `None` if prescribed, else the reach of its drive this step (m).
    reach: &'a [Option<f64>],
    law: PenaltyLaw,
    nc: usize,
    points: ContactPoints,
    g: Vector3<f64>,
}

/// What the last contact pass found of one material point.
#[derive(Clone, Copy, Debug, Default)]
struct PointFlags {
    /// A contact point is within reach of a driven plane this step.
    in_reach: bool,
    /// A pair of the point holds an attachment or is within a drive's reach, so the next pass
    /// must visit it (to clear them if it has left).
    touching: bool,
}

impl PassContext<'_> {
    /// True if a point with domain `corners` is clear of every plane: each contact point (the
    /// corners, a mean of them, or the point, all inside the corners' convex hull, so the
    /// nearest of them is no nearer than the nearest corner) at least as far as the plane's
    /// reach (0 for a prescribed plane).
    fn clear(&self, corners: &[Vector3<f64>; 8]) -> bool {
        self.planes.iter().zip(self.origins).zip(self.reach).all(|((plane, origin), reach)| {
            let (n, band) = (plane.normal.into_inner(), reach.unwrap_or(0.0));
            // (A NaN gap is not clear: the point then takes the full pass.)
            corners.iter().all(|corner| (corner - origin).dot(&n) >= band)
        })
    }

    /// The contact points of a point at `x` with domain `corners`: the corners, the 6 face
    /// centres (the means of their corners, slots 0–5), or the point itself (slot 0).
    fn contact_points(&self, x: &Vector3<f64>, corners: &[Vector3<f64>; 8]) -> [Vector3<f64>; 8] {
        match self.points {
            ContactPoints::MaterialPoints => [*x; 8],
            ContactPoints::Corners => *corners,
            ContactPoints::Faces => {
                let mut centres = [*x; 8];
                for (centre, face) in centres.iter_mut().zip(&hex::FACES) {
                    *centre = hex::face_centre(corners, face);
                }
                centres
            }
        }
    }

    /// The point's external force: body force plus its pair forces (on the point, per corner,
    /// or per face shared equally by its 4 corners).
    fn totals(
        &self,
        mass: f64,
        forces: &[Vector3<f64>],
        f_ext: &mut Vector3<f64>,
        f_corner: &mut [Vector3<f64>; 8],
    ) {
        *f_ext = self.g * mass;
        let (nc, planes) = (self.nc, self.planes.len());
        match self.points {
            ContactPoints::MaterialPoints => *f_ext += forces.iter().sum::<Vector3<f64>>(),
            ContactPoints::Corners => {
                *f_corner = std::array::from_fn(|a| (0..planes).map(|k| forces[k * nc + a]).sum());
            }
            ContactPoints::Faces => {
                *f_corner = [Vector3::zeros(); 8];
                for k in 0..planes {
                    for (f, face) in hex::FACES.iter().enumerate() {
                        let share = forces[k * nc + f] * 0.25;
                        face.iter().for_each(|&a| f_corner[a] += share);
                    }
                }
            }
        }
    }
}

impl Contact {
    /// Contact of `n` material points against `planes`, all moving as prescribed.
    pub fn new(
        planes: Vec<RigidPlane>,
        law: PenaltyLaw,
        points: ContactPoints,
        max_penetration: f64,
        n: usize,
    ) -> Self {
        let pairs = n * planes.len() * points.per_domain();
        let k = planes.len();
        Contact {
            drives: vec![None; k],
            reach_gaps: vec![Vec::new(); k],
            origins: planes.iter().map(|p| p.origin0).collect(),
            reach: vec![None; k],
            planes,
            law,
            points,
            max_penetration,
            attachments: vec![None; pairs],
            pair_forces: vec![Vector3::zeros(); pairs],
            pair_gaps: vec![0.0; pairs],
            flags: vec![PointFlags::default(); n],
        }
    }

    /// Let plane `k` move by `drive` from now on instead of as prescribed (its `velocity` is
    /// then ignored; the plane starts from `origin0` displaced by `drive.displacement`).
    pub fn set_drive(&mut self, k: usize, drive: ImpedanceDrive) {
        self.drives[k] = Some(drive);
    }

    /// The drive of plane `k`, if it has one.
    pub fn drive(&self, k: usize) -> Option<&ImpedanceDrive> {
        self.drives[k].as_ref()
    }

    /// The drive of plane `k` to change, e.g. its load before a step.
    pub fn drive_mut(&mut self, k: usize) -> Option<&mut ImpedanceDrive> {
        self.drives[k].as_mut()
    }

    /// A point of plane `k` at time `t` (s), m: as prescribed, or where its drive has moved it.
    pub fn origin(&self, k: usize, t: f64) -> Vector3<f64> {
        let plane = &self.planes[k];
        match &self.drives[k] {
            None => plane.origin(t),
            Some(d) => plane.origin0 + plane.normal.into_inner() * d.displacement,
        }
    }

    /// The contact slots of plane `k` within one material point's slots.
    fn slots(&self, k: usize) -> std::ops::Range<usize> {
        let nc = self.points.per_domain();
        k * nc..(k + 1) * nc
    }

    /// Force on plane `k` this step (minus the sum of the forces it gives the points), N.
    pub fn reaction(&self, k: usize) -> Vector3<f64> {
        let per_point = self.planes.len() * self.points.per_domain();
        let range = self.slots(k);
        -self
            .pair_forces
            .chunks(per_point)
            .map(|c| c[range.clone()].iter().sum::<Vector3<f64>>())
            .sum::<Vector3<f64>>()
    }

    /// Elastic energy in the penalty springs this step, `Σ |f|² / (2 κ_c)` over all pairs, J.
    pub fn penalty_energy(&self) -> f64 {
        let stiffness = self.law.penalty * self.points.penalty_share();
        self.pair_forces.iter().map(|f| f.norm_squared()).sum::<f64>() / (2.0 * stiffness)
    }

    /// Number of contact points (material points or corners) in contact with plane `k`.
    pub fn active_pairs(&self, k: usize) -> usize {
        let per_point = self.planes.len() * self.points.per_domain();
        let range = self.slots(k);
        self.attachments.chunks(per_point).map(|c| c[range.clone()].iter().flatten().count()).sum()
    }

    /// The springs in contact after the last pass (the pairs holding an attachment), as
    /// `(point, slot)`: the material point and its contact point's slot in the domain (a
    /// corner, a face of [`hex::FACES`], or 0 for the material point), once per plane it
    /// touches.
    pub fn springs(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let nc = self.points.per_domain();
        let per_point = self.planes.len() * nc;
        let touching = self.flags.iter().enumerate().filter(|(_, f)| f.touching);
        touching.flat_map(move |(p, _)| {
            let pairs = self.attachments[p * per_point..(p + 1) * per_point].iter().enumerate();
            pairs.filter(|(_, a)| a.is_some()).map(move |(s, _)| (p, s % nc))
        })
    }

    /// Table 3, "if material point is in contact with a body: f_MP ⇐ f_MP + f_pen(x_A)": set
    /// each point's external force to its body force `g m` plus the penalty forces of the
    /// planes at time `t` (on the point, or on its corners), for a step of `dt` (s).
    /// `corners` holds every point's domain corners now ([`Particles::corners`]).
    ///
    /// One parallel pass computes the pair forces of the prescribed planes, the point's total
    /// and its deepest penetration; the deepest point overall comes from an order-independent
    /// max-reduce (ties: lowest index). With driven planes the same pass notes the gaps within
    /// reach of each drive; then each drive's step is solved ([`impedance_step`]), the plane
    /// moved, and a second pass over the points within reach adds their forces.
    pub fn apply(
        &mut self,
        p: &mut Particles,
        corners: &[[Vector3<f64>; 8]],
        g: Vector3<f64>,
        t: f64,
        dt: f64,
    ) -> Result<(), TooDeep> {
        for k in 0..self.planes.len() {
            self.origins[k] = self.origin(k, t);
            self.reach[k] = self.drives[k].map(|d| d.reach(dt));
        }
        let mut deepest = self.pass(p, corners, g, false);
        if self.reach.iter().any(Option::is_some) {
            for k in 0..self.planes.len() {
                self.solve_drive(k, dt);
            }
            deepest = deeper(deepest, self.pass(p, corners, g, true));
        }
        let (particle, depth) = deepest;
        if depth > self.max_penetration {
            return Err(TooDeep { particle, depth, bound: self.max_penetration });
        }
        Ok(())
    }

    /// One parallel pass over the points; returns the deepest (point, penetration). The first
    /// pass (`second` false) handles the prescribed planes and notes the gaps to the driven
    /// ones; the second visits only the points within reach and adds the driven planes' forces.
    fn pass(
        &mut self,
        p: &mut Particles,
        corners: &[[Vector3<f64>; 8]],
        g: Vector3<f64>,
        second: bool,
    ) -> (usize, f64) {
        let nc = self.points.per_domain();
        let per_point = (self.planes.len() * nc).max(1);
        let law =
            PenaltyLaw { penalty: self.law.penalty * self.points.penalty_share(), ..self.law };
        let cx = PassContext {
            planes: &self.planes,
            origins: &self.origins,
            reach: &self.reach,
            law,
            nc,
            points: self.points,
            g,
        };
        let (x, mass) = (&p.x, &p.mass);
        p.external_force
            .par_iter_mut()
            .zip(p.corner_force.par_iter_mut())
            .zip(self.pair_forces.par_chunks_mut(per_point))
            .zip(self.attachments.par_chunks_mut(per_point))
            .zip(self.pair_gaps.par_chunks_mut(per_point))
            .zip(self.flags.par_iter_mut())
            .enumerate()
            .map(|(i, (((((f_ext, f_corner), forces), attach), gaps), flags))| {
                if second && !flags.in_reach {
                    return (usize::MAX, f64::NEG_INFINITY);
                }
                // A point with no pair to clear whose whole domain is clear of every plane
                // (beyond the drives' reach) keeps zero pair forces: only its body force.
                if !second && !flags.touching && cx.clear(&corners[i]) {
                    *f_ext = cx.g * mass[i];
                    flags.in_reach = false;
                    return (usize::MAX, f64::NEG_INFINITY);
                }
                let contact_points = cx.contact_points(&x[i], &corners[i]);
                let mut depth = f64::NEG_INFINITY;
                let mut near = false;
                for (k, plane) in cx.planes.iter().enumerate() {
                    let (origin, n) = (&cx.origins[k], plane.normal.into_inner());
                    for a in 0..nc {
                        let s = k * nc + a;
                        let xa = &contact_points[a];
                        match (cx.reach[k], second) {
                            (None, true) => {}
                            (Some(band), false) => {
                                let gap = (xa - origin).dot(&n);
                                gaps[s] = gap;
                                forces[s] = Vector3::zeros();
                                if gap < band {
                                    near = true;
                                } else {
                                    attach[s] = None;
                                }
                            }
                            (Some(band), true) if gaps[s] >= band => {}
                            _ => {
                                forces[s] = cx.law.force_at(origin, &n, xa, &mut attach[s]);
                                depth = depth.max(-(xa - origin).dot(&n));
                            }
                        }
                    }
                }
                if !second {
                    flags.in_reach = near;
                    flags.touching = near || attach.iter().any(Option::is_some);
                }
                cx.totals(mass[i], forces, f_ext, f_corner);
                (i, depth)
            })
            .reduce(|| (usize::MAX, f64::NEG_INFINITY), deeper)
    }

    /// Solve the step of `dt` (s) of plane `k`'s drive, if it has one, from the gaps the first
    /// pass noted, and move the plane.
    fn solve_drive(&mut self, k: usize, dt: f64) {
        let (Some(drive), Some(band)) = (self.drives[k], self.reach[k]) else { return };
        let nc = self.points.per_domain();
        let per_point = self.planes.len() * nc;
        let gaps = &mut self.reach_gaps[k];
        gaps.clear();
        for (i, _) in self.flags.iter().enumerate().filter(|(_, f)| f.in_reach) {
            let slots = &self.pair_gaps[i * per_point + k * nc..i * per_point + (k + 1) * nc];
            gaps.extend(slots.iter().filter(|&&gap| gap < band));
        }
        let stiffness = self.law.penalty * self.points.penalty_share();
        let guess = drive.velocity * dt;
        let u = impedance_step(gaps, stiffness, drive.load, drive.impedance, dt, guess);
        let velocity = u / dt;
        self.drives[k] = Some(ImpedanceDrive {
            displacement: drive.displacement + u,
            velocity,
            force: drive.load - drive.impedance * velocity,
            ..drive
        });
        self.origins[k] = self.origin(k, 0.0);
    }
}

/// The deeper of two (point, penetration depth) pairs; the lower index on a tie, so the
/// parallel reduction does not depend on how the points were split.
fn deeper(a: (usize, f64), b: (usize, f64)) -> (usize, f64) {
    if b.1 > a.1 || (b.1 == a.1 && b.0 < a.0) {
        b
    } else {
        a
    }
}

/// The penalty contact law against its definition: the Coulomb cone, sticking, release.
#[cfg(test)]
mod tests {
    use super::{impedance_step, PenaltyLaw, RigidPlane};
    use nalgebra::{Unit, Vector3};

    fn floor(velocity: Vector3<f64>) -> RigidPlane {
        RigidPlane {
            origin0: Vector3::zeros(),
            normal: Unit::new_normalize(Vector3::y()),
            velocity,
        }
    }

    const LAW: PenaltyLaw = PenaltyLaw { penalty: 1e8, friction: 0.3 };

    #[test]
    fn sliding_point_gets_exactly_mu_times_its_normal_force() {
        let plane = floor(Vector3::zeros());
        let mut attach = None;
        // First contact: attachment at the closest point, purely normal force.
        let f0 = LAW.force(&plane, 0.0, &Vector3::new(0.0, -1e-6, 0.0), &mut attach);
        assert!((f0 - Vector3::new(0.0, 100.0, 0.0)).norm() < 1e-9, "{f0}");
        // The point slides far along x: the trial force leaves the cone and is put back on it.
        let x = Vector3::new(5e-5, -2e-6, 1e-5);
        let f = LAW.force(&plane, 0.0, &x, &mut attach);
        let f_n = f.y;
        let f_t = Vector3::new(f.x, 0.0, f.z).norm();
        assert!((f_n - 1e8 * 2e-6).abs() < 1e-9 * f_n, "normal force {f_n}");
        assert!((f_t - 0.3 * f_n).abs() < 1e-12 * f_n, "|f_t| = {f_t} vs μ f_n = {}", 0.3 * f_n);
        // Friction opposes the slip (the point moved to +x, +z relative to its attachment).
        assert!(f.x < 0.0 && f.z < 0.0);
    }

    #[test]
    fn sticking_attachment_moves_with_its_plane() {
        let plane = floor(Vector3::new(2.0, 0.0, -1.0)); // a sliding plane, m/s
        let mut attach = None;
        let x0 = Vector3::new(1e-3, -1e-6, 0.0);
        LAW.force(&plane, 0.0, &x0, &mut attach);
        let rel0 = attach.expect("in contact");
        // A small tangential motion inside the cone, later in time: the pair sticks.
        let t = 1e-6;
        let x1 = x0 + plane.velocity * t + Vector3::new(1e-8, 0.0, 0.0);
        let f = LAW.force(&plane, t, &x1, &mut attach);
        let rel1 = attach.expect("still in contact");
        assert!((rel1 - rel0).norm() < 1e-18, "attachment moved relative to the plane");
        // The force pulls the point back towards the attachment, which travelled with the plane.
        let expected = (plane.origin(t) + rel0 - x1) * LAW.penalty;
        assert!((f - expected).norm() < 1e-9);
        assert!(Vector3::new(f.x, 0.0, f.z).norm() < LAW.friction * f.y);
    }

    #[test]
    fn separation_releases_the_pair() {
        let plane = floor(Vector3::zeros());
        let mut attach = None;
        LAW.force(&plane, 0.0, &Vector3::new(0.0, -1e-6, 0.0), &mut attach);
        assert!(attach.is_some());
        let f = LAW.force(&plane, 0.0, &Vector3::new(3e-6, 1e-7, 0.0), &mut attach);
        assert_eq!(f, Vector3::zeros());
        assert!(attach.is_none(), "pair not released");
        // Re-contact starts afresh at the new closest point (no memory of the old attachment).
        let f = LAW.force(&plane, 0.0, &Vector3::new(3e-6, -1e-6, 0.0), &mut attach);
        assert!((f - Vector3::new(0.0, 100.0, 0.0)).norm() < 1e-9);
    }

    /// `κ Σ max(0, u − g) − (load − Z u / Δt)`, the residual of the impedance step.
    fn residual(gaps: &[f64], k: f64, load: f64, z: f64, dt: f64, u: f64) -> f64 {
        k * gaps.iter().map(|g| (u - g).max(0.0)).sum::<f64>() - (load - z * u / dt)
    }

    #[test]
    fn impedance_step_matches_free_flight_equal_springs_and_bisection() {
        let (k, z, dt, load) = (2.5e7, 6.25e3, 1e-8, 1.6e5);
        // Nothing within reach: the plane moves freely, u = load Δt / Z.
        let free = impedance_step(&[1.0, 2.0], k, load, z, dt, 0.0);
        assert!((free - load * dt / z).abs() < 1e-15 * free, "free flight {free}");
        // N equal gaps g0 all in contact: u = (load + κ N g0) / (κ N + Z/Δt).
        let (n, g0) = (300, -1e-9);
        let gaps = vec![g0; n];
        let exact = (load + k * n as f64 * g0) / (k * n as f64 + z / dt);
        let u = impedance_step(&gaps, k, load, z, dt, 0.0);
        assert!((u - exact).abs() < 1e-12 * exact.abs(), "{u} vs {exact}");
        // Scattered gaps, several starting guesses: the root of the residual, which bisection
        // finds independently (the residual increases in u).
        let mut seed = 7u64;
        let gaps: Vec<f64> = (0..500)
            .map(|_| {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.7) * 2e-7
            })
            .collect();
        let (mut lo, mut hi) = (-1e-5, load * dt / z);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if residual(&gaps, k, load, z, dt, mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        for guess in [0.0, -1e-6, 1e-6, hi] {
            let u = impedance_step(&gaps, k, load, z, dt, guess);
            assert!((u - hi).abs() < 1e-12 * hi.abs(), "guess {guess}: {u} vs bisection {hi}");
            let scale = load.abs();
            assert!(residual(&gaps, k, load, z, dt, u).abs() < 1e-9 * scale);
        }
    }
}
