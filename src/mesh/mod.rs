//! Hexahedral specimen meshes (each element becomes one CPDI1 particle domain) and the
//! background-grid presets of Table 2.

pub(crate) mod cylinder;
pub(crate) mod gmsh;
pub mod hex;
pub(crate) mod symmetry;

pub use gmsh::{parse_msh, read_msh};

pub use cylinder::{cylinder, CylinderDivisions, SpecimenPreset};
pub use symmetry::{symmetric_part, MeshPart, Symmetry};

use nalgebra::Vector3;
use std::path::{Path, PathBuf};

/// What went wrong while building, reading or checking a mesh.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// A length parameter (diameter, height) is outside the specimen-size range of
    /// [`crate::limits::SPECIMEN_HEIGHT`].
    #[error("{name} = {} m is out of range: must be {} (10 µm to 1 m; a value in mm is 1000 × too large)", shown(.value), crate::limits::SPECIMEN_HEIGHT.bounds())]
    BadDimension {
        /// Which parameter.
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// The cylinder divisions cannot form a mesh.
    #[error("invalid cylinder divisions: {0}")]
    BadDivisions(String),
    /// A symmetry other than `none`, `half` or `quarter`.
    #[error("unknown symmetry `{0}`: expected none, half or quarter")]
    UnknownSymmetry(String),
    /// A name that is neither a preset B0–B6 nor a path to a .msh file.
    #[error("unknown specimen mesh `{0}`: expected a preset B0..B6 or a path to a Gmsh .msh file")]
    UnknownPreset(String),
    /// The mesh file could not be read.
    #[error("cannot read mesh file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A malformed line in a mesh file.
    #[error("{path}:{line}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number (0 when the file ended early).
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// The file holds no 8-node hexahedra (Gmsh element type 5).
    #[error(
        "{path}: no 8-node hexahedra (Gmsh element type 5) found; CPDI1 needs hexahedral elements"
    )]
    NoHexahedra {
        /// The file.
        path: PathBuf,
    },
    /// An element is inverted or degenerate (wrong corner order, or a collapsed brick).
    #[error("element {element} has a non-positive Jacobian determinant {det_j:e} at a Gauss point (wrong corner order or degenerate brick)")]
    InvertedElement {
        /// 0-based element index (or the file's element tag for imported meshes).
        element: usize,
        /// The smallest det J found.
        det_j: f64,
    },
    /// The mesh is not mirror-symmetric about a symmetry plane.
    #[error("specimen.symmetry: the mesh is not mirror-symmetric about the plane {plane} (element {element} has no mirror image); it must be centred on the axis x = z = 0 and symmetric about the planes, or use symmetry = \"none\"")]
    NotMirrorSymmetric {
        /// 0-based element index.
        element: usize,
        /// The plane, e.g. `x = 0`.
        plane: &'static str,
    },
    /// An element crosses a symmetry plane, which must be made of element faces.
    #[error("specimen.symmetry: element {element} crosses the symmetry plane {plane}; the planes must be element faces (O-grid presets with an even n: B1, B2, B3, B5, B6; B0 and B4 have a row of elements across the axis), or use symmetry = \"none\"")]
    AcrossMirrorPlane {
        /// 0-based element index.
        element: usize,
        /// The plane, e.g. `x = 0`.
        plane: &'static str,
    },
}

/// A length in a message (`1e300`, not its 301 digits).
fn shown(value: &f64) -> String {
    crate::limits::number(*value)
}

/// An unstructured mesh of trilinear 8-node bricks.
///
/// Corner order is VTK_HEXAHEDRON: corners 0–3 counter-clockwise on one face, 4–7 above them
/// in the same order, so that the element's Jacobian is positive.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HexMesh {
    /// Node coordinates, m.
    pub nodes: Vec<Vector3<f64>>,
    /// Elements as 8 indices into `nodes`.
    pub cells: Vec<[usize; 8]>,
}

impl HexMesh {
    /// The 8 corner coordinates of element `i` (m). Panics if `i` is out of range.
    pub fn corners(&self, i: usize) -> [Vector3<f64>; 8] {
        self.cells[i].map(|n| self.nodes[n])
    }

    /// Exact volume of element `i` (m³), by 2×2×2 Gauss quadrature of det J.
    pub fn element_volume(&self, i: usize) -> f64 {
        hex::volume(&self.corners(i))
    }

    /// Total volume (m³): the sum of the element volumes.
    pub fn volume(&self) -> f64 {
        (0..self.cells.len()).map(|i| self.element_volume(i)).sum()
    }

