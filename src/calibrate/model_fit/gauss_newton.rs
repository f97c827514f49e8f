//! Gauss–Newton steps of the current Jacobian in a trust region, inside the box of the
//! coordinates.
//!
//! Each iteration solves for the Gauss–Newton step `−(JᵀJ)⁻¹ Jᵀr` in the free coordinates (a
//! coordinate on a bound is held when the gradient pushes against it or the step would leave
//! through it), cuts it to the box (the whole step shortened so that the first coordinate to
//! reach a bound stops on it) and to the trust region (the largest change of a coordinate that
//! changes a run; a trigger delay only shifts a record), and accepts it by the ratio ρ of the
//! actual to the predicted decrease (Moré's trust-region rules, Nocedal & Wright, Numerical
//! Optimization, 2006, algorithm 4.1): a failed run has ρ = −∞ and cuts the step to a quarter.
//!
//! A second start: the objective of an SHPB campaign can have a valley whose far end lies on a
//! bound — friction and the rate factor C both raise a shot's stress, correlated −0.96, and
//! a start 15–30 % away led to μ = 0 with C 18 % high, a local minimum with χ² = 1.3 N. When
//! the fit ends with a coordinate on a bound it did not start on, it starts again from the
//! start with that coordinate held there until the others converge, then releases it; the
//! lower of the two ends is the fit.

use argmin::core::{CostFunction, Error, Gradient};
use nalgebra::{DMatrix, DVector};

use super::super::stats::Uncertainty;
use super::fd::Linearization;
use super::params::Bound;
use super::solve::{eigen_power, Problem};

/// A Gauss–Newton iteration that lowers the objective by less than this fraction ends the fit.
pub const RELATIVE_DECREASE: f64 = 1e-10;
/// A Gauss–Newton step below this fraction of every parameter's standard error ends the fit.
pub const STEP_OF_ERROR: f64 = 0.01;
/// A Gauss–Newton step whose predicted decrease of Σr² (the residuals weighted by the records'
/// noise, so Σr² is χ²), in units of the residuals' variance s² = Σr² / (N − n), is below this
/// ends the fit: the step moves the parameters by less than
/// √0.1 ≈ 0.32 of their joint standard error, so stopping there adds at most 5 % (√1.1) to the
/// uncertainty the fit reports, while the iterations that would close that gap move the
/// parameters in steps of a few tenths of a standard error at a full Jacobian each.
pub const MIN_CHI2_DECREASE: f64 = 0.1;
/// After a step that lowered χ² by less than [`MIN_CHI2_DECREASE`], a Gauss–Newton step that
/// would lower it by less than this (a step inside one joint standard error) also ends the fit:
/// in the valley of correlated parameters (C and μ) the linearization over-predicts the decrease
/// (measured: predicted 0.1–0.5, gained 0.04–0.13 per iteration), so the steps zig-zag across
/// the minimum by a few tenths of a standard error each.
pub const WITHIN_ONE_ERROR: f64 = 1.0;

/// Largest change of a coordinate that changes a run in the first Gauss–Newton step, in `u`
/// (a law parameter's `u` is its relative change, friction's a tenth of μ): a start 15–30 %
/// away is reached in one or two steps, and a first linearization far from the answer cannot
/// throw the parameters into another valley (with C and μ correlated −0.96 an uncut first step
/// took μ to its bound 0 and ended there, C 18 % high).
pub const FIRST_RADIUS: f64 = 0.3;
/// Largest trust region, in `u`.
pub const MAX_RADIUS: f64 = 4.0;
/// A step whose decrease is below this fraction of the predicted one is refused (ρ).
pub const ACCEPT_RATIO: f64 = 1e-4;
/// Below this ratio ρ the trust region shrinks to a quarter of the step taken.
pub const SHRINK_RATIO: f64 = 0.25;
/// Above this ratio ρ a step on the trust region's edge doubles it.
pub const GROW_RATIO: f64 = 0.75;

/// How a run of Gauss–Newton iterations ended.
enum End {
    /// Converged, or reached a limit: the reason.
    Done(String),
    /// The optimiser failed (an evaluation could not be made): the reason.
    Failed(String),
}

impl End {
    fn reason(self) -> String {
        match self {
            End::Done(r) | End::Failed(r) => r,
        }
    }
}

