//! Material parameters as written in case files (`[material]` table), SI units.

use super::{ElasticLaw, Elasticity, Hardening, J2Plasticity, Material, PrincipalLaw};
use serde::{Deserialize, Serialize};

/// A material parameter outside its admissible range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// `name = value` violates `allowed`.
    #[error("material parameter `{name}` = {value} is out of range: allowed {allowed}")]
    OutOfRange {
        /// Case-file name of the parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The admissible range, with unit.
        allowed: &'static str,
    },
}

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
    /// Elastic free energy: `"neo_hooke"` (Eq. 12, default) or `"hencky"` (quadratic in log strain).
    pub elastic_law: ElasticLaw,
    /// J2 plasticity on (default); `false` gives the purely elastic law.
    pub plasticity: bool,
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
            elastic_law: ElasticLaw::NeoHooke,
            plasticity: true,
        }
    }
}

/// Check `value` is finite and `ok(value)`, else name it and its range.
fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    allowed: &'static str,
) -> Result<(), ParamError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ParamError::OutOfRange { name, value, allowed })
    }
}

impl MaterialParams {
    /// Check every parameter against its admissible range; the error names the parameter, the
    /// offending value and the range.
    pub fn validate(&self) -> Result<(), ParamError> {
        let nu = self.poisson_ratio;
        check("youngs_modulus", self.youngs_modulus, self.youngs_modulus > 0.0, "> 0 Pa")?;
        check("poisson_ratio", nu, nu > -1.0 && nu < 0.5, "-1 < ν < 0.5")?;
        check("density", self.density, self.density > 0.0, "> 0 kg/m³")?;
        check("yield_stress", self.yield_stress, self.yield_stress > 0.0, "> 0 Pa")?;
        check("saturation_stress", self.saturation_stress, self.saturation_stress > 0.0, "> 0 Pa")?;
        check("linear_hardening", self.linear_hardening, self.linear_hardening >= 0.0, ">= 0 Pa")?;
        check("hardening_exponent", self.hardening_exponent, self.hardening_exponent >= 0.0, ">= 0")
    }

    /// Lamé parameters `(λ, μ)` in Pa from Young's modulus and Poisson's ratio.
    pub fn lame(&self) -> (f64, f64) {
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        (e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu)))
    }

    /// The validated law in principal space (for the uniaxial driver and the calibration).
    pub fn principal_law(&self) -> Result<PrincipalLaw<f64>, ParamError> {
        self.validate()?;
        let (lambda, mu) = self.lame();
        let hardening = self.plasticity.then_some(Hardening {
            y0: self.yield_stress,
            y_inf: self.saturation_stress,
            h: self.linear_hardening,
            eta: self.hardening_exponent,
        });
        Ok(PrincipalLaw { elasticity: Elasticity { law: self.elastic_law, lambda, mu }, hardening })
    }

    /// The validated law the solver runs.
    pub fn build(&self) -> Result<Box<dyn Material>, ParamError> {
        Ok(Box::new(J2Plasticity { law: self.principal_law()?, density: self.density }))
    }
}
