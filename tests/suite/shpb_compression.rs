//! The SHPB model against independent answers: frictionless compression follows the
//! homogeneous uniaxial-stress J2 solution; friction raises the force and barrels the specimen;
//! the two surface forces equilibrate; the time step does not change the answer.

use nalgebra::Matrix3;
use shpb_study::material::{
    uniaxial_curve, MaterialParams, RateLaw, RateMeasure, ThermalLaw, UniaxialLoading,
};
use shpb_study::mesh::specimen_mesh;
use shpb_study::mpm::ContactPoints;
use shpb_study::shpb::case::{AutoOr, PenaltyBound};
use shpb_study::shpb::model::{self, ShpbModel};
use shpb_study::shpb::{Case, HistoryRow};

fn small_case(friction: f64, end_time: f64) -> Case {
    let mut case = Case::default();
    case.specimen.mesh = "B1".into();
    case.grid.preset = "G3".into();
    case.contact.friction = friction;
    // These checks measure the paper's point contact (the frictionless test covers both).
    case.contact.points = ContactPoints::MaterialPoints;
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
    (0..p.len()).map(|i| p.def_grad[i] * p.domain[i].volume).sum::<Matrix3<f64>>() / v0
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
        mean_temperature_k: mean(|r| r.mean_temperature_k),
        ..w[0].0
    };
    let f = w.iter().map(|s| s.1).sum::<Matrix3<f64>>() / n;
    (row, f, w.iter().map(|s| s.2).sum::<f64>() / n)
}

/// Worst relative deviations over the plastic part of a frictionless run.
#[derive(Debug)]
struct Deviations {
    /// |f_a / σA0 − 1|
    f_a: f64,
    /// |f_i / (σV/H) − 1|, the discrete equilibrium with the planes H apart
    f_i_volume: f64,
    /// |f_i / σA − 1|, with A the cross-section of the homogeneous solution
    f_i_area: f64,
    /// |f_i − f_t| / f_i
    equilibrium: f64,
    /// lateral stretch against the homogeneous solution, relative to its change
    lateral: f64,
    /// mean temperature rise (mass-weighted, history.csv) against the homogeneous one
    temperature: f64,
}

/// Frictionless compression of `mesh` on G3 for 70 µs with contact on `points`, compared with
/// the homogeneous uniaxial-stress J2 solution at the specimen's mean axial stretch.
fn frictionless_deviations(mesh: &str, points: ContactPoints) -> Deviations {
    let mut case = small_case(0.0, 70e-6);
    case.specimen.mesh = mesh.into();
    case.contact.points = points;
    deviations_from_homogeneous(&case).0
}

