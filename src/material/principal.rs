//! The exponential-map return of finite J2 plasticity in principal logarithmic space (Eq.
//! 9–13), for the law of [`super::law`] with the elastic laws of [`super::elasticity`].
//!
//! With the spectral decomposition `b_e = Σ b_i v_i⊗v_i` and the principal elastic logarithmic
//! strains `ε_i = ½ ln b_i`, the exponential map of Eq. 13 reads, in the eigenbasis of the trial
//! state,
//!
//! `ε = ε_trial − Δα·√(3/2)·n(τ(ε))`, with `n = dev τ / |dev τ|` and
//! `φ = √(3/2)|dev τ| − y(α_n + Δα) = 0` (Eq. 9, 10).
//!
//! The flow stress `Y = y(α)·R(α̇)·Θ(T)` of [`super::hardening`] takes the place of `y(α)`:
//! beyond the paper, the rate factor `R` sees the plastic strain rate of the step, `α̇ = Δα/Δt`,
//! with Δα the unknown of the local Newton (consistent, not lagged; it starts from a scalar
//! radial pre-solve that begins at the previous step's plastic rate, [`History::rate`]); the
//! thermal factor `Θ` sees the temperature at the start of the step (an isothermal split, as
//! explicit codes do: over one step the temperature changes by `β q Δα / (ρ c_p)`, about 1e-3 K
//! in the SHPB model), and the point heats up by that amount after the return. Without either factor the
//! return is the paper's, operation for operation.
//!
//! Everything here is generic over the scalar `T` (`f64` in the solver, `num_dual` dual
//! numbers in the calibration), so the parameter gradients the calibration sees are those of the
//! very routine the solver runs. Nothing allocates.

use super::elasticity::{flow_stiffness, von_mises_flow, PrincipalStress, Stretched};
use super::law::{History, PrincipalLaw, PrincipalState, StepStart};
use super::solve4::solve4;
use super::{Hardening, MaterialError, RateFactor};
use num_dual::DualNum;

/// The local Newton stops when the scaled residual norm (strain units) is below this.
const RETURN_TOLERANCE: f64 = 1e-13;
/// Bound on the local Newton iterations.
const RETURN_MAX_ITERATIONS: usize = 30;
/// Bound on step halvings in one Newton iteration (a safeguard; quadratic steps need none).
const MAX_HALVINGS: usize = 8;
/// The scalar radial pre-solve (the start of a rate-dependent return) stops when its bracket is
/// this narrow relative to Δα.
const GUESS_TOLERANCE: f64 = 1e-6;
/// ... or when its last Newton step changed `ln Δα` by less than this: the error left is about
/// the square of the step (the pre-solve's Newton is quadratic), below [`GUESS_TOLERANCE`].
const GUESS_STEP: f64 = 1e-3;
/// Bound on the iterations of the scalar radial pre-solve.
const GUESS_MAX_ITERATIONS: usize = 60;

/// The flow stress at the end of a step and its derivative, for the local Newton.
struct Flow<T> {
    /// `Y = y(α_n + Δα)·R(Δα/Δt)·Θ(T_n)`, Pa.
    stress: T,
    /// `∂Y/∂Δα`, Pa.
    d_delta_alpha: T,
}

/// Unknowns `(ε_1, ε_2, ε_3, Δα)` (or `ln Δα`, see [`Step`]) of the local Newton, with
/// residual and Jacobian there.
struct LocalSystem<T> {
    x: [T; 4],
    /// The plastic increment `Δα` at `x`.
    delta_alpha: T,
    stress: PrincipalStress<T>,
    /// Von Mises stress of `stress`, Pa.
    q: T,
    /// Flow direction `m = ∂q/∂τ` at `x`.
    m: [T; 3],
    /// `∂Y/∂Δα` of the flow stress at `x`, Pa.
    d_flow: T,
    residual: [T; 4],
    norm: f64,
}

/// What the flow stress of a step depends on besides Δα: the hardening, the history, the
/// thermal factor and `1/Δt`.
struct Frozen<'a, T> {
    hardening: &'a Hardening<T>,
    start: &'a History<T>,
    /// The thermal factor `Θ(T_n)` (1 without thermal softening).
    softening: T,
    /// `1/Δt` in 1/s (0 without a rate factor).
    inv_dt: f64,
}

