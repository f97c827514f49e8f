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

/// Why a .vtu file could not be read back.
#[derive(Debug, thiserror::Error)]
pub enum VtuReadError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: io::Error,
    },
    /// The file is not a .vtu of hexahedra as [`write_vtu`] writes it.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Read a .vtu file as [`write_vtu`] writes it (ASCII, or appended raw data with or without
/// vtkZLibDataCompressor, UInt64 headers): one piece of hexahedra with Float64 point and cell
/// arrays, at most [`crate::limits::MAX_SNAPSHOT_FILE_BYTES`]. Anything else is a
/// [`VtuReadError::Format`] naming what is wrong.
pub fn read_vtu(path: &Path) -> Result<VtuPiece, VtuReadError> {
    let max = crate::limits::MAX_SNAPSHOT_FILE_BYTES;
    let bytes = crate::limits::read_bytes(path, max)
        .map_err(|source| VtuReadError::Io { path: path.to_path_buf(), source })?;
    parse_vtu(&bytes).map_err(|message| VtuReadError::Format { path: path.to_path_buf(), message })
}

/// Parse the bytes of a .vtu file (see [`read_vtu`]).
pub fn parse_vtu(bytes: &[u8]) -> Result<VtuPiece, String> {
    const APPENDED: &[u8] = b"<AppendedData";
    let (head, appended) = match bytes.windows(APPENDED.len()).position(|w| w == APPENDED) {
        Some(at) => {
            let rest = &bytes[at..];
            let underscore = rest
                .iter()
                .position(|&b| b == b'_')
                .ok_or("AppendedData without the `_` that starts the data")?;
            (&bytes[..at], Some(&rest[underscore + 1..]))
        }
        None => (bytes, None),
    };
    let head = std::str::from_utf8(head).map_err(|e| format!("the XML is not UTF-8: {e}"))?;
    let tags = Tags { text: head };
    let file = tags.find("VTKFile", 0).ok_or("no <VTKFile> element")?;
    if file.attr("type") != Some("UnstructuredGrid") {
        return Err(format!("type {:?}: only UnstructuredGrid files are read", file.attr("type")));
    }
    if file.attr("byte_order").is_some_and(|b| b != "LittleEndian") {
        return Err("only little-endian files are read".into());
    }
    let compressed = match file.attr("compressor") {
        None => false,
        Some("vtkZLibDataCompressor") => true,
        Some(other) => {
            return Err(format!("compressor {other}: only vtkZLibDataCompressor is read"))
        }
    };
    if appended.is_some() && file.attr("header_type") != Some("UInt64") {
        return Err("appended data needs header_type=\"UInt64\"".into());
    }
    let piece = tags.find("Piece", file.end).ok_or("no <Piece> element")?;
    let count = |name: &str| -> Result<usize, String> {
        piece
            .attr(name)
            .and_then(|v| v.parse().ok())
            .ok_or_else(|| format!("<Piece> needs a whole {name}"))
    };
    let (n_points, n_cells) = (count("NumberOfPoints")?, count("NumberOfCells")?);
    let data = Appended { bytes: appended, compressed };
    let mut out = VtuPiece::default();
    let mut connectivity = Vec::new();
    let mut offsets = Vec::new();
    let mut types = Vec::new();
    let mut section = "";
    let mut at = piece.end;
    while let Some(tag) = tags.next(at) {
        at = tag.end;
        match tag.name {
            "PointData" | "CellData" | "Points" | "Cells" if !tag.closing => section = tag.name,
            "DataArray" if !tag.closing => {
                let values = tags.values(&tag, &data)?;
                let name = tag.attr("Name").unwrap_or("").to_string();
                let components: usize = tag.attr("NumberOfComponents").map_or(Ok(1), |c| {
                    c.parse().map_err(|_| {
                        format!(
                            "DataArray `{name}`: NumberOfComponents {c:?} is not a whole number"
                        )
                    })
                })?;
                match (section, name.as_str()) {
                    ("Points", _) => out.points = tuples(&values, n_points, &name)?,
                    ("Cells", "connectivity") => connectivity = values,
                    ("Cells", "offsets") => offsets = values,
                    ("Cells", "types") => types = values,
                    ("PointData", _) => out.point_data.push(DataArray { name, components, values }),
                    ("CellData", _) => out.cell_data.push(DataArray { name, components, values }),
                    _ => {}
                }
            }
            "Piece" if tag.closing => break,
            _ => {}
        }
    }
    if out.points.len() != n_points {
        return Err(format!("{} points, but the Piece says {n_points}", out.points.len()));
    }
    out.cells = hexahedra(&connectivity, &offsets, &types, n_cells)?;
    out.validate().map_err(|e| e.to_string())?;
    Ok(out)
}

