//! Evaluations of the model: a parameter point is one case per shot (the shot's case with the
//! parameters set, id [`case_id`]), run by the fit's [`Executor`] into `<dir>/cases/<id>/`, so
//! the runs of one batch of points run in parallel (or as one SLURM job array), a case shared by
//! several points (a trigger delay or another shot's friction changes no run) runs once, and a
//! case that has run before (in this process or an earlier, interrupted one) is read back
//! instead of run again. The curves of a campaign are driven in-process at every point.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use crate::shpb::{Case, RunSummary};
use crate::study::store::CaseState;
use crate::study::{case_id, record, StudyCase};

use super::campaign::{curve_models, Campaign, Prepared};
use super::executor::Executor;
use super::params::{Coordinates, ModelParam, Unknown};
use super::target::{EvaluationFailure, ModelCurves, RunSignals};
use super::ModelFitError;

/// How far a model fit is, as told to its observer after every finished run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitProgress {
    /// Runs asked for so far (a case asked for twice counts once).
    pub evaluations: usize,
    /// Of those, finished (run now or read back).
    pub done: usize,
    /// Simulations actually run by this process.
    pub runs: usize,
    /// Lowest objective so far (+inf before the first).
    pub best_objective: f64,
}

/// The result of evaluating one parameter point.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// Every shot's run reached its end time and every curve was driven.
    Ok(Evaluated),
    /// A run failed (unstable), the point is outside the model, or a curve's driver failed: why.
    Failed(String),
}

/// A successful evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluated {
    /// Per shot, the model on the record's time base.
    pub shots: Vec<ModelCurves>,
    /// Per curve, the model stress at its strains, Pa.
    pub curves: Vec<Vec<f64>>,
    /// Weighted residuals ([`super::campaign`]).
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

    /// Count a finished run and tell `observe`.
    fn ran(&self, observe: &(dyn Fn(FitProgress) + Sync)) {
        self.runs.fetch_add(1, Ordering::SeqCst);
        self.done.fetch_add(1, Ordering::SeqCst);
        observe(self.snapshot());
    }
}

/// A run's signals, or why there are none.
type RunOutcome = Rc<Result<RunSignals, EvaluationFailure>>;

/// Runs and remembers the evaluations of one fit.
pub struct Evaluator<'a> {
    campaign: Campaign,
    prepared: Prepared,
    coordinates: Coordinates,
    dir: PathBuf,
    executor: &'a Executor<'a>,
    observe: &'a (dyn Fn(FitProgress) + Sync),
    tally: Tally,
    runs: RefCell<HashMap<String, RunOutcome>>,
    points: RefCell<HashMap<Vec<u64>, Rc<Outcome>>>,
    reused: RefCell<Vec<String>>,
}

impl<'a> Evaluator<'a> {
    /// Evaluations of `campaign` (its shots' snapshots switched off) over `coordinates`, run by
    /// `executor` into `dir/cases/`.
    pub fn new(
        campaign: &Campaign,
        prepared: Prepared,
        coordinates: Coordinates,
        dir: &Path,
        executor: &'a Executor<'a>,
        observe: &'a (dyn Fn(FitProgress) + Sync),
    ) -> Self {
        let mut campaign = campaign.clone();
        campaign.shots.iter_mut().for_each(|s| s.case.output.snapshots = 0);
        let tally = Tally {
            evaluations: AtomicUsize::new(0),
            done: AtomicUsize::new(0),
            runs: AtomicUsize::new(0),
            best: AtomicU64::new(f64::INFINITY.to_bits()),
        };
        Self {
            campaign,
            prepared,
            coordinates,
            dir: dir.to_path_buf(),
            executor,
            observe,
            tally,
            runs: RefCell::new(HashMap::new()),
            points: RefCell::new(HashMap::new()),
            reused: RefCell::new(Vec::new()),
        }
    }

    /// The coordinates of the fit.
    pub fn coordinates(&self) -> &Coordinates {
        &self.coordinates
    }

    /// The campaign fitted.
    pub fn campaign(&self) -> &Campaign {
        &self.campaign
    }

