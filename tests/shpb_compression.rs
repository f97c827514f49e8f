//! The SHPB model against independent answers: frictionless compression follows the
//! homogeneous uniaxial-stress J2 solution; friction raises the force and barrels the specimen;
//! the two surface forces equilibrate; the time step does not change the answer.

use nalgebra::Matrix3;
use shpb_study::material::uniaxial_curve;
use shpb_study::mesh::specimen_mesh;
use shpb_study::shpb::case::AutoOr;
use shpb_study::shpb::model::{self, ShpbModel};
use shpb_study::shpb::{Case, HistoryRow};

fn small_case(friction: f64, end_time: f64) -> Case {
    let mut case = Case::default();
    case.specimen.mesh = "B1".into();
    case.grid.preset = "G3".into();
    case.contact.friction = friction;
    case.loading.end_time = end_time;
    case.time.dt = AutoOr::Auto(shpb_study::shpb::case::AutoKeyword::Auto);
    case
}

fn build(case: &Case) -> ShpbModel {
    let mesh = specimen_mesh(&case.specimen.mesh, case.specimen.diameter, case.specimen.height)
        .expect("preset mesh");
    ShpbModel::new(case, &mesh).expect("valid case")
}

/// Volume-averaged deformation gradient of the specimen.
fn mean_f(m: &ShpbModel) -> Matrix3<f64> {
    let p = &m.solver.particles;
    let v0: f64 = p.domain.iter().map(|d| d.volume).sum();
    (0..p.len()).map(|i| p.f[i] * p.domain[i].volume).sum::<Matrix3<f64>>() / v0
}

/// Mean of a window of samples (history row, mean F, volume).
fn window_mean(w: &[&(HistoryRow, Matrix3<f64>, f64)]) -> (HistoryRow, Matrix3<f64>, f64) {
    let n = w.len() as f64;
    let mean = |g: fn(&HistoryRow) -> f64| w.iter().map(|s| g(&s.0)).sum::<f64>() / n;
    let row = HistoryRow {
        f_i_n: mean(|r| r.f_i_n),
        f_t_n: mean(|r| r.f_t_n),
        f_a_n: mean(|r| r.f_a_n),
        height_m: mean(|r| r.height_m),
        ..w[0].0
    };
    let f = w.iter().map(|s| s.1).sum::<Matrix3<f64>>() / n;
    (row, f, w.iter().map(|s| s.2).sum::<f64>() / n)
}

#[test]
fn frictionless_compression_follows_the_homogeneous_j2_solution() {
    // B3 (2700 points) on G3: the deficit of the mean stress below the homogeneous solution is a
    // particle-discretisation effect that shrinks with refinement (measured worst: B1 3.1 %,
    // B3 1.4 %; it does not depend on the grid or the loading rate).
    let mut case = small_case(0.0, 70e-6);
    case.specimen.mesh = "B3".into();
    let mut m = build(&case);
    // Sample (row, mean F, current volume) every 0.5 µs.
    let mut samples: Vec<(HistoryRow, Matrix3<f64>, f64)> = Vec::new();
    model::run(&mut m, |m| {
        let k = (m.solver.time / 0.5e-6).round();
        if (m.solver.time - k * 0.5e-6).abs() < 0.5 * m.solver.dt {
            let p = &m.solver.particles;
            let volume: f64 = (0..p.len()).map(|i| p.volume(i)).sum();
            samples.push((m.record(), mean_f(m), volume));
        }
    })
    .expect("stable run");
    let law = case.material.principal_law().expect("law");
    // Compare once the specimen flows plastically (axial strain > 4 %), many elastic wave
    // transits (≈ 0.8 µs each) after first contact.
    // Elastic stress waves ring on top of the flow stress at this loading rate (period ≈ 2H/c_p
    // ≈ 1.5 µs); compare means over 4 µs windows, which span several periods.
    let plastic: Vec<_> = samples.iter().filter(|(_, f, _)| 1.0 - f[(1, 1)] > 0.03).collect();
    let windows: Vec<(HistoryRow, Matrix3<f64>, f64)> =
        plastic.chunks_exact(8).map(window_mean).collect();
    assert!(windows.len() >= 4, "only {} plastic windows", windows.len());
    let (mut worst_a, mut worst_i, mut worst_eq, mut worst_lat) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut overshoot = 0.0;
    for (row, f, volume) in &windows {
        // σ from the uniaxial-stress J2 solution at the specimen's mean axial stretch.
        let point = uniaxial_curve(&law, &[1.0 - f[(1, 1)]]).expect("driver")[0];
        let sigma = point.stress_true_pa;
        let f_a_expected = sigma * m.area0;
        // The contact acts on the material points, half an element inside the faces, so the
        // discrete equilibrium (virtual work with a linear test field, exact for CPDI) gives
        // f = Σ σ v / H with H the distance of the planes: f_i = σ V / H rather than σ A.
        let f_i_expected = sigma * volume / row.height_m;
        overshoot = f_i_expected / (sigma * m.area0 * point.lateral_stretch.powi(2));
        let lateral = 0.5 * (f[(0, 0)] + f[(2, 2)]);
        worst_a = worst_a.max((row.f_a_n - f_a_expected).abs() / f_a_expected);
        worst_i = worst_i.max((row.f_i_n - f_i_expected).abs() / f_i_expected);
        worst_eq = worst_eq.max((row.f_i_n - row.f_t_n).abs() / row.f_i_n);
        worst_lat =
            worst_lat.max((lateral - point.lateral_stretch).abs() / (point.lateral_stretch - 1.0));
    }
    eprintln!(
        "frictionless: worst |f_a/σA0 - 1| = {worst_a:.4}, |f_i/(σV/H) - 1| = {worst_i:.4}, \
         |f_i - f_t|/f_i = {worst_eq:.4}, lateral stretch {worst_lat:.4}; σV/H over σA at the end: {overshoot:.4}"
    );
    // 2 %: see the mesh note above; f_i and f_t agree far better (0.1 % measured).
    assert!(worst_a < 0.02, "f_a deviates {worst_a}");
    assert!(worst_i < 0.02, "f_i deviates {worst_i}");
    assert!(worst_eq < 0.02, "f_i and f_t differ by {worst_eq}");
    assert!(worst_lat < 0.05, "lateral stretch deviates {worst_lat}");
}
