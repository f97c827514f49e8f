//! Penalty contact of material points against moving rigid planes with Coulomb friction
//! (section 2.1, after Ding & Schroeder, "Penalty Force for Coupling Materials with Coulomb
//! Friction").
//!
//! [`Contact`] holds the planes, the law ([`law`]) and the attachment of every (point, plane)
//! pair, and applies the forces of one step ([`Contact::apply`]); [`ContactPoints`] says
//! whether the material points, their CPDI corners or their domains' face centres come into
//! contact ([`points`], the one place that shares the penalty among a domain's corners, for
//! the force and for the stable time step alike).
//!
//! A plane either moves as prescribed ([`RigidPlane::origin`]) or, with an [`ImpedanceDrive`]
//! ([`drive`]), as the end of a load path of impedance Z (an elastic bar): its velocity follows
//! from its own contact force, solved together with the penalty forces in every step
//! ([`impedance_step`]).

pub mod drive;
pub mod law;
pub mod points;

pub use drive::{impedance_step, ImpedanceDrive};
pub use law::{PenaltyLaw, RigidPlane};
pub use points::ContactPoints;
pub(crate) use points::{with_surface, Surface};

use super::particles::Particles;
use nalgebra::Vector3;
use rayon::prelude::*;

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
    /// (nc = 1, 8 or 6 contact points per material point, [`ContactPoints::per_domain`]), relative to the plane.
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
    /// Per plane: what the current pass does with its pairs.
    roles: Vec<PlaneRole>,
}

/// What one contact pass does with the pairs of one plane.
#[derive(Clone, Copy, Debug)]
enum PlaneRole {
    /// The second pass, a prescribed plane: nothing (the first pass gave its forces).
    Skip,
    /// The first pass, a driven plane: note the gaps, and release the pairs beyond the reach
    /// (m) of its drive; the forces follow in the second pass.
    NoteGaps(f64),
    /// The first pass, a prescribed plane: the penalty forces.
    Force,
    /// The second pass, a driven plane: the penalty forces of the pairs whose gap was within
    /// the reach (m) of its drive.
    ForceWithin(f64),
}

impl PlaneRole {
    /// The role of a plane with drive reach `reach` (`None`: prescribed) in the first or the
    /// `second` pass.
    fn of(reach: Option<f64>, second: bool) -> PlaneRole {
        match (reach, second) {
            (None, false) => PlaneRole::Force,
            (None, true) => PlaneRole::Skip,
            (Some(band), false) => PlaneRole::NoteGaps(band),
            (Some(band), true) => PlaneRole::ForceWithin(band),
        }
    }
}

/// What one contact pass needs of the contact, shared by its two passes over the points.
struct PassContext<'a> {
    planes: &'a [RigidPlane],
    origins: &'a [Vector3<f64>],
    /// Per plane: `None` if prescribed, else the reach of its drive this step (m).
    reach: &'a [Option<f64>],
    /// Per plane: what this pass does with its pairs.
    roles: &'a [PlaneRole],
    /// The law with the penalty of one contact point.
    law: PenaltyLaw,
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

/// What one pass found of one point's pairs.
struct PointPass {
    /// Deepest penetration of a contact point into a plane whose force this pass gave, m.
    depth: f64,
    /// A contact point is within reach of a driven plane.
    near: bool,
}

impl PassContext<'_> {
    /// True if a point with domain `corners` is clear of every plane: each contact point (the
    /// corners, a mean of them, or the point, all inside the corners' convex hull, so the
    /// nearest of them is no nearer than the nearest corner) at least as far as the plane's
    /// reach (0 for a prescribed plane).
    #[inline(always)]
    fn clear(&self, corners: &[Vector3<f64>; 8]) -> bool {
        for ((plane, origin), reach) in self.planes.iter().zip(self.origins).zip(self.reach) {
            let (n, band) = (plane.normal.into_inner(), reach.unwrap_or(0.0));
            for corner in corners {
                // (A NaN gap is not clear: the point then takes the full pass.)
                let beyond = (corner - origin).dot(&n) >= band;
                if !beyond {
                    return false;
                }
            }
        }
        true
    }

    /// The pairs (slots of [`Surface`]: their `forces`, N, attachments `attach` and `gaps`, m)
    /// of the point with contact points `xc` against every plane, as each plane's role in this
    /// pass says.
    #[inline(always)]
    fn pairs<S: Surface>(
        &self,
        xc: &[Vector3<f64>; 8],
        forces: &mut [Vector3<f64>],
        attach: &mut [Option<Vector3<f64>>],
        gaps: &mut [f64],
    ) -> PointPass {
        let mut found = PointPass { depth: f64::NEG_INFINITY, near: false };
        for (k, (plane, role)) in self.planes.iter().zip(self.roles).enumerate() {
            let (origin, n) = (&self.origins[k], plane.normal.into_inner());
            let base = k * S::PER_DOMAIN;
            let within = match *role {
                PlaneRole::Skip => continue,
                PlaneRole::NoteGaps(band) => {
                    for a in 0..S::PER_DOMAIN {
                        let s = base + a;
                        let gap = (xc[a] - origin).dot(&n);
                        gaps[s] = gap;
                        forces[s] = Vector3::zeros();
                        if gap < band {
                            found.near = true;
                        } else {
                            attach[s] = None;
                        }
                    }
                    continue;
                }
                PlaneRole::Force => None,
                PlaneRole::ForceWithin(band) => Some(band),
            };
            for a in 0..S::PER_DOMAIN {
                let (s, xa) = (base + a, &xc[a]);
                // (A NaN gap is not beyond the reach: it takes the force, which reports it.)
                if within.is_some_and(|band| gaps[s] >= band) {
                    continue;
                }
                forces[s] = self.law.force_at(origin, &n, xa, &mut attach[s]);
                found.depth = found.depth.max(-(xa - origin).dot(&n));
            }
        }
        found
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
            roles: Vec::with_capacity(k),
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
    /// corner, a face of [`crate::mesh::hex::FACES`], or 0 for the material point), once per plane it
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
        self.roles.clear();
        self.roles.extend(self.reach.iter().map(|&reach| PlaneRole::of(reach, second)));
        with_surface!(self.points, S => self.pass_on::<S>(p, corners, g, second))
    }

    /// [`Contact::pass`] with the contact points of `S`.
    fn pass_on<S: Surface>(
        &mut self,
        p: &mut Particles,
        corners: &[[Vector3<f64>; 8]],
        g: Vector3<f64>,
        second: bool,
    ) -> (usize, f64) {
        let per_point = (self.planes.len() * S::PER_DOMAIN).max(1);
        let law = PenaltyLaw { penalty: self.law.penalty * S::PENALTY_SHARE, ..self.law };
        let cx = PassContext {
            planes: &self.planes,
            origins: &self.origins,
            reach: &self.reach,
            roles: &self.roles,
            law,
            g,
        };
        let (x, mass, planes) = (&p.x, &p.mass, self.planes.len());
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
                let xc = S::positions(&x[i], &corners[i]);
                let found = cx.pairs::<S>(&xc, forces, attach, gaps);
                if !second {
                    flags.in_reach = found.near;
                    flags.touching = found.near || attach.iter().any(Option::is_some);
                }
                *f_ext = cx.g * mass[i];
                S::spread(forces, planes, f_ext, f_corner);
                (i, found.depth)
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