/// A frictionless `case` against the homogeneous uniaxial-stress solution at the specimen's
/// mean axial stretch, driven as the planes drive it, at the constant engineering strain rate
/// `v / l0`, from the case's initial temperature (both matter only for a rate- or
/// temperature-dependent law). Also returns the history sampled every 0.5 µs.
fn deviations_from_homogeneous(case: &Case) -> (Deviations, Vec<HistoryRow>) {
    let (mesh, points) = (&case.specimen.mesh, case.contact.points);
    let mut m = build(case);
    // Sample (row, mean F, current volume) every 0.5 µs.
    let mut samples: Vec<(HistoryRow, Matrix3<f64>, f64)> = Vec::new();
    model::run(&mut m, |m| {
        let k = (m.solver.time / 0.5e-6).round();
        if (m.solver.time - k * 0.5e-6).abs() < 0.5 * m.solver.dt {
            let p = &m.solver.particles;
            let volume: f64 = m.symmetry.copies() * (0..p.len()).map(|i| p.volume(i)).sum::<f64>();
            samples.push((m.record(), mean_f(m), volume));
        }
    })
    .expect("stable run");
    let law = case.material.principal_law().expect("law");
    // Compare once the specimen flows plastically (axial strain > 3 %). Elastic stress waves
    // ring on top of the flow stress at this loading rate (period ≈ 2H/c_p ≈ 1.5 µs); compare
    // means over 4 µs windows, which span several periods.
    let plastic: Vec<_> = samples.iter().filter(|(_, f, _)| 1.0 - f[(1, 1)] > 0.03).collect();
    let windows: Vec<(HistoryRow, Matrix3<f64>, f64)> =
        plastic.chunks_exact(8).map(window_mean).collect();
    assert!(windows.len() >= 4, "only {} plastic windows", windows.len());
    let mut d = Deviations {
        f_a: 0.0,
        f_i_volume: 0.0,
        f_i_area: 0.0,
        equilibrium: 0.0,
        lateral: 0.0,
        temperature: 0.0,
    };
    let t0 = case.material.initial_temperature;
    let rel = |value: f64, expected: f64| (value - expected).abs() / expected.abs();
    for (row, f, volume) in &windows {
        let loading = UniaxialLoading {
            strain_rate: Some(case.loading.velocity / m.height0),
            rate_measure: RateMeasure::Engineering,
            initial_temperature: case.material.initial_temperature,
        };
        let point = uniaxial_curve(&law, &[1.0 - f[(1, 1)]], &loading).expect("driver")[0];
        let sigma = point.stress_true_Pa;
        let lateral = 0.5 * (f[(0, 0)] + f[(2, 2)]);
        d.f_a = d.f_a.max(rel(row.f_a_n, sigma * m.area0));
        d.f_i_volume = d.f_i_volume.max(rel(row.f_i_n, sigma * volume / row.height_m));
        d.f_i_area =
            d.f_i_area.max(rel(row.f_i_n, sigma * m.area0 * point.lateral_stretch.powi(2)));
        d.equilibrium = d.equilibrium.max(rel(row.f_t_n, row.f_i_n));
        d.lateral = d.lateral.max(rel(lateral - 1.0, point.lateral_stretch - 1.0));
        d.temperature =
            d.temperature.max(rel(row.mean_temperature_k - t0, point.temperature_K - t0));
    }
    eprintln!(
        "frictionless {mesh} {points:?} at {} m/s: |f_a/σA0 - 1| = {:.4}, |f_i/(σV/H) - 1| = {:.4}, \
         |f_i/σA - 1| = {:.4}, |f_i - f_t|/f_i = {:.4}, lateral stretch {:.4}, mean temperature rise {:.4}",
        case.loading.velocity, d.f_a, d.f_i_volume, d.f_i_area, d.equilibrium, d.lateral, d.temperature
    );
    (d, samples.into_iter().map(|s| s.0).collect())
}

#[test]
fn frictionless_compression_follows_the_homogeneous_j2_solution() {
    // Contact on the material points (the paper). B3 (2700 points) on G3: the deficit of the
    // mean stress below the homogeneous solution is a particle-discretisation effect that
    // shrinks with refinement (measured worst: B1 3.1 %, B3 1.4 %; it does not depend on the
    // grid or the loading rate). The points in contact sit half an element inside the faces,
    // so the discrete equilibrium (virtual work with a linear test field, exact for CPDI)
    // gives f = Σ σ v / H with H the distance of the planes: f_i = σ V / H, not σ A.
    let d = frictionless_deviations("B3", ContactPoints::MaterialPoints);
    assert!(d.f_a < 0.02, "f_a deviates {}", d.f_a);
    assert!(d.f_i_volume < 0.02, "f_i deviates {}", d.f_i_volume);
    assert!(d.f_i_area > 0.04, "f_i unexpectedly equals σA ({})", d.f_i_area);
    assert!(d.equilibrium < 0.02, "f_i and f_t differ by {}", d.equilibrium);
    assert!(d.lateral < 0.05, "lateral stretch deviates {}", d.lateral);
}

#[test]
fn face_and_corner_contact_give_f_i_equal_to_sigma_times_area() {
    // Contact on the domains' face centres (the default) or on their CPDI corners: the planes
    // act on the specimen's faces, so V / H = A and f_i = σ A of the homogeneous solution, and
    // the end layers are loaded at the faces, so even B1 on G3 meets 1 % (measured, corners:
    // f_a 0.05 %, f_i 0.3 %, f_i − f_t 0.4 %). The mean temperature of the adiabatic heating
    // follows the homogeneous β∫y dα/(ρ c_p) within 2 % (measured 0.2 %).
    for points in [ContactPoints::Faces, ContactPoints::Corners] {
        let d = frictionless_deviations("B1", points);
        eprintln!("{points:?}: {d:?}");
        assert!(d.f_a < 0.01, "{points:?}: f_a deviates {}", d.f_a);
        assert!(
            d.temperature < 0.02,
            "{points:?}: the mean temperature rise deviates {}",
            d.temperature
        );
        assert!(d.f_i_area < 0.01, "{points:?}: f_i deviates from σA by {}", d.f_i_area);
        assert!(d.equilibrium < 0.01, "{points:?}: f_i and f_t differ by {}", d.equilibrium);
        assert!(d.lateral < 0.05, "{points:?}: lateral stretch deviates {}", d.lateral);
    }
}

