//! The fit: a start from the data, argmin's L-BFGS (More–Thuente line search) in the
//! transformed coordinates, optional multi-start, and standard errors from the Jacobian.

use std::cell::RefCell;

use argmin::core::{CostFunction, Error, Executor, Gradient, State, TerminationReason};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;
use nalgebra::DVector;

use crate::limits;
use crate::material::{HardeningLaw, MaterialParams, RateLaw, ThermalLaw};

use super::curve::Curve;
use super::objective::{Objective, Param};
use super::stats::{bound_state_scaled, Bound, Uncertainty};
use super::CalibrateError;

/// How to fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitOptions {
    /// Parameters to fit; the others come from `base`. Empty: every parameter of the base
    /// material's laws ([`Param::of`]).
    pub fit: Vec<Param>,
    /// Base material: elasticity, density and the parameters not fitted.
    pub base: MaterialParams,
    /// Number of starts: 1 = the start estimated from the data; more add deterministic
    /// perturbations of it (each parameter scaled within [1/3, 3]) and keep the best fit.
    pub starts: usize,
    /// Iteration limit of each L-BFGS run.
    pub max_iterations: u64,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self { fit: Vec::new(), base: MaterialParams::default(), starts: 1, max_iterations: 500 }
    }
}

/// The outcome of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitResult {
    /// The base material with the fitted values set (a complete `[material]` table).
    pub material: MaterialParams,
    /// The fitted parameters, in the order requested.
    pub fit: Vec<Param>,
    /// Fitted values (units per [`Param::unit`]).
    pub values: Vec<f64>,
    /// Standard errors √diag(σ² (JᵀJ)⁻¹) with σ² = Σr² / (N − n); `None` if JᵀJ is singular.
    pub std_errors: Vec<Option<f64>>,
    /// The start the best run began from.
    pub start: Vec<f64>,
    /// Model stress at the data strains, Pa.
    pub fitted: Vec<f64>,
    /// Residuals model − measured, Pa.
    pub residuals: Vec<f64>,
    /// Root-mean-square residual, Pa.
    pub rms: f64,
    /// L-BFGS iterations of the best run.
    pub iterations: u64,
    /// For each fitted parameter, the end of its [`Param::fit_range`] it sits at, judged on the
    /// data's scale (`bound_scale`); `None` inside. Such a value is not an estimate.
    pub bounds: Vec<Option<Bound>>,
}

impl FitOptions {
    /// Check the counts against their documented limits ([`limits::MAX_STARTS`],
    /// [`limits::MAX_ITERATIONS`]).
    pub fn validate(&self) -> Result<(), CalibrateError> {
        if self.starts > limits::MAX_STARTS {
            return Err(CalibrateError::BadOption(format!(
                "--starts {} exceeds the limit of {} (each start is a full fit; docs/limits.md)",
                self.starts,
                limits::MAX_STARTS
            )));
        }
        if self.max_iterations > limits::MAX_ITERATIONS {
            return Err(CalibrateError::BadOption(format!(
                "{} L-BFGS iterations per start exceed the limit of {} (docs/limits.md)",
                self.max_iterations,
                limits::MAX_ITERATIONS
            )));
        }
        Ok(())
    }
}

/// Fit `curves` together from the start estimated from the data (and further starts if
/// asked); the options are checked first ([`FitOptions::validate`]).
pub fn calibrate(curves: &[Curve], options: &FitOptions) -> Result<FitResult, CalibrateError> {
    calibrate_observed(curves, options, &|_| {})
}

/// [`calibrate`], telling `started(k)` before start `k` (from 0) runs, e.g. for a progress bar.
pub fn calibrate_observed(
    curves: &[Curve],
    options: &FitOptions,
    started: &dyn Fn(usize),
) -> Result<FitResult, CalibrateError> {
    options.validate()?;
    let points: usize = curves.iter().map(Curve::len).sum();
    let work = points.saturating_mul(options.starts.max(1));
    if work > limits::MAX_FIT_WORK {
        return Err(CalibrateError::BadOption(format!(
            "{points} curve points × {} starts = {work} exceeds the limit of {} (docs/limits.md): use fewer starts or thin the curves out",
            options.starts.max(1),
            limits::MAX_FIT_WORK
        )));
    }
    let fit = if options.fit.is_empty() { Param::of(&options.base)? } else { options.fit.clone() };
    let estimate = start_estimate(curves, &options.base);
    let start: Vec<f64> = fit.iter().map(|p| p.get(&estimate)).collect();
    let mut best: Option<FitResult> = None;
    for k in 0..options.starts.max(1) {
        started(k);
        let perturbed: Vec<f64> =
            start.iter().enumerate().map(|(i, s)| s * start_factor(k, i)).collect();
        let run = fit_from(curves, &options.base, &fit, &perturbed, options.max_iterations);
        match (run, &best) {
            (Ok(r), Some(b)) if r.rms >= b.rms => {}
            (Ok(r), _) => best = Some(r),
            (Err(e), None) if k + 1 == options.starts.max(1) => return Err(e),
            (Err(_), _) => {}
        }
    }
    best.ok_or_else(|| CalibrateError::Optimizer("no start converged".into()))
}

