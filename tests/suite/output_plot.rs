//! Plots: a PNG with the expected header and size; bad input is an error.

use crate::common::scratch;
use shpb_study::output::plot::{figure_size, plot_panels, Panel, PlotError, Series, PANEL_SIZE};

fn panels() -> Vec<Panel> {
    let t: Vec<f64> = (0..=150).map(f64::from).collect();
    let f_i: Vec<f64> = t.iter().map(|&t| 40.0 * (1.0 - (-t / 20.0).exp())).collect();
    let f_t: Vec<f64> =
        t.iter().map(|&t| 38.0 * (1.0 - (-(t - 5.0).max(0.0) / 25.0).exp())).collect();
    let strain: Vec<f64> = (0..100).map(|k| k as f64 * 2e-3).collect();
    let stress: Vec<f64> =
        strain.iter().map(|&e| 626.0 + 1586.0 * e + 415.0 * (1.0 - (-150.0 * e).exp())).collect();
    vec![
        Panel {
            title: "Bar forces".into(),
            x_label: "time t (µs)".into(),
            y_label: "force (kN)".into(),
            series: vec![
                Series::new("f_i incident", t.clone(), f_i),
                Series::new("f_t transmitted", t, f_t),
            ],
            ..Panel::default()
        },
        Panel {
            title: "Yield stress y(α), Eq. 10".into(),
            x_label: "plastic arc length α (1)".into(),
            y_label: "stress (MPa)".into(),
            series: vec![Series::new("42CrMo4, 400 °C", strain, stress)],
            ..Panel::default()
        },
    ]
}

#[test]
fn png_has_valid_header_and_expected_size() {
    let path = scratch("png").join("two.png");
    plot_panels(&path, &panels()).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (2 * PANEL_SIZE.0, PANEL_SIZE.1));
    assert_eq!((w, h), figure_size(2));
    // a blank image compresses to almost nothing; labels and curves do not
    assert!(bytes.len() > 20_000, "{} bytes", bytes.len());
    if std::env::var_os("KEEP_PLOT").is_none() {
        std::fs::remove_file(&path).unwrap();
    }
}

#[test]
fn svg_and_layout() {
    let path = scratch("svg").join("four.svg");
    let four: Vec<Panel> = panels().into_iter().cycle().take(4).collect();
    plot_panels(&path, &four).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("<svg") && text.contains("Bar forces"));
    assert_eq!(figure_size(4), (3 * PANEL_SIZE.0, 2 * PANEL_SIZE.1));
    std::fs::remove_file(&path).unwrap();
}

#[test]
fn bad_input_is_an_error() {
    let dir = scratch("bad");
    let out = |name: &str| dir.join(name);
    assert!(matches!(plot_panels(&out("none.png"), &[]), Err(PlotError::NoPanels)));
    let mut p = panels();
    p[0].series[1].y.pop();
    assert!(matches!(plot_panels(&out("bad.png"), &p), Err(PlotError::LengthMismatch { .. })));
    assert!(!out("bad.png").exists());
    assert!(matches!(plot_panels(&out("x.jpgx"), &panels()), Err(PlotError::UnknownFormat(_))));
    // empty series and non-finite values are drawn without failing
    let mut p = panels();
    p[1].series[0].y[3] = f64::NAN;
    p[0].series.push(Series::default());
    plot_panels(&out("gaps.png"), &p).unwrap();
    std::fs::remove_file(out("gaps.png")).unwrap();
}

#[test]
fn marks_bands_notes_and_line_styles_are_drawn() {
    use shpb_study::output::plot::{palette, Band, LineStyle, Mark};
    let mut p = panels().remove(0);
    p.series[1].style = LineStyle::Dashed;
    let dots = Series::new("dots", vec![20.0, 60.0, 100.0], vec![5.0, 15.0, 25.0]);
    p.series.push(Series { style: LineStyle::Dots, colour: Some(7), ..dots });
    p.marks = vec![
        Mark { x: 75.0, label: "contact".into() },
        Mark { x: f64::NAN, label: "skipped".into() },
    ];
    p.bands = vec![Band { y_min: 10.0, y_max: 20.0, label: "spread".into(), colour: 5 }];
    p.notes = vec!["a note under the title".into()];
    let path = scratch("styles").join("styles.png");
    plot_panels(&path, &[p]).unwrap();
    let img = image::open(&path).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), figure_size(1));
    // the band: its colour at 18 % over white, on a good share of the chart
    let c = palette(5);
    let tint = [c.0, c.1, c.2].map(|v| 255.0 * 0.82 + v as f64 * 0.18);
    let near = |p: &image::Rgb<u8>, want: [f64; 3], tol: f64| {
        (0..3).all(|k| (p.0[k] as f64 - want[k]).abs() <= tol)
    };
    let band = img.pixels().filter(|p| near(p, tint, 3.0)).count();
    assert!(band > 10_000, "{band} band pixels");
    // the dots series: its colour, solid, in the line and the dots
    let d = palette(7);
    let dot = img.pixels().filter(|p| near(p, [d.0, d.1, d.2].map(f64::from), 1.0)).count();
    assert!(dot > 200, "{dot} pixels of the dotted series");
    std::fs::remove_file(&path).unwrap();
}
