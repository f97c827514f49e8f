//! Mirror symmetry of the specimen about planes through its axis: the part of a mesh on the
//! positive side of x = 0 (a half) or of x = 0 and z = 0 (a quarter). The grid's mirror planes
//! ([`crate::mpm::Grid::set_mirror`]) complete the part to the whole specimen, so a quarter
//! model computes the whole model's motion with a quarter of its material points.

use super::{HexMesh, MeshError};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::collections::HashSet;

/// Which mirror planes through the loading axis y the model uses (case key
/// `specimen.symmetry`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Symmetry {
    /// The whole specimen (the paper's model).
    #[default]
    None,
    /// The half x ≥ 0, mirrored at the plane x = 0.
    Half,
    /// The quarter x ≥ 0, z ≥ 0, mirrored at the planes x = 0 and z = 0.
    Quarter,
}

impl Symmetry {
    /// True for the default, [`Symmetry::None`].
    pub fn is_none(&self) -> bool {
        *self == Symmetry::None
    }

    /// The case file's word for it: `none`, `half` or `quarter`.
    pub fn name(self) -> &'static str {
        match self {
            Symmetry::None => "none",
            Symmetry::Half => "half",
            Symmetry::Quarter => "quarter",
        }
    }

    /// How many copies of the modelled part make the whole specimen: 1, 2 or 4.
    pub fn copies(self) -> f64 {
        match self {
            Symmetry::None => 1.0,
            Symmetry::Half => 2.0,
            Symmetry::Quarter => 4.0,
        }
    }

    /// The axes whose plane through the origin is a mirror plane (x, y, z).
    pub fn mirror_axes(self) -> [bool; 3] {
        match self {
            Symmetry::None => [false; 3],
            Symmetry::Half => [true, false, false],
            Symmetry::Quarter => [true, false, true],
        }
    }
}

impl std::str::FromStr for Symmetry {
    type Err = MeshError;

    /// Parse `"none"`, `"half"` or `"quarter"`.
    fn from_str(s: &str) -> Result<Self, MeshError> {
        let all = [Symmetry::None, Symmetry::Half, Symmetry::Quarter];
        let found = all.into_iter().find(|k| k.name() == s);
        found.ok_or_else(|| MeshError::UnknownSymmetry(s.to_string()))
    }
}

/// Position tolerance of the symmetry checks, relative to the mesh's size.
const RELATIVE_TOLERANCE: f64 = 1e-9;

/// The modelled part of a mesh ([`symmetric_part`]).
#[derive(Clone, Debug)]
pub struct MeshPart<'a> {
    /// The part's elements and nodes.
    pub mesh: Cow<'a, HexMesh>,
    /// For each element of the part, its index in the whole mesh (`None`: the whole mesh).
    pub whole_elements: Option<Vec<usize>>,
}

impl MeshPart<'_> {
    /// The index in the whole mesh of the part's element `element`.
    pub fn whole_element(&self, element: usize) -> usize {
        self.whole_elements.as_ref().and_then(|w| w.get(element).copied()).unwrap_or(element)
    }
}