    /// The campaign prepared for residuals.
    pub fn prepared(&self) -> &Prepared {
        &self.prepared
    }

    /// The counters now.
    pub fn progress(&self) -> FitProgress {
        self.tally.snapshot()
    }

    /// The ids of the runs read back from earlier calls instead of run.
    pub fn reused(&self) -> Vec<String> {
        self.reused.borrow().clone()
    }

    /// The case of shot `shot` at the point `u`.
    pub fn case(&self, shot: usize, u: &[f64]) -> Case {
        self.coordinates.case(shot, &self.campaign.shots[shot].case, u)
    }

    /// Evaluate the points `us` (coordinates inside the box): the runs not seen before run in
    /// parallel as one batch of study cases; the outcomes come back in the order of `us`.
    /// Errors are those of the file system only; a failed run is an [`Outcome::Failed`].
    pub fn evaluate(&self, us: &[Vec<f64>]) -> Result<Vec<Rc<Outcome>>, ModelFitError> {
        let mut pending: Vec<StudyCase> = Vec::new();
        for u in us.iter().filter(|u| !self.points.borrow().contains_key(&key(u))) {
            for shot in 0..self.campaign.shots.len() {
                let case = self.case(shot, u);
                let id = case_id(&case);
                if self.runs.borrow().contains_key(&id) || pending.iter().any(|c| c.id == id) {
                    continue;
                }
                self.tally.evaluations.fetch_add(1, Ordering::SeqCst);
                match case.validate() {
                    Ok(()) => pending.push(self.study_case(id, case)),
                    Err(e) => {
                        let why = EvaluationFailure::OutsideModel(e);
                        self.runs.borrow_mut().insert(id, Rc::new(Err(why)));
                    }
                }
            }
        }
        if !pending.is_empty() {
            self.run(&pending)?;
        }
        Ok(us.iter().map(|u| self.outcome(u)).collect())
    }

    /// The outcome at `u` from the runs of its shots (all known by now), remembered.
    fn outcome(&self, u: &[f64]) -> Rc<Outcome> {
        if let Some(known) = self.points.borrow().get(&key(u)) {
            return Rc::clone(known);
        }
        let outcome = Rc::new(self.combine(u));
        if let Outcome::Ok(e) = outcome.as_ref() {
            let best = f64::from_bits(self.tally.best.load(Ordering::SeqCst));
            if e.cost < best {
                self.tally.best.store(e.cost.to_bits(), Ordering::SeqCst);
            }
        }
        self.points.borrow_mut().insert(key(u), Rc::clone(&outcome));
        outcome
    }

    /// The shots' models and the curves' stresses at `u`, and their residuals.
    fn combine(&self, u: &[f64]) -> Outcome {
        let mut shots = Vec::with_capacity(self.campaign.shots.len());
        for (k, (shot, prepared)) in
            self.campaign.shots.iter().zip(&self.prepared.shots).enumerate()
        {
            let id = case_id(&self.case(k, u));
            let run = self.runs.borrow().get(&id).cloned();
            let signals = match run.as_deref() {
                Some(Ok(signals)) => signals.clone(),
                Some(Err(why)) => return Outcome::Failed(format!("shot {}: {why}", shot.name)),
                None => return Outcome::Failed(format!("shot {}: run {id} is missing", shot.name)),
            };
            let delay = self.coordinates.time_offset(k, u);
            match prepared.comparison.model(&signals, delay) {
                Ok(model) => shots.push(model),
                Err(why) => return Outcome::Failed(format!("shot {}: {why}", shot.name)),
            }
        }
        let material = self.case(0, u).material;
        let curves = match curve_models(&self.campaign, &material) {
            Ok(curves) => curves,
            Err(why) => return Outcome::Failed(why.to_string()),
        };
        let residuals = self.prepared.residuals(&self.campaign, &shots, &curves);
        let cost = 0.5 * residuals.iter().map(|r| r * r).sum::<f64>() / residuals.len() as f64;
        Outcome::Ok(Evaluated { shots, curves, residuals, cost })
    }

