//! The minimisation of the objective `½ mean(r²)` (divided by its start value, so that the
//! tolerances are relative) by one of two methods that both use the finite-difference Jacobian
//! J of the residuals, which every gradient needs anyway:
//!
//! - [`Method::GaussNewton`] (the default): each iteration steps along the Gauss–Newton
//!   direction `−(JᵀJ)⁻¹ Jᵀr` of the current Jacobian (eigenvalues of JᵀJ floored at
//!   [`EIGEN_FLOOR`] × the largest) in a trust region, with a second start when the fit ends on
//!   a bound it did not start on ([`super::gauss_newton`]): quadratic convergence on a target
//!   the model can match, so few iterations and runs.
//! - [`Method::Lbfgs`]: argmin's L-BFGS with argmin's backtracking (Armijo) line search,
//!   preconditioned by the Gauss–Newton Hessian at the start: it works in `v` with `u = M v`,
//!   `M = (JᵀJ/N)^(−1/2)` of the start (same floor), so that its first step is the Gauss–Newton
//!   step and its quasi-Newton updates learn the rest. Measured on B1/G2 it needs 16 iterations
//!   and 87 runs where Gauss–Newton needs 4 and 26 (docs/calibration.md).
//!
//! Bounds: every point is projected into the box of the coordinates before it is evaluated
//! ([`super::params::Coordinates::project`]), and a coordinate on a bound that the gradient
//! pushes against is held there (its gradient component zeroed; Gauss–Newton solves for the
//! others only).
//!
//! Failures: a run that fails (unstable) or a point outside the model (a law the case rejects)
//! has cost +inf, so the step is refused and shortened; the point is recorded with its
//! parameters. A search ends the fit (not with an error) when its step falls below the
//! finite-difference step (the gradient cannot resolve a smaller one: converged to the
//! resolution) or after [`MAX_BACKTRACKS`] refused steps.

use std::cell::RefCell;
use std::time::Instant;

use argmin::core::{CostFunction, Error, Executor, Gradient, State};
use argmin::solver::linesearch::condition::ArmijoCondition;
use argmin::solver::linesearch::BacktrackingLineSearch;
use argmin::solver::quasinewton::LBFGS;
use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::evaluate::{Evaluator, Outcome};
use super::fd::{linearize, Linearization, Scheme};
use super::gauss_newton;
use super::params::{Bound, Unknown};
use super::ModelFitError;

/// Eigenvalues of the start's Gauss–Newton Hessian below this fraction of the largest are
/// raised to it when forming the preconditioner.
pub const EIGEN_FLOOR: f64 = 1e-10;
/// Step halvings of one line search before the fit stops for lack of decrease.
pub const MAX_BACKTRACKS: usize = 10;
/// Armijo's sufficient-decrease constant.
const ARMIJO: f64 = 1e-4;
/// How to minimise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// Gauss–Newton steps with a backtracking line search.
    #[default]
    GaussNewton,
    /// argmin's L-BFGS with a backtracking line search, preconditioned at the start.
    Lbfgs,
}

impl Method {
    /// `gauss-newton` or `lbfgs`.
    pub fn name(self) -> &'static str {
        match self {
            Self::GaussNewton => "gauss-newton",
            Self::Lbfgs => "lbfgs",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = ModelFitError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "gauss-newton" => Ok(Self::GaussNewton),
            "lbfgs" => Ok(Self::Lbfgs),
            other => Err(ModelFitError::BadOption(format!(
                "--method {other}: use gauss-newton or lbfgs"
            ))),
        }
    }
}
/// L-BFGS memory (pairs kept).
const MEMORY: usize = 7;
/// An L-BFGS run ends when the gradient of the objective falls below this.
pub const GRADIENT_TOLERANCE: f64 = 1e-10;
/// An L-BFGS run ends when the objective changes by less than this between iterations.
pub const COST_TOLERANCE: f64 = 1e-12;

/// One L-BFGS iteration as iterations.csv lists it (iteration 0 is the start).
#[derive(Clone, Debug, PartialEq)]
pub struct IterationRecord {
    /// Iteration number, 0 = start.
    pub iteration: usize,
    /// Parameter values at the iterate, in their units.
    pub values: Vec<f64>,
    /// Objective `½ mean(r²)` (dimensionless).
    pub objective: f64,
    /// Euclidean norm of the objective's gradient with respect to the coordinates `u`.
    pub gradient_norm: f64,
    /// Evaluations asked for in this iteration (line search and gradient).
    pub evaluations: usize,
    /// Simulations run in this iteration (fewer when evaluations were found done).
    pub runs: usize,
    /// Wall time of this iteration, s.
    pub wall_s: f64,
}