/// Multiplier of parameter `i` for start `k`: 1 for the first start, then a Kronecker
/// (irrational-rotation) sequence in log space covering [1/3, 3].
fn start_factor(k: usize, i: usize) -> f64 {
    const ROTATIONS: [f64; 7] = [
        0.618_033_988_7,
        0.414_213_562_4,
        0.732_050_807_6,
        0.236_067_977_5,
        0.645_751_311_1,
        0.162_277_660_2,
        0.316_624_790_4,
    ];
    if k == 0 {
        return 1.0;
    }
    let fraction = (k as f64 * ROTATIONS[i % ROTATIONS.len()]).fract();
    (3.0_f64.ln() * (2.0 * fraction - 1.0)).exp()
}

/// One L-BFGS run of the fit of `fit` (others from `base`) to `curves` from the values `start`.
pub fn fit_from(
    curves: &[Curve],
    base: &MaterialParams,
    fit: &[Param],
    start: &[f64],
    max_iterations: u64,
) -> Result<FitResult, CalibrateError> {
    if let Some(bad) = start.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
        let name = fit.get(bad).map_or("?", |p| p.symbol());
        return Err(CalibrateError::BadOption(format!("start value of {name} must be positive")));
    }
    let objective = Objective::new(curves, base, fit, start)?;
    let mut u = vec![0.0; fit.len()];
    let gradient = objective.cost_and_gradient(&u)?.1;
    let mut weight = (FIRST_STEP / gradient.iter().fold(0.0_f64, |m, g| m.max(g.abs()))).min(1.0);
    let mut iterations = 0;
    let mut last_reason = String::new();
    for _ in 0..RESTARTS {
        let remaining = max_iterations.saturating_sub(iterations);
        let (best, spent, reason) = lbfgs(&objective, &u, weight, remaining)?;
        iterations += spent;
        u = best;
        let gradient = objective.cost_and_gradient(&u)?.1;
        if reason == TerminationReason::SolverConverged
            || gradient.iter().all(|g| g.abs() < STATIONARY)
        {
            return report(&objective, &objective.params(&u), start, iterations);
        }
        last_reason = reason.text().to_string();
        if reason == TerminationReason::MaxItersReached || iterations >= max_iterations {
            break;
        }
        // A line search left the admissible region (the driver failed there): restart from
        // the best point with a shorter first step.
        weight *= RESTART_WEIGHT;
    }
    Err(CalibrateError::NotConverged { iterations, reason: last_reason })
}

/// Length scale (in the transformed coordinates) of the first step of an L-BFGS run.
const FIRST_STEP: f64 = 0.1;
/// L-BFGS runs after a failed line search before giving up.
const RESTARTS: usize = 6;
/// Each restart scales the objective (and so its first step) by this factor.
const RESTART_WEIGHT: f64 = 0.1;
/// L-BFGS memory (pairs kept).
const MEMORY: usize = 7;
/// An L-BFGS run ends when the gradient of the scaled objective falls below this times its
/// scale (the weight).
const GRADIENT_TOLERANCE: f64 = 1e-13;
/// An L-BFGS run ends when the scaled objective changes by less than this times its scale.
const COST_TOLERANCE: f64 = 1e-16;
/// The offset of the yield point in the start estimate: the first stress below
/// `E (ε − offset)` (the usual 0.2 % offset yield).
const YIELD_OFFSET: f64 = 0.002;
/// A point counts as the optimum if every gradient component is below this.
const STATIONARY: f64 = 1e-9;

