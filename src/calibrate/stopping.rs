//! When the calibrations stop and what they take for converged, in one list: where each
//! tolerance and iteration limit lives, what it means, its unit and why. Each is a constant next
//! to the code that uses it (rustdoc shows its value there); this module holds no code.
//!
//! Curve fit (`calibrate`, [`super::fit`], L-BFGS on the analysed curves):
//!
//! | Parameter | Meaning | Unit | Why |
//! |---|---|---|---|
//! | `fit.rs` `GRADIENT_TOLERANCE`, `COST_TOLERANCE` | an L-BFGS run ends below this gradient or change of the objective, times its scale | 1 | near round-off of the scaled objective |
//! | `fit.rs` `STATIONARY` | a point with every gradient component below this is the optimum | 1 | ends the restarts |
//! | `fit.rs` `FIRST_STEP`, `RESTARTS`, `RESTART_WEIGHT` | the first step's length, the restarts after a failed line search, and the scale each restart applies | 1, runs, 1 | a line search that leaves the admissible region is retried shorter |
//! | `fit.rs` `MEMORY` | L-BFGS pairs kept | pairs | a few parameters need few pairs |
//!
//! Model fit (`calibrate-model`, [`super::model_fit`], Gauss–Newton with a trust region or
//! L-BFGS on the runs themselves):
//!
//! | Parameter | Meaning | Unit | Why |
//! |---|---|---|---|
//! | [`super::model_fit::gauss_newton::RELATIVE_DECREASE`] | an iteration lowering the objective by less than this fraction ends the fit | 1 | see there |
//! | [`super::model_fit::gauss_newton::STEP_OF_ERROR`] | a step below this fraction of every parameter's standard error ends the fit | 1 | the records cannot tell it |
//! | [`super::model_fit::gauss_newton::MIN_CHI2_DECREASE`] | a step predicting a smaller decrease of χ² (in units of the residuals' variance) ends the fit | 1 | 0.32 of the joint standard error: at most 5 % more uncertainty |
//! | [`super::model_fit::gauss_newton::WITHIN_ONE_ERROR`] | after a step that gained less than `MIN_CHI2_DECREASE`, a step predicting a smaller decrease of χ² ends the fit | 1 | a step inside one joint standard error; the linearization over-predicts in a valley of correlated parameters |
//! | [`super::model_fit::gauss_newton::FIRST_RADIUS`], [`super::model_fit::gauss_newton::MAX_RADIUS`], [`super::model_fit::gauss_newton::ACCEPT_RATIO`], [`super::model_fit::gauss_newton::SHRINK_RATIO`], [`super::model_fit::gauss_newton::GROW_RATIO`] | the trust region: first and largest radius, and the ratios of actual to predicted decrease that refuse, shrink or grow it | u, u, 1, 1, 1 | see there |
//! | [`super::model_fit::solve::GRADIENT_TOLERANCE`], [`super::model_fit::solve::COST_TOLERANCE`] | an L-BFGS run ends below this gradient or change of the objective | 1 | near round-off of the objective |
//! | [`super::model_fit::solve::EIGEN_FLOOR`], [`super::model_fit::solve::MAX_BACKTRACKS`] | the preconditioner's eigenvalue floor, and step halvings of a line search | 1, halvings | see there |
//! | [`super::model_fit::fd::MIN_STEP`], [`super::model_fit::fd::MAX_STEP`] | the finite-difference step chosen from a record's noise | u | see there |
//! | [`super::model_fit::verdict::EXPLAINED_RATIO`], [`super::model_fit::verdict::CHI_SQUARE_SPREADS`] | the verdict on the end: an RMS residual or a χ² beyond these is not the records' noise | 1, spreads | see there |
//!
//! The windows a fit and a run's self-analysis compare over (the signal analysis's own
//! thresholds are listed in `signal::thresholds`):
//!
//! | Parameter | Meaning | Unit | Why |
//! |---|---|---|---|
//! | [`crate::shpb::analysis::COMPARE_FROM_TRUE_STRAIN`], [`crate::shpb::analysis::COMPARE_TO_FRACTION`] | the window a run's analysis is compared with the homogeneous curve over | 1 | past the elastic rise, before the unloading |
//! | [`crate::calibrate::equilibrium::EQUILIBRIUM_TOLERANCE`], [`crate::calibrate::equilibrium::RISE_PEAK_FRACTION`], [`crate::calibrate::equilibrium::RISE_PEAK_DIP`] | the rows of an `analyze` output a default curve fit keeps: equilibrium within 10 % after the first stress peak | 1 | see there |
//! | [`crate::calibrate::model_fit::target::ONSET_FRACTION`] | a model fit's signal starts at this fraction of its peak | 1 | 5 % |
//!
//! What a user sets: `--max-iterations` (30 by default), `--step` (the finite-difference step,
//! [`crate::limits::FD_STEP`]), `--method`, and the fit file's window (docs/calibration.md).
