//! Evaluations of the model: each parameter point is a case of the study engine (the base case
//! with the parameters set, id [`case_id`]), run by [`run_cases`] into `<dir>/cases/<id>/`, so
//! the points of one batch run in parallel and a point that has run before (in this process or
//! an earlier, interrupted one) is read back instead of run again.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use crate::shpb::{Case, Progress, RunSummary};
use crate::study::{case_id, record, run_cases, run_one, CaseRunner, RunOptions, StudyCase};

use super::params::Coordinates;
use super::target::{Comparison, ModelCurves, RunSignals};
use super::ModelFitError;

/// How far a model fit is, as told to its observer after every finished evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitProgress {
    /// Evaluations asked for so far (a repeated point counts once).
    pub evaluations: usize,
    /// Of those, finished (run now or read back).
    pub done: usize,
    /// Simulations actually run by this process.
    pub runs: usize,
    /// Lowest objective so far (+inf before the first).
    pub best_objective: f64,
}

/// The result of one evaluation.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// The run reached its end time.
    Ok(Evaluated),
    /// The run failed (unstable) or the point is outside the model (e.g. μ < 0): why.
    Failed(String),
}

/// A successful evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluated {
    /// The model on the target's time base.
    pub model: ModelCurves,
    /// Scaled residuals inside the window.
    pub residuals: Vec<f64>,
    /// Objective `½ mean(r²)`.
    pub cost: f64,
}

/// Counters shared with the worker threads; the best objective is kept as f64 bits.
struct Tally {
    evaluations: AtomicUsize,
    done: AtomicUsize,
    runs: AtomicUsize,
    best: AtomicU64,
}

impl Tally {
    fn snapshot(&self) -> FitProgress {
        FitProgress {
            evaluations: self.evaluations.load(Ordering::SeqCst),
            done: self.done.load(Ordering::SeqCst),
            runs: self.runs.load(Ordering::SeqCst),
            best_objective: f64::from_bits(self.best.load(Ordering::SeqCst)),
        }
    }
}

/// The case runner of the fit, counting runs and telling the observer when one has finished.
struct Counting<'a> {
    inner: &'a dyn CaseRunner,
    tally: &'a Tally,
    observe: &'a (dyn Fn(FitProgress) + Sync),
}

impl CaseRunner for Counting<'_> {
    fn run(&self, case: &Case, dir: &Path, observe: &(dyn Fn(Progress) + Sync)) -> RunSummary {
        let summary = self.inner.run(case, dir, observe);
        self.tally.runs.fetch_add(1, Ordering::SeqCst);
        self.tally.done.fetch_add(1, Ordering::SeqCst);
        (self.observe)(self.tally.snapshot());
        summary
    }
}

/// Runs and remembers the evaluations of one fit.
pub struct Evaluator<'a> {
    base: Case,
    coordinates: Coordinates,
    comparison: Comparison,
    dir: PathBuf,
    runner: &'a dyn CaseRunner,
    jobs: Option<usize>,
    observe: &'a (dyn Fn(FitProgress) + Sync),
    tally: Tally,
    cache: RefCell<HashMap<String, Rc<Outcome>>>,
}

impl<'a> Evaluator<'a> {
    /// Evaluations of `base` (its snapshots switched off) over `coordinates`, compared by
    /// `comparison`, run by `runner` into `dir/cases/` with at most `jobs` at once.
    pub fn new(
        base: &Case,
        coordinates: Coordinates,
        comparison: Comparison,
        dir: &Path,
        runner: &'a dyn CaseRunner,
        jobs: Option<usize>,
        observe: &'a (dyn Fn(FitProgress) + Sync),
    ) -> Self {
        let mut base = base.clone();
        base.output.snapshots = 0;
        let tally = Tally {
            evaluations: AtomicUsize::new(0),
            done: AtomicUsize::new(0),
            runs: AtomicUsize::new(0),
            best: AtomicU64::new(f64::INFINITY.to_bits()),
        };
        Self {
            base,
            coordinates,
            comparison,
            dir: dir.to_path_buf(),
            runner,
            jobs,
            observe,
            tally,
            cache: RefCell::new(HashMap::new()),
        }
    }

    /// The coordinates of the fit.
    pub fn coordinates(&self) -> &Coordinates {
        &self.coordinates
    }

    /// The comparison with the target.
    pub fn comparison(&self) -> &Comparison {
        &self.comparison
    }

    /// The counters now.
    pub fn progress(&self) -> FitProgress {
        self.tally.snapshot()
    }

    /// The case of the point `u`.
    pub fn case(&self, u: &[f64]) -> Case {
        self.coordinates.case(&self.base, u)
    }

