//! A plane driven by its own contact force through a load path of impedance Z (the face of an
//! elastic bar), solved together with the penalty forces in every step.

/// motion along its normal follows from its own normal contact force F_c through
/// `F_c = load − Z v`, with v the plane's velocity along its normal (into the material) and
/// `load` the force of the load path at rest (set before each step).
///
/// The relation is solved together with the penalty forces every step ([`impedance_step`]):
/// with the points held where they are, F_c(u) of the plane moved by u = v Δt is a sum of
/// penalty springs, piecewise linear and increasing in u, and the load path's force decreases
/// in u, so there is one root. The explicit alternative, the velocity from the last step's
/// force, is unstable for a stiff contact: a step changes F_c by K v Δt with K the stiffness of
/// all springs in contact, which feeds back as a velocity change K Δt / Z times the force
/// error, and hundreds of penalty springs on a steel bar's face make K Δt / Z ≫ 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpedanceDrive {
    /// Force of the load path on the plane at rest (v = 0), along −normal, N; set before each
    /// step (for a bar with incoming wave ε_I: 2 E A ε_I).
    pub load: f64,
    /// Impedance Z of the load path, N·s/m (ρ c0 A for a bar), > 0.
    pub impedance: f64,
    /// Displacement of the plane along its normal since the start, m.
    pub displacement: f64,
    /// Velocity along the normal in the last step, m/s.
    pub velocity: f64,
    /// Normal contact force of the last step, `load − Z v`, N (compression positive).
    pub force: f64,
}

impl ImpedanceDrive {
    /// A plane at rest, loaded by `load` (N), on a load path of impedance `impedance` (N·s/m).
    pub fn new(load: f64, impedance: f64) -> Self {
        ImpedanceDrive { load, impedance, displacement: 0.0, velocity: 0.0, force: 0.0 }
    }

    /// Largest displacement along the normal in one step of `dt` (s), m: the plane moves
    /// farthest with no contact force, `u = load Δt / Z` (F_c ≥ 0).
    pub(super) fn reach(&self, dt: f64) -> f64 {
        self.load * dt / self.impedance
    }
}

/// Newton iterations of [`impedance_step`] beyond one per gap: the root is exact after at most
/// `gaps.len() + 2` (one spare).
pub const EXTRA_ITERATIONS: usize = 3;

/// The displacement u (m) of an impedance-driven plane over one step of `dt` (s): the root of
/// `κ Σ_a max(0, u − g_a) = load − Z u / Δt`, with `gaps` g_a the gaps (m) of the contact points
/// within reach at the start of the step, `stiffness` κ each (N/m), `load` (N) and `impedance`
/// Z (N·s/m) of the load path.
///
/// Newton from `guess` (the last step's u): the left side is convex and piecewise linear in u,
/// so after at most one step the iterates approach the root from above, each on a piece with
/// fewer springs, and the root is exact (to round-off) once the piece holds it: at most
/// `gaps.len() + 2` iterations, usually two.
pub fn impedance_step(
    gaps: &[f64],
    stiffness: f64,
    load: f64,
    impedance: f64,
    dt: f64,
    guess: f64,
) -> f64 {
    let damping = impedance / dt;
    let mut u = guess.min(load / damping);
    for _ in 0..gaps.len() + EXTRA_ITERATIONS {
        let (count, sum) = gaps
            .iter()
            .filter(|&&g| g < u)
            .fold((0.0, 0.0), |(count, sum), &g| (count + 1.0, sum + g));
        let next = (load + stiffness * sum) / (stiffness * count + damping);
        if next == u {
            break;
        }
        u = next;
    }
    u
}

/// The impedance step against free flight, equal springs and an independent bisection.
#[cfg(test)]
mod tests {
    use super::impedance_step;

    /// `κ Σ max(0, u − g) − (load − Z u / Δt)`, the residual of the impedance step.
    fn residual(gaps: &[f64], k: f64, load: f64, z: f64, dt: f64, u: f64) -> f64 {
        k * gaps.iter().map(|g| (u - g).max(0.0)).sum::<f64>() - (load - z * u / dt)
    }

    #[test]
    fn impedance_step_matches_free_flight_equal_springs_and_bisection() {
        let (k, z, dt, load) = (2.5e7, 6.25e3, 1e-8, 1.6e5);
        // Nothing within reach: the plane moves freely, u = load Δt / Z.
        let free = impedance_step(&[1.0, 2.0], k, load, z, dt, 0.0);
        assert!((free - load * dt / z).abs() < 1e-15 * free, "free flight {free}");
        // N equal gaps g0 all in contact: u = (load + κ N g0) / (κ N + Z/Δt).
        let (n, g0) = (300, -1e-9);
        let gaps = vec![g0; n];
        let exact = (load + k * n as f64 * g0) / (k * n as f64 + z / dt);
        let u = impedance_step(&gaps, k, load, z, dt, 0.0);
        assert!((u - exact).abs() < 1e-12 * exact.abs(), "{u} vs {exact}");
        // Scattered gaps, several starting guesses: the root of the residual, which bisection
        // finds independently (the residual increases in u).
        let mut seed = 7u64;
        let gaps: Vec<f64> = (0..500)
            .map(|_| {
                seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.7) * 2e-7
            })
            .collect();
        let (mut lo, mut hi) = (-1e-5, load * dt / z);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if residual(&gaps, k, load, z, dt, mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        for guess in [0.0, -1e-6, 1e-6, hi] {
            let u = impedance_step(&gaps, k, load, z, dt, guess);
            assert!((u - hi).abs() < 1e-12 * hi.abs(), "guess {guess}: {u} vs bisection {hi}");
            let scale = load.abs();
            assert!(residual(&gaps, k, load, z, dt, u).abs() < 1e-9 * scale);
        }
    }
}
