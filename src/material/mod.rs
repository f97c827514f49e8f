//! Constitutive laws for one material point.
//!
//! Every law works on the same history, [`PointState`]: the elastic left Cauchy–Green tensor
//! `b_e = F_e F_e^T`, the accumulated plastic arc length `alpha` and the temperature. The solver
//! hands a law the incremental deformation gradient `ΔF = F_{n+1} F_n^{-1}` (Eq. 6) and the time
//! step; the law updates the history and returns the Kirchhoff stress `τ` (Eq. 11). The Cauchy
//! stress is `σ = τ / J`.
//!
//! - [`J2Plasticity`]: finite J2 plasticity (Eq. 9–13), built from [`MaterialParams::build`].
//! - [`PrincipalLaw`]: the same law in principal log-strain space, generic over the scalar
//!   (dual numbers give exact parameter gradients); [`uniaxial_curve`] drives it in uniaxial stress.
//! - [`NeoHooke`]: plain Neo-Hooke elasticity (Eq. 12).
//!
//! Beyond the paper, the flow stress may depend on the plastic strain rate and the temperature
//! (Johnson–Cook or Cowper–Symonds rate factor, Johnson–Cook thermal softening, adiabatic
//! heating; [`RateFactor`], [`ThermalSoftening`]); without them the law is the paper's, bit
//! for bit.

mod bench;
mod eigen3;
mod elasticity;
mod hardening;
mod j2;
mod law;
mod neo_hooke;
mod params;
mod point;
mod principal;
mod series;
mod solve4;

pub use bench::stress_update_cost_ns;
pub use elasticity::{von_mises_flow, ElasticLaw, Elasticity, PrincipalStress};
pub use hardening::{Hardening, RateFactor, ThermalSoftening};
pub use j2::J2Plasticity;
pub use law::{History, PrincipalLaw, PrincipalState, StepStart};
pub use neo_hooke::NeoHooke;
pub use params::{HardeningLaw, MaterialParams, ParamError, RateLaw, ThermalLaw};
pub use point::{
    uniaxial_curve, RateMeasure, UniaxialLoading, UniaxialPoint, CURVE_COLUMNS, MAX_SUBSTEP_STRAIN,
};

use nalgebra::Matrix3;

/// The temperature of the paper's tests (400 °C) and of Table 1, K: the default initial and
/// reference temperature.
pub const TABLE1_TEMPERATURE_K: f64 = 673.15;

/// History variables of one material point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointState {
    /// Elastic left Cauchy–Green tensor `b_e = F_e F_e^T` (symmetric, positive definite).
    pub be: Matrix3<f64>,
    /// Accumulated plastic arc length `alpha` (Eq. 10), dimensionless.
    pub alpha: f64,
    /// Temperature, K (rises adiabatically with the plastic work).
    pub temperature: f64,
    /// Plastic work dissipated so far per unit reference volume, J/m³: the sum over the steps
    /// of `q Δα` (Kirchhoff von Mises stress times the plastic increment of Eq. 13, which is
    /// `τ : Δε_p` for the associative flow).
    pub plastic_work: f64,
    /// The plastic strain rate `Δα/Δt` of the last step, 1/s (0 after an elastic step, and
    /// always without a rate factor): where the next rate-dependent return starts
    /// ([`History::rate`]).
    pub plastic_rate: f64,
    /// Orthonormal eigenvectors (columns) of `b_e` after the last plastic step (the identity
    /// before): where the next spectral decomposition starts, since `b_e` turns little in a
    /// step. Any orthonormal frame is valid; it only saves Jacobi sweeps.
    pub frame: Matrix3<f64>,
}

impl Default for PointState {
    /// The undeformed, virgin state: `b_e = I`, `alpha = 0`, nothing dissipated, no rate, at
    /// [`TABLE1_TEMPERATURE_K`].
    fn default() -> Self {
        Self {
            be: Matrix3::identity(),
            alpha: 0.0,
            temperature: TABLE1_TEMPERATURE_K,
            plastic_work: 0.0,
            plastic_rate: 0.0,
            frame: Matrix3::identity(),
        }
    }
}

/// Von Mises equivalent `√(3/2)|dev σ|` of a stress tensor (Eq. 9), in the tensor's unit.
pub fn von_mises(stress: &Matrix3<f64>) -> f64 {
    let dev = stress - Matrix3::identity() * (stress.trace() / 3.0);
    (1.5 * dev.norm_squared()).sqrt()
}

