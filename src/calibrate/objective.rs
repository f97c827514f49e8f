//! The least-squares objective: measured stress against the uniaxial driver of the J2 law
//! ([`crate::material::uniaxial_curve`], the same return map the solver runs) at the measured
//! strains of one or more curves (each at its own strain rate and temperature), with exact
//! parameter derivatives from forward-mode dual numbers.
//!
//! Bounds by a smooth transform: every fitted parameter is `p = s · exp(u)` with `s` its start
//! value, so `p > 0` for any unconstrained `u` and `u = 0` at the start (well scaled).

use nalgebra::{Const, DMatrix, U1};
use num_dual::{DualNum, DualSVec64};
use rayon::prelude::*;

use crate::material::{
    uniaxial_curve, Hardening, MaterialParams, PrincipalLaw, RateFactor, UniaxialLoading,
    UniaxialPoint,
};

use super::curve::{Curve, CurveKind};
use super::CalibrateError;
use crate::limits::{self, Range};

/// One parameter of the flow stress that can be fitted: of the hardening (Eq. 10 or
/// Johnson–Cook), of the rate factor or of the thermal factor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Param {
    /// Initial yield stress y0 (Johnson–Cook's A), Pa.
    YieldStress,
    /// Saturation stress y_inf, Pa.
    SaturationStress,
    /// Linear hardening modulus h, Pa.
    LinearHardening,
    /// Exponential hardening exponent η.
    HardeningExponent,
    /// Johnson–Cook hardening modulus B, Pa.
    PowerLawModulus,
    /// Johnson–Cook hardening exponent n.
    PowerLawExponent,
    /// Johnson–Cook rate sensitivity C.
    RateSensitivity,
    /// Cowper–Symonds rate D, 1/s.
    CowperSymondsRate,
    /// Cowper–Symonds exponent p.
    CowperSymondsExponent,
    /// Johnson–Cook thermal softening exponent m.
    ThermalSofteningExponent,
}

/// The most parameters one fit can have (Eq. 10, Cowper–Symonds and thermal softening).
pub const MAX_FIT_PARAMETERS: usize = 7;

impl Param {
    /// The four parameters of Eq. 10, in the order of its listing.
    pub const EQ10: [Param; 4] =
        [Self::YieldStress, Self::SaturationStress, Self::LinearHardening, Self::HardeningExponent];

    /// Every parameter.
    pub const ALL: [Param; 10] = [
        Self::YieldStress,
        Self::SaturationStress,
        Self::LinearHardening,
        Self::HardeningExponent,
        Self::PowerLawModulus,
        Self::PowerLawExponent,
        Self::RateSensitivity,
        Self::CowperSymondsRate,
        Self::CowperSymondsExponent,
        Self::ThermalSofteningExponent,
    ];

