//! The hardening curve `y(α)` as a table of points between which linear interpolation stays
//! within [`TABLE_TOLERANCE`] of the law.

use crate::material::Hardening;

/// The largest relative deviation of the linear interpolation of a table from the law it
/// samples (0.2 %).
pub const TABLE_TOLERANCE: f64 = 0.002;
/// The deviation a segment is sampled to: half the tolerance, so that the law between the
/// checked points stays well inside it.
const TARGET: f64 = 0.5 * TABLE_TOLERANCE;
/// Points checked inside each segment.
const CHECKS: usize = 32;
/// Most points of a table (a power law of exponent 0.1 needs about 300: its slope is
/// infinite at α = 0).
const MAX_POINTS: usize = 10_000;

/// The largest relative deviation of the chord from `y` at the checked points inside
/// `[a, b]`.
fn chord_error(y: &impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (ya, yb) = (y(a), y(b));
    (1..=CHECKS)
        .map(|k| {
            let s = k as f64 / (CHECKS + 1) as f64;
            let exact = y(a + s * (b - a));
            ((ya + s * (yb - ya)) / exact - 1.0).abs()
        })
        .fold(0.0, f64::max)
}

/// Equivalent plastic strains from 0 to `max` (> 0), the segments halved until the chord of
/// each is within half of [`TABLE_TOLERANCE`] of the law at [`CHECKS`] points inside it.
fn strains(y: &impl Fn(f64) -> f64, max: f64) -> Vec<f64> {
    let mut done = vec![0.0];
    let mut open = vec![max];
    while let Some(&b) = open.last() {
        let a = *done.last().unwrap_or(&0.0);
        let mid = 0.5 * (a + b);
        let splits = mid > a && mid < b && done.len() + open.len() < MAX_POINTS;
        if splits && chord_error(y, a, b) > TARGET {
            open.push(mid);
        } else {
            done.push(b);
            open.pop();
        }
    }
    done
}

/// The hardening table `(α, y(α))`, Pa, from α = 0 to `max` (> 0).
pub fn hardening_table(hardening: &Hardening<f64>, max: f64) -> Vec<[f64; 2]> {
    let y = |a: f64| hardening.yield_stress(a);
    strains(&y, max).into_iter().map(|a| [a, y(a)]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The table interpolated linearly at `a`.
    fn interpolate(table: &[[f64; 2]], a: f64) -> f64 {
        let k = table.partition_point(|p| p[0] <= a).clamp(1, table.len() - 1);
        let ([a0, y0], [a1, y1]) = (table[k - 1], table[k]);
        y0 + (y1 - y0) * (a - a0) / (a1 - a0)
    }

    #[test]
    fn interpolated_tables_stay_within_the_tolerance_of_the_law() {
        let laws = [
            Hardening::Eq10 { y0: 625.95e6, y_inf: 1041.398e6, h: 1586.009e6, eta: 150.402 },
            Hardening::JohnsonCook { a: 792e6, b: 510e6, n: 0.26 },
            Hardening::JohnsonCook { a: 50e6, b: 900e6, n: 0.1 },
        ];
        for law in laws {
            let table = hardening_table(&law, 1.5);
            let worst = (0..=200_000)
                .map(|k| 1.5 * (k as f64 / 200_000.0).powi(3))
                .map(|a| (interpolate(&table, a) / law.yield_stress(a) - 1.0).abs())
                .fold(0.0, f64::max);
            // Measured 1.0e-3 or below (half the tolerance, the sampling's target).
            assert!(worst < TABLE_TOLERANCE, "{law:?}: {worst:e} with {} points", table.len());
            assert!(table.len() < 1000, "{law:?}: {} points", table.len());
            assert_eq!(table[0][0], 0.0);
            assert_eq!(table.last().map(|p| p[0]), Some(1.5));
        }
    }
}
