//! Pictures of a cell field on hexahedra (PNG), without ParaView: for every field one row of a
//! section through the plane z = `section_z` and a view of the outer surface from +z, cells
//! filled by the field's value, with a colour bar whose ends are the field's minimum and
//! maximum.
//!
//! The geometry is plain: points and 8-node cells (VTK hexahedron order) in the x–y plane of
//! the picture, x to the right, y up. Each cell is cut into six tetrahedra around its diagonal
//! 0–6; a section is the union of the tetrahedra's planar cuts, and the view is a depth-buffered
//! raster of the cells' faces (nearest to +z wins), with each cell's outline darkened so the
//! deformed mesh shows. Cells are drawn in one flat colour each ([`colour_map`] of the value
//! scaled to the bar's range), so a picture can be read back pixel by pixel.

mod raster;

use super::plot::{register_font, PlotError, FONT};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use raster::{Frame, Raster};
use std::path::Path;

/// Height of one field row in pixels.
pub const ROW_HEIGHT: u32 = 460;
/// Width of the section and of the view panel in pixels.
pub const PANEL_WIDTH: u32 = 430;
/// Width of the colour bar panel in pixels.
pub const BAR_WIDTH: u32 = 170;
/// Height of the title strip above the rows in pixels.
pub const TITLE_HEIGHT: u32 = 44;
/// Colour of a cell whose value is not finite (outside the colour map).
pub const NO_VALUE: [u8; 3] = [150, 150, 150];

/// Control points of the colour map (viridis): dark blue-violet at the minimum through
/// green to yellow at the maximum; lightness grows monotonically, so it reads in grey too.
const MAP: [[u8; 3]; 9] = [
    [68, 1, 84],
    [71, 44, 122],
    [59, 81, 139],
    [44, 113, 142],
    [33, 144, 141],
    [39, 173, 129],
    [92, 200, 99],
    [170, 220, 50],
    [253, 231, 37],
];

/// The colour of `t` in [0, 1] (clamped): piecewise linear through the viridis control points.
pub fn colour_map(t: f64) -> [u8; 3] {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let s = t * (MAP.len() - 1) as f64;
    let k = (s.floor() as usize).min(MAP.len() - 2);
    let f = s - k as f64;
    std::array::from_fn(|c| {
        let (a, b) = (MAP[k][c] as f64, MAP[k + 1][c] as f64);
        (a + f * (b - a)).round() as u8
    })
}

/// The `t` in [0, 1] whose colour is nearest to `rgb`, and the squared RGB distance to it
/// (a distance of a few units means `rgb` is a colour of the map).
pub fn inverse_colour_map(rgb: [u8; 3]) -> (f64, u32) {
    const STEPS: usize = 1024;
    (0..=STEPS)
        .map(|k| {
            let t = k as f64 / STEPS as f64;
            let c = colour_map(t);
            let d: u32 = (0..3).map(|i| (c[i] as i32 - rgb[i] as i32).pow(2) as u32).sum();
            (t, d)
        })
        .min_by_key(|&(_, d)| d)
        .unwrap_or((0.0, u32::MAX))
}

/// One cell field to draw: a value per cell, in the display unit named by `unit`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellField {
    /// What it is, e.g. `"von Mises stress"`.
    pub name: String,
    /// Display unit of `values`, e.g. `"MPa"` (`"1"` for dimensionless).
    pub unit: String,
    /// One value per cell (non-finite values are drawn in [`NO_VALUE`] grey).
    pub values: Vec<f64>,
}

/// The geometry of a picture: points (m) and hexahedra as 8 indices into them.
#[derive(Clone, Copy, Debug)]
pub struct Cells<'a> {
    /// Point coordinates, m.
    pub points: &'a [[f64; 3]],
    /// 8-node cells in VTK hexahedron order.
    pub cells: &'a [[usize; 8]],
}

/// A rectangle of the picture in pixels (origin top left).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PixelBox {
    /// Left edge.
    pub x: u32,
    /// Top edge.
    pub y: u32,
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
}

