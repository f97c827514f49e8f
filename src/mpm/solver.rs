//! One explicit time step of Table 3: Update-Stress-Last with leapfrog stepping and lumped mass.

use super::contact::{PenaltyLaw, RigidPlane};
use super::grid::{Grid, Node, OutsideGrid};
use super::particles::Particles;
use crate::material::{Material, MaterialError};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Why a simulation stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Unstable {
    /// A position, velocity or deformation became NaN or infinite.
    #[error("non-finite state (NaN) at material point {particle}, t = {time:e} s")]
    NonFinite {
        /// Index of the point.
        particle: usize,
        /// Simulated time, s.
        time: f64,
    },
    /// A point's volume ratio J = det F fell to zero or below.
    #[error("inverted material point {particle} (J = {j:e} <= 0), t = {time:e} s")]
    Inverted {
        /// Index of the point.
        particle: usize,
        /// The volume ratio.
        j: f64,
        /// Simulated time, s.
        time: f64,
    },
    /// A domain corner left the region the grid may cover.
    #[error("particle outside the grid at t = {time:e} s: {source}")]
    OutsideGrid {
        /// Details.
        source: OutsideGrid,
        /// Simulated time, s.
        time: f64,
    },
    /// A point penetrated a rigid plane deeper than the allowed bound.
    #[error("penetration of {depth:e} m beyond the bound {bound:e} m at point {particle}, t = {time:e} s")]
    Penetration {
        /// Index of the point.
        particle: usize,
        /// Penetration depth, m.
        depth: f64,
        /// Allowed depth, m.
        bound: f64,
        /// Simulated time, s.
        time: f64,
    },
    /// The constitutive update failed.
    #[error("material update failed at point {particle}, t = {time:e} s: {source}")]
    Material {
        /// Index of the point.
        particle: usize,
        /// The material's reason.
        source: MaterialError,
        /// Simulated time, s.
        time: f64,
    },
}

/// Where the rigid planes look for penetration (case key `contact.points`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactPoints {
    /// The material points (domain centroids), as in the seed paper; the penalty force acts on
    /// the point and reaches the grid through its CPDI shape functions.
    #[default]
    MaterialPoints,
    /// The 8 CPDI corners of each domain; each corner's force acts at the corner (through the
    /// grid shape functions there) with a quarter of the point's penalty stiffness, so a
    /// domain face in contact has the point's stiffness.
    Corners,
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
    /// Attachment of pair (point p, plane k, contact point a) at `(p * planes + k) * nc + a`
    /// (nc = 1 or 8 contact points per material point), relative to the plane.
    attachments: Vec<Option<Vector3<f64>>>,
    /// Force each plane exerts on each contact point this step, same layout, N.
    pair_forces: Vec<Vector3<f64>>,
}

impl Contact {
    /// Contact of `n` material points against `planes`.
    pub fn new(
        planes: Vec<RigidPlane>,
        law: PenaltyLaw,
        points: ContactPoints,
        max_penetration: f64,
        n: usize,
    ) -> Self {
        let pairs = n * planes.len() * points.per_domain();
        Contact {
            planes,
            law,
            points,
            max_penetration,
            attachments: vec![None; pairs],
            pair_forces: vec![Vector3::zeros(); pairs],
        }
    }

    /// Contact points of one material point's slots: `(plane k, slot range)`.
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

    /// Number of contact points (material points or corners) in contact with plane `k`.
    pub fn active_pairs(&self, k: usize) -> usize {
        let per_point = self.planes.len() * self.points.per_domain();
        let range = self.slots(k);
        self.attachments.chunks(per_point).map(|c| c[range.clone()].iter().flatten().count()).sum()
    }
}

impl ContactPoints {
    /// Contact points per material point: 1 or 8.
    pub fn per_domain(self) -> usize {
        match self {
            ContactPoints::MaterialPoints => 1,
            ContactPoints::Corners => 8,
        }
    }
}

/// Wall-clock time spent in each phase of the step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Contact forces.
    pub contact: Duration,
    /// Particle-to-grid assembly (including grid fit and reduction).
    pub particle_to_grid: Duration,
    /// Nodal solve.
    pub grid_update: Duration,
    /// Grid-to-particle update of x, v, F.
    pub grid_to_particle: Duration,
    /// Constitutive update.
    pub stress_update: Duration,
}

/// The explicit CPDI1 MPM solver.
pub struct Solver {
    /// The material points.
    pub particles: Particles,
    /// The background grid (holds the last step's nodal velocities and accelerations).
    pub grid: Grid,
    /// The constitutive law of all points.
    pub material: Box<dyn Material>,
    /// Rigid-plane contact, if any.
    pub contact: Option<Contact>,
    /// Body force per unit mass, m/s² (e.g. gravity).
    pub body_force: Vector3<f64>,
    /// Time step, s.
    pub dt: f64,
    /// Simulated time, s.
    pub time: f64,
    /// Steps taken.
    pub steps: usize,
    /// Time spent per phase.
    pub timers: PhaseTimes,
    buffers: Vec<Vec<Node>>,
}