/// Gauss–Newton on `problem` from the start, and once more when the fit ended with a coordinate
/// on a bound it did not start on (see the module docs); the reason it stopped.
pub(super) fn minimise(problem: &Problem) -> Option<String> {
    let n = problem.m.ncols();
    let first = iterate(problem, DVector::zeros(n)).reason();
    let reached = bounds_reached(problem);
    if reached.is_empty() {
        return Some(first);
    }
    let names: Vec<String> = reached.iter().map(|&k| problem.eval.coordinates().name(k)).collect();
    let first_cost = problem.log.borrow().best.0;
    problem.hold(&reached);
    let held = iterate(problem, DVector::zeros(n));
    problem.hold(&[]);
    let u = DVector::from_vec(problem.log.borrow().last.u.clone());
    let second = match held {
        End::Failed(reason) => reason,
        End::Done(_) => iterate(problem, u).reason(),
    };
    let best = problem.log.borrow().best.0;
    Some(format!(
        "{first}; {names} ended on a bound it did not start on, so a second start held it at \
         its start, then released it: {second} (objective {best:.4e} against {first_cost:.4e} \
         from the first start; the lower kept)",
        names = names.join(", ")
    ))
}

/// The coordinates on a bound at the best point that were not on it at the start.
fn bounds_reached(problem: &Problem) -> Vec<usize> {
    let coordinates = problem.eval.coordinates();
    let best = problem.log.borrow().best.1.clone();
    let start = vec![0.0; best.len()];
    (0..best.len())
        .filter(|&k| {
            coordinates.bound_of(k, &best).is_some() && coordinates.bound_of(k, &start).is_none()
        })
        .collect()
}

/// Gauss–Newton iterations on `problem` (whose coordinates are `u` itself) from `u`, each step
/// kept in a trust region and in the box; the reason it stopped.
fn iterate(problem: &Problem, mut u: DVector<f64>) -> End {
    // A search that ended the fit ([`Problem::check_step`]) left its reason in the log.
    let stopped = |e: Error| match problem.log.borrow_mut().stop.take() {
        Some(reason) => End::Done(reason),
        None => End::Failed(format!("the optimiser stopped: {e}")),
    };
    if let Err(e) = problem.gradient(&u) {
        return stopped(e);
    }
    let mut radius = FIRST_RADIUS;
    let mut gained = f64::INFINITY;
    for _ in 0..problem.options.max_iterations {
        let step = match gauss_newton_step(problem, gained) {
            Ok(step) => step,
            Err(reason) => return End::Done(reason),
        };
        let cost = step.cost;
        u = match trust_region_step(problem, &u, &step, &mut radius) {
            Ok(u) => u,
            Err(e) => return stopped(e),
        };
        if let Err(e) = problem.gradient(&u) {
            return stopped(e);
        }
        let log = problem.log.borrow();
        let new = log.last.cost * problem.weight;
        gained = chi2(cost - new, problem, log.last.residuals.len());
        drop(log);
        if cost - new <= RELATIVE_DECREASE * cost {
            return End::Done(format!(
                "converged: the objective fell by less than {RELATIVE_DECREASE:e} of itself"
            ));
        }
    }
    End::Done(format!("reached the limit of {} iterations", problem.options.max_iterations))
}

/// The point a trust-region iteration accepts along the Gauss–Newton `step` from `u`: the step
/// cut to the box and to `radius` (the largest change of a coordinate that changes a run), its
/// objective compared with the decrease the linearization predicts (ρ). A point with
/// ρ < [`ACCEPT_RATIO`] (a failed run has ρ = −∞) is refused and the step cut to a quarter;
/// ρ < [`SHRINK_RATIO`] shrinks the region to a quarter of the step, ρ > [`GROW_RATIO`] on its
/// edge doubles it. Errors when the step falls below the finite-difference step or after
/// [`super::solve::MAX_BACKTRACKS`] refusals.
fn trust_region_step(
    problem: &Problem,
    u: &DVector<f64>,
    step: &Step,
    radius: &mut f64,
) -> Result<DVector<f64>, Error> {
    let d = &step.direction;
    let run_length = problem.run_length(d);
    let mut alpha = problem.to_box(u, d);
    if run_length > 0.0 {
        alpha = alpha.min(*radius / run_length);
    }
    loop {
        let trial = u + d * alpha;
        let cost = CostFunction::cost(&problem, &trial)?;
        let predicted = step.cost - problem.model_cost(d * alpha);
        let ratio =
            if cost.is_finite() { (step.cost - cost) / predicted } else { f64::NEG_INFINITY };
        let length = alpha * run_length;
        if ratio < SHRINK_RATIO && run_length > 0.0 {
            *radius = (0.25 * length).max(f64::MIN_POSITIVE);
        } else if ratio > GROW_RATIO && length >= 0.999 * *radius {
            *radius = (2.0 * *radius).min(MAX_RADIUS);
        }
        if ratio >= ACCEPT_RATIO {
            return Ok(DVector::from_vec(problem.u(&trial)));
        }
        alpha *= 0.25;
    }
}

/// A search direction and the weighted cost where it starts.
struct Step {
    direction: DVector<f64>,
    cost: f64,
}