/// The elements of `mesh` on the positive side of every mirror plane of `symmetry`, with the
/// nodes within round-off of a plane put on it; the mesh itself for [`Symmetry::None`].
///
/// Errors unless the mesh is mirror-symmetric about each plane (every element centroid and
/// every node has its mirror image) and no element crosses a plane (the planes must be element faces, e.g. an
/// even `n` of the O-grid presets).
pub fn symmetric_part(mesh: &HexMesh, symmetry: Symmetry) -> Result<MeshPart<'_>, MeshError> {
    let axes = symmetry.mirror_axes();
    let Some((lo, hi)) = mesh.bounding_box().filter(|_| axes.contains(&true)) else {
        return Ok(MeshPart { mesh: Cow::Borrowed(mesh), whole_elements: None });
    };
    let tol = RELATIVE_TOLERANCE * (hi - lo).max();
    let centroids: Vec<Vector3<f64>> =
        (0..mesh.cells.len()).map(|i| mesh.corners(i).iter().sum::<Vector3<f64>>() / 8.0).collect();
    let key = |x: &Vector3<f64>| x.map(|v| (v / tol).round() as i64);
    let keys: HashSet<Vector3<i64>> = centroids.iter().map(key).collect();
    let node_keys: HashSet<Vector3<i64>> = mesh.nodes.iter().map(key).collect();
    for d in (0..3).filter(|&d| axes[d]) {
        let not_mirrored = |element| MeshError::NotMirrorSymmetric { element, plane: PLANES[d] };
        if let Some(element) = missing_image(&centroids, &keys, key, d) {
            return Err(not_mirrored(element));
        }
        if let Some(node) = missing_image(&mesh.nodes, &node_keys, key, d) {
            let element = mesh.cells.iter().position(|c| c.contains(&node)).unwrap_or(0);
            return Err(not_mirrored(element));
        }
    }
    let mut kept = Vec::new();
    for (element, c) in centroids.iter().enumerate() {
        let crossing = (0..3).find(|&d| axes[d] && crosses(mesh, element, c[d], d, tol));
        if let Some(d) = crossing {
            return Err(MeshError::AcrossMirrorPlane { element, plane: PLANES[d] });
        }
        if (0..3).all(|d| !axes[d] || c[d] > 0.0) {
            kept.push(element);
        }
    }
    let cells = kept.iter().map(|&e| mesh.cells[e]).collect();
    let part = compacted(mesh, cells, axes, tol);
    Ok(MeshPart { mesh: Cow::Owned(part), whole_elements: Some(kept) })
}

/// The names of the planes x = 0, y = 0, z = 0.
const PLANES: [&str; 3] = ["x = 0", "y = 0", "z = 0"];

/// Whether element `element` (centroid coordinate `c` on axis `d`) has corners on both sides
/// of the plane x_d = 0, or its centroid on it.
fn crosses(mesh: &HexMesh, element: usize, c: f64, d: usize, tol: f64) -> bool {
    let side = c.signum();
    c.abs() <= tol || mesh.corners(element).iter().any(|x| x[d] * side < -tol)
}

/// The first of `points` without a mirror image about the plane x_d = 0 among the `keys` of
/// all of them (positions rounded by `key`, found within one rounding step), if any.
fn missing_image(
    points: &[Vector3<f64>],
    keys: &HashSet<Vector3<i64>>,
    key: impl Fn(&Vector3<f64>) -> Vector3<i64>,
    d: usize,
) -> Option<usize> {
    let near = |k: Vector3<i64>| {
        (0..27).any(|n| {
            let shift = Vector3::new(n / 9 - 1, (n / 3) % 3 - 1, n % 3 - 1);
            keys.contains(&(k + shift))
        })
    };
    points.iter().position(|c| {
        let mut image = *c;
        image[d] = -image[d];
        !near(key(&image))
    })
}