    /// Evaluate the points `us` (coordinates): the points not seen before run in parallel as
    /// one batch of study cases; the outcomes come back in the order of `us`. Errors are those
    /// of the file system only; a failed run is an [`Outcome::Failed`].
    pub fn evaluate(&self, us: &[Vec<f64>]) -> Result<Vec<Rc<Outcome>>, ModelFitError> {
        let mut ids = Vec::with_capacity(us.len());
        let mut pending: Vec<StudyCase> = Vec::new();
        for u in us {
            let case = self.case(u);
            let id = case_id(&case);
            let known = self.cache.borrow().contains_key(&id);
            if !known && !pending.iter().any(|c| c.id == id) {
                self.tally.evaluations.fetch_add(1, Ordering::SeqCst);
                match case.validate() {
                    Ok(()) => pending.push(self.study_case(id.clone(), case)),
                    Err(e) => {
                        self.remember(&id, Outcome::Failed(format!("outside the model: {e}")))
                    }
                }
            }
            ids.push(id);
        }
        if !pending.is_empty() {
            self.run(&pending)?;
        }
        let cache = self.cache.borrow();
        Ok(ids.iter().map(|id| Rc::clone(&cache[id])).collect())
    }

    /// The study case of `case`: the fitted parameters are its swept values.
    fn study_case(&self, id: String, case: Case) -> StudyCase {
        let params = self
            .coordinates
            .params()
            .iter()
            .map(|p| (p.case_path(), serde_json::Value::from(p.get(&case))))
            .collect();
        StudyCase { id, case, params }
    }

    /// Run `pending` (finished folders are read back by the engine's skip-if-done) and
    /// remember each outcome.
    fn run(&self, pending: &[StudyCase]) -> Result<(), ModelFitError> {
        let counting = Counting { inner: self.runner, tally: &self.tally, observe: self.observe };
        let opts = RunOptions { jobs: self.jobs, force: false, progress: false };
        let report = run_cases(pending, &self.dir, &counting, &opts)?;
        self.tally.done.fetch_add(report.skipped, Ordering::SeqCst);
        for c in pending {
            let outcome = self.read(&record(&self.dir, c).dir);
            self.remember(&c.id, outcome);
        }
        (self.observe)(self.tally.snapshot());
        Ok(())
    }

    /// The outcome stored in the finished run folder `dir`.
    fn read(&self, dir: &Path) -> Outcome {
        let summary = match RunSummary::read(dir) {
            Ok(s) => s,
            Err(e) => return Outcome::Failed(e.to_string()),
        };
        if !summary.is_ok() {
            return Outcome::Failed(summary.error.unwrap_or_else(|| "the run failed".into()));
        }
        let signals = self.comparison.target().signal_list();
        let model = RunSignals::read(dir, &signals).and_then(|run| self.comparison.model(&run));
        match model {
            Ok(model) => {
                let residuals = self.comparison.residuals(&model);
                let cost =
                    0.5 * residuals.iter().map(|r| r * r).sum::<f64>() / residuals.len() as f64;
                Outcome::Ok(Evaluated { model, residuals, cost })
            }
            Err(e) => Outcome::Failed(e),
        }
    }

    fn remember(&self, id: &str, outcome: Outcome) {
        if let Outcome::Ok(e) = &outcome {
            let best = f64::from_bits(self.tally.best.load(Ordering::SeqCst));
            if e.cost < best {
                self.tally.best.store(e.cost.to_bits(), Ordering::SeqCst);
            }
        }
        self.cache.borrow_mut().insert(id.to_string(), Rc::new(outcome));
    }

    /// The noise level of the run at `u`: the RMS difference of its residuals between the
    /// evaluation (run by the engine with `cores` threads, as a lone case is) and a run of the
    /// same case with another thread count, into `dir/noise/cases/<id>/`. Only the summation
    /// order of the particle-to-grid transfer differs between the two (see docs/performance.md on
    /// determinism), so the difference is the round-off noise the run itself amplifies.
    pub fn noise(&self, u: &[f64]) -> Result<f64, ModelFitError> {
        let reference = self.evaluate(&[u.to_vec()])?;
        let Outcome::Ok(reference) = reference[0].as_ref() else {
            return Err(ModelFitError::StartFailed("no noise level without a run".into()));
        };
        let case = self.case(u);
        let c = self.study_case(case_id(&case), case);
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = if cores > 1 { 1 } else { 2 };
        let noise_dir = self.dir.join("noise");
        let counting = Counting { inner: self.runner, tally: &self.tally, observe: self.observe };
        run_one(&c, &noise_dir, &counting, threads, false)?;
        match self.read(&record(&noise_dir, &c).dir) {
            Outcome::Ok(other) => {
                let n = other.residuals.len() as f64;
                let sum: f64 = other
                    .residuals
                    .iter()
                    .zip(&reference.residuals)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum();
                Ok((sum / n).sqrt())
            }
            Outcome::Failed(e) => Err(ModelFitError::StartFailed(format!("noise run: {e}"))),
        }
    }
}