/// What one return is solved for: the trial strains, the history, the hardening, `1/Δt`.
struct Step<'a, T> {
    /// The trial strains `ε_trial` and their stretches `exp(2 ε_trial)`.
    trial: Stretched<T>,
    start: &'a History<T>,
    hardening: &'a Hardening<T>,
    /// [`Hardening::decay`] at `α_n`.
    decay: T,
    /// The thermal factor `Θ(T_n)` (1 without thermal softening).
    softening: T,
    /// `1/Δt` in 1/s (0 without a rate factor).
    inv_dt: f64,
    /// `Some(offset)`: the fourth unknown is `ln Δα` instead of `Δα` (with a rate factor: the
    /// rate factors are smooth in the log of the rate, so the Newton stays quadratic from a
    /// wide start), and the factor is evaluated from it with this offset
    /// ([`RateFactor::log_offset`], no logarithm or power per iterate).
    log_offset: Option<T>,
}

impl<T: DualNum<f64> + Copy> PrincipalLaw<T> {
    /// Stress update for the trial principal elastic log strains `eps_trial` over a step of
    /// `dt` seconds from the history `start`: elastic predictor, and if `φ_trial > 0` the
    /// exponential-map return (Eq. 13) by a local Newton on `(ε_1, ε_2, ε_3, Δα)` with the
    /// analytic Jacobian. `dt` matters only with a rate factor (then it must be positive).
    /// Errors: [`MaterialError::NoConvergence`] if the Newton fails,
    /// [`MaterialError::InvalidTimeStep`] for a rate law without a positive `dt`,
    /// [`MaterialError::Melted`] when the thermal factor's melting temperature is reached.
    pub fn update(
        &self,
        eps_trial: &[T; 3],
        start: History<T>,
        dt: f64,
    ) -> Result<PrincipalState<T>, MaterialError> {
        self.update_traced(eps_trial, start, dt, None)
    }

    /// The thermal factor `Θ(T_n)` of a step from `start` (1 without thermal softening).
    pub fn softening(&self, start: &History<T>) -> T {
        self.thermal.as_ref().map_or(T::from(1.0), |t| t.value_and_slope(start.temperature).0)
    }

    /// What the step's flow stress starts from, evaluated once: `Θ(T_n)` and the hardening's
    /// `y(α_n)`, `y'(α_n)` (one exponential for Eq. 10, where the elastic check and the radial
    /// start each took one).
    pub fn step_start(&self, start: &History<T>) -> StepStart<T> {
        let decay = self.hardening.as_ref().map_or(T::from(1.0), |h| h.decay(start.alpha));
        StepStart {
            softening: self.softening(start),
            hardening: self.hardening.as_ref().map(|h| h.value_and_slope_with(start.alpha, decay)),
            decay,
        }
    }

    /// The flow stress before any plastic flow in the step, `y(α_n)·Θ(T_n)` (the rate factor is
    /// 1 at zero rate), Pa, from [`PrincipalLaw::step_start`]: the elastic limit of the step;
    /// `None` for the elastic law.
    pub fn yield_limit(&self, at: &StepStart<T>) -> Option<T> {
        at.hardening.map(|(y, _)| self.softened(y, at.softening))
    }

    /// `value·Θ` with a thermal factor, else `value` (the paper's law, operation for operation).
    fn softened(&self, value: T, softening: T) -> T {
        if self.thermal.is_some() {
            value * softening
        } else {
            value
        }
    }

    /// As [`PrincipalLaw::update`], and push the scaled residual norm of every local Newton
    /// iterate onto `trace` (to inspect the convergence rate).
    pub fn update_traced(
        &self,
        eps_trial: &[T; 3],
        start: History<T>,
        dt: f64,
        trace: Option<&mut Vec<f64>>,
    ) -> Result<PrincipalState<T>, MaterialError> {
        let trial = self.elasticity.principal_stress(eps_trial);
        self.update_softened(eps_trial, trial, start, dt, self.step_start(&start), trace)
    }