/// One L-BFGS run from `u0`; returns the best point, the iterations and why it stopped.
fn lbfgs(
    objective: &Objective,
    u0: &[f64],
    weight: f64,
    max_iterations: u64,
) -> Result<(Vec<f64>, u64, TerminationReason), CalibrateError> {
    let problem = Problem { objective, weight, cache: RefCell::new(None) };
    let solver = LBFGS::new(MoreThuenteLineSearch::new(), MEMORY)
        .with_tolerance_grad(GRADIENT_TOLERANCE * weight)
        .and_then(|s| s.with_tolerance_cost(COST_TOLERANCE * weight))
        .map_err(|e| CalibrateError::Optimizer(e.to_string()))?;
    let result = Executor::new(problem, solver)
        .configure(|state| state.param(DVector::from_column_slice(u0)).max_iters(max_iterations))
        .run()
        .map_err(|e| CalibrateError::Optimizer(e.to_string()))?;
    let state = result.state();
    let best = state.get_best_param().map_or_else(|| u0.to_vec(), |u| u.as_slice().to_vec());
    let reason =
        state.get_termination_reason().cloned().unwrap_or(TerminationReason::SolverConverged);
    Ok((best, state.get_iter(), reason))
}

/// Evaluate the model at the optimum and assemble the result with standard errors.
fn report(
    objective: &Objective,
    values: &[f64],
    start: &[f64],
    iterations: u64,
) -> Result<FitResult, CalibrateError> {
    let eval = objective.evaluate(values)?;
    let residuals = objective.residuals(&eval.stress);
    let points = residuals.len();
    let sum_squares: f64 = residuals.iter().map(|r| r * r).sum();
    let std_errors = Uncertainty::gauss_newton(&eval.jacobian, &residuals).std_errors;
    let (curves, base) = (objective.curves(), objective.base());
    let bounds = objective
        .fit()
        .iter()
        .zip(values)
        .map(|(param, &value)| {
            let (lower, upper) = param.fit_range(base);
            let scale = bound_scale(*param, (lower, upper), curves);
            bound_state_scaled(value, lower, upper, scale)
        })
        .collect();
    Ok(FitResult {
        material: objective.material(values),
        fit: objective.fit().to_vec(),
        values: values.to_vec(),
        std_errors,
        start: start.to_vec(),
        fitted: eval.stress,
        residuals,
        rms: (sum_squares / points as f64).sqrt(),
        iterations,
        bounds,
    })
}

/// The scale on which a fitted parameter's distance from an end of its range `(lower, upper)`
/// is judged ([`crate::calibrate::stats::bound_state_scaled`]): the stresses y0, y_inf and B
/// against the largest measured stress S, the linear hardening h against S / ε_max (the slope
/// that adds S over the curves' largest strain), η against 1 / ε_max, the Cowper–Symonds D
/// against the fastest curve's strain rate; the dimensionless n, C, p and m against their
/// range's width.
pub fn bound_scale(param: Param, (lower, upper): (f64, f64), curves: &[Curve]) -> f64 {
    let largest = |values: &mut dyn Iterator<Item = f64>| values.fold(0.0_f64, f64::max);
    let stress = largest(&mut curves.iter().flat_map(|c| c.stress.iter().copied()));
    let strain = largest(&mut curves.iter().flat_map(|c| c.strain.iter().copied()));
    let rate = largest(&mut curves.iter().filter_map(|c| c.strain_rate));
    match param {
        Param::YieldStress | Param::SaturationStress | Param::PowerLawModulus => stress,
        Param::LinearHardening => stress / strain,
        Param::HardeningExponent => 1.0 / strain,
        Param::CowperSymondsRate if rate > 0.0 => rate,
        _ => upper - lower,
    }
}

