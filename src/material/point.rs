//! Homogeneous material-point driver: the uniaxial-stress compression response.
//!
//! The point is stretched by `λ_a = 1 − strain_eng` along axis 1 (compression positive) and by an
//! unknown lateral stretch `λ_l` along axes 2 and 3, with principal axes fixed. For each axial
//! strain the driver solves `τ_2(λ_l) = 0` (lateral stresses vanish) by Newton on `ln λ_l` with
//! the consistent tangent, each iterate running the generic principal-space update
//! [`PrincipalLaw::update`] — the routine [`super::J2Plasticity`] runs in the MPM solver —
//! starting from the state of the previous strain.
//!
//! A rate- or temperature-dependent law is driven at a constant true strain rate
//! ([`UniaxialLoading`]): each interval between the requested strains is split into substeps
//! of at most [`MAX_SUBSTEP_STRAIN`] true strain, each of duration `Δε / ε̇`, so that the curve
//! barely depends on the spacing of the requested strains. For the rate-independent,
//! isothermal law (the paper's) the path is exact in one step, and the temperature is the exact
//! plastic work `β ∫ y(α) dα / (ρ c_p)` along it.

use super::{
    von_mises_flow, History, MaterialError, PrincipalLaw, PrincipalState, TABLE1_TEMPERATURE_K,
};
use num_dual::DualNum;

/// Newton on the lateral stretch stops when `|τ_lateral| / 3μ` is below this.
const LATERAL_TOLERANCE: f64 = 1e-12;
/// ... or when the Newton update of `ln λ_l` is below this (round-off floor).
const LATERAL_STAGNATION: f64 = 1e-15;
/// Bound on the lateral Newton iterations per strain.
const LATERAL_MAX_ITERATIONS: usize = 50;
/// Largest axial true-strain increment of one substep of a rate- or temperature-dependent law.
pub const MAX_SUBSTEP_STRAIN: f64 = 1e-4;

/// Column names of [`UniaxialPoint::values`], in order, units in the names.
pub const CURVE_COLUMNS: [&str; 6] = [
    "strain_eng",
    "stress_eng_Pa",
    "strain_true",
    "stress_true_Pa",
    "plastic_strain",
    "temperature_K",
];

/// Which axial strain a constant strain rate refers to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RateMeasure {
    /// The true (logarithmic) strain: `|d ln λ_a / dt|` is constant (a servo-hydraulic test
    /// at constant true rate; `curve --strain-rate`).
    #[default]
    True,
    /// The engineering strain: `|dλ_a / dt|` is constant (a plane at constant velocity, as
    /// the SHPB model's incident surface).
    Engineering,
}

/// How the uniaxial driver loads the point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniaxialLoading {
    /// Constant axial strain rate in the measure `rate_measure`, 1/s (> 0); `None` for a
    /// rate-independent law (a rate-dependent law refuses to run without one).
    pub strain_rate: Option<f64>,
    /// Which strain `strain_rate` refers to.
    pub rate_measure: RateMeasure,
    /// Temperature at zero strain, K.
    pub initial_temperature: f64,
}

impl Default for UniaxialLoading {
    /// No strain rate, at the temperature of Table 1.
    fn default() -> Self {
        Self {
            strain_rate: None,
            rate_measure: RateMeasure::True,
            initial_temperature: TABLE1_TEMPERATURE_K,
        }
    }
}

/// One point of the uniaxial-stress compression curve (compression positive), in SI units (each
/// field says its unit; the columns of [`CURVE_COLUMNS`] spell them in their names).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniaxialPoint<T> {
    /// Axial engineering strain `1 − λ_a`, dimensionless.
    pub strain_eng: f64,
    /// Axial engineering (nominal) stress `−τ_1 / λ_a` = force / initial area, Pa.
    pub stress_eng: T,
    /// Axial true (logarithmic) strain `−ln λ_a`, dimensionless.
    pub strain_true: f64,
    /// Axial true (Cauchy) stress `−τ_1 / J`, Pa.
    pub stress_true: T,
    /// Accumulated plastic arc length `α` (Eq. 10), dimensionless.
    pub plastic_strain: T,
    /// Lateral stretch `λ_l` that makes the lateral stresses vanish, dimensionless.
    pub lateral_stretch: T,
    /// Von Mises value of the Kirchhoff stress `√(3/2)|dev τ|` (Eq. 9), Pa.
    pub von_mises: T,
    /// Temperature after adiabatic heating, K.
    pub temperature: T,
}

impl UniaxialPoint<f64> {
    /// The values in the order of [`CURVE_COLUMNS`].
    pub fn values(&self) -> [f64; 6] {
        [
            self.strain_eng,
            self.stress_eng,
            self.strain_true,
            self.stress_true,
            self.plastic_strain,
            self.temperature,
        ]
    }
}

