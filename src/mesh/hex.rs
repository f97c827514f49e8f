//! Geometry of one trilinear 8-node brick (VTK_HEXAHEDRON corner order): shape-function
//! derivatives, the Jacobian and its exact 2×2×2 Gauss integration.

use nalgebra::{Matrix3, Vector3};

/// Reference coordinates (ξ, η, ζ) ∈ {−1, 1}³ of the 8 corners in VTK_HEXAHEDRON order.
pub const REFERENCE_CORNERS: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

/// The 6 faces of the brick as the corners on them (ξ = −1, ξ = 1, η = −1, η = 1, ζ = −1,
/// ζ = 1 of [`REFERENCE_CORNERS`]).
pub const FACES: [[usize; 4]; 6] =
    [[0, 3, 4, 7], [1, 2, 5, 6], [0, 1, 4, 5], [2, 3, 6, 7], [0, 1, 2, 3], [4, 5, 6, 7]];

/// The centre of `face` (one of [`FACES`]) of a brick with corners `x`: the mean of its 4
/// corners.
#[inline]
pub fn face_centre(x: &[Vector3<f64>; 8], face: &[usize; 4]) -> Vector3<f64> {
    face.iter().map(|&a| x[a]).sum::<Vector3<f64>>() * 0.25
}

/// The 8 points of the 2×2×2 Gauss–Legendre rule on [−1, 1]³ (all weights 1). It integrates
/// polynomials of degree ≤ 3 per direction exactly, hence the trilinear brick's Jacobian
/// determinant (degree ≤ 2 per direction) and so its volume.
pub fn gauss_points() -> [[f64; 3]; 8] {
    let g = 1.0 / 3.0_f64.sqrt();
    REFERENCE_CORNERS.map(|c| [c[0] * g, c[1] * g, c[2] * g])
}

/// Trilinear shape functions `Q_a(ξ) = ⅛ (1 + ξ ξ_a)(1 + η η_a)(1 + ζ ζ_a)` and their
/// reference derivatives `∂Q_a/∂ξ` at reference point `xi`.
pub fn shape_functions(xi: [f64; 3]) -> ([f64; 8], [Vector3<f64>; 8]) {
    let mut q = [0.0; 8];
    let mut dq = [Vector3::zeros(); 8];
    for (a, c) in REFERENCE_CORNERS.iter().enumerate() {
        let f = [1.0 + xi[0] * c[0], 1.0 + xi[1] * c[1], 1.0 + xi[2] * c[2]];
        q[a] = f[0] * f[1] * f[2] / 8.0;
        dq[a] = Vector3::new(c[0] * f[1] * f[2], f[0] * c[1] * f[2], f[0] * f[1] * c[2]) / 8.0;
    }
    (q, dq)
}

/// The Jacobian ∂x/∂ξ (columns ∂x/∂ξ, ∂x/∂η, ∂x/∂ζ) of the trilinear map at reference point `xi`.
pub fn jacobian(corners: &[Vector3<f64>; 8], xi: [f64; 3]) -> Matrix3<f64> {
    let (_, dq) = shape_functions(xi);
    corners.iter().zip(dq.iter()).map(|(x, d)| x * d.transpose()).sum()
}

/// det J at the 8 Gauss points.
pub fn gauss_jacobian_determinants(corners: &[Vector3<f64>; 8]) -> [f64; 8] {
    gauss_points().map(|g| jacobian(corners, g).determinant())
}

/// Exact volume of the brick: Σ det J over the 2×2×2 Gauss points (weights 1).
pub fn volume(corners: &[Vector3<f64>; 8]) -> f64 {
    gauss_jacobian_determinants(corners).iter().sum()
}
