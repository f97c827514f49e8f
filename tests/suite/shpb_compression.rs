//! The SHPB model against independent answers: frictionless compression follows the
//! homogeneous uniaxial-stress J2 solution; friction raises the force and barrels the specimen;
//! the two surface forces equilibrate; the time step does not change the answer.

use nalgebra::Matrix3;
use rayon::prelude::*;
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
        let sigma = point.stress_true;
        let lateral = 0.5 * (f[(0, 0)] + f[(2, 2)]);
        d.f_a = d.f_a.max(rel(row.f_a_n, sigma * m.area0));
        d.f_i_volume = d.f_i_volume.max(rel(row.f_i_n, sigma * volume / row.height_m));
        d.f_i_area =
            d.f_i_area.max(rel(row.f_i_n, sigma * m.area0 * point.lateral_stretch.powi(2)));
        d.equilibrium = d.equilibrium.max(rel(row.f_t_n, row.f_i_n));
        d.lateral = d.lateral.max(rel(lateral - 1.0, point.lateral_stretch - 1.0));
        d.temperature = d.temperature.max(rel(row.mean_temperature_k - t0, point.temperature - t0));
    }
    eprintln!(
        "frictionless {mesh} {points:?} at {} m/s: |f_a/σA0 - 1| = {:.4}, |f_i/(σV/H) - 1| = {:.4}, \
         |f_i/σA - 1| = {:.4}, |f_i - f_t|/f_i = {:.4}, lateral stretch {:.4}, mean temperature rise {:.4}",
        case.loading.velocity, d.f_a, d.f_i_volume, d.f_i_area, d.equilibrium, d.lateral, d.temperature
    );
    (d, samples.into_iter().map(|s| s.0).collect())
}