/// A point whose run failed or that lies outside the model.
#[derive(Clone, Debug, PartialEq)]
pub struct FailedEvaluation {
    /// Parameter values, in their units.
    pub values: Vec<f64>,
    /// Why (the run's error, or the range it violates).
    pub reason: String,
}

/// What the minimisation found.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The best point, in coordinates `u`.
    pub u: Vec<f64>,
    /// Its objective.
    pub cost: f64,
    /// The iterations, starting with the start.
    pub iterations: Vec<IterationRecord>,
    /// Failed evaluations of the line searches.
    pub failed: Vec<FailedEvaluation>,
    /// Why the minimisation stopped.
    pub stop: String,
    /// The last Jacobian computed (to reuse when it is at the best point).
    pub last: Linearization,
}

/// How to minimise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// The method.
    pub method: Method,
    /// Finite-difference scheme.
    pub scheme: Scheme,
    /// Finite-difference step in `u`.
    pub step: f64,
    /// Iteration limit.
    pub max_iterations: u64,
}

/// Minimise from the start, whose linearization `start` is given; `started` is when the fit
/// began (iteration 0 counts the work from then).
pub fn minimise(
    eval: &Evaluator,
    start: Linearization,
    options: &SolveOptions,
    started: Instant,
) -> Result<Solution, ModelFitError> {
    let n = start.u.len();
    let weight = 1.0 / start.cost.max(f64::MIN_POSITIVE);
    let preconditioner = eigen_power(&gauss_newton_hessian(&start, weight), -0.5)?;
    let m = match options.method {
        Method::GaussNewton => DMatrix::identity(n, n),
        Method::Lbfgs => preconditioner,
    };
    let problem = Problem {
        eval,
        m,
        weight,
        options: *options,
        log: RefCell::new(Log::new(start, started)),
        held: RefCell::new(vec![false; n]),
    };
    let reason = match options.method {
        Method::GaussNewton => gauss_newton::minimise(&problem),
        Method::Lbfgs => lbfgs(&problem)?,
    };
    let log = problem.log.into_inner();
    let stop = log.stop.or(reason).unwrap_or_else(|| "stopped".into());
    let (cost, u) = log.best;
    Ok(Solution { u, cost, iterations: log.iterations, failed: log.failed, stop, last: log.last })
}

/// The Gauss–Newton Hessian `w JᵀJ / N` of the weighted objective at `lin`.
fn gauss_newton_hessian(lin: &Linearization, weight: f64) -> DMatrix<f64> {
    let points = lin.residuals.len() as f64;
    lin.jacobian.transpose() * &lin.jacobian * (weight / points)
}

/// Run argmin's L-BFGS on `problem`; the reason it stopped, if it gave one.
fn lbfgs(problem: &Problem) -> Result<Option<String>, ModelFitError> {
    let n = problem.m.ncols();
    let solver = LBFGS::new(line_search()?, MEMORY)
        .with_tolerance_grad(GRADIENT_TOLERANCE)
        .and_then(|s| s.with_tolerance_cost(COST_TOLERANCE))
        .map_err(optimizer)?;
    let run = Executor::new(problem, solver)
        .configure(|state| state.param(DVector::zeros(n)).max_iters(problem.options.max_iterations))
        .run();
    Ok(match run {
        Ok(result) => result.state().get_termination_reason().map(|r| r.text().to_string()),
        Err(e) => Some(format!("the optimiser stopped: {e}")),
    })
}

/// argmin's backtracking line search on the coordinates.
type Backtracking = BacktrackingLineSearch<DVector<f64>, DVector<f64>, ArmijoCondition<f64>, f64>;

/// argmin's backtracking line search: halve the step until Armijo's condition holds.
fn line_search() -> Result<Backtracking, ModelFitError> {
    BacktrackingLineSearch::new(ArmijoCondition::new(ARMIJO).map_err(optimizer)?)
        .rho(0.5)
        .map_err(optimizer)
}