#[test]
fn a_quarter_model_follows_the_homogeneous_solution_as_the_whole_does() {
    // The same check as above on a quarter of B1 (specimen.symmetry = "quarter"): the forces
    // are the whole specimen's (4 × the quarter's), f_a with the whole A0.
    let mut case = small_case(0.0, 70e-6);
    case.contact.points = ContactPoints::Faces;
    case.specimen.symmetry = shpb_study::mesh::Symmetry::Quarter;
    let d = deviations_from_homogeneous(&case).0;
    assert!(d.f_a < 0.01, "f_a deviates {}", d.f_a);
    assert!(d.f_i_area < 0.01, "f_i deviates from σA by {}", d.f_i_area);
    assert!(d.equilibrium < 0.01, "f_i and f_t differ by {}", d.equilibrium);
    assert!(d.lateral < 0.05, "lateral stretch deviates {}", d.lateral);
}

/// The paper's hardening with a Johnson–Cook rate factor (C = 0.1 above 1 1/s) and
/// Johnson–Cook softening from T_ref = 293.15 K, starting at `temperature` (K), in the
/// frictionless B1/G3 case with corner contact at `velocity` (m/s) up to 16 % compression.
fn rate_case(velocity: f64, temperature: f64) -> Case {
    let mut case = small_case(0.0, 0.16 * 4e-3 / velocity);
    case.contact.points = ContactPoints::Corners;
    case.loading.velocity = velocity;
    case.material = MaterialParams {
        rate_law: RateLaw::JohnsonCook,
        rate_sensitivity: 0.1,
        reference_strain_rate: 1.0,
        thermal_law: ThermalLaw::JohnsonCook,
        reference_temperature: 293.15,
        initial_temperature: temperature,
        ..MaterialParams::default()
    };
    case
}

/// `field` at the axial engineering strain `strain` (linear interpolation in the history of a
/// specimen of height `height0`, m).
fn at_strain(rows: &[HistoryRow], height0: f64, strain: f64, field: fn(&HistoryRow) -> f64) -> f64 {
    let eng = |r: &HistoryRow| r.displacement_m / height0;
    let k = rows
        .windows(2)
        .position(|w| eng(&w[0]) <= strain && strain <= eng(&w[1]))
        .expect("strain reached");
    let (a, b) = (&rows[k], &rows[k + 1]);
    field(a) + (field(b) - field(a)) * (strain - eng(a)) / (eng(b) - eng(a))
}

#[test]
fn rate_and_temperature_show_in_f_a_as_the_homogeneous_solution_predicts() {
    // Each run follows the homogeneous solution at its rate and temperature within 1 % (as the
    // paper's law does with corner contact; measured ≤ 0.3 % for f_a, ≤ 0.5 % for f_i, ≤ 0.5 %
    // for the mean temperature rise), so the rate effect between two incident velocities and
    // the softening of a heated specimen are those of the law (measured: f_a ratio 1.0364
    // against 1.0363 homogeneous, 0.6232 against 0.6225).
    let cases = [
        ("cold, 10.6 m/s", rate_case(10.6476, 293.15)),
        ("cold, 21.3 m/s", rate_case(2.0 * 10.6476, 293.15)),
        ("heated to 873 K, 10.6 m/s", rate_case(10.6476, 873.15)),
    ];
    let mut histories = Vec::new();
    for (name, case) in &cases {
        let (d, rows) = deviations_from_homogeneous(case);
        assert!(d.f_a < 0.01, "{name}: f_a deviates {}", d.f_a);
        assert!(d.f_i_area < 0.01, "{name}: f_i deviates from σA by {}", d.f_i_area);
        assert!(
            d.temperature < 0.02,
            "{name}: the mean temperature rise deviates {}",
            d.temperature
        );
        histories.push(rows);
    }
    // The effects themselves, at 15 % engineering strain (f_a averaged over ±0.5 % strain).
    let force = |k: usize| {
        let rows = &histories[k];
        (0..=10)
            .map(|i| at_strain(rows, 4e-3, 0.145 + 0.001 * f64::from(i), |r| r.f_a_n))
            .sum::<f64>()
            / 11.0
    };
    let (slow, fast, hot) = (force(0), force(1), force(2));
    let law = cases[0].1.material.principal_law().unwrap();
    let sigma = |velocity: f64, temperature: f64| {
        let loading = UniaxialLoading {
            strain_rate: Some(velocity / 4e-3),
            rate_measure: RateMeasure::Engineering,
            initial_temperature: temperature,
        };
        uniaxial_curve(&law, &[0.15], &loading).unwrap()[0].stress_true_Pa
    };
    let rate_effect = (fast / slow, sigma(2.0 * 10.6476, 293.15) / sigma(10.6476, 293.15));
    let softening = (hot / slow, sigma(10.6476, 873.15) / sigma(10.6476, 293.15));
    eprintln!(
        "f_a at 15 %: {slow:.0} N (10.6 m/s), {fast:.0} N (21.3 m/s), {hot:.0} N (873 K); \
         rate effect {:.4} (homogeneous {:.4}), softening {:.4} (homogeneous {:.4})",
        rate_effect.0, rate_effect.1, softening.0, softening.1
    );
    assert!(rate_effect.0 > 1.03 && (rate_effect.0 - rate_effect.1).abs() < 0.005);
    assert!(softening.0 < 0.8 && (softening.0 - softening.1).abs() < 0.005);
}