/// The start estimated from the data (the fitted parameters of the result; the rest from
/// `base`). The hardening comes from the reference curve (the slowest, then the coldest):
/// - y0 (A): the stress where the curve crosses the 0.2 % offset line `E (ε − 0.002)`;
/// - Eq. 10: h, y_inf: slope and plastic-strain intercept of a straight line through the last
///   third of the curve against the plastic strain estimate `ε − σ/E`; η: the inverse of the
///   plastic strain at which the curve's distance from that line has fallen to 1/e of its
///   value at yield;
/// - Johnson–Cook: n and B from a straight line through `ln(σ − A)` against `ln(ε − σ/E)`.
///
/// With several curves, C (Johnson–Cook rate) follows from the stress ratio of the fastest
/// and the reference curve at a common strain, m (thermal) from that of the hottest; the
/// stresses of the hardening are then divided by the reference curve's factors. The
/// Cowper–Symonds D and p start from `base`.
pub fn start_estimate(curves: &[Curve], base: &MaterialParams) -> MaterialParams {
    let mut material = base.clone();
    let key = |c: &Curve| (c.strain_rate.unwrap_or(0.0), c.temperature.unwrap_or(0.0));
    let Some(reference) = curves
        .iter()
        .min_by(|a, b| key(a).partial_cmp(&key(b)).unwrap_or(std::cmp::Ordering::Equal))
    else {
        return material;
    };
    hardening_estimate(reference, &mut material);
    let factor = rate_and_thermal_estimate(curves, reference, &mut material);
    let stresses = [
        Param::YieldStress,
        Param::SaturationStress,
        Param::LinearHardening,
        Param::PowerLawModulus,
    ];
    for param in stresses {
        let value = param.get(&material) / factor;
        param.set(&mut material, value);
    }
    material
}

/// The hardening of `material`'s law estimated from `curve` (see [`start_estimate`]).
fn hardening_estimate(curve: &Curve, material: &mut MaterialParams) {
    let e = material.youngs_modulus;
    let (strain, stress) = (&curve.strain, &curve.stress);
    let peak = stress.iter().fold(0.0_f64, |m, s| m.max(*s));
    let yield_index = (0..strain.len()).find(|&i| stress[i] < e * (strain[i] - YIELD_OFFSET));
    let y0 = yield_index.map_or(peak, |i| stress[i]).max(1e-3 * peak);
    let first = yield_index.unwrap_or(0);
    let alpha: Vec<f64> =
        strain.iter().zip(stress).map(|(eps, s)| (eps - s / e).max(0.0)).collect();
    material.yield_stress = y0;
    if material.hardening == HardeningLaw::JohnsonCook {
        let plastic: Vec<usize> =
            (first..strain.len()).filter(|&i| alpha[i] > 0.0 && stress[i] > y0).collect();
        let x: Vec<f64> = plastic.iter().map(|&i| alpha[i].ln()).collect();
        let y: Vec<f64> = plastic.iter().map(|&i| (stress[i] - y0).ln()).collect();
        let (n, ln_b) = line_fit(&x, &y);
        if plastic.len() >= 2 && n > 0.0 && n <= 1.0 && ln_b.is_finite() {
            material.power_law_exponent = n;
            material.power_law_modulus = ln_b.exp();
        }
        return;
    }
    let tail = first.max(strain.len() - strain.len() / 3).min(strain.len().saturating_sub(1))
        ..strain.len();
    let (slope, intercept) = line_fit(&alpha[tail.clone()], &stress[tail.clone()]);
    let h = slope.max(1e-3 * y0);
    let y_inf = intercept.max(0.1 * y0);
    let gap0 = (y0 - y_inf).abs();
    let decayed = (first..strain.len())
        .find(|&i| (stress[i] - y_inf - h * alpha[i]).abs() < gap0 / 1f64.exp());
    let alpha_tail = alpha[tail.start].max(1e-6);
    let eta_alpha = decayed.map_or(alpha_tail / 3.0, |i| alpha[i].max(1e-6));
    material.saturation_stress = y_inf;
    material.linear_hardening = h;
    material.hardening_exponent = (1.0 / eta_alpha).max(1.0);
}

