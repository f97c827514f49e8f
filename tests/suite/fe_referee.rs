//! The MPM against an independent finite-element model of the same compression (CalculiX,
//! `shpb_study::fe`): frictionless, the referee itself reproduces the homogeneous J2 solution;
//! with friction, the tool's force and barrel radius agree with the referee's.
//!
//! CalculiX (`ccx`, Debian package calculix-ccx) is installed by .ci/run; outside CI (CI=true)
//! a machine without it skips these tests with a message.

use shpb_study::fe::{run_referee, FeModel, FeOptions, FeRow};
use shpb_study::material::{uniaxial_curve, UniaxialLoading};
use shpb_study::mesh::{specimen_mesh, Symmetry};
use shpb_study::mpm::ContactPoints;
use shpb_study::shpb::case::{AutoKeyword, AutoOr};
use shpb_study::shpb::model::{self, ShpbModel};
use shpb_study::shpb::Case;
use std::path::PathBuf;

/// `Some(reason)` when `ccx` cannot be started.
fn no_ccx() -> Option<String> {
    let probe = std::process::Command::new("ccx")
        .arg("-v")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status();
    probe.err().map(|e| format!("CalculiX (ccx) cannot be started: {e}"))
}

/// True when the test must be skipped (outside CI, without CalculiX); panics in CI.
fn skip() -> bool {
    let Some(reason) = no_ccx() else { return false };
    if std::env::var("CI").as_deref() == Ok("true") {
        panic!("CI needs CalculiX for this test and {reason}; .ci/run installs calculix-ccx");
    }
    eprintln!("skipped: {reason} (apt-get install calculix-ccx)");
    true
}

fn fresh(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shpb-fe-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    dir
}

/// The paper's case with friction `mu`.
fn paper(mu: f64) -> Case {
    let mut case = Case::default();
    case.contact.friction = mu;
    case
}

/// The referee of `case` on `elements` uniform elements across the radius.
fn referee(case: &Case, elements: usize, increments: usize, name: &str) -> Vec<FeRow> {
    let options = FeOptions { radial_elements: elements, increments, grading: 1.0 };
    let model = FeModel::new(case, &options).expect("deck");
    let dir = fresh(name);
    let rows = run_referee(&model, &dir, "ccx").expect("CalculiX run");
    let _ = std::fs::remove_dir_all(&dir);
    rows
}

#[test]
fn frictionless_referee_follows_the_homogeneous_j2_solution() {
    if skip() {
        return;
    }
    let case = paper(0.0);
    let rows = referee(&case, 8, 50, "frictionless");
    let law = case.material.principal_law().expect("law");
    let plastic: Vec<&FeRow> = rows.iter().filter(|r| r.strain_eng >= 0.02).collect();
    let strains: Vec<f64> = plastic.iter().map(|r| r.strain_eng).collect();
    let curve = uniaxial_curve(&law, &strains, &UniaxialLoading::default()).expect("curve");
    let radius = case.specimen.diameter / 2.0;
    let area = std::f64::consts::PI * radius * radius;
    let (mut force, mut barrel) = (0.0_f64, 0.0_f64);
    for (r, c) in plastic.iter().zip(&curve) {
        force = force.max((r.f_i / (c.stress_eng * area) - 1.0).abs());
        // Volume-preserving homogeneous flow: r = R / sqrt(1 − e).
        let homogeneous = radius / (1.0 - r.strain_eng).sqrt();
        barrel = barrel.max((r.max_radius_m / homogeneous - 1.0).abs());
    }
    // Measured 1.3 % and 0.3 %: CalculiX yields on the Cauchy stress, this tool's law on the
    // Kirchhoff stress (J ≈ 0.995 at 2 GPa) and keeps the elastic volume change in the radius.
    assert!(force < 0.02, "f_i deviates from σA0 of the J2 solution by {force:.4}");
    assert!(barrel < 0.005, "the radius deviates from R/sqrt(1 − e) by {barrel:.4}");
    assert_eq!(rows.len(), 51);
    eprintln!("frictionless referee: f_i within {force:.4}, radius within {barrel:.4}");
}

