//! The uniaxial-stress driver against an independent solution of the same equations.
//!
//! Independent answer: along a monotone coaxial uniaxial-stress compression path the flow
//! direction is fixed, `√(3/2) n = (−1, ½, ½)`, so the plastic log strain is `α·(−1, ½, ½)` and
//! the final state depends only on the total axial log strain `e_a`. Given `α`, the elastic
//! axial log strain is `e_a + α`; the elastic lateral log strain follows from `τ_lateral = 0`
//! (bisection); `α` itself from `q = y(α)` (bisection). No return map, no stepping.

use crate::common::bisect;
use nalgebra::{U1, U4};
use num_dual::{Dual64, DualSVec64};
use shpb_study::material::{
    uniaxial_curve, ElasticLaw, Hardening, MaterialParams, PrincipalLaw, UniaxialLoading,
    UniaxialPoint,
};

/// Principal Kirchhoff stress, written out here from Eq. 12 / the Hencky energy.
fn tau(law: ElasticLaw, lambda: f64, mu: f64, eps: [f64; 3]) -> [f64; 3] {
    let tr = eps[0] + eps[1] + eps[2];
    eps.map(|e| match law {
        ElasticLaw::NeoHooke => {
            0.5 * lambda * ((2.0 * tr).exp() - 1.0) + mu * ((2.0 * e).exp() - 1.0)
        }
        ElasticLaw::Hencky => lambda * tr + 2.0 * mu * e,
    })
}

/// Independent state at total axial log strain `e_a` (< 0) and arc length `alpha`:
/// (τ_axial, elastic lateral log strain).
fn state_at(p: &MaterialParams, e_a: f64, alpha: f64) -> (f64, f64) {
    let (lambda, mu) = p.lame();
    let ea = e_a + alpha;
    let el = bisect(-0.5, 0.5, |el| tau(p.elastic_law, lambda, mu, [ea, el, el])[1]);
    (tau(p.elastic_law, lambda, mu, [ea, el, el])[0], el)
}

/// Independent point (strain_eng, stress_eng, stress_true, alpha) at engineering strain `s`.
fn independent(p: &MaterialParams, s: f64) -> (f64, f64, f64) {
    let e_a = (1.0 - s).ln();
    let y = |a: f64| {
        p.saturation_stress
            + (p.yield_stress - p.saturation_stress) * (-p.hardening_exponent * a).exp()
            + p.linear_hardening * a
    };
    let excess = |a: f64| -state_at(p, e_a, a).0 - y(a); // q = −τ_axial, decreasing in a
    let alpha = if excess(0.0) <= 0.0 { 0.0 } else { bisect(0.0, -e_a, |a| -excess(a)) };
    let (tau_a, el) = state_at(p, e_a, alpha);
    let e_l = el + 0.5 * alpha;
    let j = (e_a + 2.0 * e_l).exp();
    (-tau_a / (1.0 - s), -tau_a / j, alpha)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn curve(p: &MaterialParams, strains: &[f64]) -> Vec<UniaxialPoint<f64>> {
    uniaxial_curve(&p.principal_law().unwrap(), strains, &UniaxialLoading::default()).unwrap()
}

fn grid(to: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| to * i as f64 / (n - 1) as f64).collect()
}

#[test]
fn whole_curve_matches_independent_solution() {
    for law in [ElasticLaw::NeoHooke, ElasticLaw::Hencky] {
        let p = MaterialParams { elastic_law: law, ..Default::default() };
        let strains = grid(0.4, 81);
        let mut worst = 0.0f64;
        for pt in curve(&p, &strains).iter().skip(1) {
            let (eng, tru, alpha) = independent(&p, pt.strain_eng);
            worst = worst.max(rel(pt.stress_eng, eng)).max(rel(pt.stress_true, tru));
            if alpha > 0.0 {
                worst = worst.max(rel(pt.plastic_strain, alpha));
            }
        }
        println!("{law:?}: worst relative deviation from the independent solve {worst:e}");
        assert!(worst < 1e-4, "{law:?}: {worst:e}");
    }
}

#[test]
fn below_yield_is_neo_hooke_and_first_yield_is_at_y0() {
    let p = MaterialParams::default();
    let elastic = MaterialParams { plasticity: false, ..Default::default() };
    // Yield strain from the independent elastic solve: q(α = 0) = y0.
    let e_y = bisect(-0.1, 0.0, |e_a| state_at(&p, e_a, 0.0).0 + p.yield_stress);
    let s_y = 1.0 - e_y.exp();
    let below = grid(s_y * (1.0 - 1e-8), 20);
    let plastic_law = curve(&p, &below);
    let neo_hooke = curve(&elastic, &below);
    for (a, b) in plastic_law.iter().zip(&neo_hooke).skip(1) {
        assert_eq!(a.plastic_strain, 0.0);
        assert!(rel(a.stress_eng, b.stress_eng) < 1e-12);
        let (eng, _, _) = independent(&elastic, a.strain_eng);
        assert!(rel(a.stress_eng, eng) < 1e-9, "{} vs {eng}", a.stress_eng);
    }
    let last = plastic_law.last().unwrap();
    println!("yield strain {s_y:e}: von Mises {} vs y0 {}", last.von_mises, p.yield_stress);
    assert!(rel(last.von_mises, p.yield_stress) < 1e-6);
    let above = curve(&p, &[s_y * (1.0 + 1e-6)]);
    assert!(above[0].plastic_strain > 0.0);
    assert!(rel(above[0].von_mises, p.yield_stress) < 1e-6);
}

