//! Reading snapshots back (for `render DIR`): a real snapshot written as ASCII and as binary
//! reads back to exactly the piece that was written; a damaged or foreign file is an error
//! that names the file, never a panic.

use shpb_study::output::vtu::{write_pvd, write_vtu, VtuFormat, VtuPiece};
use shpb_study::shpb::{parse_pvd, parse_vtu, read_vtu};
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("vtu_read");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A B0 specimen 200 steps into a fast compression: stressed, deformed, partly plastic.
fn real_snapshot() -> VtuPiece {
    crate::common::compressed_snapshot("B0", "G2", 200)
}

#[test]
fn both_formats_read_back_to_the_written_piece_exactly() {
    let piece = real_snapshot();
    assert!(piece
        .cell_data
        .iter()
        .any(|a| a.name == "plastic_strain" && a.values.iter().any(|&v| v > 0.0)));
    for format in [VtuFormat::Ascii, VtuFormat::Binary] {
        let path = dir().join(format!("{format:?}.vtu"));
        write_vtu(&path, &piece, format).unwrap();
        let back = read_vtu(&path).unwrap();
        assert_eq!(back, piece, "{format:?}");
    }
    let pvd = dir().join("series.pvd");
    write_pvd(&pvd, &[(0.0, "a.vtu"), (1.5e-5, "b&c.vtu")]).unwrap();
    let entries = parse_pvd(&std::fs::read_to_string(&pvd).unwrap()).unwrap();
    assert_eq!(entries, vec![(0.0, "a.vtu".to_string()), (1.5e-5, "b&c.vtu".to_string())]);
}

#[test]
fn damaged_or_foreign_files_are_errors_naming_the_file() {
    let piece = real_snapshot();
    let binary = piece.to_bytes(VtuFormat::Binary).unwrap();
    let ascii = piece.to_bytes(VtuFormat::Ascii).unwrap();
    let text = String::from_utf8(ascii.clone()).unwrap();
    let flip = |bytes: &[u8], at: usize| {
        let mut b = bytes.to_vec();
        b[at] ^= 0x5a;
        b
    };
    let marker = b"<AppendedData encoding=\"raw\">";
    let at = binary.windows(marker.len()).position(|w| w == marker).unwrap();
    let appended = at + binary[at..].iter().position(|&b| b == b'_').unwrap() + 1;
    let (before, types) = text.split_once("Name=\"types\"").unwrap();
    let not_hexahedra = format!("{before}Name=\"types\"{}", types.replacen("12", "10", 1));
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty", Vec::new()),
        ("garbage", (0..4000u32).map(|i| (i * 7919 % 251) as u8).collect()),
        ("truncated binary", binary[..binary.len() * 7 / 10].to_vec()),
        ("truncated ascii", ascii[..ascii.len() / 2].to_vec()),
        ("damaged compressed data", flip(&binary, appended + 400)),
        ("damaged array header", flip(&binary, appended + 3)),
        ("not hexahedra", not_hexahedra.into_bytes()),
        ("a word for a number", text.replacen("e-", "e-x", 1).into_bytes()),
        ("point index out of range", text.replacen("<DataArray type=\"Int64\" Name=\"connectivity\" NumberOfComponents=\"1\" format=\"ascii\">\n          0 ", "<DataArray type=\"Int64\" Name=\"connectivity\" NumberOfComponents=\"1\" format=\"ascii\">\n          99999999 ", 1).into_bytes()),
        ("a polydata file", text.replace("UnstructuredGrid", "PolyData").into_bytes()),
        ("big endian", text.replace("LittleEndian", "BigEndian").into_bytes()),
    ];
    for (what, bytes) in cases {
        assert!(parse_vtu(&bytes).is_err(), "{what} was read");
        let path = dir().join(format!("{}.vtu", what.replace(' ', "_")));
        std::fs::write(&path, &bytes).unwrap();
        let message = read_vtu(&path).unwrap_err().to_string();
        assert!(message.contains(path.to_str().unwrap()), "{what}: {message}");
    }
    let missing = read_vtu(&dir().join("missing.vtu")).unwrap_err().to_string();
    assert!(missing.contains("missing.vtu"), "{missing}");
    assert!(parse_pvd("<DataSet timestep=\"x\" file=\"a.vtu\"/>").is_err());
}
