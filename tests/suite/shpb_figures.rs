//! The figures of a run, from small real runs, decoded back: the force plot and the picture of
//! the deformed specimen have their size and are not blank; the colour bar spans the field's
//! minimum to maximum; frictionless compression with corner contact is one colour within 2 %;
//! the moment of contact is the physical one (the wave transit for corner contact, the half
//! element for point contact); aligned at it, the curves of B0…B3 overlay within the spread of
//! their final forces, and Fig. 12 draws them.

use image::RgbImage;
use shpb_study::mesh::specimen_mesh;
use shpb_study::mpm::ContactPoints;
use shpb_study::output::picture::{
    colour_map, inverse_colour_map, PixelBox, BAR_WIDTH, PANEL_WIDTH, ROW_HEIGHT, TITLE_HEIGHT,
};
use shpb_study::output::plot::{figure_size, grid_size};
use shpb_study::shpb::case::{AutoKeyword, AutoOr};
use shpb_study::shpb::read_vtu;
use shpb_study::shpb::{render_run, RenderOptions};
use shpb_study::shpb::{render_specimen, Force, ForceAxis, ForceHistory};
use shpb_study::shpb::{run_case, Case, ContactOnset, RunSummary};
use shpb_study::study::store::CaseRecord;
use shpb_study::study::{write_study_plots, CONVERGENCE_PLOT};
use std::path::{Path, PathBuf};

