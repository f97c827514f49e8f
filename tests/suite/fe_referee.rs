//! The MPM against an independent finite-element model of the same compression (CalculiX,
//! `shpb_study::fe`): frictionless, the referee itself reproduces the homogeneous J2 solution;
//! with friction, the tool's force and barrel radius agree with the referee's.
//!
//! CalculiX (`ccx`, Debian package calculix-ccx) is installed by .ci/run; outside CI (CI=true)
//! a machine without it skips these tests with a message.

use shpb_study::fe::{run_referee, FeModel, FeOptions, FeRow};
use shpb_study::material::{uniaxial_curve, UniaxialLoading};
use shpb_study::mesh::specimen_mesh;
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
        force = force.max((r.f_i_N / (c.stress_eng_Pa * area) - 1.0).abs());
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
/// the face centres (the default), and the initial largest radius.
fn mpm_final(case: &Case) -> (f64, f64, f64) {
    let mut case = case.clone();
    case.specimen.mesh = "B3".into();
    case.grid.preset = "G3".into();
    case.contact.points = ContactPoints::Faces;
    case.time.dt = AutoOr::Auto(AutoKeyword::Auto);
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
    let force = f_i / last.f_i_N - 1.0;
    // The barrel as the growth of the largest radius (the tool's material points sit half an
    // element inside the surface the referee measures).
    let r_fe = last.max_radius_m / fe[0].max_radius_m - 1.0;
    let barrel = (radius / r0 - 1.0) / r_fe - 1.0;
    eprintln!(
        "μ = 0.35: f_i = {f_i:.0} N, referee {:.0} N ({force:+.4}); radius growth {:.4} against {r_fe:.4}",
        last.f_i_N,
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
        last.f_i_N
    );
    // Measured +1.6 % (the largest material-point radius, half an element inside the surface).
    assert!(barrel.abs() < 0.05, "radius growth {barrel:+.3} off the referee's {r_fe:.4}");
}
