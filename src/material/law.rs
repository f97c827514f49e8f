//! The complete law in principal space (elasticity, hardening, rate and thermal factors) and
//! the state a stress update starts from and ends in; [`super::principal`] holds the return.

use super::{Elasticity, Hardening, RateFactor, ThermalSoftening};
use num_dual::DualNum;

/// Elasticity plus optional hardening: the complete law in principal space.
/// `hardening: None` is the purely elastic law; `rate` and `thermal` `None` (with any
/// `heating`) is the paper's rate-independent, isothermal law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipalLaw<T> {
    /// Elastic law and Lamé parameters.
    pub elasticity: Elasticity<T>,
    /// J2 plasticity with this hardening (Eq. 9, 10); `None` = purely elastic.
    pub hardening: Option<Hardening<T>>,
    /// Strain-rate factor on the flow stress; `None` = rate-independent (the paper).
    pub rate: Option<RateFactor<T>>,
    /// Thermal softening of the flow stress; `None` = no softening (the paper).
    pub thermal: Option<ThermalSoftening<T>>,
    /// Adiabatic heating `β / (ρ c_p)` in K/Pa: the temperature rise per unit plastic work
    /// per unit volume (Taylor–Quinney β, reference density ρ, specific heat c_p).
    pub heating: f64,
}

impl<T: DualNum<f64> + Copy> PrincipalLaw<T> {
    /// The real parts of every parameter.
    pub fn re(&self) -> PrincipalLaw<f64> {
        let e = &self.elasticity;
        PrincipalLaw {
            elasticity: Elasticity { law: e.law, lambda: e.lambda.re(), mu: e.mu.re() },
            hardening: self.hardening.as_ref().map(Hardening::re),
            rate: self.rate.as_ref().map(RateFactor::re),
            thermal: self.thermal.as_ref().map(ThermalSoftening::re),
            heating: self.heating,
        }
    }
}

impl PrincipalLaw<f64> {
    /// The same law with every parameter lifted to the scalar type `T` (as constants); set the
    /// fields you differentiate for afterwards.
    pub fn lift<T: DualNum<f64> + Copy>(&self) -> PrincipalLaw<T> {
        PrincipalLaw {
            elasticity: self.elasticity.lift(),
            hardening: self.hardening.as_ref().map(Hardening::lift),
            rate: self.rate.as_ref().map(RateFactor::lift),
            thermal: self.thermal.as_ref().map(ThermalSoftening::lift),
            heating: self.heating,
        }
    }
}

/// The internal variables a stress update starts from (besides the elastic strain).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct History<T> {
    /// Accumulated plastic arc length `α_n` (Eq. 10), dimensionless.
    pub alpha: T,
    /// Temperature `T_n`, K.
    pub temperature: T,
    /// The plastic strain rate `Δα/Δt` of the previous step, 1/s (0: elastic or unknown).
    /// Only where a rate-dependent return starts its Newton (a warm start: in an explicit run
    /// consecutive steps have nearly the same rate); the converged answer does not depend on it.
    pub rate: f64,
}

/// What a step's flow stress starts from ([`PrincipalLaw::step_start`]), evaluated once per
/// update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepStart<T> {
    /// The thermal factor `Θ(T_n)` (1 without thermal softening).
    pub softening: T,
    /// `(y(α_n), y'(α_n))` of the hardening, Pa, before the thermal factor; `None` for the
    /// elastic law.
    pub hardening: Option<(T, T)>,
    /// `exp(−eta·α_n)` of Eq. 10 ([`Hardening::decay`]; 1 for other hardening or none).
    pub decay: T,
}

/// The state after a principal-space stress update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipalState<T> {
    /// Principal elastic log strains `ε_i = ½ ln b_e,i` after the step.
    pub eps: [T; 3],
    /// The principal values `b_e,i = exp(2ε_i)` of the elastic left Cauchy–Green tensor after
    /// the step (computed with the final stress, so free here).
    pub stretches: [T; 3],
    /// Principal Kirchhoff stresses `τ_i` after the step, Pa.
    pub tau: [T; 3],
    /// Accumulated plastic arc length `α_{n+1}` after the step.
    pub alpha: T,
    /// Plastic increment `Δα ≥ 0` of this step (0 for an elastic step).
    pub delta_alpha: T,
    /// Temperature `T_{n+1} = T_n + (β / ρ c_p)·q·Δα` after the step (adiabatic heating), K.
    pub temperature: T,
    /// Local Newton iterations spent (0 for an elastic step).
    pub iterations: usize,
}
