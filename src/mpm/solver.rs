//! One explicit time step of Table 3: Update-Stress-Last with leapfrog stepping and lumped mass.

use super::contact::{Contact, TooDeep};
use super::cpdi::CpdiDomain;
use super::grid::{Cell, Grid, Node, OutsideGrid};
use super::particles::{CornerBox, Particles};
use super::stability;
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

/// Wall-clock time spent in each phase of the step (Table 3).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Contact forces `f_pen` on the points.
    pub contact: Duration,
    /// Assembly of the grid vectors M, p, F (particle to grid, with the grid fit and reduction).
    pub particle_to_grid: Duration,
    /// The grid solution `a = M⁻¹F`, `v^{t+1/2}`.
    pub grid_solution: Duration,
    /// The update of the points' x, v, F from the grid (grid to particle).
    pub grid_to_particle: Duration,
    /// The constitutive update σ = σ̂(F).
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
    /// The cells of every point's 8 corners found by the last particle-to-grid, for the
    /// grid-to-particle of the same step (the corners do not move in between).
    corner_cells: Vec<[Cell; 8]>,
    /// Every point's corner positions `x_a = x_p + F (X_a − X_p)` at the start of the step, m
    /// (the points do not move before the grid-to-particle).
    corners: Vec<[Vector3<f64>; 8]>,
    /// The box around `corners`, `[min, max]`, m (NaN if a point is not finite).
    corner_box: [Vector3<f64>; 2],
    /// True from a particle-to-grid to the next grid-to-particle, while `corner_cells` holds.
    cells_current: bool,
    /// True while `corners` and `corner_box` hold the corners of the points' current `x` and
    /// `F`: from the grid-to-particle, which moves the points and places their corners, on.
    corners_current: bool,
    /// Scratch of [`Solver::spring_step_now`]: the springs' two Gershgorin rows per node.
    node_springs: Vec<[f64; 2]>,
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
            corner_cells: Vec::new(),
            corners: Vec::new(),
            corner_box: [Vector3::zeros(); 2],
            cells_current: false,
            corners_current: false,
            node_springs: Vec::new(),
        };
        solver.refresh_stress_measures();
        solver
    }

    /// Take one time step t → t + Δt (Table 3).
    pub fn step(&mut self) -> Result<(), Unstable> {
        self.timed(|t| &mut t.contact, Self::contact_forces)?; // f_MP += f_pen(x_A)
        self.timed(|t| &mut t.particle_to_grid, Self::particle_to_grid)?; // M, p, F (Eq. 7)
        self.timed(|t| &mut t.grid_solution, |s| s.grid.compute_solution(s.dt)); // a, v^{t+1/2}
        self.timed(|t| &mut t.grid_to_particle, Self::grid_to_particle); // x, v, F (Eq. 5, 6)
        self.timed(|t| &mut t.stress_update, Self::stress_update)?; // σ = σ̂(F): USL
        self.time += self.dt;
        self.steps += 1;
        Ok(())
    }

    /// Run `phase`, adding its wall time to the timer `slot` picks.
    fn timed<R>(
        &mut self,
        slot: fn(&mut PhaseTimes) -> &mut Duration,
        phase: impl FnOnce(&mut Self) -> R,
    ) -> R {
        let start = Instant::now();
        let result = phase(self);
        *slot(&mut self.timers) += start.elapsed();
        result
    }

    /// External force per point: body force plus the penalty contact of section 2.1. Places
    /// every point's corners first (and their box), which the contact and the
    /// particle-to-grid of this step share, unless the last grid-to-particle placed them.
    fn contact_forces(&mut self) -> Result<(), Unstable> {
        if !self.corners_current {
            self.corner_box = self.particles.corner_bounds_keeping(&mut self.corners);
            self.corners_current = true;
        }
        debug_assert!(
            self.particles.is_empty() || self.corners[0] == self.particles.corners(0),
            "points moved by hand between steps without Solver::moved_by_hand"
        );
        let (p, g, time) = (&mut self.particles, self.body_force, self.time);
        let Some(contact) = &mut self.contact else {
            p.external_force.par_iter_mut().zip(&p.mass).for_each(|(f, m)| *f = g * *m);
            return Ok(());
        };
        let corners = &self.corners;
        contact.apply(p, corners, g, time, self.dt).map_err(|TooDeep { particle, depth, bound }| {
            Unstable::Penetration { particle, depth, bound, time }
        })
    }

    /// Assemble mass, momentum and force on the grid (Eq. 7 shape functions), race-free:
    /// one buffer per thread chunk, reduced in a fixed order.
    fn particle_to_grid(&mut self) -> Result<(), Unstable> {
        let p = &self.particles;
        let [lo, hi] = self.corner_box;
        if !(lo.iter().chain(hi.iter()).all(|v| v.is_finite())) {
            let particle = (0..p.len()).find(|&i| !p.x[i].iter().all(|v| v.is_finite()));
            return Err(Unstable::NonFinite { particle: particle.unwrap_or(0), time: self.time });
        }
        let time = self.time;
        self.grid.fit(lo, hi).map_err(|source| Unstable::OutsideGrid { source, time })?;
        let chunks = rayon::current_num_threads().max(1);
        let chunk_len = p.len().div_ceil(chunks).max(1);
        self.buffers.resize_with(p.len().div_ceil(chunk_len), Vec::new);
        self.corner_cells.resize(p.len(), [Cell::default(); 8]);
        let (grid, v3) = (&self.grid, has_x86_64_v3());
        let cells = self.corner_cells.par_chunks_mut(chunk_len);
        let corners = self.corners.par_chunks(chunk_len);
        let chunks = self.buffers.par_iter_mut().zip(cells).zip(corners).enumerate();
        chunks.for_each(|(c, ((buf, cells), corners))| {
            grid.reset_buffer(buf);
            for (k, (cells, corners)) in cells.iter_mut().zip(corners).enumerate() {
                let i = c * chunk_len + k;
                if v3 {
                    // SAFETY: the processor has the features of x86-64-v3 (has_x86_64_v3).
                    unsafe { scatter_point_v3(p, i, grid, corners, cells, buf) };
                    continue;
                }
                scatter_point(p, i, grid, corners, cells, buf);
            }
        });
        self.grid.reduce(&self.buffers);
        self.cells_current = true;
        Ok(())
    }

    /// Update the points from the grid solution: `x += v^{t+1/2} Δt`, `v += a Δt`,
    /// `F^{t+1} = (I + grad v Δt) F^t` (Eq. 5, 6), and place their corners there for the next
    /// step's contact and particle-to-grid. Public so that tests can drive it with a
    /// prescribed nodal field; [`Solver::step`] calls it.
    pub fn grid_to_particle(&mut self) {
        let (grid, dt, v3) = (&self.grid, self.dt, has_x86_64_v3());
        let p = &mut self.particles;
        // The cells the particle-to-grid of this step found (the points have not moved since);
        // without one (a test driving this alone) the cells are found here.
        let cached = std::mem::take(&mut self.cells_current).then_some(&self.corner_cells[..]);
        self.corners.resize(p.len(), [Vector3::zeros(); 8]);
        let bounds = p
            .x
            .par_iter_mut()
            .zip(p.v.par_iter_mut())
            .zip(p.def_grad.par_iter_mut())
            .zip(p.delta_def_grad.par_iter_mut())
            .zip(p.domain.par_iter())
            .zip(self.corners.par_iter_mut())
            .enumerate()
            .fold(
                || CornerBox::EMPTY,
                |mut bounds, (i, (((((x, v), f), df), dom), corners))| {
                    let found;
                    let cells = match cached {
                        Some(cells) => &cells[i],
                        None => {
                            found = dom.offsets.map(|d| grid.cell(&(*x + *f * d)));
                            &found
                        }
                    };
                    let point = (x, v, f, df);
                    if v3 {
                        // SAFETY: the processor has the features of x86-64-v3.
                        unsafe { move_point_v3(grid, dom, cells, dt, point, corners, &mut bounds) };
                        return bounds;
                    }
                    move_point(grid, dom, cells, dt, point, corners, &mut bounds);
                    bounds
                },
            )
            .reduce(|| CornerBox::EMPTY, CornerBox::merge);
        self.corner_box = bounds.bounds();
        self.corners_current = true;
    }

    /// Every point's domain corners `x_a = x_p + F (X_a − X_p)` at its current `x` and `F`, m,
    /// as the last step placed them (`None` before the first step). Changing `x` or `def_grad`
    /// of [`Solver::particles`] by hand between steps leaves them stale: call
    /// [`Solver::moved_by_hand`] then.
    pub fn corners(&self) -> Option<&[[Vector3<f64>; 8]]> {
        self.corners_current.then_some(&self.corners[..])
    }

    /// The stable step of the contact springs in contact now on the nodal masses of the last
    /// step, s (`stability::spring_step_now`); `None` before the first step, without contact,
    /// or with no spring in contact.
    pub fn spring_step_now(&mut self) -> Option<f64> {
        let contact = self.contact.as_ref()?;
        if self.steps == 0 || self.corner_cells.len() != self.particles.len() {
            return None;
        }
        let (grid, cells, p) = (&self.grid, &self.corner_cells, &self.particles);
        stability::spring_step_now(grid, cells, p, contact, &mut self.node_springs)
    }

    /// Say that `x` or `def_grad` of the points were changed outside a step (the corners are
    /// placed again at the next step).
    pub fn moved_by_hand(&mut self) {
        self.corners_current = false;
    }

    /// σ^{t+1} = σ̂(F^{t+1}) for every point (the last action of the step: USL).
    fn stress_update(&mut self) -> Result<(), Unstable> {
        let (material, time, dt) = (&*self.material, self.time, self.dt);
        let p = &mut self.particles;
        p.state
            .par_iter_mut()
            .zip(p.delta_def_grad.par_iter())
            .zip(p.def_grad.par_iter())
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
                let tau = material.update(df, dt, state).map_err(|source| Unstable::Material {
                    particle: i,
                    source,
                    time,
                })?;
                *sigma = tau / j;
                *pk = kirchhoff_to_v0_piola(&tau, f, j, dom.volume);
                Ok(())
            })
    }

    /// Recompute `v0 P` from the current Cauchy stress (after setting stresses by hand).
    pub fn refresh_stress_measures(&mut self) {
        let p = &mut self.particles;
        for i in 0..p.len() {
            let def_grad = &p.def_grad[i];
            let j = def_grad.determinant();
            let tau = p.stress[i] * j;
            p.stress_v0_piola[i] = kirchhoff_to_v0_piola(&tau, def_grad, j, p.domain[i].volume);
        }
    }
}