/// History of the driven point between strains.
struct DriverState<T> {
    ln_axial: f64,
    ln_lateral: T,
    eps: [T; 3],
    history: History<T>,
    /// Principal Kirchhoff stresses now, Pa.
    tau: [T; 3],
    /// Last ratio `−Δln λ_l / Δln λ_a`, the initial guess for the next strain.
    poisson_guess: f64,
}

/// The uniaxial-stress compression curve of `law` at the axial engineering strains
/// `strains_eng` (compression positive, each finite and `< 1`; any order, each point continues
/// from the previous one, starting from the virgin state at zero strain), loaded as `loading`
/// says (strain rate and initial temperature).
///
/// Generic over the scalar `T`: with `f64` it is the plain curve; with `num_dual` dual numbers
/// in `law` (e.g. `Dual64::from_re(y0).derivative()` as `hardening.y0`, the rest from
/// [`PrincipalLaw::lift`]) every `T` output carries its exact derivative with respect to the
/// marked parameters, through the same return map the solver runs. The coaxial path is exact
/// for the exponential map, so the result does not depend on the spacing of `strains_eng`.
///
/// Several parameters at once: use `num_dual::DualSVec64<N>` and `.derivative(i)` for the
/// i-th marked parameter, e.g. all four hardening parameters:
///
/// ```
/// use num_dual::DualSVec64;
/// use shpb_study::material::{uniaxial_curve, Hardening, MaterialParams, PrincipalLaw, UniaxialLoading};
///
/// let law = MaterialParams::default().principal_law()?;
/// let h = law.hardening.expect("plasticity is on by default");
/// let var = |x: f64, i: usize| DualSVec64::<4>::from_re(x).derivative(i);
/// let Some(Hardening::Eq10 { y0, y_inf, h, eta }) = law.hardening else { unreachable!() };
/// let dual = PrincipalLaw {
///     hardening: Some(Hardening::Eq10 { y0: var(y0, 0), y_inf: var(y_inf, 1), h: var(h, 2), eta: var(eta, 3) }),
///     ..law.lift()
/// };
/// let curve = uniaxial_curve(&dual, &[0.0, 0.01, 0.02], &UniaxialLoading::default())?;
/// let sigma = curve[2].stress_true; // σ_true at 2 % engineering strain
/// let grad = sigma.eps.unwrap_generic(nalgebra::U4, nalgebra::U1); // ∂σ/∂(y0, y_inf, h, eta)
/// assert!(sigma.re > y0 && grad[0] > 0.0 && grad[1] > 0.0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// Errors: [`MaterialError::InvalidStrain`] for a strain that is not finite or not below 1,
/// [`MaterialError::InvalidStrainRate`] for a rate-dependent law without a positive finite
/// strain rate, [`MaterialError::NoConvergence`] if the local return or the lateral Newton
/// fails, [`MaterialError::Melted`] if the point heats up to its melting temperature,
/// [`MaterialError::TooManyPoints`] for more than [`crate::limits::MAX_CURVE_POINTS`] strains.
pub fn uniaxial_curve<T: DualNum<f64> + Copy>(
    law: &PrincipalLaw<T>,
    strains_eng: &[f64],
    loading: &UniaxialLoading,
) -> Result<Vec<UniaxialPoint<T>>, MaterialError> {
    let limit = crate::limits::MAX_CURVE_POINTS;
    if strains_eng.len() > limit {
        return Err(MaterialError::TooManyPoints { points: strains_eng.len(), limit });
    }
    let rate = loading.strain_rate;
    if law.rate.is_some() && !rate.is_some_and(|r| r > 0.0 && r.is_finite()) {
        return Err(MaterialError::InvalidStrainRate { rate });
    }
    let (lambda, mu) = (law.elasticity.lambda.re(), law.elasticity.mu.re());
    let zero = T::from(0.0);
    let mut state = DriverState {
        ln_axial: 0.0,
        ln_lateral: zero,
        eps: [zero; 3],
        history: History {
            alpha: zero,
            temperature: T::from(loading.initial_temperature),
            rate: 0.0,
        },
        tau: [zero; 3],
        poisson_guess: lambda / (2.0 * (lambda + mu)),
    };
    let rate = (rate.unwrap_or(f64::INFINITY), loading.rate_measure);
    strains_eng.iter().map(|&strain| step(law, &mut state, strain, rate)).collect()
}