/// `Q diag(λ^power) Qᵀ` of the symmetric positive semi-definite `h = Q diag(λ) Qᵀ`, its
/// eigenvalues floored at [`EIGEN_FLOOR`] × the largest (power −1: a pseudo-inverse; −½: the
/// preconditioner).
pub(super) fn eigen_power(h: &DMatrix<f64>, power: f64) -> Result<DMatrix<f64>, ModelFitError> {
    let eigen = SymmetricEigen::new(h.clone());
    let largest = eigen.eigenvalues.iter().fold(0.0_f64, |m, l| m.max(*l));
    if !(largest > 0.0 && largest.is_finite()) {
        return Err(ModelFitError::NotIdentifiable(
            "the signals do not change with any fitted parameter (the Jacobian is zero)".into(),
        ));
    }
    let scales = eigen.eigenvalues.map(|l| l.max(EIGEN_FLOOR * largest).powf(power));
    let q = &eigen.eigenvectors;
    Ok(q * DMatrix::from_diagonal(&scales) * q.transpose())
}

fn optimizer(e: Error) -> ModelFitError {
    ModelFitError::Optimizer(e.to_string())
}

/// The record the problem keeps while argmin drives it.
pub(super) struct Log {
    /// Lowest objective seen at an iterate or line-search point, and where.
    pub(super) best: (f64, Vec<f64>),
    /// The last linearization: the base of the running line search.
    pub(super) last: Linearization,
    /// Halvings in the running line search.
    backtracks: usize,
    iterations: Vec<IterationRecord>,
    failed: Vec<FailedEvaluation>,
    /// Why a line search ended the fit, if one did.
    pub(super) stop: Option<String>,
    /// When the running iteration began, and the counters then.
    since: (Instant, usize, usize),
}

impl Log {
    fn new(start: Linearization, started: Instant) -> Self {
        Log {
            best: (start.cost, start.u.clone()),
            last: start,
            backtracks: 0,
            iterations: Vec::new(),
            failed: Vec::new(),
            stop: None,
            since: (started, 0, 0),
        }
    }
}

/// The objective in the preconditioned coordinates `v` (u = M v), for argmin.
pub(super) struct Problem<'e, 'a> {
    pub(super) eval: &'e Evaluator<'a>,
    pub(super) m: DMatrix<f64>,
    pub(super) weight: f64,
    pub(super) options: SolveOptions,
    pub(super) log: RefCell<Log>,
    /// Coordinates held at their value whatever the gradient says (a second start's first
    /// stage).
    held: RefCell<Vec<bool>>,
}

impl Problem<'_, '_> {
    /// The point `u = M v`, moved into the box of the coordinates (the objective is only ever
    /// evaluated inside it).
    pub(super) fn u(&self, v: &DVector<f64>) -> Vec<f64> {
        self.eval.coordinates().project((&self.m * v).as_slice())
    }

    /// Which coordinates are free at `lin`: not on a bound that the gradient pushes against.
    pub(super) fn free(&self, lin: &Linearization) -> Vec<bool> {
        let coordinates = self.eval.coordinates();
        let held = self.held.borrow();
        lin.gradient()
            .iter()
            .enumerate()
            .map(|(k, g)| {
                !held[k]
                    && match coordinates.bound_of(k, &lin.u) {
                        Some(Bound::Lower) => *g < 0.0,
                        Some(Bound::Upper) => *g > 0.0,
                        None => true,
                    }
            })
            .collect()
    }

    /// Hold exactly the coordinates `held` (by index).
    pub(super) fn hold(&self, held: &[usize]) {
        let mut mask = self.held.borrow_mut();
        mask.iter_mut().enumerate().for_each(|(k, h)| *h = held.contains(&k));
    }

    /// The gradient of the objective at `lin` with respect to `u`, zero in the coordinates
    /// held on a bound.
    fn masked_gradient(&self, lin: &Linearization) -> DVector<f64> {
        let free = self.free(lin);
        let g = lin.gradient();
        DVector::from_iterator(g.len(), g.iter().zip(&free).map(|(g, f)| if *f { *g } else { 0.0 }))
    }

    /// The largest change `|d_k|` of a coordinate that changes a run (a trigger delay does not:
    /// it shifts the model's record without running it); 0 if none moves.
    pub(super) fn run_length(&self, d: &DVector<f64>) -> f64 {
        let unknowns = self.eval.coordinates().unknowns();
        d.iter()
            .zip(&unknowns)
            .filter(|(_, k)| !matches!(k, Unknown::TimeOffset(_)))
            .fold(0.0_f64, |m, (d, _)| m.max(d.abs()))
    }