/// `values` as `n` 3-tuples.
fn tuples(values: &[f64], n: usize, name: &str) -> Result<Vec<[f64; 3]>, String> {
    if values.len() != 3 * n {
        return Err(format!("array `{name}` has {} values, expected 3 × {n}", values.len()));
    }
    Ok(values.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// The cells from connectivity, offsets and types: every cell a VTK_HEXAHEDRON of 8 points.
fn hexahedra(
    connectivity: &[f64],
    offsets: &[f64],
    types: &[f64],
    n: usize,
) -> Result<Vec<[usize; 8]>, String> {
    if offsets.len() != n || types.len() != n {
        return Err(format!("{n} cells, but {} offsets and {} types", offsets.len(), types.len()));
    }
    if let Some(c) = types.iter().position(|&t| t != f64::from(VTK_HEXAHEDRON)) {
        return Err(format!("cell {c} has VTK type {}, only hexahedra (12) are read", types[c]));
    }
    if let Some(c) = offsets.iter().enumerate().position(|(k, &o)| o != 8.0 * (k + 1) as f64) {
        return Err(format!("cell {c} does not have 8 points (offset {})", offsets[c]));
    }
    if connectivity.len() != 8 * n {
        return Err(format!("connectivity has {} entries, expected 8 × {n}", connectivity.len()));
    }
    let index = |v: f64| (v >= 0.0 && v.fract() == 0.0).then_some(v as usize);
    connectivity
        .chunks(8)
        .enumerate()
        .map(|(c, ids)| {
            let mut cell = [0; 8];
            for (slot, &v) in cell.iter_mut().zip(ids) {
                *slot = index(v).ok_or_else(|| format!("cell {c} has the point index {v}"))?;
            }
            Ok(cell)
        })
        .collect()
}

/// The appended data block (after its `_`), if the file has one.
struct Appended<'a> {
    bytes: Option<&'a [u8]>,
    compressed: bool,
}

impl Appended<'_> {
    /// The raw bytes of the array at `offset`: a UInt64 size then the bytes, or with the
    /// compressor a UInt64 header `[blocks, block size, last block size, compressed sizes…]`
    /// then the zlib blocks.
    fn array(&self, offset: usize) -> Result<Vec<u8>, String> {
        use std::io::Read as _;
        let bytes = self.bytes.ok_or("an appended array, but the file has no AppendedData")?;
        let u64_at = |i: usize| -> Result<usize, String> {
            let b = bytes.get(i..i + 8).ok_or("the appended data ends inside an array header")?;
            usize::try_from(u64::from_le_bytes(b.try_into().unwrap_or_default()))
                .map_err(|e| e.to_string())
        };
        if !self.compressed {
            let n = u64_at(offset)?;
            let start = offset + 8;
            return bytes
                .get(start..start.saturating_add(n))
                .map(<[u8]>::to_vec)
                .ok_or_else(|| "the appended data ends inside an array".into());
        }
        let blocks = u64_at(offset)?;
        let (block, last) = (u64_at(offset + 8)?, u64_at(offset + 16)?);
        let total = match blocks {
            0 => 0,
            b => block
                .checked_mul(b - 1)
                .and_then(|t| t.checked_add(last))
                .ok_or("an array header declares an impossible size")?,
        };
        let mut at =
            offset.checked_add(24 + 8 * blocks.min(bytes.len())).ok_or("bad array header")?;
        // zlib expands at most about 1032:1, so a header declaring more is not from a writer
        if total > bytes.len().saturating_mul(1100) {
            return Err(format!(
                "an array header declares {total} bytes, more than the file can hold"
            ));
        }
        let mut raw = Vec::with_capacity(total);
        for b in 0..blocks {
            let size = u64_at(offset + 24 + 8 * b)?;
            let z = bytes
                .get(at..at.saturating_add(size))
                .ok_or("the appended data ends inside a compressed block")?;
            let want = if b + 1 == blocks { last } else { block };
            // one byte more than declared: the stream must end there (and pass its checksum)
            let limit = want as u64 + 1;
            let got = flate2::read::ZlibDecoder::new(z)
                .take(limit)
                .read_to_end(&mut raw)
                .map_err(|e| format!("a compressed block does not inflate: {e}"))?;
            if got != want {
                return Err(format!(
                    "a compressed block inflates to {got} bytes, its header says {want}"
                ));
            }
            at += size;
        }
        Ok(raw)
    }
}

/// One XML tag of the head: its name, attributes text, and where it ends.
struct Tag<'a> {
    name: &'a str,
    attrs: &'a str,
    closing: bool,
    self_closing: bool,
    end: usize,
}

