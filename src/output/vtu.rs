//! ParaView output: VTK XML UnstructuredGrid (.vtu, version 1.0, ASCII) of hexahedral cells and
//! .pvd collections over time, written directly (no VTK library).
//!
//! A CPDI1 snapshot is one [`VtuPiece`] whose cells are the particle domains with their deformed
//! corners; cell data carries per-particle fields (stress tensor, von Mises stress, α, v, J …).
//! Use a unit in every array name, e.g. `stress_Pa`, `velocity_m_per_s`.

use crate::mesh::HexMesh;
use crate::output::atomic_write;
use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// VTK cell type of the 8-node hexahedron (VTK_HEXAHEDRON).
pub const VTK_HEXAHEDRON: u8 = 12;

/// A named data array: `values.len() == components × (number of points or cells)`,
/// stored tuple after tuple (e.g. x0 y0 z0 x1 y1 z1 …).
#[derive(Clone, Debug, PartialEq)]
pub struct DataArray {
    /// Array name shown in ParaView, with its unit (e.g. `von_mises_Pa`).
    pub name: String,
    /// Components per tuple: 1 scalar, 3 vector, 9 tensor (row-major).
    pub components: usize,
    /// The values, tuple after tuple.
    pub values: Vec<f64>,
}

impl DataArray {
    /// A scalar array (one value per point or cell).
    pub fn scalar(name: &str, values: Vec<f64>) -> Self {
        Self { name: name.to_string(), components: 1, values }
    }

    /// A vector array (3 components per point or cell).
    pub fn vector(name: &str, values: &[[f64; 3]]) -> Self {
        Self { name: name.to_string(), components: 3, values: values.concat() }
    }

    /// A tensor array (3×3, written row-major as 9 components, as ParaView expects).
    pub fn tensor(name: &str, values: &[[[f64; 3]; 3]]) -> Self {
        let values = values.iter().flat_map(|t| t.iter().flatten().copied()).collect();
        Self { name: name.to_string(), components: 9, values }
    }
}

/// One unstructured-grid piece of hexahedra (VTK_HEXAHEDRON corner order).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VtuPiece {
    /// Point coordinates, m.
    pub points: Vec<[f64; 3]>,
    /// Hexahedra as 8 indices into `points`.
    pub cells: Vec<[usize; 8]>,
    /// Arrays with one tuple per cell.
    pub cell_data: Vec<DataArray>,
    /// Arrays with one tuple per point.
    pub point_data: Vec<DataArray>,
}

impl VtuPiece {
    /// The mesh's nodes and elements, without data arrays.
    pub fn from_mesh(mesh: &HexMesh) -> Self {
        Self {
            points: mesh.nodes.iter().map(|x| [x.x, x.y, x.z]).collect(),
            cells: mesh.cells.clone(),
            ..Self::default()
        }
    }

    /// Check that every index names a point and every array has one finite tuple per
    /// point or cell; the error says which item is wrong.
    pub fn validate(&self) -> io::Result<()> {
        if let Some(c) = self.cells.iter().position(|c| c.iter().any(|&i| i >= self.points.len())) {
            return Err(invalid(format!(
                "cell {c} refers to a point beyond the {} points",
                self.points.len()
            )));
        }
        if self.points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(invalid("a point coordinate is not finite".into()));
        }
        for (arrays, count, kind) in [
            (&self.cell_data, self.cells.len(), "cell"),
            (&self.point_data, self.points.len(), "point"),
        ] {
            for a in arrays {
                check_array(a, count, kind)?;
            }
        }
        Ok(())
    }

    /// The .vtu document (VTK XML version 1.0, ASCII).
    pub fn to_xml(&self) -> io::Result<String> {
        self.validate()?;
        let mut s = String::new();
        s.push_str("<?xml version=\"1.0\"?>\n");
        s.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
        s.push_str("  <UnstructuredGrid>\n");
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
            self.points.len(),
            self.cells.len()
        );
        write_data_section(&mut s, "PointData", &self.point_data);
        write_data_section(&mut s, "CellData", &self.cell_data);
        s.push_str("      <Points>\n");
        let coords: Vec<f64> = self.points.iter().flatten().copied().collect();
        write_array(&mut s, "Float64", "Points", 3, coords.iter().map(|v| format!("{v:e}")));
        s.push_str("      </Points>\n      <Cells>\n");
        let conn = self.cells.iter().flatten().map(|i| i.to_string());
        write_array(&mut s, "Int64", "connectivity", 1, conn);
        let offsets = (1..=self.cells.len()).map(|k| (8 * k).to_string());
        write_array(&mut s, "Int64", "offsets", 1, offsets);
        let types = self.cells.iter().map(|_| VTK_HEXAHEDRON.to_string());
        write_array(&mut s, "UInt8", "types", 1, types);
        s.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        Ok(s)
    }
}