/// χ² of the weighted objective `cost` over `points` residuals (the objective is Σr² / 2N).
fn chi2(cost: f64, problem: &Problem, points: usize) -> f64 {
    2.0 * points as f64 * cost / problem.weight
}

/// The variance `s² = Σr² / (N − n)` of `residuals` fitted with `n` free parameters (the
/// scale of [`Uncertainty::gauss_newton`]'s standard errors), at least the smallest positive.
fn residual_variance(residuals: &[f64], n: usize) -> f64 {
    let dof = residuals.len().max(n + 1) - n;
    (residuals.iter().map(|r| r * r).sum::<f64>() / dof as f64).max(f64::MIN_POSITIVE)
}

/// The Gauss–Newton step of the last linearization, or why there is none worth taking: a
/// predicted decrease of χ² below [`MIN_CHI2_DECREASE`], or below [`WITHIN_ONE_ERROR`] after a
/// step that `gained` (lowered χ² by) less than [`MIN_CHI2_DECREASE`]; or every component
/// below [`STEP_OF_ERROR`] of its parameter's standard error (the statistics of the fit cannot
/// tell the next point from this one). A coordinate on a bound is held there when the gradient
/// pushes against the bound or when the step would leave the box through it.
fn gauss_newton_step(problem: &Problem, gained: f64) -> Result<Step, String> {
    let log = problem.log.borrow();
    let lin = &log.last;
    let coordinates = problem.eval.coordinates();
    let mut free = problem.free(lin);
    let (direction, reduced) = loop {
        if !free.iter().any(|f| *f) {
            return Err(
                "converged: every parameter is on a bound the objective pushes against".into()
            );
        }
        let (direction, reduced) = free_step(lin, &free)?;
        let leaving: Vec<usize> = (0..free.len())
            .filter(|&k| match coordinates.bound_of(k, &lin.u) {
                Some(Bound::Lower) => direction[k] < 0.0,
                Some(Bound::Upper) => direction[k] > 0.0,
                None => false,
            })
            .collect();
        if leaving.is_empty() {
            break (direction, reduced);
        }
        leaving.iter().for_each(|&k| free[k] = false);
    };
    let gradient = DVector::from_vec(lin.gradient());
    let points = lin.residuals.len() as f64;
    // Decreases of χ² in units of the residuals' variance s², the scale of the standard errors
    // the fit reports (s² ≈ 1 for records the model explains to their noise; far below 1 for
    // noise-free records fitted against their noise floor).
    let variance = residual_variance(&lin.residuals, free.iter().filter(|f| **f).count());
    let predicted = -points * gradient.dot(&direction) / variance;
    let gained = gained / variance;
    if predicted < MIN_CHI2_DECREASE {
        return Err(format!(
            "converged: the Gauss–Newton step would lower χ²/s² by {predicted:.1e}, less than \
             {MIN_CHI2_DECREASE} (below {:.2} of the joint standard error)",
            MIN_CHI2_DECREASE.sqrt()
        ));
    }
    if gained < MIN_CHI2_DECREASE && predicted < WITHIN_ONE_ERROR {
        return Err(format!(
            "converged: the last step lowered χ²/s² by {gained:.1e} and the next would by \
             {predicted:.1e}, inside one joint standard error"
        ));
    }
    let errors = Uncertainty::gauss_newton(&reduced, &lin.residuals).std_errors;
    let free_step = direction.iter().zip(&free).filter(|(_, f)| **f).map(|(d, _)| *d);
    let negligible =
        free_step.zip(&errors).all(|(d, se)| se.is_some_and(|se| d.abs() < STEP_OF_ERROR * se));
    if negligible {
        return Err(format!(
            "converged: the Gauss–Newton step is below {STEP_OF_ERROR} of every standard error"
        ));
    }
    Ok(Step { direction, cost: lin.cost * problem.weight })
}

/// The Gauss–Newton step `−(JᵀJ)⁻¹ Jᵀr` in the `free` coordinates of `lin` (0 in the others),
/// and the Jacobian's free columns.
fn free_step(lin: &Linearization, free: &[bool]) -> Result<(DVector<f64>, DMatrix<f64>), String> {
    let columns: Vec<usize> = (0..free.len()).filter(|&k| free[k]).collect();
    let reduced = lin.jacobian.select_columns(columns.iter());
    let inverse =
        eigen_power(&(reduced.transpose() * &reduced), -1.0).map_err(|e| e.to_string())?;
    let r = DVector::from_column_slice(&lin.residuals);
    let reduced_step = -(inverse * (reduced.transpose() * r));
    let mut direction = DVector::zeros(free.len());
    for (k, d) in columns.iter().zip(reduced_step.iter()) {
        direction[*k] = *d;
    }
    Ok((direction, reduced))
}
