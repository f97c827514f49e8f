//! CPDI1 particle domains: trilinear 8-node bricks (section 2.2, Eq. 7).
//!
//! A domain's shape-function weights `w_a = (1/v) ∫ Q_a dx` and gradient weights
//! `g_a = (1/v) ∫ grad Q_a dx` are integrated once in the reference configuration with 2×2×2
//! Gauss points, which is exact for a trilinear brick. The CPDI1 corner update
//! `x_a = x_p + F (X_a − X_p)` is affine, so afterwards `w_a` stays constant,
//! `g_a = F⁻ᵀ g_a0` and `v = J v0`.

use crate::mesh::hex;
use nalgebra::Vector3;

/// Reference-configuration data of one brick particle domain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CpdiDomain {
    /// Volume centroid `X_p`, m: the material point.
    pub centroid: Vector3<f64>,
    /// Reference volume `v0`, m³.
    pub volume: f64,
    /// Corner offsets `X_a − X_p`, m.
    pub offsets: [Vector3<f64>; 8],
    /// Weights `w_a = (1/v0) ∫ Q_a dX` (they sum to 1).
    pub weights: [f64; 8],
    /// Gradient weights `g_a0 = (1/v0) ∫ grad_X Q_a dX`, 1/m (they sum to 0).
    pub gradients: [Vector3<f64>; 8],
}

/// Why a brick cannot be a particle domain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DomainError {
    /// The brick's Jacobian is not positive at a Gauss point (inverted or degenerate element).
    #[error("brick has a non-positive Jacobian ({det:e}) at a Gauss point")]
    Inverted {
        /// The Jacobian determinant found.
        det: f64,
    },
}

impl CpdiDomain {
    /// Integrate a brick with corners `x` (VTK_HEXAHEDRON order) by 2×2×2 Gauss quadrature.
    pub fn from_brick(x: &[Vector3<f64>; 8]) -> Result<CpdiDomain, DomainError> {
        let mut volume = 0.0;
        let mut first_moment = Vector3::zeros();
        let mut weights = [0.0; 8];
        let mut gradients = [Vector3::zeros(); 8];
        for xi in hex::gauss_points() {
            let (q, dq) = hex::shape_functions(xi);
            let jac = hex::jacobian(x, xi);
            let det = jac.determinant();
            let Some(inv) = jac.try_inverse().filter(|_| det > 0.0) else {
                return Err(DomainError::Inverted { det });
            };
            volume += det;
            for a in 0..8 {
                first_moment += x[a] * (q[a] * det);
                weights[a] += q[a] * det;
                gradients[a] += inv.transpose() * dq[a] * det;
            }
        }
        let centroid = first_moment / volume;
        Ok(CpdiDomain {
            centroid,
            volume,
            offsets: x.map(|xa| xa - centroid),
            weights: weights.map(|w| w / volume),
            gradients: gradients.map(|g| g / volume),
        })
    }
}