    /// Short name used by `--fit` (`y0`, `y_inf`, `h`, `eta`, `B`, `n`, `C`, `D`, `p`, `m`).
    pub fn symbol(self) -> &'static str {
        match self {
            Self::YieldStress => "y0",
            Self::SaturationStress => "y_inf",
            Self::LinearHardening => "h",
            Self::HardeningExponent => "eta",
            Self::PowerLawModulus => "B",
            Self::PowerLawExponent => "n",
            Self::RateSensitivity => "C",
            Self::CowperSymondsRate => "D",
            Self::CowperSymondsExponent => "p",
            Self::ThermalSofteningExponent => "m",
        }
    }

    /// Name in a case file's `[material]` table.
    pub fn case_name(self) -> &'static str {
        match self {
            Self::YieldStress => "yield_stress",
            Self::SaturationStress => "saturation_stress",
            Self::LinearHardening => "linear_hardening",
            Self::HardeningExponent => "hardening_exponent",
            Self::PowerLawModulus => "power_law_modulus",
            Self::PowerLawExponent => "power_law_exponent",
            Self::RateSensitivity => "rate_sensitivity",
            Self::CowperSymondsRate => "cowper_symonds_rate",
            Self::CowperSymondsExponent => "cowper_symonds_exponent",
            Self::ThermalSofteningExponent => "thermal_softening_exponent",
        }
    }

    /// Unit of the parameter.
    pub fn unit(self) -> &'static str {
        match self {
            Self::YieldStress
            | Self::SaturationStress
            | Self::LinearHardening
            | Self::PowerLawModulus => "Pa",
            Self::CowperSymondsRate => "1/s",
            _ => "1",
        }
    }

    /// The law setting under which the parameter exists (for error messages).
    pub fn requires(self) -> &'static str {
        match self {
            Self::YieldStress => "plasticity = true",
            Self::SaturationStress | Self::LinearHardening | Self::HardeningExponent => {
                "hardening = \"eq10\""
            }
            Self::PowerLawModulus | Self::PowerLawExponent => "hardening = \"johnson_cook\"",
            Self::RateSensitivity => "rate_law = \"johnson_cook\"",
            Self::CowperSymondsRate | Self::CowperSymondsExponent => {
                "rate_law = \"cowper_symonds\""
            }
            Self::ThermalSofteningExponent => "thermal_law = \"johnson_cook\"",
        }
    }

    /// The case-file range of the parameter's key (docs/limits.md).
    pub fn range(self) -> &'static Range {
        match self {
            Self::YieldStress => &limits::YIELD_STRESS,
            Self::SaturationStress => &limits::SATURATION_STRESS,
            Self::LinearHardening => &limits::LINEAR_HARDENING,
            Self::HardeningExponent => &limits::HARDENING_EXPONENT,
            Self::PowerLawModulus => &limits::POWER_LAW_MODULUS,
            Self::PowerLawExponent => &limits::POWER_LAW_EXPONENT,
            Self::RateSensitivity => &limits::RATE_SENSITIVITY,
            Self::CowperSymondsRate => &limits::COWPER_SYMONDS_RATE,
            Self::CowperSymondsExponent => &limits::COWPER_SYMONDS_EXPONENT,
            Self::ThermalSofteningExponent => &limits::THERMAL_SOFTENING_EXPONENT,
        }
    }

    /// The ends a fit of the parameter on `base` can reach: its [`Param::range`], the yield
    /// and saturation stresses also below the base's Young's modulus (a fitted material outside
    /// them is refused).
    pub fn fit_range(self, base: &MaterialParams) -> (f64, f64) {
        let range = self.range();
        let upper = match self {
            Self::YieldStress | Self::SaturationStress => range.max.min(base.youngs_modulus),
            _ => range.max,
        };
        (range.min, upper)
    }

    /// The parameter's value in `material`.
    pub fn get(self, material: &MaterialParams) -> f64 {
        match self {
            Self::YieldStress => material.yield_stress,
            Self::SaturationStress => material.saturation_stress,
            Self::LinearHardening => material.linear_hardening,
            Self::HardeningExponent => material.hardening_exponent,
            Self::PowerLawModulus => material.power_law_modulus,
            Self::PowerLawExponent => material.power_law_exponent,
            Self::RateSensitivity => material.rate_sensitivity,
            Self::CowperSymondsRate => material.cowper_symonds_rate,
            Self::CowperSymondsExponent => material.cowper_symonds_exponent,
            Self::ThermalSofteningExponent => material.thermal_softening_exponent,
        }
    }

    /// Set the parameter in `material`.
    pub fn set(self, material: &mut MaterialParams, value: f64) {
        let field = match self {
            Self::YieldStress => &mut material.yield_stress,
            Self::SaturationStress => &mut material.saturation_stress,
            Self::LinearHardening => &mut material.linear_hardening,
            Self::HardeningExponent => &mut material.hardening_exponent,
            Self::PowerLawModulus => &mut material.power_law_modulus,
            Self::PowerLawExponent => &mut material.power_law_exponent,
            Self::RateSensitivity => &mut material.rate_sensitivity,
            Self::CowperSymondsRate => &mut material.cowper_symonds_rate,
            Self::CowperSymondsExponent => &mut material.cowper_symonds_exponent,
            Self::ThermalSofteningExponent => &mut material.thermal_softening_exponent,
        };
        *field = value;
    }

    /// The parameter's place in `law`, `None` if the law has no such parameter (e.g. `C`
    /// without the Johnson–Cook rate factor).
    pub fn slot<T>(self, law: &mut PrincipalLaw<T>) -> Option<&mut T> {
        let rate = law.rate.as_mut();
        match (self, law.hardening.as_mut()?) {
            (Self::YieldStress, Hardening::Eq10 { y0, .. }) => Some(y0),
            (Self::YieldStress, Hardening::JohnsonCook { a, .. }) => Some(a),
            (Self::SaturationStress, Hardening::Eq10 { y_inf, .. }) => Some(y_inf),
            (Self::LinearHardening, Hardening::Eq10 { h, .. }) => Some(h),
            (Self::HardeningExponent, Hardening::Eq10 { eta, .. }) => Some(eta),
            (Self::PowerLawModulus, Hardening::JohnsonCook { b, .. }) => Some(b),
            (Self::PowerLawExponent, Hardening::JohnsonCook { n, .. }) => Some(n),
            (Self::RateSensitivity, _) => match rate? {
                RateFactor::JohnsonCook { c, .. } => Some(c),
                RateFactor::CowperSymonds { .. } => None,
            },
            (Self::CowperSymondsRate | Self::CowperSymondsExponent, _) => match rate? {
                RateFactor::CowperSymonds { d, .. } if self == Self::CowperSymondsRate => Some(d),
                RateFactor::CowperSymonds { p, .. } => Some(p),
                RateFactor::JohnsonCook { .. } => None,
            },
            (Self::ThermalSofteningExponent, _) => law.thermal.as_mut().map(|t| &mut t.m),
            _ => None,
        }
    }

    /// Every parameter of the laws of `material`, in the order of [`Param::ALL`].
    pub fn of(material: &MaterialParams) -> Result<Vec<Param>, CalibrateError> {
        let law = material.principal_law()?;
        Ok(Self::ALL.into_iter().filter(|p| p.slot(&mut law.clone()).is_some()).collect())
    }

    /// Parse a comma-separated list such as `y0,y_inf,h,eta` (no repeats, at least one).
    pub fn parse_list(list: &str) -> Result<Vec<Param>, CalibrateError> {
        let mut fit = Vec::new();
        for name in list.split(',').map(str::trim) {
            let param = Self::ALL.into_iter().find(|p| p.symbol() == name).ok_or_else(|| {
                CalibrateError::BadOption(format!(
                    "unknown parameter `{name}` in --fit: use y0, y_inf, h, eta (Eq. 10), B, n \
                     (Johnson–Cook hardening), C (Johnson–Cook rate), D, p (Cowper–Symonds), \
                     m (thermal softening)"
                ))
            })?;
            if fit.contains(&param) {
                return Err(CalibrateError::BadOption(format!(
                    "`{name}` is listed twice in --fit"
                )));
            }
            fit.push(param);
        }
        Ok(fit)
    }
}

