//! The 3D finite J2 update (Eq. 9–13): objectivity, exactness on coaxial paths, dissipation,
//! quadratic local convergence, the radial Hencky return, parameter validation — for the
//! paper's law and, where marked, for the rate- and temperature-dependent law (docs/rate-law.md).

use nalgebra::{Matrix3, Rotation3, SymmetricEigen, Vector3};
use shpb_study::material::{
    von_mises_flow, ElasticLaw, History, J2Plasticity, Material, MaterialParams, NeoHooke,
    PointState, PrincipalLaw, PrincipalState, RateLaw, ThermalLaw,
};

fn j2(p: &MaterialParams) -> J2Plasticity {
    let law = p.principal_law().unwrap();
    J2Plasticity { law, density: p.density, initial_temperature: p.initial_temperature }
}

/// A time step for the rate-independent law (unused by it), s.
const DT: f64 = 1e-8;

/// The history `α_n = alpha` at the initial temperature, no previous rate (a cold start).
fn at(alpha: f64) -> History<f64> {
    History { alpha, temperature: MaterialParams::default().initial_temperature, rate: 0.0 }
}

/// The paper's law, and the same hardening with the Johnson–Cook rate factor (C = 0.02 above
/// 1 1/s) and thermal softening from T_ref = 293.15 K, starting at 673.15 K.
fn laws(elastic_law: ElasticLaw) -> [MaterialParams; 2] {
    let paper = MaterialParams { elastic_law, ..Default::default() };
    let rate_thermal = MaterialParams {
        rate_law: RateLaw::JohnsonCook,
        rate_sensitivity: 0.02,
        reference_strain_rate: 1.0,
        thermal_law: ThermalLaw::JohnsonCook,
        reference_temperature: 293.15,
        ..paper.clone()
    };
    [paper, rate_thermal]
}

/// The flow stress `y(α)·R(Δα/dt)·Θ(T_n)` after the update `out` over `dt` from the state
/// `start`, from the factors (the thermal factor at the temperature the step started from).
fn flow_stress(
    law: &PrincipalLaw<f64>,
    start: &History<f64>,
    out: &PrincipalState<f64>,
    dt: f64,
) -> f64 {
    let y = law.hardening.unwrap().yield_stress(out.alpha);
    let r = law.rate.map_or(1.0, |r| r.value_and_slope(out.delta_alpha / dt).0);
    let theta = law.thermal.map_or(1.0, |t| t.value_and_slope(start.temperature).0);
    y * r * theta
}

/// Von Mises value `√(3/2)|dev τ|` of a 3D tensor (written out here).
fn q3(t: &Matrix3<f64>) -> f64 {
    let dev = t - Matrix3::identity() * (t.trace() / 3.0);
    (1.5 * dev.norm_squared()).sqrt()
}

/// Matrix logarithm of a symmetric positive-definite tensor.
fn log_spd(b: &Matrix3<f64>) -> Matrix3<f64> {
    let e = SymmetricEigen::new(*b);
    e.eigenvectors
        * Matrix3::from_diagonal(&e.eigenvalues.map(f64::ln))
        * e.eigenvectors.transpose()
}

/// Deterministic pseudo-random increments (a small LCG; no dependency).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
    /// `I + size·A`, A with entries in (−½, ½), biased to compression along axis 0.
    fn delta_f(&mut self, size: f64) -> Matrix3<f64> {
        Matrix3::from_fn(|i, j| {
            let bias = if i == 0 && j == 0 { -0.6 } else { 0.0 };
            f64::from(u8::from(i == j)) + size * (self.next() + bias)
        })
    }
}

#[test]
fn superposed_rotation_rotates_stress_and_keeps_alpha() {
    for p in laws(ElasticLaw::NeoHooke) {
        superposed_rotation(&j2(&p));
    }
}