/// `v0 P = v0 τ F⁻ᵀ = τ cof(F) v0 / J` with `J = det F` known; a singular F gives NaN, which
/// the next step reports.
fn kirchhoff_to_v0_piola(tau: &Matrix3<f64>, f: &Matrix3<f64>, j: f64, v0: f64) -> Matrix3<f64> {
    if j == 0.0 {
        return Matrix3::from_element(f64::NAN);
    }
    tau * cofactor(f) * (v0 / j)
}

/// The cofactor matrix `cof F = det(F) F⁻ᵀ` of a 3×3 matrix (its entry `(i, j)` is the
/// signed minor of `F_ij`; the cyclic indices carry the sign).
#[inline(always)]
fn cofactor(f: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| {
        let (i1, i2, j1, j2) = ((i + 1) % 3, (i + 2) % 3, (j + 1) % 3, (j + 2) % 3);
        f[(i1, j1)] * f[(i2, j2)] - f[(i1, j2)] * f[(i2, j1)]
    })
}

/// `F⁻¹ = cof(F)ᵀ / det F`, or NaN for a singular `F`.
#[inline(always)]
fn inverse(f: &Matrix3<f64>) -> Matrix3<f64> {
    let cof = cofactor(f);
    let det = f[(0, 0)] * cof[(0, 0)] + f[(0, 1)] * cof[(0, 1)] + f[(0, 2)] * cof[(0, 2)];
    if det == 0.0 {
        return Matrix3::from_element(f64::NAN);
    }
    cof.transpose() * det.recip()
}

