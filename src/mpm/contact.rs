//! Penalty contact of material points against moving rigid planes with Coulomb friction
//! (section 2.1, after Ding & Schroeder, "Penalty Force for Coupling Materials with Coulomb
//! Friction").
//!
//! A point that penetrates a plane gets an attachment point `x_A` at its closest point on the
//! plane. The attachment moves with the plane; the penalty force is `f = κ (x_A − x_p)`. When the
//! trial force leaves the Coulomb cone, `|f_t| > μ f_n`, the attachment is relaxed onto the cone:
//! `x_A = x_C + μ |g| t`, with `t` the tangential direction of the trial force, so the force lies
//! exactly on the cone. The pair is released as soon as the point is no longer behind the plane.

use nalgebra::{Unit, Vector3};

/// A rigid plane with prescribed translation `origin(t) = origin0 + velocity · t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidPlane {
    /// A point of the plane at t = 0, m.
    pub origin0: Vector3<f64>,
    /// Unit normal pointing out of the rigid body, into the side where material may be.
    pub normal: Unit<Vector3<f64>>,
    /// Velocity of the plane, m/s.
    pub velocity: Vector3<f64>,
}

impl RigidPlane {
    /// A point of the plane at time `t` (s), m.
    pub fn origin(&self, t: f64) -> Vector3<f64> {
        self.origin0 + self.velocity * t
    }

    /// Signed distance of `x` from the plane at time `t`, m; negative means penetration.
    pub fn gap(&self, x: &Vector3<f64>, t: f64) -> f64 {
        (x - self.origin(t)).dot(&self.normal)
    }
}

/// The contact law's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PenaltyLaw {
    /// Penalty stiffness κ, N/m.
    pub penalty: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
}

impl PenaltyLaw {
    /// The penalty force on a point at `x` (N) against `plane` at time `t`, updating the pair's
    /// attachment (stored relative to the plane's origin, so it moves with the plane).
    /// Returns zero and releases the pair when the point is not behind the plane.
    pub fn force(
        &self,
        plane: &RigidPlane,
        t: f64,
        x: &Vector3<f64>,
        attachment: &mut Option<Vector3<f64>>,
    ) -> Vector3<f64> {
        let origin = plane.origin(t);
        let n = plane.normal.into_inner();
        let gap = (x - origin).dot(&n);
        if gap >= 0.0 {
            *attachment = None;
            return Vector3::zeros();
        }
        let closest = x - n * gap;
        let x_a = attachment.map_or(closest, |rel| origin + rel);
        let trial = (x_a - x) * self.penalty;
        let f_n = trial.dot(&n);
        let f_t = trial - n * f_n;
        let slip = f_t.norm();
        let x_a = if slip > self.friction * f_n {
            // Relax the attachment onto the Coulomb cone.
            let t_dir = if slip > 0.0 { f_t / slip } else { Vector3::zeros() };
            closest + t_dir * (self.friction * -gap)
        } else {
            x_a
        };
        *attachment = Some(x_a - origin);
        (x_a - x) * self.penalty
    }
}
