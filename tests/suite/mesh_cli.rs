//! `shpb-study mesh`: reported counts and volume against independent answers, VTU output,
//! exit codes.

use std::f64::consts::PI;
use std::process::Command;

fn run(args: &[&str]) -> (i32, String, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_shpb-study")).arg("mesh").args(args).output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    (out.status.code().unwrap_or(-1), text(out.stdout), text(out.stderr))
}

fn value(stdout: &str, key: &str) -> f64 {
    let line = stdout
        .lines()
        .find(|l| l.starts_with(key))
        .unwrap_or_else(|| panic!("no `{key}` in {stdout}"));
    line[key.len()..].split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn reports_b3_and_writes_vtu() {
    let vtu = crate::common::scratch("b3").join("b3.vtu");
    let (code, out, err) = run(&["B3", "-o", vtu.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    // B3: n = 10, m = 2, L = 15 → 15 · (100 + 80) = 2700 elements, 8 vertices each (Table 2)
    assert_eq!(value(&out, "material points (elements):"), 2700.0);
    assert_eq!(value(&out, "CPDI vertices (8 per element):"), 21600.0);
    // inscribed 40-gon: V = h · 20 r² sin(2π/40), printed to 7 significant digits
    let (r, h) = (2e-3, 4e-3);
    let polygon = h * 20.0 * r * r * (2.0 * PI / 40.0).sin();
    assert!((value(&out, "volume_m3:") / polygon - 1.0).abs() < 1e-6);
    assert!((value(&out, "pi r^2 h_m3:") / (PI * r * r * h) - 1.0).abs() < 1e-6);
    let doc_text = std::fs::read_to_string(&vtu).unwrap();
    let doc = roxmltree::Document::parse(&doc_text).unwrap();
    let piece = doc.descendants().find(|n| n.has_tag_name("Piece")).unwrap();
    assert_eq!(piece.attribute("NumberOfCells"), Some("2700"));
    let vol = doc.descendants().find(|n| n.attribute("Name") == Some("volume_m3")).unwrap();
    let sum: f64 = vol.text().unwrap().split_whitespace().map(|t| t.parse::<f64>().unwrap()).sum();
    assert!((sum / polygon - 1.0).abs() < 1e-12);
    std::fs::remove_file(vtu).unwrap();
}

#[test]
fn reads_msh_and_rejects_bad_input() {
    let msh = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/two_bricks.msh");
    let (code, out, _) = run(&[msh]);
    assert_eq!(code, 0);
    assert_eq!(value(&out, "material points (elements):"), 2.0);
    assert!((value(&out, "volume_m3:") - 5.75e-9).abs() < 1e-15);
    let (code, _, err) = run(&["B7"]);
    assert_eq!(code, 2);
    assert!(err.contains("B0..B6"), "{err}");
    let (code, _, err) = run(&["B1", "--height=0"]);
    assert_eq!(code, 2);
    assert!(err.contains("height"), "{err}");
    // the output folder would have to be created inside a file: bad input, refused before work
    let (code, _, err) = run(&["B0", "-o", &format!("{msh}/x.vtu")]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a folder"), "{err}");
}