/// Whether this processor has the instructions of x86-64-v3 (AVX2, FMA, BMI1/2, LZCNT, MOVBE:
/// Intel Haswell of 2013 and AMD Excavator of 2015 on, not Atom-class chips), for which the
/// transfer kernels have a second version (`*_v3`). Rust never contracts `a * b + c` into a fused multiply-add on its own, so both
/// versions give the same bits; the wider registers only do the same operations faster.
fn has_x86_64_v3() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        has!("avx")
            && has!("avx2")
            && has!("fma")
            && has!("popcnt")
            && has!("bmi1")
            && has!("bmi2")
            && has!("lzcnt")
            && has!("movbe")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// `$v3`: the function `$f` compiled for x86-64-v3 ([`has_x86_64_v3`]); unsafe to call on a
/// processor without those instructions.
macro_rules! x86_64_v3 {
    ($v3:ident = $f:ident($($arg:ident: $ty:ty),*)) => {
        // (Elsewhere a plain copy, which has_x86_64_v3 never picks.)
        #[cfg_attr(
            target_arch = "x86_64",
            target_feature(enable = "avx,avx2,fma,bmi1,bmi2,lzcnt,movbe,popcnt")
        )]
        #[doc = concat!("[`", stringify!($f), "`] for x86-64-v3 (see [`has_x86_64_v3`]).")]
        unsafe fn $v3($($arg: $ty),*) {
            $f($($arg),*)
        }
    };
}