fn invalid(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

fn check_array(a: &DataArray, count: usize, kind: &str) -> io::Result<()> {
    if a.name.is_empty() || a.components == 0 {
        return Err(invalid(format!(
            "{kind} data array `{}` needs a name and at least 1 component",
            a.name
        )));
    }
    if a.values.len() != a.components * count {
        return Err(invalid(format!(
            "{kind} data array `{}` has {} values, expected {} components × {count} {kind}s = {}",
            a.name,
            a.values.len(),
            a.components,
            a.components * count
        )));
    }
    if let Some(i) = a.values.iter().position(|v| !v.is_finite()) {
        return Err(invalid(format!(
            "{kind} data array `{}` holds a non-finite value at tuple {}",
            a.name,
            i / a.components
        )));
    }
    Ok(())
}

fn write_data_section(s: &mut String, tag: &str, arrays: &[DataArray]) {
    if arrays.is_empty() {
        return;
    }
    let _ = writeln!(s, "      <{tag}>");
    for a in arrays {
        write_array(s, "Float64", &a.name, a.components, a.values.iter().map(|v| format!("{v:e}")));
    }
    let _ = writeln!(s, "      </{tag}>");
}

/// One `<DataArray>` with `components` values per line.
fn write_array(
    s: &mut String,
    vtk_type: &str,
    name: &str,
    components: usize,
    values: impl Iterator<Item = String>,
) {
    let _ = writeln!(
        s,
        "        <DataArray type=\"{vtk_type}\" Name=\"{}\" NumberOfComponents=\"{components}\" format=\"ascii\">",
        escape(name)
    );
    let per_line = if components == 1 { 8 } else { components };
    for (k, v) in values.enumerate() {
        s.push_str(if k % per_line == 0 { "          " } else { " " });
        s.push_str(&v);
        if k % per_line == per_line - 1 {
            s.push('\n');
        }
    }
    if !s.ends_with('\n') {
        s.push('\n');
    }
    s.push_str("        </DataArray>\n");
}

/// Escape a string for an XML attribute value.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// Write `piece` as a .vtu file at `path` (atomically: temporary file, then rename).
/// Inconsistent lengths or non-finite values are an `InvalidInput` error; nothing is written.
pub fn write_vtu(path: &Path, piece: &VtuPiece) -> io::Result<()> {
    atomic_write(path, piece.to_xml()?.as_bytes())
}

/// The .pvd collection document for `(time_s, file)` entries; file names are relative to the
/// .pvd's folder.
pub fn pvd_xml<S: AsRef<str>>(entries: &[(f64, S)]) -> io::Result<String> {
    let mut s = String::from("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n");
    for (t, file) in entries {
        if !t.is_finite() {
            return Err(invalid(format!("time of `{}` is not finite", file.as_ref())));
        }
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{}\"/>",
            escape(file.as_ref())
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    Ok(s)
}

/// Write a .pvd collection at `path` listing the snapshots `(time_s, file)` (atomically).
pub fn write_pvd<S: AsRef<str>>(path: &Path, entries: &[(f64, S)]) -> io::Result<()> {
    atomic_write(path, pvd_xml(entries)?.as_bytes())
}