    /// As [`PrincipalLaw::update_traced`] with the trial stress `trial` at `eps_trial` and the
    /// flow stress at the start `at` given ([`super::Elasticity::principal_stress`] or
    /// [`super::Elasticity::principal_stress_stretched`], [`PrincipalLaw::step_start`]: for a caller
    /// that had them before).
    pub fn update_softened(
        &self,
        eps_trial: &[T; 3],
        trial: PrincipalStress<T>,
        start: History<T>,
        dt: f64,
        at: StepStart<T>,
        mut trace: Option<&mut Vec<f64>>,
    ) -> Result<PrincipalState<T>, MaterialError> {
        let elastic = PrincipalState {
            eps: *eps_trial,
            stretches: trial.stretches,
            tau: trial.tau,
            alpha: start.alpha,
            delta_alpha: T::from(0.0),
            temperature: start.temperature,
            iterations: 0,
        };
        let Some(hardening) = self.hardening.as_ref() else { return Ok(elastic) };
        self.check_step(&start, dt)?;
        let softening = at.softening;
        let (y_start, slope_start) =
            at.hardening.unwrap_or_else(|| hardening.value_and_slope(start.alpha));
        let inv_dt = if self.rate.is_some() { dt.recip() } else { 0.0 };
        let (q_trial, m_trial) = von_mises_flow(&trial.tau);
        let phi_trial = q_trial - self.softened(y_start, softening);
        if phi_trial.re() <= 0.0 {
            return Ok(elastic);
        }
        // The trial state's stiffness along the flow, m·D·m (3μ for Hencky): the radial guess
        // with it is first-order exact, so the local Newton converges in one iteration where
        // 3μ left it two (Neo-Hooke stiffens with the stretch); for a step so large that the
        // Newton fails from there, it starts again from 3μ (the guess it had before).
        let mdm = flow_stiffness(&m_trial, &trial.moduli);
        let log_offset = self.rate.as_ref().map(|r| r.log_offset(inv_dt));
        let step = Step {
            trial: Stretched { eps: *eps_trial, stretches: trial.stretches },
            start: &start,
            hardening,
            decay: at.decay,
            softening,
            inv_dt,
            log_offset,
        };
        let radial = |stiffness: T| {
            let slope = self.softened(slope_start, softening);
            let guess = phi_trial / (stiffness + slope);
            start_point(eps_trial, &m_trial, guess, guess)
        };
        let Some(offset) = log_offset else {
            return self
                .newton(radial(mdm), &step, trace.as_deref_mut())
                .or_else(|_| self.newton(radial(self.elasticity.mu * 3.0), &step, trace));
        };
        // The start Δα and the fourth unknown there, ln Δα, with a rate factor.
        let frozen = Frozen { hardening, start: &start, softening, inv_dt };
        let (g, ln_g) = self.radial_guess(&frozen, mdm.re(), phi_trial, offset.re());
        self.newton(start_point(eps_trial, &m_trial, T::from(g), T::from(ln_g)), &step, trace)
    }

    /// The local Newton of the return from `x0` (with the residual of every iterate pushed onto
    /// `trace`).
    fn newton(
        &self,
        x0: [T; 4],
        step: &Step<T>,
        mut trace: Option<&mut Vec<f64>>,
    ) -> Result<PrincipalState<T>, MaterialError> {
        let mut sys = self.local_system(x0, step, &step.trial);
        // With dual numbers one Newton step past convergence makes the derivatives exact.
        let mut polish = T::NDERIV > 0;
        for iteration in 1..=RETURN_MAX_ITERATIONS {
            if let Some(t) = trace.as_deref_mut() {
                t.push(sys.norm);
            }
            if sys.norm < RETURN_TOLERANCE && !polish {
                return self.converged(&sys, step.start, iteration - 1);
            }
            polish &= sys.norm >= RETURN_TOLERANCE;
            let residual = sys.norm;
            sys = self
                .newton_step(&sys, step)
                .ok_or(MaterialError::NoConvergence { iterations: iteration, residual })?;
        }
        Err(MaterialError::NoConvergence { iterations: RETURN_MAX_ITERATIONS, residual: sys.norm })
    }