x86_64_v3!(scatter_point_v3 = scatter_point(
    p: &Particles,
    i: usize,
    grid: &Grid,
    corners: &[Vector3<f64>; 8],
    cells: &mut [Cell; 8],
    buf: &mut [Node]
));

x86_64_v3!(move_point_v3 = move_point(
    grid: &Grid,
    dom: &CpdiDomain,
    cells: &[Cell; 8],
    dt: f64,
    point: PointMotion<'_>,
    corners: &mut [Vector3<f64>; 8],
    bounds: &mut CornerBox
));

/// A point's position, velocity, deformation gradient and its increment, as the
/// grid-to-particle updates them.
type PointMotion<'a> =
    (&'a mut Vector3<f64>, &'a mut Vector3<f64>, &'a mut Matrix3<f64>, &'a mut Matrix3<f64>);

/// Move one point ([`gather_point`]) and place its corners into `corners` and `bounds`.
#[inline(always)]
fn move_point(
    grid: &Grid,
    dom: &CpdiDomain,
    cells: &[Cell; 8],
    dt: f64,
    point: PointMotion<'_>,
    corners: &mut [Vector3<f64>; 8],
    bounds: &mut CornerBox,
) {
    let (x, v, f, df) = point;
    gather_point(grid, dom, cells, dt, (x, v, f, df));
    bounds.place(corners, x, f, &dom.offsets);
}

/// Move one point with the grid solution at its domain's corners in `cells`: `x += v^{t+1/2}
/// Δt`, `v += a Δt`, `F ← F + Ḟ Δt` with `Ḟ = Σ_a v_a ⊗ g_a0`, and `ΔF = F^{t+1} (F^t)⁻¹`
/// (Eq. 5, 6).
#[inline(always)]
fn gather_point(
    grid: &Grid,
    dom: &CpdiDomain,
    cells: &[Cell; 8],
    dt: f64,
    (x, v, f, df): PointMotion<'_>,
) {
    let (v_half, acc, f_dot) = match merged_gather(grid, dom, cells) {
        Some(sums) => sums,
        None => corner_gather(grid, dom, cells),
    };
    *x += v_half * dt;
    *v += acc * dt;
    let f_new = *f + f_dot * dt;
    // ΔF = I + grad v Δt with grad v = Ḟ F⁻¹; fall back to NaN for a singular F, which the
    // stress update reports.
    *df = f_new * inverse(f);
    *f = f_new;
}

