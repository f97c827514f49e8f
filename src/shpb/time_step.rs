//! The stable time step of a model and the safety factors of its automatic step: one place for
//! the step's numerical policy (each factor with what it was measured on).

use crate::mpm::ContactPoints;

use super::case::AutoOr;

/// Stable time-step estimates of a model, s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StableTimeStep {
    /// Grid CFL limit `min(dx, dy, dz) / c_p`, with `c_p = sqrt((λ + 2μ)/ρ)`.
    pub grid: f64,
    /// Penalty limit: by default the contact springs' bound on the nodal masses with the grid's
    /// frequency ([`crate::mpm::stability`]), or the lightest contact point on its spring
    /// ([`crate::mpm::ContactPoints::penalty_time_step`]; `contact.penalty_bound = "points"`,
    /// and point contact).
    pub penalty: f64,
}

/// Safety factor on the grid limit for `safety = "auto"`: the grid CFL estimate h/c_p is not a
/// bound for MPM; at 0.9 of it grid-bound cases fail or drift
/// (studies/numerics/stability-meshes.toml, B0–B2 on G5: a return map that does not converge,
/// −2.4 % in f_i) while 0.5 is stable everywhere.
pub const GRID_SAFETY: f64 = 0.5;
/// Safety factor on the penalty limit for face or corner contact and `safety = "auto"`: 0.9 of
/// the nodal bound (the default) is within 0.07 % of dt = 5e-9 s on B3–B6, and 1.0 × on B3–B5/G2
/// too, where 1.08 × is +0.2 % and 1.11 × +4.9 % off (studies/numerics/nodal-bound.toml); 0.9
/// of the point limit 2√(m/κ) is within 0.04 % on B0–B5 (studies/numerics/stability.toml,
/// corners), stable up to 1.0 on B3/G3 and B5/G4; with faces (the same spring per mass) within
/// 0.08 % of 0.5 on B0–B2/G2.
pub const CORNER_PENALTY_SAFETY: f64 = 0.9;
/// Safety factor on the penalty limit for point contact and `safety = "auto"`: at 0.9 B1/G3
/// fails and at 1.0 B3/G3 is 12 % off; 0.5 is within 0.15 %.
pub const POINT_PENALTY_SAFETY: f64 = 0.5;

impl StableTimeStep {
    /// The governing (smaller) limit, s.
    pub fn limit(&self) -> f64 {
        self.grid.min(self.penalty)
    }

    /// The automatic step for `safety` with contact on `points`, s: a number times
    /// [`StableTimeStep::limit`], or for `"auto"` the smaller of [`GRID_SAFETY`] × grid and the
    /// penalty limit times [`CORNER_PENALTY_SAFETY`] or [`POINT_PENALTY_SAFETY`].
    pub fn step(&self, safety: AutoOr<f64>, points: ContactPoints) -> f64 {
        (grid_safety(safety) * self.grid).min(penalty_safety(safety, points) * self.penalty)
    }
}

/// The factor on the grid limit: the number `safety`, or [`GRID_SAFETY`] for `"auto"`.
fn grid_safety(safety: AutoOr<f64>) -> f64 {
    safety.value().unwrap_or(GRID_SAFETY)
}

/// The factor on the penalty limit with contact on `points`: the number `safety`, or for
/// `"auto"` [`CORNER_PENALTY_SAFETY`] or [`POINT_PENALTY_SAFETY`].
fn penalty_safety(safety: AutoOr<f64>, points: ContactPoints) -> f64 {
    safety.value().unwrap_or(match points {
        ContactPoints::Corners | ContactPoints::Faces => CORNER_PENALTY_SAFETY,
        ContactPoints::MaterialPoints => POINT_PENALTY_SAFETY,
    })
}
