//! The flow stress `Y = y(α) · R(α̇) · Θ(T)`: isotropic hardening with the plastic arc length
//! (Eq. 10 of the paper, or the Johnson–Cook power law), times an optional strain-rate factor
//! (Johnson–Cook or Cowper–Symonds) and an optional thermal-softening factor (Johnson–Cook).
//!
//! Everything is generic over the scalar `T` so that the same law runs with `f64` in the solver
//! and with dual numbers (exact parameter gradients) in the calibration. Each factor returns its
//! value and its derivative, for the local Newton of the return map (Eq. 13).

use super::series::exp_small;
use num_dual::DualNum;

/// Isotropic hardening `y(α)` of the yield stress with the plastic arc length `α`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Hardening<T> {
    /// Eq. 10: `y(α) = y_inf + (y0 − y_inf)·exp(−eta·α) + h·α`.
    Eq10 {
        /// Initial yield stress y0, Pa.
        y0: T,
        /// Saturation stress of the exponential term y_inf, Pa.
        y_inf: T,
        /// Linear hardening modulus h, Pa.
        h: T,
        /// Exponential hardening exponent eta, dimensionless.
        eta: T,
    },
    /// Johnson–Cook power law `y(α) = A + B·αⁿ`.
    JohnsonCook {
        /// Initial yield stress A, Pa.
        a: T,
        /// Hardening modulus B, Pa.
        b: T,
        /// Hardening exponent n, dimensionless (> 0; for n < 1 the slope is infinite at α = 0).
        n: T,
    },
}

impl<T: DualNum<f64> + Copy> Hardening<T> {
    /// `(y(a), dy/da)` in Pa (see [`Hardening::yield_stress`], [`Hardening::slope`]; the same
    /// values, with one exponential for Eq. 10).
    pub fn value_and_slope(&self, a: T) -> (T, T) {
        self.value_and_slope_with(a, self.decay(a))
    }

    /// `(y(a), dy/da)` in Pa with `decay` = [`Hardening::decay`] at `a` known.
    pub fn value_and_slope_with(&self, a: T, decay: T) -> (T, T) {
        match *self {
            Self::Eq10 { y0, y_inf, h, eta } => {
                (y_inf + (y0 - y_inf) * decay + h * a, -eta * (y0 - y_inf) * decay + h)
            }
            Self::JohnsonCook { .. } => (self.yield_stress(a), self.slope(a)),
        }
    }

    /// `exp(−eta·a)` of Eq. 10 (1 for the power law): what [`Hardening::value_and_slope_after`]
    /// starts from.
    pub fn decay(&self, a: T) -> T {
        match *self {
            Self::Eq10 { eta, .. } => (-eta * a).exp(),
            Self::JohnsonCook { .. } => T::from(1.0),
        }
    }

    /// `(y(a + da), dy/da(a + da))` in Pa with `decay` = [`Hardening::decay`] at `a` known: for
    /// Eq. 10 `exp(−eta·(a + da)) = decay·exp(−eta·da)`, the second factor by its series for the
    /// increment of a step (no exponential call).
    pub fn value_and_slope_after(&self, a: T, decay: T, da: T) -> (T, T) {
        match *self {
            Self::Eq10 { eta, .. } => {
                self.value_and_slope_with(a + da, decay * exp_small(-eta * da))
            }
            Self::JohnsonCook { .. } => self.value_and_slope(a + da),
        }
    }

    /// Yield stress `y(a)` in Pa at the accumulated plastic arc length `a ≥ 0`.
    pub fn yield_stress(&self, a: T) -> T {
        match *self {
            Self::Eq10 { y0, y_inf, h, eta } => y_inf + (y0 - y_inf) * (-eta * a).exp() + h * a,
            Self::JohnsonCook { a: a0, b, n } => {
                if a.re() <= 0.0 {
                    a0
                } else {
                    a0 + b * a.powd(n)
                }
            }
        }
    }