/// Objectivity of `law` on a pseudo-random path (steps of 1e-8 s, rates about 1e6 1/s).
fn superposed_rotation(law: &J2Plasticity) {
    let q = Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vector3::new(1.0, 2.0, -0.5)),
        0.83,
    )
    .into_inner();
    let mut rng = Lcg(7);
    let (mut a, mut b) = (law.initial_state(), law.initial_state());
    for step in 0..40 {
        let df = rng.delta_f(0.01);
        // B sees the rotated motion: F_B = Q F_A, i.e. ΔF_B = Q ΔF_A (first step) then Q ΔF_A Qᵀ.
        let df_b = if step == 0 { q * df } else { q * df * q.transpose() };
        let ta = law.update(&df, DT, &mut a).unwrap();
        let tb = law.update(&df_b, DT, &mut b).unwrap();
        let scale = ta.norm();
        assert!((tb - q * ta * q.transpose()).norm() < 1e-9 * scale, "step {step}");
        assert!((q3(&ta) - q3(&tb)).abs() < 1e-9 * scale);
        assert!((a.alpha - b.alpha).abs() <= 1e-10 * a.alpha.max(1e-12), "{} {}", a.alpha, b.alpha);
        assert!((a.temperature - b.temperature).abs() <= 1e-10 * a.temperature);
    }
    assert!(a.alpha > 0.01, "the path should be plastic, alpha {}", a.alpha);
}

#[test]
fn coaxial_axisymmetric_path_is_step_size_independent() {
    // F(t) = diag(e^{−t}, e^{0.3t}, e^{0.3t}): the flow direction stays (−1, ½, ½)·√(2/3), so the
    // exponential map is exact and one step equals many.
    for elastic_law in [ElasticLaw::NeoHooke, ElasticLaw::Hencky] {
        let law = j2(&MaterialParams { elastic_law, ..Default::default() });
        let t_end = 0.15;
        let run = |n: usize| {
            let dt = t_end / n as f64;
            let df = Matrix3::from_diagonal(&Vector3::new(
                (-dt).exp(),
                (0.3 * dt).exp(),
                (0.3 * dt).exp(),
            ));
            let mut s = PointState::default();
            let mut tau = Matrix3::zeros();
            for _ in 0..n {
                tau = law.update(&df, DT, &mut s).unwrap();
            }
            (tau, s.alpha)
        };
        let (t1, a1) = run(1);
        let (tn, an) = run(3000);
        println!("{elastic_law:?}: alpha one step {a1}, 3000 steps {an}");
        assert!((a1 - an).abs() < 1e-10 * an);
        assert!((t1 - tn).norm() < 1e-10 * tn.norm());
    }
}

#[test]
fn dissipation_is_never_negative_and_equals_delta_alpha_times_q() {
    for p in laws(ElasticLaw::NeoHooke) {
        dissipation(&j2(&p));
    }
}

/// Dissipation `τ : Δε_p = q Δα ≥ 0` and `det F_p = 1` of `law` on a pseudo-random path.
fn dissipation(law: &J2Plasticity) {
    let mut rng = Lcg(11);
    let mut s = law.initial_state();
    let mut plastic_steps = 0;
    for _ in 0..300 {
        let df = rng.delta_f(0.004);
        let b_trial = df * s.be * df.transpose();
        let alpha_n = s.alpha;
        let tau = law.update(&df, DT, &mut s).unwrap();
        // Plastic log-strain increment ½(ln b_trial − ln b_e) and the work τ on it.
        let d_plastic = (log_spd(&b_trial) - log_spd(&s.be)) * 0.5;
        let dissipation = tau.dot(&d_plastic);
        let expected = (s.alpha - alpha_n) * q3(&tau);
        // Tolerance 1e-3 Pa: round-off of the two logarithms with τ ~ 1e9 Pa.
        assert!(dissipation >= -1e-3, "negative dissipation {dissipation} Pa");
        assert!(
            (dissipation - expected).abs() <= 1e-6 * expected.abs() + 1e-3,
            "{dissipation} vs {expected}"
        );
        assert!(
            (s.be.determinant() / b_trial.determinant() - 1.0).abs() < 1e-12,
            "det F_p changed"
        );
        plastic_steps += usize::from(s.alpha > alpha_n);
    }
    assert!(plastic_steps > 50, "only {plastic_steps} plastic steps");
}

#[test]
fn elastic_steps_are_neo_hooke() {
    let p = MaterialParams::default();
    let law = j2(&p);
    let (lambda, mu) = p.lame();
    let nh = NeoHooke { lambda, mu, density: p.density };
    let df = Matrix3::new(0.999, 0.0004, 0.0, -0.0002, 1.0003, 0.0001, 0.0, 0.0002, 1.0002);
    let (mut a, mut b) = (PointState::default(), PointState::default());
    let ta = law.update(&df, DT, &mut a).unwrap();
    let tb = nh.update(&df, DT, &mut b).unwrap();
    assert_eq!(a.alpha, 0.0);
    assert!((ta - tb).norm() <= 1e-14 * tb.norm());
    assert_eq!(law.p_wave_modulus(), nh.p_wave_modulus());
}

