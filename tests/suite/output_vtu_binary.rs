//! Binary (appended, zlib-compressed) VTU snapshots: decoded by the VTK XML format's definition
//! (independently of the writer), they hold exactly the ASCII file's values; a real snapshot is
//! at most a quarter of the ASCII bytes; meshio (the Python reader ParaView users script with)
//! reads both to the same arrays (in CI it must be installed; elsewhere the check is skipped
//! with a message when it is not).

use shpb_study::output::vtu::{VtuFormat, VtuPiece};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// A deformed, stressed, partly plastic B3 specimen: the snapshot of a short real run.
fn real_snapshot() -> VtuPiece {
    crate::common::compressed_snapshot("B3", "G3", 400)
}

/// Every DataArray of an ASCII .vtu: name -> values.
fn ascii_arrays(text: &str) -> BTreeMap<String, Vec<f64>> {
    let doc = roxmltree::Document::parse(text).unwrap();
    doc.descendants()
        .filter(|n| n.has_tag_name("DataArray"))
        .map(|n| {
            let values = n.text().unwrap_or("").split_whitespace().map(|t| t.parse().unwrap());
            (n.attribute("Name").unwrap().to_string(), values.collect())
        })
        .collect()
}

/// Every DataArray of a binary .vtu, decoded by the format's definition: the XML head up to
/// `<AppendedData encoding="raw">`, then after `_` per array a UInt64 header [blocks, block
/// size, last block size, compressed sizes] and the zlib blocks; values little-endian.
fn binary_arrays(bytes: &[u8]) -> BTreeMap<String, Vec<f64>> {
    let marker = b"<AppendedData encoding=\"raw\">";
    let at = bytes.windows(marker.len()).position(|w| w == marker).expect("appended data");
    let underscore = at + bytes[at..].iter().position(|&b| b == b'_').unwrap() + 1;
    let head = std::str::from_utf8(&bytes[..at]).unwrap().to_string();
    let xml = head + "</VTKFile>";
    let doc = roxmltree::Document::parse(&xml).unwrap();
    assert_eq!(doc.root_element().attribute("compressor"), Some("vtkZLibDataCompressor"));
    assert_eq!(doc.root_element().attribute("header_type"), Some("UInt64"));
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap()) as usize;
    doc.descendants()
        .filter(|n| n.has_tag_name("DataArray"))
        .map(|n| {
            assert_eq!(n.attribute("format"), Some("appended"));
            let start = underscore + n.attribute("offset").unwrap().parse::<usize>().unwrap();
            let blocks = u64_at(start);
            let sizes: Vec<usize> = (0..blocks).map(|b| u64_at(start + 24 + 8 * b)).collect();
            let mut raw = Vec::new();
            let mut at = start + 24 + 8 * blocks;
            for size in sizes {
                let mut z = flate2::read::ZlibDecoder::new(&bytes[at..at + size]);
                z.read_to_end(&mut raw).unwrap();
                at += size;
            }
            let values: Vec<f64> = match n.attribute("type").unwrap() {
                "Float64" => {
                    raw.chunks(8).map(|c| f64::from_le_bytes(c.try_into().unwrap())).collect()
                }
                "Int64" => raw
                    .chunks(8)
                    .map(|c| i64::from_le_bytes(c.try_into().unwrap()) as f64)
                    .collect(),
                "UInt8" => raw.iter().map(|&b| f64::from(b)).collect(),
                other => panic!("unexpected type {other}"),
            };
            (n.attribute("Name").unwrap().to_string(), values)
        })
        .collect()
}

fn write_both(dir: &Path, piece: &VtuPiece) -> (PathBuf, PathBuf) {
    std::fs::create_dir_all(dir).unwrap();
    let (ascii, binary) = (dir.join("ascii.vtu"), dir.join("binary.vtu"));
    shpb_study::output::vtu::write_vtu(&ascii, piece, VtuFormat::Ascii).unwrap();
    shpb_study::output::vtu::write_vtu(&binary, piece, VtuFormat::Binary).unwrap();
    (ascii, binary)
}

