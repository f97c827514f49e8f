//! Parameter uncertainty of a least-squares fit from the Gauss–Newton approximation: with the
//! Jacobian J of the residuals with respect to the parameters at the optimum and
//! σ² = Σr² / (N − n), the covariance is σ² (JᵀJ)⁻¹; the standard errors are the roots of its
//! diagonal and the correlations its entries over the products of the standard errors.
//!
//! A parameter that ends on an end of its range ([`bound_state`]) is not an estimate: the data
//! pushed it there, and its standard error describes the curvature at the bound, not an
//! uncertainty; fits name it "at its lower/upper bound" instead of quoting the error.

use nalgebra::DMatrix;

/// Correlations above this magnitude mark two parameters as not separately identifiable.
pub const IDENTIFIABLE_CORRELATION: f64 = 0.95;

/// Standard errors and correlations of fitted parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Uncertainty {
    /// Standard error of each parameter, in its unit; `None` if JᵀJ is singular.
    pub std_errors: Vec<Option<f64>>,
    /// Correlation matrix (n × n, unit diagonal); `None` if JᵀJ is singular or a standard error
    /// is zero.
    pub correlation: Option<DMatrix<f64>>,
}

impl Uncertainty {
    /// The uncertainty of the parameters whose residuals `residuals` have the Jacobian
    /// `jacobian` (residuals × parameters, in the parameters' units). Needs more residuals
    /// than parameters.
    pub fn gauss_newton(jacobian: &DMatrix<f64>, residuals: &[f64]) -> Self {
        let (points, n) = (residuals.len(), jacobian.ncols());
        let variance =
            residuals.iter().map(|r| r * r).sum::<f64>() / (points.max(n + 1) - n) as f64;
        let covariance = (jacobian.transpose() * jacobian).try_inverse().map(|c| c * variance);
        let std_errors: Vec<Option<f64>> = (0..n)
            .map(|k| covariance.as_ref().map(|c| c[(k, k)].sqrt()).filter(|s| s.is_finite()))
            .collect();
        let correlation = covariance.and_then(|c| {
            let se: Option<Vec<f64>> = std_errors.iter().map(|s| s.filter(|s| *s > 0.0)).collect();
            se.map(|se| DMatrix::from_fn(n, n, |i, j| c[(i, j)] / (se[i] * se[j])))
        });
        Self { std_errors, correlation }
    }

    /// Pairs `(i, j, corr)` with `i < j` whose |correlation| exceeds
    /// `IDENTIFIABLE_CORRELATION`: not separately identifiable from these residuals.
    pub fn unidentifiable_pairs(&self) -> Vec<(usize, usize, f64)> {
        let Some(c) = &self.correlation else { return Vec::new() };
        let n = c.nrows();
        (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .filter(|&(i, j)| c[(i, j)].abs() > IDENTIFIABLE_CORRELATION)
            .map(|(i, j)| (i, j, c[(i, j)]))
            .collect()
    }
}

/// An end of a parameter's range.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    /// The lower end.
    Lower,
    /// The upper end.
    Upper,
}

impl Bound {
    /// `lower` or `upper`.
    pub fn name(self) -> &'static str {
        match self {
            Bound::Lower => "lower",
            Bound::Upper => "upper",
        }
    }
}

/// A fitted value within this fraction of its range (or of its scale, see
/// [`bound_state_scaled`]) of an end is at that end.
pub const BOUND_DISTANCE: f64 = 1e-3;

/// The end of its range `[lower, upper]` a fitted `value` sits at: within `BOUND_DISTANCE` ×
/// (upper − lower) of it, or beyond it; `None` inside (and for a range that is not finite).
pub fn bound_state(value: f64, lower: f64, upper: f64) -> Option<Bound> {
    bound_state_scaled(value, lower, upper, upper - lower)
}