/// The nodal velocity `v_half = Σ_a w_a v(x_a)`, acceleration `acc = Σ_a w_a a(x_a)` and
/// material velocity gradient `Ḟ = Σ_a v(x_a) ⊗ g_a0` at a point's corners in `cells`, read
/// once per node of the corners' merged stencils ([`Grid::merge_corners`]: `v_half = Σ_I W_I
/// v_I`, `Ḟ = Σ_I v_I ⊗ G_I` with `W_I = Σ_a N̄_I(x_a) w_a`, `G_I = Σ_a N̄_I(x_a) g_a0`);
/// `None` where the corners do not merge.
#[inline(always)]
fn merged_gather(
    grid: &Grid,
    dom: &CpdiDomain,
    cells: &[Cell; 8],
) -> Option<(Vector3<f64>, Vector3<f64>, Matrix3<f64>)> {
    let values = std::array::from_fn(|a| {
        let g = &dom.gradients[a];
        [dom.weights[a], g.x, g.y, g.z]
    });
    let mut sums = [[0.0; 4]; 27];
    let block = grid.merge_corners(cells, &values, &mut sums)?;
    let (mut v_half, mut acc, mut f_dot) = (Vector3::zeros(), Vector3::zeros(), Matrix3::zeros());
    grid.for_each_block_node(&block, &sums, |index, &[w, gx, gy, gz]| {
        let node = &grid.motion[index];
        v_half += node.velocity * w;
        acc += node.acceleration * w;
        f_dot += node.velocity * Vector3::new(gx, gy, gz).transpose();
    });
    Some((v_half, acc, f_dot))
}

/// [`merged_gather`] corner by corner, for any placement of the corners.
#[inline(always)]
fn corner_gather(
    grid: &Grid,
    dom: &CpdiDomain,
    cells: &[Cell; 8],
) -> (Vector3<f64>, Vector3<f64>, Matrix3<f64>) {
    let mut v_half = Vector3::zeros();
    let mut acc = Vector3::zeros();
    let mut f_dot = Matrix3::zeros();
    for a in 0..8 {
        let st = grid.cell_stencil(&cells[a]);
        let (mut va, mut aa) = (Vector3::zeros(), Vector3::zeros());
        for n in 0..8 {
            let node = &grid.motion[st.nodes[n]];
            va += node.velocity * st.weights[n];
            aa += node.acceleration * st.weights[n];
        }
        v_half += va * dom.weights[a];
        acc += aa * dom.weights[a];
        f_dot += va * dom.gradients[a].transpose();
    }
    (v_half, acc, f_dot)
}

/// Scatter point `i`'s mass, momentum and force to the nodes of its 8 `corners` (Eq. 7),
/// keeping the corners' `cells` for the grid-to-particle.
#[inline(always)]
fn scatter_point(
    p: &Particles,
    i: usize,
    grid: &Grid,
    corners: &[Vector3<f64>; 8],
    cells: &mut [Cell; 8],
    buf: &mut [Node],
) {
    let (m, dom) = (p.mass[i], &p.domain[i]);
    let (mv, f_ext, pk) = (p.v[i] * m, p.external_force[i], p.stress_v0_piola[i]);
    let f_corner = &p.corner_force[i];
    for a in 0..8 {
        cells[a] = grid.cell(&corners[a]);
    }
    // The corners' values: the weight w_a and the force on the corner.
    let values = std::array::from_fn(|a| {
        let w = dom.weights[a];
        let force = f_ext * w + f_corner[a] - pk * dom.gradients[a];
        [w, force.x, force.y, force.z]
    });
    let mut sums = [[0.0; 4]; 27];
    let Some(block) = grid.merge_corners(cells, &values, &mut sums) else {
        return scatter_corners(grid, cells, &values, (m, mv), buf);
    };
    grid.for_each_block_node(&block, &sums, |index, &[w, fx, fy, fz]| {
        let node = &mut buf[index];
        node.mass += m * w;
        node.momentum += mv * w;
        node.force += Vector3::new(fx, fy, fz);
    });
}

