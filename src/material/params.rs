//! Material parameters as written in case files (`[material]` table), SI units.
//!
//! The keys beyond the paper (hardening law, rate and thermal laws, heating) are left out of
//! a serialized case while they hold their defaults, so that a case without them keeps its
//! case id and its summary.json.

use super::{
    ElasticLaw, Elasticity, Hardening, J2Plasticity, Material, PrincipalLaw, RateFactor,
    ThermalSoftening, TABLE1_TEMPERATURE_K,
};
use crate::limits::{self, Range};
use serde::{Deserialize, Serialize};

/// A material parameter outside its admissible range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// `name = value` violates `allowed`.
    #[error("material parameter `{name}` = {} is out of range: {allowed}", shown(.value))]
    OutOfRange {
        /// Case-file name of the parameter.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The admissible range with unit, e.g. `must be >= 1e6 and <= 1e13 Pa (…)`; the ranges
        /// are those of [`crate::limits`].
        allowed: String,
    },
}

/// Which isotropic hardening `y(α)` (case-file key `hardening`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HardeningLaw {
    /// Eq. 10 of the paper: `y0`, `y_inf`, `h`, `eta` (the keys `yield_stress`,
    /// `saturation_stress`, `linear_hardening`, `hardening_exponent`).
    #[default]
    Eq10,
    /// Johnson–Cook `A + B αⁿ`: `A = yield_stress`, `B = power_law_modulus`,
    /// `n = power_law_exponent`.
    JohnsonCook,
}

/// Which strain-rate factor multiplies `y(α)` (case-file key `rate_law`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RateLaw {
    /// Rate-independent (the paper).
    #[default]
    None,
    /// Johnson–Cook `1 + C ln(α̇/α̇0)` above α̇0: `rate_sensitivity`, `reference_strain_rate`.
    JohnsonCook,
    /// Cowper–Symonds `1 + (α̇/D)^(1/p)`: `cowper_symonds_rate`, `cowper_symonds_exponent`.
    CowperSymonds,
}

/// Which thermal factor multiplies `y(α)` (case-file key `thermal_law`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThermalLaw {
    /// No thermal softening (the paper); the temperature is still tracked.
    #[default]
    None,
    /// Johnson–Cook `1 − T*^m`, `T* = (T − T_ref)/(T_melt − T_ref)`:
    /// `thermal_softening_exponent`, `reference_temperature`, `melting_temperature`.
    JohnsonCook,
}

/// Defaults of the keys beyond the paper: typical of a tempered steel (Johnson & Cook 1985,
/// 4340 steel: B, n, C, m, T_melt; Cowper–Symonds mild steel: D, p), with the reference rate and
/// temperature of Table 1 so that switching a factor on keeps the paper's curve at the
/// paper's rate and temperature.
pub mod defaults {
    use super::TABLE1_TEMPERATURE_K;
    /// Johnson–Cook hardening modulus B, Pa.
    pub const POWER_LAW_MODULUS: f64 = 510e6;
    /// Johnson–Cook hardening exponent n.
    pub const POWER_LAW_EXPONENT: f64 = 0.26;
    /// Johnson–Cook rate sensitivity C.
    pub const RATE_SENSITIVITY: f64 = 0.014;
    /// Johnson–Cook reference strain rate α̇0, 1/s: the rate Table 1 was fitted at.
    pub const REFERENCE_STRAIN_RATE: f64 = 2661.9;
    /// Cowper–Symonds rate D, 1/s.
    pub const COWPER_SYMONDS_RATE: f64 = 40.4;
    /// Cowper–Symonds exponent p.
    pub const COWPER_SYMONDS_EXPONENT: f64 = 5.0;
    /// Johnson–Cook thermal softening exponent m.
    pub const THERMAL_SOFTENING_EXPONENT: f64 = 1.03;
    /// Johnson–Cook reference temperature T_ref, K: the temperature of Table 1.
    pub const REFERENCE_TEMPERATURE: f64 = TABLE1_TEMPERATURE_K;
    /// Melting temperature T_melt, K.
    pub const MELTING_TEMPERATURE: f64 = 1793.0;
    /// Initial temperature, K: the temperature of the paper's tests.
    pub const INITIAL_TEMPERATURE: f64 = TABLE1_TEMPERATURE_K;
    /// Specific heat c_p, J/(kg K) (steel).
    pub const SPECIFIC_HEAT: f64 = 460.0;
    /// Taylor–Quinney coefficient β: the share of plastic work that becomes heat.
    pub const TAYLOR_QUINNEY: f64 = 0.9;
}

/// serde's test for a key beyond the paper: true if `value` has the default's bit pattern.
fn at_default<const BITS: u64>(value: &f64) -> bool {
    value.to_bits() == BITS
}