/// Run `case` to the end; return the history rows of the last `window` seconds and the model.
fn run_tail(case: &Case, window: f64) -> (Vec<HistoryRow>, ShpbModel) {
    let mut m = build(case);
    let mut rows = Vec::new();
    let end = case.loading.end_time;
    model::run(&mut m, |m| {
        if m.solver.time >= end - window {
            rows.push(m.record());
        }
    })
    .expect("stable run");
    (rows, m)
}

fn mean(rows: &[HistoryRow], f: fn(&HistoryRow) -> f64) -> f64 {
    rows.iter().map(f).sum::<f64>() / rows.len() as f64
}

/// Radius of the specimen at mid-height over its radius at the faces (largest corner radius in
/// the middle tenth of the height, over that in the tenths next to the faces).
fn barrel_ratio(m: &ShpbModel) -> f64 {
    let p = &m.solver.particles;
    let corners: Vec<_> = (0..p.len()).flat_map(|i| p.corners(i)).collect();
    let (lo, hi) = corners
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| (a.min(c.y), b.max(c.y)));
    let h = hi - lo;
    let radius_in = |from: f64, to: f64| {
        corners
            .iter()
            .filter(|c| c.y >= lo + from * h && c.y <= lo + to * h)
            .map(|c| c.x.hypot(c.z))
            .fold(0.0, f64::max)
    };
    radius_in(0.45, 0.55) / radius_in(0.0, 0.1).max(radius_in(0.9, 1.0))
}

#[test]
fn friction_raises_the_force_and_barrels_the_specimen() {
    // The paper's 150 µs on B1/G3, dt = "auto"; f_i averaged over the last 5 µs.
    let results: Vec<(f64, f64, f64)> = [0.0, 0.05, 0.35]
        .iter()
        .map(|&mu| {
            let (rows, m) = run_tail(&small_case(mu, 150e-6), 5e-6);
            (mu, mean(&rows, |r| r.f_i_n), barrel_ratio(&m))
        })
        .collect();
    for (mu, f_i, barrel) in &results {
        eprintln!("μ = {mu}: f_i = {f_i:.1} N, mid-height / face radius = {barrel:.4}");
    }
    let [(_, f0, b0), (_, f_low, b_low), (_, f_high, b_high)] = results[..] else { unreachable!() };
    assert!(
        f_high > f_low && f_low >= f0 * 0.999,
        "f_i does not grow with μ: {f0} {f_low} {f_high}"
    );
    // Friction holds the faces back: the barrel grows with μ. Even at μ = 0 the faces spread
    // less than the middle (measured ratio 1.08 on B1): the contact acts on the material points,
    // half an element inside the faces, so the end layers carry less load and flow less (the
    // paper's point contact; see docs/contact.md).
    assert!(
        b_low > b0 && b_high > b_low + 0.05,
        "barrel does not grow with μ: {b0} {b_low} {b_high}"
    );
}

#[test]
fn auto_time_step_gives_the_fixed_step_forces() {
    // The paper's dt = 5e-9 s against dt = "auto" (about 8× larger here) over 60 µs on B0/G2.
    let mut fixed = small_case(0.1, 60e-6);
    fixed.specimen.mesh = "B0".into();
    fixed.grid.preset = "G2".into();
    fixed.time.dt = AutoOr::Value(5e-9);
    let mut auto = fixed.clone();
    auto.time.dt = AutoOr::Auto(shpb_study::shpb::case::AutoKeyword::Auto);
    let (rows_fixed, m_fixed) = run_tail(&fixed, 10e-6);
    let (rows_auto, m_auto) = run_tail(&auto, 10e-6);
    let f_fixed = mean(&rows_fixed, |r| r.f_i_n);
    let f_auto = mean(&rows_auto, |r| r.f_i_n);
    let diff = (f_auto - f_fixed).abs() / f_fixed;
    eprintln!(
        "dt {:e} s: f_i = {f_fixed:.2} N; dt {:e} s: f_i = {f_auto:.2} N; difference {:.3} %",
        m_fixed.solver.dt,
        m_auto.solver.dt,
        diff * 100.0
    );
    assert!(m_auto.solver.dt > 4.0 * m_fixed.solver.dt);
    assert!(diff < 0.01, "f_i differs by {diff}");
}