    /// The state of a converged return, with the adiabatic temperature rise; an error if it
    /// reaches the melting temperature of the thermal factor.
    fn converged(
        &self,
        sys: &LocalSystem<T>,
        start: &History<T>,
        iterations: usize,
    ) -> Result<PrincipalState<T>, MaterialError> {
        let delta_alpha = sys.delta_alpha;
        let temperature = start.temperature + sys.q * delta_alpha * self.heating;
        if let Some(thermal) = &self.thermal {
            if temperature.re() >= thermal.melting_temperature {
                return Err(MaterialError::Melted {
                    temperature: temperature.re(),
                    melting: thermal.melting_temperature,
                });
            }
        }
        Ok(PrincipalState {
            eps: [sys.x[0], sys.x[1], sys.x[2]],
            stretches: sys.stress.stretches,
            tau: sys.stress.tau,
            alpha: start.alpha + delta_alpha,
            delta_alpha,
            temperature,
            iterations,
        })
    }

    /// True without rate and thermal factors: the paper's law.
    pub fn is_rate_independent_isothermal(&self) -> bool {
        self.rate.is_none() && self.thermal.is_none()
    }

    /// A rate factor needs a positive finite step; a thermal factor a start below melting.
    fn check_step(&self, start: &History<T>, dt: f64) -> Result<(), MaterialError> {
        if self.rate.is_some() && !(dt > 0.0 && dt.is_finite()) {
            return Err(MaterialError::InvalidTimeStep { dt });
        }
        let temperature = start.temperature.re();
        match &self.thermal {
            Some(t) if temperature >= t.melting_temperature || temperature.is_nan() => {
                Err(MaterialError::Melted {
                    temperature: start.temperature.re(),
                    melting: t.melting_temperature,
                })
            }
            _ => Ok(()),
        }
    }

    /// The flow stress after a plastic increment `da` (`x4` the fourth unknown, `ln da` with a
    /// log offset) of `step`, and its derivative by `da`. Without rate and thermal factors it
    /// is Eq. 10 and its slope, exactly.
    fn flow(&self, step: &Step<T>, da: T, x4: T) -> Flow<T> {
        let (y, slope) = step.hardening.value_and_slope_after(step.start.alpha, step.decay, da);
        if self.is_rate_independent_isothermal() {
            return Flow { stress: y, d_delta_alpha: slope };
        }
        // dR/dΔα: from the slope in the rate, or from the slope in ln Δα divided by Δα.
        let (r, dr) = match (&self.rate, step.log_offset) {
            (Some(rate), Some(offset)) => {
                let (r, dr_log) = rate.value_and_log_slope(x4, offset);
                (r, dr_log / da)
            }
            (Some(rate), None) => {
                let (r, dr) = rate.value_and_slope(da * step.inv_dt);
                (r, dr * step.inv_dt)
            }
            (None, _) => (T::from(1.0), T::from(0.0)),
        };
        let softening = step.softening;
        Flow { stress: y * r * softening, d_delta_alpha: (slope * r + y * dr) * softening }
    }