#[test]
fn local_newton_converges_quadratically_on_a_large_step() {
    let laws = [ElasticLaw::NeoHooke, ElasticLaw::Hencky].map(laws);
    for p in laws.iter().flatten() {
        let law = p.principal_law().unwrap();
        // One 8 % step in a general (non-axisymmetric) direction from a hardened state, in
        // 1e-5 s (about 8000 1/s).
        let eps_trial = [-0.08, 0.05, 0.01];
        let dt = 1e-5;
        let mut trace = Vec::new();
        let out = law.update_traced(&eps_trial, at(0.02), dt, Some(&mut trace)).unwrap();
        let name = format!("{:?}, rate {:?}", p.elastic_law, p.rate_law);
        println!("{name}: {} iterations, residuals {trace:?}", out.iterations);
        assert!(out.iterations <= 8, "{} iterations", out.iterations);
        // Quadratic: once in the asymptotic range, r_{k+1} ≤ C r_k² (digits double).
        // (Hencky with a rate factor: the radial pre-solve is exact, no iteration is left.)
        let asymptotic: Vec<_> = trace.windows(2).filter(|w| w[0] < 1e-3 && w[1] > 1e-15).collect();
        assert!(!asymptotic.is_empty() || trace[0] < 1e-13, "{name}: {trace:?}");
        for w in asymptotic {
            assert!(w[1] <= 10.0 * w[0] * w[0], "not quadratic: {:e} -> {:e}", w[0], w[1]);
        }
        let (q, _) = von_mises_flow(&out.tau);
        let y = flow_stress(&law, &at(0.02), &out, dt);
        assert!((q - y).abs() < 1e-9 * y, "{name}: q {q} Y {y}");
    }
}

#[test]
fn warm_started_return_gives_the_cold_started_stress_and_stays_quadratic() {
    // An explicit run's sequence: 3000 steps of 1e-5 axial compression (uniaxial-strain-like,
    // (−1, 0.3, 0.3)) at the paper's 2661.9 1/s, each starting from the previous state, for
    // the Johnson–Cook rate (with softening), Cowper–Symonds (defaults) and both elastic laws.
    let dt = 1e-5 / 2661.9;
    let direction = [-1.0, 0.3, 0.3];
    let [_, jc] = laws(ElasticLaw::NeoHooke);
    let cs = MaterialParams { rate_law: RateLaw::CowperSymonds, ..Default::default() };
    let hencky = MaterialParams { elastic_law: ElasticLaw::Hencky, ..cs.clone() };
    for p in [jc, cs, hencky] {
        let law = p.principal_law().unwrap();
        let name = format!("{:?}, {:?}", p.elastic_law, p.rate_law);
        let (mut eps, mut warm) = ([0.0; 3], at(0.0));
        let (mut worst, mut iterations, mut plastic) = (0.0_f64, [0usize; 2], 0);
        for step in 0..3000 {
            let trial: [f64; 3] = std::array::from_fn(|i| eps[i] + 1e-5 * direction[i]);
            let mut trace = Vec::new();
            let out = law.update_traced(&trial, warm, dt, Some(&mut trace)).unwrap();
            let cold = law.update(&trial, History { rate: 0.0, ..warm }, dt).unwrap();
            // Both returns stop at a scaled residual below 1e-13 (strain): their stresses
            // differ by at most about 2μ·1e-13, ~2e-11 of the flow stress.
            let scale = von_mises_flow(&cold.tau).0;
            for i in 0..3 {
                worst = worst.max((out.tau[i] - cold.tau[i]).abs() / scale);
            }
            // Δα to the same absolute accuracy (the residual is in strain units).
            let gap = (out.delta_alpha - cold.delta_alpha).abs();
            assert!(
                gap < 1e-12,
                "{name} step {step}: Δα {} vs {}",
                out.delta_alpha,
                cold.delta_alpha
            );
            if out.delta_alpha > 0.0 {
                plastic += 1;
                iterations[0] += out.iterations;
                iterations[1] += cold.iterations;
                // Quadratic in the asymptotic range, as from a cold start: the unknown is ln Δα,
                // whose residual's curvature is Δα, so r_{k+1} ≈ r_k² / (2Δα).
                for w in trace.windows(2).filter(|w| w[0] < 1e-3 && w[1] > 1e-15) {
                    let bound = w[0] * w[0] / out.delta_alpha;
                    assert!(w[1] <= bound, "{name}: not quadratic: {trace:?}");
                }
            }
            eps = out.eps;
            warm = History { alpha: out.alpha, temperature: out.temperature, rate: 0.0 };
            warm.rate = out.delta_alpha / dt;
        }
        println!(
            "{name}: warm vs cold stress within {worst:.1e} of q; local Newton iterations {} warm, {} cold over {plastic} plastic steps (α = {:.4})",
            iterations[0], iterations[1], warm.alpha
        );
        assert!(worst < 1e-10, "{name}: {worst:e}");
        assert!(warm.alpha > 0.01, "{name}: the steps must be plastic, α = {}", warm.alpha);
        // One local iteration per step, as the paper's law takes from its radial guess (the
        // warm start's pre-solve stops earlier than the cold one's, which can leave none).
        assert!(iterations[0] <= plastic, "{name}: {iterations:?} in {plastic} steps");
    }
}

