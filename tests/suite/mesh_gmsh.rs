//! Gmsh .msh 4.1 import: the hand-written fixture imports intact, bad files give located errors.

use nalgebra::Vector3;
use shpb_study::mesh::{parse_msh, read_msh};
use shpb_study::mesh::{specimen_mesh, MeshError};
use std::path::{Path, PathBuf};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/two_bricks.msh")
}

fn fixture_text() -> String {
    std::fs::read_to_string(fixture()).unwrap()
}

/// Coordinates (mm) of the fixture's node tags, as written by hand in the file.
fn node_mm(tag: usize) -> [f64; 3] {
    match tag {
        101 => [0.0, 0.0, 0.0],
        102 => [1.0, 0.0, 0.0],
        103 => [2.5, 0.0, 0.0],
        104 => [0.0, 0.0, 2.0],
        105 => [1.0, 0.0, 2.0],
        106 => [2.5, 0.0, 2.0],
        201 => [0.0, 1.0, 0.0],
        202 => [1.0, 1.0, 0.0],
        203 => [2.5, 1.5, 0.0],
        204 => [0.0, 1.0, 2.0],
        205 => [1.0, 1.0, 2.0],
        206 => [2.5, 1.5, 2.0],
        _ => panic!("no node {tag}"),
    }
}

#[test]
fn fixture_imports_intact() {
    let mesh = read_msh(&fixture()).unwrap();
    assert_eq!(mesh.cells.len(), 2, "quads, lines and points are ignored");
    assert_eq!(mesh.nodes.len(), 12, "the node used only by a point element is dropped");
    let elements =
        [[101, 102, 202, 201, 104, 105, 205, 204], [102, 103, 203, 202, 105, 106, 206, 205]];
    for (cell, tags) in mesh.cells.iter().zip(elements) {
        for (&n, tag) in cell.iter().zip(tags) {
            let expect = Vector3::from(node_mm(tag)) * 1e-3;
            assert!((mesh.nodes[n] - expect).norm() < 1e-18, "node {tag}");
        }
    }
    // shared face 102-202-205-105 is shared by index, not duplicated
    assert_eq!(mesh.cells[0][1], mesh.cells[1][0]);
    assert_eq!(mesh.cells[0][6], mesh.cells[1][7]);
    // volumes: 1 × 1 × 2 mm³ box and a prism over a trapezoid of area 1.5 · (1 + 1.5)/2 mm², 2 mm deep
    assert!((mesh.element_volume(0) - 2.0e-9).abs() < 1e-22);
    assert!((mesh.element_volume(1) - 3.75e-9).abs() < 1e-22);
    let (lo, hi) = mesh.bounding_box().unwrap();
    assert_eq!(lo, Vector3::zeros());
    assert_eq!(hi, Vector3::new(2.5e-3, 1.5e-3, 2e-3));
    // the same through the specimen-mesh entry point
    let via_spec = specimen_mesh(fixture().to_str().unwrap(), 1.0, 1.0).unwrap();
    assert_eq!(via_spec, mesh);
}

/// Parse a modified fixture and return the error (panics if it parses).
fn error_of(from: &str, to: &str) -> MeshError {
    let text = fixture_text();
    assert!(text.contains(from), "fixture lacks `{from}`");
    parse_msh(&text.replacen(from, to, 1), Path::new("bad.msh")).unwrap_err()
}

fn line_of(err: &MeshError) -> usize {
    match err {
        MeshError::Parse { line, .. } => *line,
        other => panic!("expected a parse error, got {other}"),
    }
}

#[test]
fn old_and_binary_formats_are_rejected_clearly() {
    let e = error_of("4.1 0 8", "2.2 0 8");
    assert_eq!(line_of(&e), 2);
    assert!(e.to_string().contains("2.2") && e.to_string().contains("bad.msh:2"), "{e}");
    let e = error_of("4.1 0 8", "4.1 1 8");
    assert_eq!(line_of(&e), 2);
    assert!(e.to_string().contains("binary"), "{e}");
}

#[test]
fn malformed_lines_are_located() {
    // a bad coordinate on line 41 (node 103)
    let e = error_of("2.5e-3 0 0\n", "2.5e-3 zero 0\n");
    assert_eq!(line_of(&e), 41, "{e}");
    assert!(e.to_string().contains("zero"));
    // a hexahedron with 7 nodes on line 58
    let e = error_of("7 101 102 202 201 104 105 205 204", "7 101 102 202 201 104 105 205");
    assert_eq!(line_of(&e), 58, "{e}");
    // a hexahedron naming an undefined node
    let e = error_of("42 102 103 203 202 105 106 206 205", "42 102 103 203 202 105 106 206 777");
    assert_eq!(line_of(&e), 59, "{e}");
    assert!(e.to_string().contains("777"));
    // the header promises more node blocks than there are: $EndNodes read as a block header
    let e = error_of("4 13 101 999", "5 13 101 999");
    assert_eq!(line_of(&e), 47, "{e}");
    // truncated file
    let text = fixture_text();
    let cut = &text[..text.find("42 102").unwrap()];
    let e = parse_msh(cut, Path::new("cut.msh")).unwrap_err();
    assert!(e.to_string().contains("file ends"), "{e}");
}

#[test]
fn no_hexahedra_and_inverted_elements_are_errors() {
    let e = error_of("3 1 5 2", "3 1 6 2"); // type 6 = prism: not kept
    assert!(matches!(e, MeshError::NoHexahedra { .. }), "{e}");
    // corners listed clockwise: negative Jacobian, reported by element tag
    let e = error_of("7 101 102 202 201 104 105 205 204", "7 101 201 202 102 104 204 205 105");
    assert!(matches!(e, MeshError::InvertedElement { element: 7, .. }), "{e}");
    let e = read_msh(Path::new("/nonexistent/x.msh")).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }), "{e}");
    assert!(parse_msh("hello\n", Path::new("t.msh")).is_err());
}