/// serde's test for a law key beyond the paper: true at the default law.
fn is_default<T: Default + PartialEq>(value: &T) -> bool {
    *value == T::default()
}

/// Parameters of the finite J2 law (Eq. 9–12). Defaults are Table 1 of the seed paper:
/// 42CrMo4 at 400 °C, strain rate ≈ 2661.9 1/s. The keys after `plasticity` go beyond the
/// paper (defaults in `defaults`); absent, the law is the paper's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialParams {
    /// Young's modulus E, Pa.
    pub youngs_modulus: f64,
    /// Poisson's ratio ν, dimensionless, in (−1, 0.5).
    pub poisson_ratio: f64,
    /// Mass density ρ, kg/m³.
    pub density: f64,
    /// Initial yield stress y0, Pa (also Johnson–Cook's A).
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
    /// Hardening `y(α)`: `"eq10"` (default) or `"johnson_cook"` (`A + B αⁿ`).
    #[serde(skip_serializing_if = "is_default")]
    pub hardening: HardeningLaw,
    /// Johnson–Cook hardening modulus B, Pa, >= 0 (with `hardening = "johnson_cook"`).
    #[serde(skip_serializing_if = "at_default::<{ defaults::POWER_LAW_MODULUS.to_bits() }>")]
    pub power_law_modulus: f64,
    /// Johnson–Cook hardening exponent n, dimensionless, 0 < n <= 1.
    #[serde(skip_serializing_if = "at_default::<{ defaults::POWER_LAW_EXPONENT.to_bits() }>")]
    pub power_law_exponent: f64,
    /// Strain-rate factor: `"none"` (default), `"johnson_cook"` or `"cowper_symonds"`.
    #[serde(skip_serializing_if = "is_default")]
    pub rate_law: RateLaw,
    /// Johnson–Cook rate sensitivity C, dimensionless, 0 <= C <= 1 (0: rate-independent).
    #[serde(skip_serializing_if = "at_default::<{ defaults::RATE_SENSITIVITY.to_bits() }>")]
    pub rate_sensitivity: f64,
    /// Johnson–Cook reference strain rate α̇0, 1/s, > 0 (no rate effect at or below it).
    #[serde(skip_serializing_if = "at_default::<{ defaults::REFERENCE_STRAIN_RATE.to_bits() }>")]
    pub reference_strain_rate: f64,
    /// Cowper–Symonds rate D, 1/s, > 0.
    #[serde(skip_serializing_if = "at_default::<{ defaults::COWPER_SYMONDS_RATE.to_bits() }>")]
    pub cowper_symonds_rate: f64,
    /// Cowper–Symonds exponent p, dimensionless, > 0.
    #[serde(skip_serializing_if = "at_default::<{ defaults::COWPER_SYMONDS_EXPONENT.to_bits() }>")]
    pub cowper_symonds_exponent: f64,
    /// Thermal softening: `"none"` (default) or `"johnson_cook"`.
    #[serde(skip_serializing_if = "is_default")]
    pub thermal_law: ThermalLaw,
    /// Johnson–Cook thermal softening exponent m, dimensionless, > 0.
    #[serde(
        skip_serializing_if = "at_default::<{ defaults::THERMAL_SOFTENING_EXPONENT.to_bits() }>"
    )]
    pub thermal_softening_exponent: f64,
    /// Johnson–Cook reference temperature T_ref, K, > 0 (no softening at or below it).
    #[serde(skip_serializing_if = "at_default::<{ defaults::REFERENCE_TEMPERATURE.to_bits() }>")]
    pub reference_temperature: f64,
    /// Melting temperature T_melt, K, above `reference_temperature` and `initial_temperature`.
    #[serde(skip_serializing_if = "at_default::<{ defaults::MELTING_TEMPERATURE.to_bits() }>")]
    pub melting_temperature: f64,
    /// Temperature of the virgin specimen, K, > 0.
    #[serde(skip_serializing_if = "at_default::<{ defaults::INITIAL_TEMPERATURE.to_bits() }>")]
    pub initial_temperature: f64,
    /// Specific heat c_p, J/(kg K), > 0 (adiabatic heating `β q Δα / (ρ c_p)`).
    #[serde(skip_serializing_if = "at_default::<{ defaults::SPECIFIC_HEAT.to_bits() }>")]
    pub specific_heat: f64,
    /// Taylor–Quinney coefficient β, dimensionless, 0 <= β <= 1: the share of plastic work
    /// that heats the point.
    #[serde(skip_serializing_if = "at_default::<{ defaults::TAYLOR_QUINNEY.to_bits() }>")]
    pub taylor_quinney: f64,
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
            hardening: HardeningLaw::Eq10,
            power_law_modulus: defaults::POWER_LAW_MODULUS,
            power_law_exponent: defaults::POWER_LAW_EXPONENT,
            rate_law: RateLaw::None,
            rate_sensitivity: defaults::RATE_SENSITIVITY,
            reference_strain_rate: defaults::REFERENCE_STRAIN_RATE,
            cowper_symonds_rate: defaults::COWPER_SYMONDS_RATE,
            cowper_symonds_exponent: defaults::COWPER_SYMONDS_EXPONENT,
            thermal_law: ThermalLaw::None,
            thermal_softening_exponent: defaults::THERMAL_SOFTENING_EXPONENT,
            reference_temperature: defaults::REFERENCE_TEMPERATURE,
            melting_temperature: defaults::MELTING_TEMPERATURE,
            initial_temperature: defaults::INITIAL_TEMPERATURE,
            specific_heat: defaults::SPECIFIC_HEAT,
            taylor_quinney: defaults::TAYLOR_QUINNEY,
        }
    }
}

