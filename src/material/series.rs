//! Series for the logarithm and exponential near the values the stress update meets (the
//! elastic stretches of the SHPB model lie within 1 ± 0.012), within round-off of `ln` and
//! `exp` and cheaper than them; outside their ranges they call `ln` and `exp`.

use num_dual::DualNum;

/// [`exp_near`] sums the series where `|x|` is at most this (2⁻¹⁰), else calls `exp`.
const NEAR_EXP: f64 = 9.765625e-4;

/// `exp(x)`: for `|x| ≤` [`NEAR_EXP`] its Taylor series through `x⁶` (the remainder below
/// `x⁷/7! < 2e-25`, far under round-off), else `x.exp()`.
#[inline(always)]
pub(super) fn exp_near<T: DualNum<f64> + Copy>(x: T) -> T {
    exp_within::<T, 6>(x, NEAR_EXP)
}

/// [`exp_small`] sums the series where `|x|` is at most this (2⁻⁵), else calls `exp`.
const SMALL_EXP: f64 = 0.03125;

/// `exp(x)`: for `|x| ≤` [`SMALL_EXP`] its Taylor series through `x⁸` (the remainder below
/// `x⁹/9! < 8e-20`, under round-off), else `x.exp()`. The decay `exp(−η Δα)` of Eq. 10 over
/// one explicit step lies there (η = 150, Δα ≤ 2e-4).
#[inline(always)]
pub(super) fn exp_small<T: DualNum<f64> + Copy>(x: T) -> T {
    exp_within::<T, 8>(x, SMALL_EXP)
}

/// `exp(x)` by its Taylor series through `x^N` (Horner's rule) where `|x| ≤ bound`, else
/// `x.exp()`.
#[inline(always)]
fn exp_within<T: DualNum<f64> + Copy, const N: usize>(x: T, bound: f64) -> T {
    if x.re().abs() <= bound {
        let mut sum = T::from(1.0);
        for k in (1..=N).rev() {
            sum = x * sum * (1.0 / k as f64) + 1.0;
        }
        return sum;
    }
    x.exp()
}

/// [`ln_near`] sums the series where `|x − 1|` is at most this (2⁻⁶), else calls `ln`: the
/// principal values of the SHPB model's elastic `b_e` lie within 1 ± 0.012.
const NEAR_LN: f64 = 0.015625;

/// `ln(x)`: for `|x − 1| ≤` [`NEAR_LN`] the series `2 atanh z = 2 (z + z³/3 + … + z⁹/9)` of
/// `z = (x − 1)/(x + 1)` (`|z| < 0.008`, the remainder `2 z¹¹/11 < 1e-23`, far under
/// round-off; `x − 1` is exact there), else `x.ln()`.
#[inline(always)]
pub(crate) fn ln_near(x: f64) -> f64 {
    let u = x - 1.0;
    if u.abs() <= NEAR_LN {
        let z = u / (x + 1.0);
        let z2 = z * z;
        let series = (((z2 * (1.0 / 9.0) + 1.0 / 7.0) * z2 + 1.0 / 5.0) * z2 + 1.0 / 3.0) * z2;
        return 2.0 * z + 2.0 * z * series;
    }
    x.ln()
}

/// The series against `ln` and `exp`.
#[cfg(test)]
mod tests {
    use super::{exp_near, exp_small, ln_near, NEAR_EXP, NEAR_LN, SMALL_EXP};

    #[test]
    fn ln_near_is_ln_to_round_off() {
        // 20001 points across the series' range, its ends included: within round-off of ln,
        // relative to the larger of |ln x| and ε (the same operations against Python's log:
        // at most 1.7 ε).
        let mut worst = 0.0_f64;
        for k in -10000..=10000 {
            let x = 1.0 + NEAR_LN * k as f64 / 10000.0;
            let scale = x.ln().abs().max(f64::EPSILON);
            worst = worst.max((ln_near(x) - x.ln()).abs() / scale);
        }
        assert!(worst <= 4.0 * f64::EPSILON, "{worst:e}");
        // Beyond it, ln itself.
        for x in [0.5, 1.0 - 2.0 * NEAR_LN, 1.0 + 1.5 * NEAR_LN, 3.0, f64::NAN] {
            assert!(ln_near(x).to_bits() == x.ln().to_bits(), "x = {x}");
        }
    }

    #[test]
    fn exp_near_is_exp_to_round_off() {
        // 2001 points across the series' range, its ends included: within 2 ulp of exp.
        for k in -1000..=1000 {
            let x = NEAR_EXP * k as f64 / 1000.0;
            let rel = (exp_near(x) - x.exp()).abs() / x.exp();
            assert!(rel <= 2.0 * f64::EPSILON, "x = {x:e}: {rel:e}");
        }
        // Beyond it, exp itself.
        for x in [-0.5, -2.0 * NEAR_EXP, 1.5 * NEAR_EXP, 3.0, f64::NAN] {
            assert!(exp_near(x).to_bits() == x.exp().to_bits(), "x = {x}");
        }
    }

    #[test]
    fn exp_small_is_exp_to_round_off() {
        // 2001 points across the series' range, its ends included: at most 2.2e-16 (1 ε) from
        // exp measured, so 10 ε.
        let mut worst = 0.0_f64;
        for k in -1000..=1000 {
            let x = SMALL_EXP * k as f64 / 1000.0;
            worst = worst.max((exp_small(x) - x.exp()).abs() / x.exp());
        }
        assert!(worst <= 10.0 * f64::EPSILON, "{worst:e}");
        // Beyond it, exp itself.
        for x in [-0.5, -2.0 * SMALL_EXP, 1.5 * SMALL_EXP, 3.0, f64::NAN] {
            assert!(exp_small(x).to_bits() == x.exp().to_bits(), "x = {x}");
        }
    }
}