#[test]
fn plastic_points_lie_on_the_yield_surface_alpha_grows() {
    let p = MaterialParams::default();
    let h = p.principal_law().unwrap().hardening.unwrap();
    let pts = curve(&p, &grid(0.4, 201));
    let mut plastic = 0;
    for w in pts.windows(2) {
        assert!(w[1].plastic_strain >= w[0].plastic_strain, "alpha decreased");
    }
    for pt in pts.iter().filter(|pt| pt.plastic_strain > 0.0) {
        plastic += 1;
        let y = h.yield_stress(pt.plastic_strain);
        assert!(rel(pt.von_mises, y) < 1e-10, "q {} y {y}", pt.von_mises);
    }
    assert!(plastic > 190, "only {plastic} plastic points");
}

#[test]
fn driver_runs_the_solver_law_with_plastic_incompressibility() {
    // Replay the driver's stretches through the 3D J2Plasticity::update: lateral stresses vanish,
    // alpha agrees, and det b_e = J² (det F_p = 1).
    let p = MaterialParams::default();
    let law = p.build().unwrap();
    let pts = curve(&p, &grid(0.3, 61));
    let mut state = law.initial_state();
    let (mut la, mut ll) = (1.0, 1.0);
    for pt in &pts[1..] {
        let (na, nl) = (1.0 - pt.strain_eng, pt.lateral_stretch);
        let df =
            nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(na / la, nl / ll, nl / ll));
        let t = law.update(&df, 1e-6, &mut state).unwrap();
        (la, ll) = (na, nl);
        let j = la * ll * ll;
        assert!(t[(1, 1)].abs() < 1.0, "lateral stress {}", t[(1, 1)]);
        assert!(rel(-t[(0, 0)] / j, pt.stress_true) < 1e-9);
        assert!(rel(state.alpha, pt.plastic_strain) < 1e-9);
        assert!(
            rel(state.be.determinant(), j * j) < 1e-12,
            "det b_e {} J² {}",
            state.be.determinant(),
            j * j
        );
    }
}

#[test]
fn curve_does_not_depend_on_point_spacing() {
    let p = MaterialParams::default();
    let coarse = curve(&p, &[0.0, 0.1, 0.4]);
    let fine = curve(&p, &grid(0.4, 401));
    for (c, f) in [(&coarse[1], &fine[100]), (&coarse[2], &fine[400])] {
        assert_eq!(c.strain_eng, f.strain_eng);
        assert!(rel(c.stress_true, f.stress_true) < 1e-10);
        assert!(rel(c.plastic_strain, f.plastic_strain) < 1e-10);
    }
}

/// Hardening parameters of Eq. 10 as an array `[y0, y_inf, h, eta]`, and back.
fn to_array<T: Copy>(h: &Hardening<T>) -> [T; 4] {
    match *h {
        Hardening::Eq10 { y0, y_inf, h, eta } => [y0, y_inf, h, eta],
        Hardening::JohnsonCook { .. } => panic!("the default hardening is Eq. 10"),
    }
}
fn from_array<T: Copy>(a: [T; 4]) -> Hardening<T> {
    Hardening::Eq10 { y0: a[0], y_inf: a[1], h: a[2], eta: a[3] }
}

#[test]
fn dual_number_gradients_match_finite_differences() {
    let base = MaterialParams::default().principal_law().unwrap();
    let h0 = to_array(&base.hardening.unwrap());
    let strains = [0.0, 0.005, 0.015]; // at 0.015 all four parameters matter
    let stress = |h: [f64; 4]| {
        let law = PrincipalLaw { hardening: Some(from_array(h)), ..base };
        uniaxial_curve(&law, &strains, &UniaxialLoading::default()).unwrap()[2].stress_true
    };
    // All four at once with a vector dual number, checked against the same differences below.
    let hv: [DualSVec64<4>; 4] = std::array::from_fn(|i| DualSVec64::from_re(h0[i]).derivative(i));
    let law = PrincipalLaw { hardening: Some(from_array(hv)), ..base.lift() };
    let loading = UniaxialLoading::default();
    let all = uniaxial_curve(&law, &strains, &loading).unwrap()[2].stress_true.eps;
    let all = all.unwrap_generic(U4, U1);
    for k in 0..4 {
        let mut hd = h0.map(Dual64::from);
        hd[k] = hd[k].derivative();
        let law = PrincipalLaw { hardening: Some(from_array(hd)), ..base.lift() };
        let exact = uniaxial_curve(&law, &strains, &loading).unwrap()[2].stress_true.eps;
        let step = 1e-5 * h0[k];
        let (mut plus, mut minus) = (h0, h0);
        plus[k] += step;
        minus[k] -= step;
        let fd = (stress(plus) - stress(minus)) / (2.0 * step);
        println!(
            "d stress_true(0.015) / d parameter {k}: dual {exact:e}, central difference {fd:e}"
        );
        assert!(rel(exact, fd) < 1e-5, "parameter {k}: {exact} vs {fd}");
        assert!(rel(all[k], exact) < 1e-12, "vector dual {} vs {exact}", all[k]);
    }
}

#[test]
fn bad_strain_is_an_error_not_a_panic() {
    let law = MaterialParams::default().principal_law().unwrap();
    let loading = UniaxialLoading::default();
    assert!(uniaxial_curve(&law, &[0.1, 1.0], &loading).is_err());
    assert!(uniaxial_curve(&law, &[f64::NAN], &loading).is_err());
}