/// A value in a message: as written for ordinary magnitudes, `1e300` style for huge ones.
fn shown(value: &f64) -> String {
    let value = *value;
    if value.is_finite() && value.abs() < 1e15 {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// Check `value`: the law itself needs `law_ok` (described by `law`), and a real material lies
/// in `range` (see [`crate::limits`]); else name the value and the range.
fn check(
    name: &'static str,
    value: f64,
    law_ok: bool,
    law: &str,
    range: &Range,
) -> Result<(), ParamError> {
    let allowed = if !(value.is_finite() && law_ok) {
        format!("the law needs {law}; a real material has {} ({})", range.bounds(), range.why)
    } else if !range.contains(value) {
        range.allowed()
    } else {
        return Ok(());
    };
    Err(ParamError::OutOfRange { name, value, allowed })
}

/// A stress that must stay below Young's modulus `e` (a yield strain of 1 or more is not
/// plasticity but a unit mistake).
fn below_modulus(name: &'static str, value: f64, e: f64) -> Result<(), ParamError> {
    if value < e {
        return Ok(());
    }
    let allowed = format!("must be below youngs_modulus = {e:e} Pa (a yield strain of 1 or more)");
    Err(ParamError::OutOfRange { name, value, allowed })
}

impl MaterialParams {
    /// Check every parameter against its physical range (the table of [`crate::limits`]:
    /// polymers to tungsten, narrow enough to catch unit mistakes); the error names the
    /// parameter, the offending value and the range. The yield and saturation stresses must
    /// also stay below Young's modulus.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_ranges()?;
        below_modulus("yield_stress", self.yield_stress, self.youngs_modulus)?;
        below_modulus("saturation_stress", self.saturation_stress, self.youngs_modulus)?;
        self.melting_above()
    }

    /// The melting temperature above the reference and the initial temperature.
    fn melting_above(&self) -> Result<(), ParamError> {
        let (t_ref, t_melt, t0) =
            (self.reference_temperature, self.melting_temperature, self.initial_temperature);
        if t_melt > t_ref && t_melt > t0 {
            return Ok(());
        }
        let allowed = format!(
            "must be > reference_temperature = {t_ref} K and > initial_temperature = {t0} K"
        );
        Err(ParamError::OutOfRange { name: "melting_temperature", value: t_melt, allowed })
    }

    /// Check each parameter against its own range only (not the stresses against E): what a
    /// single override in a study can be checked against.
    pub fn validate_ranges(&self) -> Result<(), ParamError> {
        let (e, nu, rho) = (self.youngs_modulus, self.poisson_ratio, self.density);
        let (y0, y_inf) = (self.yield_stress, self.saturation_stress);
        let (h, eta) = (self.linear_hardening, self.hardening_exponent);
        check("youngs_modulus", e, e > 0.0, "> 0 Pa", &limits::YOUNGS_MODULUS)?;
        check("poisson_ratio", nu, nu > -1.0 && nu < 0.5, "-1 < ν < 0.5", &limits::POISSON_RATIO)?;
        check("density", rho, rho > 0.0, "> 0 kg/m³", &limits::DENSITY)?;
        check("yield_stress", y0, y0 > 0.0, "> 0 Pa", &limits::YIELD_STRESS)?;
        check("saturation_stress", y_inf, y_inf > 0.0, "> 0 Pa", &limits::SATURATION_STRESS)?;
        check("linear_hardening", h, h >= 0.0, ">= 0 Pa", &limits::LINEAR_HARDENING)?;
        check("hardening_exponent", eta, eta >= 0.0, ">= 0", &limits::HARDENING_EXPONENT)?;
        self.validate_beyond_paper()
    }

    /// The ranges of the keys beyond the paper (checked whether or not their law is on).
    fn validate_beyond_paper(&self) -> Result<(), ParamError> {
        let (b, n) = (self.power_law_modulus, self.power_law_exponent);
        check("power_law_modulus", b, b >= 0.0, ">= 0 Pa", &limits::POWER_LAW_MODULUS)?;
        check(
            "power_law_exponent",
            n,
            n > 0.0 && n <= 1.0,
            "0 < n <= 1",
            &limits::POWER_LAW_EXPONENT,
        )?;
        let c = self.rate_sensitivity;
        check(
            "rate_sensitivity",
            c,
            (0.0..=1.0).contains(&c),
            "0 <= C <= 1",
            &limits::RATE_SENSITIVITY,
        )?;
        let rate0 = self.reference_strain_rate;
        check(
            "reference_strain_rate",
            rate0,
            rate0 > 0.0,
            "> 0 1/s",
            &limits::REFERENCE_STRAIN_RATE,
        )?;
        let (d, p) = (self.cowper_symonds_rate, self.cowper_symonds_exponent);
        check("cowper_symonds_rate", d, d > 0.0, "> 0 1/s", &limits::COWPER_SYMONDS_RATE)?;
        check("cowper_symonds_exponent", p, p > 0.0, "> 0", &limits::COWPER_SYMONDS_EXPONENT)?;
        let m = self.thermal_softening_exponent;
        check(
            "thermal_softening_exponent",
            m,
            m > 0.0,
            "> 0",
            &limits::THERMAL_SOFTENING_EXPONENT,
        )?;
        let (t_ref, t_melt, t0) =
            (self.reference_temperature, self.melting_temperature, self.initial_temperature);
        check(
            "reference_temperature",
            t_ref,
            t_ref > 0.0,
            "> 0 K",
            &limits::REFERENCE_TEMPERATURE,
        )?;
        check("initial_temperature", t0, t0 > 0.0, "> 0 K", &limits::INITIAL_TEMPERATURE)?;
        check("melting_temperature", t_melt, t_melt > 0.0, "> 0 K", &limits::MELTING_TEMPERATURE)?;
        let cp = self.specific_heat;
        check("specific_heat", cp, cp > 0.0, "> 0 J/(kg K)", &limits::SPECIFIC_HEAT)?;
        let beta = self.taylor_quinney;
        check(
            "taylor_quinney",
            beta,
            (0.0..=1.0).contains(&beta),
            "0 <= β <= 1",
            &limits::TAYLOR_QUINNEY,
        )
    }

    /// Lamé parameters `(λ, μ)` in Pa from Young's modulus and Poisson's ratio.
    pub fn lame(&self) -> (f64, f64) {
        let (e, nu) = (self.youngs_modulus, self.poisson_ratio);
        (e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), e / (2.0 * (1.0 + nu)))
    }

    /// The hardening `y(α)` of the chosen law.
    fn hardening_curve(&self) -> Hardening<f64> {
        match self.hardening {
            HardeningLaw::Eq10 => Hardening::Eq10 {
                y0: self.yield_stress,
                y_inf: self.saturation_stress,
                h: self.linear_hardening,
                eta: self.hardening_exponent,
            },
            HardeningLaw::JohnsonCook => Hardening::JohnsonCook {
                a: self.yield_stress,
                b: self.power_law_modulus,
                n: self.power_law_exponent,
            },
        }
    }

    /// The strain-rate factor of the chosen law (`None` for `rate_law = "none"`).
    fn rate_factor(&self) -> Option<RateFactor<f64>> {
        match self.rate_law {
            RateLaw::None => None,
            RateLaw::JohnsonCook => Some(RateFactor::JohnsonCook {
                c: self.rate_sensitivity,
                reference_rate: self.reference_strain_rate,
            }),
            RateLaw::CowperSymonds => Some(RateFactor::CowperSymonds {
                d: self.cowper_symonds_rate,
                p: self.cowper_symonds_exponent,
            }),
        }
    }

    /// The validated law in principal space (for the uniaxial driver and the calibration).
    pub fn principal_law(&self) -> Result<PrincipalLaw<f64>, ParamError> {
        self.validate()?;
        let (lambda, mu) = self.lame();
        let thermal = (self.thermal_law == ThermalLaw::JohnsonCook).then_some(ThermalSoftening {
            m: self.thermal_softening_exponent,
            reference_temperature: self.reference_temperature,
            melting_temperature: self.melting_temperature,
        });
        Ok(PrincipalLaw {
            elasticity: Elasticity { law: self.elastic_law, lambda, mu },
            hardening: self.plasticity.then(|| self.hardening_curve()),
            rate: self.rate_factor(),
            thermal,
            heating: self.taylor_quinney / (self.density * self.specific_heat),
        })
    }

    /// The validated law the solver runs.
    pub fn build(&self) -> Result<Box<dyn Material>, ParamError> {
        Ok(Box::new(J2Plasticity {
            law: self.principal_law()?,
            density: self.density,
            initial_temperature: self.initial_temperature,
        }))
    }
}
