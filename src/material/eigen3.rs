//! Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi rotations: the spectral
//! decomposition of the trial `b_e` in [`super::J2Plasticity`], about twice as fast as the
//! general tridiagonal QR for this size, and accurate to round-off also for (nearly) repeated
//! eigenvalues, where only the isotropic functions of the matrix are well defined.

use nalgebra::{Matrix3, Vector3};

/// Converged when the squared off-diagonal entries sum to this fraction of the squared
/// diagonal: off-diagonal entries at 1e-16 of the eigenvalues, their round-off. An entry `e`
/// left over perturbs the reconstruction `V f(λ) Vᵀ` by about `e f'`, i.e. by round-off.
const OFF_TOLERANCE: f64 = 1e-32;
/// `4 a_pq² < SMALL_ANGLE · d²` (2⁻⁶⁰) puts a rotation far below the round-off of its square
/// roots ([`rotate`]).
const SMALL_ANGLE: f64 = 8.673617379884035e-19;
/// Upper bound on Jacobi sweeps (convergence is quadratic; 3–5 sweeps reach round-off).
const MAX_SWEEPS: usize = 24;

/// Eigenvalues `λ` and orthonormal eigenvectors `V` (columns) of the symmetric matrix `a`
/// (its upper triangle is used), so that `a = V diag(λ) Vᵀ` to round-off. Non-finite input gives
/// non-finite eigenvalues.
pub fn symmetric_eigen3(a: &Matrix3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    symmetric_eigen3_from(a, &Matrix3::identity())
}

/// [`symmetric_eigen3`] starting from the orthonormal frame `v0` (columns), e.g. the
/// eigenvectors of a nearby matrix: the sweeps run on `v0ᵀ a v0`, which is nearly diagonal
/// then, so fewer are needed (the result is as accurate from any frame).
pub fn symmetric_eigen3_from(a: &Matrix3<f64>, v0: &Matrix3<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    if !a.iter().all(|x| x.is_finite()) {
        return (Vector3::repeat(f64::NAN), Matrix3::identity());
    }
    // m = v0ᵀ a v0 from the upper triangle of a: w = a v0, then the upper triangle of v0ᵀ w.
    let at = |i: usize, j: usize| if i <= j { a[(i, j)] } else { a[(j, i)] };
    let mut w = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            w[i][j] = at(i, 0) * v0[(0, j)] + at(i, 1) * v0[(1, j)] + at(i, 2) * v0[(2, j)];
        }
    }
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            m[i][j] = v0[(0, i)] * w[0][j] + v0[(1, i)] * w[1][j] + v0[(2, i)] * w[2][j];
            m[j][i] = m[i][j];
        }
    }
    let mut v = *v0;
    for _ in 0..MAX_SWEEPS {
        let off = m[0][1] * m[0][1] + m[0][2] * m[0][2] + m[1][2] * m[1][2];
        let diag = m[0][0] * m[0][0] + m[1][1] * m[1][1] + m[2][2] * m[2][2];
        // Off-diagonal mass below round-off of the diagonal.
        if off <= OFF_TOLERANCE * diag {
            break;
        }
        // Rotate only where the entry matters: skipping entries already below round-off
        // saves the last sweep's square roots and divisions (quadratic convergence).
        let negligible = OFF_TOLERANCE / 3.0 * diag;
        if m[0][1] * m[0][1] > negligible {
            rotate::<0, 1, 2>(&mut m, &mut v);
        }
        if m[0][2] * m[0][2] > negligible {
            rotate::<0, 2, 1>(&mut m, &mut v);
        }
        if m[1][2] * m[1][2] > negligible {
            rotate::<1, 2, 0>(&mut m, &mut v);
        }
    }
    (Vector3::new(m[0][0], m[1][1], m[2][2]), v)
}

/// The symmetric matrix `V diag(d) Vᵀ` of orthonormal eigenvectors `v` (columns) and
/// eigenvalues `d`: its upper triangle `Σ_k v_ik d_k v_jk`, mirrored (27 products where two
/// general 3×3 products take 54).
pub fn spectral(v: &Matrix3<f64>, d: &[f64; 3]) -> Matrix3<f64> {
    let vd = Matrix3::from_fn(|i, k| v[(i, k)] * d[k]);
    super::symmetric_from_upper(|i, j| {
        vd[(i, 0)] * v[(j, 0)] + vd[(i, 1)] * v[(j, 1)] + vd[(i, 2)] * v[(j, 2)]
    })
}