#[test]
fn hencky_return_is_radial() {
    // Hencky: dev τ = 2μ dev ε, so the return is radial, q = q_trial − 3μΔα and
    // q_trial − 3μΔα = y(α_n + Δα). With linear hardening (y_inf = y0) Δα has a closed form.
    let p = MaterialParams {
        elastic_law: ElasticLaw::Hencky,
        saturation_stress: 625.95e6,
        ..Default::default()
    };
    let law = p.principal_law().unwrap();
    let (_, mu) = p.lame();
    let eps_trial = [-0.03, 0.004, 0.012];
    let alpha_n = 0.05;
    let trial = law.elasticity.principal_stress(&eps_trial);
    let (q_trial, m_trial) = von_mises_flow(&trial.tau);
    let out = law.update(&eps_trial, at(alpha_n), 0.0).unwrap();
    let closed =
        (q_trial - p.yield_stress - p.linear_hardening * alpha_n) / (3.0 * mu + p.linear_hardening);
    assert!((out.delta_alpha - closed).abs() < 1e-12 * closed, "{} vs {closed}", out.delta_alpha);
    let (q, m) = von_mises_flow(&out.tau);
    assert!((q - (q_trial - 3.0 * mu * closed)).abs() < 1e-9 * q);
    for i in 0..3 {
        assert!((m[i] - m_trial[i]).abs() < 1e-12, "flow direction turned");
        assert!((out.eps[i] - (eps_trial[i] - closed * m_trial[i])).abs() < 1e-14);
    }
}

#[test]
fn validate_names_parameter_value_and_range() {
    type Spoil = fn(&mut MaterialParams);
    let cases: [(Spoil, &str, &str, &str); 6] = [
        (|p| p.youngs_modulus = -1.0e9, "youngs_modulus", "-1000000000", "> 0 Pa"),
        (|p| p.poisson_ratio = 0.5, "poisson_ratio", "0.5", "-1 < ν < 0.5"),
        (|p| p.density = 0.0, "density", "0", "> 0 kg/m³"),
        (|p| p.yield_stress = f64::NAN, "yield_stress", "NaN", "> 0 Pa"),
        (|p| p.linear_hardening = -2.0, "linear_hardening", "-2", ">= 0 Pa"),
        (|p| p.hardening_exponent = f64::INFINITY, "hardening_exponent", "inf", ">= 0"),
    ];
    for (spoil, name, value, range) in cases {
        let mut p = MaterialParams::default();
        spoil(&mut p);
        let msg = p.validate().unwrap_err().to_string();
        println!("{msg}");
        assert!(msg.contains(name) && msg.contains(value) && msg.contains(range), "{msg}");
        assert!(p.build().is_err());
    }
    assert!(MaterialParams::default().validate().is_ok());
    let (lambda, mu) = MaterialParams::default().lame();
    assert!((lambda - 73.6e9).abs() < 1.0 && (mu - 73.6e9).abs() < 1.0); // ν = 1/4: λ = μ = E/2.5
}

