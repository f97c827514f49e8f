//! ParaView output: VTK XML UnstructuredGrid (.vtu, version 1.0) of hexahedral cells and .pvd
//! collections over time, written directly (no VTK library).
//!
//! A CPDI1 snapshot is one [`VtuPiece`] whose cells are the particle domains with their deformed
//! corners; cell data carries per-particle fields (stress tensor, von Mises stress, α, v, J …).
//! Use a unit in every array name, e.g. `stress_Pa`, `velocity_m_per_s`.
//!
//! Two encodings ([`VtuFormat`]): `ascii` (every value as text, readable by eye) and `binary`
//! (the default for snapshots): the arrays as raw little-endian values in one
//! `<AppendedData encoding="raw">` block, each array zlib-compressed as VTK's
//! `vtkZLibDataCompressor` writes it (a UInt64 header `[blocks, block size, last block size,
//! compressed sizes…]`, then the compressed blocks). The values are the same Float64 (and
//! Int64 indices) in both; ParaView and meshio read both.

use crate::mesh::HexMesh;
use crate::output::atomic_write;
use std::fmt::Write as _;
use std::io;
use std::path::Path;

/// VTK cell type of the 8-node hexahedron (VTK_HEXAHEDRON).
pub const VTK_HEXAHEDRON: u8 = 12;

/// How a .vtu file stores its arrays (case key `output.vtu`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VtuFormat {
    /// Raw little-endian values, zlib-compressed, in an appended block (about a sixth of the
    /// ASCII size for a CPDI snapshot).
    #[default]
    Binary,
    /// Every value as text.
    Ascii,
}

impl VtuFormat {
    /// True for the default, [`VtuFormat::Binary`].
    pub fn is_binary(&self) -> bool {
        *self == VtuFormat::Binary
    }
}

/// Values of one array in the file's number type.
enum Values<'a> {
    Float64(&'a [f64]),
    Int64(Vec<i64>),
    UInt8(Vec<u8>),
}

impl Values<'_> {
    fn vtk_type(&self) -> &'static str {
        match self {
            Values::Float64(_) => "Float64",
            Values::Int64(_) => "Int64",
            Values::UInt8(_) => "UInt8",
        }
    }

    fn text(&self) -> Vec<String> {
        match self {
            Values::Float64(v) => v.iter().map(|x| format!("{x:e}")).collect(),
            Values::Int64(v) => v.iter().map(i64::to_string).collect(),
            Values::UInt8(v) => v.iter().map(u8::to_string).collect(),
        }
    }

    /// The number of values.
    fn len(&self) -> usize {
        match self {
            Values::Float64(v) => v.len(),
            Values::Int64(v) => v.len(),
            Values::UInt8(v) => v.len(),
        }
    }

    /// Bytes per value.
    fn width(&self) -> usize {
        match self {
            Values::Float64(_) | Values::Int64(_) => 8,
            Values::UInt8(_) => 1,
        }
    }

    /// The values in `range` as raw little-endian bytes.
    fn le_bytes(&self, range: std::ops::Range<usize>) -> Vec<u8> {
        match self {
            Values::Float64(v) => v[range].iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::Int64(v) => v[range].iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::UInt8(v) => v[range].to_vec(),
        }
    }
}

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
        let bytes = self.to_bytes(VtuFormat::Ascii)?;
        String::from_utf8(bytes).map_err(|e| invalid(e.to_string()))
    }

    /// The .vtu file in `format`.
    pub fn to_bytes(&self, format: VtuFormat) -> io::Result<Vec<u8>> {
        self.validate()?;
        let coords: Vec<f64> = self.points.iter().flatten().copied().collect();
        let parts = self.parts(format, &coords);
        match format {
            VtuFormat::Ascii => Ok(ascii_document(&parts).into_bytes()),
            VtuFormat::Binary => binary_document(&parts),
        }
    }

    /// The document in order: XML text and the data arrays (`coords`: the points, flat).
    fn parts<'a>(&'a self, format: VtuFormat, coords: &'a [f64]) -> Vec<Part<'a>> {
        let compressor = match format {
            VtuFormat::Binary => " compressor=\"vtkZLibDataCompressor\"",
            VtuFormat::Ascii => "",
        };
        let mut parts = vec![Part::Text(format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\"{compressor}>\n  \
             <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n",
            self.points.len(),
            self.cells.len()
        ))];
        for (tag, arrays) in [("PointData", &self.point_data), ("CellData", &self.cell_data)] {
            if arrays.is_empty() {
                continue;
            }
            parts.push(Part::Text(format!("      <{tag}>\n")));
            parts.extend(arrays.iter().map(|a| Part::Array {
                name: &a.name,
                components: a.components,
                values: Values::Float64(&a.values),
            }));
            parts.push(Part::Text(format!("      </{tag}>\n")));
        }
        let n = self.cells.len();
        let array = |name, components, values| Part::Array { name, components, values };
        parts.extend([
            Part::Text("      <Points>\n".into()),
            array("Points", 3, Values::Float64(coords)),
            Part::Text("      </Points>\n      <Cells>\n".into()),
            array(
                "connectivity",
                1,
                Values::Int64(self.cells.iter().flatten().map(|&i| i as i64).collect()),
            ),
            array("offsets", 1, Values::Int64((1..=n).map(|k| 8 * k as i64).collect())),
            array("types", 1, Values::UInt8(vec![VTK_HEXAHEDRON; n])),
            Part::Text("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n".into()),
        ]);
        parts
    }
}

