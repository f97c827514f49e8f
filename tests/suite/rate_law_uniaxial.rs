//! The rate- and temperature-dependent law against independent answers.
//!
//! - Constant-rate uniaxial curves against an independent solution of the uniaxial
//!   conditions: along the coaxial path the state is fixed by the axial log strain `e_a`, the
//!   arc length `α` and the temperature `T` (elastic lateral strain from `τ_lateral = 0` by
//!   bisection, as in material_uniaxial.rs); the flow rule is inverted for the rate,
//!   `α̇ = R⁻¹(q / (y(α) Θ(T)))` (0 below the static yield stress), `Ṫ = β q α̇ / (ρ c_p)`, and
//!   the ODE in time is integrated by classical Runge–Kutta with steps of 2e-5 true strain.
//!   No return map, no Newton.
//! - The adiabatic temperature against `β ∫ q dα / (ρ0 c_p)` by the trapezoid rule along the
//!   driver's own curve (q Kirchhoff per reference volume, i.e. `∫ σ dε_p / ρ`).
//! - Step-size independence: for Hencky elasticity and linear hardening at constant rate the
//!   steady plastic rate `α̇*` solves `α̇ (3μ + h R(α̇)) = 3μ ε̇_eq` (a scalar root, found here
//!   by bisection); from a state on that branch the return gives `Δα = α̇* Δt` for any `Δt`,
//!   and one step equals many.

use crate::common::bisect;
use shpb_study::material::{
    uniaxial_curve, ElasticLaw, HardeningLaw, History, MaterialParams, RateLaw, ThermalLaw,
    UniaxialLoading, UniaxialPoint,
};

/// Neo-Hooke principal Kirchhoff stress (Eq. 12), written out here.
fn tau(lambda: f64, mu: f64, eps: [f64; 3]) -> [f64; 3] {
    let tr = eps[0] + eps[1] + eps[2];
    eps.map(|e| 0.5 * lambda * ((2.0 * tr).exp() - 1.0) + mu * ((2.0 * e).exp() - 1.0))
}

/// Von Mises stress q and true axial stress at axial log strain `e_a` (< 0) and arc length `α`.
fn stresses(p: &MaterialParams, e_a: f64, alpha: f64) -> (f64, f64) {
    let (lambda, mu) = p.lame();
    let ea = e_a + alpha;
    let el = bisect(-0.5, 0.5, |el| tau(lambda, mu, [ea, el, el])[1]);
    let t = tau(lambda, mu, [ea, el, el])[0];
    let j = (e_a + 2.0 * (el + 0.5 * alpha)).exp();
    (-t, -t / j)
}

/// The static yield stress `y(α)` of `p`'s hardening law, written out here.
fn hardening(p: &MaterialParams, a: f64) -> f64 {
    match p.hardening {
        HardeningLaw::Eq10 => {
            p.saturation_stress
                + (p.yield_stress - p.saturation_stress) * (-p.hardening_exponent * a).exp()
                + p.linear_hardening * a
        }
        HardeningLaw::JohnsonCook => {
            p.yield_stress + p.power_law_modulus * a.powf(p.power_law_exponent)
        }
    }
}

/// The thermal factor `1 − T*^m` (1 below T_ref).
fn softening(p: &MaterialParams, t: f64) -> f64 {
    match p.thermal_law {
        ThermalLaw::None => 1.0,
        ThermalLaw::JohnsonCook => {
            let star =
                (t - p.reference_temperature) / (p.melting_temperature - p.reference_temperature);
            if star <= 0.0 {
                1.0
            } else {
                1.0 - star.powf(p.thermal_softening_exponent)
            }
        }
    }
}

