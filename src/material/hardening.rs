//! Isotropic hardening of the yield stress with the plastic arc length (Eq. 10).

use num_dual::DualNum;

/// Hardening law `y(a) = y_inf + (y0 − y_inf)·exp(−eta·a) + h·a` (Eq. 10).
///
/// Generic over the scalar `T` so that the same law runs with `f64` in the solver and with
/// dual numbers (exact parameter gradients) in the calibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hardening<T> {
    /// Initial yield stress y0, Pa.
    pub y0: T,
    /// Saturation stress of the exponential term y_inf, Pa.
    pub y_inf: T,
    /// Linear hardening modulus h, Pa.
    pub h: T,
    /// Exponential hardening exponent eta, dimensionless.
    pub eta: T,
}

impl<T: DualNum<f64> + Copy> Hardening<T> {
    /// Yield stress `y(a)` in Pa at the accumulated plastic arc length `a` (Eq. 10).
    pub fn yield_stress(&self, a: T) -> T {
        self.y_inf + (self.y0 - self.y_inf) * (-self.eta * a).exp() + self.h * a
    }

    /// Hardening modulus `dy/da = −eta·(y0 − y_inf)·exp(−eta·a) + h` in Pa (derivative of Eq. 10).
    pub fn slope(&self, a: T) -> T {
        -self.eta * (self.y0 - self.y_inf) * (-self.eta * a).exp() + self.h
    }
}

impl Hardening<f64> {
    /// The same law with every parameter lifted to the scalar type `T` (as constants).
    pub fn lift<T: DualNum<f64> + Copy>(&self) -> Hardening<T> {
        Hardening {
            y0: T::from(self.y0),
            y_inf: T::from(self.y_inf),
            h: T::from(self.h),
            eta: T::from(self.eta),
        }
    }
}