/// One Jacobi rotation in the (P, Q) plane that zeroes `m[P][Q]` (R is the third index):
/// `m ← Jᵀ m J`, `V ← V J`. The indices are constants, so that the matrices stay in registers.
#[inline]
fn rotate<const P: usize, const Q: usize, const R: usize>(
    m: &mut [[f64; 3]; 3],
    v: &mut Matrix3<f64>,
) {
    let (p, q, r) = (P, Q, R);
    let apq = m[p][q];
    let d = m[q][q] - m[p][p];
    let (t, c) = if 4.0 * apq * apq < SMALL_ANGLE * d * d {
        // d² + 4 apq² rounds to d², so h = |d| and t = 2 apq / (±2|d|) = apq / d, whose square
        // is lost against 1, so c = 1: the numbers of the branch below without its roots (a
        // fifth of the rotations of the SHPB model's stress updates, counted).
        (apq / d, 1.0)
    } else {
        // t = tan of the rotation angle, the smaller root of t² + (d / apq) t − 1 = 0, in the
        // form with one square root and one division (entries are O(1) here, far from
        // overflow).
        let h = (d * d + 4.0 * apq * apq).sqrt();
        let t = 2.0 * apq / if d >= 0.0 { d + h } else { d - h };
        (t, 1.0 / (t * t + 1.0).sqrt())
    };
    let s = t * c;
    m[p][p] -= t * apq;
    m[q][q] += t * apq;
    m[p][q] = 0.0;
    m[q][p] = 0.0;
    let (arp, arq) = (m[r][p], m[r][q]);
    m[r][p] = c * arp - s * arq;
    m[p][r] = m[r][p];
    m[r][q] = s * arp + c * arq;
    m[q][r] = m[r][q];
    for k in 0..3 {
        let (vkp, vkq) = (v[(k, p)], v[(k, q)]);
        v[(k, p)] = c * vkp - s * vkq;
        v[(k, q)] = s * vkp + c * vkq;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    /// `R diag(λ) Rᵀ` for a rotation about `axis` by `angle`.
    fn rotated(lambda: [f64; 3], axis: Vector3<f64>, angle: f64) -> (Matrix3<f64>, Matrix3<f64>) {
        let r = *Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle).matrix();
        (r * Matrix3::from_diagonal(&Vector3::from(lambda)) * r.transpose(), r)
    }

    #[test]
    fn recovers_known_spectra_including_repeated_ones() {
        let cases = [
            [1.3, 0.7, 0.2],
            [1.0, 1.0, 0.5],               // repeated pair (uniaxial compression)
            [1.0 + 1e-9, 1.0, 1.0 - 1e-9], // nearly triple
            [2.0, 2.0, 2.0],
            [1e-3, 1.0, 1e3],
        ];
        for lambda in cases {
            for (axis, angle) in [(Vector3::new(1.0, 2.0, 3.0), 0.7), (Vector3::y(), 1.2)] {
                let (a, r) = rotated(lambda, axis, angle);
                // From the identity, from a frame near the eigenvectors (a warm start) and from
                // an unrelated one: the same answer.
                let (_, near) = rotated([1.0; 3], Vector3::new(-2.0, 1.0, 0.5), 1e-3);
                let (_, far) = rotated([1.0; 3], Vector3::new(0.3, -1.0, 2.0), 2.1);
                for v0 in [Matrix3::identity(), r * near, far] {
                    let (ev, v) = symmetric_eigen3_from(&a, &v0);
                    let scale = a.norm();
                    let back = v * Matrix3::from_diagonal(&ev) * v.transpose();
                    assert!((back - a).norm() < 1e-14 * scale, "reconstruction {lambda:?}");
                    assert!(
                        (v.transpose() * v - Matrix3::identity()).norm() < 1e-14,
                        "orthonormal"
                    );
                    let mut got = [ev[0], ev[1], ev[2]];
                    got.sort_by(f64::total_cmp);
                    let mut want = lambda;
                    want.sort_by(f64::total_cmp);
                    for k in 0..3 {
                        assert!((got[k] - want[k]).abs() < 1e-14 * scale, "eigenvalue {lambda:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn spectral_is_the_symmetric_product_of_the_decomposition() {
        for lambda in [[1.3, 0.7, 0.2], [1.0, 1.0, 0.5], [-2e9, 3e8, 1.5e9]] {
            let (a, r) = rotated(lambda, Vector3::new(1.0, -2.0, 0.4), 0.9);
            let s = spectral(&r, &lambda);
            // Against nalgebra's general products: round-off (the same operations in numpy
            // differ by 9e-17 relative), and exactly symmetric.
            assert!((s - a).norm() <= 1e-15 * a.norm(), "{lambda:?}: {}", (s - a).norm());
            assert_eq!(s, s.transpose());
        }
    }

    #[test]
    fn non_finite_input_gives_non_finite_eigenvalues() {
        let mut a = Matrix3::identity();
        a[(0, 1)] = f64::NAN;
        a[(1, 0)] = f64::NAN;
        let (ev, _) = symmetric_eigen3(&a);
        assert!(!ev.iter().all(|x| x.is_finite()));
    }
}