#[test]
fn case_file_names_and_elastic_law_parse() {
    let p: MaterialParams =
        toml::from_str("yield_stress = 7e8\nelastic_law = \"hencky\"\nplasticity = false").unwrap();
    assert_eq!(p.elastic_law, ElasticLaw::Hencky);
    assert!(!p.plasticity && p.yield_stress == 7e8 && p.youngs_modulus == 184.0e9);
    assert!(toml::from_str::<MaterialParams>("elastic_law = \"mooney\"").is_err());
    assert!(toml::from_str::<MaterialParams>("youngs_modulu = 1.0").is_err());
    // purely elastic: no arc length, however large the step
    let law = p.build().unwrap();
    let mut s = PointState::default();
    law.update(&Matrix3::from_diagonal(&Vector3::new(0.9, 1.02, 1.02)), DT, &mut s).unwrap();
    assert_eq!(s.alpha, 0.0);
}

#[test]
fn very_large_steps_converge_and_bad_input_fails_cleanly() {
    for p in laws(ElasticLaw::NeoHooke) {
        let law = p.principal_law().unwrap();
        for size in [0.1, 0.3, 0.6] {
            for dir in [[-1.0, 0.5, 0.5], [-1.0, 0.2, 0.8], [0.3, -1.0, 0.4], [-0.2, -0.2, 0.1]] {
                let eps_trial = dir.map(|d| d * size);
                let dt = size / 1e3; // about 1000 1/s
                let out = law.update(&eps_trial, at(0.0), dt).unwrap();
                let (q, _) = von_mises_flow(&out.tau);
                let y = flow_stress(&law, &at(0.0), &out, dt);
                let case = format!("{:?} {size} {dir:?}", p.rate_law);
                assert!(out.iterations <= 12, "{case}: {} iterations", out.iterations);
                assert!((q - y).abs() < 1e-9 * y, "{case}: q {q} y {y}");
                // plastic flow is isochoric: the trace of the log strain is kept
                let tr = |e: [f64; 3]| e[0] + e[1] + e[2];
                assert!((tr(out.eps) - tr(eps_trial)).abs() < 1e-13);
            }
        }
    }
    let law = MaterialParams::default().principal_law().unwrap();
    assert!(law.update(&[f64::NAN, 0.0, 0.0], at(0.0), 0.0).is_err());
    let j2 = j2(&MaterialParams::default());
    let mut s = PointState::default();
    assert!(j2.update(&Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0)), DT, &mut s).is_err());
    assert!(j2.update(&(Matrix3::identity() * f64::NAN), DT, &mut s).is_err());
    assert_eq!(s, PointState::default(), "a failed update must leave the state alone");
}

#[test]
fn paper_law_returns_in_one_newton_iteration_on_an_explicit_run_s_steps() {
    // An explicit run's steps: 2000 of 1e-4 axial compression ((−1, 0.3, 0.3): lateral flow
    // that the return must complete). The radial start with the trial state's m·D·m is
    // first-order exact, so one Newton step reaches the 1e-13 tolerance (3μ took two for
    // Neo-Hooke) but near the onset of yield; the converged stress is on the yield surface.
    let direction = [-1.0, 0.3, 0.3];
    for p in [ElasticLaw::NeoHooke, ElasticLaw::Hencky]
        .map(|e| MaterialParams { elastic_law: e, ..Default::default() })
    {
        let law = p.principal_law().unwrap();
        let (mut eps, mut start) = ([0.0; 3], at(0.0));
        let (mut plastic, mut iterations) = (0, 0);
        for _ in 0..2000 {
            let trial: [f64; 3] = std::array::from_fn(|i| eps[i] + 1e-4 * direction[i]);
            let out = law.update(&trial, start, 1e-8).unwrap();
            if out.delta_alpha > 0.0 {
                plastic += 1;
                iterations += out.iterations;
                let (q, _) = von_mises_flow(&out.tau);
                let y = flow_stress(&law, &start, &out, 1e-8);
                assert!((q - y).abs() < 1e-9 * y, "{:?}: q {q} Y {y}", p.elastic_law);
            }
            eps = out.eps;
            start = History { alpha: out.alpha, temperature: out.temperature, rate: 0.0 };
        }
        println!("{:?}: {iterations} iterations over {plastic} plastic steps", p.elastic_law);
        assert!(plastic > 1500, "{:?}: {plastic} plastic steps", p.elastic_law);
        // (Measured: Neo-Hooke 1973 iterations over 1968 plastic steps, the second ones at
        // the onset of yield, where α jumps from 0; Hencky 1134, its start often exact.)
        assert!(iterations * 100 <= plastic * 101, "{:?}: {iterations} iterations", p.elastic_law);
    }
}