    /// The real parts of the parameters.
    pub fn re(&self) -> Hardening<f64> {
        match *self {
            Self::Eq10 { y0, y_inf, h, eta } => {
                Hardening::Eq10 { y0: y0.re(), y_inf: y_inf.re(), h: h.re(), eta: eta.re() }
            }
            Self::JohnsonCook { a, b, n } => {
                Hardening::JohnsonCook { a: a.re(), b: b.re(), n: n.re() }
            }
        }
    }

    /// Hardening modulus `dy/da` in Pa (for Eq. 10 `−eta·(y0 − y_inf)·exp(−eta·a) + h`). The
    /// power law's slope `B n a^(n−1)` is taken as 0 at `a = 0` (its one-sided limit is
    /// infinite for n < 1; the return never evaluates it there, its Δα > 0).
    pub fn slope(&self, a: T) -> T {
        match *self {
            Self::Eq10 { y0, y_inf, h, eta } => -eta * (y0 - y_inf) * (-eta * a).exp() + h,
            Self::JohnsonCook { b, n, .. } => {
                if a.re() <= 0.0 {
                    T::from(0.0)
                } else {
                    b * n * a.powd(n - 1.0)
                }
            }
        }
    }

    /// Plastic work per unit volume `∫ y(a) da` from `a0` to `a1` (0 ≤ a0 ≤ a1), Pa: the heat
    /// source along a path that stays on the yield surface of the rate-independent law.
    pub fn work(&self, a0: T, a1: T) -> T {
        match *self {
            Self::Eq10 { y0, y_inf, h, eta } => {
                let da = a1 - a0;
                // ∫ exp(−eta a) da = exp(−eta a0)·(1 − exp(−eta da))/eta, → da for eta → 0.
                let decay = if (eta * da).re() < 1e-8 {
                    da * (-eta * da * 0.5 + 1.0)
                } else {
                    (-(-eta * da).exp() + 1.0) / eta
                };
                y_inf * da
                    + (y0 - y_inf) * (-eta * a0).exp() * decay
                    + h * (a1 * a1 - a0 * a0) * 0.5
            }
            Self::JohnsonCook { a, b, n } => {
                let power = |x: T| if x.re() <= 0.0 { T::from(0.0) } else { x.powd(n + 1.0) };
                a * (a1 - a0) + b * (power(a1) - power(a0)) / (n + 1.0)
            }
        }
    }
}

impl Hardening<f64> {
    /// The same law with every parameter lifted to the scalar type `T` (as constants).
    pub fn lift<T: DualNum<f64> + Copy>(&self) -> Hardening<T> {
        match *self {
            Self::Eq10 { y0, y_inf, h, eta } => Hardening::Eq10 {
                y0: T::from(y0),
                y_inf: T::from(y_inf),
                h: T::from(h),
                eta: T::from(eta),
            },
            Self::JohnsonCook { a, b, n } => {
                Hardening::JohnsonCook { a: T::from(a), b: T::from(b), n: T::from(n) }
            }
        }
    }
}

/// Strain-rate factor `R(α̇) ≥ 1` on the flow stress, with `α̇` the equivalent plastic strain
/// rate (the rate of the arc length α), 1/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RateFactor<T> {
    /// Johnson–Cook: `R = 1 + C ln(α̇/α̇0)` for `α̇ > α̇0`, else 1.
    JohnsonCook {
        /// Rate sensitivity C, dimensionless.
        c: T,
        /// Reference strain rate α̇0, 1/s.
        reference_rate: f64,
    },
    /// Cowper–Symonds: `R = 1 + (α̇/D)^(1/p)`.
    CowperSymonds {
        /// Rate constant D, 1/s.
        d: T,
        /// Exponent p, dimensionless.
        p: T,
    },
}

impl<T: DualNum<f64> + Copy> RateFactor<T> {
    /// `(R, dR/dα̇)` at the plastic strain rate `rate ≥ 0` (1/s); the slope is in s. At
    /// `rate = 0` Cowper–Symonds' slope (infinite for p > 1) is taken as 0, and Johnson–Cook's
    /// slope is its right-hand value above α̇0 only (the law has a kink there).
    pub fn value_and_slope(&self, rate: T) -> (T, T) {
        let one = T::from(1.0);
        match *self {
            Self::JohnsonCook { c, reference_rate } => {
                if rate.re() <= reference_rate {
                    (one, T::from(0.0))
                } else {
                    (one + c * (rate * reference_rate.recip()).ln(), c / rate)
                }
            }
            Self::CowperSymonds { d, p } => {
                if rate.re() <= 0.0 {
                    return (one, T::from(0.0));
                }
                let power = (rate / d).powd(p.recip());
                (one + power, power / (p * rate))
            }
        }
    }
}

