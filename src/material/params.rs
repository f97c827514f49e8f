//! Material parameters as written in case files (`[material]` table), SI units.

use serde::{Deserialize, Serialize};

/// Parameters of the finite J2 law (Eq. 9–12). Defaults are Table 1 of the seed paper:
/// 42CrMo4 at 400 °C, strain rate ≈ 2661.9 1/s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialParams {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio ν, dimensionless, in (−1, 0.5).
    pub poisson_ratio: f64,
    /// Mass density ρ, kg/m³.
    pub density: f64,
    /// Initial yield stress y0, Pa.
    pub yield_stress: f64,
    /// Saturation stress of the exponential hardening y_inf, Pa.
    pub saturation_stress: f64,
    /// Linear hardening modulus h, Pa.
    pub linear_hardening: f64,
    /// Exponential hardening exponent η, dimensionless.
    pub hardening_exponent: f64,
}

impl Default for MaterialParams {
    fn default() -> Self {
        Self {
            youngs_modulus: 184.0e9,
            poisson_ratio: 0.25,
            density: 7850.0,
            yield_stress: 625.95e6,
            saturation_stress: 1041.398e6,
            linear_hardening: 1586.009e6,
            hardening_exponent: 150.402,
        }
    }
}