/// [`bound_state`] with the distance judged against `scale` instead of the range's width: for
/// a range far wider than the values that matter (a hardening modulus may go up to 1e12 Pa,
/// but on a curve of 500 MPa one of 100 kPa is nothing). `None` for a `scale` that is not
/// finite and positive.
pub fn bound_state_scaled(value: f64, lower: f64, upper: f64, scale: f64) -> Option<Bound> {
    if !(scale.is_finite() && scale > 0.0 && value.is_finite()) {
        return None;
    }
    let near = BOUND_DISTANCE * scale;
    if value - lower <= near {
        Some(Bound::Lower)
    } else if upper - value <= near {
        Some(Bound::Upper)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_near_or_beyond_an_end_are_at_that_bound() {
        assert_eq!(bound_state(0.0005, 0.0, 1.0), Some(Bound::Lower));
        assert_eq!(bound_state(-0.2, 0.0, 1.0), Some(Bound::Lower));
        assert_eq!(bound_state(0.9995, 0.0, 1.0), Some(Bound::Upper));
        assert_eq!(bound_state(0.002, 0.0, 1.0), None);
        assert_eq!(bound_state(0.5, 0.0, f64::INFINITY), None);
        // A stress parameter judged against the curve's 500 MPa: 0.03 Pa is at 0, 50 MPa not.
        assert_eq!(bound_state_scaled(0.03, 0.0, 1e12, 5e8), Some(Bound::Lower));
        assert_eq!(bound_state_scaled(5e7, 0.0, 1e12, 5e8), None);
        assert_eq!(Bound::Upper.name(), "upper");
    }

    #[test]
    fn straight_line_fit_matches_the_textbook_formulas() {
        // y = a + b x with residuals e: Var(b) = σ² / Sxx, Var(a) = σ² (1/N + x̄²/Sxx),
        // Corr(a, b) = −x̄ / sqrt(Sxx/N + x̄²), σ² = Σe² / (N − 2).
        let x = [0.0, 1.0, 2.0, 3.0, 5.0];
        let e = [0.1, -0.2, 0.05, 0.15, -0.1];
        let jacobian = DMatrix::from_fn(5, 2, |i, k| if k == 0 { 1.0 } else { x[i] });
        let u = Uncertainty::gauss_newton(&jacobian, &e);
        let n = 5.0;
        let mean = x.iter().sum::<f64>() / n;
        let sxx: f64 = x.iter().map(|x| (x - mean).powi(2)).sum();
        let s2 = e.iter().map(|e| e * e).sum::<f64>() / 3.0;
        let se_a = (s2 * (1.0 / n + mean * mean / sxx)).sqrt();
        let se_b = (s2 / sxx).sqrt();
        assert!((u.std_errors[0].unwrap() / se_a - 1.0).abs() < 1e-12);
        assert!((u.std_errors[1].unwrap() / se_b - 1.0).abs() < 1e-12);
        let corr = -mean / (sxx / n + mean * mean).sqrt();
        let c = u.correlation.as_ref().unwrap();
        assert!((c[(0, 1)] - corr).abs() < 1e-12 && (c[(0, 0)] - 1.0).abs() < 1e-12);
        assert!(u.unidentifiable_pairs().is_empty());
    }

    #[test]
    fn proportional_columns_are_flagged_and_a_singular_problem_has_no_errors() {
        let near = DMatrix::from_fn(4, 2, |i, k| {
            (i + 1) as f64 * if k == 0 { 1.0 } else { 2.0 + 1e-3 * i as f64 }
        });
        let u = Uncertainty::gauss_newton(&near, &[0.1, -0.1, 0.2, 0.0]);
        let pairs = u.unidentifiable_pairs();
        assert_eq!(pairs.len(), 1);
        assert!(pairs[0].2.abs() > 0.99, "{pairs:?}");
        let singular = DMatrix::from_fn(4, 2, |i, _| i as f64);
        let u = Uncertainty::gauss_newton(&singular, &[0.1, -0.1, 0.2, 0.0]);
        assert!(u.correlation.is_none());
    }
}