/// The model's stress at the data strains and its Jacobian `∂σ_i/∂p_k` (Pa per unit of p_k).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelEvaluation {
    /// Model stress at each data point, Pa, curve after curve.
    pub stress: Vec<f64>,
    /// `n_points × n_fit` Jacobian with respect to the fitted parameters in their own units.
    pub jacobian: DMatrix<f64>,
}

/// Least squares between curves and the J2 driver over the chosen parameters.
#[derive(Clone, Debug)]
pub struct Objective<'a> {
    curves: &'a [Curve],
    base: MaterialParams,
    fit: Vec<Param>,
    scale: Vec<f64>,
    strains_eng: Vec<Vec<f64>>,
    loadings: Vec<UniaxialLoading>,
    stress_scale: f64,
}

impl<'a> Objective<'a> {
    /// The objective for fitting `fit` (others from `base`) to `curves` together, transformed
    /// around `start` (positive values, one per fitted parameter). Each curve is driven at its
    /// own strain rate and initial temperature ([`Curve::loading`]).
    pub fn new(
        curves: &'a [Curve],
        base: &MaterialParams,
        fit: &[Param],
        start: &[f64],
    ) -> Result<Self, CalibrateError> {
        if fit.is_empty() || fit.len() > MAX_FIT_PARAMETERS || start.len() != fit.len() {
            return Err(CalibrateError::BadOption(format!(
                "fit one to {MAX_FIT_PARAMETERS} parameters, each with a start value"
            )));
        }
        let points: usize = curves.iter().map(Curve::len).sum();
        if points <= fit.len() {
            return Err(CalibrateError::TooFewPoints { points, parameters: fit.len() });
        }
        if !base.plasticity {
            return Err(CalibrateError::BadOption(
                "the base material has plasticity = false".into(),
            ));
        }
        let mut law = base.principal_law()?;
        if let Some(param) = fit.iter().find(|p| p.slot(&mut law).is_none()) {
            return Err(CalibrateError::BadOption(format!(
                "`{}` ({}) is not a parameter of the base material: it needs {} in --material",
                param.symbol(),
                param.case_name(),
                param.requires()
            )));
        }
        let loadings = curves.iter().map(|c| c.loading(base)).collect::<Result<Vec<_>, _>>()?;
        let stress_scale =
            curves.iter().flat_map(|c| &c.stress).fold(0.0_f64, |m, s| m.max(s.abs()));
        if stress_scale == 0.0 {
            return Err(CalibrateError::BadCurve("every stress is zero".into()));
        }
        Ok(Self {
            curves,
            base: base.clone(),
            fit: fit.to_vec(),
            scale: start.iter().map(|s| s.abs().max(f64::MIN_POSITIVE)).collect(),
            strains_eng: curves.iter().map(Curve::strains_eng).collect(),
            loadings,
            stress_scale,
        })
    }

    /// The fitted parameters, in the order given.
    pub fn fit(&self) -> &[Param] {
        &self.fit
    }

