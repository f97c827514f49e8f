//! Elastic laws in principal logarithmic space: the principal Kirchhoff stresses, moduli and
//! free energy of Neo-Hooke (Eq. 12) and Hencky at the principal elastic log strains, and the
//! von Mises stress and flow direction of principal stresses. Generic over the scalar `T`
//! (`f64` in the solver, dual numbers in the calibration).

use super::series::exp_near;
use num_dual::DualNum;
use serde::{Deserialize, Serialize};

/// Which elastic free energy relates the elastic strain to the Kirchhoff stress.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ElasticLaw {
    /// Neo-Hooke energy of Eq. 12: `τ_i = λ/2 (J² − 1) + μ (exp(2ε_i) − 1)`, `J = exp(Σε)`.
    #[default]
    NeoHooke,
    /// Hencky energy, quadratic in the log strain: `τ_i = λ tr ε + 2μ ε_i`.
    Hencky,
}

/// Elastic law with its Lamé parameters (Pa), generic over the scalar `T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elasticity<T> {
    /// Which free energy.
    pub law: ElasticLaw,
    /// First Lamé parameter λ, Pa.
    pub lambda: T,
    /// Shear modulus μ, Pa.
    pub mu: T,
}

/// Principal Kirchhoff stresses (Pa) and their derivatives `D_ij = ∂τ_i/∂ε_j` (Pa) at the
/// principal elastic log strains `ε_i`, with the stretches `b_i = exp(2ε_i)` they came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipalStress<T> {
    /// Principal Kirchhoff stresses `τ_i`, Pa.
    pub tau: [T; 3],
    /// Elastic moduli `∂τ_i/∂ε_j`, Pa.
    pub moduli: [[T; 3]; 3],
    /// The principal values `b_i = exp(2ε_i)` of the elastic left Cauchy–Green tensor.
    pub stretches: [T; 3],
}

impl<T: DualNum<f64> + Copy> Elasticity<T> {
    /// Principal Kirchhoff stress and moduli for the principal elastic log strains `eps`
    /// (Eq. 11 with Eq. 12, or the Hencky law).
    pub fn principal_stress(&self, eps: &[T; 3]) -> PrincipalStress<T> {
        self.principal_stress_stretched(eps, &eps.map(|e| (e * 2.0).exp()))
    }

    /// [`Elasticity::principal_stress`] at `eps` close to the strains `near.eps` whose stretches
    /// `near.stretches` are known: `b_i = b_near,i · exp(2(ε_i − ε_near,i))`, the exponential of
    /// the small difference by its series ([`exp_near`]): the local Newton's iterates differ
    /// from the trial state and from each other by a plastic increment.
    pub(super) fn principal_stress_near(
        &self,
        eps: &[T; 3],
        near: &Stretched<T>,
    ) -> PrincipalStress<T> {
        let b_i = |i: usize| near.stretches[i] * exp_near((eps[i] - near.eps[i]) * 2.0);
        let b = [b_i(0), b_i(1), b_i(2)];
        self.principal_stress_stretched(eps, &b)
    }

    /// [`Elasticity::principal_stress`] where the principal `b_i = exp(2ε_i)` are known
    /// already (the eigenvalues of the trial `b_e`), which saves their exponentials; the Hencky
    /// law's stress uses `eps` alone.
    pub fn principal_stress_stretched(&self, eps: &[T; 3], b: &[T; 3]) -> PrincipalStress<T> {
        let (lambda, mu) = (self.lambda, self.mu);
        let zero = T::from(0.0);
        let mut tau = [zero; 3];
        let mut moduli = [[zero; 3]; 3];
        match self.law {
            ElasticLaw::NeoHooke => {
                let j2 = b[0] * b[1] * b[2];
                for i in 0..3 {
                    tau[i] = lambda * 0.5 * (j2 - 1.0) + mu * (b[i] - 1.0);
                    moduli[i] = [lambda * j2; 3];
                    moduli[i][i] += mu * 2.0 * b[i];
                }
            }
            ElasticLaw::Hencky => {
                let trace = eps[0] + eps[1] + eps[2];
                for i in 0..3 {
                    tau[i] = lambda * trace + mu * 2.0 * eps[i];
                    moduli[i] = [lambda; 3];
                    moduli[i][i] += mu * 2.0;
                }
            }
        }
        PrincipalStress { tau, moduli, stretches: *b }
    }
}

impl<T: DualNum<f64> + Copy> Elasticity<T> {
    /// The free energy per unit reference volume at the principal elastic log strains `eps`,
    /// J/m³: Neo-Hooke (Eq. 12) `λ/4 (J² − 1 − ln J²) + μ/2 (Σ b_i − 3 − ln J²)` with
    /// `b_i = exp(2ε_i)`, or Hencky `λ/2 (tr ε)² + μ ε:ε`; `∂Ψ/∂ε_i` is the τ_i of
    /// [`Elasticity::principal_stress`].
    pub fn energy(&self, eps: &[T; 3]) -> T {
        let (lambda, mu) = (self.lambda, self.mu);
        let trace = eps[0] + eps[1] + eps[2];
        match self.law {
            ElasticLaw::NeoHooke => {
                let ln_j2 = trace * 2.0;
                let b_sum = eps.iter().fold(T::from(0.0), |s, e| s + (*e * 2.0).exp());
                lambda * 0.25 * (ln_j2.exp() - 1.0 - ln_j2) + mu * 0.5 * (b_sum - 3.0 - ln_j2)
            }
            ElasticLaw::Hencky => {
                let squares = eps[0] * eps[0] + eps[1] * eps[1] + eps[2] * eps[2];
                lambda * 0.5 * trace * trace + mu * squares
            }
        }
    }
}

impl Elasticity<f64> {
    /// The same law with λ and μ lifted to the scalar type `T` (as constants).
    pub fn lift<T: DualNum<f64> + Copy>(&self) -> Elasticity<T> {
        Elasticity { law: self.law, lambda: T::from(self.lambda), mu: T::from(self.mu) }
    }
}

/// Von Mises stress `q = √(3/2)|dev τ|` (Eq. 9) and the scaled flow direction
/// `m = √(3/2) n = (3/2) dev τ / q` of principal stresses `tau`.
pub fn von_mises_flow<T: DualNum<f64> + Copy>(tau: &[T; 3]) -> (T, [T; 3]) {
    let mean = (tau[0] + tau[1] + tau[2]) * (1.0 / 3.0);
    let s = [tau[0] - mean, tau[1] - mean, tau[2] - mean];
    let q = ((s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) * 1.5).sqrt();
    if q.re() == 0.0 {
        return (q, [T::from(0.0); 3]);
    }
    let k = q.recip() * 1.5;
    (q, [s[0] * k, s[1] * k, s[2] * k])
}

/// Principal elastic log strains `eps` with their stretches `b_i = exp(2ε_i)`.
#[derive(Clone, Copy)]
pub(super) struct Stretched<T> {
    pub(super) eps: [T; 3],
    pub(super) stretches: [T; 3],
}

/// `m·D·m`: the stiffness of the principal stress along the flow direction `m` for the moduli
/// `d` (Pa; for Hencky 3μ, as m is deviatoric with |m|² = 3/2).
pub(super) fn flow_stiffness<T: DualNum<f64> + Copy>(m: &[T; 3], d: &[[T; 3]; 3]) -> T {
    let mut mdm = T::from(0.0);
    for i in 0..3 {
        for j in 0..3 {
            mdm += m[i] * d[i][j] * m[j];
        }
    }
    mdm
}
