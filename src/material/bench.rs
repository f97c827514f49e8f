//! Cost of one stress update, for `shpb-study bench`.

use super::{Material, PointState};
use nalgebra::Matrix3;
use std::hint::black_box;
use std::time::Instant;

/// Axial compression per call, typical of one explicit SHPB step (2661.9 1/s × 5 ns ≈ 1.3e-5).
const STEP_STRAIN: f64 = 1.0e-5;
/// Pre-strain that drives a steel point well past yield before the plastic calls.
const PRE_STRAIN: f64 = 0.02;
/// The strain rate of the paper's tests, 1/s: the probe's steps take `STEP_STRAIN / RATE`.
const RATE: f64 = 2661.9;

/// Uniaxial-strain-like incremental deformation with axial compression `strain`.
fn compression(strain: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&nalgebra::Vector3::new(
        1.0 - strain,
        1.0 + 0.3 * strain,
        1.0 + 0.3 * strain,
    ))
}

/// Calls per run of consecutive plastic steps (1 % more compression), each run starting again
/// from the pre-compressed state.
const SEQUENCE: usize = 1000;

/// Mean wall-clock cost in nanoseconds of one `material.update` call over `calls` calls.
///
/// Each call applies a small compression increment (1e-5 in 3.8 ns, one explicit step at the
/// paper's strain rate). If `plastic` is false every call starts from a copy of the virgin
/// state (an elastic step). If `plastic` is true the point is first pre-compressed by 2 % in
/// such steps (plastic for any metal-like yield stress), and the calls are runs of 1000
/// consecutive steps, each from the state the previous one left, as in an explicit run (so a
/// law that starts its return from the previous step's plastic rate sees that start; every
/// law is timed alike), each run starting again from the pre-compressed state.
pub fn stress_update_cost_ns(material: &dyn Material, plastic: bool, calls: usize) -> f64 {
    let delta_f = compression(STEP_STRAIN);
    let dt = STEP_STRAIN / RATE;
    let mut start: PointState = material.initial_state();
    if !plastic {
        let clock = Instant::now();
        for _ in 0..calls {
            let mut state = black_box(start);
            let _ = black_box(material.update(black_box(&delta_f), black_box(dt), &mut state));
            black_box(state);
        }
        return clock.elapsed().as_nanos() as f64 / calls.max(1) as f64;
    }
    for _ in 0..(PRE_STRAIN / STEP_STRAIN).round() as usize {
        // A failed pre-load step leaves the state; the timing then measures that path.
        let _ = material.update(&delta_f, dt, &mut start);
    }
    let mut state = start;
    let clock = Instant::now();
    for call in 0..calls {
        if call % SEQUENCE == 0 {
            state = black_box(start);
        }
        let _ = black_box(material.update(black_box(&delta_f), black_box(dt), &mut state));
    }
    black_box(state);
    clock.elapsed().as_nanos() as f64 / calls.max(1) as f64
}