    /// Start of a rate-dependent return: `(Δα, ln Δα)` of the radial return with the hardening
    /// linearised at the start of the step, `f(g) = φ_trial − m·D·m g − Θ[(y + y' g)·R(g/Δt) −
    /// y] = 0` (`mdm` = m·D·m = `∂q/∂ε` along the flow direction at the trial state, 3μ for Hencky;
    /// `y`, `y'`, `Θ` at `α_n`, `T_n`; `offset` = [`RateFactor::log_offset`]). Newton in `ln g`
    /// (the rate factors are smooth in the log of the rate), safeguarded by a bracket `(0, hi]`.
    /// It starts from the previous step's rate, `g = α̇_n Δt`, when that lies below `φ_trial /
    /// (m·D·m + y'Θ)` (above the root; a warm start, one or two iterations); else from the
    /// smaller of that and `Δt R⁻¹(1 + φ_trial/(yΘ))` (also above the root). On the real parts
    /// only: the local Newton that follows solves the full return and makes the derivatives
    /// exact.
    fn radial_guess(&self, frozen: &Frozen<T>, mdm: f64, phi_trial: T, offset: f64) -> (f64, f64) {
        let Some(rate) = self.rate.as_ref().map(RateFactor::re) else {
            return (0.0, f64::NEG_INFINITY);
        };
        let (y, slope) = frozen.hardening.re().value_and_slope(frozen.start.alpha.re());
        let (phi, theta, inv_dt) = (phi_trial.re(), frozen.softening.re(), frozen.inv_dt);
        let (slope, y) = ((slope * theta).max(0.0), y * theta);
        let mut hi = phi / (mdm + slope);
        let warm = frozen.start.rate / inv_dt;
        let mut g = if warm > 0.0 && warm < hi {
            warm
        } else {
            hi = hi.min(rate.inverse(1.0 + phi / y) / inv_dt);
            hi
        };
        let (mut lo, mut ln_g) = (0.0, g.ln());
        for _ in 0..GUESS_MAX_ITERATIONS {
            let (r, dr_log) = rate.value_and_log_slope(ln_g, offset);
            let f = phi - mdm * g - (y + slope * g) * r + y;
            if f > 0.0 {
                lo = g;
            } else {
                hi = g;
            }
            // df/d(ln g) = −g (m·D·m + y'Θ R) − (y + y' g)Θ dR/d(ln g).
            let step = (f / (g * (mdm + slope * r) + (y + slope * g) * dr_log)).min(30.0);
            let next = g * step.exp();
            // (At a bracket end is allowed: below α̇0 the Johnson–Cook problem is linear and
            // its start `hi` is the root.)
            let newton = next >= lo && next <= hi;
            let (next, ln_next) = if newton {
                (next, ln_g + step)
            } else {
                let mid = 0.5 * (lo + hi);
                (mid, mid.ln())
            };
            let done = (newton && step.abs() <= GUESS_STEP)
                || (next - g).abs() <= GUESS_TOLERANCE * g
                || hi - lo <= GUESS_TOLERANCE * hi;
            (g, ln_g) = (next, ln_next);
            if done {
                break;
            }
        }
        (g, ln_g)
    }

    /// Consistent tangent `∂τ_i/∂ε_trial,j` (Pa) of a converged update `state` that started
    /// from `start` over a step of `dt` seconds: the elastic moduli for an elastic step, else
    /// `D·(∂ε/∂ε_trial)` from the local Jacobian.
    pub fn tangent(
        &self,
        state: &PrincipalState<T>,
        start: &History<T>,
        dt: f64,
    ) -> Result<[[T; 3]; 3], MaterialError> {
        let softening = self.softening(start);
        let hardening = match self.hardening.as_ref() {
            Some(h) if state.delta_alpha.re() > 0.0 => h,
            _ => return Ok(self.elasticity.principal_stress(&state.eps).moduli),
        };
        let x = [state.eps[0], state.eps[1], state.eps[2], state.delta_alpha];
        let inv_dt = if self.rate.is_some() { dt.recip() } else { 0.0 };
        // The Jacobian does not depend on ε_trial; any value serves (∂R/∂ε_trial = −I).
        let here = Stretched { eps: state.eps, stretches: state.stretches };
        let decay = hardening.decay(start.alpha);
        let step =
            Step { trial: here, start, hardening, decay, softening, inv_dt, log_offset: None };
        let sys = self.local_system(x, &step, &here);
        let zero = T::from(0.0);
        let jacobian = self.jacobian(&sys, &step);
        let mut deps = [[zero; 3]; 3]; // deps[i][j] = ∂ε_i/∂ε_trial,j
        for j in 0..3 {
            let mut rhs = [zero; 4];
            rhs[j] = T::from(1.0);
            let col = solve4(jacobian, rhs)
                .ok_or(MaterialError::NoConvergence { iterations: 0, residual: f64::NAN })?;
            for i in 0..3 {
                deps[i][j] = col[i];
            }
        }
        let d = &sys.stress.moduli;
        let mut out = [[zero; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                out[i][j] = d[i][0] * deps[0][j] + d[i][1] * deps[1][j] + d[i][2] * deps[2][j];
            }
        }
        Ok(out)
    }

