//! VTU / PVD files are well-formed XML with counts that agree with each other and the input.

use crate::common::scratch;
use shpb_study::mesh::{cylinder, CylinderDivisions};
use shpb_study::output::vtu::{
    pvd_xml, write_pvd, write_vtu, DataArray, VtuFormat, VtuPiece, VTK_HEXAHEDRON,
};

fn numbers(node: roxmltree::Node) -> Vec<f64> {
    node.text().unwrap_or("").split_whitespace().map(|t| t.parse().unwrap()).collect()
}

fn array<'a>(doc: &'a roxmltree::Document, name: &str) -> roxmltree::Node<'a, 'a> {
    doc.descendants()
        .find(|n| n.has_tag_name("DataArray") && n.attribute("Name") == Some(name))
        .unwrap()
}

fn piece() -> VtuPiece {
    let mesh = cylinder(4e-3, 4e-3, CylinderDivisions { n: 3, m: 2, layers: 2 }).unwrap();
    let mut p = VtuPiece::from_mesh(&mesh);
    let nc = p.cells.len();
    let volumes: Vec<f64> = (0..nc).map(|i| mesh.element_volume(i)).collect();
    p.cell_data.push(DataArray::scalar("volume_m3", volumes));
    let stress: Vec<[[f64; 3]; 3]> =
        (0..nc).map(|i| [[i as f64, 1.0, 2.0], [1.0, -3.5e8, 0.0], [2.0, 0.0, 1e-300]]).collect();
    p.cell_data.push(DataArray::tensor("stress_Pa & <co>", &stress));
    p.point_data.push(DataArray::vector("position_m", &p.points.clone()));
    p
}

#[test]
fn vtu_is_well_formed_with_consistent_counts() {
    let p = piece();
    let dir = scratch("counts");
    let path = dir.join("mesh.vtu");
    write_vtu(&path, &p, VtuFormat::Ascii).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let root = doc.root_element();
    assert_eq!(root.attribute("type"), Some("UnstructuredGrid"));
    assert_eq!(root.attribute("version"), Some("1.0"));
    let piece_node = doc.descendants().find(|n| n.has_tag_name("Piece")).unwrap();
    let (np, nc) = (p.points.len(), p.cells.len());
    assert_eq!(piece_node.attribute("NumberOfPoints"), Some(np.to_string().as_str()));
    assert_eq!(piece_node.attribute("NumberOfCells"), Some(nc.to_string().as_str()));

    let points = doc.descendants().find(|n| n.has_tag_name("Points")).unwrap();
    let coords = numbers(points.children().find(|n| n.has_tag_name("DataArray")).unwrap());
    assert_eq!(coords, p.points.concat(), "coordinates round-trip exactly");
    let conn = numbers(array(&doc, "connectivity"));
    let expect: Vec<f64> = p.cells.iter().flatten().map(|&i| i as f64).collect();
    assert_eq!(conn, expect);
    let offsets = numbers(array(&doc, "offsets"));
    assert_eq!(offsets.len(), nc);
    assert!(offsets.iter().enumerate().all(|(k, &o)| o == (8 * (k + 1)) as f64));
    let types = numbers(array(&doc, "types"));
    assert_eq!(types.len(), nc);
    assert!(types.iter().all(|&t| t == VTK_HEXAHEDRON as f64));

    let cell_data = doc.descendants().find(|n| n.has_tag_name("CellData")).unwrap();
    let arrays: Vec<_> = cell_data.children().filter(|n| n.has_tag_name("DataArray")).collect();
    assert_eq!(arrays.len(), 2);
    for (a, src) in arrays.iter().zip(&p.cell_data) {
        assert_eq!(a.attribute("Name"), Some(src.name.as_str()), "name escaped and restored");
        assert_eq!(a.attribute("NumberOfComponents"), Some(src.components.to_string().as_str()));
        assert_eq!(numbers(*a), src.values);
        assert_eq!(src.values.len(), src.components * nc);
    }
    assert_eq!(numbers(array(&doc, "position_m")).len(), 3 * np);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn inconsistent_pieces_are_errors_and_write_nothing() {
    let dir = scratch("bad");
    let path = dir.join("bad.vtu");
    let mut p = piece();
    p.cell_data[0].values.pop();
    let e = write_vtu(&path, &p, VtuFormat::Ascii).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
    assert!(e.to_string().contains("volume_m3"), "{e}");
    let mut p = piece();
    p.cells[3][5] = p.points.len();
    assert!(write_vtu(&path, &p, VtuFormat::Ascii).unwrap_err().to_string().contains("cell 3"));
    let mut p = piece();
    p.point_data[0].values[7] = f64::NAN;
    assert!(write_vtu(&path, &p, VtuFormat::Ascii).is_err());
    let mut p = piece();
    p.point_data[0].components = 0;
    assert!(write_vtu(&path, &p, VtuFormat::Ascii).is_err());
    assert!(!path.exists());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn pvd_references_the_snapshots() {
    let dir = scratch("pvd");
    let p = piece();
    let entries: Vec<(f64, String)> =
        (0..3).map(|k| (k as f64 * 5e-9, format!("snap_{k:04}.vtu"))).collect();
    for (_, f) in &entries {
        write_vtu(&dir.join(f), &p, VtuFormat::Ascii).unwrap();
    }
    write_pvd(&dir.join("run.pvd"), &entries).unwrap();
    let text = std::fs::read_to_string(dir.join("run.pvd")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    assert_eq!(doc.root_element().attribute("type"), Some("Collection"));
    let sets: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("DataSet")).collect();
    assert_eq!(sets.len(), 3);
    for (s, (t, f)) in sets.iter().zip(&entries) {
        assert_eq!(s.attribute("timestep").unwrap().parse::<f64>().unwrap(), *t);
        assert_eq!(s.attribute("file"), Some(f.as_str()));
        assert!(dir.join(f).exists());
    }
    assert!(pvd_xml(&[(f64::INFINITY, "x.vtu")]).is_err());
    std::fs::remove_dir_all(dir).unwrap();
}