impl<T: DualNum<f64> + Copy> RateFactor<T> {
    /// The constant of [`RateFactor::value_and_log_slope`] for steps of `1/inv_dt` seconds:
    /// `ln(1/(Δt α̇0))` (Johnson–Cook) or `ln(1/(Δt D))` (Cowper–Symonds), so that the log of
    /// the rate over the reference is `ln Δα` plus it.
    pub fn log_offset(&self, inv_dt: f64) -> T {
        match *self {
            Self::JohnsonCook { reference_rate, .. } => T::from((inv_dt / reference_rate).ln()),
            Self::CowperSymonds { d, .. } => (d.recip() * inv_dt).ln(),
        }
    }

    /// `(R, dR/d ln α̇)` at the plastic increment `Δα = exp(ln_increment)` of a step with
    /// `offset` = [`RateFactor::log_offset`]: the values of [`RateFactor::value_and_slope`]
    /// at `α̇ = Δα/Δt` (its slope times α̇), without a logarithm (Johnson–Cook) or a power
    /// (Cowper–Symonds: one exponential), for the local Newton in `ln Δα`.
    pub fn value_and_log_slope(&self, ln_increment: T, offset: T) -> (T, T) {
        let ln_ratio = ln_increment + offset;
        match *self {
            Self::JohnsonCook { c, .. } => {
                if ln_ratio.re() <= 0.0 {
                    (T::from(1.0), T::from(0.0))
                } else {
                    (c * ln_ratio + 1.0, c)
                }
            }
            Self::CowperSymonds { p, .. } => {
                let power = (ln_ratio / p).exp();
                (power + 1.0, power / p)
            }
        }
    }
}

impl RateFactor<f64> {
    /// The rate at which the factor is `r > 1`, 1/s (its inverse; for Johnson–Cook the rate
    /// above α̇0; infinite for C = 0).
    pub fn inverse(&self, r: f64) -> f64 {
        match *self {
            Self::JohnsonCook { c, reference_rate } => reference_rate * ((r - 1.0) / c).exp(),
            Self::CowperSymonds { d, p } => d * (r - 1.0).powf(p),
        }
    }
}

impl<T: DualNum<f64> + Copy> RateFactor<T> {
    /// The real parts of the parameters.
    pub fn re(&self) -> RateFactor<f64> {
        match *self {
            Self::JohnsonCook { c, reference_rate } => {
                RateFactor::JohnsonCook { c: c.re(), reference_rate }
            }
            Self::CowperSymonds { d, p } => RateFactor::CowperSymonds { d: d.re(), p: p.re() },
        }
    }
}

impl RateFactor<f64> {
    /// The same factor with its parameters lifted to the scalar type `T` (as constants).
    pub fn lift<T: DualNum<f64> + Copy>(&self) -> RateFactor<T> {
        match *self {
            Self::JohnsonCook { c, reference_rate } => {
                RateFactor::JohnsonCook { c: T::from(c), reference_rate }
            }
            Self::CowperSymonds { d, p } => {
                RateFactor::CowperSymonds { d: T::from(d), p: T::from(p) }
            }
        }
    }
}

/// Johnson–Cook thermal softening `Θ(T) = 1 − T*^m`, `T* = (T − T_ref)/(T_melt − T_ref)`,
/// with `Θ = 1` at and below `T_ref` and `Θ = 0` at and above `T_melt`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThermalSoftening<T> {
    /// Softening exponent m, dimensionless.
    pub m: T,
    /// Reference temperature T_ref, K (no softening at or below it).
    pub reference_temperature: f64,
    /// Melting temperature T_melt, K (> T_ref).
    pub melting_temperature: f64,
}