    /// One Newton step `x ← x − J⁻¹R`, halving it while the residual norm grows (or `Δα < 0`);
    /// `None` if the Jacobian is singular or no halved step helps.
    fn newton_step(&self, sys: &LocalSystem<T>, step: &Step<T>) -> Option<LocalSystem<T>> {
        let delta = solve4(self.jacobian(sys, step), sys.residual)?;
        let last =
            Stretched { eps: [sys.x[0], sys.x[1], sys.x[2]], stretches: sys.stress.stretches };
        let mut scale = 1.0;
        for _ in 0..=MAX_HALVINGS {
            let mut x = sys.x;
            for k in 0..4 {
                x[k] -= delta[k] * scale;
            }
            if step.log_offset.is_some() || x[3].re() >= 0.0 {
                let next = self.local_system(x, step, &last);
                if next.norm <= sys.norm || next.norm < RETURN_TOLERANCE {
                    return Some(next);
                }
            }
            scale *= 0.5;
        }
        None
    }

    /// Residual `R` of the return (Eq. 13) at `x = (ε, Δα)`: `R_ε = ε − ε_trial + Δα·m(ε)`,
    /// `R_4 = (q(ε) − Y(Δα, q(ε))) / 3μ` with the flow stress `Y` (Eq. 10 for the paper's law);
    /// [`PrincipalLaw::jacobian`] gives `∂R/∂x` from it when a Newton step needs it.
    /// `near`: a state close to `x` whose stretches are known (the trial state or the last
    /// iterate).
    fn local_system(&self, x: [T; 4], step: &Step<T>, near: &Stretched<T>) -> LocalSystem<T> {
        let eps = [x[0], x[1], x[2]];
        let da = if step.log_offset.is_some() { x[3].exp() } else { x[3] };
        let stress = self.elasticity.principal_stress_near(&eps, near);
        let (q, m) = von_mises_flow(&stress.tau);
        let flow = self.flow(step, da, x[3]);
        let scale = (self.elasticity.mu * 3.0).recip();
        let mut residual = [T::from(0.0); 4];
        for i in 0..3 {
            residual[i] = eps[i] - step.trial.eps[i] + da * m[i];
        }
        residual[3] = (q - flow.stress) * scale;
        let norm = residual.iter().map(|r| r.re() * r.re()).sum::<f64>().sqrt();
        LocalSystem {
            x,
            delta_alpha: da,
            stress,
            q,
            m,
            d_flow: flow.d_delta_alpha,
            residual,
            norm: if norm.is_finite() { norm } else { f64::INFINITY },
        }
    }

    /// The Jacobian `∂R/∂x` of [`PrincipalLaw::local_system`]'s residual at `sys`.
    fn jacobian(&self, sys: &LocalSystem<T>, step: &Step<T>) -> [[T; 4]; 4] {
        let (d, m, da) = (&sys.stress.moduli, &sys.m, sys.delta_alpha);
        let scale = (self.elasticity.mu * 3.0).recip();
        let zero = T::from(0.0);
        // ∂m/∂ε = N·D with N = [(3/2)(I − 11ᵀ/3) − m mᵀ] / q.
        let q_inv = sys.q.recip();
        let mut n = [[zero; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                let p = if i == j { 1.0 } else { -0.5 };
                n[i][j] = (T::from(p) - m[i] * m[j]) * q_inv;
            }
        }
        let mut jacobian = [[zero; 4]; 4];
        for i in 0..3 {
            for j in 0..3 {
                let nd = n[i][0] * d[0][j] + n[i][1] * d[1][j] + n[i][2] * d[2][j];
                jacobian[i][j] = da * nd + if i == j { 1.0 } else { 0.0 };
                // ∂q/∂ε_j = Σ_i m_i D_ij
                jacobian[3][j] += m[i] * d[i][j] * scale;
            }
            jacobian[i][3] = if step.log_offset.is_some() { m[i] * da } else { m[i] };
        }
        jacobian[3][3] = -sys.d_flow * scale;
        if step.log_offset.is_some() {
            // ∂/∂ln Δα = Δα ∂/∂Δα
            jacobian[3][3] *= da;
        }
        jacobian
    }
}

/// The unknowns `(ε_trial − Δα m, x4)` of a radial start `Δα = guess` (x4: Δα or ln Δα).
fn start_point<T: DualNum<f64> + Copy>(eps_trial: &[T; 3], m: &[T; 3], guess: T, x4: T) -> [T; 4] {
    [eps_trial[0] - m[0] * guess, eps_trial[1] - m[1] * guess, eps_trial[2] - m[2] * guess, x4]
}