/// C and m of `material`'s laws estimated from the stress ratios of the fastest and the
/// hottest curve to `reference` at a common strain (kept from the base where the data cannot
/// tell them); returns the flow-stress factor `R·Θ` of the reference curve with them.
fn rate_and_thermal_estimate(
    curves: &[Curve],
    reference: &Curve,
    material: &mut MaterialParams,
) -> f64 {
    let ratio = |other: &Curve| {
        let strain = 0.5 * other.strain.last()?.min(*reference.strain.last()?);
        Some(interpolate(other, strain)? / interpolate(reference, strain)?)
    };
    let rate0 = material.reference_strain_rate;
    let log_rate = |c: &Curve| (c.strain_rate.unwrap_or(0.0).max(rate0) / rate0).ln();
    let fastest = curves.iter().max_by(|a, b| log_rate(a).total_cmp(&log_rate(b)));
    if let (RateLaw::JohnsonCook, Some(fast), Some(r)) =
        (material.rate_law, fastest, fastest.and_then(ratio))
    {
        let c = (r - 1.0) / (log_rate(fast) - r * log_rate(reference));
        if c.is_finite() && c > 0.0 && c <= 1.0 {
            material.rate_sensitivity = c;
        }
    }
    // The rate factor with the estimated C (1 without the Johnson–Cook rate law).
    let jc_rate = material.rate_law == RateLaw::JohnsonCook;
    let c = material.rate_sensitivity;
    let rate_factor = |curve: &Curve| if jc_rate { 1.0 + c * log_rate(curve) } else { 1.0 };
    let span = material.melting_temperature - material.reference_temperature;
    let homologous = |c: &Curve| {
        (c.temperature.unwrap_or(material.initial_temperature) - material.reference_temperature)
            / span
    };
    let hottest = curves.iter().max_by(|a, b| homologous(a).total_cmp(&homologous(b)));
    if let (ThermalLaw::JohnsonCook, Some(hot), Some(r)) =
        (material.thermal_law, hottest, hottest.and_then(ratio))
    {
        // The thermal part of the ratio: without the rates' share.
        let r = r * rate_factor(reference) / rate_factor(hot);
        let (t_hot, t_ref) = (homologous(hot), homologous(reference));
        if t_ref <= 0.0 && t_hot > 0.0 && t_hot < 1.0 && r > 0.0 && r < 1.0 {
            material.thermal_softening_exponent = (1.0 - r).ln() / t_hot.ln();
        }
    }
    let mut factor = rate_factor(reference);
    let t_ref = homologous(reference);
    if material.thermal_law == ThermalLaw::JohnsonCook && t_ref > 0.0 && t_ref < 1.0 {
        factor *= 1.0 - t_ref.powf(material.thermal_softening_exponent);
    }
    factor
}

/// The stress of `curve` at `strain` by linear interpolation (`None` outside the curve).
fn interpolate(curve: &Curve, strain: f64) -> Option<f64> {
    let k = curve.strain.windows(2).position(|w| w[0] <= strain && strain <= w[1])?;
    let (x0, x1, y0, y1) =
        (curve.strain[k], curve.strain[k + 1], curve.stress[k], curve.stress[k + 1]);
    Some(y0 + (y1 - y0) * (strain - x0) / (x1 - x0))
}

/// Least-squares straight line `y = slope x + intercept` (slope 0 if x is constant).
fn line_fit(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len().max(1) as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxx: f64 = x.iter().map(|x| (x - mx) * (x - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(x, y)| (x - mx) * (y - my)).sum();
    let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
    (slope, my - slope * mx)
}

/// A cached evaluation: coordinates, cost, gradient.
type Evaluated = (Vec<f64>, f64, Vec<f64>);

/// The objective as an argmin problem; cost and gradient come from one dual-number pass, cached
/// for the line search's paired calls.
struct Problem<'a, 'b> {
    objective: &'b Objective<'a>,
    /// Factor on the cost: keeps the first L-BFGS step (along −gradient) short.
    weight: f64,
    cache: RefCell<Option<Evaluated>>,
}

impl Problem<'_, '_> {
    fn cost_and_gradient(&self, u: &DVector<f64>) -> Result<(f64, Vec<f64>), Error> {
        if let Some((at, cost, gradient)) = self.cache.borrow().as_ref() {
            if at.as_slice() == u.as_slice() {
                return Ok((*cost, gradient.clone()));
            }
        }
        let (cost, gradient) = self.objective.cost_and_gradient(u.as_slice())?;
        let gradient: Vec<f64> = gradient.iter().map(|g| g * self.weight).collect();
        let cost = cost * self.weight;
        *self.cache.borrow_mut() = Some((u.as_slice().to_vec(), cost, gradient.clone()));
        Ok((cost, gradient))
    }
}

impl CostFunction for Problem<'_, '_> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, u: &Self::Param) -> Result<f64, Error> {
        Ok(self.cost_and_gradient(u)?.0)
    }
}

impl Gradient for Problem<'_, '_> {
    type Param = DVector<f64>;
    type Gradient = DVector<f64>;
    fn gradient(&self, u: &Self::Param) -> Result<DVector<f64>, Error> {
        Ok(DVector::from_vec(self.cost_and_gradient(u)?.1))
    }
}