impl<T: DualNum<f64> + Copy> ThermalSoftening<T> {
    /// `(Θ, dΘ/dT)` at the temperature `temperature` (K); the slope is in 1/K.
    pub fn value_and_slope(&self, temperature: T) -> (T, T) {
        let span = self.melting_temperature - self.reference_temperature;
        let homologous = (temperature - self.reference_temperature) * span.recip();
        let zero = T::from(0.0);
        if homologous.re() <= 0.0 {
            return (T::from(1.0), zero);
        }
        if homologous.re() >= 1.0 {
            return (zero, zero);
        }
        let power = homologous.powd(self.m);
        (-power + 1.0, -self.m * power / (homologous * span))
    }
}

impl<T: DualNum<f64> + Copy> ThermalSoftening<T> {
    /// The real part of `m`.
    pub fn re(&self) -> ThermalSoftening<f64> {
        ThermalSoftening {
            m: self.m.re(),
            reference_temperature: self.reference_temperature,
            melting_temperature: self.melting_temperature,
        }
    }
}

impl ThermalSoftening<f64> {
    /// The same factor with `m` lifted to the scalar type `T` (as a constant).
    pub fn lift<T: DualNum<f64> + Copy>(&self) -> ThermalSoftening<T> {
        ThermalSoftening {
            m: T::from(self.m),
            reference_temperature: self.reference_temperature,
            melting_temperature: self.melting_temperature,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Central difference of `f` at `x` with step `h`.
    fn central(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    #[test]
    fn slopes_are_the_derivatives_of_the_values() {
        let laws = [
            Hardening::Eq10 { y0: 625.95e6, y_inf: 1041.398e6, h: 1586.009e6, eta: 150.402 },
            Hardening::JohnsonCook { a: 792e6, b: 510e6, n: 0.26 },
        ];
        for law in laws {
            for a in [1e-4, 0.01, 0.3] {
                let fd = central(|x| law.yield_stress(x), a, 1e-7 * a);
                assert!((law.slope(a) - fd).abs() < 1e-6 * fd.abs(), "{law:?} at {a}");
            }
        }
        for rate in [
            RateFactor::JohnsonCook { c: 0.014, reference_rate: 1.0 },
            RateFactor::CowperSymonds { d: 40.4, p: 5.0 },
        ] {
            for r in [3.0, 1e2, 1e4] {
                let fd = central(|x| rate.value_and_slope(x).0, r, 1e-6 * r);
                let slope = rate.value_and_slope(r).1;
                assert!((slope - fd).abs() < 1e-6 * fd.abs(), "{rate:?} at {r}");
            }
        }
        // The same factor from ln Δα: R and α̇ dR/dα̇ at α̇ = Δα/Δt.
        for rate in [
            RateFactor::JohnsonCook { c: 0.014, reference_rate: 1.0 },
            RateFactor::CowperSymonds { d: 40.4, p: 5.0 },
        ] {
            let inv_dt = 1.0 / 3.7e-9;
            for r in [3.0, 1e2, 1e4] {
                let ln_da = (r / inv_dt).ln();
                let (value, log_slope) = rate.value_and_log_slope(ln_da, rate.log_offset(inv_dt));
                let (expected, slope) = rate.value_and_slope(r);
                assert!((value - expected).abs() < 1e-13 * expected, "{rate:?} at {r}");
                assert!((log_slope - slope * r).abs() < 1e-12 * log_slope, "{rate:?} at {r}");
            }
        }
        let soft = ThermalSoftening {
            m: 1.03,
            reference_temperature: 293.15,
            melting_temperature: 1793.0,
        };
        for t in [300.0, 700.0, 1500.0] {
            let fd = central(|x| soft.value_and_slope(x).0, t, 1e-4);
            assert!((soft.value_and_slope(t).1 - fd).abs() < 1e-6 * fd.abs(), "at {t} K");
        }
    }

    #[test]
    fn values_after_an_increment_are_those_at_its_end() {
        let eq10 = Hardening::Eq10 { y0: 626e6, y_inf: 1041e6, h: 1586e6, eta: 150.4 };
        let jc = Hardening::JohnsonCook { a: 626e6, b: 510e6, n: 0.26 };
        for law in [eq10, jc] {
            for a in [0.0, 0.013, 0.2] {
                let decay = law.decay(a);
                // No increment: the values at a, bit for bit.
                assert_eq!(law.value_and_slope_after(a, decay, 0.0), law.value_and_slope(a));
                // Increments inside and beyond the series' range (η da up to 0.06): the values
                // with exp(−η (a + da)) to round-off (measured at most 1.8e-16 relative, so
                // 2e-15).
                for da in [1e-7, 3e-5, 2e-4, 4e-4] {
                    let (y, slope) = law.value_and_slope_after(a, decay, da);
                    let (y_end, slope_end) = law.value_and_slope(a + da);
                    assert!((y - y_end).abs() <= 2e-15 * y_end, "{law:?} {a} {da}");
                    assert!(
                        (slope - slope_end).abs() <= 2e-15 * slope_end.abs(),
                        "{law:?} {a} {da}"
                    );
                }
            }
        }
    }

    #[test]
    fn work_is_the_integral_of_the_yield_stress() {
        let laws = [
            Hardening::Eq10 { y0: 625.95e6, y_inf: 1041.398e6, h: 1586.009e6, eta: 150.402 },
            Hardening::Eq10 { y0: 625.95e6, y_inf: 1041.398e6, h: 1586.009e6, eta: 0.0 },
            Hardening::JohnsonCook { a: 792e6, b: 510e6, n: 0.26 },
        ];
        for law in laws {
            for (a0, a1) in [(0.0, 1e-9), (0.0, 0.3), (0.01, 0.02)] {
                // Composite Simpson with 2000 panels in s, a = a0 + (a1 − a0)·s⁴ (smooth even
                // where the power law's slope is infinite, at a = 0).
                let (n, da) = (2000, a1 - a0);
                let simpson: f64 = (0..=n)
                    .map(|k| {
                        let w = if k == 0 || k == n {
                            1.0
                        } else if k % 2 == 1 {
                            4.0
                        } else {
                            2.0
                        };
                        let s = k as f64 / n as f64;
                        w * law.yield_stress(a0 + da * s.powi(4)) * 4.0 * da * s.powi(3)
                    })
                    .sum::<f64>()
                    / (3.0 * n as f64);
                let work = law.work(a0, a1);
                assert!(
                    (work - simpson).abs() < 1e-9 * simpson,
                    "{law:?} {a0}..{a1}: {work} vs {simpson}"
                );
            }
        }
    }

    #[test]
    fn factors_are_one_below_their_thresholds_and_zero_at_melting() {
        let jc = RateFactor::JohnsonCook { c: 0.05, reference_rate: 10.0 };
        assert_eq!(jc.value_and_slope(10.0), (1.0, 0.0));
        assert_eq!(jc.value_and_slope(0.0), (1.0, 0.0));
        // 1 + C ln(α̇/α̇0) at α̇ = e·α̇0 is 1 + C.
        assert!((jc.value_and_slope(10.0 * 1f64.exp()).0 - 1.05).abs() < 1e-15);
        let cs = RateFactor::CowperSymonds { d: 40.0, p: 4.0 };
        assert_eq!(cs.value_and_slope(0.0).0, 1.0);
        // (α̇/D)^(1/p) = 2 at α̇ = 16 D for p = 4.
        assert!((cs.value_and_slope(640.0).0 - 3.0).abs() < 1e-14);
        let soft =
            ThermalSoftening { m: 2.0, reference_temperature: 300.0, melting_temperature: 1300.0 };
        assert_eq!(soft.value_and_slope(250.0), (1.0, 0.0));
        assert_eq!(soft.value_and_slope(1300.0).0, 0.0);
        // T* = ½, m = 2: Θ = 3/4.
        assert!((soft.value_and_slope(800.0).0 - 0.75).abs() < 1e-15);
        let power = Hardening::JohnsonCook { a: 1.0e8, b: 2.0e8, n: 0.5 };
        assert_eq!((power.yield_stress(0.0), power.slope(0.0)), (1.0e8, 0.0));
        assert!((power.yield_stress(0.25) - 2.0e8).abs() < 1e-6);
    }
}
