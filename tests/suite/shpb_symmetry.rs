//! Symmetric models (`specimen.symmetry`) against the whole specimen: a mirror-symmetric
//! specimen under symmetric loading moves symmetrically, so a half or a quarter on mirror
//! planes must give the whole model's forces, energies and bar records up to round-off.

use shpb_study::mesh::{specimen_mesh, Symmetry};
use shpb_study::mpm::ContactPoints;
use shpb_study::shpb::case::{AutoKeyword, AutoOr, LoadingKind};
use shpb_study::shpb::model::{self, ShpbModel};
use shpb_study::shpb::summary::{BAR_HISTORY_COLUMNS, HISTORY_COLUMNS};
use shpb_study::shpb::Case;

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

/// Every 20th history row of `case` and its number of material points.
fn history(case: &Case) -> (Vec<Vec<f64>>, usize) {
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
    (rows, m.solver.particles.len())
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
        // Measured 3e-13 (round-off of the sums' different order).
        assert!(d < 1e-9, "{what}: history column {k} deviates by {d:e} of its range");
    }
}

#[test]
fn half_and_quarter_models_give_the_whole_specimens_history_with_friction() {
    let (whole, n) = history(&case(Symmetry::None, 20e-6));
    let last = whole.last().expect("rows");
    assert!(last[1] > 1e4, "in contact and yielding: f_i = {} N", last[1]);
    for symmetry in [Symmetry::Half, Symmetry::Quarter] {
        let (part, points) = history(&case(symmetry, 20e-6));
        assert_eq!(points as f64 * symmetry.copies(), n as f64, "{symmetry:?} points");
        assert_same(&whole, &part, symmetry.name());
    }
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
}
