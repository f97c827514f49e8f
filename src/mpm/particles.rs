//! Material points, stored as a struct of arrays.

use super::cpdi::{CpdiDomain, DomainError};
use crate::material::{Material, PointState};
use crate::mesh::HexMesh;
use nalgebra::{Matrix3, Vector3};

/// All material points: one per CPDI1 brick domain.
#[derive(Clone, Debug, Default)]
pub struct Particles {
    /// Positions `x_p`, m.
    pub x: Vec<Vector3<f64>>,
    /// Velocities `v_p`, m/s.
    pub v: Vec<Vector3<f64>>,
    /// Deformation gradients `F_p`.
    pub def_grad: Vec<Matrix3<f64>>,
    /// Incremental deformation gradients `ΔF_p = I + grad v Δt` of the last step (Eq. 6).
    pub delta_def_grad: Vec<Matrix3<f64>>,
    /// Masses, kg.
    pub mass: Vec<f64>,
    /// Reference domains (volume, corner offsets, quadrature weights).
    pub domain: Vec<CpdiDomain>,
    /// Cauchy stresses `σ_p`, Pa.
    pub stress: Vec<Matrix3<f64>>,
    /// `v0 · P_p = v0 τ F⁻ᵀ` (N·m), so that the internal force of corner a is `−v0 P g_a0`.
    pub stress_v0_piola: Vec<Matrix3<f64>>,
    /// Constitutive history.
    pub state: Vec<PointState>,
    /// External (contact and body) force on each point this step, N.
    pub external_force: Vec<Vector3<f64>>,
    /// External force on each domain corner this step (face or corner contact), N; it acts at the
    /// corner rather than through the point's shape functions.
    pub corner_force: Vec<[Vector3<f64>; 8]>,
}

impl Particles {
    /// One point per brick of `mesh` of `material`: at rest, unstressed, in the material's
    /// initial state, with mass `density · v0`.
    pub fn from_mesh(
        mesh: &HexMesh,
        material: &dyn Material,
    ) -> Result<Particles, (usize, DomainError)> {
        let density = material.density();
        let domain = mesh
            .cells
            .iter()
            .enumerate()
            .map(|(i, c)| CpdiDomain::from_brick(&c.map(|n| mesh.nodes[n])).map_err(|e| (i, e)))
            .collect::<Result<Vec<_>, _>>()?;
        let n = domain.len();
        Ok(Particles {
            x: domain.iter().map(|d| d.centroid).collect(),
            v: vec![Vector3::zeros(); n],
            def_grad: vec![Matrix3::identity(); n],
            delta_def_grad: vec![Matrix3::identity(); n],
            mass: domain.iter().map(|d| density * d.volume).collect(),
            stress: vec![Matrix3::zeros(); n],
            stress_v0_piola: vec![Matrix3::zeros(); n],
            state: vec![material.initial_state(); n],
            external_force: vec![Vector3::zeros(); n],
            corner_force: vec![[Vector3::zeros(); 8]; n],
            domain,
        })
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True if there are no points.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// Current corner positions of point `p`'s domain: `x_a = x_p + F (X_a − X_p)`, m.
    #[inline]
    pub fn corners(&self, p: usize) -> [Vector3<f64>; 8] {
        let (x, def_grad) = (self.x[p], self.def_grad[p]);
        self.domain[p].offsets.map(|d| x + def_grad * d)
    }

    /// Current volume `J v0` of point `p`, m³.
    pub fn volume(&self, p: usize) -> f64 {
        self.def_grad[p].determinant() * self.domain[p].volume
    }

    /// Total linear momentum, kg m/s.
    pub fn momentum(&self) -> Vector3<f64> {
        self.v.iter().zip(&self.mass).map(|(v, m)| v * *m).sum()
    }

    /// Total kinetic energy, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.v.iter().zip(&self.mass).map(|(v, m)| 0.5 * m * v.norm_squared()).sum()
    }

    /// Mass-weighted mean temperature of the points, K (NaN without points).
    pub fn mean_temperature(&self) -> f64 {
        let heat: f64 = self.state.iter().zip(&self.mass).map(|(s, m)| s.temperature * m).sum();
        heat / self.mass.iter().sum::<f64>()
    }

    /// Axis-aligned box around every domain corner, `[min, max]`, m; NaN if a point's position
    /// or deformation is not finite. A parallel min/max reduction: exact, so independent of
    /// the split.
    pub fn corner_bounds(&self) -> [Vector3<f64>; 2] {
        self.corner_bounds_keeping(&mut Vec::new())
    }

    /// [`Particles::corner_bounds`], leaving every point's [`Particles::corners`] in `corners`
    /// (resized to the number of points) for the caller.
    pub fn corner_bounds_keeping(&self, corners: &mut Vec<[Vector3<f64>; 8]>) -> [Vector3<f64>; 2] {
        use rayon::prelude::*;
        // Points per task: a plain loop inside each (written in place, no per-point task).
        const CHUNK: usize = 256;
        corners.resize(self.len(), [Vector3::zeros(); 8]);
        corners
            .par_chunks_mut(CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                let mut bounds = CornerBox::EMPTY;
                for (p, kept) in (c * CHUNK..).zip(chunk.iter_mut()) {
                    bounds.place(kept, &self.x[p], &self.def_grad[p], &self.domain[p].offsets);
                }
                bounds
            })
            .reduce(|| CornerBox::EMPTY, CornerBox::merge)
            .bounds()
    }
}

/// A running axis-aligned box around domain corners and whether every point placed was finite:
/// the order-independent reduction behind [`Particles::corner_bounds`].
#[derive(Clone, Copy, Debug)]
pub struct CornerBox {
    lo: [f64; 3],
    hi: [f64; 3],
    finite: bool,
}

impl CornerBox {
    /// The box around nothing.
    pub const EMPTY: CornerBox =
        CornerBox { lo: [f64::INFINITY; 3], hi: [f64::NEG_INFINITY; 3], finite: true };

    /// Write the corners `x + F (X_a − X_p)` of a point at `x` with deformation `def_grad` and
    /// corner `offsets` into `corners`, and take them into the box.
    #[inline(always)]
    pub fn place(
        &mut self,
        corners: &mut [Vector3<f64>; 8],
        x: &Vector3<f64>,
        def_grad: &Matrix3<f64>,
        offsets: &[Vector3<f64>; 8],
    ) {
        for (corner, offset) in corners.iter_mut().zip(offsets) {
            *corner = x + def_grad * offset;
            for d in 0..3 {
                self.lo[d] = self.lo[d].min(corner[d]);
                self.hi[d] = self.hi[d].max(corner[d]);
            }
        }
        // A non-finite entry makes the sum non-finite (min/max would skip a NaN).
        self.finite &= (x.sum() + def_grad.sum()).is_finite();
    }

    /// The box around both.
    pub fn merge(a: CornerBox, b: CornerBox) -> CornerBox {
        CornerBox {
            lo: [0, 1, 2].map(|d| a.lo[d].min(b.lo[d])),
            hi: [0, 1, 2].map(|d| a.hi[d].max(b.hi[d])),
            finite: a.finite && b.finite,
        }
    }

    /// `[min, max]`, m; NaN if a point placed was not finite.
    pub fn bounds(&self) -> [Vector3<f64>; 2] {
        if !self.finite {
            return [Vector3::repeat(f64::NAN); 2];
        }
        [Vector3::from(self.lo), Vector3::from(self.hi)]
    }
}