/// Where one field's row was drawn and which range its colour bar spans.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FieldRow {
    /// The colour bar's lower end: the smallest finite value (0 without one).
    pub min: f64,
    /// The colour bar's upper end: the largest finite value (`min` if all are equal).
    pub max: f64,
    /// The section's drawing area.
    pub section: PixelBox,
    /// The surface view's drawing area.
    pub view: PixelBox,
    /// The colour bar's gradient: colour_map(1) along its top row, colour_map(0) at the bottom.
    pub colour_bar: PixelBox,
}

/// What [`draw_cell_fields`] drew.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FieldPicture {
    /// Picture size in pixels (width, height).
    pub size: (u32, u32),
    /// One row per field, in order.
    pub rows: Vec<FieldRow>,
}

/// Draw `fields` over `cells` into the PNG at `path` (atomically: a temporary sibling, then
/// renamed): a `title` strip, then per field the section at z = `section_z` (m), the view
/// from +z and the colour bar; lengths on the axes in mm.
pub fn draw_cell_fields(
    path: &Path,
    title: &str,
    cells: Cells,
    fields: &[CellField],
    section_z: f64,
) -> Result<FieldPicture, PlotError> {
    check(path, cells, fields)?;
    register_font()?;
    let size = (2 * PANEL_WIDTH + BAR_WIDTH, TITLE_HEIGHT + ROW_HEIGHT * fields.len() as u32);
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    // the bitmap encoder picks the image format from the extension, so keep it last
    let tmp = dir.join(format!(".{name}.tmp{}.png", std::process::id()));
    let drawn = draw(&tmp, size, title, cells, fields, section_z);
    match drawn {
        Ok(rows) => {
            std::fs::rename(&tmp, path)?;
            Ok(FieldPicture { size, rows })
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

fn check(path: &Path, cells: Cells, fields: &[CellField]) -> Result<(), PlotError> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("png") {
        return Err(PlotError::UnknownFormat(path.display().to_string()));
    }
    if fields.is_empty() {
        return Err(PlotError::NoPanels);
    }
    if let Some(c) = cells.cells.iter().position(|c| c.iter().any(|&i| i >= cells.points.len())) {
        return Err(PlotError::Draw(format!(
            "cell {c} refers to a point beyond the {} points",
            cells.points.len()
        )));
    }
    match fields.iter().find(|f| f.values.len() != cells.cells.len()) {
        Some(f) => Err(PlotError::LengthMismatch {
            panel: f.name.clone(),
            series: "cells".into(),
            x: cells.cells.len(),
            y: f.values.len(),
        }),
        None => Ok(()),
    }
}

fn draw(
    tmp: &Path,
    size: (u32, u32),
    title: &str,
    cells: Cells,
    fields: &[CellField],
    section_z: f64,
) -> Result<Vec<FieldRow>, PlotError> {
    let root = BitMapBackend::new(tmp, size).into_drawing_area();
    let err = |e: DrawingAreaErrorKind<_>| PlotError::Draw(e.to_string());
    root.fill(&WHITE).map_err(err)?;
    let (head, body) = root.split_vertically(TITLE_HEIGHT);
    let title_style =
        TextStyle::from((FONT, 22).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    head.draw_text(title, &title_style, (14, TITLE_HEIGHT as i32 / 2)).map_err(err)?;
    let mm: Vec<[f64; 3]> = cells.points.iter().map(|p| p.map(|v| v * 1e3)).collect();
    let mm_cells = Cells { points: &mm, cells: cells.cells };
    let extent = Extent::of(&mm);
    let mut rows = Vec::new();
    for (area, field) in body.split_evenly((fields.len(), 1)).iter().zip(fields) {
        rows.push(draw_row(area, mm_cells, field, &extent, section_z * 1e3).map_err(err)?);
    }
    root.present().map_err(err)?;
    Ok(rows)
}

/// The x–y box (mm) around all points, padded by 6 %.
#[derive(Clone, Copy, Debug)]
struct Extent {
    x: (f64, f64),
    y: (f64, f64),
}

impl Extent {
    fn of(points: &[[f64; 3]]) -> Extent {
        let range = |d: usize| {
            let finite = points.iter().map(|p| p[d]).filter(|v| v.is_finite());
            let (lo, hi) = finite
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
            if lo > hi {
                return (0.0, 1.0);
            }
            let pad = 0.06 * (hi - lo).max(1e-9);
            (lo - pad, hi + pad)
        };
        Extent { x: range(0), y: range(1) }
    }
}

/// The range of a colour bar over `values`: the finite min and max; degenerate (min = max)
/// when all finite values are equal, (0, 0) without any.
fn value_range(values: &[f64]) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| (lo.min(v), hi.max(v)));
    if lo > hi {
        (0.0, 0.0)
    } else {
        (lo, hi)
    }
}

/// Where `v` sits in the range (0 at min, 1 at max; ½ for a degenerate range).
fn fraction(v: f64, (lo, hi): (f64, f64)) -> f64 {
    if hi > lo {
        (v - lo) / (hi - lo)
    } else {
        0.5
    }
}

fn draw_row<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    cells: Cells,
    field: &CellField,
    extent: &Extent,
    section_z: f64,
) -> Result<FieldRow, DrawingAreaErrorKind<DB::ErrorType>> {
    let range = value_range(&field.values);
    let colours: Vec<[u8; 3]> = field
        .values
        .iter()
        .map(|&v| if v.is_finite() { colour_map(fraction(v, range)) } else { NO_VALUE })
        .collect();
    let (left, bar) = area.split_horizontally(2 * PANEL_WIDTH);
    let (section_area, view_area) = left.split_horizontally(PANEL_WIDTH);
    let unit = if field.unit == "1" { String::new() } else { format!(" ({})", field.unit) };
    let section = draw_shape(
        &section_area,
        &format!("{}{unit}, section z = {:.1} mm", field.name, section_z),
        extent,
        |raster| raster.section(cells, &colours, section_z),
    )?;
    let view = draw_shape(&view_area, "outer surface seen from +z", extent, |raster| {
        raster.surface(cells, &colours);
        raster.darken_outlines();
    })?;
    let colour_bar = draw_colour_bar(&bar, range, &field.unit)?;
    Ok(FieldRow { min: range.0, max: range.1, section, view, colour_bar })
}

