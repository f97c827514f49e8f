//! The paper's law is untouched by the rate and thermal factors:
//! - without the rate and thermal keys, the stress update and an MPM run reproduce the values of
//!   an implementation of the paper's law alone (tests/fixtures/paper_law_bits.csv, written by
//!   this file's `sequence` and `forces` at commit 5211057) to round-off: the return starts from
//!   the radial guess with m·D·m and converges to the same answer with other round-off;
//! - with the rate factor on but neutral (Johnson–Cook C = 0, Cowper–Symonds D → ∞), the
//!   uniaxial driver and an MPM run agree with the paper's law to round-off (their return
//!   starts from another initial guess, so not bit for bit).

use crate::common::lcg;
use nalgebra::Matrix3;
use shpb_study::material::{uniaxial_curve, MaterialParams, RateLaw, UniaxialLoading};
use shpb_study::mesh::specimen_mesh;
use shpb_study::mpm::ContactPoints;
use shpb_study::shpb::case::{AutoKeyword, AutoOr, PenaltyBound};
use shpb_study::shpb::model::{self, ShpbModel};
use shpb_study::shpb::{Case, HistoryRow};

/// Bound on the deviation of the stress updates from the fixture, relative to each step's largest
/// entry: the return converges to 1e-13 in strain (about 3e-11 of an elastic strain), and the
/// spectral decomposition to round-off, from another start than the fixture's (the radial
/// guess with m·D·m, the last step's eigenvectors), so the same answer with other round-off.
const STRESS_ROUND_OFF: f64 = 1e-10; // measured 9.6e-12
/// The same for the forces of the MPM run (3000 steps, each carrying the round-off on).
const FORCE_ROUND_OFF: f64 = 1e-9; // measured 5.3e-11

/// The fixture: `kind,step,values` with the values as the hex bit patterns of f64.
const FIXTURE: &str = include_str!("../fixtures/paper_law_bits.csv");

/// `I + size·A`, A with entries in (−½, ½) from the shared sequence, biased to compression.
fn delta_f(seed: &mut u64, size: f64) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| {
        let bias = if i == 0 && j == 0 { -0.6 } else { 0.0 };
        f64::from(u8::from(i == j)) + size * (lcg(seed) - 0.5 + bias)
    })
}

/// 300 steps of size 0.004 and 20 of 0.03 through the 3D law of `material`: per step the 9
/// entries of τ (column-major, Pa) and α.
fn sequence(material: &MaterialParams) -> Vec<Vec<f64>> {
    let law = material.build().unwrap();
    let mut seed = 2024u64;
    let mut state = law.initial_state();
    (0..320)
        .map(|step| {
            let df = delta_f(&mut seed, if step < 300 { 0.004 } else { 0.03 });
            let tau = law.update(&df, 5e-9, &mut state).unwrap();
            let mut row: Vec<f64> = tau.iter().copied().collect();
            row.push(state.alpha);
            row
        })
        .collect()
}

/// B0 on G2 for 30 µs with dt = "auto" (safety 0.5) on one thread: (step, f_i, f_t, f_a) every 50 steps
/// and at the end.
fn forces(material: &MaterialParams) -> Vec<(usize, HistoryRow)> {
    let mut case = Case::default();
    case.specimen.mesh = "B0".into();
    case.grid.preset = "G2".into();
    case.loading.end_time = 30e-6;
    case.time.dt = AutoOr::Auto(AutoKeyword::Auto);
    // The fixture's run: safety 0.5, corner contact, the step bound by the lightest corner
    // spring (each differs from today's default, see CHANGELOG.md).
    case.time.safety = AutoOr::Value(0.5);
    case.contact.points = ContactPoints::Corners;
    case.contact.penalty_bound = PenaltyBound::Points;
    case.material = material.clone();
    let mesh =
        specimen_mesh(&case.specimen.mesh, case.specimen.diameter, case.specimen.height).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    pool.install(|| {
        let mut m = ShpbModel::new(&case, &mesh).unwrap();
        let mut rows = Vec::new();
        model::run(&mut m, |m| {
            if m.solver.steps % 50 == 0 || m.solver.steps == m.n_steps {
                rows.push((m.solver.steps, m.record()));
            }
        })
        .unwrap();
        rows
    })
}

/// The fixture rows of `kind`: (step, values).
fn fixture(kind: &str) -> Vec<(usize, Vec<f64>)> {
    let hex = |h: &str| f64::from_bits(u64::from_str_radix(h, 16).unwrap());
    FIXTURE
        .lines()
        .skip(1)
        .filter_map(|line| {
            let mut cells = line.split(',');
            (cells.next()? == kind).then(|| {
                let step = cells.next().unwrap().parse().unwrap();
                (step, cells.next().unwrap().split(' ').map(hex).collect())
            })
        })
        .collect()
}