/// The tool's final f_i and largest material-point radius for `case` on B3/G3 with contact on
/// the face centres (the default), and the initial largest radius: a quarter of the specimen on
/// its mirror planes, which gives the whole specimen's forces and radii to round-off
/// (tests/suite/shpb_symmetry.rs) at a quarter of the cost.
fn mpm_final(case: &Case) -> (f64, f64, f64) {
    let mut case = case.clone();
    case.specimen.mesh = "B3".into();
    case.grid.preset = "G3".into();
    case.contact.points = ContactPoints::Faces;
    case.time.dt = AutoOr::Auto(AutoKeyword::Auto);
    case.specimen.symmetry = Symmetry::Quarter;
    let mesh = specimen_mesh("B3", case.specimen.diameter, case.specimen.height).expect("mesh");
    let mut m = ShpbModel::new(&case, &mesh).expect("case");
    let r0 = model::max_radius(&m.solver.particles);
    model::run(&mut m, |_| {}).expect("stable run");
    let row = m.record();
    (row.f_i_n, row.max_radius_m, r0)
}

#[test]
fn friction_force_and_barrel_agree_with_the_referee() {
    if skip() {
        return;
    }
    let case = paper(0.35);
    let fe = referee(&case, 8, 50, "mu035");
    let last = fe.last().expect("rows");
    let (f_i, radius, r0) = mpm_final(&case);
    let force = f_i / last.f_i - 1.0;
    // The barrel as the growth of the largest radius (the tool's material points sit half an
    // element inside the surface the referee measures).
    let r_fe = last.max_radius_m / fe[0].max_radius_m - 1.0;
    let barrel = (radius / r0 - 1.0) / r_fe - 1.0;
    eprintln!(
        "μ = 0.35: f_i = {f_i:.0} N, referee {:.0} N ({force:+.4}); radius growth {:.4} against {r_fe:.4}",
        last.f_i,
        radius / r0 - 1.0
    );
    // The tolerance (docs/fe-referee.md): the referee's 8-element
    // mesh is within 0.1 % of its 16-element mesh and within 0.4 % of its own 100-increment run,
    // and 1.3 % below the J2 force without friction (the Cauchy against the Kirchhoff yield
    // stress); face contact on B3/G3 is within 0.8 % of the 100-increment referee at every μ
    // from 0 to 0.5, and B3/G3 → B5/G4 moves it by 2 % at μ = 0.35 (the tool's own mesh
    // dependence near the folding rim). 2.5 % holds both; corner contact (+6.1 % here) fails it.
    assert!(
        force.abs() < 0.025,
        "f_i = {f_i:.0} N against the referee's {:.0} N ({force:+.4})",
        last.f_i
    );
    // Measured +1.6 % (the largest material-point radius, half an element inside the surface).
    assert!(barrel.abs() < 0.05, "radius growth {barrel:+.3} off the referee's {r_fe:.4}");
}

/// The `*PLASTIC` rows of a deck: (true stress Pa, equivalent plastic strain).
fn plastic_table(deck: &str) -> Vec<(f64, f64)> {
    let start = deck.find("*PLASTIC\n").expect("a *PLASTIC card") + "*PLASTIC\n".len();
    deck[start..]
        .lines()
        .take_while(|l| !l.starts_with('*'))
        .map(|l| {
            let (y, a) = l.split_once(',').expect("two values");
            (y.parse().expect("stress"), a.parse().expect("strain"))
        })
        .collect()
}

/// The homogeneous frictionless force of the power law `A + B αⁿ` (elastic modulus `e`) on a
/// specimen of initial section `area0` at engineering strain `strain_eng`: the true stress
/// solves `σ = A + B (ln(1/(1 − e)) − σ/E)ⁿ` (fixed point), on the section `A0 / (1 − e)`.
fn power_law_force(a: f64, b: f64, n: f64, e: f64, area0: f64, strain_eng: f64) -> f64 {
    let strain_true = -(1.0 - strain_eng).ln();
    let mut stress = a;
    for _ in 0..100 {
        stress = a + b * (strain_true - stress / e).max(0.0).powf(n);
    }
    stress * area0 / (1.0 - strain_eng)
}