/// A chart in mm with equal scales on both axes whose plotting area is filled by `paint`;
/// returns the plotting area's box in the picture.
fn draw_shape<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    extent: &Extent,
    paint: impl FnOnce(&mut Raster),
) -> Result<PixelBox, DrawingAreaErrorKind<DB::ErrorType>> {
    let build = |x: std::ops::Range<f64>, y: std::ops::Range<f64>| {
        ChartBuilder::on(area)
            .caption(caption, (FONT, 15))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(52)
            .build_cartesian_2d(x, y)
    };
    let probe = build(extent.x.0..extent.x.1, extent.y.0..extent.y.1)?;
    let (w, h) = probe.plotting_area().dim_in_pixel();
    let (dx, dy) = (extent.x.1 - extent.x.0, extent.y.1 - extent.y.0);
    let scale = (w as f64 / dx).min(h as f64 / dy); // pixels per mm, the same both ways
    let (cx, cy) = (0.5 * (extent.x.0 + extent.x.1), 0.5 * (extent.y.0 + extent.y.1));
    let (half_w, half_h) = (0.5 * w as f64 / scale, 0.5 * h as f64 / scale);
    let mut chart = build(cx - half_w..cx + half_w, cy - half_h..cy + half_h)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (mm)")
        .label_style((FONT, 12))
        .axis_desc_style((FONT, 13))
        .draw()?;
    let y_label = TextStyle::from((FONT, 13).into_font()).pos(Pos::new(HPos::Left, VPos::Bottom));
    let plot = chart.plotting_area().strip_coord_spec();
    let (px, py) = plot.get_base_pixel();
    let (ax, ay) = area.get_base_pixel();
    area.draw_text("y (mm)", &y_label, (px - ax - 40, py - ay - 4))?;
    let mut raster = Raster::new(w, h, Frame { x0: cx - half_w, y1: cy + half_h, scale });
    paint(&mut raster);
    if let Some(image) = BitMapElement::with_owned_buffer((0, 0), (w, h), raster.rgb) {
        plot.draw(&image)?;
    }
    Ok(pixel_box(plot.get_base_pixel(), (w, h)))
}

