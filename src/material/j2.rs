//! Finite-strain J2 plasticity (Eq. 9–13) as a 3D [`Material`]: spectral decomposition of the
//! trial elastic left Cauchy–Green tensor and the principal-space return of [`PrincipalLaw`].

use super::eigen3::{spectral, symmetric_eigen3, symmetric_eigen3_from};
use super::series::ln_near;
use super::{
    von_mises_flow, ElasticLaw, History, Material, MaterialError, NeoHooke, PointState,
    PrincipalLaw, StepStart,
};
use nalgebra::Matrix3;

/// Finite J2 plasticity with the multiplicative split `F = F_e F_p`, an elastic law of
/// [`ElasticLaw`] (Neo-Hooke of Eq. 12 by default), the von Mises yield function (Eq. 9), the
/// hardening of Eq. 10 (or a rate- and temperature-dependent flow stress) and the
/// exponential-map update of Eq. 13. With `law.hardening == None` it is purely elastic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct J2Plasticity {
    /// The law in principal space (the same routine the uniaxial driver runs).
    pub law: PrincipalLaw<f64>,
    /// Reference mass density, kg/m³.
    pub density: f64,
    /// Temperature of the virgin material, K.
    pub initial_temperature: f64,
}

impl J2Plasticity {
    /// The Neo-Hooke elastic predictor without a spectral decomposition, when it is final:
    /// `Some(τ)` if the law is Neo-Hooke and the trial state is elastic (for Neo-Hooke
    /// `dev τ = μ dev b`, so the yield check needs no eigenvalues).
    fn neo_hooke_elastic(
        &self,
        b_trial: &Matrix3<f64>,
        at: &StepStart<f64>,
    ) -> Option<Matrix3<f64>> {
        let e = &self.law.elasticity;
        if e.law != ElasticLaw::NeoHooke {
            return None;
        }
        if let Some(limit) = self.law.yield_limit(at) {
            let dev = b_trial - Matrix3::identity() * (b_trial.trace() / 3.0);
            let q_trial = e.mu * (1.5 * dev.norm_squared()).sqrt(); // Eq. 9
            if q_trial > limit {
                return None;
            }
        }
        Some(NeoHooke { lambda: e.lambda, mu: e.mu, density: self.density }.kirchhoff(b_trial))
    }
}

impl Material for J2Plasticity {
    fn update(
        &self,
        delta_f: &Matrix3<f64>,
        dt: f64,
        state: &mut PointState,
    ) -> Result<Matrix3<f64>, MaterialError> {
        let b_trial = super::trial_be(delta_f, &state.be)?;
        let start = History {
            alpha: state.alpha,
            temperature: state.temperature,
            rate: state.plastic_rate,
        };
        // Θ(T_n), y(α_n) and y'(α_n) once for the elastic check and the return.
        let at = self.law.step_start(&start);
        if let Some(tau) = self.neo_hooke_elastic(&b_trial, &at) {
            state.be = b_trial;
            state.plastic_rate = 0.0;
            return Ok(tau);
        }
        let (bv, v) = symmetric_eigen3_from(&b_trial, &state.frame);
        if !(bv.min() > 0.0 && bv.max().is_finite()) {
            return Err(MaterialError::Inadmissible { det: bv.product() });
        }
        let eps_trial = [0.5 * ln_near(bv[0]), 0.5 * ln_near(bv[1]), 0.5 * ln_near(bv[2])];
        let b_trial_principal: [f64; 3] = bv.into();
        let trial = self.law.elasticity.principal_stress_stretched(&eps_trial, &b_trial_principal);
        let out = self.law.update_softened(&eps_trial, trial, start, dt, at, None)?;
        state.be = spectral(&v, &out.stretches);
        state.frame = v;
        state.alpha = out.alpha;
        state.temperature = out.temperature;
        state.plastic_work += out.delta_alpha * von_mises_flow(&out.tau).0;
        // The warm start of the next step's return (only a rate factor needs one).
        state.plastic_rate = if self.law.rate.is_some() { out.delta_alpha / dt } else { 0.0 };
        Ok(spectral(&v, &out.tau))
    }

    fn initial_state(&self) -> PointState {
        PointState { temperature: self.initial_temperature, ..PointState::default() }
    }

    fn density(&self) -> f64 {
        self.density
    }

