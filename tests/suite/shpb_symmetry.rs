//! Symmetric models (`specimen.symmetry`) against the whole specimen: a mirror-symmetric
//! specimen under symmetric loading moves symmetrically, so a half or a quarter on mirror
//! planes must give the whole model's forces, energies and bar records up to round-off.

use nalgebra::Vector3;
use shpb_study::mesh::{hex, specimen_mesh, Symmetry};
use shpb_study::mpm::ContactPoints;
use shpb_study::output::vtu::VtuPiece;
use shpb_study::shpb::case::{AutoKeyword, AutoOr, LoadingKind};
use shpb_study::shpb::model::{self, ShpbModel};
use shpb_study::shpb::snapshot;
use shpb_study::shpb::Case;
use shpb_study::shpb::{BAR_HISTORY_COLUMNS, HISTORY_COLUMNS};
use std::collections::HashMap;

/// B1 (n = 6) on G3 with friction, faces, dt "auto", for `end_time` s.
fn case(symmetry: Symmetry, end_time: f64) -> Case {
    let mut case = Case::default();
    case.specimen.mesh = "B1".into();
    case.specimen.symmetry = symmetry;
    case.grid.preset = "G3".into();
    case.contact.friction = 0.3;
    case.contact.points = ContactPoints::Faces;
    case.loading.end_time = end_time;
    case.time.dt = AutoOr::Auto(AutoKeyword::Auto);
    case
}

/// Every 20th history row of `case` and the model at its end.
fn history(case: &Case) -> (Vec<Vec<f64>>, ShpbModel) {
    let s = &case.specimen;
    let mesh = specimen_mesh(&s.mesh, s.diameter, s.height).expect("preset mesh");
    let mut m = ShpbModel::new(case, &mesh).expect("valid case");
    let mut rows = Vec::new();
    model::run(&mut m, |m| {
        if m.solver.steps.is_multiple_of(20) {
            rows.push(m.record().values());
        }
    })
    .expect("stable run");
    (rows, m)
}

/// The largest deviation of `part` from `whole`, per column, relative to the column's largest
/// magnitude in `whole`; with the column names.
fn deviations(whole: &[Vec<f64>], part: &[Vec<f64>]) -> Vec<(usize, f64)> {
    assert_eq!(whole.len(), part.len(), "same steps");
    (0..whole[0].len())
        .map(|k| {
            let scale = whole.iter().map(|r| r[k].abs()).fold(0.0, f64::max);
            let worst =
                whole.iter().zip(part).map(|(a, b)| (a[k] - b[k]).abs()).fold(0.0, f64::max);
            (k, if scale > 0.0 { worst / scale } else { worst })
        })
        .collect()
}

fn assert_same(whole: &[Vec<f64>], part: &[Vec<f64>], what: &str) {
    let worst = deviations(whole, part).into_iter().map(|(_, d)| d).fold(0.0, f64::max);
    eprintln!("{what}: worst column deviation {worst:e} of its range");
    for (k, d) in deviations(whole, part) {
        // Measured 2e-12 to 2e-11 (round-off of the sums' different order).
        assert!(d < 1e-9, "{what}: history column {k} deviates by {d:e} of its range");
    }
}

#[test]
fn half_and_quarter_models_give_the_whole_specimens_history_with_friction() {
    let (whole, whole_model) = history(&case(Symmetry::None, 20e-6));
    let last = whole.last().expect("rows");
    assert!(last[1] > 1e4, "in contact and yielding: f_i = {} N", last[1]);
    let n = whole_model.solver.particles.len() as f64;
    let whole_cells = cells(&snapshot(&whole_model));
    for symmetry in [Symmetry::Half, Symmetry::Quarter] {
        let (part, model) = history(&case(symmetry, 20e-6));
        assert_eq!(model.solver.particles.len() as f64 * symmetry.copies(), n, "{symmetry:?}");
        assert_same(&whole, &part, symmetry.name());
        // The snapshot with the mirror images is the whole specimen's, cell for cell.
        assert_same_cells(&whole_cells, &cells(&snapshot(&model)), symmetry.name());
    }
}