#[test]
fn johnson_cook_hardening_is_tabulated_and_calculix_follows_it() {
    use shpb_study::material::HardeningLaw;
    let mut case = paper(0.0);
    case.material.hardening = HardeningLaw::JohnsonCook;
    let m = &case.material;
    let (a, b, n, e) =
        (m.yield_stress, m.power_law_modulus, m.power_law_exponent, m.youngs_modulus);
    let options = FeOptions { radial_elements: 4, increments: 20, grading: 1.0 };
    let table = plastic_table(FeModel::new(&case, &options).expect("deck").deck());
    assert_eq!(table.len(), shpb_study::fe::TABLE_POINTS);
    // The closed form at every tabulated strain (printed to 10 digits); at α = 0.05 the law
    // gives 860.8 MPa, where y0 = A alone is 626 MPa.
    for &(y, alpha) in &table {
        let law = a + b * alpha.powf(n);
        assert!((y / law - 1.0).abs() < 1e-8, "α = {alpha}: {y} Pa against {law} Pa");
    }
    let near = table.iter().min_by(|p, q| (p.1 - 0.05).abs().total_cmp(&(q.1 - 0.05).abs()));
    let (y, alpha) = *near.expect("rows");
    assert!((alpha - 0.05).abs() < 3e-3 && (y - 8.6e8).abs() < 5e6, "{y} Pa at α = {alpha}");
    if skip() {
        return;
    }
    let rows = referee(&case, 4, 20, "johnson-cook");
    let radius = case.specimen.diameter / 2.0;
    let area0 = std::f64::consts::PI * radius * radius;
    let worst = rows
        .iter()
        .filter(|r| r.strain_eng >= 0.02)
        .map(|r| (r.f_i / power_law_force(a, b, n, e, area0, r.strain_eng) - 1.0).abs())
        .fold(0.0_f64, f64::max);
    eprintln!("Johnson–Cook referee: f_i within {worst:.4} of the homogeneous power law");
    // Measured 0.5 % (4 elements, 20 increments: CalculiX's Cauchy yield and elastic volume
    // change against the rigid-plastic closed form); a table of y0 = A alone is 40 % low.
    assert!(worst < 0.05, "f_i deviates from the homogeneous power-law force by {worst:.4}");
    assert_eq!(rows.len(), 21);
}

#[test]
fn a_rate_or_a_thermal_law_is_refused_naming_its_key() {
    use shpb_study::material::{RateLaw, ThermalLaw};
    let mut case = paper(0.1);
    case.material.rate_law = RateLaw::CowperSymonds;
    let e = FeModel::new(&case, &FeOptions::default()).expect_err("rate law");
    assert!(e.to_string().contains("material.rate_law = \"cowper_symonds\""), "{e}");
    assert!(e.to_string().contains("quasi-static"), "{e}");
    case.material.rate_law = RateLaw::None;
    case.material.thermal_law = ThermalLaw::JohnsonCook;
    let e = FeModel::new(&case, &FeOptions::default()).expect_err("thermal law");
    assert!(e.to_string().contains("material.thermal_law = \"johnson_cook\""), "{e}");
    assert!(e.to_string().contains("isothermal"), "{e}");
}

#[test]
fn a_mesh_file_is_referred_at_its_extent_and_a_box_is_refused() {
    use shpb_study::fe::with_mesh_extent;
    // A cylinder 8 mm across and 5 mm high where the nominal specimen is 4 × 4 mm.
    let case = paper(0.1);
    let cylinder = specimen_mesh("B1", 8e-3, 5e-3).expect("mesh");
    let real = with_mesh_extent(&case, &cylinder).expect("a cylinder");
    assert!((real.specimen.diameter / 8e-3 - 1.0).abs() < 1e-9, "{}", real.specimen.diameter);
    assert!((real.specimen.height / 5e-3 - 1.0).abs() < 1e-9, "{}", real.specimen.height);
    let deck = FeModel::new(&real, &FeOptions::default()).expect("deck");
    let header = deck.deck().lines().nth(1).expect("heading");
    assert!(header.contains("travel"), "{header}");
    assert!(
        (shpb_study::fe::penalty_slope(&real) / shpb_study::fe::penalty_slope(&case) - 0.5).abs()
            < 1e-9
    );
    // A 20 × 20 × 4 mm box spans a square: its volume is 4/π of the cylinder of its extent.
    let b = shpb_study::mesh::box_mesh([4, 1, 4], [20e-3, 4e-3, 20e-3], 0.0);
    let e = with_mesh_extent(&case, &b).expect_err("a box");
    assert!(e.to_string().contains("1.27 of the cylinder"), "{e}");
}