    fn p_wave_modulus(&self) -> f64 {
        self.law.elasticity.lambda + 2.0 * self.law.elasticity.mu
    }

    fn stored_energy(&self, state: &PointState) -> f64 {
        let e = &self.law.elasticity;
        match e.law {
            ElasticLaw::NeoHooke => {
                NeoHooke { lambda: e.lambda, mu: e.mu, density: self.density }.energy(&state.be)
            }
            ElasticLaw::Hencky => {
                let (b, _) = symmetric_eigen3(&state.be);
                e.energy(&[0.5 * b[0].ln(), 0.5 * b[1].ln(), 0.5 * b[2].ln()])
            }
        }
    }
}

/// The energies of the law against independent answers: the stored energy's gradient is the
/// stress, and the plastic work is the integral of the hardening law over the arc length.
#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{ElasticLaw, MaterialParams};
    use nalgebra::Vector3;

    fn law(elastic_law: ElasticLaw) -> J2Plasticity {
        let p = MaterialParams { elastic_law, ..MaterialParams::default() };
        J2Plasticity {
            law: p.principal_law().expect("defaults"),
            density: p.density,
            initial_temperature: p.initial_temperature,
        }
    }

    #[test]
    fn stored_energy_gradient_is_the_principal_stress() {
        for elastic in [ElasticLaw::NeoHooke, ElasticLaw::Hencky] {
            let e = law(elastic).law.elasticity;
            let eps = [-2.0e-3, 1.1e-3, 0.4e-3];
            let tau = e.principal_stress(&eps).tau;
            let scale = tau.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
            for i in 0..3 {
                // Central difference of Ψ along ε_i: O(h²) ≈ 1e-12 relative.
                let h = 1e-7;
                let (mut up, mut down) = (eps, eps);
                up[i] += h;
                down[i] -= h;
                let slope = (e.energy(&up) - e.energy(&down)) / (2.0 * h);
                assert!((slope - tau[i]).abs() < 1e-6 * scale, "{elastic:?} {i}: {slope} {tau:?}");
            }
            // The 3D state of those principal strains (rotated) has the same energy.
            let rot = nalgebra::Rotation3::from_euler_angles(0.3, -1.1, 0.7).into_inner();
            let b = Matrix3::from_diagonal(&Vector3::from(eps.map(|e| (2.0 * e).exp())));
            let state = PointState { be: rot * b * rot.transpose(), ..PointState::default() };
            let stored = law(elastic).stored_energy(&state);
            assert!((stored - e.energy(&eps)).abs() < 1e-9 * stored, "{elastic:?}");
        }
    }

    #[test]
    fn plastic_work_is_the_integral_of_the_hardening_law() {
        let j2 = law(ElasticLaw::NeoHooke);
        let Some(crate::material::Hardening::Eq10 { y0, y_inf, h, eta }) = j2.law.hardening else {
            panic!("Eq. 10 hardening");
        };
        // Isochoric compression in 2000 steps of 1e-4: plastic throughout after yield.
        let step = 1e-4_f64;
        let df = Matrix3::from_diagonal(&Vector3::new(
            (-step).exp(),
            (0.5 * step).exp(),
            (0.5 * step).exp(),
        ));
        let mut state = PointState::default();
        for _ in 0..2000 {
            j2.update(&df, 1e-8, &mut state).expect("update");
        }
        let a = state.alpha;
        // ∫_0^α y(a) da of Eq. 10, in closed form.
        let exact = y_inf * a + (y0 - y_inf) * (1.0 - (-eta * a).exp()) / eta + 0.5 * h * a * a;
        assert!(a > 0.15, "alpha = {a}");
        // Σ y(α_{n+1}) Δα is a right Riemann sum: error ≈ ½ Σ y' Δα² ≪ 1e-3.
        let rel = (state.plastic_work - exact).abs() / exact;
        assert!(rel < 1e-3, "plastic work {} vs {exact} ({rel})", state.plastic_work);
        // The adiabatic heating is β/(ρ c_p) times that same work, step by step.
        let heated = state.temperature - PointState::default().temperature;
        let expected = j2.law.heating * state.plastic_work;
        assert!((heated - expected).abs() < 1e-12 * expected, "{heated} K vs {expected} K");
    }
}
