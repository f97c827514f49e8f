//! Where the rigid planes look for penetration in a particle domain, and how the contact
//! points' forces reach the grid: the contact modes of case key `contact.points`.
//!
//! Each mode is one type implementing the crate's `Surface` trait; [`ContactPoints`] names them
//! in the case file, and the `with_surface!` macro picks the type once per contact pass, so the
//! code that runs per point is compiled for one mode (its contact points per domain a
//! constant). A new mode is a new type here, a variant of [`ContactPoints`] and a line of
//! `with_surface!`.

use crate::mesh::hex;
use nalgebra::Vector3;

/// Where the rigid planes look for penetration (case key `contact.points`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactPoints {
    /// The material points (domain centroids), as in the seed paper; the penalty force acts on
    /// the point and reaches the grid through its CPDI shape functions.
    MaterialPoints,
    /// The 8 CPDI corners of each domain; each corner's force acts at the corner (through the
    /// grid shape functions there) with a quarter of the point's penalty stiffness, so a domain
    /// face in contact has the point's stiffness. A tilted face presses with its leading
    /// corners only, so the planes resist the rotation of the domains at the rim.
    Corners,
    /// The centres of the 6 faces of each domain (the default): a face in contact has the
    /// point's stiffness at its centre, and its force is shared equally by its 4 corners. The
    /// planes act on the specimen's surface as with corners, but a face may tilt about its
    /// centre without loading one corner, as the surface of the continuum may.
    #[default]
    Faces,
}

/// Run `$body` with the type alias `$s` naming the [`Surface`] of the [`ContactPoints`]
/// value `$points`: the one place that maps the case key's modes to their types.
macro_rules! with_surface {
    ($points:expr, $s:ident => $body:expr) => {
        match $points {
            $crate::mpm::contact::ContactPoints::MaterialPoints => {
                type $s = $crate::mpm::contact::points::OnMaterialPoints;
                $body
            }
            $crate::mpm::contact::ContactPoints::Corners => {
                type $s = $crate::mpm::contact::points::OnCorners;
                $body
            }
            $crate::mpm::contact::ContactPoints::Faces => {
                type $s = $crate::mpm::contact::points::OnFaces;
                $body
            }
        }
    };
}
pub(crate) use with_surface;

impl ContactPoints {
    /// Contact points per material point: 1, 8 or 6.
    pub fn per_domain(self) -> usize {
        with_surface!(self, S => S::PER_DOMAIN)
    }

    /// The share of a material point's penalty stiffness that one contact point carries: 1 for
    /// a point or a face, a quarter per corner (the four corners of a face make the point's
    /// stiffness).
    pub fn penalty_share(self) -> f64 {
        with_surface!(self, S => S::PENALTY_SHARE)
    }

    /// The share of a material point's mass that moves with one contact point: all of it, an
    /// eighth per corner, or half per face (its 4 corners).
    pub fn mass_share(self) -> f64 {
        with_surface!(self, S => S::MASS_SHARE)
    }

    /// The mode in words, as the pictures' titles say: `material points`, `corners`, `faces`.
    pub fn description(self) -> &'static str {
        with_surface!(self, S => S::DESCRIPTION)
    }

    /// Stable time step of one contact point of a material point of mass `point_mass` (kg) on
    /// its penalty spring, `2 sqrt(m_c / κ_c)` with the shares above, s (the same for corners
    /// and faces: `2 sqrt(m / 2κ)`).
    pub fn penalty_time_step(self, point_mass: f64, penalty: f64) -> f64 {
        2.0 * (self.mass_share() * point_mass / (self.penalty_share() * penalty)).sqrt()
    }
}

/// One contact mode: where its contact points sit in a domain and which corners carry their
/// forces. The pair slots of a point are `k * PER_DOMAIN + a` for plane k and contact point a.
pub(crate) trait Surface {
    /// Contact points per material point.
    const PER_DOMAIN: usize;
    /// The share of a material point's penalty stiffness that one contact point carries.
    const PENALTY_SHARE: f64;
    /// The share of a material point's mass that moves with one contact point.
    const MASS_SHARE: f64;
    /// The mode in words.
    const DESCRIPTION: &'static str;

    /// The contact points (slots `0..PER_DOMAIN`, the rest unused) of a point at `x` with
    /// domain `corners`, m.
    fn positions(x: &Vector3<f64>, corners: &[Vector3<f64>; 8]) -> [Vector3<f64>; 8];