impl<'a> Tag<'a> {
    /// The value of attribute `key` (as written: our writer escapes nothing a reader needs).
    fn attr(&self, key: &str) -> Option<&'a str> {
        let mut rest = self.attrs;
        while let Some(eq) = rest.find('=') {
            let k = rest[..eq].trim();
            let after = rest[eq + 1..].trim_start();
            let quote = after.chars().next()?;
            let value_end = after[1..].find(quote)? + 1;
            if k == key {
                return Some(&after[1..value_end]);
            }
            rest = &after[value_end + 1..];
        }
        None
    }
}

/// The tags of an XML head.
struct Tags<'a> {
    text: &'a str,
}

impl<'a> Tags<'a> {
    /// The next element tag at or after byte `from` (declarations and comments skipped).
    fn next(&self, from: usize) -> Option<Tag<'a>> {
        let mut at = from;
        loop {
            let start = at + self.text.get(at..)?.find('<')?;
            let end = start + self.text[start..].find('>')?;
            let inner = &self.text[start + 1..end];
            at = end + 1;
            if inner.starts_with('?') || inner.starts_with('!') {
                continue;
            }
            let closing = inner.starts_with('/');
            let inner = inner.trim_start_matches('/');
            let self_closing = inner.ends_with('/');
            let inner = inner.trim_end_matches('/');
            let name_end = inner.find(char::is_whitespace).unwrap_or(inner.len());
            return Some(Tag {
                name: &inner[..name_end],
                attrs: &inner[name_end..],
                closing,
                self_closing,
                end: at,
            });
        }
    }

    /// The first opening tag called `name` at or after `from`.
    fn find(&self, name: &str, from: usize) -> Option<Tag<'a>> {
        let mut at = from;
        loop {
            let tag = self.next(at)?;
            if tag.name == name && !tag.closing {
                return Some(tag);
            }
            at = tag.end;
        }
    }

    /// The values of a DataArray, as f64: its text (ascii) or its appended bytes.
    fn values(&self, tag: &Tag, data: &Appended) -> Result<Vec<f64>, String> {
        let name = tag.attr("Name").unwrap_or("");
        let kind = tag.attr("type").unwrap_or("");
        match tag.attr("format") {
            Some("ascii") if !tag.self_closing => {
                let end = self.text[tag.end..]
                    .find("</DataArray")
                    .ok_or_else(|| format!("DataArray `{name}` is not closed"))?;
                self.text[tag.end..tag.end + end]
                    .split_whitespace()
                    .map(|t| {
                        t.parse::<f64>()
                            .map_err(|_| format!("DataArray `{name}`: `{t}` is not a number"))
                    })
                    .collect()
            }
            Some("ascii") => Ok(Vec::new()),
            Some("appended") => {
                let offset = tag
                    .attr("offset")
                    .and_then(|o| o.parse().ok())
                    .ok_or_else(|| format!("DataArray `{name}` needs a whole offset"))?;
                let raw = data.array(offset)?;
                decode_le(&raw, kind).ok_or_else(|| format!("DataArray `{name}`: type {kind:?} with {} bytes is not read (Float64, Int64, UInt8)", raw.len()))
            }
            other => {
                Err(format!("DataArray `{name}`: format {other:?} is not read (ascii or appended)"))
            }
        }
    }
}

/// Little-endian values of VTK type `kind` as f64, if the type is one the writer uses and the
/// bytes are whole values.
fn decode_le(raw: &[u8], kind: &str) -> Option<Vec<f64>> {
    let eight = |f: fn([u8; 8]) -> f64| -> Option<Vec<f64>> {
        raw.len()
            .is_multiple_of(8)
            .then(|| raw.chunks(8).map(|c| f(c.try_into().unwrap_or_default())).collect())
    };
    match kind {
        "Float64" => eight(f64::from_le_bytes),
        "Int64" => eight(|b| i64::from_le_bytes(b) as f64),
        "UInt8" => Some(raw.iter().map(|&b| f64::from(b)).collect()),
        _ => None,
    }
}

/// The `(time_s, file)` entries of a .pvd collection's text, in file order.
pub fn parse_pvd(text: &str) -> Result<Vec<(f64, String)>, String> {
    let tags = Tags { text };
    let mut entries = Vec::new();
    let mut at = 0;
    while let Some(tag) = tags.find("DataSet", at) {
        at = tag.end;
        let time =
            tag.attr("timestep").and_then(|t| t.parse::<f64>().ok()).filter(|t| t.is_finite());
        let file = tag.attr("file").filter(|f| !f.is_empty());
        match (time, file) {
            (Some(t), Some(f)) => entries.push((t, unescape(f))),
            _ => return Err("a <DataSet> without a finite timestep and a file".into()),
        }
    }
    Ok(entries)
}

/// Undo [`escape`].
fn unescape(text: &str) -> String {
    text.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}