#[test]
fn binary_snapshot_holds_the_ascii_values_in_a_quarter_of_the_bytes() {
    let piece = real_snapshot();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("vtu_binary");
    let (ascii, binary) = write_both(&dir, &piece);
    let text = std::fs::read_to_string(&ascii).unwrap();
    let bytes = std::fs::read(&binary).unwrap();
    let (a, b) = (ascii_arrays(&text), binary_arrays(&bytes));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (name, values) in &a {
        assert_eq!(values, &b[name], "array {name} differs");
    }
    assert!(a["plastic_strain"].iter().any(|&x| x > 0.0), "the snapshot should be plastic");
    let ratio = bytes.len() as f64 / text.len() as f64;
    println!("binary {} B / ascii {} B = {ratio:.3}", bytes.len(), text.len());
    assert!(ratio <= 0.25, "binary is {ratio:.3} of the ASCII size");
}

#[test]
fn meshio_reads_binary_and_ascii_to_the_same_arrays() {
    let probe = std::process::Command::new("python3").args(["-c", "import meshio"]).output();
    if !probe.is_ok_and(|o| o.status.success()) {
        assert!(std::env::var("CI").is_err(), "CI must have meshio (pip install meshio)");
        eprintln!("skipped: python3 with meshio is not installed (pip install meshio)");
        return;
    }
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("vtu_meshio");
    let (ascii, binary) = write_both(&dir, &real_snapshot());
    let script = r#"
import sys, meshio, numpy as np
a, b = meshio.read(sys.argv[1]), meshio.read(sys.argv[2])
assert np.array_equal(a.points, b.points), "points"
assert np.array_equal(a.cells_dict["hexahedron"], b.cells_dict["hexahedron"]), "cells"
assert a.cell_data.keys() == b.cell_data.keys(), (a.cell_data.keys(), b.cell_data.keys())
for k in a.cell_data:
    assert np.array_equal(a.cell_data[k][0], b.cell_data[k][0]), k
print(len(b.points), "points,", len(b.cells_dict["hexahedron"]), "hexahedra,", sorted(b.cell_data))
"#;
    let out = std::process::Command::new("python3")
        .args(["-c", script, ascii.to_str().unwrap(), binary.to_str().unwrap()])
        .output()
        .unwrap();
    let text =
        format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "meshio disagrees: {text}");
    assert!(text.contains("hexahedra"), "{text}");
}

/// `n` unit hexahedra in a row, each with its own 8 corners, a scalar per cell.
fn row_of_cubes(n: usize) -> VtuPiece {
    let corners =
        [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]];
    let points = (0..n)
        .flat_map(|i| corners.map(|c| [i as f64 + c[0] as f64, c[1] as f64, 0.1 * c[2] as f64]))
        .collect();
    let cells = (0..n).map(|i| std::array::from_fn(|a| 8 * i + a)).collect();
    let scalar = (0..n).map(|i| (i as f64).sqrt()).collect();
    let cell_data = vec![shpb_study::output::vtu::DataArray::scalar("value_Pa", scalar)];
    VtuPiece { points, cells, cell_data, point_data: Vec::new() }
}

#[test]
fn arrays_larger_than_a_block_are_split_into_blocks_that_decode_to_the_values() {
    // 6000 cells: 48 000 points, 1.15 MB of coordinates, 384 kB of connectivity
    let piece = row_of_cubes(6000);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("vtu_blocks");
    let (ascii, binary) = write_both(&dir, &piece);
    let bytes = std::fs::read(&binary).unwrap();
    let (a, b) = (ascii_arrays(&std::fs::read_to_string(&ascii).unwrap()), binary_arrays(&bytes));
    for (name, values) in &a {
        assert_eq!(values, &b[name], "array {name} differs");
    }
    // the Points array's header: [blocks, block size, last block size, compressed sizes...]
    let text = String::from_utf8_lossy(&bytes).to_string();
    let attribute = text.split("Name=\"Points\"").nth(1).unwrap().split("offset=\"").nth(1);
    let offset: usize = attribute.unwrap().split('"').next().unwrap().parse().unwrap();
    let data = text.find("<AppendedData encoding=\"raw\">").unwrap();
    let underscore = data + text[data..].find('_').unwrap() + 1;
    let u64_at = |i: usize| u64::from_le_bytes(bytes[i..i + 8].try_into().unwrap()) as usize;
    let at = underscore + offset;
    let (blocks, size, last) = (u64_at(at), u64_at(at + 8), u64_at(at + 16));
    let raw = 6000 * 8 * 3 * 8;
    assert!(blocks > 1, "{blocks} block for {raw} bytes");
    assert_eq!(size * (blocks - 1) + last, raw);
    assert!(last > 0 && last <= size, "last block {last} B, blocks of {size} B");
}
