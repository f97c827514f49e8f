//! MPM core against independent answers: exact patch test, conservation, wave speed, vibration
//! period and energy (the CPDI identities are tested beside the code, in src/mpm/cpdi.rs).

use crate::common::{box_mesh, lcg};
use nalgebra::{Matrix3, Vector3};
use shpb_study::material::NeoHooke;
use shpb_study::mpm::NodeMotion;
use shpb_study::mpm::{Grid, Particles, Solver};

fn steel() -> NeoHooke {
    NeoHooke::from_young(200e9, 0.3, 7800.0)
}

fn solver_for(mesh_n: [usize; 3], size: [f64; 3], distortion: f64, h: f64, dt: f64) -> Solver {
    let mesh = box_mesh(mesh_n, size, distortion);
    let material = steel();
    let particles = Particles::from_mesh(&mesh, &material).expect("mesh");
    let limits = [Vector3::repeat(-1.0), Vector3::repeat(1.0)];
    Solver::new(particles, Grid::new(Vector3::repeat(h), limits), Box::new(material), dt)
}

#[test]
fn linear_velocity_field_is_reproduced_exactly() {
    let mut s = solver_for([4, 4, 4], [2e-3, 2e-3, 2e-3], 0.2, 0.7e-3, 1e-8);
    // Give the points a finite deformation first, so the test covers g_a = F⁻ᵀ g_a0.
    let f0 = Matrix3::new(1.05, 0.02, 0.0, -0.01, 0.97, 0.03, 0.0, 0.01, 1.02);
    for i in 0..s.particles.len() {
        s.particles.def_grad[i] = f0;
        s.particles.x[i] = f0 * s.particles.x[i];
    }
    let [lo, hi] = s.particles.corner_bounds();
    s.grid.fit(lo, hi).expect("fit");
    let l = Matrix3::new(3.0, -1.0, 2.0, 0.5, -2.0, 1.0, 1.5, 0.25, 4.0) * 1e3; // 1/s
    let v0 = Vector3::new(1.0, -2.0, 0.5);
    s.grid.motion = (0..s.grid.nodes.len())
        .map(|i| NodeMotion {
            velocity: v0 + l * s.grid.node_position(i),
            acceleration: Vector3::zeros(),
        })
        .collect();
    let x_before = s.particles.x.clone();
    s.grid_to_particle();
    let dt = s.dt;
    for i in 0..s.particles.len() {
        let expected_df = Matrix3::identity() + l * dt;
        let err = (s.particles.delta_def_grad[i] - expected_df).norm();
        assert!(err < 1e-13, "ΔF error {err}");
        let expected_x = x_before[i] + (v0 + l * x_before[i]) * dt;
        assert!((s.particles.x[i] - expected_x).norm() < 1e-18);
    }
}

#[test]
fn free_flight_conserves_mass_and_momentum_and_translation_is_stress_free() {
    let mut s = solver_for([4, 3, 5], [2e-3, 1.5e-3, 2.5e-3], 0.15, 0.6e-3, 2e-8);
    let v0 = Vector3::new(3.0, -1.0, 2.0);
    for v in &mut s.particles.v {
        *v = v0;
    }
    let m0: f64 = s.particles.mass.iter().sum();
    for _ in 0..50 {
        s.step().expect("step");
    }
    let grid_mass: f64 = s.grid.nodes.iter().map(|n| n.mass).sum();
    assert!((grid_mass - m0).abs() / m0 < 1e-13, "grid mass {grid_mass} vs {m0}");
    for i in 0..s.particles.len() {
        assert!((s.particles.v[i] - v0).norm() < 1e-12);
        assert!((s.particles.def_grad[i] - Matrix3::identity()).norm() < 1e-12);
        assert!(s.particles.stress[i].norm() < 1.0, "stress {} Pa", s.particles.stress[i].norm());
    }

    // Now with random velocities (internal stresses develop): momentum is conserved to round-off.
    let mut seed = 7;
    for v in &mut s.particles.v {
        *v = Vector3::from_fn(|_, _| 2.0 * lcg(&mut seed) - 1.0);
    }
    let p0 = s.particles.momentum();
    let scale: f64 = s.particles.v.iter().zip(&s.particles.mass).map(|(v, m)| v.norm() * m).sum();
    for _ in 0..100 {
        s.step().expect("step");
    }
    let drift = (s.particles.momentum() - p0).norm() / scale;
    assert!(drift < 1e-12, "momentum drift {drift}");
    assert!(s.particles.stress.iter().any(|sig| sig.norm() > 1e6), "stresses developed");
}