/// Advance `state` to the axial engineering strain `strain` at the strain rate `rate` (1/s,
/// in its measure; unused by a rate-independent law) and report the point.
fn step<T: DualNum<f64> + Copy>(
    law: &PrincipalLaw<T>,
    state: &mut DriverState<T>,
    strain: f64,
    (rate, measure): (f64, RateMeasure),
) -> Result<UniaxialPoint<T>, MaterialError> {
    if !(strain.is_finite() && strain < 1.0) {
        return Err(MaterialError::InvalidStrain { strain });
    }
    let ln_axial = (1.0 - strain).ln();
    let from = state.ln_axial;
    let substeps = if law.is_rate_independent_isothermal() {
        1
    } else if ln_axial == from {
        // No strain in no time: nothing changes.
        0
    } else {
        ((ln_axial - from).abs() / MAX_SUBSTEP_STRAIN).ceil() as usize
    };
    for k in 1..=substeps {
        let to = if k == substeps {
            ln_axial
        } else {
            from + (ln_axial - from) * (k as f64 / substeps as f64)
        };
        let strain_increment = match measure {
            RateMeasure::True => (to - state.ln_axial).abs(),
            RateMeasure::Engineering => (to.exp() - state.ln_axial.exp()).abs(),
        };
        advance(law, state, to, strain_increment / rate)?;
    }
    let h = &state.history;
    Ok(point(strain, ln_axial, state.ln_lateral, &state.tau, h.alpha, h.temperature))
}

/// Advance `state` to the axial log stretch `ln_axial` over `dt` seconds: Newton on the lateral
/// log stretch until the lateral stress vanishes.
fn advance<T: DualNum<f64> + Copy>(
    law: &PrincipalLaw<T>,
    state: &mut DriverState<T>,
    ln_axial: f64,
    dt: f64,
) -> Result<(), MaterialError> {
    let d_axial = ln_axial - state.ln_axial;
    let scale = (law.elasticity.mu * 3.0).recip();
    let mut x = T::from(state.ln_lateral.re() - state.poisson_guess * d_axial);
    let mut polish = T::NDERIV > 0;
    let mut last_residual = f64::INFINITY;
    for _ in 0..LATERAL_MAX_ITERATIONS {
        let d_lateral = x - state.ln_lateral;
        let trial = [state.eps[0] + d_axial, state.eps[1] + d_lateral, state.eps[2] + d_lateral];
        let out = law.update(&trial, state.history, dt)?;
        let residual = out.tau[1] * scale;
        let tangent = law.tangent(&out, &state.history, dt)?;
        let slope = (tangent[1][1] + tangent[1][2]) * scale;
        let delta = residual / slope;
        let converged =
            residual.re().abs() < LATERAL_TOLERANCE || delta.re().abs() < LATERAL_STAGNATION;
        if converged && !polish {
            if d_axial != 0.0 {
                state.poisson_guess = -(x.re() - state.ln_lateral.re()) / d_axial;
            }
            let mut out = out;
            if let (true, Some(h)) = (law.is_rate_independent_isothermal(), &law.hardening) {
                // On the yield surface q = y(α): the heat is the exact work ∫ y dα, whatever
                // the spacing of the strains (the return's βqΔα is its backward-Euler sum).
                let work = h.work(state.history.alpha, out.alpha);
                out.temperature = state.history.temperature + work * law.heating;
            }
            // The warm start of the next substep's return (only a rate factor needs one).
            let rate = if law.rate.is_some() { out.delta_alpha.re() / dt } else { 0.0 };
            accept(state, ln_axial, x, &out, rate);
            return Ok(());
        }
        polish &= !converged;
        last_residual = residual.re().abs();
        x -= delta;
    }
    Err(MaterialError::NoConvergence {
        iterations: LATERAL_MAX_ITERATIONS,
        residual: last_residual,
    })
}

/// Take the converged state at the axial log stretch `ln_axial`, lateral `ln_lateral`, reached
/// at the plastic strain rate `rate` (1/s).
fn accept<T: Copy>(
    state: &mut DriverState<T>,
    ln_axial: f64,
    ln_lateral: T,
    out: &PrincipalState<T>,
    rate: f64,
) {
    state.ln_axial = ln_axial;
    state.ln_lateral = ln_lateral;
    state.eps = out.eps;
    state.history = History { alpha: out.alpha, temperature: out.temperature, rate };
    state.tau = out.tau;
}

/// The reported quantities of a converged state (compression positive).
fn point<T: DualNum<f64> + Copy>(
    strain: f64,
    ln_axial: f64,
    ln_lateral: T,
    tau: &[T; 3],
    alpha: T,
    temperature: T,
) -> UniaxialPoint<T> {
    let axial_stretch = 1.0 - strain;
    let j = (ln_lateral * 2.0 + ln_axial).exp();
    UniaxialPoint {
        strain_eng: strain,
        stress_eng: -tau[0] / axial_stretch,
        strain_true: -ln_axial,
        stress_true: -tau[0] / j,
        plastic_strain: alpha,
        lateral_stretch: ln_lateral.exp(),
        von_mises: von_mises_flow(tau).0,
        temperature,
    }
}