fn fresh(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("figures").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn case(mesh: &str, grid: &str, points: ContactPoints, friction: f64, end_time: f64) -> Case {
    let mut case = Case { name: format!("{mesh}-{grid}"), ..Case::default() };
    case.specimen.mesh = mesh.into();
    case.grid.preset = grid.into();
    case.contact.points = points;
    case.contact.friction = friction;
    case.loading.end_time = end_time;
    case.time.dt = AutoOr::Auto(AutoKeyword::Auto);
    case
}

fn run(case: &Case, dir: &Path) -> RunSummary {
    let summary = run_case(case, dir, &|_| {}).expect("case sets up");
    assert!(summary.is_ok(), "{:?}", summary.error);
    summary
}

fn decode(path: &Path) -> RgbImage {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgb8()
}

/// Not blank: more than `fraction` of the pixels are not white, in more than 20 colours.
fn assert_drawn(img: &RgbImage, fraction: f64, what: &str) {
    let coloured = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    let mut colours: Vec<[u8; 3]> = img.pixels().map(|p| p.0).collect();
    colours.sort();
    colours.dedup();
    let share = coloured as f64 / (img.width() * img.height()) as f64;
    assert!(
        share > fraction && colours.len() > 20,
        "{what}: {share:.3} coloured, {} colours",
        colours.len()
    );
}

fn pixel(img: &RgbImage, b: &PixelBox, x: u32, y: u32) -> [u8; 3] {
    img.get_pixel(b.x + x, b.y + y).0
}

/// The values of a drawn field region: every pixel of the colour map, mapped back onto the
/// colour bar's range (white background and grey outlines are skipped).
fn decoded_values(img: &RgbImage, b: &PixelBox, min: f64, max: f64) -> Vec<f64> {
    let mut values = Vec::new();
    for y in 0..b.height {
        for x in 0..b.width {
            let rgb = pixel(img, b, x, y);
            if rgb == [255, 255, 255] {
                continue;
            }
            let (t, distance) = inverse_colour_map(rgb);
            if distance <= 3 {
                values.push(min + t * (max - min));
            }
        }
    }
    values
}

/// The white pixels inside the box around the non-white pixels of region `b`.
fn section_holes(img: &RgbImage, b: &PixelBox) -> usize {
    let drawn_at = |x: u32, y: u32| pixel(img, b, x, y) != [255, 255, 255];
    let (xs, ys): (Vec<u32>, Vec<u32>) = (0..b.height)
        .flat_map(|y| (0..b.width).map(move |x| (x, y)))
        .filter(|&(x, y)| drawn_at(x, y))
        .unzip();
    let (Some(x0), Some(x1)) = (xs.iter().min(), xs.iter().max()) else { return usize::MAX };
    let (y0, y1) = (ys.iter().min().unwrap_or(&0), ys.iter().max().unwrap_or(&0));
    (*y0..=*y1)
        .flat_map(|y| (*x0..=*x1).map(move |x| (x, y)))
        .filter(|&(x, y)| !drawn_at(x, y))
        .count()
}

/// (α, y(α) in Pa) of a frictionless uniaxial compression of `case`'s specimen to time `t`:
/// the fixed point of α = ln(l0 / (l0 − v·t)) − y(α) / E.
fn uniaxial_flow_stress(case: &Case, t: f64) -> (f64, f64) {
    let m = &case.material;
    let y = |a: f64| {
        m.saturation_stress
            + (m.yield_stress - m.saturation_stress) * (-m.hardening_exponent * a).exp()
            + m.linear_hardening * a
    };
    let l0 = case.specimen.height;
    let strain = (l0 / (l0 - case.loading.velocity * t)).ln();
    let mut alpha = strain;
    for _ in 0..50 {
        alpha = strain - y(alpha) / m.youngs_modulus;
    }
    (alpha, y(alpha))
}

#[test]
fn frictionless_corner_compression_draws_one_colour_and_a_bar_from_min_to_max() {
    // B1 on G3, μ = 0, contact on the corners: homogeneous compression, plastic after ~3 µs.
    let dir = fresh("uniform");
    let mut c = case("B1", "G3", ContactPoints::Corners, 0.0, 30e-6);
    c.output.snapshots = 2;
    let summary = run(&c, &dir);

    // forces.png: one panel, drawn
    let forces = decode(&dir.join("forces.png"));
    assert_eq!(forces.dimensions(), figure_size(1));
    assert_drawn(&forces, 0.05, "forces.png");

    // specimen.png (written by run): two field rows of section, view and colour bar
    let picture = decode(&dir.join("specimen.png"));
    let expected = (2 * PANEL_WIDTH + BAR_WIDTH, TITLE_HEIGHT + 2 * ROW_HEIGHT);
    assert_eq!(picture.dimensions(), expected);
    assert_drawn(&picture, 0.2, "specimen.png");

    // the last snapshot read back and drawn again: the bar spans the data's min and max
    let piece = read_vtu(&dir.join("snapshot_0002.vtu")).unwrap();
    let von_mises: Vec<f64> = piece
        .cell_data
        .iter()
        .find(|a| a.name == "von_mises_Pa")
        .unwrap()
        .values
        .iter()
        .map(|v| v * 1e-6)
        .collect();
    let (lo, hi) = von_mises
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let path = dir.join("again.png");
    let drawn = render_specimen(&path, "again", &piece).unwrap();
    let row = drawn.rows[0];
    assert_eq!((row.min, row.max), (lo, hi), "colour bar range = data min/max (MPa)");
    let img = decode(&path);
    assert_eq!(img.dimensions(), drawn.size);
    let bar = row.colour_bar;
    assert_eq!(pixel(&img, &bar, bar.width / 2, 0), colour_map(1.0), "bar top = colour of the max");
    assert_eq!(
        pixel(&img, &bar, bar.width / 2, bar.height - 1),
        colour_map(0.0),
        "bar bottom = colour of the min"
    );

    // the section is one colour within 2 %: its pixels map back to values within 2 % of their mean
    let values = decoded_values(&img, &row.section, row.min, row.max);
    let area = (row.section.width * row.section.height) as usize;
    assert!(values.len() > area / 5, "{} of {area} section pixels show the field", values.len());
    let mean = values.iter().sum::<f64>() / values.len() as f64;
    let worst = values.iter().map(|v| (v / mean - 1.0).abs()).fold(0.0, f64::max);
    eprintln!("frictionless B1 corners at {:.1} µs: section von Mises {mean:.1} MPa, worst pixel {:.4} off (data {lo:.1}…{hi:.1} MPa)", summary.time_reached_s * 1e6, worst);
    assert!(worst < 0.02, "section not uniform: {worst}");
    assert!(mean > 900.0, "the specimen flows plastically: {mean} MPa");
    // against the analytic homogeneous compression: uniaxial stress, so von Mises = the flow
    // stress y(α) of Eq. 10, with α the logarithmic strain ln(l0 / l) of the plane's travel
    // v·t less the elastic part y / E
    let (alpha, flow) = uniaxial_flow_stress(&c, summary.time_reached_s);
    eprintln!("analytic: α = {alpha:.4}, y(α) = {:.1} MPa", flow * 1e-6);
    assert!((mean / (flow * 1e-6) - 1.0).abs() < 0.02, "{mean} MPa vs y(α) = {flow} Pa");
    // and the plastic strain row shows that α within 3 % (the elastic strain of Neo-Hooke is
    // not exactly y / E, and the bar's colours resolve ~0.1 % of its range)
    let plastic = drawn.rows[1];
    let alphas = decoded_values(&img, &plastic.section, plastic.min, plastic.max);
    let alpha_mean = alphas.iter().sum::<f64>() / alphas.len() as f64;
    eprintln!("section α {alpha_mean:.4} vs analytic {alpha:.4}");
    assert!((alpha_mean / alpha - 1.0).abs() < 0.03, "section α {alpha_mean} vs {alpha}");

    // render DIR draws every snapshot and the force plot again
    let rendered =
        render_run(&dir, &RenderOptions { axis: ForceAxis::Strain, experiment: None }).unwrap();
    assert_eq!(rendered.pictures.len(), 4, "3 snapshots and specimen.png: {:?}", rendered.pictures);
    assert!(rendered.forces);
    for k in 0..3 {
        assert_eq!(decode(&dir.join(format!("snapshot_{k:04}.png"))).dimensions(), expected);
    }
    // the section through the axis (through cell faces at z = 0 of the symmetric mesh) is a
    // full rectangle, undeformed and at the end: within the box of its drawn pixels, no hole
    for k in [0, 2] {
        let holes = section_holes(&decode(&dir.join(format!("snapshot_{k:04}.png"))), &row.section);
        assert_eq!(holes, 0, "holes in the section of snapshot {k}");
    }
    assert_drawn(&decode(&dir.join("forces.png")), 0.05, "forces.png over strain");
}

#[test]
fn the_moment_of_contact_is_the_wave_transit_or_the_half_element() {
    // Corner contact: s_i touches at once; s_t feels the load when the elastic wave has
    // crossed the specimen, after l0 / c_p; the grid smears the wave front over about one
    // cell, so its foot may arrive up to dy / c_p earlier.
    let dir = fresh("onset_corners");
    let c = case("B0", "G2", ContactPoints::Corners, 0.1, 8e-6);
    let s = run(&c, &dir);
    let onset = s.onset.expect("held");
    let material = c.material.build().unwrap();
    let c_p = (material.p_wave_modulus() / material.density()).sqrt();
    let transit = c.specimen.height / c_p;
    let resolution = c.output.history_interval + 2.0 * s.dt_s;
    let smear = c.grid_spacing().unwrap()[1] / c_p;
    eprintln!(
        "corners: onset {:.3} µs, l0/c_p = {:.3} µs, first contact {:.3} µs",
        onset.time_s * 1e6,
        transit * 1e6,
        onset.first_contact_s * 1e6
    );
    let early = transit - smear - resolution;
    assert!(
        onset.time_s >= early && onset.time_s <= transit + resolution,
        "onset {} vs transit {transit}",
        onset.time_s
    );
    assert!(onset.first_contact_s <= resolution, "s_i touches at once: {}", onset.first_contact_s);
    assert!(
        (onset.height_m - (c.specimen.height - c.loading.velocity * onset.time_s)).abs() < 1e-9
    );

    // Point contact: s_i first meets the top material points after travelling the gap between
    // the top face and them, (l0 − max y_p) / v; on B0 the specimen bounces off and is held later.
    let dir = fresh("onset_points");
    let c = case("B0", "G2", ContactPoints::MaterialPoints, 0.1, 55e-6);
    let s = run(&c, &dir);
    let onset = s.onset.expect("held");
    let mesh = specimen_mesh("B0", c.specimen.diameter, c.specimen.height).unwrap();
    let top = mesh
        .cells
        .iter()
        .map(|cell| cell.iter().map(|&n| mesh.nodes[n].y).sum::<f64>() / 8.0)
        .fold(f64::NEG_INFINITY, f64::max);
    let gap = (c.specimen.height - top) / c.loading.velocity;
    eprintln!(
        "points: first contact {:.2} µs, gap / v = {:.2} µs, held from {:.2} µs",
        onset.first_contact_s * 1e6,
        gap * 1e6,
        onset.time_s * 1e6
    );
    assert!((onset.first_contact_s - gap).abs() <= c.output.history_interval + 2.0 * s.dt_s);
    assert!(
        onset.time_s > onset.first_contact_s + 10e-6,
        "the B0 specimen bounces off before it is held"
    );
    // held from the onset on, not in the row before
    let history = ForceHistory::from_table(
        &shpb_study::signal::Table::parse(
            &std::fs::read_to_string(dir.join("history.csv")).unwrap(),
        )
        .unwrap(),
    )
    .unwrap();
    let k = history.time_s.iter().position(|&t| t == onset.time_s).unwrap();
    let held =
        |i: usize| history.f_i_n[i] > onset.threshold_n && history.f_t_n[i] > onset.threshold_n;
    assert!((k..history.time_s.len()).all(held) && !held(k - 1));
    assert_eq!(
        ContactOnset::find(&history.time_s, &history.f_i_n, &history.f_t_n, &history.height_m),
        Some(onset)
    );
}

/// Linear interpolation of `f` over increasing `t` at `x` (inside the record).
fn at(t: &[f64], f: &[f64], x: f64) -> f64 {
    let k = t.partition_point(|&s| s < x).clamp(1, t.len() - 1);
    let w = (x - t[k - 1]) / (t[k] - t[k - 1]);
    f[k - 1] + w * (f[k] - f[k - 1])
}

/// (max − min) / mean.
fn spread(v: &[f64]) -> f64 {
    let (lo, hi) =
        v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    (hi - lo) / (v.iter().sum::<f64>() / v.len() as f64)
}

#[test]
fn aligned_curves_of_b0_to_b3_overlay_within_the_mesh_convergence_spread() {
    // The paper's point contact on G3: the onsets differ by mesh (half an element each face).
    let root = fresh("meshes");
    let meshes = ["B0", "B1", "B2", "B3"];
    let mut records = Vec::new();
    let mut runs = Vec::new();
    for mesh in meshes {
        let dir = root.join("cases").join(mesh);
        let mut c = case(mesh, "G3", ContactPoints::MaterialPoints, 0.1, 80e-6);
        c.output.snapshots = 0;
        let s = run(&c, &dir);
        let history = ForceHistory::from_table(
            &shpb_study::signal::Table::parse(
                &std::fs::read_to_string(dir.join("history.csv")).unwrap(),
            )
            .unwrap(),
        )
        .unwrap();
        runs.push((s.onset.expect("held"), history));
        records.push(CaseRecord {
            case_id: mesh.into(),
            params: vec![("specimen.mesh".into(), mesh.into())],
            dir,
        });
    }
    let onsets: Vec<f64> = runs.iter().map(|(o, _)| o.time_s * 1e6).collect();
    let tau_end =
        runs.iter().map(|(o, h)| h.time_s.last().unwrap() - o.time_s).fold(f64::INFINITY, f64::min);
    // f_i of each mesh at time τ since its onset, and at the same absolute time
    let aligned = |tau: f64| -> Vec<f64> {
        runs.iter().map(|(o, h)| at(&h.time_s, &h.f_i_n, o.time_s + tau)).collect()
    };
    let latest = runs.iter().map(|(o, _)| o.time_s).fold(0.0, f64::max);
    let unaligned = |tau: f64| -> Vec<f64> {
        runs.iter().map(|(_, h)| at(&h.time_s, &h.f_i_n, latest + tau)).collect()
    };
    let convergence = spread(&aligned(tau_end));
    // after the impact transient (10 µs), on 100 instants up to the common end
    let taus: Vec<f64> = (0..=100).map(|k| 10e-6 + (tau_end - 10e-6) * k as f64 / 100.0).collect();
    let worst_aligned = taus.iter().map(|&t| spread(&aligned(t))).fold(0.0, f64::max);
    let worst_unaligned = taus.iter().map(|&t| spread(&unaligned(t))).fold(0.0, f64::max);
    eprintln!(
        "B0..B3 point contact on G3: onsets {onsets:.1?} µs; final f_i spread {convergence:.4} at {:.1} µs after onset; \
         aligned worst {worst_aligned:.4}, unaligned worst {worst_unaligned:.4}",
        tau_end * 1e6
    );
    assert!(onsets.windows(2).all(|w| w[0] > w[1]), "finer meshes touch earlier: {onsets:?}");
    assert!(
        worst_aligned <= 1.05 * convergence + 1e-3,
        "aligned {worst_aligned} vs convergence spread {convergence}"
    );
    assert!(
        worst_unaligned > 3.0 * worst_aligned,
        "alignment matters: {worst_unaligned} vs {worst_aligned}"
    );

    // Fig. 12 of these runs: one f_i and one f_a panel, two per row, drawn
    let written = write_study_plots(&root, &records, None).unwrap();
    assert!(written.contains(&CONVERGENCE_PLOT), "{written:?}");
    let fig12 = decode(&root.join(CONVERGENCE_PLOT));
    assert_eq!(fig12.dimensions(), grid_size(2, 2));
    assert_drawn(&fig12, 0.05, "fig12");
    // the aligned series start at the onset: the first drawn point is at τ = 0
    let (o, h) = &runs[0];
    let series = h.series(Force::Incident, ForceAxis::Onset, Some(o), "B0").unwrap();
    assert_eq!(series.x[0], 0.0);
    assert!(series.y[0] * 1e3 > o.threshold_n);
}
