//! Hexahedral specimen meshes (each element becomes one CPDI1 particle domain) and the
//! background-grid presets of Table 2.

use nalgebra::Vector3;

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