/// The scatter of [`scatter_point`] corner by corner, for any placement of the corners:
/// `values` the corners' weights and forces, `(m, mv)` the point's mass and momentum.
#[inline(always)]
fn scatter_corners(
    grid: &Grid,
    cells: &[Cell; 8],
    values: &[[f64; 4]; 8],
    (m, mv): (f64, Vector3<f64>),
    buf: &mut [Node],
) {
    for (cell, &[w, fx, fy, fz]) in cells.iter().zip(values) {
        let st = grid.cell_stencil(cell);
        let corner = Node { mass: m * w, momentum: mv * w, force: Vector3::new(fx, fy, fz) };
        for n in 0..8 {
            let node = &mut buf[st.nodes[n]];
            let s = st.weights[n];
            node.mass += corner.mass * s;
            node.momentum += corner.momentum * s;
            node.force += corner.force * s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mpm::grid::NodeMotion;

    #[test]
    fn both_gathers_reproduce_a_linear_velocity_field() {
        // v(x) = v0 + A x on every node: the trilinear shape functions reproduce it exactly, so
        // Ḟ = A F, v_half = v(x_p) and acc = a0 whatever the corners' placement.
        let (v0, a0) = (Vector3::new(1.0, -2.0, 0.5), Vector3::new(3e3, 1e3, -2e3));
        let grad = Matrix3::new(0.3, -0.1, 0.2, 0.05, -0.4, 0.1, -0.2, 0.15, 0.25) * 1e3;
        let f = Matrix3::new(1.01, 0.02, 0.0, -0.01, 0.99, 0.03, 0.0, 0.01, 1.0);
        for (size, merges) in [(1.5e-4, true), (9e-4, false)] {
            let brick: [Vector3<f64>; 8] = std::array::from_fn(|a| {
                let s = [(a & 1) ^ ((a >> 1) & 1), (a >> 1) & 1, (a >> 2) & 1];
                Vector3::new(1.13e-3, 0.37e-3, -0.21e-3) + Vector3::from(s.map(|v| v as f64)) * size
            });
            let dom = CpdiDomain::from_brick(&brick).expect("brick");
            let x = dom.centroid;
            let corners = dom.offsets.map(|d| x + f * d);
            let mut grid =
                Grid::new(Vector3::repeat(4e-4), [Vector3::repeat(-1e-2), Vector3::repeat(1e-2)]);
            grid.fit(x - Vector3::repeat(2e-3), x + Vector3::repeat(2e-3)).expect("inside");
            grid.motion = (0..grid.nodes.len())
                .map(|i| NodeMotion {
                    velocity: v0 + grad * grid.node_position(i),
                    acceleration: a0,
                })
                .collect();
            let cells = corners.map(|c| grid.cell(&c));
            assert_eq!(merged_gather(&grid, &dom, &cells).is_some(), merges, "{size}");
            let (v_half, acc, f_dot) = merged_gather(&grid, &dom, &cells)
                .unwrap_or_else(|| corner_gather(&grid, &dom, &cells));
            // Round-off: measured at most 9.4e-16 m/s for v_half, 1.4e-16 relative for acc and
            // 5.3e-15 relative for Ḟ (sums of the large gradient weights of a small domain).
            assert!((v_half - (v0 + grad * x)).norm() <= 1e-14, "{size}: {v_half}");
            assert!((acc - a0).norm() <= 2e-15 * a0.norm(), "{size}: {acc}");
            assert!((f_dot - grad * f).norm() <= 5e-14 * grad.norm(), "{size}: {f_dot}");
        }
    }

    #[test]
    fn cofactor_and_inverse_match_the_general_inverse() {
        let f = Matrix3::new(1.1, 0.2, -0.05, -0.1, 0.9, 0.3, 0.02, -0.15, 1.2);
        let general = f.try_inverse().expect("regular");
        // Round-off against nalgebra's inverse (the same operations in numpy differ from
        // numpy's inverse by 2e-16 relative).
        assert!((inverse(&f) - general).norm() <= 2e-15 * general.norm());
        let cof = cofactor(&f) / f.determinant();
        assert!((cof - general.transpose()).norm() <= 2e-15 * general.norm());
        let tau = Matrix3::new(3.0, 1.0, 0.5, 1.0, -2.0, 0.25, 0.5, 0.25, 1.0) * 1e8;
        let pk = kirchhoff_to_v0_piola(&tau, &f, f.determinant(), 2e-9);
        let want = tau * general.transpose() * 2e-9;
        assert!((pk - want).norm() <= 2e-15 * want.norm());
        // A singular F gives NaN (the next step reports it).
        let singular = Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0);
        assert!(inverse(&singular).iter().all(|v| v.is_nan()));
        assert!(kirchhoff_to_v0_piola(&tau, &singular, 0.0, 1.0).iter().all(|v| v.is_nan()));
    }
}