/// Per cell of a snapshot: its centroid (m), volume (m³) and cell data (all arrays' values).
fn cells(piece: &VtuPiece) -> Vec<([f64; 3], f64, Vec<f64>)> {
    (0..piece.cells.len())
        .map(|c| {
            let corners = piece.cells[c].map(|a| Vector3::from(piece.points[a]));
            let centroid = corners.iter().sum::<Vector3<f64>>() / 8.0;
            let data = piece
                .cell_data
                .iter()
                .flat_map(|d| d.values[c * d.components..(c + 1) * d.components].iter().copied());
            (centroid.into(), hex::volume(&corners), data.collect())
        })
        .collect()
}

/// The cells of `part` (a symmetric model's snapshot) match those of `whole` one to one by
/// centroid (within 1e-9 m), with positive volumes equal to theirs and the same data
/// (within 1e-7 of each component's largest magnitude in `whole`; measured 1.1e-9, in the
/// lateral stress, whose round-off is that of the axial stress, 20 × larger).
fn assert_same_cells(
    whole: &[([f64; 3], f64, Vec<f64>)],
    part: &[([f64; 3], f64, Vec<f64>)],
    what: &str,
) {
    assert_eq!(whole.len(), part.len(), "{what}: cells");
    let key = |c: &[f64; 3]| c.map(|x| (x * 1e9).round() as i64);
    let mut by_centroid: HashMap<[i64; 3], usize> = HashMap::new();
    for (k, cell) in part.iter().enumerate() {
        by_centroid.insert(key(&cell.0), k);
    }
    let scale: Vec<f64> = (0..whole[0].2.len())
        .map(|j| whole.iter().map(|c| c.2[j].abs()).fold(f64::MIN_POSITIVE, f64::max))
        .collect();
    let mut worst: f64 = 0.0;
    for (centroid, volume, data) in whole {
        let k = key(centroid);
        let near = (0..27).find_map(|n: i64| {
            by_centroid.get(&[k[0] + n / 9 - 1, k[1] + (n / 3) % 3 - 1, k[2] + n % 3 - 1])
        });
        let Some(&m) = near else { panic!("{what}: no cell at {centroid:?}") };
        let (_, v, d) = &part[m];
        assert!(*v > 0.0 && (v - volume).abs() < 1e-9 * volume, "{what}: volume {v} vs {volume}");
        for j in 0..data.len() {
            let dev = (d[j] - data[j]).abs() / scale[j];
            assert!(dev < 1e-7, "{what}: cell data {j} at {centroid:?} deviates by {dev:e}");
            worst = worst.max(dev);
        }
    }
    eprintln!("{what}: worst cell data deviation {worst:e} of its component's range");
}

#[test]
fn a_quarter_between_bars_gives_the_whole_specimens_bar_records() {
    let bars = |symmetry: Symmetry| {
        let mut c = case(symmetry, 60e-6);
        c.loading.kind = LoadingKind::Bars;
        c.output.snapshots = 0;
        c
    };
    let (whole, _) = history(&bars(Symmetry::None));
    let (quarter, _) = history(&bars(Symmetry::Quarter));
    assert!(whole.last().expect("rows")[1] > 1e3, "the pulse reached the specimen");
    assert_eq!(whole[0].len(), HISTORY_COLUMNS.len() + BAR_HISTORY_COLUMNS.len());
    assert_same(&whole, &quarter, "quarter between bars");
}

#[test]
fn a_mesh_without_faces_on_the_planes_or_off_the_axis_is_refused_by_name() {
    let mut odd = case(Symmetry::Quarter, 1e-6);
    odd.specimen.mesh = "B0".into();
    let err = odd.check_consistency().expect_err("B0 crosses the planes").to_string();
    assert!(err.contains("specimen.symmetry") && err.contains("B0"), "{err}");
    let mut mesh = specimen_mesh("B1", 4e-3, 4e-3).expect("mesh");
    mesh.nodes.iter_mut().for_each(|x| x.x += 2e-4);
    let err = ShpbModel::new(&case(Symmetry::Half, 1e-6), &mesh).err().expect("off the axis");
    assert!(err.to_string().contains("not mirror-symmetric about the plane x = 0"), "{err}");
    // The grid is checked against the whole specimen: G0's 2.5 mm cells exceed the quarter's
    // 2 mm radius, not the 4 mm diameter.
    let mut coarse = case(Symmetry::Quarter, 1e-6);
    (coarse.specimen.mesh, coarse.grid.preset) = ("B5".into(), "G0".into());
    let mesh = specimen_mesh("B5", 4e-3, 4e-3).expect("mesh");
    if let Err(e) = ShpbModel::new(&coarse, &mesh) {
        panic!("a quarter of B5 on G0: {e}");
    }
}