    /// The curves fitted.
    pub fn curves(&self) -> &[Curve] {
        self.curves
    }

    /// The base material.
    pub fn base(&self) -> &MaterialParams {
        &self.base
    }

    /// Parameters `p = s · exp(u)` for transformed coordinates `u`.
    pub fn params(&self, u: &[f64]) -> Vec<f64> {
        u.iter().zip(&self.scale).map(|(u, s)| s * u.exp()).collect()
    }

    /// The base material with the fitted parameters set to `p`.
    pub fn material(&self, p: &[f64]) -> MaterialParams {
        let mut material = self.base.clone();
        self.fit.iter().zip(p).for_each(|(param, v)| param.set(&mut material, *v));
        material
    }

    /// Model stress and Jacobian at parameters `p` (through the driver with dual numbers).
    pub fn evaluate(&self, p: &[f64]) -> Result<ModelEvaluation, CalibrateError> {
        if self.fit.len() <= 4 {
            self.evaluate_with::<4>(p)
        } else {
            self.evaluate_with::<MAX_FIT_PARAMETERS>(p)
        }
    }

    /// [`Objective::evaluate`] with `N ≥ fit.len()` derivatives per dual number.
    fn evaluate_with<const N: usize>(&self, p: &[f64]) -> Result<ModelEvaluation, CalibrateError> {
        let mut law = self.material(p).principal_law()?.lift::<DualSVec64<N>>();
        for (k, (param, value)) in self.fit.iter().zip(p).enumerate() {
            // Every fitted parameter has a slot (checked in `new`).
            if let Some(slot) = param.slot(&mut law) {
                *slot = DualSVec64::<N>::from_re(*value).derivative(k);
            }
        }
        let n = self.fit.len();
        let total = self.curves.iter().map(Curve::len).sum();
        let mut jacobian = DMatrix::zeros(total, n);
        let mut stress = Vec::with_capacity(total);
        // The curves are independent: drive them in parallel, assemble in order.
        let driven: Vec<_> = (0..self.curves.len())
            .into_par_iter()
            .map(|k| uniaxial_curve(&law, &self.strains_eng[k], &self.loadings[k]))
            .collect();
        for (curve, points) in self.curves.iter().zip(driven) {
            for point in points? {
                let value = stress_of(curve.kind, &point);
                let derivatives = value.eps.unwrap_generic(Const::<N>, U1);
                let row = stress.len();
                (0..n).for_each(|k| jacobian[(row, k)] = derivatives[k]);
                stress.push(value.re);
            }
        }
        Ok(ModelEvaluation { stress, jacobian })
    }

    /// Residuals `model − measured`, Pa, curve after curve.
    pub fn residuals(&self, model: &[f64]) -> Vec<f64> {
        let measured = self.curves.iter().flat_map(|c| &c.stress);
        model.iter().zip(measured).map(|(m, d)| m - d).collect()
    }

    /// Cost `½ mean(((model − measured) / S)²)` over all points of all curves, with `S` the
    /// peak measured stress, and its exact
    /// gradient with respect to the transformed coordinates `u`.
    pub fn cost_and_gradient(&self, u: &[f64]) -> Result<(f64, Vec<f64>), CalibrateError> {
        let p = self.params(u);
        let eval = self.evaluate(&p)?;
        let n = eval.stress.len() as f64;
        let scaled: Vec<f64> =
            self.residuals(&eval.stress).iter().map(|r| r / self.stress_scale).collect();
        let cost = 0.5 * scaled.iter().map(|r| r * r).sum::<f64>() / n;
        let gradient = (0..p.len())
            .map(|k| {
                let column = eval.jacobian.column(k);
                let dr_du: f64 = scaled.iter().zip(column.iter()).map(|(r, j)| r * j).sum();
                dr_du * p[k] / (self.stress_scale * n) // chain rule: dp/du = p
            })
            .collect();
        Ok((cost, gradient))
    }
}

/// The stress of `material`'s law at the strains of `curve` (Pa), driven as the curve was
/// measured ([`Curve::loading`]): the model of one curve without derivatives.
pub fn curve_stress(material: &MaterialParams, curve: &Curve) -> Result<Vec<f64>, CalibrateError> {
    let law = material.principal_law()?;
    let points = uniaxial_curve(&law, &curve.strains_eng(), &curve.loading(material)?)?;
    Ok(points.iter().map(|point| stress_of(curve.kind, point)).collect())
}

/// The stress measure of `point` that matches a curve of `kind`.
fn stress_of<T: DualNum<f64> + Copy>(kind: CurveKind, point: &UniaxialPoint<T>) -> T {
    match kind {
        CurveKind::True => point.stress_true,
        CurveKind::Engineering => point.stress_eng,
    }
}
