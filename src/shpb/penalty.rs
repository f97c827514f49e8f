//! The contact penalty's numerical parameters: the automatic penalty stiffness and the
//! penetration that declares a run unstable, each with its meaning, unit, value and why.
//!
//! | Parameter | Meaning | Unit | Value | Why |
//! |---|---|---|---|---|
//! | [`AUTO_PENALTY_FACTOR`] | κ for `contact.penalty = "auto"`, in `(λ + 2μ) · point size` | 1 | 1 | the stiffness of a layer of material one point thick (4e7 N/m for the paper's case); with faces f_i moves +0.2 / +0.3 / +0.4 % at 1 / 4 / 16 × it (docs/contact.md) |
//! | [`PENETRATION_BOUND`] | deepest penetration of a contact point tolerated, in point sizes | 1 | 1 | a point through a plane has left the contact; the run has blown up |
//! | [`crate::mpm::contact::drive::EXTRA_ITERATIONS`] | Newton iterations of a driven plane's step beyond one per spring in reach | 1 | 3 | the root is exact after at most `springs + 2` |
//!
//! What a user sets lives in the case file: `contact.penalty` (N/m, [`crate::limits::PENALTY`],
//! and at most [`crate::limits::PENALTY_FACTOR`] times the automatic one either way),
//! `contact.friction` ([`crate::limits::FRICTION`]), `contact.points` and
//! `contact.penalty_bound` (docs/case-file.md). The stable step of the penalty springs and its
//! safety factors are in [`super::time_step`].

/// The automatic penalty stiffness per material point in units of `(λ + 2μ) · point size`
/// (N/m): the stiffness of a layer of material one point thick; with contact on the faces the
/// forces hardly depend on it (B1/G4, μ = 0.2: f_i +0.2 / +0.3 / +0.4 % above the referee at
/// 1 / 4 / 16 × it, docs/contact.md), and a stiffer penalty shrinks the stable step.
pub const AUTO_PENALTY_FACTOR: f64 = 1.0;

/// The deepest penetration of a contact point into a plane tolerated before the run is
/// declared unstable, in point sizes (the cube root of the mean domain volume): a point that
/// far behind a plane has passed through it.
pub const PENETRATION_BOUND: f64 = 1.0;

/// The automatic penalty stiffness (N/m) of points of `size` (m) of a material with P-wave
/// modulus `p_wave_modulus` λ + 2μ (Pa).
pub fn auto_penalty(p_wave_modulus: f64, size: f64) -> f64 {
    AUTO_PENALTY_FACTOR * p_wave_modulus * size
}

/// The penetration bound (m) for points of `size` (m).
pub fn penetration_bound(size: f64) -> f64 {
    PENETRATION_BOUND * size
}
