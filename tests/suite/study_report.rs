//! The study report and Fig. 11 from a small real friction study: report.html parses as XML,
//! needs no network (every image is a data: URI), every image decodes to a drawn PNG, every row
//! of summary.csv is in its table; `gather` writes it again; Fig. 11 and the final forces are
//! drawn, and more friction gives a larger final f_i.

use shpb_study::output::plot::grid_size;
use shpb_study::study::{
    expand, gather, run_study, spread_percent, RunOptions, SolverRunner, StudySpec,
};
use shpb_study::study::{FINAL_FORCES_PLOT, FORCES_PLOT, FRICTION_PLOT, REPORT_FILE};
use std::path::Path;

const STUDY: &str = r#"
name = "report"
[base]
name = "report"
specimen.mesh = "B0"
grid.preset = "G2"
loading.end_time = 12e-6
time.dt = "auto"
output.snapshots = 0
[sweep]
"contact.friction" = [0.0, 0.15, 0.3]
"#;

/// The bytes of a `data:image/png;base64,` URI.
fn data_uri_png(src: &str) -> Vec<u8> {
    use base64::Engine;
    let data = src
        .strip_prefix("data:image/png;base64,")
        .unwrap_or_else(|| panic!("not an embedded PNG: {}", &src[..src.len().min(60)]));
    base64::engine::general_purpose::STANDARD.decode(data).expect("base64")
}

fn csv_case_ids(out: &Path) -> Vec<String> {
    let csv = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    csv.lines().skip(1).map(|l| l.split(',').next().unwrap().to_string()).collect()
}

/// Parse report.html and check it; returns (images, table rows' first cells).
fn check_report(out: &Path) -> (usize, Vec<String>) {
    let html = std::fs::read_to_string(out.join(REPORT_FILE)).unwrap();
    let doc = roxmltree::Document::parse_with_options(
        &html,
        roxmltree::ParsingOptions { allow_dtd: true, ..Default::default() },
    )
    .expect("report.html is well-formed");
    // nothing is fetched: no scripts, links, or sources other than embedded data
    for node in doc.descendants().filter(|n| n.is_element()) {
        assert!(
            !["script", "link", "iframe", "object"].contains(&node.tag_name().name()),
            "{:?}",
            node.tag_name()
        );
        for attr in node.attributes() {
            if matches!(attr.name(), "src" | "href") {
                assert!(
                    attr.value().starts_with("data:"),
                    "{}={}",
                    attr.name(),
                    &attr.value()[..attr.value().len().min(60)]
                );
            }
        }
    }
    let mut images = 0;
    for img in doc.descendants().filter(|n| n.has_tag_name("img")) {
        let png = data_uri_png(img.attribute("src").unwrap());
        let decoded = image::load_from_memory(&png).expect("image decodes").to_rgb8();
        let coloured = decoded.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        assert!(
            decoded.width() >= 500 && coloured > 5_000,
            "{:?}: {}x{}, {coloured} coloured",
            img.attribute("alt"),
            decoded.width(),
            decoded.height()
        );
        images += 1;
    }
    let rows: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("tr"))
        .filter_map(|tr| {
            tr.children()
                .find(|c| c.has_tag_name("td"))
                .and_then(|td| td.text())
                .map(str::to_string)
        })
        .collect();
    (images, rows)
}

#[test]
fn a_real_friction_study_writes_fig11_and_a_self_contained_report() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("study_report");
    let _ = std::fs::remove_dir_all(&out);
    let spec = StudySpec::from_text(STUDY, &out.join("report.toml")).unwrap();
    let cases = expand(&spec).unwrap();
    let opts = RunOptions { jobs: Some(2), ..RunOptions::default() };
    let report = run_study(&spec, &cases, &out, &SolverRunner, &opts).unwrap();
    assert_eq!(report.failed, 0);
    // f_i and f_a side by side; Fig. 11 and the final forces one panel each
    for (plot, size) in [
        (FORCES_PLOT, grid_size(2, 2)),
        (FRICTION_PLOT, grid_size(1, 1)),
        (FINAL_FORCES_PLOT, grid_size(1, 1)),
    ] {
        let img = image::open(out.join(plot)).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), size, "{plot}");
        assert!(img.pixels().filter(|p| p.0 != [255, 255, 255]).count() > 10_000, "{plot} blank");
    }
    // the friction study sweeps neither mesh nor grid: no Fig. 12
    assert!(!out.join("fig12_convergence.png").exists());

    // 3 study plots + per case its specimen picture and its forces
    let (images, rows) = check_report(&out);
    assert_eq!(images, 3 + 2 * cases.len());
    let ids = csv_case_ids(&out);
    assert_eq!(ids.len(), cases.len());
    assert_eq!(rows, ids, "every summary.csv row is in the report's table, in order");

    // more friction holds the faces: a larger final f_i (the paper's Fig. 11 trend)
    let final_fi: Vec<f64> = cases
        .iter()
        .map(|c| {
            shpb_study::shpb::RunSummary::read(&out.join("cases").join(&c.id)).unwrap().final_f_i_n
        })
        .collect();
    assert!(final_fi.windows(2).all(|w| w[1] > w[0]), "{final_fi:?}");
    let (spread, lo, hi) = spread_percent(&final_fi).unwrap();
    assert!(
        (spread - 100.0 * (final_fi[2] - final_fi[0]) / final_fi[0]).abs() < 1e-9
            && lo == final_fi[0]
            && hi == final_fi[2]
    );
    eprintln!("final f_i over μ = 0, 0.15, 0.3 at 12 µs: {final_fi:.0?} N, spread {spread:.2} %");

    // gather rebuilds the report from the folders alone
    std::fs::remove_file(out.join(REPORT_FILE)).unwrap();
    assert_eq!(gather(&spec, &cases, &out).unwrap(), 0);
    let (again, rows_again) = check_report(&out);
    assert_eq!((again, rows_again), (images, ids));
}