    /// Axis-aligned bounding box `(min, max)` of the nodes (m); `None` for a mesh without nodes.
    pub fn bounding_box(&self) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let first = *self.nodes.first()?;
        Some(self.nodes.iter().fold((first, first), |(lo, hi), x| (lo.inf(x), hi.sup(x))))
    }

    /// Check that every element has a positive Jacobian determinant at all 8 Gauss points.
    /// `tags` (optional) gives the element numbers to report, e.g. the file's element tags.
    pub fn check_jacobians(&self, tags: Option<&[usize]>) -> Result<(), MeshError> {
        for i in 0..self.cells.len() {
            let det_j = hex::gauss_jacobian_determinants(&self.corners(i))
                .into_iter()
                .fold(f64::INFINITY, f64::min);
            if det_j.is_nan() || det_j <= 0.0 {
                let element = tags.and_then(|t| t.get(i).copied()).unwrap_or(i);
                return Err(MeshError::InvertedElement { element, det_j });
            }
        }
        Ok(())
    }
}

/// The specimen mesh named by `spec`: a cylinder preset `"B0"` … `"B6"` of the given diameter
/// and height (m), or a path to a Gmsh .msh 4.1 ASCII file, used as it stands (coordinates
/// taken as m; `diameter` and `height` are then ignored).
pub fn specimen_mesh(spec: &str, diameter: f64, height: f64) -> Result<HexMesh, MeshError> {
    if let Ok(preset) = spec.parse::<SpecimenPreset>() {
        return cylinder(diameter, height, preset.divisions());
    }
    let path = Path::new(spec);
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("msh")) || path.exists() {
        return gmsh::read_msh(path);
    }
    Err(MeshError::UnknownPreset(spec.to_string()))
}

/// Background-grid spacings `[dx, dy, dz]` in m of the presets G0–G5 (Table 2).
pub const GRID_PRESETS: [(&str, [f64; 3]); 6] = [
    ("G0", [2.5e-3, 2.0e-3, 2.5e-3]),
    ("G1", [1.25e-3, 1.2e-3, 1.25e-3]),
    ("G2", [8.3e-4, 8.6e-4, 8.3e-4]),
    ("G3", [5.0e-4, 5.0e-4, 5.0e-4]),
    ("G4", [4.0e-4, 4.0e-4, 4.0e-4]),
    ("G5", [3.0e-4, 3.0e-4, 3.0e-4]),
];

/// The spacing of a grid preset by name (`"G0"` … `"G5"`), or `None` for an unknown name.
pub fn grid_preset(name: &str) -> Option<[f64; 3]> {
    GRID_PRESETS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

/// A box `[0, size]` divided into `n` bricks per axis; interior nodes are moved by up to
/// `distortion` × cell size with a fixed pseudo-random pattern (bricks stay valid for < 0.25).
/// For tests and studies of the solver on structured, optionally distorted, bricks.
pub fn box_mesh(n: [usize; 3], size: [f64; 3], distortion: f64) -> HexMesh {
    let h = [size[0] / n[0] as f64, size[1] / n[1] as f64, size[2] / n[2] as f64];
    let id = |i: usize, j: usize, k: usize| (i * (n[1] + 1) + j) * (n[2] + 1) + k;
    let mut nodes = Vec::new();
    let mut seed = 12345u64;
    for i in 0..=n[0] {
        for j in 0..=n[1] {
            for k in 0..=n[2] {
                let mut x = Vector3::new(i as f64 * h[0], j as f64 * h[1], k as f64 * h[2]);
                let interior = [(i, 0), (j, 1), (k, 2)].iter().all(|&(c, d)| c > 0 && c < n[d]);
                if interior {
                    for d in 0..3 {
                        x[d] += distortion * h[d] * (2.0 * lcg(&mut seed) - 1.0);
                    }
                }
                nodes.push(x);
            }
        }
    }
    let mut cells = Vec::new();
    for i in 0..n[0] {
        for j in 0..n[1] {
            for k in 0..n[2] {
                // VTK order: bottom face (z = k) counter-clockwise seen from +z, then top.
                cells.push([
                    id(i, j, k),
                    id(i + 1, j, k),
                    id(i + 1, j + 1, k),
                    id(i, j + 1, k),
                    id(i, j, k + 1),
                    id(i + 1, j, k + 1),
                    id(i + 1, j + 1, k + 1),
                    id(i, j + 1, k + 1),
                ]);
            }
        }
    }
    HexMesh { nodes, cells }
}

/// Uniform pseudo-random number in [0, 1) (a fixed linear congruential sequence).
fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}