    /// Hand the pair forces `forces` (N) of `planes` planes to the point: added to `f_ext`,
    /// which holds the body force, or set as the corner forces `f_corner`.
    fn spread(
        forces: &[Vector3<f64>],
        planes: usize,
        f_ext: &mut Vector3<f64>,
        f_corner: &mut [Vector3<f64>; 8],
    );

    /// Call `carry(a, share)` for each corner a of the domain that carries contact point
    /// `slot`'s force, with its share of it; `weights` are the domain's corner weights.
    fn carriers(slot: usize, weights: &[f64; 8], carry: impl FnMut(usize, f64));
}

/// Contact on the material point itself ([`ContactPoints::MaterialPoints`]).
pub(crate) struct OnMaterialPoints;

impl Surface for OnMaterialPoints {
    const PER_DOMAIN: usize = 1;
    const PENALTY_SHARE: f64 = 1.0;
    const MASS_SHARE: f64 = 1.0;
    const DESCRIPTION: &'static str = "material points";

    #[inline(always)]
    fn positions(x: &Vector3<f64>, _: &[Vector3<f64>; 8]) -> [Vector3<f64>; 8] {
        [*x; 8]
    }

    /// The forces act on the point (and reach the grid with its CPDI weights).
    #[inline(always)]
    fn spread(
        forces: &[Vector3<f64>],
        _: usize,
        f_ext: &mut Vector3<f64>,
        _: &mut [Vector3<f64>; 8],
    ) {
        *f_ext += forces.iter().sum::<Vector3<f64>>();
    }

    fn carriers(_: usize, weights: &[f64; 8], mut carry: impl FnMut(usize, f64)) {
        (0..8).for_each(|a| carry(a, weights[a]));
    }
}

/// Contact on the 8 CPDI corners ([`ContactPoints::Corners`]).
pub(crate) struct OnCorners;

impl Surface for OnCorners {
    const PER_DOMAIN: usize = 8;
    const PENALTY_SHARE: f64 = 0.25;
    const MASS_SHARE: f64 = 0.125;
    const DESCRIPTION: &'static str = "corners";

    #[inline(always)]
    fn positions(_: &Vector3<f64>, corners: &[Vector3<f64>; 8]) -> [Vector3<f64>; 8] {
        *corners
    }

    /// Each corner's forces act at the corner.
    #[inline(always)]
    fn spread(
        forces: &[Vector3<f64>],
        planes: usize,
        _: &mut Vector3<f64>,
        f_corner: &mut [Vector3<f64>; 8],
    ) {
        *f_corner =
            std::array::from_fn(|a| (0..planes).map(|k| forces[k * Self::PER_DOMAIN + a]).sum());
    }

    fn carriers(slot: usize, _: &[f64; 8], mut carry: impl FnMut(usize, f64)) {
        carry(slot, 1.0);
    }
}

/// Contact on the centres of the 6 domain faces ([`ContactPoints::Faces`], the slots of
/// [`hex::FACES`]).
pub(crate) struct OnFaces;

/// The share of a face's force on each of its 4 corners.
const FACE_CORNER_SHARE: f64 = 0.25;

impl Surface for OnFaces {
    const PER_DOMAIN: usize = 6;
    const PENALTY_SHARE: f64 = 1.0;
    const MASS_SHARE: f64 = 0.5;
    const DESCRIPTION: &'static str = "faces";

    #[inline(always)]
    fn positions(x: &Vector3<f64>, corners: &[Vector3<f64>; 8]) -> [Vector3<f64>; 8] {
        let mut centres = [*x; 8];
        for (centre, face) in centres.iter_mut().zip(&hex::FACES) {
            *centre = hex::face_centre(corners, face);
        }
        centres
    }

    /// Each face's forces are shared equally by its 4 corners.
    #[inline(always)]
    fn spread(
        forces: &[Vector3<f64>],
        planes: usize,
        _: &mut Vector3<f64>,
        f_corner: &mut [Vector3<f64>; 8],
    ) {
        *f_corner = [Vector3::zeros(); 8];
        for k in 0..planes {
            for (f, face) in hex::FACES.iter().enumerate() {
                let share = forces[k * Self::PER_DOMAIN + f] * FACE_CORNER_SHARE;
                face.iter().for_each(|&a| f_corner[a] += share);
            }
        }
    }

    fn carriers(slot: usize, _: &[f64; 8], mut carry: impl FnMut(usize, f64)) {
        hex::FACES[slot].iter().for_each(|&a| carry(a, FACE_CORNER_SHARE));
    }
}