    /// The study case of `case`: the fitted parameters (and the friction, if a shot's own is
    /// fitted) are its swept values.
    fn study_case(&self, id: String, case: Case) -> StudyCase {
        let mut params: Vec<(String, serde_json::Value)> = Vec::new();
        for unknown in self.coordinates.unknowns() {
            let param = match unknown {
                Unknown::Shared(p) => p,
                Unknown::ShotFriction(_) => ModelParam::Friction,
                Unknown::TimeOffset(_) => continue,
            };
            if !params.iter().any(|(path, _)| *path == param.case_path()) {
                params.push((param.case_path(), serde_json::Value::from(param.get(&case))));
            }
        }
        StudyCase { id, case, params }
    }

    /// Run `pending` (finished folders are read back by the executor's skip-if-done) and
    /// remember each run's signals.
    fn run(&self, pending: &[StudyCase]) -> Result<(), ModelFitError> {
        let finished = pending
            .iter()
            .filter(|c| matches!(record(&self.dir, c).state(), CaseState::Finished(_)))
            .map(|c| c.id.clone());
        self.reused.borrow_mut().extend(finished);
        let (tally, observe) = (&self.tally, self.observe);
        let skipped = self.executor.run(pending, &self.dir, None, &|| tally.ran(observe))?;
        self.tally.done.fetch_add(skipped, Ordering::SeqCst);
        for c in pending {
            let signals = self.read(&record(&self.dir, c).dir);
            self.runs.borrow_mut().insert(c.id.clone(), Rc::new(signals));
        }
        (self.observe)(self.tally.snapshot());
        Ok(())
    }

    /// The fitted signals stored in the finished run folder `dir`.
    fn read(&self, dir: &Path) -> Result<RunSignals, EvaluationFailure> {
        let summary = RunSummary::read(dir)?;
        if !summary.is_ok() {
            let reason = summary.error.unwrap_or_else(|| "the run failed".into());
            return Err(EvaluationFailure::Failed { reason });
        }
        let signals = super::campaign::signal_names(&self.campaign);
        RunSignals::read(dir, &signals)
    }

    /// The noise level of the runs at `u`: the RMS difference, in units of each signal's peak,
    /// between the first shot's run (by the executor's threads per run) and a run of the same
    /// case with another thread count, by the same executor into `dir/noise/cases/<id>/`.
    /// Only the summation order of the particle-to-grid transfer differs between the two
    /// (docs/performance.md, determinism), so the difference is the round-off noise the run
    /// itself amplifies.
    pub fn noise(&self, u: &[f64]) -> Result<f64, ModelFitError> {
        let reference = self.evaluate(&[u.to_vec()])?;
        let Outcome::Ok(reference) = reference[0].as_ref() else {
            return Err(ModelFitError::StartFailed("no noise level without a run".into()));
        };
        let case = self.case(0, u);
        let c = self.study_case(case_id(&case), case);
        let threads = if self.executor.threads() > 1 { 1 } else { 2 };
        let noise_dir = self.dir.join("noise");
        let (tally, observe) = (&self.tally, self.observe);
        let ran = || tally.ran(observe);
        self.executor.run(std::slice::from_ref(&c), &noise_dir, Some(threads), &ran)?;
        let other = self
            .read(&record(&noise_dir, &c).dir)
            .and_then(|run| {
                let delay = self.coordinates.time_offset(0, u);
                self.prepared.shots[0].comparison.model(&run, delay)
            })
            .map_err(|e| ModelFitError::StartFailed(format!("noise run: {e}")))?;
        let comparison = &self.prepared.shots[0].comparison;
        let a = comparison.residuals(&other);
        let b = comparison.residuals(&reference.shots[0]);
        let sum: f64 = a.iter().zip(&b).map(|(a, b)| (a - b).powi(2)).sum();
        Ok((sum / a.len() as f64).sqrt())
    }
}

/// The key of a point: the bits of its coordinates.
fn key(u: &[f64]) -> Vec<u64> {
    u.iter().map(|x| x.to_bits()).collect()
}