/// The box of `size` pixels at `base` (the backend's pixel of its top-left corner).
fn pixel_box(base: (i32, i32), (width, height): (u32, u32)) -> PixelBox {
    PixelBox { x: base.0.max(0) as u32, y: base.1.max(0) as u32, width, height }
}

/// The colour bar: a vertical gradient from colour_map(0) at `range.0` (bottom) to
/// colour_map(1) at `range.1` (top), labelled in `unit`; returns the gradient's box.
fn draw_colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    range: (f64, f64),
    unit: &str,
) -> Result<PixelBox, DrawingAreaErrorKind<DB::ErrorType>> {
    let (lo, hi) = range;
    let pad = if hi > lo { 0.0 } else { lo.abs().max(1.0) * 1e-3 };
    let digits = label_digits(lo, hi);
    let label = move |v: &f64| format!("{v:.digits$}");
    let mut chart = ChartBuilder::on(area)
        .margin_top(74)
        .margin_bottom(52)
        .margin_left(12)
        .margin_right(30)
        .y_label_area_size(0)
        .right_y_label_area_size(80)
        .build_cartesian_2d(0.0..1.0, lo - pad..hi + pad)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(if hi > lo { 6 } else { 0 })
        .y_label_formatter(&label)
        .label_style((FONT, 12))
        .draw()?;
    let plot = chart.plotting_area().strip_coord_spec();
    let (w, h) = plot.dim_in_pixel();
    let mut rgb = Vec::with_capacity((w * h * 3) as usize);
    for row in 0..h {
        let t = if h > 1 { 1.0 - row as f64 / (h - 1) as f64 } else { 0.5 };
        let c = colour_map(t);
        for _ in 0..w {
            rgb.extend_from_slice(&c);
        }
    }
    if let Some(image) = BitMapElement::with_owned_buffer((0, 0), (w, h), rgb) {
        plot.draw(&image)?;
    }
    let (px, py) = plot.get_base_pixel();
    let (ax, ay) = area.get_base_pixel();
    let ends = TextStyle::from((FONT, 13).into_font());
    let at = |dy: i32| (px - ax, py - ay + dy);
    let unit = if unit == "1" { "(1)".to_string() } else { format!("({unit})") };
    area.draw_text(&unit, &ends.pos(Pos::new(HPos::Left, VPos::Bottom)), at(-26))?;
    area.draw_text(
        &format!("max {}", label(&hi)),
        &ends.pos(Pos::new(HPos::Left, VPos::Bottom)),
        at(-6),
    )?;
    let bottom = h as i32 + 6;
    area.draw_text(
        &format!("min {}", label(&lo)),
        &ends.pos(Pos::new(HPos::Left, VPos::Top)),
        at(bottom),
    )?;
    Ok(pixel_box((px, py), (w, h)))
}

/// Decimals that tell the bar's labels apart: about three significant digits of the range.
fn label_digits(lo: f64, hi: f64) -> usize {
    let span =
        if hi > lo { (hi - lo).max(hi.abs().max(lo.abs()) * 1e-4) } else { hi.abs().max(1.0) };
    (2.0 - span.log10().floor()).clamp(0.0, 6.0) as usize
}

#[cfg(test)]
mod tests {
    use super::raster::*;
    use super::*;