/// A frictionless case of the table below: B1 on G3 for 70 µs with contact on `points`.
fn frictionless(points: ContactPoints) -> Case {
    let mut case = small_case(0.0, 70e-6);
    case.contact.points = points;
    case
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

/// What f_i of a frictionless run equals: σ V / H when the planes act on the material points
/// (half an element inside the faces: the discrete equilibrium, virtual work with a linear test
/// field, exact for CPDI, gives f = Σ σ v / H with H the distance of the planes), σ A of the
/// homogeneous solution when they act on the specimen's faces (face centres or CPDI corners,
/// where V / H = A).
#[derive(Clone, Copy, Debug, PartialEq)]
enum ForceOn {
    VolumeOverHeight,
    Area,
}

/// One frictionless compression and the largest relative deviations from the homogeneous
/// solution it may show (`Deviations`' fields; f_i against `force_on`).
struct Compression {
    name: &'static str,
    case: Case,
    force_on: ForceOn,
    f_a: f64,
    f_i: f64,
    equilibrium: f64,
    lateral: f64,
    temperature: f64,
}

/// The frictionless compressions, each against the homogeneous uniaxial-stress J2 solution at
/// its mean axial stretch, rate and temperature.
fn compressions() -> Vec<Compression> {
    let mut points = frictionless(ContactPoints::MaterialPoints);
    points.specimen.mesh = "B3".into();
    let mut quarter = frictionless(ContactPoints::Faces);
    quarter.specimen.symmetry = shpb_study::mesh::Symmetry::Quarter;
    let row = |name, case, force_on, [f_a, f_i, equilibrium, lateral, temperature]: [f64; 5]| {
        Compression { name, case, force_on, f_a, f_i, equilibrium, lateral, temperature }
    };
    // Bounds in the order f_a, f_i, f_i − f_t, lateral stretch, temperature rise; about 10 × the
    // measured deviation unless a comment says otherwise.
    use ForceOn::{Area, VolumeOverHeight};
    // Faces, corners and the quarter measured (worst of the three): f_a 0.04 %, f_i 0.24 %,
    // f_i − f_t 0.40 %, lateral 0.02 %, temperature 0.20 %; f_i, f_i − f_t and the
    // temperature keep bounds below 10 ×.
    let faces = [0.004, 0.01, 0.01, 0.002, 0.02];
    // The rate rows measured (worst of the three, at 21.3 m/s): f_a 0.16 %, f_i 0.20 %,
    // f_i − f_t 0.04 %, lateral 0.09 %, temperature 0.41 %; f_a, f_i and the temperature
    // keep bounds below 10 ×.
    let rates = [0.01, 0.01, 0.004, 0.009, 0.02];
    vec![
        // Contact on the material points (the paper), B3 (2700 points): the deficit of the mean
        // stress below the homogeneous solution is a particle-discretisation effect that shrinks
        // with refinement (measured worst: B1 3.1 %, B3 1.43 % for f_a, 1.45 % for f_i, 2.0 %
        // for the temperature rise, the same deficit; f_i − f_t 0.10 %, lateral 0.15 %). It does
        // not depend on the grid or the loading rate, so f_a, f_i and the temperature are bounded
        // just above it.
        row("B3, material points", points, VolumeOverHeight, [0.02, 0.02, 0.01, 0.015, 0.03]),
        // Contact on the faces or corners loads the end layers at the faces, so even B1 follows
        // the homogeneous solution closely.
        row("B1, faces", frictionless(ContactPoints::Faces), Area, faces),
        row("B1, corners", frictionless(ContactPoints::Corners), Area, faces),
        // A quarter of B1 (specimen.symmetry = "quarter"): the forces are the whole specimen's
        // (4 × the quarter's), f_a with the whole A0.
        row("B1 quarter, faces", quarter, Area, faces),
        // The rate and thermal law at two incident velocities and heated (corner contact, up to
        // 16 % compression).
        row("cold, 10.6 m/s", rate_case(10.6476, 293.15), Area, rates),
        row("cold, 21.3 m/s", rate_case(2.0 * 10.6476, 293.15), Area, rates),
        row("heated to 873 K, 10.6 m/s", rate_case(10.6476, 873.15), Area, rates),
    ]
}

#[test]
fn frictionless_compression_follows_the_homogeneous_j2_solution() {
    // The runs are independent: all at once, each on the shared pool.
    let table = compressions();
    let runs: Vec<(Deviations, Vec<HistoryRow>)> =
        table.par_iter().map(|c| deviations_from_homogeneous(&c.case)).collect();
    let mut failed = Vec::new();
    for (c, (d, _)) in table.iter().zip(&runs) {
        let f_i = match c.force_on {
            ForceOn::VolumeOverHeight => d.f_i_volume,
            ForceOn::Area => d.f_i_area,
        };
        let checks = [
            ("|f_a/σA0 - 1|", d.f_a, c.f_a),
            ("f_i against its reference", f_i, c.f_i),
            ("|f_i - f_t|/f_i", d.equilibrium, c.equilibrium),
            ("lateral stretch", d.lateral, c.lateral),
            ("mean temperature rise", d.temperature, c.temperature),
        ];
        for (what, value, bound) in checks {
            if value.is_nan() || value >= bound {
                failed.push(format!("{}: {what} deviates {value:.5} (bound {bound})", c.name));
            }
        }
        // On the material points f_i is σ V / H, measurably not σ A.
        if c.force_on == ForceOn::VolumeOverHeight && d.f_i_area <= 0.04 {
            failed.push(format!("{}: f_i unexpectedly equals σA ({:.5})", c.name, d.f_i_area));
        }
    }
    assert!(failed.is_empty(), "{}", failed.join("\n"));
    rate_and_temperature_show_in_f_a_as_the_homogeneous_solution_predicts(&table, &runs);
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

/// The rate effect between two incident velocities and the softening of a heated specimen in
/// f_a are those of the law (measured: f_a ratio 1.0364 against 1.0363 homogeneous, 0.6232
/// against 0.6225; bounds 0.002 and 0.005), from the three rate rows of the table.
fn rate_and_temperature_show_in_f_a_as_the_homogeneous_solution_predicts(
    table: &[Compression],
    runs: &[(Deviations, Vec<HistoryRow>)],
) {
    let history = |name: &str| {
        let k = table.iter().position(|c| c.name == name).expect("a row of the table");
        &runs[k].1
    };
    let histories = [
        history("cold, 10.6 m/s"),
        history("cold, 21.3 m/s"),
        history("heated to 873 K, 10.6 m/s"),
    ];
    // The effects themselves, at 15 % engineering strain (f_a averaged over ±0.5 % strain).
    let force = |k: usize| {
        let rows = histories[k];
        (0..=10)
            .map(|i| at_strain(rows, 4e-3, 0.145 + 0.001 * f64::from(i), |r| r.f_a_n))
            .sum::<f64>()
            / 11.0
    };
    let (slow, fast, hot) = (force(0), force(1), force(2));
    let law = rate_case(10.6476, 293.15).material.principal_law().expect("law");
    let sigma = |velocity: f64, temperature: f64| {
        let loading = UniaxialLoading {
            strain_rate: Some(velocity / 4e-3),
            rate_measure: RateMeasure::Engineering,
            initial_temperature: temperature,
        };
        uniaxial_curve(&law, &[0.15], &loading).expect("driver")[0].stress_true
    };
    let rate_effect = (fast / slow, sigma(2.0 * 10.6476, 293.15) / sigma(10.6476, 293.15));
    let softening = (hot / slow, sigma(10.6476, 873.15) / sigma(10.6476, 293.15));
    eprintln!(
        "f_a at 15 %: {slow:.0} N (10.6 m/s), {fast:.0} N (21.3 m/s), {hot:.0} N (873 K); \
         rate effect {:.4} (homogeneous {:.4}), softening {:.4} (homogeneous {:.4})",
        rate_effect.0, rate_effect.1, softening.0, softening.1
    );
    assert!(rate_effect.0 > 1.03 && (rate_effect.0 - rate_effect.1).abs() < 0.002);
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

/// The specimen's volume V (m³) and the planes' distance H (m) at the end of `m`'s run.
fn volume_and_height(m: &ShpbModel) -> (f64, f64) {
    let p = &m.solver.particles;
    let volume = m.symmetry.copies() * (0..p.len()).map(|i| p.volume(i)).sum::<f64>();
    (volume, m.record().height_m)
}

/// f_i (N) of the homogeneous uniaxial-stress J2 solution at `m`'s mean axial stretch, with the
/// contact on the material points: σ V / H (see `ForceOn`).
fn homogeneous_f_i(case: &Case, m: &ShpbModel) -> f64 {
    let law = case.material.principal_law().expect("law");
    let loading = UniaxialLoading {
        strain_rate: Some(case.loading.velocity / m.height0),
        rate_measure: RateMeasure::Engineering,
        initial_temperature: case.material.initial_temperature,
    };
    let strain = 1.0 - mean_f(m)[(1, 1)];
    let sigma = uniaxial_curve(&law, &[strain], &loading).expect("driver")[0].stress_true;
    let (volume, height) = volume_and_height(m);
    sigma * volume / height
}

#[test]
fn friction_raises_the_force_and_barrels_the_specimen() {
    // The paper's 150 µs on B1/G3, dt = "auto"; f_i averaged over the last 5 µs.
    let results: Vec<(f64, f64, f64, ShpbModel)> = [0.0, 0.05, 0.35]
        .iter()
        .map(|&mu| {
            let (rows, m) = run_tail(&small_case(mu, 150e-6), 5e-6);
            (mu, mean(&rows, |r| r.f_i_n), barrel_ratio(&m), m)
        })
        .collect();
    for (mu, f_i, barrel, _) in &results {
        eprintln!("μ = {mu}: f_i = {f_i:.1} N, mid-height / face radius = {barrel:.4}");
    }
    let [(_, f0, b0, ref m0), (_, f_low, b_low, ref m_low), (_, f_high, b_high, _)] = results[..]
    else {
        unreachable!()
    };
    // Without friction, f_i is the homogeneous solution's σ V / H at the end (40 % compression).
    let homogeneous = homogeneous_f_i(&small_case(0.0, 150e-6), m0);
    // Slab analysis of upsetting with Coulomb friction on both faces (Siebel): the mean pressure
    // rises by 2 μ r / (3 H) over the flow stress, r the radius of the cylinder of volume V and
    // height H.
    let (volume, height) = volume_and_height(m_low);
    let radius = (volume / (std::f64::consts::PI * height)).sqrt();
    let slab = 2.0 * 0.05 * radius / (3.0 * height);
    let rise = f_low / f0 - 1.0;
    eprintln!(
        "μ = 0: f_i / (σV/H) = {:.4}; μ = 0.05: f_i rises {rise:.4}, the slab estimate {slab:.4} \
         (ratio {:.3})",
        f0 / homogeneous,
        rise / slab
    );
    assert!(
        f_high > f_low && f_low >= f0 * 0.999,
        "f_i does not grow with μ: {f0} {f_low} {f_high}"
    );
    // Measured f_i / (σV/H) = 0.962 without friction: the particle-discretisation deficit of
    // B1 (3.1 % at 70 µs in the table above), grown at 40 % compression.
    assert!(
        f0 < homogeneous && f0 > 0.95 * homogeneous,
        "μ = 0: f_i {f0} N against σV/H = {homogeneous} N"
    );
    // Measured: the rise at μ = 0.05 is 0.572 of the slab estimate. The points in contact sit
    // half an element inside the faces, so the friction holds back less than a face would;
    // the band is ± 0.12 around the measured ratio.
    assert!(rise / slab > 0.45 && rise / slab < 0.7, "rise {rise} against the slab's {slab}");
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