#[test]
fn paper_law_stress_updates_match_the_stored_fixture_to_round_off() {
    let expected = fixture("tau_alpha");
    let got = sequence(&MaterialParams::default());
    assert_eq!(expected.len(), 320);
    let want: Vec<Vec<f64>> = expected.into_iter().map(|(_, v)| v).collect();
    let deviation = worst(&want, &got);
    eprintln!("stress updates: worst deviation {deviation:e} of the entry scale");
    assert!(deviation < STRESS_ROUND_OFF, "{deviation:e}");
    let alpha = got.last().unwrap()[9];
    assert!(alpha > 0.5, "the sequence should be plastic, α = {alpha}");
}

#[test]
fn paper_law_mpm_forces_match_the_stored_fixture_to_round_off() {
    let expected = fixture("forces");
    let got = forces(&MaterialParams::default());
    assert_eq!(expected.len(), got.len());
    for ((step, _), (have_step, _)) in expected.iter().zip(&got) {
        assert_eq!(step, have_step);
    }
    let want: Vec<Vec<f64>> = expected.into_iter().map(|(_, v)| v).collect();
    let have: Vec<Vec<f64>> = got.iter().map(|(_, r)| vec![r.f_i_n, r.f_t_n, r.f_a_n]).collect();
    let deviation = worst(&want, &have);
    eprintln!("MPM forces: worst deviation {deviation:e} of the row's largest force");
    assert!(deviation < FORCE_ROUND_OFF, "{deviation:e}");
    assert!(got.last().unwrap().1.f_i_n > 1e4, "the run should load the specimen");
}

/// Worst relative deviation of `b` from `a` over all entries, against the entry scale.
fn worst(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter().zip(b).fold(0.0_f64, |m, (x, y)| {
        let scale = x.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
        x.iter().zip(y).fold(m, |m, (u, v)| m.max((u - v).abs() / scale))
    })
}

/// Neutral rate factors: Johnson–Cook with C = 0, Cowper–Symonds with D = 1e300 1/s.
fn neutral_rate_laws() -> [MaterialParams; 2] {
    [
        MaterialParams {
            rate_law: RateLaw::JohnsonCook,
            rate_sensitivity: 0.0,
            reference_strain_rate: 1e-3,
            ..Default::default()
        },
        MaterialParams {
            rate_law: RateLaw::CowperSymonds,
            cowper_symonds_rate: 1e300,
            ..Default::default()
        },
    ]
}

#[test]
fn neutral_rate_factors_reproduce_the_paper_law_in_the_driver_and_the_update() {
    let paper = MaterialParams::default();
    let strains: Vec<f64> = (0..=200).map(|i| 0.4 * f64::from(i) / 200.0).collect();
    // The mechanical columns (strains, stresses, α); the temperature differs by the
    // discretisation of the heating (the rate law's driver substeps, the paper's does not).
    let values = |p: &MaterialParams, rate: Option<f64>| -> Vec<Vec<f64>> {
        let loading = UniaxialLoading { strain_rate: rate, ..Default::default() };
        let points = uniaxial_curve(&p.principal_law().unwrap(), &strains, &loading).unwrap();
        points.iter().map(|q| q.values()[..5].to_vec()).collect()
    };
    let reference = values(&paper, None);
    let updates = sequence(&paper);
    for material in neutral_rate_laws() {
        for rate in [1e-3, 1e2, 1e4] {
            let deviation = worst(&reference, &values(&material, Some(rate)));
            println!("{:?} at {rate:e} 1/s: driver within {deviation:.1e}", material.rate_law);
            assert!(deviation < 1e-9, "{:?} at {rate}: {deviation:e}", material.rate_law);
        }
        let deviation = worst(&updates, &sequence(&material));
        println!("{:?}: 3D updates within {deviation:.1e}", material.rate_law);
        assert!(deviation < 1e-9, "{:?}: {deviation:e}", material.rate_law);
    }
}

#[test]
fn neutral_rate_factor_reproduces_the_paper_law_in_an_mpm_run() {
    let paper = forces(&MaterialParams::default());
    let [jc, _] = neutral_rate_laws();
    let neutral = forces(&jc);
    let scale = paper.iter().fold(0.0_f64, |m, (_, r)| m.max(r.f_i_n));
    let deviation = paper.iter().zip(&neutral).fold(0.0_f64, |m, ((_, a), (_, b))| {
        let d = [a.f_i_n - b.f_i_n, a.f_t_n - b.f_t_n, a.f_a_n - b.f_a_n];
        d.iter().fold(m, |m, d| m.max(d.abs() / scale))
    });
    println!("C = 0: forces within {deviation:.1e} of the paper's law (peak f_i {scale:.0} N)");
    assert!(deviation < 1e-9, "{deviation:e}");
}