/// The plastic rate that makes the rate factor equal `ratio = q / (y Θ)` (0 if `ratio ≤ 1`).
fn inverse_rate(p: &MaterialParams, ratio: f64) -> f64 {
    if ratio <= 1.0 {
        return 0.0;
    }
    match p.rate_law {
        RateLaw::JohnsonCook => {
            p.reference_strain_rate * ((ratio - 1.0) / p.rate_sensitivity).exp()
        }
        RateLaw::CowperSymonds => {
            p.cowper_symonds_rate * (ratio - 1.0).powf(p.cowper_symonds_exponent)
        }
        RateLaw::None => panic!("a rate law is needed"),
    }
}

/// Independent (true stress, α, T) at the true strains `report` (multiples of 2e-5) for the
/// true strain rate `rate`, by RK4 on `(α, T)` in time.
fn independent(p: &MaterialParams, rate: f64, report: &[f64]) -> Vec<(f64, f64, f64)> {
    let kappa = p.taylor_quinney / (p.density * p.specific_heat);
    let derivative = |e_a: f64, alpha: f64, t: f64| {
        let (q, _) = stresses(p, e_a, alpha);
        let a_dot = inverse_rate(p, q / (hardening(p, alpha) * softening(p, t)));
        (a_dot, kappa * q * a_dot)
    };
    let step = 2e-5 / rate;
    let (mut time, mut alpha, mut temp) = (0.0, 0.0, p.initial_temperature);
    let mut out = Vec::new();
    for &strain in report {
        let n = ((strain / rate - time) / step).round() as usize;
        for _ in 0..n {
            let e = |t: f64| -rate * t;
            let k1 = derivative(e(time), alpha, temp);
            let k2 = derivative(
                e(time + 0.5 * step),
                alpha + 0.5 * step * k1.0,
                temp + 0.5 * step * k1.1,
            );
            let k3 = derivative(
                e(time + 0.5 * step),
                alpha + 0.5 * step * k2.0,
                temp + 0.5 * step * k2.1,
            );
            let k4 = derivative(e(time + step), alpha + step * k3.0, temp + step * k3.1);
            alpha += step / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
            temp += step / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
            time += step;
        }
        out.push((stresses(p, -strain, alpha).1, alpha, temp));
    }
    out
}

/// Paper hardening (Eq. 10) with a strong Johnson–Cook rate factor (C = 0.02 above
/// α̇0 = 1e-6 1/s: +46 % at 1e4 1/s) and Johnson–Cook softening from T_ref = T0 = 293.15 K.
fn eq10_johnson_cook() -> MaterialParams {
    MaterialParams {
        rate_law: RateLaw::JohnsonCook,
        rate_sensitivity: 0.02,
        reference_strain_rate: 1e-6,
        thermal_law: ThermalLaw::JohnsonCook,
        reference_temperature: 293.15,
        initial_temperature: 293.15,
        ..Default::default()
    }
}