/// A piece of a .vtu document: XML text, or one data array.
enum Part<'a> {
    Text(String),
    Array { name: &'a str, components: usize, values: Values<'a> },
}

/// The opening tag of a `<DataArray>`, without its format and closing bracket.
fn array_head(name: &str, components: usize, values: &Values) -> String {
    format!(
        "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{components}\"",
        values.vtk_type(),
        escape(name)
    )
}

/// The document with every array inline as text (`components` values per line).
fn ascii_document(parts: &[Part]) -> String {
    let mut xml = String::new();
    for part in parts {
        let (name, components, values) = match part {
            Part::Text(text) => {
                xml.push_str(text);
                continue;
            }
            Part::Array { name, components, values } => (name, *components, values),
        };
        let _ = writeln!(xml, "{} format=\"ascii\">", array_head(name, components, values));
        let per_line = if components == 1 { 8 } else { components };
        for (k, v) in values.text().iter().enumerate() {
            xml.push_str(if k % per_line == 0 { "          " } else { " " });
            xml.push_str(v);
            if k % per_line == per_line - 1 {
                xml.push('\n');
            }
        }
        if !xml.ends_with('\n') {
            xml.push('\n');
        }
        xml.push_str("        </DataArray>\n");
    }
    xml.push_str("</VTKFile>\n");
    xml
}

/// The document with every array a reference to its compressed block in the appended data;
/// the arrays are compressed in parallel.
fn binary_document(parts: &[Part]) -> io::Result<Vec<u8>> {
    use rayon::prelude::*;
    let blocks: Vec<Vec<Vec<u8>>> = parts
        .par_iter()
        .map(|part| match part {
            Part::Text(_) => Ok(Vec::new()),
            Part::Array { values, .. } => zlib_blocks(values),
        })
        .collect::<io::Result<_>>()?;
    let mut xml = String::new();
    let mut offset = 0;
    for (part, block) in parts.iter().zip(&blocks) {
        match part {
            Part::Text(text) => xml.push_str(text),
            Part::Array { name, components, values } => {
                let head = array_head(name, *components, values);
                let _ = writeln!(xml, "{head} format=\"appended\" offset=\"{offset}\"/>");
            }
        }
        offset += block.iter().map(Vec::len).sum::<usize>();
    }
    xml.push_str("  <AppendedData encoding=\"raw\">\n   _");
    let tail = b"\n  </AppendedData>\n</VTKFile>\n";
    let mut bytes = Vec::with_capacity(xml.len() + offset + tail.len());
    bytes.extend_from_slice(xml.as_bytes());
    blocks.iter().flatten().for_each(|b| bytes.extend_from_slice(b));
    bytes.extend_from_slice(tail);
    Ok(bytes)
}

/// Bytes per compressed block of an array (the header allows any size; VTK writes 32 KiB):
/// a snapshot's large arrays compress in parallel, at the instructions of one block (32 KiB
/// blocks cost 1.3 × as many, callgrind).
const ZLIB_BLOCK_BYTES: usize = 1 << 18;

/// `values` as vtkZLibDataCompressor blocks: the UInt64 header `[blocks, block size, last
/// block size, compressed sizes…]` (`[0, 0, 0]` when empty), then the zlib streams. Each
/// block is converted to bytes and compressed on its own, in parallel. The fastest level: a
/// third of the default level's instructions on a CPDI snapshot for 15–17 % more bytes.
fn zlib_blocks(values: &Values) -> io::Result<Vec<Vec<u8>>> {
    use rayon::prelude::*;
    use std::io::Write as _;
    let (n, per_block) = (values.len(), ZLIB_BLOCK_BYTES / values.width());
    let compressed: Vec<Vec<u8>> = (0..n.div_ceil(per_block))
        .into_par_iter()
        .map(|k| {
            let raw = values.le_bytes(k * per_block..((k + 1) * per_block).min(n));
            let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
            z.write_all(&raw)?;
            z.finish()
        })
        .collect::<io::Result<_>>()?;
    let (bytes, blocks) = (n * values.width(), compressed.len());
    let (size, last) = match blocks {
        0 => (0, 0),
        k => (ZLIB_BLOCK_BYTES.min(bytes), bytes - (k - 1) * ZLIB_BLOCK_BYTES),
    };
    let header = [blocks, size, last].into_iter().chain(compressed.iter().map(Vec::len));
    let header = header.flat_map(|v| (v as u64).to_le_bytes()).collect();
    Ok(std::iter::once(header).chain(compressed).collect())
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

/// Escape a string for an XML attribute value.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

/// Write `piece` as a .vtu file in `format` at `path` (atomically: temporary file, then
/// rename). Inconsistent lengths or non-finite values are an `InvalidInput` error; nothing is
/// written.
pub fn write_vtu(path: &Path, piece: &VtuPiece, format: VtuFormat) -> io::Result<()> {
    atomic_write(path, &piece.to_bytes(format)?)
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