/// Why a stress update failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MaterialError {
    /// The deformation inverts the point (`det F <= 0`) or produces a non-finite value.
    #[error("inadmissible deformation: det(F) = {det}")]
    Inadmissible {
        /// The offending determinant.
        det: f64,
    },
    /// The local Newton iteration of the return map did not converge.
    #[error("return map did not converge in {iterations} iterations (residual {residual:e})")]
    NoConvergence {
        /// Iterations spent.
        iterations: usize,
        /// Residual norm reached.
        residual: f64,
    },
    /// A rate-dependent law needs a positive, finite time step.
    #[error("the rate-dependent law needs a positive, finite time step, got dt = {dt:e} s")]
    InvalidTimeStep {
        /// The offending step, s.
        dt: f64,
    },
    /// The temperature reached the melting temperature of the thermal softening law.
    #[error("the point melted: temperature {temperature:.1} K reached the melting temperature {melting:.1} K (thermal_law = \"johnson_cook\")")]
    Melted {
        /// The temperature reached, K.
        temperature: f64,
        /// The melting temperature, K.
        melting: f64,
    },
    /// The uniaxial driver of a rate-dependent law was given no (or no positive) strain rate.
    #[error("the rate-dependent law (rate_law) needs a strain rate: a finite value > 0 1/s, got {rate:?}")]
    InvalidStrainRate {
        /// The offending rate, 1/s (`None`: not given).
        rate: Option<f64>,
    },
    /// More driver strains than [`crate::limits::MAX_CURVE_POINTS`].
    #[error("{points} curve points exceed the limit of {limit} (docs/limits.md)")]
    TooManyPoints {
        /// Points asked for.
        points: usize,
        /// The limit.
        limit: usize,
    },
    /// A driver strain that is not finite or not below 1 (which would invert the point).
    #[error("axial engineering strain {strain} must be finite and below 1 (compression positive)")]
    InvalidStrain {
        /// The offending strain.
        strain: f64,
    },
}

/// A constitutive law: maps the incremental deformation of one point to its new stress.
pub trait Material: Send + Sync {
    /// Update `state` for the incremental deformation gradient `delta_f = F_{n+1} F_n^{-1}`
    /// over the time step `dt` (s; used by rate-dependent laws only) and return the Kirchhoff
    /// stress `τ_{n+1}` in Pa. A failed update leaves `state` as it was.
    fn update(
        &self,
        delta_f: &Matrix3<f64>,
        dt: f64,
        state: &mut PointState,
    ) -> Result<Matrix3<f64>, MaterialError>;
    /// The virgin state of a point of this material (`b_e = I`, `alpha = 0`, the initial
    /// temperature).
    fn initial_state(&self) -> PointState {
        PointState::default()
    }
    /// Mass density in the reference configuration, kg/m³.
    fn density(&self) -> f64;
    /// Small-strain P-wave modulus `λ + 2μ` in Pa (for the CFL limit and the penalty default).
    fn p_wave_modulus(&self) -> f64;
    /// Elastic energy stored per unit reference volume in `state`, J/m³ (the free energy of
    /// the elastic law at `b_e`; plastic flow is isochoric, so `det b_e = J²`).
    fn stored_energy(&self, state: &PointState) -> f64;
}

/// The trial elastic left Cauchy–Green tensor `ΔF b_e ΔFᵀ`, or an error for an inverting or
/// non-finite increment. Only its upper triangle is computed (`w = ΔF b_e`, then
/// `b_ij = Σ_k w_ik ΔF_jk` for `i ≤ j`) and mirrored, so it is exactly symmetric.
pub(crate) fn trial_be(
    delta_f: &Matrix3<f64>,
    be: &Matrix3<f64>,
) -> Result<Matrix3<f64>, MaterialError> {
    let det = delta_f.determinant();
    if !(det > 0.0 && det.is_finite()) {
        return Err(MaterialError::Inadmissible { det });
    }
    let w = delta_f * be;
    let entry = |i: usize, j: usize| {
        w[(i, 0)] * delta_f[(j, 0)] + w[(i, 1)] * delta_f[(j, 1)] + w[(i, 2)] * delta_f[(j, 2)]
    };
    Ok(symmetric_from_upper(entry))
}

/// The symmetric matrix whose upper-triangle entry `(i, j)`, `i ≤ j`, is `entry(i, j)`.
#[inline(always)]
pub(crate) fn symmetric_from_upper(entry: impl Fn(usize, usize) -> f64) -> Matrix3<f64> {
    let (a01, a02, a12) = (entry(0, 1), entry(0, 2), entry(1, 2));
    Matrix3::new(entry(0, 0), a01, a02, a01, entry(1, 1), a12, a02, a12, entry(2, 2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trial_be_is_the_symmetric_push_forward() {
        let df = Matrix3::new(1.01, 2e-3, -1e-3, -4e-3, 0.98, 5e-3, 1e-3, 3e-3, 1.002);
        let rot = nalgebra::Rotation3::from_euler_angles(0.4, -0.2, 1.1).into_inner();
        let be = rot
            * Matrix3::from_diagonal(&nalgebra::Vector3::new(0.97, 1.01, 1.03))
            * rot.transpose();
        let be = (be + be.transpose()) * 0.5;
        let b = trial_be(&df, &be).expect("admissible");
        // Against nalgebra's ΔF b_e ΔFᵀ: round-off (the same operations in numpy differ by
        // 2e-18 relative; bound: 4 ulp of the entries), and exactly symmetric.
        let want = df * be * df.transpose();
        assert!((b - want).norm() <= 4.0 * f64::EPSILON * want.norm(), "{}", (b - want).norm());
        assert_eq!(b, b.transpose());
        let flip = Matrix3::from_diagonal(&nalgebra::Vector3::new(-1.0, 1.0, 1.0));
        assert!(matches!(trial_be(&flip, &be), Err(MaterialError::Inadmissible { .. })));
    }
}