    /// The largest `α ≤ 1` with `u + α d` in the box: a step that would cross a bound stops on
    /// it, the other coordinates moving in proportion (projecting instead would let them take
    /// the whole step that the crossing coordinate's move was meant to go with).
    pub(super) fn to_box(&self, u: &DVector<f64>, d: &DVector<f64>) -> f64 {
        let coordinates = self.eval.coordinates();
        (0..d.len()).fold(1.0_f64, |alpha, k| {
            let (lower, upper) = coordinates.bounds(k);
            let room = if d[k] > 0.0 { upper - u[k] } else { lower - u[k] };
            if d[k] == 0.0 || alpha * d[k].abs() <= room.abs() {
                alpha
            } else {
                room.abs() / d[k].abs()
            }
        })
    }

    /// The weighted objective the last linearization predicts after the step `p`:
    /// `w ½ mean((r + J p)²)`.
    pub(super) fn model_cost(&self, p: DVector<f64>) -> f64 {
        let log = self.log.borrow();
        let lin = &log.last;
        let change = &lin.jacobian * p;
        let sum: f64 = lin.residuals.iter().zip(change.iter()).map(|(r, c)| (r + c).powi(2)).sum();
        0.5 * sum / lin.residuals.len() as f64 * self.weight
    }

    /// Stop the line search if its step is below the finite-difference step, or it has halved
    /// its step too often.
    fn check_step(&self, u: &[f64]) -> Result<(), ModelFitError> {
        let mut log = self.log.borrow_mut();
        let step = u.iter().zip(&log.last.u).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        let stop = if step < self.options.step {
            format!(
                "converged to the resolution of the gradient: the line search step {step:.2e} \
                 is below the finite-difference step {:.2e}",
                self.options.step
            )
        } else if log.backtracks >= MAX_BACKTRACKS {
            format!("no sufficient decrease after {MAX_BACKTRACKS} step halvings")
        } else {
            log.backtracks += 1;
            return Ok(());
        };
        log.stop = Some(stop.clone());
        Err(ModelFitError::Optimizer(stop))
    }
}

impl CostFunction for &Problem<'_, '_> {
    type Param = DVector<f64>;
    type Output = f64;
    fn cost(&self, v: &DVector<f64>) -> Result<f64, Error> {
        let u = self.u(v);
        if u != self.log.borrow().last.u {
            self.check_step(&u)?;
        }
        let outcome = self.eval.evaluate(std::slice::from_ref(&u))?;
        let mut log = self.log.borrow_mut();
        match outcome[0].as_ref() {
            Outcome::Ok(e) => {
                if e.cost < log.best.0 {
                    log.best = (e.cost, u);
                }
                Ok(e.cost * self.weight)
            }
            Outcome::Failed(reason) => {
                let values = self.eval.coordinates().values(&u);
                log.failed.push(FailedEvaluation { values, reason: reason.clone() });
                Ok(f64::INFINITY)
            }
        }
    }
}

impl Gradient for &Problem<'_, '_> {
    type Param = DVector<f64>;
    type Gradient = DVector<f64>;
    fn gradient(&self, v: &DVector<f64>) -> Result<DVector<f64>, Error> {
        let u = self.u(v);
        let known = self.log.borrow().last.u == u;
        let lin = if known {
            self.log.borrow().last.clone()
        } else {
            linearize(self.eval, &u, self.options.scheme, self.options.step)?
        };
        let g_u = self.masked_gradient(&lin);
        let mut log = self.log.borrow_mut();
        let progress = self.eval.progress();
        let (since, evaluations, runs) = log.since;
        let iteration = log.iterations.len();
        log.iterations.push(IterationRecord {
            iteration,
            values: self.eval.coordinates().values(&u),
            objective: lin.cost,
            gradient_norm: g_u.iter().map(|g| g * g).sum::<f64>().sqrt(),
            evaluations: progress.evaluations - evaluations,
            runs: progress.runs - runs,
            wall_s: since.elapsed().as_secs_f64(),
        });
        log.since = (Instant::now(), progress.evaluations, progress.runs);
        if lin.cost < log.best.0 {
            log.best = (lin.cost, u);
        }
        log.last = lin;
        log.backtracks = 0;
        Ok(&self.m * g_u * self.weight)
    }
}