/// Johnson–Cook power-law hardening (4340 steel: A = 792 MPa, B = 510 MPa, n = 0.26) with the
/// Cowper–Symonds factor (D = 40.4 1/s, p = 5) and no softening.
fn power_law_cowper_symonds() -> MaterialParams {
    MaterialParams {
        hardening: HardeningLaw::JohnsonCook,
        yield_stress: 792e6,
        rate_law: RateLaw::CowperSymonds,
        ..Default::default()
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The driver's curve at the true strains `report` and the given rate.
fn driver(p: &MaterialParams, rate: f64, report: &[f64]) -> Vec<UniaxialPoint<f64>> {
    let strains: Vec<f64> = report.iter().map(|e| 1.0 - (-e).exp()).collect();
    let loading = UniaxialLoading {
        strain_rate: Some(rate),
        initial_temperature: p.initial_temperature,
        ..Default::default()
    };
    uniaxial_curve(&p.principal_law().unwrap(), &strains, &loading).unwrap()
}

/// Worst deviations of the driver's (σ, α, T − T0) from the independent ones, each relative
/// to the largest value along the curve.
fn deviations(
    p: &MaterialParams,
    model: &[UniaxialPoint<f64>],
    exact: &[(f64, f64, f64)],
) -> [f64; 3] {
    let t0 = p.initial_temperature;
    let model: Vec<[f64; 3]> =
        model.iter().map(|m| [m.stress_true, m.plastic_strain, m.temperature - t0]).collect();
    let exact: Vec<[f64; 3]> = exact.iter().map(|e| [e.0, e.1, e.2 - t0]).collect();
    std::array::from_fn(|k| {
        let scale = exact.iter().fold(0.0_f64, |s, e| s.max(e[k].abs()));
        model.iter().zip(&exact).fold(0.0_f64, |w, (m, e)| w.max((m[k] - e[k]).abs() / scale))
    })
}

#[test]
fn constant_rate_curves_match_the_independent_solution() {
    // Report every 0.01 true strain from 0.01 to 0.3 (multiples of the RK4 step).
    let report: Vec<f64> = (1..=30).map(|k| 0.01 * f64::from(k)).collect();
    // The same strains with 4 points in each substep of the default (every 2.5e-5).
    let fine: Vec<f64> = (1..=12000).map(|k| 2.5e-5 * f64::from(k)).collect();
    let materials = [
        ("Eq. 10 × JC rate × JC thermal", eq10_johnson_cook()),
        ("JC power law × Cowper–Symonds", power_law_cowper_symonds()),
    ];
    for (name, p) in materials {
        for rate in [1e-3, 1e2, 1e4] {
            let exact = independent(&p, rate, &report);
            let model = driver(&p, rate, &report);
            let refined: Vec<UniaxialPoint<f64>> =
                driver(&p, rate, &fine).into_iter().skip(399).step_by(400).collect();
            let [stress, alpha, heat] = deviations(&p, &model, &exact);
            let [fine_stress, fine_alpha, fine_heat] = deviations(&p, &refined, &exact);
            let last = model.last().unwrap();
            println!(
                "{name} at {rate:e} 1/s: σ(0.3) = {:.1} MPa, T(0.3) = {:.1} K; worst deviation (of the curve's range) σ {stress:.1e}, α {alpha:.1e}, ΔT {heat:.1e}; with 4× finer substeps {fine_stress:.1e}, {fine_alpha:.1e}, {fine_heat:.1e}",
                last.stress_true * 1e-6,
                last.temperature
            );
            assert!(stress < 1e-3 && alpha < 1e-3 && heat < 1e-3, "{name} at {rate}");
            // First order in the substep (backward Euler): 4× finer, about 4× closer.
            for (coarse, fine) in [(stress, fine_stress), (alpha, fine_alpha), (heat, fine_heat)] {
                assert!(
                    fine < coarse / 2.5 || fine < 1e-7,
                    "{name} at {rate}: {coarse:e} -> {fine:e}"
                );
            }
        }
    }
}

#[test]
fn adiabatic_temperature_is_the_plastic_work_along_the_curve() {
    // Points every 1e-4 true strain to 0.3 (the substep of the rate law's driver).
    let report: Vec<f64> = (0..=3000).map(|k| 1e-4 * f64::from(k)).collect();
    let paper = MaterialParams::default();
    for (name, p, rate) in
        [("paper's law", paper, None), ("Eq. 10 × JC × JC", eq10_johnson_cook(), Some(1e3))]
    {
        let strains: Vec<f64> = report.iter().map(|e| 1.0 - (-e).exp()).collect();
        let loading = UniaxialLoading {
            strain_rate: rate,
            initial_temperature: p.initial_temperature,
            ..Default::default()
        };
        let curve = uniaxial_curve(&p.principal_law().unwrap(), &strains, &loading).unwrap();
        let kappa = p.taylor_quinney / (p.density * p.specific_heat);
        let (mut work, mut worst) = (0.0, 0.0_f64);
        let rise = curve.last().unwrap().temperature - p.initial_temperature;
        for w in curve.windows(2) {
            work += 0.5
                * (w[0].von_mises + w[1].von_mises)
                * (w[1].plastic_strain - w[0].plastic_strain);
            let heated = w[1].temperature - p.initial_temperature;
            worst = worst.max((heated - kappa * work).abs() / rise);
        }
        println!("{name}: ΔT(0.3) = {rise:.3} K, β∫q dα/(ρ c_p) = {:.3} K, worst deviation {worst:.1e} of ΔT", kappa * work);
        assert!(rise > 50.0 && worst < 5e-4, "{name}: {worst:e}");
    }
}

/// Hencky elasticity, linear hardening (y_inf = y0, h = 1.586 GPa) and the rate factor of
/// `rate_law` (JC: C = 0.03 above 1 1/s; CS: the defaults), no softening.
fn steady(rate_law: RateLaw) -> MaterialParams {
    MaterialParams {
        elastic_law: ElasticLaw::Hencky,
        saturation_stress: MaterialParams::default().yield_stress,
        rate_law,
        rate_sensitivity: 0.03,
        reference_strain_rate: 1.0,
        ..Default::default()
    }
}

#[test]
fn return_at_constant_rate_is_step_size_independent() {
    // Axial rate 1e3 1/s along (−1, 0.3, 0.3): equivalent rate ε̇_eq = (2/3)·1.3·1e3.
    let (rate, direction) = (1e3, [-1.0, 0.3, 0.3]);
    let eq_rate = 2.0 / 3.0 * 1.3 * rate;
    for rate_law in [RateLaw::JohnsonCook, RateLaw::CowperSymonds] {
        let p = steady(rate_law);
        let law = p.principal_law().unwrap();
        let (_, mu) = p.lame();
        let factor = |a_dot: f64| law.rate.unwrap().value_and_slope(a_dot).0;
        // The steady plastic rate: α̇ (3μ + h R(α̇)) = 3μ ε̇_eq.
        let a_star = bisect(0.0, eq_rate, |a| {
            a * (3.0 * mu + p.linear_hardening * factor(a)) - 3.0 * mu * eq_rate
        });
        // A state on the steady branch: α0 = 0.05, q0 = (y0 + h α0) R(α̇*), deviatoric ε_e.
        let alpha0 = 0.05;
        let q0 = (p.yield_stress + p.linear_hardening * alpha0) * factor(a_star);
        let s = q0 / (3.0 * mu);
        let start = History { alpha: alpha0, temperature: p.initial_temperature, rate: 0.0 };
        let eps0 = [-s, 0.5 * s, 0.5 * s];
        let trial = |dt: f64| std::array::from_fn(|i| eps0[i] + direction[i] * rate * dt);
        for dt in [1e-9, 1e-6, 1e-4] {
            let out = law.update(&trial(dt), start, dt).unwrap();
            let deviation = rel(out.delta_alpha / dt, a_star);
            println!("{rate_law:?}, dt = {dt:e} s: Δα/Δt = {:.9e} 1/s vs α̇* = {a_star:.9e} 1/s ({deviation:.1e})", out.delta_alpha / dt);
            assert!(deviation < 1e-9, "{rate_law:?} dt {dt}: {deviation:e}");
        }
        // One step of 1e-4 s equals 1000 steps of 1e-7 s.
        let one = law.update(&trial(1e-4), start, 1e-4).unwrap();
        let (mut eps, mut history) = (eps0, start);
        for _ in 0..1000 {
            let next: [f64; 3] = std::array::from_fn(|i| eps[i] + direction[i] * rate * 1e-7);
            let out = law.update(&next, history, 1e-7).unwrap();
            // Each step starts its return from the previous step's rate, as the solver does.
            let rate = out.delta_alpha / 1e-7;
            (eps, history) =
                (out.eps, History { alpha: out.alpha, temperature: out.temperature, rate });
        }
        assert!(rel(history.alpha, one.alpha) < 1e-10, "{} vs {}", history.alpha, one.alpha);
        for i in 0..3 {
            assert!((eps[i] - one.eps[i]).abs() < 1e-12, "ε_{i}: {} vs {}", eps[i], one.eps[i]);
        }
    }
}