impl Solver {
    /// A solver over `particles` on `grid` with time step `dt` (s).
    pub fn new(particles: Particles, grid: Grid, material: Box<dyn Material>, dt: f64) -> Self {
        let mut solver = Solver {
            particles,
            grid,
            material,
            contact: None,
            body_force: Vector3::zeros(),
            dt,
            time: 0.0,
            steps: 0,
            timers: PhaseTimes::default(),
            buffers: Vec::new(),
        };
        solver.refresh_stress_measures();
        solver
    }

    /// Take one time step (Table 3).
    pub fn step(&mut self) -> Result<(), Unstable> {
        let t0 = Instant::now();
        self.contact_forces()?;
        let t1 = Instant::now();
        self.particle_to_grid()?;
        let t2 = Instant::now();
        self.grid.solve(self.dt);
        let t3 = Instant::now();
        self.grid_to_particle();
        let t4 = Instant::now();
        self.stress_update()?;
        let t5 = Instant::now();
        self.time += self.dt;
        self.steps += 1;
        let tm = &mut self.timers;
        tm.contact += t1 - t0;
        tm.particle_to_grid += t2 - t1;
        tm.grid_update += t3 - t2;
        tm.grid_to_particle += t4 - t3;
        tm.stress_update += t5 - t4;
        Ok(())
    }

    /// External force per point: body force plus penalty contact (section 2.1). One parallel
    /// pass computes the pair forces, the point's total and its deepest penetration; the
    /// deepest point overall comes from an order-independent max-reduce (ties: lowest index).
    fn contact_forces(&mut self) -> Result<(), Unstable> {
        let (p, g, time) = (&mut self.particles, self.body_force, self.time);
        let Some(c) = &mut self.contact else {
            p.external_force.par_iter_mut().zip(&p.mass).for_each(|(f, m)| *f = g * *m);
            return Ok(());
        };
        let nc = c.points.per_domain();
        let per_point = (c.planes.len() * nc).max(1);
        let on_corners = c.points == ContactPoints::Corners;
        // A corner carries a quarter of the point's stiffness: four corners make a face.
        let law =
            PenaltyLaw { penalty: c.law.penalty / if on_corners { 4.0 } else { 1.0 }, ..c.law };
        let planes = &c.planes;
        let (x, f, domain, mass) = (&p.x, &p.f, &p.domain, &p.mass);
        let deepest = p
            .external_force
            .par_iter_mut()
            .zip(p.corner_force.par_iter_mut())
            .zip(c.pair_forces.par_chunks_mut(per_point))
            .zip(c.attachments.par_chunks_mut(per_point))
            .enumerate()
            .map(|(i, (((fext, f_corner), forces), attach))| {
                *fext = g * mass[i];
                let contact_points =
                    if on_corners { domain[i].offsets.map(|d| x[i] + f[i] * d) } else { [x[i]; 8] };
                let mut depth = f64::NEG_INFINITY;
                for (k, plane) in planes.iter().enumerate() {
                    for a in 0..nc {
                        let s = k * nc + a;
                        let xa = &contact_points[a];
                        forces[s] = law.force(plane, time, xa, &mut attach[s]);
                        depth = depth.max(-plane.gap(xa, time));
                    }
                }
                if on_corners {
                    *f_corner = std::array::from_fn(|a| {
                        (0..planes.len()).map(|k| forces[k * nc + a]).sum()
                    });
                } else {
                    *fext += forces.iter().sum::<Vector3<f64>>();
                }
                (i, depth)
            })
            .reduce(|| (usize::MAX, f64::NEG_INFINITY), deeper);
        let (particle, depth) = deepest;
        if depth > c.max_penetration {
            let bound = c.max_penetration;
            return Err(Unstable::Penetration { particle, depth, bound, time });
        }
        Ok(())
    }

    /// Assemble mass, momentum and force on the grid (Eq. 7 shape functions), race-free:
    /// one buffer per thread chunk, reduced in a fixed order.
    fn particle_to_grid(&mut self) -> Result<(), Unstable> {
        let p = &self.particles;
        let [lo, hi] = p.corner_bounds();
        if !(lo.iter().chain(hi.iter()).all(|v| v.is_finite())) {
            let particle = (0..p.len()).find(|&i| !p.x[i].iter().all(|v| v.is_finite()));
            return Err(Unstable::NonFinite { particle: particle.unwrap_or(0), time: self.time });
        }
        let time = self.time;
        self.grid.fit(lo, hi).map_err(|source| Unstable::OutsideGrid { source, time })?;
        let chunks = rayon::current_num_threads().max(1);
        let chunk_len = p.len().div_ceil(chunks).max(1);
        self.buffers.resize_with(p.len().div_ceil(chunk_len), Vec::new);
        let grid = &self.grid;
        self.buffers.par_iter_mut().enumerate().for_each(|(c, buf)| {
            grid.reset_buffer(buf);
            let end = ((c + 1) * chunk_len).min(p.len());
            for i in c * chunk_len..end {
                scatter_point(p, i, grid, buf);
            }
        });
        self.grid.reduce(&self.buffers);
        Ok(())
    }

