//! Reading snapshots back for `render DIR`: a .vtu file as [`write_vtu`](crate::output::vtu::write_vtu) writes it, and the
//! entries of a .pvd collection.

use crate::output::vtu::{DataArray, VtuPiece, VTK_HEXAHEDRON};
use std::io;
use std::path::Path;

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
    /// The file is not a .vtu of hexahedra as [`write_vtu`](crate::output::vtu::write_vtu) writes it.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        message: String,
    },
}

/// Read a .vtu file as [`write_vtu`](crate::output::vtu::write_vtu) writes it (ASCII, or appended raw data with or without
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

/// Undo the escaping of the writer's attribute values.
fn unescape(text: &str) -> String {
    text.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}
