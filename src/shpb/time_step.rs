//! The stable time step of a model and the numerical parameters of the step and its stability:
//! one place for the step's numerical policy (each with what it was measured on).
//!
//! | Parameter | Meaning | Unit | Value | Why |
//! |---|---|---|---|---|
//! | [`GRID_SAFETY`] | factor on the grid CFL limit `h / c_p` for `time.safety = "auto"` | 1 | 0.5 | 0.9 fails or drifts on fine grids |
//! | [`CORNER_PENALTY_SAFETY`] | factor on the penalty limit, face or corner contact, `"auto"` | 1 | 0.9 | within 0.07 % of dt = 5e-9 s |
//! | [`POINT_PENALTY_SAFETY`] | factor on the penalty limit, point contact, `"auto"` | 1 | 0.5 | 0.9 fails on B1/G3 |
//! | [`super::penalty`] | the automatic penalty and the penetration bound | | | see there |
//! | [`CONTACT_BAND`] | contact points this close to a plane at the start (in point sizes) are the ends in contact | 1 | 0.01 | the specimen's end faces, not the next layer |
//! | [`crate::mpm::stability::END_COVERAGE`] | share of the end area the faces in contact must cover for the nodal bound | 1 | 0.9 | below it the ends are not flat |
//! | [`SPRING_CHECK_STEPS`] | steps between two checks of the springs' stable step during a run | steps | 10 | a check costs about half a contact pass |
//! | [`STEP_COUNT_SLACK`] | relative slack when counting the steps to the end time | 1 | 1e-12 | `end / dt` a round-off above an integer takes no extra step |
//! | [`super::model::GRID_REACH`] | how far (in specimen sizes) the grid may reach beyond the specimen's box | 1 | 3 | a corner beyond it means the run blew up |
//! | [`super::model::DOMAIN_CELL_RATIO`] | point size over grid spacing above which a run warns | 1 | 1.3 | the grid does not resolve larger points (f_i −2 % at 1.33, −14 % at 1.5) |
//!
//! What a user sets lives in the case file: `time.dt`, `time.safety` ([`crate::limits::TIME_STEP`],
//! [`crate::limits::SAFETY`]) and `contact.penalty_bound` (docs/case-file.md).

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

/// Contact points within this fraction of the point size of a plane at the start are the ones
/// in contact there (the specimen's end faces), whose springs the nodal bound counts.
pub const CONTACT_BAND: f64 = 0.01;

/// Steps between two checks of the contact springs' stable step during a run
/// ([`super::model::ShpbModel::spring_step`]): a check costs about half a contact pass (callgrind,
/// B3/G2 quarter: 1.8e5 instructions against 3.9e5), so every 10th step adds about 5 %
/// of the contact's cost.
pub const SPRING_CHECK_STEPS: usize = 10;

/// Relative slack of the step count `ceil(end_time / dt (1 − slack))`: an end time that is a
/// round-off above a whole number of steps takes no extra step.
pub const STEP_COUNT_SLACK: f64 = 1e-12;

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