/// A thin free bar along y: `n` × 2 × 2 bricks of 0.5 mm, length `len`.
fn bar(len: f64, ny: usize, dt: f64) -> Solver {
    solver_for([2, ny, 2], [1e-3, len, 1e-3], 0.0, 0.5e-3, dt)
}

fn bar_speed() -> f64 {
    (200e9f64 / 7800.0).sqrt()
}

#[test]
fn longitudinal_wave_travels_at_bar_speed() {
    let len = 0.12;
    let mut s = bar(len, 240, 4e-8);
    // A smooth velocity pulse in the middle splits into two pulses at ±c0.
    let width = 6e-3;
    for i in 0..s.particles.len() {
        let y = s.particles.x[i].y - 0.5 * len;
        s.particles.v[i] = Vector3::new(0.0, 0.1 * (-(y / width).powi(2)).exp(), 0.0);
    }
    let centroid = |s: &Solver| {
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..s.particles.len() {
            let y = s.particles.x[i].y - 0.5 * len;
            let e = s.particles.mass[i] * s.particles.v[i].norm_squared();
            if y > 0.0 {
                num += e * y;
                den += e;
            }
        }
        num / den
    };
    let run_to = |s: &mut Solver, t: f64| {
        while s.time < t - 1e-15 {
            s.step().expect("step");
        }
    };
    let (t1, t2) = (4e-6, 9e-6);
    run_to(&mut s, t1);
    let y1 = centroid(&s);
    run_to(&mut s, t2);
    let y2 = centroid(&s);
    let c = (y2 - y1) / (t2 - t1);
    let c0 = bar_speed();
    eprintln!("wave speed {c:.1} vs {c0:.1}");
    assert!((c - c0).abs() / c0 < 0.02, "wave speed {c:.1} m/s vs c0 = {c0:.1} m/s");
}

/// Neo-Hooke strain energy of Eq. 12 for deformation gradient `f`, J/m³ (independent of the code).
fn neo_hooke_energy(f: &Matrix3<f64>, lambda: f64, mu: f64) -> f64 {
    let j = f.determinant();
    let c = f.transpose() * f;
    lambda / 4.0 * (j * j - 1.0 - (j * j).ln()) + mu / 2.0 * (c.trace() - 3.0 - (j * j).ln())
}

#[test]
fn free_bar_vibrates_with_analytic_period_and_keeps_energy() {
    let len = 0.04;
    let c0 = bar_speed();
    let period = 2.0 * len / c0; // free–free fundamental mode
    let mut s = bar(len, 80, 5e-8);
    let amp = 0.05; // m/s, small amplitude
    for i in 0..s.particles.len() {
        let y = s.particles.x[i].y;
        s.particles.v[i] = Vector3::new(0.0, amp * (std::f64::consts::PI * y / len).cos(), 0.0);
    }
    let m = steel();
    let energy = |s: &Solver| {
        let p = &s.particles;
        let strain: f64 = (0..p.len())
            .map(|i| p.domain[i].volume * neo_hooke_energy(&p.def_grad[i], m.lambda, m.mu))
            .sum();
        p.kinetic_energy() + strain
    };
    let e0 = energy(&s);
    // The end's velocity v(0, t) ∝ cos(2π t / T): find its zero crossings.
    let end: Vec<usize> = (0..s.particles.len()).filter(|&i| s.particles.x[i].y < 0.5e-3).collect();
    let end_velocity = |s: &Solver| end.iter().map(|&i| s.particles.v[i].y).sum::<f64>();
    let mut crossings = Vec::new();
    let mut prev = end_velocity(&s);
    let mut worst: f64 = 0.0;
    while s.time < 3.2 * period {
        s.step().expect("step");
        let v = end_velocity(&s);
        if prev.signum() != v.signum() {
            crossings.push(s.time - s.dt * v / (v - prev)); // linear interpolation
        }
        prev = v;
        worst = worst.max((energy(&s) - e0).abs() / e0);
    }
    assert!(crossings.len() >= 6, "{} crossings", crossings.len());
    let measured =
        (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64 * 2.0;
    eprintln!("period {measured:e} vs {period:e}");
    assert!((measured - period).abs() / period < 0.02, "period {measured:e} s vs {period:e} s");
    // USL with FLIP dissipates a little; over three periods we measure well under 5 %.
    assert!(worst < 0.05, "energy error {worst}");
    eprintln!("energy drift over 3.2 periods: {:.3} %", worst * 100.0);
}