    #[test]
    fn colour_map_ends_and_inverse() {
        assert_eq!(colour_map(0.0), MAP[0]);
        assert_eq!(colour_map(1.0), MAP[8]);
        assert_eq!(colour_map(-3.0), MAP[0]);
        for k in 0..=20 {
            let t = k as f64 / 20.0;
            let (back, d) = inverse_colour_map(colour_map(t));
            assert!(d <= 1 && (back - t).abs() < 0.01, "t = {t}: {back} at distance {d}");
        }
    }

    #[test]
    fn a_unit_cube_cut_through_its_middle_is_a_unit_square() {
        // cut of the six tetrahedra of [0,1]³ at z = 0.5: total area 1
        let p: [[f64; 3]; 8] = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
        ];
        let mut area = 0.0;
        for tet in TETS {
            let cut = tet_cut(&tet.map(|a| p[a]), 0.5);
            assert!(cut.is_empty() || cut.len() == 3 || cut.len() == 4);
            for k in 1..cut.len().saturating_sub(1) {
                area += 0.5 * edge_function(cut[0], cut[k], cut[k + 1]).abs();
            }
        }
        assert!((area - 1.0).abs() < 1e-12, "{area}");
    }

    #[test]
    fn raster_fills_pixel_centres_inside_and_keeps_the_nearest() {
        let frame = Frame { x0: 0.0, y1: 10.0, scale: 1.0 };
        let mut r = Raster::new(10, 10, frame);
        // a 10 × 10 square of two triangles at depth 0, then a nearer one over its left half
        let sq = |z: f64, x1: f64| {
            [[0.0, 0.0, z], [x1, 0.0, z], [x1, 10.0, z], [0.0, 10.0, z]].map(|p| frame.pixel(p))
        };
        let far = sq(0.0, 10.0);
        r.triangle([far[0], far[1], far[2]], [1, 1, 1], 0);
        r.triangle([far[0], far[2], far[3]], [1, 1, 1], 0);
        assert!(r.cell.iter().all(|&c| c == 0), "every pixel centre is covered once");
        let near = sq(1.0, 5.0);
        r.triangle([near[0], near[1], near[2]], [2, 2, 2], 1);
        r.triangle([near[0], near[2], near[3]], [2, 2, 2], 1);
        assert_eq!(r.cell.iter().filter(|&&c| c == 1).count(), 50);
        // drawn again behind: nothing changes
        let back = sq(-1.0, 10.0);
        r.triangle([back[0], back[1], back[2]], [3, 3, 3], 2);
        assert!(!r.cell.contains(&2));
    }

    #[test]
    fn a_plane_through_cell_faces_cuts_both_neighbours_inside() {
        let cell = |lo: f64| [lo, lo, lo, lo, lo + 1.0, lo + 1.0, lo + 1.0, lo + 1.0];
        let cut = |lo: f64| cell_cut_height(&cell(lo), 0.0);
        let near = |z: Option<f64>, expected: f64| z.is_some_and(|z| (z - expected).abs() < 1e-12);
        // the face between [-1, 0] and [0, 1] at z = 0, its corners scattered by 1e-9
        assert!(near(cut(1e-9), 1e-9 + 0.25), "{:?}", cut(1e-9));
        assert!(near(cut(-1.0 - 1e-9), -1e-9 - 0.25), "{:?}", cut(-1.0 - 1e-9));
        // a plane through the middle cuts there, and a cell a layer away is missed
        assert_eq!(cut(-0.5), Some(0.0));
        assert_eq!(cut(1.0), None);
        assert_eq!(cell_cut_height(&[0.0; 8], 0.0), None);
    }

    #[test]
    fn range_and_fraction() {
        assert_eq!(value_range(&[3.0, f64::NAN, 1.0, 2.0]), (1.0, 3.0));
        assert_eq!(value_range(&[f64::NAN]), (0.0, 0.0));
        assert_eq!(fraction(2.0, (1.0, 3.0)), 0.5);
        assert_eq!(fraction(7.0, (7.0, 7.0)), 0.5);
        assert_eq!(label_digits(0.0, 1200.0), 0);
        assert_eq!(label_digits(0.0, 0.3), 3);
    }
}