/// The mesh of the `cells` kept, with only their nodes, and node coordinates within `tol` of a
/// mirror plane set on it.
fn compacted(mesh: &HexMesh, cells: Vec<[usize; 8]>, axes: [bool; 3], tol: f64) -> HexMesh {
    let mut index = vec![usize::MAX; mesh.nodes.len()];
    let mut nodes = Vec::new();
    let cells = cells
        .into_iter()
        .map(|cell| {
            cell.map(|n| {
                if index[n] == usize::MAX {
                    index[n] = nodes.len();
                    let snapped =
                        |d: usize, v: f64| if axes[d] && v.abs() <= tol { 0.0 } else { v };
                    nodes.push(Vector3::from_fn(|d, _| snapped(d, mesh.nodes[n][d])));
                }
                index[n]
            })
        })
        .collect();
    HexMesh { nodes, cells }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{cylinder, CylinderDivisions};

    fn divisions(n: usize) -> CylinderDivisions {
        CylinderDivisions { n, m: 2, layers: 3 }
    }

    #[test]
    fn symmetry_names_parse_and_an_unknown_one_is_kept_in_the_error() {
        assert_eq!("quarter".parse::<Symmetry>().ok(), Some(Symmetry::Quarter));
        let err = "full".parse::<Symmetry>().unwrap_err();
        assert!(matches!(&err, MeshError::UnknownSymmetry(name) if name == "full"), "{err}");
    }

    #[test]
    fn a_quarter_of_an_even_o_grid_holds_a_quarter_of_the_volume_on_the_planes() {
        let mesh = cylinder(4e-3, 4e-3, divisions(6)).expect("mesh");
        for (symmetry, copies) in [(Symmetry::Half, 2), (Symmetry::Quarter, 4)] {
            let cut = symmetric_part(&mesh, symmetry).expect("symmetric");
            let part = &cut.mesh;
            assert_eq!(part.cells.len() * copies, mesh.cells.len());
            let ratio = part.volume() * symmetry.copies() / mesh.volume();
            assert!((ratio - 1.0).abs() < 1e-12, "{symmetry:?}: volume ratio {ratio}");
            let (lo, _) = part.bounding_box().expect("nodes");
            assert_eq!(lo.x, 0.0);
            assert!(symmetry == Symmetry::Half || lo.z == 0.0, "{lo}");
            for i in 0..part.cells.len() {
                let (here, there) = (part.corners(i), mesh.corners(cut.whole_element(i)));
                let moved = (0..8).map(|a| (here[a] - there[a]).norm()).fold(0.0, f64::max);
                assert!(moved < 1e-15, "element {i}: corners moved by {moved} m");
            }
        }
    }

    #[test]
    fn an_element_row_across_the_axis_or_an_off_centre_mesh_is_refused() {
        let odd = cylinder(4e-3, 4e-3, divisions(5)).expect("mesh");
        let err = symmetric_part(&odd, Symmetry::Quarter).expect_err("odd n crosses x = 0");
        assert!(matches!(err, MeshError::AcrossMirrorPlane { .. }), "{err}");
        let mut shifted = cylinder(4e-3, 4e-3, divisions(6)).expect("mesh");
        shifted.nodes.iter_mut().for_each(|x| x.z += 1e-4);
        let err = symmetric_part(&shifted, Symmetry::Quarter).expect_err("off centre");
        assert!(matches!(err, MeshError::NotMirrorSymmetric { plane: "z = 0", .. }), "{err}");
        assert_eq!(*symmetric_part(&shifted, Symmetry::None).expect("whole").mesh, shifted);
    }

    #[test]
    fn nodes_that_are_not_mirror_images_are_refused_though_the_centroids_are() {
        // Two unit bricks side by side across x = 0. The nodes of each outer face moved in z,
        // +0.1 / -0.1 at y = 0 / 1 on the left and the other way on the right: every centroid
        // stays where it was (a mirror image), the nodes do not.
        let mut mesh = crate::mesh::box_mesh([2, 1, 1], [2.0, 1.0, 1.0], 0.0);
        mesh.nodes.iter_mut().for_each(|x| x.x -= 1.0);
        let whole = symmetric_part(&mesh, Symmetry::Half).expect("symmetric bricks");
        assert_eq!(whole.mesh.cells.len(), 1);
        for x in mesh.nodes.iter_mut() {
            if (x.x + 1.0).abs() < 1e-12 {
                x.z += if x.y < 0.5 { 0.1 } else { -0.1 };
            }
            if (x.x - 1.0).abs() < 1e-12 {
                x.z += if x.y < 0.5 { -0.1 } else { 0.1 };
            }
        }
        let err = symmetric_part(&mesh, Symmetry::Half).expect_err("nodes not mirrored");
        assert!(matches!(err, MeshError::NotMirrorSymmetric { plane: "x = 0", .. }), "{err}");
    }
}