    /// Interpolate the grid solution back: `x += v^{t+1/2} Δt`, `v += a Δt`,
    /// `F^{t+1} = (I + grad v Δt) F^t` (Eq. 5, 6). Public so that tests can drive it with a
    /// prescribed nodal field; [`Solver::step`] calls it.
    pub fn grid_to_particle(&mut self) {
        let (grid, dt) = (&self.grid, self.dt);
        let p = &mut self.particles;
        p.x.par_iter_mut()
            .zip(p.v.par_iter_mut())
            .zip(p.f.par_iter_mut())
            .zip(p.delta_f.par_iter_mut())
            .zip(p.domain.par_iter())
            .for_each(|((((x, v), f), df), dom)| {
                let mut v_half = Vector3::zeros();
                let mut acc = Vector3::zeros();
                // Material velocity gradient dF/dt = Σ_a v_a ⊗ g_a0.
                let mut f_dot = Matrix3::zeros();
                for a in 0..8 {
                    let st = grid.stencil(&(*x + *f * dom.offsets[a]));
                    let (mut va, mut aa) = (Vector3::zeros(), Vector3::zeros());
                    for n in 0..8 {
                        let node = &grid.nodes[st.nodes[n]];
                        va += node.momentum * st.weights[n];
                        aa += node.force * st.weights[n];
                    }
                    v_half += va * dom.weights[a];
                    acc += aa * dom.weights[a];
                    f_dot += va * dom.gradients[a].transpose();
                }
                *x += v_half * dt;
                *v += acc * dt;
                let f_new = *f + f_dot * dt;
                // ΔF = I + grad v Δt with grad v = Ḟ F⁻¹; fall back to NaN for a singular F,
                // which the stress update reports.
                *df = f_new * f.try_inverse().unwrap_or(Matrix3::from_element(f64::NAN));
                *f = f_new;
            });
    }

    /// σ^{t+1} = σ̂(F^{t+1}) for every point (the last action of the step: USL).
    fn stress_update(&mut self) -> Result<(), Unstable> {
        let (material, time) = (&*self.material, self.time);
        let p = &mut self.particles;
        p.state
            .par_iter_mut()
            .zip(p.delta_f.par_iter())
            .zip(p.f.par_iter())
            .zip(p.stress.par_iter_mut())
            .zip(p.stress_v0_piola.par_iter_mut())
            .zip(p.domain.par_iter())
            .enumerate()
            .try_for_each(|(i, (((((state, df), f), sigma), pk), dom))| {
                let j = f.determinant();
                if !j.is_finite() || !df.iter().all(|v| v.is_finite()) {
                    return Err(Unstable::NonFinite { particle: i, time });
                }
                if j <= 0.0 {
                    return Err(Unstable::Inverted { particle: i, j, time });
                }
                let tau = material.update(df, state).map_err(|source| Unstable::Material {
                    particle: i,
                    source,
                    time,
                })?;
                *sigma = tau / j;
                *pk = kirchhoff_to_v0_piola(&tau, f, dom.volume);
                Ok(())
            })
    }

    /// Recompute `v0 P` from the current Cauchy stress (after setting stresses by hand).
    pub fn refresh_stress_measures(&mut self) {
        let p = &mut self.particles;
        for i in 0..p.len() {
            let tau = p.stress[i] * p.f[i].determinant();
            p.stress_v0_piola[i] = kirchhoff_to_v0_piola(&tau, &p.f[i], p.domain[i].volume);
        }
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

/// `v0 P = v0 τ F⁻ᵀ`; a singular F gives NaN, which the next step reports.
fn kirchhoff_to_v0_piola(tau: &Matrix3<f64>, f: &Matrix3<f64>, v0: f64) -> Matrix3<f64> {
    let f_inv_t = f.try_inverse().map_or(Matrix3::from_element(f64::NAN), |m| m.transpose());
    tau * f_inv_t * v0
}

/// Scatter point `i`'s mass, momentum and force to the nodes of its 8 corners (Eq. 7).
#[inline]
fn scatter_point(p: &Particles, i: usize, grid: &Grid, buf: &mut [Node]) {
    let (m, x, f, dom) = (p.mass[i], p.x[i], p.f[i], &p.domain[i]);
    let (mv, fext, pk) = (p.v[i] * m, p.external_force[i], p.stress_v0_piola[i]);
    let f_corner = &p.corner_force[i];
    for a in 0..8 {
        let st = grid.stencil(&(x + f * dom.offsets[a]));
        let w = dom.weights[a];
        let force = fext * w + f_corner[a] - pk * dom.gradients[a];
        let corner = Node { mass: m * w, momentum: mv * w, force };
        for n in 0..8 {
            let node = &mut buf[st.nodes[n]];
            let s = st.weights[n];
            node.mass += corner.mass * s;
            node.momentum += corner.momentum * s;
            node.force += corner.force * s;
        }
    }
}