/// `mesh` on G2 with face contact, μ = 0.1, `dt = "auto"`, the paper's travel (1.6 mm) at
/// 40 m/s in 40 µs.
fn fast_faces_case(mesh: &str) -> Case {
    let mut case = small_case(0.1, 40e-6);
    case.specimen.mesh = mesh.into();
    case.grid.preset = "G2".into();
    case.loading.velocity = 40.0;
    case.contact.points = ContactPoints::Faces;
    case.time.dt = AutoOr::Auto(shpb_study::shpb::case::AutoKeyword::Auto);
    case
}

#[test]
fn nodal_bound_step_keeps_the_fixed_step_forces_at_1_8_times_the_point_spring_step() {
    // B4/G2 with face contact, the paper's travel (1.6 mm) at 40 m/s: the lightest contact
    // point's spring limit 2√(m/2κ) is far below the grid's, yet the springs act on grid nodes
    // that carry several points' mass; the nodal bound (the default contact.penalty_bound =
    // "nodal") counts that mass, binds the step here, and its step gives the forces of
    // dt = 5e-9 s. (Beyond it, not in general: on B4/G2 at 1.11 × it f_i is 4.9 % high over the
    // whole 150 µs; studies/numerics/nodal-bound.toml.)
    let mut fixed = fast_faces_case("B4");
    fixed.time.dt = AutoOr::Value(5e-9);
    let nodal = fast_faces_case("B4");
    let mut points = nodal.clone();
    points.contact.penalty_bound = PenaltyBound::Points;
    let (rows_fixed, _) = run_tail(&fixed, 1e-7);
    let (rows, m) = run_tail(&nodal, 1e-7);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    let point_step = build(&points).solver.dt;
    let (f_fixed, f) = (rows_fixed.last().expect("a row").f_i_n, rows.last().expect("a row").f_i_n);
    let (dt, limits) = (m.solver.dt, m.stable_dt);
    eprintln!(
        "final f_i: {f_fixed:.1} N at 5e-9 s, {f:.1} N at {dt:e} s (nodal bound {:e} s, grid {:e} s); \
         the point bound's step {point_step:e} s",
        limits.penalty, limits.grid
    );
    // The springs' nodal bound binds the default step (0.9 of it, rounded to whole steps),
    // below the grid's 0.5 h/c_p and 1.8 × the step the point bound allows.
    assert!((dt - 0.9 * limits.penalty).abs() < 1e-2 * dt, "{dt:e} s");
    assert!(dt < 0.5 * limits.grid, "{dt:e} s");
    assert!(dt > 1.7 * point_step, "{dt:e} s vs {point_step:e} s");
    // Measured −0.24 %; the bound is the accuracy gate of `bench --solution` (0.5 %).
    let diff = (f / f_fixed - 1.0).abs();
    assert!(diff < 0.005, "f_i {f} N vs {f_fixed} N ({diff:e})");
}

#[test]
fn the_running_check_of_the_contact_springs_keeps_the_default_step_within_their_bound() {
    // B4/G2 with face contact, where the springs' nodal bound binds the default step: every
    // SPRING_CHECK_STEPS steps the run bounds the springs in contact then on the nodal masses
    // then; once both ends hold springs the lowest is recorded, and the default's step (0.9 ×
    // the start's bound) stays below it, so nothing is warned (measured 0.80 × the lowest).
    let mut case = small_case(0.1, 150e-6);
    case.grid.preset = "G2".into();
    case.contact.points = ContactPoints::Faces;
    case.specimen.mesh = "B4".into();
    let mut m = build(&case);
    for _ in 0..20 * model::SPRING_CHECK_STEPS {
        m.step().expect("stable");
    }
    let lowest = m.spring_step.expect("springs in contact").lowest_s;
    let ratio = m.solver.dt / lowest;
    eprintln!("dt {:e} s, lowest springs' step {lowest:e} s ({ratio:.3} ×)", m.solver.dt);
    assert!(ratio < 0.95, "dt {:e} s, springs {lowest:e} s", m.solver.dt);
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
}
