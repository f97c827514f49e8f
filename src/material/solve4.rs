//! The 4×4 linear solve of the return's local Newton (Eq. 13), generic over the scalar `T`.

use num_dual::DualNum;

/// The in-order elimination of [`solve4`] keeps a pivot at least this fraction of every entry
/// of its column below it: a bound on the growth of its multipliers (≤ 4).
const IN_ORDER_PIVOT: f64 = 0.25;

/// Solve the 4×4 system `a·x = b` by Gaussian elimination; `None` if `a` is singular. The
/// return's Jacobian `[[I + Δα N D, m], [m D / 3μ, −Y'/3μ]]` is close to the identity in its
/// strain block for the small increments of an explicit step, and its largest entries sit on
/// the diagonal, so it is eliminated in the natural order (the strains, then the Schur
/// complement of Δα), in straight-line code: the same numbers as partial pivoting whenever that
/// would not swap. Where a pivot falls below [`IN_ORDER_PIVOT`] of an entry under it (large
/// increments), it starts again with partial pivoting (on the real parts).
pub(super) fn solve4<T: DualNum<f64> + Copy>(a: [[T; 4]; 4], b: [T; 4]) -> Option<[T; 4]> {
    eliminate_in_order(a, b).or_else(|| eliminate_pivoting(a, b))
}

/// Gaussian elimination of `a·x = b` in the natural order; `None` where a pivot fails
/// [`IN_ORDER_PIVOT`] (or is zero or NaN).
#[inline]
fn eliminate_in_order<T: DualNum<f64> + Copy>(mut a: [[T; 4]; 4], mut b: [T; 4]) -> Option<[T; 4]> {
    for col in 0..4 {
        let pivot = a[col][col].re().abs();
        // (A NaN pivot or entry fails the comparisons.)
        let dominant =
            pivot > 0.0 && (col + 1..4).all(|r| pivot >= IN_ORDER_PIVOT * a[r][col].re().abs());
        if !dominant {
            return None;
        }
        let inv = a[col][col].recip();
        for row in col + 1..4 {
            let f = a[row][col] * inv;
            for k in col + 1..4 {
                let v = a[col][k];
                a[row][k] -= f * v;
            }
            let v = b[col];
            b[row] -= f * v;
        }
    }
    Some(back_substitute(&a, b))
}

/// Gaussian elimination of `a·x = b` with partial pivoting (on the real parts); `None` if `a`
/// is singular.
fn eliminate_pivoting<T: DualNum<f64> + Copy>(mut a: [[T; 4]; 4], mut b: [T; 4]) -> Option<[T; 4]> {
    for col in 0..4 {
        let pivot =
            (col..4).max_by(|&r, &s| a[r][col].re().abs().total_cmp(&a[s][col].re().abs()))?;
        let size = a[pivot][col].re().abs();
        if size == 0.0 || size.is_nan() {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        let inv = a[col][col].recip();
        let pivot_row = a[col];
        for row in col + 1..4 {
            let f = a[row][col] * inv;
            for (dst, &v) in a[row].iter_mut().zip(&pivot_row).skip(col) {
                *dst -= f * v;
            }
            let v = b[col];
            b[row] -= f * v;
        }
    }
    Some(back_substitute(&a, b))
}

/// `x` of the upper-triangular system that the elimination left in `a` and `b`.
#[inline]
fn back_substitute<T: DualNum<f64> + Copy>(a: &[[T; 4]; 4], b: [T; 4]) -> [T; 4] {
    let mut x = b;
    for row in (0..4).rev() {
        let mut acc = x[row];
        for k in row + 1..4 {
            acc -= a[row][k] * x[k];
        }
        x[row] = acc / a[row][row];
    }
    x
}

/// The solve against known solutions.
#[cfg(test)]
mod tests {
    use super::{eliminate_in_order, solve4};

    fn product(a: &[[f64; 4]; 4], x: &[f64; 4]) -> [f64; 4] {
        a.map(|row| row.iter().zip(x).map(|(r, v)| r * v).sum())
    }

    #[test]
    fn solve4_recovers_known_solutions_with_and_without_pivoting() {
        let x = [0.3, -1.7, 2.2, 5e-3];
        // Like the return's Jacobian: near the identity in the strain block, O(1) border.
        let near_identity = [
            [1.02, -0.01, -0.01, -1.0],
            [-0.01, 1.005, 0.005, 0.5],
            [-0.01, 0.005, 1.005, 0.5],
            [-0.67, 0.33, 0.33, -0.004],
        ];
        // A zero leading pivot and a dominant entry below the diagonal: only pivoting solves it.
        let needs_pivoting = [
            [0.0, 1.0, 2.0, 0.5],
            [3.0, 0.1, -1.0, 0.2],
            [1.0, 4.0, 0.3, -2.0],
            [0.5, -1.0, 2.5, 1.0],
        ];
        for (a, in_order) in [(near_identity, true), (needs_pivoting, false)] {
            let b = product(&a, &x);
            assert_eq!(eliminate_in_order(a, b).is_some(), in_order);
            let got = solve4(a, b).expect("regular");
            for k in 0..4 {
                assert!((got[k] - x[k]).abs() < 1e-13, "{k}: {} vs {}", got[k], x[k]);
            }
        }
        let mut singular = near_identity;
        singular[3] = singular[0];
        assert!(solve4(singular, [1.0; 4]).is_none());
    }
}
