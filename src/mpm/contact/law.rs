//! The rigid planes and the penalty law with Coulomb friction of section 2.1 (after Ding &
//! Schroeder, "Penalty Force for Coupling Materials with Coulomb Friction").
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
        self.force_at(&plane.origin(t), &plane.normal.into_inner(), x, attachment)
    }

    /// [`PenaltyLaw::force`] against the plane through `origin` (m) with unit normal `n`.
    #[inline(always)]
    pub fn force_at(
        &self,
        origin: &Vector3<f64>,
        n: &Vector3<f64>,
        x: &Vector3<f64>,
        attachment: &mut Option<Vector3<f64>>,
    ) -> Vector3<f64> {
        let gap = (x - origin).dot(n);
        if gap >= 0.0 {
            *attachment = None;
            return Vector3::zeros();
        }
        let closest = x - n * gap;
        let x_a = attachment.map_or(closest, |rel| origin + rel);
        let trial = (x_a - x) * self.penalty;
        let f_n = trial.dot(n);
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

/// The penalty contact law against its definition: the Coulomb cone, sticking, release.
#[cfg(test)]
mod tests {
    use super::{PenaltyLaw, RigidPlane};
    use nalgebra::{Unit, Vector3};

    fn floor(velocity: Vector3<f64>) -> RigidPlane {
        RigidPlane {
            origin0: Vector3::zeros(),
            normal: Unit::new_normalize(Vector3::y()),
            velocity,
        }
    }

    const LAW: PenaltyLaw = PenaltyLaw { penalty: 1e8, friction: 0.3 };

    #[test]
    fn sliding_point_gets_exactly_mu_times_its_normal_force() {
        let plane = floor(Vector3::zeros());
        let mut attach = None;
        // First contact: attachment at the closest point, purely normal force.
        let f0 = LAW.force(&plane, 0.0, &Vector3::new(0.0, -1e-6, 0.0), &mut attach);
        assert!((f0 - Vector3::new(0.0, 100.0, 0.0)).norm() < 1e-9, "{f0}");
        // The point slides far along x: the trial force leaves the cone and is put back on it.
        let x = Vector3::new(5e-5, -2e-6, 1e-5);
        let f = LAW.force(&plane, 0.0, &x, &mut attach);
        let f_n = f.y;
        let f_t = Vector3::new(f.x, 0.0, f.z).norm();
        assert!((f_n - 1e8 * 2e-6).abs() < 1e-9 * f_n, "normal force {f_n}");
        assert!((f_t - 0.3 * f_n).abs() < 1e-12 * f_n, "|f_t| = {f_t} vs μ f_n = {}", 0.3 * f_n);
        // Friction opposes the slip (the point moved to +x, +z relative to its attachment).
        assert!(f.x < 0.0 && f.z < 0.0);
    }

    #[test]
    fn sticking_attachment_moves_with_its_plane() {
        let plane = floor(Vector3::new(2.0, 0.0, -1.0)); // a sliding plane, m/s
        let mut attach = None;
        let x0 = Vector3::new(1e-3, -1e-6, 0.0);
        LAW.force(&plane, 0.0, &x0, &mut attach);
        let rel0 = attach.expect("in contact");
        // A small tangential motion inside the cone, later in time: the pair sticks.
        let t = 1e-6;
        let x1 = x0 + plane.velocity * t + Vector3::new(1e-8, 0.0, 0.0);
        let f = LAW.force(&plane, t, &x1, &mut attach);
        let rel1 = attach.expect("still in contact");
        assert!((rel1 - rel0).norm() < 1e-18, "attachment moved relative to the plane");
        // The force pulls the point back towards the attachment, which travelled with the plane.
        let expected = (plane.origin(t) + rel0 - x1) * LAW.penalty;
        assert!((f - expected).norm() < 1e-9);
        assert!(Vector3::new(f.x, 0.0, f.z).norm() < LAW.friction * f.y);
    }

    #[test]
    fn separation_releases_the_pair() {
        let plane = floor(Vector3::zeros());
        let mut attach = None;
        LAW.force(&plane, 0.0, &Vector3::new(0.0, -1e-6, 0.0), &mut attach);
        assert!(attach.is_some());
        let f = LAW.force(&plane, 0.0, &Vector3::new(3e-6, 1e-7, 0.0), &mut attach);
        assert_eq!(f, Vector3::zeros());
        assert!(attach.is_none(), "pair not released");
        // Re-contact starts afresh at the new closest point (no memory of the old attachment).
        let f = LAW.force(&plane, 0.0, &Vector3::new(3e-6, -1e-6, 0.0), &mut attach);
        assert!((f - Vector3::new(0.0, 100.0, 0.0)).norm() < 1e-9);
    }
}
